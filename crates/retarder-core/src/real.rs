//! Numbers that carry derivatives: the pneumatic models are written once, generic over
//! [`Real`], and evaluated with `f64` (values) or `num_dual::Dual64` (forward-mode
//! derivatives for the stiff solver's Jacobian).

use num_dual::{DualNum, DualStruct};

/// `f64` or a dual number over `f64`.
pub trait Real: DualNum<Primitive = f64> + DualStruct<Real = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + DualStruct<Real = f64> + Copy> Real for T {}

/// A constant.
#[inline]
pub fn c<D: Real>(x: f64) -> D {
    D::from(x)
}

/// `f(x)` with a derivative supplied by hand: value `f(x.re)`, slope `df(x.re)`. Used where a
/// closed-form derivative is finite but automatic differentiation of the formula is not (the
/// circular port's area at its edges, where `acos` and `√` have infinite slopes that cancel).
#[inline]
pub fn with_slope<D: Real>(x: D, value: f64, slope: f64) -> D {
    let xr = x.re();
    D::from(value) + (x - D::from(xr)) * slope
}

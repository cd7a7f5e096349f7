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

/// `tanh(x)` that stays finite for large |x| (num-dual's tanh of a dual overflows in cosh
/// beyond |x| ≈ 710 and gives NaN): beyond |x| = 20 it is ±1 with a zero slope, exact to
/// machine precision (1 − tanh 20 ≈ 8e-18).
#[inline]
pub fn tanh<D: Real>(x: D) -> D {
    let r = x.re();
    if r > 20.0 {
        D::from(1.0)
    } else if r < -20.0 {
        D::from(-1.0)
    } else {
        x.tanh()
    }
}

/// Linear interpolation of `x` in a table `(xs, ys)` with `xs` strictly increasing (at least
/// two points), constant beyond its ends, for any number type (the interval chosen at the
/// value; a zero slope beyond the ends).
pub fn interp_of<D: Real>(xs: &[f64], ys: &[f64], x: D) -> D {
    let n = xs.len();
    let xr = x.re();
    if n < 2 || xr <= xs[0] {
        return D::from(ys[0]);
    }
    if xr >= xs[n - 1] {
        return D::from(ys[n - 1]);
    }
    let i = xs.partition_point(|&v| v <= xr).clamp(1, n - 1) - 1;
    let slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]);
    (x - xs[i]) * slope + ys[i]
}

/// The Jacobian `∂f/∂y` of a model written once over [`Real`], by forward-mode AD: one pass
/// of `f` with dual numbers per column, for the first `columns` columns (the rest, the
/// columns of passive states, are zero) except the column `inert`, a state no rate reads
/// (a coil without lag), which is zero too and costs no pass.
pub fn ad_jacobian<const N: usize>(
    y: &[f64; N],
    columns: usize,
    inert: Option<usize>,
    f: impl Fn(&[num_dual::Dual64; N]) -> [num_dual::Dual64; N],
    jac: &mut [[f64; N]; N],
) {
    for row in jac.iter_mut() {
        row[columns.min(N)..].iter_mut().for_each(|x| *x = 0.0);
    }
    for j in 0..columns.min(N) {
        if inert == Some(j) {
            jac.iter_mut().for_each(|row| row[j] = 0.0);
            continue;
        }
        let yd: [num_dual::Dual64; N] =
            std::array::from_fn(|i| num_dual::Dual64::new(y[i], if i == j { 1.0 } else { 0.0 }));
        let r = f(&yd);
        for (row, ri) in jac.iter_mut().zip(&r) {
            row[j] = ri.eps;
        }
    }
}

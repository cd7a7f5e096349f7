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

/// A model's rates `f(y)` written once over [`Real`], for [`ad_jacobian_vec`] (a closure
/// cannot be generic over the number type).
pub trait Rates<const N: usize> {
    /// `f(y)` for any number type.
    fn rates<D: Real>(&self, y: &[D; N]) -> [D; N];
}

/// The Jacobian `∂f/∂y` by forward-mode AD with vector duals: one pass of `f` carries the
/// derivatives along `K` columns at once (`num_dual::DualSVec64<K>`), for the first `columns`
/// columns (the rest are zero). The value part, and each transcendental function's value and
/// slope, are computed once per pass instead of once per column, and a number that depends
/// on none of the pass's columns carries no derivative at all. The same derivatives as
/// [`ad_jacobian`]'s, by the same rules.
pub fn ad_jacobian_vec<const N: usize, const K: usize>(
    y: &[f64; N],
    columns: usize,
    f: &impl Rates<N>,
    jac: &mut [[f64; N]; N],
) {
    use num_dual::{Derivative, DualSVec64};
    let columns = columns.min(N);
    for row in jac.iter_mut() {
        row[columns..].iter_mut().for_each(|x| *x = 0.0);
    }
    for j0 in (0..columns).step_by(K) {
        let yd: [DualSVec64<K>; N] = std::array::from_fn(|i| {
            let x = DualSVec64::<K>::new(y[i], Derivative::none());
            if (j0..(j0 + K).min(columns)).contains(&i) {
                x.derivative(i - j0)
            } else {
                x
            }
        });
        let r = f.rates(&yd);
        for (row, ri) in jac.iter_mut().zip(&r) {
            let width = K.min(columns - j0);
            match &ri.eps.0 {
                Some(d) => row[j0..j0 + width].copy_from_slice(&d.as_slice()[..width]),
                None => row[j0..j0 + width].iter_mut().for_each(|x| *x = 0.0),
            }
        }
    }
}

/// The Jacobian `∂f/∂y` of a model written once over [`Real`], by forward-mode AD: one pass
/// of `f` with dual numbers per column, for the first `columns` columns (the rest, the
/// columns of passive states, are zero).
pub fn ad_jacobian<const N: usize>(
    y: &[f64; N],
    columns: usize,
    f: impl Fn(&[num_dual::Dual64; N]) -> [num_dual::Dual64; N],
    jac: &mut [[f64; N]; N],
) {
    for row in jac.iter_mut() {
        row[columns.min(N)..].iter_mut().for_each(|x| *x = 0.0);
    }
    for j in 0..columns.min(N) {
        let yd: [num_dual::Dual64; N] =
            std::array::from_fn(|i| num_dual::Dual64::new(y[i], if i == j { 1.0 } else { 0.0 }));
        let r = f(&yd);
        for (row, ri) in jac.iter_mut().zip(&r) {
            row[j] = ri.eps;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map with the functions the models use (products, a power, sqrt, asin, acos, exp) and
    /// a state on which no rate depends (the last, as the passive tail).
    struct Sample;

    impl Rates<6> for Sample {
        fn rates<D: Real>(&self, y: &[D; 6]) -> [D; 6] {
            let [a, b, c, d, e, _] = *y;
            [a * a * b, (c * 0.5).asin() * a, b.exp() + c.powf(1.4), a / d, e.sqrt() * (d * 0.25).acos(), D::from(3.0)]
        }
    }

    /// The vector-mode Jacobian against the derivatives by hand, in passes of 4 (two passes,
    /// the second one column short) and of 8 (one), for the first five columns:
    /// ∂(a²b) = (2ab, a²), ∂(a·asin(c/2)) = (asin(c/2), a/(2√(1 − c²/4))),
    /// ∂(eᵇ + c^1.4) = (eᵇ, 1.4·c^0.4), ∂(a/d) = (1/d, −a/d²),
    /// ∂(√e·acos(d/4)) = (−√e/(4√(1 − d²/16)), acos(d/4)/(2√e)); the sixth column is zero.
    #[test]
    fn the_vector_jacobian_is_the_derivatives_by_hand() {
        let y = [1.3, 0.7, 0.9, 1.7, 2.2, 5.0];
        let [a, b, c, d, e, _] = y;
        let mut exact = [[0.0; 6]; 6];
        exact[0][0] = 2.0 * a * b;
        exact[0][1] = a * a;
        exact[1][0] = (c / 2.0f64).asin();
        exact[1][2] = a / (2.0 * (1.0 - c * c / 4.0).sqrt());
        exact[2][1] = b.exp();
        exact[2][2] = 1.4 * c.powf(0.4);
        exact[3][0] = 1.0 / d;
        exact[3][3] = -a / (d * d);
        exact[4][3] = -e.sqrt() / (4.0 * (1.0 - d * d / 16.0).sqrt());
        exact[4][4] = (d / 4.0f64).acos() / (2.0 * e.sqrt());
        let mut four = [[f64::NAN; 6]; 6];
        let mut eight = [[f64::NAN; 6]; 6];
        ad_jacobian_vec::<6, 4>(&y, 5, &Sample, &mut four);
        ad_jacobian_vec::<6, 8>(&y, 5, &Sample, &mut eight);
        for (i, row) in exact.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!((four[i][j] - x).abs() < 1e-14, "K = 4, ({i}, {j}): {} against {x}", four[i][j]);
                assert!((eight[i][j] - x).abs() < 1e-14, "K = 8, ({i}, {j}): {} against {x}", eight[i][j]);
            }
        }
    }
}

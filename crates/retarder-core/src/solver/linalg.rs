//! Dense LU with partial pivoting for the small iteration matrices of implicit methods.
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

/// An LU factorisation `P·A = L·U` of an N×N matrix, stored in place.
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    piv: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a`; `None` if it is singular to working precision.
    pub fn new(mut a: [[f64; N]; N]) -> Option<Self> {
        let mut piv = [0usize; N];
        for k in 0..N {
            let (p, max) = (k..N).map(|i| (i, a[i][k].abs())).fold((k, -1.0), |b, c| if c.1 > b.1 { c } else { b });
            if max.is_nan() || max <= 0.0 || max.is_infinite() {
                return None;
            }
            piv[k] = p;
            a.swap(k, p);
            let d = a[k][k];
            for i in k + 1..N {
                let f = a[i][k] / d;
                a[i][k] = f;
                for j in k + 1..N {
                    a[i][j] -= f * a[k][j];
                }
            }
        }
        Some(Self { lu: a, piv })
    }

    /// Solves `A·x = b`.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = *b;
        for k in 0..N {
            x.swap(k, self.piv[k]);
        }
        for i in 0..N {
            for j in 0..i {
                x[i] -= self.lu[i][j] * x[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                x[i] -= self.lu[i][j] * x[j];
            }
            x[i] /= self.lu[i][i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 3.0];
        let b = [0.0 * 1.0 + 2.0 * -2.0 + 3.0, 1.0 - 2.0, 3.0 + 3.0];
        let s = Lu::new(a).unwrap().solve(&b);
        for i in 0..3 {
            assert!((s[i] - x[i]).abs() < 1e-14);
        }
        assert!(Lu::new([[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}

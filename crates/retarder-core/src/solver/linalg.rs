//! Dense LU with partial pivoting for the small iteration matrices of implicit methods.
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

/// An LU factorisation `P·A = L·U` of the leading `n × n` block of an N×N matrix, stored in
/// place (the rest is not used: the trailing states of a system whose rates depend on no state
/// are solved by the caller).
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    piv: [usize; N],
    n: usize,
}

impl<const N: usize> Lu<N> {
    /// Factorises `a`; `None` if it is singular to working precision.
    pub fn new(a: [[f64; N]; N]) -> Option<Self> {
        Self::leading(a, N)
    }

    /// Factorises the leading `n × n` block of `a`.
    pub fn leading(a: [[f64; N]; N], n: usize) -> Option<Self> {
        let mut lu = Self { lu: a, piv: [0; N], n };
        lu.factor_in_place(n).then_some(lu)
    }

    /// Storage for [`Lu::factor_with`], holding nothing yet.
    pub fn empty() -> Self {
        Self { lu: [[0.0; N]; N], piv: [0; N], n: 0 }
    }

    /// Factorises, in this storage (no copy of the matrix), the leading `n × n` block of the
    /// matrix whose entries `fill(i, j)` gives; `false` if it is singular (the factorisation is
    /// then not usable).
    pub fn factor_with(&mut self, n: usize, mut fill: impl FnMut(usize, usize) -> f64) -> bool {
        for i in 0..n {
            for j in 0..n {
                self.lu[i][j] = fill(i, j);
            }
        }
        self.factor_in_place(n)
    }

    fn factor_in_place(&mut self, n: usize) -> bool {
        self.n = n;
        let (a, piv) = (&mut self.lu, &mut self.piv);
        for k in 0..n {
            let (p, max) = (k..n).map(|i| (i, a[i][k].abs())).fold((k, -1.0), |b, c| if c.1 > b.1 { c } else { b });
            if max.is_nan() || max <= 0.0 || max.is_infinite() {
                self.n = 0;
                return false;
            }
            piv[k] = p;
            a.swap(k, p);
            let (top, bottom) = a.split_at_mut(k + 1);
            let pivot_row = &top[k];
            let d = pivot_row[k];
            for row in bottom[..n - k - 1].iter_mut() {
                let f = row[k] / d;
                row[k] = f;
                for (r, p) in row[k + 1..n].iter_mut().zip(&pivot_row[k + 1..n]) {
                    *r -= f * p;
                }
            }
        }
        true
    }

    /// Solves `A·x = b` for the leading block; the trailing entries of `b` are returned as
    /// they are.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let n = self.n;
        let mut x = *b;
        for k in 0..n {
            x.swap(k, self.piv[k]);
        }
        for i in 1..n {
            let (done, rest) = x.split_at_mut(i);
            let s: f64 = self.lu[i][..i].iter().zip(done.iter()).map(|(l, x)| l * x).sum();
            rest[0] -= s;
        }
        for i in (0..n).rev() {
            let (head, tail) = x.split_at_mut(i + 1);
            let s: f64 = self.lu[i][i + 1..n].iter().zip(tail[..n - i - 1].iter()).map(|(u, x)| u * x).sum();
            head[i] = (head[i] - s) / self.lu[i][i];
        }
        x
    }
}

/// An LU factorisation with partial pivoting of an `n × n` matrix whose size is known only at
/// run time (the `3N × 3N` stage system of Radau IIA), stored row-major in place.
#[derive(Debug, Clone, Default)]
pub struct DynLu {
    n: usize,
    lu: Vec<f64>,
    piv: Vec<usize>,
}

impl DynLu {
    /// Factorises the `n × n` matrix with entries `fill(i, j)`; `false` if it is singular.
    pub fn factor_with(&mut self, n: usize, mut fill: impl FnMut(usize, usize) -> f64) -> bool {
        self.n = n;
        self.lu.resize(n * n, 0.0);
        self.piv.resize(n, 0);
        for i in 0..n {
            for j in 0..n {
                self.lu[i * n + j] = fill(i, j);
            }
        }
        let a = &mut self.lu;
        for k in 0..n {
            let mut p = k;
            let mut max = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > max {
                    (p, max) = (i, v);
                }
            }
            if max.is_nan() || max <= 0.0 || max.is_infinite() {
                self.n = 0;
                return false;
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let d = a[k * n + k];
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            let pivot_row = &top[k * n..(k + 1) * n];
            for row in bottom.chunks_exact_mut(n) {
                let f = row[k] / d;
                row[k] = f;
                if f != 0.0 {
                    for (r, p) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                        *r -= f * p;
                    }
                }
            }
        }
        true
    }

    /// Solves `A·x = b` in place (`b.len() == n`).
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 1..n {
            let row = &self.lu[i * n..i * n + i];
            let s: f64 = row.iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n..(i + 1) * n];
            let s: f64 = row[i + 1..].iter().zip(&b[i + 1..n]).map(|(u, x)| u * x).sum();
            b[i] = (b[i] - s) / row[i];
        }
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
        let mut d = DynLu::default();
        assert!(d.factor_with(3, |i, j| a[i][j]));
        let mut bb = b;
        d.solve(&mut bb);
        for i in 0..3 {
            assert!((bb[i] - x[i]).abs() < 1e-14);
        }
        assert!(!d.factor_with(2, |i, j| [[1.0, 2.0], [2.0, 4.0]][i][j]));
    }
}

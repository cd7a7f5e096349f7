//! Dense LU with partial pivoting for the small iteration matrices of implicit methods.
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

/// An LU factorisation `P·A = L·U` of the leading `n × n` block of an N×N matrix, stored in
/// place **by columns** (`cols[j][i]` is the entry of row i, column j; the rest is not used:
/// the trailing states of a system whose rates depend on no state are solved by the caller).
/// By columns, every inner loop of the elimination and of both substitutions runs along one
/// contiguous column (`x[j+1..n] −= x_j·L[j+1..n, j]`, `x[..j] −= x_j·U[..j, j]`), which the
/// compiler vectorises; by rows the substitutions would stride across them.
#[derive(Debug, Clone, Copy)]
pub struct Lu<const N: usize> {
    cols: [[f64; N]; N],
    /// The reciprocals of U's diagonal.
    inv: [f64; N],
    piv: [usize; N],
    n: usize,
}

impl<const N: usize> Lu<N> {
    /// Factorises `a` (given by rows); `None` if it is singular to working precision.
    pub fn new(a: [[f64; N]; N]) -> Option<Self> {
        Self::leading(a, N)
    }

    /// Factorises the leading `n × n` block of `a` (given by rows).
    pub fn leading(a: [[f64; N]; N], n: usize) -> Option<Self> {
        let mut lu = Self::empty();
        for (j, col) in lu.cols[..n].iter_mut().enumerate() {
            for (i, c) in col[..n].iter_mut().enumerate() {
                *c = a[i][j];
            }
        }
        lu.factor_in_place(n).then_some(lu)
    }

    /// Storage for [`Lu::factor_shifted`], holding nothing yet.
    pub fn empty() -> Self {
        Self { cols: [[0.0; N]; N], inv: [0.0; N], piv: [0; N], n: 0 }
    }

    /// Factorises, in this storage, the leading `n × n` block of the iteration matrix
    /// `d·I − s·J` of an implicit method; `false` if it is singular (the factorisation is then
    /// not usable).
    pub fn factor_shifted(&mut self, n: usize, d: f64, s: f64, jac: &[[f64; N]; N]) -> bool {
        for (j, col) in self.cols[..n].iter_mut().enumerate() {
            for (c, jrow) in col[..n].iter_mut().zip(&jac[..n]) {
                *c = 0.0 - s * jrow[j];
            }
            col[j] += d;
        }
        self.factor_in_place(n)
    }

    /// Right-looking elimination with partial pivoting, column by column.
    fn factor_in_place(&mut self, n: usize) -> bool {
        self.n = n;
        let (a, piv, inv) = (&mut self.cols, &mut self.piv, &mut self.inv);
        for k in 0..n {
            let col = &a[k];
            let (p, max) = (k..n).map(|i| (i, col[i].abs())).fold((k, -1.0), |b, c| if c.1 > b.1 { c } else { b });
            if max.is_nan() || max <= 0.0 || max.is_infinite() {
                self.n = 0;
                return false;
            }
            piv[k] = p;
            if p != k {
                for c in a[..n].iter_mut() {
                    c.swap(k, p);
                }
            }
            let (done, rest) = a.split_at_mut(k + 1);
            let pivot_col = &mut done[k];
            let r = 1.0 / pivot_col[k];
            inv[k] = r;
            for l in pivot_col[k + 1..n].iter_mut() {
                *l *= r;
            }
            let l = &pivot_col[k + 1..n];
            for c in rest[..n - k - 1].iter_mut() {
                let u = c[k];
                if u != 0.0 {
                    for (x, l) in c[k + 1..n].iter_mut().zip(l) {
                        *x -= u * l;
                    }
                }
            }
        }
        true
    }

    /// Solves `A·x = b` for the leading block; the trailing entries of `b` are returned as
    /// they are.
    pub fn solve(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = *b;
        self.solve_in_place(&mut x);
        x
    }

    /// [`Lu::solve`] in the storage of `b`, which it overwrites with `x`: column-oriented
    /// substitution, `x_i −= l_ij·x_j` for all i below j, then `x_i −= u_ij·x_j` above it.
    pub fn solve_in_place(&self, x: &mut [f64; N]) {
        let n = self.n;
        for k in 0..n {
            x.swap(k, self.piv[k]);
        }
        for j in 0..n {
            let (head, below) = x[..n].split_at_mut(j + 1);
            let xj = head[j];
            if xj != 0.0 {
                for (xi, l) in below.iter_mut().zip(&self.cols[j][j + 1..n]) {
                    *xi -= l * xj;
                }
            }
        }
        for j in (0..n).rev() {
            let (above, rest) = x[..n].split_at_mut(j);
            rest[0] *= self.inv[j];
            let xj = rest[0];
            if xj != 0.0 {
                for (xi, u) in above.iter_mut().zip(&self.cols[j][..j]) {
                    *xi -= u * xj;
                }
            }
        }
    }
}

/// A complex LU factorisation `P·A = L·U` of the leading `n × n` block of an N×N complex matrix
/// (real and imaginary parts stored apart), for Radau IIA's complex stage system.
#[derive(Debug, Clone, Copy)]
pub struct ComplexLu<const N: usize> {
    re: [[f64; N]; N],
    im: [[f64; N]; N],
    /// The reciprocals of U's diagonal, `(re, im)`.
    inv: [(f64, f64); N],
    piv: [usize; N],
    n: usize,
}

impl<const N: usize> ComplexLu<N> {
    /// Storage holding nothing yet.
    pub fn empty() -> Self {
        Self { re: [[0.0; N]; N], im: [[0.0; N]; N], inv: [(0.0, 0.0); N], piv: [0; N], n: 0 }
    }

    /// Factorises the leading `n × n` block of the matrix with entries `fill(i, j) = (re, im)`;
    /// `false` if it is singular.
    pub fn factor_with(&mut self, n: usize, mut fill: impl FnMut(usize, usize) -> (f64, f64)) -> bool {
        self.n = n;
        for i in 0..n {
            for j in 0..n {
                (self.re[i][j], self.im[i][j]) = fill(i, j);
            }
        }
        let (re, im) = (&mut self.re, &mut self.im);
        for k in 0..n {
            // Pivot: the largest |a|² (the same order as |a|, without a square root).
            let mut p = k;
            let mut max = re[k][k] * re[k][k] + im[k][k] * im[k][k];
            for i in k + 1..n {
                let v = re[i][k] * re[i][k] + im[i][k] * im[i][k];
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
                let (upper, lower) = re.split_at_mut(p);
                upper[k][..n].swap_with_slice(&mut lower[0][..n]);
                let (upper, lower) = im.split_at_mut(p);
                upper[k][..n].swap_with_slice(&mut lower[0][..n]);
            }
            // 1/d for d = a + ib: (a − ib)/(a² + b²), kept for the back substitution.
            let (a, b) = (re[k][k], im[k][k]);
            let m2 = a * a + b * b;
            let (dr, di) = (a / m2, -b / m2);
            self.inv[k] = (dr, di);
            for i in k + 1..n {
                let (xr, xi) = (re[i][k], im[i][k]);
                let (fr, fi) = (xr * dr - xi * di, xr * di + xi * dr);
                re[i][k] = fr;
                im[i][k] = fi;
                if fr == 0.0 && fi == 0.0 {
                    continue;
                }
                for j in k + 1..n {
                    let (ur, ui) = (re[k][j], im[k][j]);
                    re[i][j] -= fr * ur - fi * ui;
                    im[i][j] -= fr * ui + fi * ur;
                }
            }
        }
        true
    }

    /// Solves `A·x = b` for the leading block, `b = br + i·bi` in place (column-oriented, as
    /// [`Lu::solve`]).
    pub fn solve(&self, br: &mut [f64; N], bi: &mut [f64; N]) {
        let n = self.n;
        for k in 0..n {
            br.swap(k, self.piv[k]);
            bi.swap(k, self.piv[k]);
        }
        for j in 0..n {
            let (xr, xi) = (br[j], bi[j]);
            for i in j + 1..n {
                let (lr, li) = (self.re[i][j], self.im[i][j]);
                br[i] -= lr * xr - li * xi;
                bi[i] -= lr * xi + li * xr;
            }
        }
        for j in (0..n).rev() {
            let (dr, di) = self.inv[j];
            let (sr, si) = (br[j], bi[j]);
            let (xr, xi) = (sr * dr - si * di, sr * di + si * dr);
            br[j] = xr;
            bi[j] = xi;
            for i in 0..j {
                let (ur, ui) = (self.re[i][j], self.im[i][j]);
                br[i] -= ur * xr - ui * xi;
                bi[i] -= ur * xi + ui * xr;
            }
        }
    }
}

/// `Σ_a J[p][a]·x[a]` over the leading `na` states: row `p` of a passive state's Jacobian
/// block `J_pa` (its columns beyond `na` are zero) times the active part of `x`.
pub fn passive_coupling<const N: usize>(jac: &[[f64; N]; N], p: usize, na: usize, x: &[f64; N]) -> f64 {
    jac[p][..na].iter().zip(&x[..na]).map(|(j, xa)| j * xa).sum()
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

    /// The iteration matrix 2·I − 0.5·J of the leading 2 × 2 block of a 3 × 3 J, with a known
    /// solution: J = [[4, 2], [−2, 6]] gives A = [[0, −1], [1, −1]] (a zero pivot: it must
    /// swap), x = (1, −2) gives b = A·x = (2, 3); the trailing entry is passed through.
    #[test]
    fn factors_a_shifted_leading_block() {
        let jac = [[4.0, 2.0, 9.0], [-2.0, 6.0, 9.0], [9.0, 9.0, 9.0]];
        let mut lu = Lu::<3>::empty();
        assert!(lu.factor_shifted(2, 2.0, 0.5, &jac));
        let x = lu.solve(&[2.0, 3.0, 7.0]);
        assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] + 2.0).abs() < 1e-15, "{x:?}");
        assert_eq!(x[2], 7.0);
        // d·I − s·J singular: s = 1/2 of J = [[4, 0], [0, 4]] against d = 2.
        assert!(!lu.factor_shifted(2, 2.0, 0.5, &[[4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0; 3]]));
    }

    /// A complex system with a known solution: A = R + i·S, x = u + i·v, b = A·x.
    #[test]
    fn solves_a_complex_system() {
        let r = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let s = [[1.0, -1.0, 0.5], [0.0, 2.0, -1.0], [0.3, 0.0, 0.0]];
        let (u, v) = ([1.0, -2.0, 3.0], [0.5, 0.0, -1.0]);
        let mut br = [0.0; 3];
        let mut bi = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                br[i] += r[i][j] * u[j] - s[i][j] * v[j];
                bi[i] += r[i][j] * v[j] + s[i][j] * u[j];
            }
        }
        let mut lu = ComplexLu::<3>::empty();
        assert!(lu.factor_with(3, |i, j| (r[i][j], s[i][j])));
        lu.solve(&mut br, &mut bi);
        for i in 0..3 {
            assert!((br[i] - u[i]).abs() < 1e-13 && (bi[i] - v[i]).abs() < 1e-13, "{br:?} {bi:?}");
        }
    }
}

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
        self.pad();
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
    ///
    /// A block of at most 16 states is solved by a kernel of a fixed size C ≥ n (4, 8, 12
    /// or 16, [`capacity`]), the factors padded to C × C with the identity: its loops have
    /// bounds the compiler knows, so it unrolls them and keeps `x` in registers, where the
    /// loops of the general kernel, whose bounds are known only at run time, carry every
    /// `x_j` through memory. The substitution's chain of dependencies is the same, and so is
    /// every operation on the block's entries (the padding adds only `x_i −= 0·x_j` and
    /// `x_k ·= 1`): the solution is the same to the bit (but for the sign of a zero), and at
    /// n = 12 a solve took 45 ns against 122 (docs/numerics.md, "Where the time goes").
    pub fn solve_in_place(&self, x: &mut [f64; N]) {
        match capacity::<N>(self.n) {
            4 => self.solve_fixed::<4>(x),
            8 => self.solve_fixed::<8>(x),
            12 => self.solve_fixed::<12>(x),
            16 => self.solve_fixed::<16>(x),
            _ => self.solve_any(x),
        }
    }

    /// [`Lu::solve_in_place`] with the loops' bounds fixed at `C` (the padding of
    /// [`Lu::pad`] beyond n: identity).
    #[inline]
    fn solve_fixed<const C: usize>(&self, x: &mut [f64; N]) {
        let mut y = [0.0; C];
        y.copy_from_slice(&x[..C]);
        for k in 0..self.n {
            y.swap(k, self.piv[k]);
        }
        for j in 0..C {
            let yj = y[j];
            for i in j + 1..C {
                y[i] -= self.cols[j][i] * yj;
            }
        }
        for j in (0..C).rev() {
            y[j] *= self.inv[j];
            let yj = y[j];
            for i in 0..j {
                y[i] -= self.cols[j][i] * yj;
            }
        }
        x[..C].copy_from_slice(&y);
    }

    /// [`Lu::solve_in_place`] for a block of any size.
    fn solve_any(&self, x: &mut [f64; N]) {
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

    /// Pads the factors of the leading n × n block to the fixed kernel's C × C with the
    /// identity: unit diagonal (`inv = 1`), no interchange, zeros off the block.
    fn pad(&mut self) {
        let (n, cap) = (self.n, capacity::<N>(self.n));
        for (j, col) in self.cols[..cap].iter_mut().enumerate() {
            let rows = if j < n { n..cap } else { 0..cap };
            col[rows].iter_mut().for_each(|c| *c = 0.0);
        }
        for k in n..cap {
            self.inv[k] = 1.0;
            self.piv[k] = k;
        }
    }
}

/// The fixed size of the substitution kernel for a block of `n` states: the least of 4, 8,
/// 12 and 16 that holds it and fits in `N`; 0 (the general kernel) for none, and for an
/// empty block (nothing factorised).
fn capacity<const N: usize>(n: usize) -> usize {
    if n == 0 {
        return 0;
    }
    [4, 8, 12, 16].into_iter().find(|&c| n <= c && c <= N).unwrap_or(0)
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

/// `x_p += hd·Σ_a J[p][a]·x[a]` for every passive state `p ≥ na` (the block solve of an
/// iteration matrix `I − hd·J` whose trailing states are passive). For at most 16 active
/// states, the dot products run over a fixed length C ≥ na ([`capacity`]) against a copy of
/// `x` whose entries beyond `na` are zero: the same sums to the bit (each adds only `+0` at
/// its end), unrolled.
pub fn add_passive_coupling<const N: usize>(jac: &[[f64; N]; N], na: usize, hd: f64, x: &mut [f64; N]) {
    match capacity::<N>(na) {
        4 => add_coupling_fixed::<N, 4>(jac, na, hd, x),
        8 => add_coupling_fixed::<N, 8>(jac, na, hd, x),
        12 => add_coupling_fixed::<N, 12>(jac, na, hd, x),
        16 => add_coupling_fixed::<N, 16>(jac, na, hd, x),
        _ => {
            for p in na..N {
                x[p] += hd * passive_coupling(jac, p, na, x);
            }
        }
    }
}

/// [`add_passive_coupling`] with the dot products' length fixed at `C`.
#[inline]
fn add_coupling_fixed<const N: usize, const C: usize>(jac: &[[f64; N]; N], na: usize, hd: f64, x: &mut [f64; N]) {
    let xa: [f64; C] = std::array::from_fn(|a| if a < na { x[a] } else { 0.0 });
    for p in na..N {
        let s: f64 = jac[p][..C].iter().zip(&xa).map(|(j, xa)| j * xa).sum();
        x[p] += hd * s;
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

    /// A small generator of test matrices (xorshift), entries in [−0.5, 0.5).
    fn entries(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// The fixed-size kernels (blocks of 1 to 16 states, padded to 4, 8, 12 or 16) solve to
    /// the bit what the general kernel solves, for every block size of a 20-state system and
    /// after a factorisation of a larger block in the same storage (its padding is then
    /// rewritten), and the solution satisfies `A·x = b` to rounding; the passive couplings
    /// added over a fixed length are the general loop's to the bit.
    #[test]
    fn the_fixed_kernels_solve_as_the_general_one_to_the_bit() {
        const N: usize = 20;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut lu = Lu::<N>::empty();
        for n in [17, 1, 2, 3, 4, 5, 7, 8, 9, 12, 13, 16, 20] {
            let mut jac = [[0.0; N]; N];
            for row in jac.iter_mut() {
                for x in row[..n].iter_mut() {
                    *x = 40.0 * entries(&mut seed);
                }
            }
            assert!(lu.factor_shifted(n, 1.0, 0.05, &jac), "n = {n}");
            let b: [f64; N] = std::array::from_fn(|_| entries(&mut seed));
            let (mut fixed, mut general) = (b, b);
            lu.solve_in_place(&mut fixed);
            lu.solve_any(&mut general);
            assert_eq!(fixed.map(f64::to_bits), general.map(f64::to_bits), "n = {n}");
            for i in 0..n {
                let ax: f64 = (0..n).map(|j| (f64::from(u8::from(i == j)) - 0.05 * jac[i][j]) * fixed[j]).sum();
                assert!((ax - b[i]).abs() < 1e-12, "n = {n}, row {i}: {ax} against {}", b[i]);
            }
            assert_eq!(fixed[n..], b[n..], "the trailing entries pass through");
            let (mut fixed, mut general) = (b, b);
            add_passive_coupling(&jac, n, 0.05, &mut fixed);
            for p in n..N {
                general[p] += 0.05 * passive_coupling(&jac, p, n, &general);
            }
            assert_eq!(fixed.map(f64::to_bits), general.map(f64::to_bits), "coupling, n = {n}");
        }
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

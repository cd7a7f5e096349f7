//! Radau IIA of order 5: the three-stage collocation method at the Radau points, L-stable and
//! stiffly accurate (Hairer & Wanner, *Solving Ordinary Differential Equations II*, §IV.5, §IV.8;
//! their code RADAU5). For the stiff levels at tight tolerances, where the second-order
//! TR-BDF2 needs many more steps.
//!
//! ```text
//! c = ((4 − √6)/10, (4 + √6)/10, 1)
//! A = [ (88 − 7√6)/360      (296 − 169√6)/1800   (−2 + 3√6)/225 ]
//!     [ (296 + 169√6)/1800  (88 + 7√6)/360       (−2 − 3√6)/225 ]
//!     [ (16 − √6)/36        (16 + √6)/36         1/9            ]      b = the last row
//! ```
//! The stage increments `Z_i = Y_i − y₀` solve `Z = h·(A ⊗ I)·F(Z)` by simplified Newton. As in
//! RADAU5 the iteration runs on `W = (T⁻¹ ⊗ I)·Z`, T the eigenvectors of A⁻¹ (computed here from
//! the tableau: `T⁻¹·A⁻¹·T = [γ 0 0; 0 α β; 0 −β α]`), which splits the `3n × 3n` system into
//! a real `n × n` one with `γ/h·I − J` and a complex one with `(α − iβ)/h·I − J` (factorised
//! for the leading, non-passive block; the passive tail's rows are solved after it, so that
//! linear invariants hold after every iteration: [`passive_rows`]). J is kept across steps while Newton converges in at most three
//! iterations; the factorisations are kept while h does not change (RADAU5 keeps h when the
//! proposal is within [1, 1.2]·h).
//!
//! Error estimate (RADAU5's): an embedded order-3 solution with weight γ₀ on `f(t₀, y₀)`, γ₀
//! the real eigenvalue of A, filtered through `(I − h·γ₀·J)⁻¹`:
//! `err = (I − hγ₀J)⁻¹·(hγ₀·f₀ + Σ eᵢ·Zᵢ)`, with `eᵢ = Σⱼ b̂ⱼ·(A⁻¹)ⱼᵢ − δᵢ₃` and b̂ from the
//! order-3 conditions; the step factor `0.9·err^(−1/4)` within [0.2, 8]. Dense output is the
//! collocation polynomial through `(0, y₀)` and `(cᵢ, y₀ + Zᵢ)` (order 3 between the nodes);
//! events as in Dormand–Prince ([`super::events`]).
// Index loops over state components and stages read like the maths (Z_i, J_pq).
#![allow(clippy::needless_range_loop)]

use super::linalg::{passive_coupling, ComplexLu, Lu};
use super::stepping::{Attempt, Core, StepMethod};
use super::{OdeSystem, SolverError, SolverOptions, SolverStats, Weights};

const NEWTON_MAX: usize = 7;
/// Most Newton iterations with which the Jacobian is kept for the next step.
const JACOBIAN_REUSE_ITERATIONS: usize = 3;

/// The method's constants, computed once from the tableau.
#[derive(Debug, Clone, Copy)]
struct Tableau {
    c: [f64; 3],
    /// The Butcher matrix A (the steps use its eigenbasis; the tests check the order
    /// conditions with it).
    #[cfg_attr(not(test), allow(dead_code))]
    a: [[f64; 3]; 3],
    /// Real eigenvalue of A.
    gamma0: f64,
    /// Error weights eᵢ of the stage increments.
    e: [f64; 3],
    /// Eigenvalues of A⁻¹: γ = 1/γ₀ and α ± iβ.
    gamma: f64,
    alpha: f64,
    beta: f64,
    /// Its real eigenvector and the real and imaginary parts of a complex one, as columns.
    t: [[f64; 3]; 3],
    /// T⁻¹.
    tinv: [[f64; 3]; 3],
}

fn tableau() -> Tableau {
    let s6 = 6f64.sqrt();
    let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
    let a = [
        [(88.0 - 7.0 * s6) / 360.0, (296.0 - 169.0 * s6) / 1800.0, (-2.0 + 3.0 * s6) / 225.0],
        [(296.0 + 169.0 * s6) / 1800.0, (88.0 + 7.0 * s6) / 360.0, (-2.0 - 3.0 * s6) / 225.0],
        [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
    ];
    // The real eigenvalue of A: (6 + 81^(1/3) − 9^(1/3))/30 (RADAU5's 1/U1).
    let gamma0 = (6.0 + 81f64.cbrt() - 9f64.cbrt()) / 30.0;
    // b̂ (weights of the embedded solution at c) from γ₀ + Σb̂ = 1, Σb̂·c = 1/2, Σb̂·c² = 1/3.
    let m = [[1.0, 1.0, 1.0], [c[0], c[1], c[2]], [c[0] * c[0], c[1] * c[1], c[2] * c[2]]];
    let bh = solve3(m, [1.0 - gamma0, 0.5, 1.0 / 3.0]);
    let ainv = inverse3(a);
    let mut e = [0.0; 3];
    for i in 0..3 {
        e[i] = (0..3).map(|j| bh[j] * ainv[j][i]).sum::<f64>() - if i == 2 { 1.0 } else { 0.0 };
    }
    let (gamma, alpha, beta, t) = eigen_basis(ainv, 1.0 / gamma0);
    Tableau { c, a, gamma0, e, gamma, alpha, beta, t, tinv: inverse3(t) }
}

/// Eigenvalues `γ` (real, refined from `guess`) and `α ± iβ` of the 3×3 matrix `m`, and
/// `T = [v_γ, Re v, Im v]` with `m·v = (α + iβ)·v`, so that `T⁻¹·m·T = [γ 0 0; 0 α β; 0 −β α]`.
fn eigen_basis(m: [[f64; 3]; 3], guess: f64) -> (f64, f64, f64, [[f64; 3]; 3]) {
    let tr = m[0][0] + m[1][1] + m[2][2];
    let c2 = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0] + m[1][1] * m[2][2]
        - m[1][2] * m[2][1];
    let d = det3(m);
    let mut g = guess;
    for _ in 0..8 {
        let p = ((g - tr) * g + c2) * g - d;
        let dp = (3.0 * g - 2.0 * tr) * g + c2;
        g -= p / dp;
    }
    let alpha = (tr - g) / 2.0;
    let beta = (d / g - alpha * alpha).sqrt();
    // Null vectors as cross products of two rows of m − λ·I.
    let row = |i: usize, lr: f64, li: f64| {
        [0, 1, 2].map(|j| (m[i][j] - if i == j { lr } else { 0.0 }, if i == j { -li } else { 0.0 }))
    };
    let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let cross = |a: [(f64, f64); 3], b: [(f64, f64); 3]| {
        [0, 1, 2].map(|k| {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let (x, y) = (mul(a[i], b[j]), mul(a[j], b[i]));
            (x.0 - y.0, x.1 - y.1)
        })
    };
    let v1 = cross(row(0, g, 0.0), row(1, g, 0.0));
    let v = cross(row(0, alpha, beta), row(1, alpha, beta));
    let t = [0, 1, 2].map(|i| [v1[i].0, v[i].0, v[i].1]);
    (g, alpha, beta, t)
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

fn inverse3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let d = det3(m);
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let (i1, i2) = ((j + 1) % 3, (j + 2) % 3);
            let (j1, j2) = ((i + 1) % 3, (i + 2) % 3);
            r[i][j] = (m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1]) / d;
        }
    }
    r
}

fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let inv = inverse3(m);
    [0, 1, 2].map(|i| (0..3).map(|j| inv[i][j] * b[j]).sum())
}

/// One accepted step's collocation polynomial.
#[derive(Debug, Clone, Copy)]
pub struct RadauStep<const N: usize> {
    /// Start [s].
    pub t0: f64,
    /// Step size [s].
    pub h: f64,
    c: [f64; 3],
    y0: [f64; N],
    z: [[f64; N]; 3],
}

impl<const N: usize> RadauStep<N> {
    /// The state at `t ∈ [t0, t0 + h]` (also a little beyond: the predictor of the next step).
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let c = self.c;
        // ℓᵢ(s) = s/cᵢ·Π_{j≠i}(s − cⱼ)/(cᵢ − cⱼ): 0 at s = 0, δᵢⱼ at the nodes.
        let mut l = [0.0; 3];
        for i in 0..3 {
            let mut v = s / c[i];
            for j in 0..3 {
                if j != i {
                    v *= (s - c[j]) / (c[i] - c[j]);
                }
            }
            l[i] = v;
        }
        let mut y = self.y0;
        for k in 0..N {
            y[k] += l[0] * self.z[0][k] + l[1] * self.z[1][k] + l[2] * self.z[2][k];
        }
        y
    }
}

/// The integrator's state between calls.
#[derive(Debug, Clone)]
pub struct Radau5<const N: usize> {
    c: Core<N>,
    tab: Tableau,
    jac: [[f64; N]; N],
    jac_valid: bool,
    /// `γ/h·I − J` factorised, for the step size `lu_h` (0: none); also the error filter.
    real_lu: Lu<N>,
    /// `(α − iβ)/h·I − J` factorised, for the same step size.
    complex_lu: ComplexLu<N>,
    lu_h: f64,
    /// The last accepted step (its polynomial predicts the next stages), if no restart since.
    last: Option<RadauStep<N>>,
    /// Whether the next advance starts after a restart.
    restarted: bool,
}

impl<const N: usize> Radau5<N> {
    /// An integrator at `(t0, y0)`.
    pub fn new(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self {
        Self {
            c: Core::new(t0, y0, opts),
            tab: tableau(),
            jac: [[0.0; N]; N],
            jac_valid: false,
            real_lu: Lu::empty(),
            complex_lu: ComplexLu::empty(),
            lu_h: 0.0,
            last: None,
            restarted: false,
        }
    }

    /// Restarts after the inputs jumped: as [`Self::restart`].
    pub fn resume(&mut self, t: f64, y: [f64; N]) {
        self.restart(t, y);
    }

    /// Restarts at `(t, y)` after a discrete change.
    pub fn restart(&mut self, t: f64, y: [f64; N]) {
        self.c.restart(t, y);
        self.jac_valid = false;
        self.lu_h = 0.0;
        self.last = None;
        self.restarted = true;
    }

    /// Factorises the real and the complex stage matrices for step size `h` over the leading
    /// `na` states; `false` if singular.
    fn factorise(&mut self, h: f64, na: usize) -> bool {
        let tab = self.tab;
        let jac = &self.jac;
        self.c.stats.lu_decompositions += 1;
        let (g, al, be) = (tab.gamma / h, tab.alpha / h, tab.beta / h);
        let ok = self.real_lu.factor_shifted(na, g, 1.0, jac)
            && self.complex_lu.factor_with(na, |p, q| if p == q { (al - jac[p][q], -be) } else { (-jac[p][q], 0.0) });
        self.lu_h = if ok { h } else { 0.0 };
        ok
    }
}

/// The passive tail's rows of the transformed Newton systems (their Jacobian columns are
/// zero, `J = [J_aa 0; J_pa 0]`), after the leading block is solved:
///
/// ```text
/// (γ/h)·x₁,p − J_pa·x₁,a = r₁,p                 x₁,p = (r₁,p + J_pa·x₁,a)/(γ/h)
/// ((α − iβ)/h)·x_p − J_pa·x_a = r_p  (complex)   x_p = (r_p + J_pa·x_a)/((α − iβ)/h)
/// ```
/// with `x = x₂ + i·x₃`, in the storage of the right-hand sides (`x₁` in `dw1`).
fn passive_rows<const N: usize>(
    jac: &[[f64; N]; N],
    na: usize,
    (gh, ah, bh): (f64, f64, f64),
    dw1: &mut [f64; N],
    r2: &mut [f64; N],
    r3: &mut [f64; N],
) {
    let den = ah * ah + bh * bh;
    for p in na..N {
        let dot = |x: &[f64; N]| passive_coupling(jac, p, na, x);
        dw1[p] = (dw1[p] + dot(dw1)) / gh;
        let (u, v) = (r2[p] + dot(r2), r3[p] + dot(r3));
        // (u + iv)/(a − ib) = ((u·a − v·b) + i·(u·b + v·a))/(a² + b²)
        r2[p] = (u * ah - v * bh) / den;
        r3[p] = (u * bh + v * ah) / den;
    }
}

impl<const N: usize> StepMethod<N> for Radau5<N> {
    type Step = RadauStep<N>;

    fn core(&mut self) -> &mut Core<N> {
        &mut self.c
    }

    fn accepted(&mut self) -> (&mut Core<N>, &RadauStep<N>) {
        (&mut self.c, self.last.as_ref().expect("an accepted step was stored"))
    }

    fn begin<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, t_stop: f64) {
        let scale = 0.1 * self.c.opts.rtol.powf(0.2);
        self.c.implicit_begin(sys, w, t_stop, scale, 5, self.restarted);
        self.restarted = false;
    }

    /// An event cut the step: its polynomial no longer predicts the next stages.
    fn cut(&mut self) {
        self.last = None;
    }

    fn attempt<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, h: f64, ne: usize) -> Result<Attempt, SolverError> {
        let na = N - sys.passive_tail().min(N);
        let c = self.tab.c;
        let (t, y) = (self.c.t, self.c.y);
        if !self.jac_valid {
            sys.jacobian(t, &y, &mut self.jac);
            self.c.stats.jacobian_evaluations += 1;
            self.jac_valid = true;
            self.lu_h = 0.0;
        }
        if self.lu_h != h && !self.factorise(h, na) {
            self.c.stats.rejected_steps += 1;
            self.c.h = h * 0.25;
            return Ok(Attempt::Rejected);
        }
        // Predictor: the last step's polynomial extrapolated, else zero increments.
        let mut z = [[0.0; N]; 3];
        if let Some(last) = &self.last {
            for i in 0..3 {
                let yi = last.eval(t + c[i] * h);
                for k in 0..N {
                    z[i][k] = yi[k] - y[k];
                }
            }
        }
        // Simplified Newton on W = (T⁻¹ ⊗ I)·Z; the leading block through the LUs, the passive
        // tail by its own rows of the same matrices (`passive_rows`), so that a linear
        // invariant of the states holds after every iteration (docs/numerics.md, Closures).
        let tab = self.tab;
        let (tm, ti) = (tab.t, tab.tinv);
        let (gh, ah, bh) = (tab.gamma / h, tab.alpha / h, tab.beta / h);
        let mut wv = [[0.0; N]; 3];
        for m in 0..3 {
            for k in 0..N {
                wv[m][k] = ti[m][0] * z[0][k] + ti[m][1] * z[1][k] + ti[m][2] * z[2][k];
            }
        }
        let mut fz = [[0.0; N]; 3];
        let mut converged = None;
        let mut last_norm = f64::INFINITY;
        for it in 0..NEWTON_MAX {
            for i in 0..3 {
                let mut yi = y;
                for k in 0..N {
                    yi[k] += z[i][k];
                }
                sys.rhs(t + c[i] * h, &yi, &mut fz[i]);
            }
            self.c.stats.rhs_evaluations += 3;
            self.c.stats.newton_iterations += 1;
            let (mut r1, mut r2, mut r3) = ([0.0; N], [0.0; N], [0.0; N]);
            for k in 0..N {
                let g = [0, 1, 2].map(|m| ti[m][0] * fz[0][k] + ti[m][1] * fz[1][k] + ti[m][2] * fz[2][k]);
                r1[k] = g[0] - gh * wv[0][k];
                r2[k] = g[1] - (ah * wv[1][k] + bh * wv[2][k]);
                r3[k] = g[2] - (ah * wv[2][k] - bh * wv[1][k]);
            }
            let mut dw1 = self.real_lu.solve(&r1);
            self.complex_lu.solve(&mut r2, &mut r3);
            passive_rows(&self.jac, na, (gh, ah, bh), &mut dw1, &mut r2, &mut r3);
            let mut norm: f64 = 0.0;
            for i in 0..3 {
                let mut dz = [0.0; N];
                for k in 0..N {
                    dz[k] = tm[i][0] * dw1[k] + tm[i][1] * r2[k] + tm[i][2] * r3[k];
                    z[i][k] += dz[k];
                }
                norm = norm.max(w.norm(&dz, &y, &y));
            }
            for k in 0..N {
                wv[0][k] += dw1[k];
                wv[1][k] += r2[k];
                wv[2][k] += r3[k];
            }
            if !z.iter().all(|zi| zi.iter().all(|v| v.is_finite())) {
                break;
            }
            let rate = if it > 0 { norm / last_norm } else { 0.0 };
            if rate >= 1.0 {
                break;
            }
            // Converged when the estimated distance to the solution, θ/(1−θ)·‖Δz‖, is under
            // κ = 0.03 of the tolerance. (Accepting the first iteration on the last step's
            // θ, as TR-BDF2 does and Hairer's RADAU5 with its tightened internal tolerance,
            // made the valve step less exact per unit of work here: measured, kept out.)
            if norm < 1e-3 || (it > 0 && rate / (1.0 - rate) * norm < 0.03) {
                converged = Some(it + 1);
                break;
            }
            last_norm = norm;
        }
        let Some(iterations) = converged else {
            self.c.stats.newton_failures += 1;
            self.c.stats.rejected_steps += 1;
            self.c.h = h * 0.5;
            self.jac_valid = false;
            return Ok(Attempt::Rejected);
        };
        let mut y_new = y;
        for k in 0..N {
            y_new[k] += z[2][k];
        }
        // Error estimate, filtered.
        // (I − hγ₀J)⁻¹ = (γ/h)·(γ/h·I − J)⁻¹, with γ = 1/γ₀.
        let (gamma0, e) = (tab.gamma0, tab.e);
        let mut raw = [0.0; N];
        for k in 0..na {
            raw[k] = gh * (h * gamma0 * self.c.f[k] + e[0] * z[0][k] + e[1] * z[1][k] + e[2] * z[2][k]);
        }
        let est = self.real_lu.solve(&raw);
        let err = w.norm(&est, &y, &y_new);
        let newton_safety = 0.9 * (2 * NEWTON_MAX + 1) as f64 / (2 * NEWTON_MAX + iterations) as f64;
        let fac = if err > 0.0 { newton_safety * err.powf(-0.25) } else { 8.0 };
        if err <= 1.0 && err.is_finite() {
            self.c.stats.steps += 1;
            sys.rhs_and_events(t + h, &y_new, &mut self.c.f_new, &mut self.c.g1[..ne]);
            self.c.y_new = y_new;
            self.c.stats.rhs_evaluations += 1;
            let step = RadauStep { t0: t, h, c, y0: y, z };
            self.c.t_new = t + h;
            let ratio = fac.clamp(0.2, 8.0);
            // Keep h (and its factorisation) for a modest proposed growth.
            let h_next = if (1.0..1.2).contains(&ratio) { h } else { h * ratio };
            self.c.h = if h < self.c.h { h_next.max(self.c.h) } else { h_next };
            self.jac_valid = iterations <= JACOBIAN_REUSE_ITERATIONS;
            self.last = Some(step);
            return Ok(Attempt::Accepted);
        }
        self.c.stats.rejected_steps += 1;
        self.c.h = h * if err.is_finite() { fac.clamp(0.1, 0.9) } else { 0.1 };
        Ok(Attempt::Rejected)
    }
}

super::one_step_integrator!(Radau5, RadauStep);

#[cfg(test)]
mod tests {
    use super::super::test_problems::{oscillator_error, HeatedBody, Oscillator, Prothero};
    use super::*;

    /// The passive tail solved by its own rows of the Newton matrices (`passive_rows`) keeps
    /// the heated body's linear invariant to rounding at a loose tolerance; integrated from
    /// the last iterate's rates (before 2026-12-22) it was off by Newton's tolerance.
    #[test]
    fn newton_keeps_a_linear_invariant_of_the_passive_integrals() {
        HeatedBody::assert_kept_by::<Radau5<3>>();
    }

    /// The tableau: row sums are the nodes, the simplifying conditions C(3) and B(5) hold
    /// (order 5), γ₀ is an eigenvalue of A, and the embedded weights have order 3.
    #[test]
    fn the_tableau_has_its_orders() {
        let t = tableau();
        for i in 0..3 {
            for k in 1..=3 {
                let lhs: f64 = (0..3).map(|j| t.a[i][j] * t.c[j].powi(k - 1)).sum();
                assert!((lhs - t.c[i].powi(k) / k as f64).abs() < 1e-14, "C({k}) row {i}");
            }
        }
        for k in 1..=5 {
            let lhs: f64 = (0..3).map(|j| t.a[2][j] * t.c[j].powi(k - 1)).sum();
            assert!((lhs - 1.0 / k as f64).abs() < 1e-14, "B({k})");
        }
        let mut m = t.a;
        for i in 0..3 {
            m[i][i] -= t.gamma0;
        }
        assert!(det3(m).abs() < 1e-14, "γ₀ is an eigenvalue: {}", det3(m));
        // T⁻¹·A⁻¹·T is block diagonal: γ, then the rotation-scaling [α β; −β α].
        let ainv = inverse3(t.a);
        let mut lam = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                lam[i][j] = (0..3).map(|k| (0..3).map(|l| t.tinv[i][k] * ainv[k][l] * t.t[l][j]).sum::<f64>()).sum();
            }
        }
        let want = [[t.gamma, 0.0, 0.0], [0.0, t.alpha, t.beta], [0.0, -t.beta, t.alpha]];
        for i in 0..3 {
            for j in 0..3 {
                assert!((lam[i][j] - want[i][j]).abs() < 1e-12, "Λ = {lam:?}");
            }
        }
        assert!((t.gamma * t.gamma0 - 1.0).abs() < 1e-14 && t.beta > 0.0);
        // Applied to y' = 1 (Z_i = c_i·h) and y' = t (Z_i = c_i²h²/2) the estimate vanishes:
        // with f₀ = 1, resp. 0, and h = 1.
        let e1 = t.gamma0 + (0..3).map(|i| t.e[i] * t.c[i]).sum::<f64>();
        let e2: f64 = (0..3).map(|i| t.e[i] * t.c[i] * t.c[i] / 2.0).sum();
        assert!(e1.abs() < 1e-14 && e2.abs() < 1e-14, "{e1} {e2}");
    }

    /// Prothero–Robinson, λ = −1e6: accurate at the step ends with few steps; between them
    /// the collocation polynomial (a cubic through 0, c₁, c₂, 1) is within the interpolation
    /// bound `max|y⁗|/4!·|s(s − c₁)(s − c₂)(s − 1)|·h⁴ ≤ h⁴/24` of cos t, plus the nodes' error.
    #[test]
    fn stiff_problem_with_few_steps() {
        let opts = SolverOptions { rtol: 1e-8, atol: 1e-10, ..crate::scenario::Scenario::default().simulation.solver };
        let mut s = Radau5::new(0.0, [1.0], opts);
        let mut excess: f64 = f64::NEG_INFINITY;
        s.advance(&Prothero, 10.0, |st, te| {
            assert_eq!(te, st.t0 + st.h);
            assert!((st.eval(te)[0] - (st.y0[0] + st.z[2][0])).abs() < 1e-14);
            for k in 1..8 {
                let tt = st.t0 + st.h * k as f64 / 8.0;
                let bound = st.h.powi(4) / 24.0 + 1e-7;
                excess = excess.max((st.eval(tt)[0] - tt.cos()).abs() - bound);
            }
        })
        .unwrap();
        assert!((s.state()[0] - 10f64.cos()).abs() < 1e-8, "{}", s.state()[0] - 10f64.cos());
        assert!(excess <= 0.0, "dense output beyond its bound by {excess}");
        assert!(s.stats().steps < 400, "{:?}", s.stats());
    }

    /// Order 5: the global error on an oscillator falls like N^−5 (between 4 and 6.5).
    #[test]
    fn observed_order_five_on_a_linear_oscillator() {
        let mut pts = vec![];
        for &tol in &[1e-5, 1e-7, 1e-9] {
            let opts = SolverOptions { rtol: tol, atol: tol, ..crate::scenario::Scenario::default().simulation.solver };
            let mut s = Radau5::new(0.0, [1.0, 0.0], opts);
            s.advance(&Oscillator, 20.0, |_, _| {}).unwrap();
            let e = oscillator_error(s.state(), 20.0);
            pts.push((s.stats().steps as f64, e));
        }
        for w in pts.windows(2) {
            let order = -(w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln();
            assert!((4.0..6.5).contains(&order), "order {order}: {pts:?}");
        }
    }
}

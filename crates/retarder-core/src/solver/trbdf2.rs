//! TR-BDF2: a stiff, L-stable, one-step ESDIRK method of order 2 with an embedded order-3
//! estimate (Hosea & Shampine 1996, "Analysis and implementation of TR-BDF2"; MATLAB's
//! `ode23tb`). For the pneumatic levels (spool at ~100 rad/s, pressure-feedback loop,
//! choked/unchoked flow).
//!
//! ```text
//! γ = 2 − √2,  d = γ/2,  w = √2/4
//! c = (0, γ, 1);   A = [0 0 0; d d 0; w w d];   b = (w, w, d)  (stiffly accurate)
//! b̂ = ((1 − w)/3, (3w + 1)/3, d/3)                               (order 3)
//! ```
//! Stage 1 is explicit (FSAL); stages 2 and 3 are solved by simplified Newton with the one
//! iteration matrix `I − d·h·J` (J at the step's start, from the model's `jacobian`, which
//! the pneumatic models give by forward-mode AD). The error estimate is Shampine's filtered
//! `(I − d·h·J)⁻¹·h·Σ(b̂ᵢ − bᵢ)·kᵢ`, bounded for stiff components; the step size follows
//! `h·min(5, max(0.2, 0.9·err^(−1/3)))`. Dense output is the cubic Hermite interpolant on
//! `(yₙ, fₙ, yₙ₊₁, fₙ₊₁)`. Events as in Dormand–Prince ([`super::events`]).
// Index loops over state components read like the maths (y_i, J_ij).
#![allow(clippy::needless_range_loop)]

use super::linalg::{add_passive_coupling, Lu};
use super::stepping::{Attempt, Core, StepMethod};
use super::{OdeSystem, SolverError, SolverOptions, SolverStats, Weights};

const SQRT2: f64 = std::f64::consts::SQRT_2;
const GAMMA: f64 = 2.0 - SQRT2;
const D: f64 = GAMMA / 2.0;
const W: f64 = SQRT2 / 4.0;
const BH1: f64 = (1.0 - W) / 3.0;
const BH2: f64 = (3.0 * W + 1.0) / 3.0;
const BH3: f64 = D / 3.0;
const NEWTON_MAX: usize = 7;
/// Newton stops when its estimated distance to the solution is under this fraction of the
/// tolerance.
const NEWTON_KAPPA: f64 = 0.03;
/// Most Newton iterations per stage with which the Jacobian is kept for the next step.
const JACOBIAN_REUSE_ITERATIONS: usize = 2;

/// The step `h` shortened, if it does not reach the end of what is left of the segment
/// (`rest`), to divide that evenly: `rest/⌈rest/h⌉`. The segment takes no more steps than it
/// would (⌈rest/h⌉ is the fewest steps of at most h), no sliver is left before the segment's
/// stop, and the controller's samples, whose segments are all one sample long, repeat the
/// same few step sizes (0.1 s, 0.05 s, 0.033 s, …), so that a kept Jacobian keeps its
/// factorisation too.
fn evenly(h: f64, rest: f64) -> f64 {
    if rest.is_finite() && h < rest {
        rest / (rest / h * (1.0 - 1e-12)).ceil()
    } else {
        h
    }
}

/// The iteration matrix `M = I − h·d·J` of a system whose trailing `N − na` states are passive
/// (no rate depends on them: J's last columns are zero), solved by blocks:
///
/// ```text
/// M = [ I − hd·J_aa   0 ]      M·x = r:   x_a = (I − hd·J_aa)⁻¹·r_a   (the LU of the leading block)
///     [  −hd·J_pa     I ]                 x_p = r_p + hd·J_pa·x_a
/// ```
/// This is Newton's own matrix, not an approximation of it: the passive states (the energy and
/// heat integrals) are corrected with the active ones, so that every linear invariant `cᵀy` of
/// the system (`cᵀf ≡ 0`, hence `cᵀJ = 0`: the coolant's heat against the heats that feed and
/// cool it) holds after every iteration, converged or not — `cᵀM = cᵀ`, so the iteration
/// `z ← z + M⁻¹·(ψ + hd·f(z) − z)` gives `cᵀz = cᵀψ` (docs/numerics.md).
struct IterationMatrix<'a, const N: usize> {
    lu: &'a Lu<N>,
    jac: &'a [[f64; N]; N],
    na: usize,
    hd: f64,
}

impl<const N: usize> IterationMatrix<'_, N> {
    /// `x = M⁻¹·r`, in the storage of `r`.
    fn solve_in_place(&self, x: &mut [f64; N]) {
        self.lu.solve_in_place(x);
        add_passive_coupling(self.jac, self.na, self.hd, x);
    }
}

/// One accepted step's cubic Hermite interpolant.
#[derive(Debug, Clone, Copy)]
pub struct HermiteStep<const N: usize> {
    /// Start [s].
    pub t0: f64,
    /// Step size [s].
    pub h: f64,
    y0: [f64; N],
    y1: [f64; N],
    f0: [f64; N],
    f1: [f64; N],
}

impl<const N: usize> HermiteStep<N> {
    /// The state at `t ∈ [t0, t0 + h]`.
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = h00 * self.y0[i] + h10 * self.h * self.f0[i] + h01 * self.y1[i] + h11 * self.h * self.f1[i];
        }
        y
    }
}

/// The integrator's state between calls.
#[derive(Debug, Clone)]
pub struct TrBdf2<const N: usize> {
    c: Core<N>,
    /// The last accepted step's interpolant.
    step: HermiteStep<N>,
    /// The Jacobian, kept across accepted steps until a restart (a mode may have changed) or a
    /// Newton failure.
    jac: [[f64; N]; N],
    jac_valid: bool,
    /// The segment's time stop (from `begin`).
    t_stop: f64,
    /// The iteration matrix `I − h·d·J`, factorised in place, for the step size `lu_h` with
    /// the present Jacobian (0: to be factorised).
    lu: Lu<N>,
    lu_h: f64,
    /// Newton's contraction, `θ/(1 − θ)` of the last measured rate θ (1 before any).
    contraction: f64,
    /// Whether the next advance starts after a restart.
    restarted: bool,
    /// Whether the Jacobian was kept across a resumption ([`Self::resume`]) and not renewed
    /// since.
    resumed: bool,
}

impl<const N: usize> TrBdf2<N> {
    /// An integrator at `(t0, y0)`.
    pub fn new(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self {
        Self {
            c: Core::new(t0, y0, opts),
            step: HermiteStep { t0, h: 0.0, y0, y1: y0, f0: [0.0; N], f1: [0.0; N] },
            jac: [[0.0; N]; N],
            jac_valid: false,
            contraction: 1.0,
            restarted: false,
            resumed: false,
            lu: Lu::empty(),
            lu_h: 0.0,
            t_stop: f64::INFINITY,
        }
    }

    /// Restarts at `(t, y)` after a discrete change.
    pub fn restart(&mut self, t: f64, y: [f64; N]) {
        self.c.restart(t, y);
        self.jac_valid = false;
        self.lu_h = 0.0;
        self.restarted = true;
        self.resumed = false;
    }

    /// Restarts after the inputs jumped with the modes unchanged (a controller's sample): as
    /// [`Self::restart`], but the Jacobian and its factorisation are kept until a step fails
    /// its error test (or Newton needs more than two iterations a stage, as always). A
    /// Jacobian is the state's, not the input's: a new coil current moves where the valve
    /// goes, not how its rates depend on where it stands. Renewing it at the first rejection
    /// matters: the filtered error estimate with a stale matrix rejects good steps (kept
    /// regardless, the coach took 59 % more steps). The first step is the one proposed last
    /// (divided evenly into what is left of the sample), not the restart's local estimate: on
    /// the coach's pass 15 % fewer steps and no evaluation for the estimate. A long first step
    /// cannot spoil the diagnostic integrals: Newton corrects them with the states
    /// ([`IterationMatrix`]), so the heat balance holds to rounding.
    pub fn resume(&mut self, t: f64, y: [f64; N]) {
        self.c.restart(t, y);
        self.restarted = true;
        self.resumed = true;
    }

    /// Solves `z = base + h·d·f(t, z)` by simplified Newton from `z`; returns `(z, k)` with
    /// `k = f(t, z)` recovered from the relation, or `None` if it does not converge.
    ///
    /// Converged when the estimated distance to the solution, `θ/(1−θ)·‖Δz‖` with θ the
    /// contraction rate, is under κ = 0.03 of the tolerance (Hairer & Wanner, *Solving ODEs
    /// II*, §IV.8). The first iteration has no rate of its own: it uses the last one measured,
    /// `contraction`, raised to 0.8 so that it drifts towards 1 and is measured again.
    #[allow(clippy::too_many_arguments)]
    fn newton<S: OdeSystem<N>>(
        stats: &mut SolverStats,
        contraction: &mut f64,
        sys: &S,
        w: &Weights<N>,
        m: &IterationMatrix<N>,
        t: f64,
        base: &[f64; N],
        mut z: [f64; N],
        hd: f64,
    ) -> Option<([f64; N], [f64; N], usize)> {
        let mut last = f64::INFINITY;
        for it in 0..NEWTON_MAX {
            let mut dz = [0.0; N];
            sys.rhs(t, &z, &mut dz);
            stats.rhs_evaluations += 1;
            stats.newton_iterations += 1;
            // The residual, then (in its storage) the correction.
            for i in 0..N {
                dz[i] = base[i] + hd * dz[i] - z[i];
            }
            m.solve_in_place(&mut dz);
            for i in 0..N {
                z[i] += dz[i];
            }
            if !z.iter().all(|v| v.is_finite()) {
                return None;
            }
            let n = w.norm(&dz, &z, &z);
            let eta = if it == 0 {
                // The last contraction's estimate, needed only if not converged already.
                if n < 1e-3 {
                    0.0
                } else {
                    contraction.max(f64::EPSILON).powf(0.8)
                }
            } else {
                let rate = n / last;
                if rate >= 1.0 {
                    return None;
                }
                *contraction = rate / (1.0 - rate);
                *contraction
            };
            if n < 1e-3 || eta * n < NEWTON_KAPPA {
                let mut k = [0.0; N];
                for i in 0..N {
                    k[i] = (z[i] - base[i]) / hd;
                }
                return Some((z, k, it + 1));
            }
            last = n;
        }
        None
    }
}

impl<const N: usize> TrBdf2<N> {
    /// A stage's Newton iteration did not converge: a quarter of the step, a fresh Jacobian.
    fn newton_failed(&mut self, h: f64) -> Attempt {
        self.c.stats.newton_failures += 1;
        self.c.stats.rejected_steps += 1;
        self.c.h = h * 0.25;
        self.jac_valid = false;
        Attempt::Rejected
    }
}

impl<const N: usize> StepMethod<N> for TrBdf2<N> {
    type Step = HermiteStep<N>;

    fn core(&mut self) -> &mut Core<N> {
        &mut self.c
    }

    fn accepted(&mut self) -> (&mut Core<N>, &HermiteStep<N>) {
        (&mut self.c, &self.step)
    }

    fn begin<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, t_stop: f64) {
        // A resumed sample goes on with the step proposed last; a restart estimates it afresh.
        self.c.implicit_begin(sys, w, t_stop, 0.01, 2, self.restarted && !self.resumed);
        self.restarted = false;
        self.t_stop = t_stop;
    }

    fn attempt<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, h: f64, ne: usize) -> Result<Attempt, SolverError> {
        let (t, y, k1) = (self.c.t, self.c.y, self.c.f);
        let h = evenly(h, self.t_stop - t);
        if !self.jac_valid {
            sys.jacobian(t, &y, &mut self.jac);
            self.c.stats.jacobian_evaluations += 1;
            self.jac_valid = true;
            self.lu_h = 0.0;
        }
        let hd = h * D;
        let na = N - sys.passive_tail().min(N);
        // The factorisation of a step size within 1e-9 of this one serves (the segments'
        // lengths, `t_stop − t`, differ in their last bits from one sample to the next).
        let close = |a: f64| (a - h).abs() <= 1e-9 * h;
        if !close(self.lu_h) {
            let jac = &self.jac;
            self.c.stats.lu_decompositions += 1;
            if !self.lu.factor_shifted(na, 1.0, hd, jac) {
                self.lu_h = 0.0;
                self.c.stats.rejected_steps += 1;
                self.c.h = h * 0.25;
                return Ok(Attempt::Rejected);
            }
            self.lu_h = h;
        }
        let lu = &self.lu;
        let m = IterationMatrix { lu, jac: &self.jac, na, hd };
        // Stage 2 (trapezoidal rule to t + γh).
        let mut base2 = y;
        let mut guess2 = y;
        for i in 0..N {
            base2[i] += hd * k1[i];
            guess2[i] += GAMMA * h * k1[i];
        }
        let Some((_, k2, it2)) =
            Self::newton(&mut self.c.stats, &mut self.contraction, sys, w, &m, t + GAMMA * h, &base2, guess2, hd)
        else {
            return Ok(self.newton_failed(h));
        };
        // Stage 3 (BDF2 to t + h).
        let mut base3 = y;
        let mut guess3 = y;
        for i in 0..N {
            base3[i] += h * W * (k1[i] + k2[i]);
            guess3[i] += h * (W * k1[i] + (W + D) * k2[i]);
        }
        let Some((y_new, k3, it3)) =
            Self::newton(&mut self.c.stats, &mut self.contraction, sys, w, &m, t + h, &base3, guess3, hd)
        else {
            return Ok(self.newton_failed(h));
        };
        let mut est = [0.0; N];
        for i in 0..N {
            est[i] = h * ((BH1 - W) * k1[i] + (BH2 - W) * k2[i] + (BH3 - D) * k3[i]);
        }
        let filtered = lu.solve(&est);
        let err = w.norm(&filtered, &y, &y_new);
        let fac = if err > 0.0 { 0.9 * err.powf(-1.0 / 3.0) } else { 5.0 };
        if err <= 1.0 && err.is_finite() {
            self.c.stats.steps += 1;
            // The stage derivative k3 solves the implicit relation; re-evaluate f at
            // y_new for the next step's explicit stage and the interpolant.
            sys.rhs_and_events(t + h, &y_new, &mut self.c.f_new, &mut self.c.g1[..ne]);
            self.c.stats.rhs_evaluations += 1;
            self.step = HermiteStep { t0: t, h, y0: y, y1: y_new, f0: k1, f1: self.c.f_new };
            self.c.y_new = y_new;
            self.c.t_new = t + h;
            let ratio = fac.clamp(0.2, 5.0);
            // Keep h (and its factorisation) for a modest proposed growth.
            let h_next = if (1.0..1.2).contains(&ratio) { h } else { h * ratio };
            self.c.h = if h < self.c.h { h_next.max(self.c.h) } else { h_next };
            // Keep the Jacobian while Newton converges fast with it (at most two
            // iterations a stage); a slower convergence asks for a fresh one.
            self.jac_valid = it2.max(it3) <= JACOBIAN_REUSE_ITERATIONS;
            if !self.jac_valid {
                self.resumed = false;
            }
            return Ok(Attempt::Accepted);
        }
        self.c.stats.rejected_steps += 1;
        self.c.h = h * if err.is_finite() { fac.clamp(0.1, 0.9) } else { 0.1 };
        if self.resumed {
            // A Jacobian kept across a sample: renewed once the error test fails with it.
            self.jac_valid = false;
            self.resumed = false;
        }
        Ok(Attempt::Rejected)
    }
}

super::one_step_integrator!(TrBdf2, HermiteStep);

#[cfg(test)]
mod tests {
    use super::super::test_problems::{oscillator_error, HeatedBody, Oscillator, Prothero};
    use super::*;

    #[test]
    fn stiff_problem_with_few_steps() {
        let opts = SolverOptions { rtol: 1e-6, atol: 1e-8, ..crate::scenario::Scenario::default().simulation.solver };
        let mut s = TrBdf2::new(0.0, [1.0], opts);
        let mut worst: f64 = 0.0;
        s.advance(&Prothero, 10.0, |st, te| {
            worst = worst.max((st.eval(te)[0] - te.cos()).abs());
        })
        .unwrap();
        assert!((s.state()[0] - 10f64.cos()).abs() < 1e-5);
        assert!(worst < 1e-5, "{worst}");
        assert!(s.stats().steps < 2000, "{:?}", s.stats());
    }

    /// A first-order lag `y' = (u − y)/τ`, τ = 10 ms, whose input u is held and changed at
    /// samples every 0.1 s (as a controller's current is).
    struct SampledLag {
        u: f64,
    }

    impl OdeSystem<1> for SampledLag {
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = (self.u - y[0]) / 0.01;
        }
    }

    /// After each sample the step kept from the quiet end of the last one would be ten times
    /// too long for the new transient; the restart's local estimate starts short enough that
    /// the samples cost few rejected steps, and the response stays exact:
    /// `y(t_k + s) = u + (y_k − u)·e^(−s/τ)`.
    #[test]
    fn restarts_after_an_input_jump_start_short() {
        let opts = SolverOptions { rtol: 1e-6, atol: 1e-8, ..crate::scenario::Scenario::default().simulation.solver };
        let mut sys = SampledLag { u: 0.0 };
        let mut s = TrBdf2::new(0.0, [0.0], opts);
        let (mut y_exact, samples) = (0.0f64, 50);
        for k in 0..samples {
            sys.u = if k % 2 == 0 { 1.0 } else { 0.2 };
            s.restart(s.time(), *s.state());
            s.advance(&sys, 0.1 * (k + 1) as f64, |_, _| {}).unwrap();
            y_exact = sys.u + (y_exact - sys.u) * (-0.1f64 / 0.01).exp();
            assert!((s.state()[0] - y_exact).abs() < 2e-5, "sample {k}: {} vs {y_exact}", s.state()[0]);
        }
        // With the kept step, two rejections a sample (98 here: its error ~10³ times the
        // tolerance, then ~10²); with the restart's estimate about one (49).
        assert!(s.stats().rejected_steps < samples + samples / 4, "{:?}", s.stats());
    }

    /// The lag's samples resumed (the input jumps, the modes do not). Its Jacobian, −1/τ, does
    /// not depend on the input: resumed, the one formed first serves until a step fails its
    /// error test, then it is formed again (at most 1 + the rejections); restarted, one is
    /// formed every sample. With small jumps (1e-7, no step rejected) that is 1 against 50;
    /// with the large ones (0.8) every sample's first step is rejected, and the kept matrix
    /// is renewed there. The response `y(t_k + s) = u + (y_k − u)·e^(−s/τ)` is exact either way.
    #[test]
    fn resuming_keeps_the_jacobian_until_a_step_is_rejected() {
        let opts = SolverOptions { rtol: 1e-6, atol: 1e-8, ..crate::scenario::Scenario::default().simulation.solver };
        let run = |resume: bool, low: f64| {
            let mut sys = SampledLag { u: 1.0 };
            let mut s = TrBdf2::new(0.0, [1.0], opts);
            let (mut y_exact, samples) = (1.0f64, 50);
            for k in 0..samples {
                sys.u = if k % 2 == 0 { 1.0 } else { low };
                if resume {
                    s.resume(s.time(), *s.state());
                } else {
                    s.restart(s.time(), *s.state());
                }
                s.advance(&sys, 0.1 * (k + 1) as f64, |_, _| {}).unwrap();
                y_exact = sys.u + (y_exact - sys.u) * (-0.1f64 / 0.01).exp();
                // 2e-5 of the jump, and one unit of the error weight (atol + rtol·|y|, |y| ≈ 1):
                // resumed, a sample of small jumps is one step of 0.1 s, accurate to that.
                let tolerance = 2e-5 * (1.0 - low) + opts.atol + opts.rtol;
                assert!((s.state()[0] - y_exact).abs() < tolerance, "sample {k}: {} vs {y_exact}", s.state()[0]);
            }
            s.stats()
        };
        let (resumed, restarted) = (run(true, 1.0 - 1e-7), run(false, 1.0 - 1e-7));
        assert_eq!((resumed.rejected_steps, resumed.jacobian_evaluations), (0, 1), "{resumed:?}");
        assert_eq!(restarted.jacobian_evaluations, 50, "{restarted:?}");
        let large = run(true, 0.2);
        assert!(large.jacobian_evaluations <= 1 + large.rejected_steps, "{large:?}");
    }

    /// A step that does not reach the stop divides what is left evenly: 0.1 s left and a step
    /// of 0.09 s make two of 0.05 (not 0.09 and a sliver of 0.01), 0.04 s three of 0.0333;
    /// never longer than the step asked for, never more steps than ⌈rest/h⌉; a step that
    /// reaches the stop, or an unbounded segment, is left as it is.
    #[test]
    fn a_segment_is_divided_evenly() {
        assert_eq!(evenly(0.09, 0.1), 0.05);
        assert!((evenly(0.04, 0.1) - 0.1 / 3.0).abs() < 1e-15);
        assert_eq!(evenly(0.1, 0.1), 0.1);
        assert_eq!(evenly(0.3, 0.1), 0.3);
        assert_eq!(evenly(0.3, f64::INFINITY), 0.3);
        for k in 1..1000 {
            let (h, rest) = (1e-4 * f64::from(k), 0.1);
            let e = evenly(h, rest);
            let n = (rest / e).round();
            assert!(e <= h && (n * e - rest).abs() < 1e-12 && n <= (rest / h).ceil(), "{h}: {e}");
        }
    }

    /// Newton's matrix solved by blocks keeps the heated body's linear invariant
    /// ([`HeatedBody`]) to rounding at a loose tolerance; without the passive states' coupling
    /// `hd·J_pa·x_a` it is off by 9e-6 at rtol 1e-3.
    #[test]
    fn newton_keeps_a_linear_invariant_of_the_passive_integrals() {
        HeatedBody::assert_kept_by::<TrBdf2<3>>();
    }

    /// Order 2: measured against the number of steps N, the global error falls like N^−2.
    #[test]
    fn observed_order_two_on_a_linear_oscillator() {
        let mut pts = vec![];
        for &tol in &[1e-4, 1e-6, 1e-8] {
            let opts = SolverOptions { rtol: tol, atol: tol, ..crate::scenario::Scenario::default().simulation.solver };
            let mut s = TrBdf2::new(0.0, [1.0, 0.0], opts);
            s.advance(&Oscillator, 10.0, |_, _| {}).unwrap();
            let e = oscillator_error(s.state(), 10.0);
            pts.push((s.stats().steps as f64, e));
        }
        for w in pts.windows(2) {
            let order = -(w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln();
            assert!((1.6..3.2).contains(&order), "order {order}: {pts:?}");
        }
    }
}

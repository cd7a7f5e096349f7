//! Dormand–Prince 5(4) with dense output and event location.
//!
//! Butcher tableau of Dormand & Prince (1980), error estimate `y₅ − y₄`, step control
//! `h_new = h·min(5, max(0.1, 0.9·err^(−0.17)·err_old^(0.04)))` (Hairer's PI controller,
//! β = 0.04), `err = ‖(y₅ − y₄)/(atol + rtol·max(|y_n|, |y_{n+1}|))‖_RMS`. Dense output is
//! Hairer's 4th-order continuous extension (`CONTD5` in `dopri5.f`):
//!
//! ```text
//! y(t_n + θh) = r₁ + θ·(r₂ + (1−θ)·(r₃ + θ·(r₄ + (1−θ)·r₅)))
//! ```
//! Events: after each accepted step the event functions are compared with their values at
//! the step's start; a crossing is located on the dense output by the Illinois variant of
//! regula falsi to ~1e-12 s, and the step is cut there (the returned time lies just *after*
//! the crossing, so the event function already has its new sign).

use super::events::Fired;
use super::stepping::{Attempt, Core, StepMethod};
use super::{OdeSystem, SolverError, SolverOptions, SolverStats, Weights};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const FAC_MIN: f64 = 0.2; // h may grow at most 5×
const FAC_MAX: f64 = 10.0; // and shrink at most 10× per step
/// The PI controller's memory never falls below this error (Hairer's `FACOLD` floor).
const ERR_OLD_MIN: f64 = 1e-4;
/// ln [`ERR_OLD_MIN`].
const ERR_OLD_MIN_LN: f64 = -9.210340371976182;

/// One accepted step's interpolant on `[t0, t0 + h]`.
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<const N: usize> {
    /// Start of the step [s].
    pub t0: f64,
    /// Step size [s].
    pub h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> DenseStep<N> {
    /// The interpolated state at `t ∈ [t0, t0 + h]`.
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; N] {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let mut y = [0.0; N];
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = self.r[0][i] + th * (self.r[1][i] + th1 * (self.r[2][i] + th * (self.r[3][i] + th1 * self.r[4][i])));
        }
        y
    }
}

/// How [`Dopri5::advance`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The stop time was reached.
    Reached,
    /// Events occurred (several when they coincide, earliest first); the integrator stands
    /// just after the earliest.
    Events(Fired),
    /// `on_step` asked to pause after an accepted step short of `t_stop`.
    Paused,
}

/// The integrator's state between calls.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    c: Core<N>,
    /// The last accepted step's interpolant.
    step: DenseStep<N>,
    /// ln of the previous accepted step's error (at least 1e-4): the PI controller's memory.
    ln_err_old: f64,
    /// Whether the last attempt was rejected (the next accepted step may not grow).
    rejected_last: bool,
}

fn axpy<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (c, k) in terms {
        let hc = h * c;
        for i in 0..N {
            out[i] += hc * k[i];
        }
    }
    out
}

impl<const N: usize> Dopri5<N> {
    /// An integrator at `(t0, y0)`.
    pub fn new(t0: f64, y0: [f64; N], opts: SolverOptions) -> Self {
        Self {
            c: Core::new(t0, y0, opts),
            step: DenseStep { t0, h: 0.0, r: [[0.0; N]; 5] },
            ln_err_old: ERR_OLD_MIN_LN,
            rejected_last: false,
        }
    }

    /// Restarts after the inputs jumped: as [`Self::restart`].
    pub fn resume(&mut self, t: f64, y: [f64; N]) {
        self.restart(t, y);
    }

    /// Restarts at `(t, y)` after a discrete change: the stored derivative is dropped, the
    /// step size is kept.
    pub fn restart(&mut self, t: f64, y: [f64; N]) {
        self.c.restart(t, y);
    }

    /// Hairer's starting step (`HINIT`).
    fn initial_step<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, span: f64) -> f64 {
        let c = &mut self.c;
        let d0 = w.norm(&c.y, &c.y, &c.y);
        let d1 = w.norm(&c.f, &c.y, &c.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        let h0 = h0.min(span).min(c.opts.max_step);
        let y1 = axpy(&c.y, h0, &[(1.0, &c.f)]);
        let mut f1 = [0.0; N];
        sys.rhs(c.t + h0, &y1, &mut f1);
        c.stats.rhs_evaluations += 1;
        let mut df = [0.0; N];
        for i in 0..N {
            df[i] = f1[i] - c.f[i];
        }
        let d2 = w.norm(&df, &c.y, &c.y) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dm).powf(0.2) };
        (100.0 * h0).min(h1).min(c.opts.max_step)
    }
}

impl<const N: usize> StepMethod<N> for Dopri5<N> {
    type Step = DenseStep<N>;

    fn core(&mut self) -> &mut Core<N> {
        &mut self.c
    }

    fn accepted(&mut self) -> (&mut Core<N>, &DenseStep<N>) {
        (&mut self.c, &self.step)
    }

    fn begin<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, t_stop: f64) {
        if self.c.h <= 0.0 {
            self.c.h = self.initial_step(sys, w, t_stop - self.c.t);
        }
        self.rejected_last = false;
    }

    fn attempt<S: OdeSystem<N>>(&mut self, sys: &S, w: &Weights<N>, h: f64, ne: usize) -> Result<Attempt, SolverError> {
        let c = &mut self.c;
        let t = c.t;
        let y = &c.y;
        let k1 = &c.f;
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut k5 = [0.0; N];
        let mut k6 = [0.0; N];
        sys.rhs(t + C2 * h, &axpy(y, h, &[(A21, k1)]), &mut k2);
        sys.rhs(t + C3 * h, &axpy(y, h, &[(A31, k1), (A32, &k2)]), &mut k3);
        sys.rhs(t + C4 * h, &axpy(y, h, &[(A41, k1), (A42, &k2), (A43, &k3)]), &mut k4);
        sys.rhs(t + C5 * h, &axpy(y, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]), &mut k5);
        let t_new = t + h;
        sys.rhs(t_new, &axpy(y, h, &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]), &mut k6);
        c.y_new = axpy(y, h, &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let y_new = &c.y_new;
        sys.rhs(t_new, y_new, &mut c.f_new);
        let k7 = &c.f_new;
        c.stats.rhs_evaluations += 6;
        let mut e = [0.0; N];
        for i in 0..N {
            e[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let err = w.norm(&e, y, y_new);
        if !err.is_finite() {
            // A stage left the domain of the model (NaN): retry much smaller.
            c.stats.rejected_steps += 1;
            c.h = h * 0.1;
            self.rejected_last = true;
            if c.h < 16.0 * f64::EPSILON * t.abs().max(1.0) {
                let state = super::NamedState::new(&c.y, sys.state_names());
                return Err(SolverError::NonFinite { time_s: t, state, rates: vec![] });
            }
            return Ok(Attempt::Rejected);
        }
        // err^EXPO1 / err_old^BETA as one exponential of logarithms (ln err is kept for
        // the next step): a step costs one ln and one exp, not two pow.
        let ln_err = err.ln();
        if err > 1.0 {
            c.stats.rejected_steps += 1;
            c.h = h / ((EXPO1 * ln_err).exp() / SAFETY).min(1.0 / FAC_MIN);
            self.rejected_last = true;
            return Ok(Attempt::Rejected);
        }
        let fac = ((EXPO1 * ln_err - BETA * self.ln_err_old).exp() / SAFETY).clamp(FAC_MIN, FAC_MAX);
        let mut h_next = h / fac;
        if self.rejected_last {
            h_next = h_next.min(h);
        }
        self.ln_err_old = if err >= ERR_OLD_MIN { ln_err } else { ERR_OLD_MIN_LN };
        c.stats.steps += 1;
        let step = &mut self.step;
        (step.t0, step.h) = (t, h);
        let r = &mut step.r;
        for i in 0..N {
            let ydiff = y_new[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            r[0][i] = y[i];
            r[1][i] = ydiff;
            r[2][i] = bspl;
            r[3][i] = ydiff - h * k7[i] - bspl;
            r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        // Do not let a step that only had to reach t_stop shrink the next one.
        if h < c.h {
            h_next = h_next.max(c.h);
        }
        c.h = h_next;
        sys.events(t_new, &c.y_new, &mut c.g1[..ne]);
        c.t_new = t_new;
        self.rejected_last = false;
        Ok(Attempt::Accepted)
    }
}

super::one_step_integrator!(Dopri5, DenseStep);

#[cfg(test)]
mod tests {
    use super::super::Direction;
    use super::*;

    /// y' = −y, y(0) = 1 → y = e^{−t}.
    struct Decay;
    impl OdeSystem<1> for Decay {
        fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = -y[0];
        }
    }

    /// Harmonic oscillator x'' = −x, x(0) = 1, x'(0) = 0 → x = cos t; event at x = 0 falling.
    struct Oscillator;
    impl OdeSystem<2> for Oscillator {
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&self, _t: f64, y: &[f64; 2], g: &mut [f64]) {
            g[0] = y[0];
        }
        fn event_direction(&self, _i: usize) -> Direction {
            Direction::Falling
        }
    }

    fn opts(rtol: f64) -> SolverOptions {
        SolverOptions { rtol, atol: rtol * 1e-3, ..crate::scenario::Scenario::default().simulation.solver }
    }

    #[test]
    fn controller_memory_floor_is_its_logarithm() {
        assert_eq!(ERR_OLD_MIN_LN, ERR_OLD_MIN.ln());
    }

    #[test]
    fn exponential_decay_to_tolerance() {
        for &rtol in &[1e-4, 1e-6, 1e-8, 1e-10] {
            let mut s = Dopri5::new(0.0, [1.0], opts(rtol));
            assert_eq!(s.advance(&Decay, 10.0, |_, _| {}).unwrap(), Outcome::Reached);
            let exact = (-10.0_f64).exp();
            let rel = (s.state()[0] - exact).abs() / exact;
            // Global error of a tolerance-controlled method stays within a modest multiple
            // of rtol over 10 time constants.
            assert!(rel < 50.0 * rtol, "rtol {rtol}: rel err {rel}");
            assert_eq!(s.time(), 10.0);
        }
    }

    #[test]
    fn global_error_falls_with_order_five() {
        // Fixed-ratio tolerance sweep: error ∝ rtol^(5/5)... for an order-p method with
        // local error control (error per step) the global error scales like tol^(p/(p+1))
        // in the step size; measured against the step count N the error falls like N^−5.
        let mut pts = vec![];
        for &rtol in &[1e-5, 1e-7, 1e-9] {
            let mut s = Dopri5::new(0.0, [1.0, 0.0], opts(rtol));
            s.advance(&NoEventOscillator, 20.0, |_, _| {}).unwrap();
            let err = ((s.state()[0] - 20.0_f64.cos()).powi(2) + (s.state()[1] + 20.0_f64.sin()).powi(2)).sqrt();
            pts.push((s.stats().steps as f64, err));
        }
        for w in pts.windows(2) {
            let order = -(w[1].1 / w[0].1).ln() / (w[1].0 / w[0].0).ln();
            assert!(order > 4.0 && order < 6.5, "observed order {order} from {pts:?}");
        }
    }

    struct NoEventOscillator;
    impl OdeSystem<2> for NoEventOscillator {
        fn rhs(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            Oscillator.rhs(t, y, dy)
        }
    }

    #[test]
    fn dense_output_is_accurate_between_steps() {
        let mut s = Dopri5::new(0.0, [1.0, 0.0], opts(1e-9));
        let mut worst: f64 = 0.0;
        s.advance(&NoEventOscillator, 6.0, |d, te| {
            for k in 1..10 {
                let t = d.t0 + (te - d.t0) * k as f64 / 10.0;
                worst = worst.max((d.eval(t)[0] - t.cos()).abs());
            }
        })
        .unwrap();
        assert!(worst < 1e-7, "dense output error {worst}");
    }

    #[test]
    fn event_located_at_pi_over_two() {
        let mut s = Dopri5::new(0.0, [1.0, 0.0], opts(1e-10));
        let out = s.advance(&Oscillator, 10.0, |_, _| {}).unwrap();
        assert_eq!(out, Outcome::Events(Fired::one(0)));
        assert!((s.time() - std::f64::consts::FRAC_PI_2).abs() < 1e-9, "t = {}", s.time());
        assert!(s.state()[0] <= 0.0);
        // Restarting continues to the next falling crossing, at 5π/2 (the rising one at 3π/2
        // does not count).
        let (t, y) = (s.time(), *s.state());
        s.restart(t, y);
        assert_eq!(s.advance(&Oscillator, 10.0, |_, _| {}).unwrap(), Outcome::Events(Fired::one(0)));
        assert!((s.time() - 2.5 * std::f64::consts::PI).abs() < 1e-8, "t = {}", s.time());
    }

    /// An RHS that turns NaN beyond t = 1 must give a typed error, never NaN in the state.
    struct Blowup;
    impl OdeSystem<1> for Blowup {
        fn state_names(&self) -> &[&'static str] {
            &["speed_m_s"]
        }
        fn rhs(&self, t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = if t > 1.0 { f64::NAN } else { 1.0 };
        }
    }

    #[test]
    fn non_finite_rhs_is_a_typed_error() {
        let mut s = Dopri5::new(0.0, [0.0], opts(1e-6));
        let e = s.advance(&Blowup, 2.0, |_, _| {}).unwrap_err();
        assert!(e.to_string().contains("state: speed_m_s = "), "{e}");
        match e {
            SolverError::NonFinite { time_s, state, .. } => {
                assert!(time_s <= 1.0 + 1e-9 && state.values[0].is_finite());
                assert_eq!(state.names, vec!["speed_m_s"]);
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}

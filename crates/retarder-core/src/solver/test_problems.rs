//! Problems with known solutions shared by the integrators' tests.

use super::OdeSystem;

/// The Prothero–Robinson problem `y' = λ(y − cos t) − sin t`, y(0) = 1, exact y = cos t, with
/// λ = −1e6: stiff; an explicit method would need h < 3e-6.
pub struct Prothero;

impl OdeSystem<1> for Prothero {
    fn rhs(&self, t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = -1e6 * (y[0] - t.cos()) - t.sin();
    }
}

/// The harmonic oscillator `y₀' = y₁, y₁' = −y₀` from (1, 0): exact (cos t, −sin t).
pub struct Oscillator;

impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

/// The distance of `y` from the oscillator's exact state at `t`.
pub fn oscillator_error(y: &[f64; 2], t: f64) -> f64 {
    ((y[0] - t.cos()).powi(2) + (y[1] + t.sin()).powi(2)).sqrt()
}

/// A body of heat capacity C heated by `q_in = P·(1 + ½·sin t)·(1 − T/T_max)` and cooled by
/// `q_out = k·(T − T_a)^1.3` (a radiator's law), with the two heats integrated as passive
/// states. `C·(T − T₀) − E_in + E_out` is a linear invariant (`cᵀf ≡ 0`): an implicit method
/// whose Newton iterations solve the passive rows of their own matrix keeps it after every
/// iteration, so it holds to rounding (1e-12 of the heat moved) even at a loose tolerance whose
/// iterations stop far from convergence.
pub struct HeatedBody;

/// The body's heat capacity [J/K].
const C_J_K: f64 = 2.0e5;

impl HeatedBody {
    /// At ambient temperature, nothing heated yet.
    pub const START: [f64; 3] = [20.0, 0.0, 0.0];

    /// Asserts that integrator `I` keeps the invariant to 1e-12 of the heat moved over 200 s at
    /// tolerances 1e-3 and 1e-6.
    pub fn assert_kept_by<I: super::Integrator<3>>() {
        for tol in [1e-3, 1e-6] {
            let opts = super::SolverOptions {
                method: super::Method::Auto,
                rtol: tol,
                atol: tol,
                max_step: f64::INFINITY,
                max_steps: 1_000_000,
            };
            let worst = Self::worst_imbalance(&mut I::start(0.0, Self::START, opts), 200.0);
            assert!(worst < 1e-12, "tolerance {tol}: {worst:e}");
        }
    }

    /// Integrates to `t_end` and returns the largest `|C·(T − T₀) − E_in + E_out|` on the
    /// accepted steps' interpolants, over the heat moved in at the end; checks that the body
    /// warmed and cooled.
    pub fn worst_imbalance<I: super::Integrator<3>>(s: &mut I, t_end: f64) -> f64 {
        use super::Interpolant;
        let mut worst: f64 = 0.0;
        s.step_to(&HeatedBody, t_end, |st, te| {
            let y = st.eval(te);
            worst = worst.max((C_J_K * (y[0] - 20.0) - y[1] + y[2]).abs());
        })
        .unwrap();
        let y = s.current();
        assert!(y[0] > 100.0 && y[2] > 0.3 * y[1], "the body warmed and cooled: {y:?}");
        worst.max((C_J_K * (y[0] - 20.0) - y[1] + y[2]).abs()) / y[1]
    }
}

impl OdeSystem<3> for HeatedBody {
    fn rhs(&self, t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        let q_in = 4.0e5 * (1.0 + 0.5 * t.sin()) * (1.0 - y[0] / 400.0);
        let q_out = 900.0 * (y[0] - 20.0).max(0.0).powf(1.3);
        dy[0] = (q_in - q_out) / C_J_K;
        dy[1] = q_in;
        dy[2] = q_out;
    }
    fn passive_tail(&self) -> usize {
        2
    }
    fn atol_scale(&self) -> [f64; 3] {
        [1.0, f64::INFINITY, f64::INFINITY]
    }
}

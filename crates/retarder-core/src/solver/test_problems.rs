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

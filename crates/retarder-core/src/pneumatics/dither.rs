//! The coil driver's **dither** (docs/physics.md §4, "Dither"): a small oscillation
//! `i_d·sin(2π·f_d·t)` superimposed on the coil current, as proportional-valve drivers do
//! (a PWM carrier or a superimposed sine), to break the spool's stiction.
//!
//! **Resolved**: the current the coil sees is `i(t) + i_d·sin(2π·f_d·t)` and the spool's
//! Karnopp friction sticks and slips within each period (valve and brake levels).
//!
//! **Averaged**: at the dither's frequency the spool's response is that of eq 19 with the
//! friction replaced by its first harmonic (its describing function, an equivalent damping
//! `4F_c/(π·V_d)`): a force `F_d = K_fc·i_d/√(1 + (ω_d·τ_c)²)` (the coil's lag filters it)
//! and a velocity amplitude `V_d` with
//!
//! ```text
//! V_d²·X² + (c_s·V_d + 4F_c/π)² = F_d²,     X = M_s·ω_d − 2k_s/ω_d,   ω_d = 2π·f_d
//! ```
//! The slow motion `v` then sees the relative velocity `v + V_d·cos(ω_d·t)`, and the Coulomb
//! friction averaged over one period is
//!
//! ```text
//! F̄(v) = F_c·(2/π)·asin(v/V_d)   for |v| < V_d,      F_c·sign(v) beyond
//! ```
//! (the fraction of the period during which the relative velocity is negative is
//! `acos(v/V_d)/π`). Near rest this is a viscous damping `2F_c/(π·V_d)`: the spool no longer
//! sticks, and the friction's part of the valve's static hysteresis, `±F_c/A_fb` of the
//! regulated pressure, is gone (the overlap's part, `±2k_s·x_o/A_fb` with the ports closed
//! over `|x| ≤ x_o`, stays: the dither's position ripple is microns). The argument holds while
//! the dither keeps the spool sliding through each period (`F_d > 4F_c/π`, below which the
//! spool sticks as without it; checked against the resolved dither: the default valve's
//! `F_d = 7·F_c` within 0.3 kPa at every level of the static staircase, `2.3·F_c` within half
//! the friction's band; the parameters warn below `3·F_c`) and its period is short against the spool's own
//! time scales (`ω_d` above the spool's natural frequency `√(2k_s/M_s)` and its damping rate
//! `c_s/M_s`, by a factor of 5 at least), so that the slow state hardly moves within a period.
//! The parameters warn where it does not hold (`valve.dither_*`).

use serde::Serialize;

/// How the dither is modelled (`valve.dither_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DitherModel {
    /// By its averaged effect on the spool's friction.
    #[default]
    Averaged,
    /// Explicitly, resolved in time (valve and brake levels).
    Resolved,
}

/// The coil driver's dither (`valve.dither_*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Dither {
    /// Amplitude of the superimposed current i_d [A]; 0 = no dither
    /// (`valve.dither_amplitude_a`).
    pub amplitude_a: f64,
    /// Its frequency f_d [Hz] (`valve.dither_frequency_hz`).
    pub frequency_hz: f64,
    /// Averaged or resolved (`valve.dither_model`).
    pub model: DitherModel,
}

impl Dither {
    /// No dither.
    pub const OFF: Dither = Dither { amplitude_a: 0.0, frequency_hz: 200.0, model: DitherModel::Averaged };

    /// Whether a dither is applied.
    pub fn on(&self) -> bool {
        self.amplitude_a > 0.0
    }

    /// Angular frequency ω_d [rad/s].
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency_hz
    }

    /// The superimposed current at time `t` [A] (resolved model; 0 otherwise).
    pub fn current_at(&self, t: f64) -> f64 {
        if self.on() && self.model == DitherModel::Resolved {
            self.amplitude_a * (self.omega() * t).sin()
        } else {
            0.0
        }
    }
}

/// The spool's averaged Coulomb friction `F̄(v)` under a dither of velocity amplitude `v_d`
/// (module doc), for any number type.
pub fn averaged_friction<D: crate::real::Real>(v: D, f_c: f64, v_d: f64) -> D {
    let u = v * (1.0 / v_d);
    let ur = u.re();
    if ur >= 1.0 {
        D::from(f_c)
    } else if ur <= -1.0 {
        D::from(-f_c)
    } else {
        u.asin() * (f_c * 2.0 / std::f64::consts::PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The average over one period of `F_c·sign(v + V_d·cos θ)`, by quadrature, against the
    /// closed form.
    #[test]
    fn the_averaged_friction_is_the_mean_over_a_period() {
        let (f_c, v_d) = (0.02, 5e-3);
        for v in [-7e-3, -4e-3, -1e-3, 0.0, 2e-4, 2.5e-3, 4.9e-3, 6e-3] {
            let n = 200_000;
            let mean: f64 = (0..n)
                .map(|k| {
                    let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / n as f64;
                    f_c * (v + v_d * th.cos()).signum()
                })
                .sum::<f64>()
                / n as f64;
            let closed: f64 = averaged_friction(v, f_c, v_d);
            assert!((mean - closed).abs() < 1e-5 * f_c, "v = {v}: {mean} against {closed}");
        }
    }
}

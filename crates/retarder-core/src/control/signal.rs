//! Signals of time: constant, step, ramp, sine, table (docs/physics.md §6, §10).
//!
//! A signal's kinks and jumps are listed by [`Signal::breakpoints`] so that the simulation
//! stops the integrator there instead of stepping over a discontinuity.

use serde::Serialize;

/// A scalar function of time.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// A constant value.
    Constant(f64),
    /// `before` for `t < time_s`, `after` from `time_s` on.
    Step {
        /// Switching time [s].
        time_s: f64,
        /// Value before the step.
        before: f64,
        /// Value from the step on.
        after: f64,
    },
    /// `from` until `start_s`, linear to `to` at `end_s`, `to` afterwards.
    Ramp {
        /// Start of the ramp [s].
        start_s: f64,
        /// End of the ramp [s], > start_s.
        end_s: f64,
        /// Value before the ramp.
        from: f64,
        /// Value after the ramp.
        to: f64,
    },
    /// `offset + amplitude·sin(ω·t + φ)`.
    Sine {
        /// Offset.
        offset: f64,
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency ω [rad/s].
        omega_rad_s: f64,
        /// Phase φ [rad].
        phase_rad: f64,
    },
    /// Linear interpolation in `(time_s, value)`, constant beyond the ends; `hold = true`
    /// makes it a staircase (each value held until the next time).
    Table {
        /// Times [s], strictly increasing.
        time_s: Vec<f64>,
        /// Values at those times.
        value: Vec<f64>,
        /// Zero-order hold instead of linear interpolation.
        hold: bool,
    },
}

impl Signal {
    /// The value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Signal::Constant(c) => *c,
            Signal::Step { time_s, before, after } => {
                if t < *time_s {
                    *before
                } else {
                    *after
                }
            }
            Signal::Ramp { start_s, end_s, from, to } => {
                if t <= *start_s {
                    *from
                } else if t >= *end_s {
                    *to
                } else {
                    from + (to - from) * (t - start_s) / (end_s - start_s)
                }
            }
            Signal::Sine { offset, amplitude, omega_rad_s, phase_rad } => {
                offset + amplitude * (omega_rad_s * t + phase_rad).sin()
            }
            Signal::Table { time_s, value, hold } => {
                if *hold {
                    let k = time_s.partition_point(|&ti| ti <= t);
                    value[k.saturating_sub(1)]
                } else {
                    crate::retarder::interp(time_s, value, t)
                }
            }
        }
    }

    /// Times of jumps and kinks, sorted.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Signal::Constant(_) | Signal::Sine { .. } => vec![],
            Signal::Step { time_s, .. } => vec![*time_s],
            Signal::Ramp { start_s, end_s, .. } => vec![*start_s, *end_s],
            Signal::Table { time_s, .. } => time_s.clone(),
        }
    }

    /// Smallest and largest value the signal takes.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Signal::Constant(c) => (*c, *c),
            Signal::Step { before, after, .. } => (before.min(*after), before.max(*after)),
            Signal::Ramp { from, to, .. } => (from.min(*to), from.max(*to)),
            Signal::Sine { offset, amplitude, .. } => (offset - amplitude.abs(), offset + amplitude.abs()),
            Signal::Table { value, .. } => {
                value.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signal_values() {
        let s = Signal::Step { time_s: 2.0, before: 0.1, after: 0.9 };
        assert_eq!(s.value(1.999), 0.1);
        assert_eq!(s.value(2.0), 0.9);
        let r = Signal::Ramp { start_s: 1.0, end_s: 3.0, from: 0.0, to: 1.0 };
        assert_eq!(r.value(2.0), 0.5);
        let t = Signal::Table { time_s: vec![0.0, 10.0, 20.0], value: vec![0.2, 0.4, 0.8], hold: true };
        assert_eq!(t.value(15.0), 0.4);
        assert_eq!(t.value(25.0), 0.8);
        let l = Signal::Table { time_s: vec![0.0, 10.0, 20.0], value: vec![0.2, 0.4, 0.8], hold: false };
        assert!((l.value(15.0) - 0.6).abs() < 1e-15);
        let w = Signal::Sine { offset: 0.5, amplitude: 0.5, omega_rad_s: 10.0, phase_rad: 0.0 };
        assert_eq!(w.range(), (0.0, 1.0));
        assert!((w.value(std::f64::consts::FRAC_PI_2 / 10.0) - 1.0).abs() < 1e-15);
    }
}

//! The valve driver's **overlap compensation** (docs/control.md, "Turning across the overlap"):
//! the inverse of the pressure regulator's play.
//!
//! Between the end of an apply (the spool at the supply port's edge, `p_y = K_fc·i/A_fb − Δp_d`)
//! and the end of a release (at the exhaust's, `p_y = K_fc·i/A_fb + Δp_d`) the spool crosses its
//! overlap and the sump pressure does not move: seen from the current, the valve is a play of
//! half-width `w = Δp_d·A_fb/K_fc` (docs/physics.md §4, "The regulator's droop"). The control
//! unit's static map is the apply's side; when the commanded current turns down by more than
//! a threshold `ε` from its last peak, the driver lowers it by `2κw`, to (nearly) the release's
//! side, and back when it turns up again by `ε` from its last trough (κ = [`JUMP_SHARE`]):
//!
//! ```text
//! s = +1 (applying): i_out = i;            s = −1 (releasing): i_out = max(i − 2κw, 0)
//! s: +1 → −1 when i < i_peak − ε,          −1 → +1 when i > i_trough + ε
//! ```
//! so that the pressure follows the command both ways instead of holding while the integral
//! sweeps `2w` (0.072 A on the default valve with its dither; 10 % of it is left). `ε` keeps a command that only
//! trembles about a level from jumping: it is a tenth of `w`.

use serde::Serialize;

/// The threshold's share of the play's half-width.
pub const THRESHOLD_SHARE: f64 = 0.1;

/// The jump's share of the play `2w`: an inverse that over-compensates a play turns it into a
/// limit cycle (the 40 t truck with the whole `2w` and the map off: a 0.076 A swing of the coil
/// current, docs/control.md; with 90 %: none), so the driver jumps a little short of the far
/// edge.
pub const JUMP_SHARE: f64 = 0.9;

/// The compensation's state: its direction and the command's extreme since it turned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OverlapCompensation {
    /// The play's half-width w [A] (0: none).
    pub half_width_a: f64,
    /// Applying (true) or releasing.
    pub applying: bool,
    /// The command's peak while applying, its trough while releasing [A].
    pub extreme_a: f64,
}

impl OverlapCompensation {
    /// A compensation of half-width `w` [A], applying from a zero command.
    pub fn new(half_width_a: f64) -> Self {
        Self { half_width_a: half_width_a.max(0.0), applying: true, extreme_a: 0.0 }
    }

    /// The current to send for the apply side's command `i` [A] (module docs).
    pub fn current(&mut self, i: f64) -> f64 {
        let w = self.half_width_a;
        if w <= 0.0 {
            return i;
        }
        let eps = THRESHOLD_SHARE * w;
        if self.applying {
            if i >= self.extreme_a {
                self.extreme_a = i;
            } else if i < self.extreme_a - eps {
                self.applying = false;
                self.extreme_a = i;
            }
        } else if i <= self.extreme_a {
            self.extreme_a = i;
        } else if i > self.extreme_a + eps {
            self.applying = true;
            self.extreme_a = i;
        }
        if self.applying {
            i
        } else {
            (i - 2.0 * JUMP_SHARE * w).max(0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_play_is_inverted_both_ways_and_a_tremble_does_not_jump() {
        // w = 0.036 A, ε = 0.0036 A.
        let mut c = OverlapCompensation::new(0.036);
        // Rising: the command itself.
        for i in [0.1, 0.2, 0.3] {
            assert_eq!(c.current(i), i);
        }
        // A tremble below ε: still the apply side.
        assert_eq!(c.current(0.298), 0.298);
        // Turning down by more than ε: 2κw = 2·0.9·0.036 = 0.0648 A lower, and on down.
        assert!((c.current(0.29) - (0.29 - 0.0648)).abs() < 1e-15);
        assert!((c.current(0.25) - (0.25 - 0.0648)).abs() < 1e-15);
        // Never below zero.
        assert_eq!(c.current(0.05), 0.0);
        // Turning up by more than ε from the trough 0.05: the apply side again.
        assert!((c.current(0.052) - 0.0).abs() < 1e-15, "within ε of the trough");
        assert_eq!(c.current(0.06), 0.06);
        // No play: the command unchanged.
        let mut none = OverlapCompensation::new(0.0);
        assert_eq!(none.current(0.3), 0.3);
        assert_eq!(none.current(0.1), 0.1);
    }
}

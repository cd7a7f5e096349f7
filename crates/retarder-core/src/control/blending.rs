//! **Brake blending**: how the control unit shares one brake demand between the engine brake
//! and the retarder (`control.blending`, docs/brakes.md).
//!
//! The demand `u ∈ [0, 1]` (the lever's stage, the constant-speed PID's output, a host's
//! lever) asks, under the two ordered strategies, for the share `u` of what both brakes can
//! give together at this instant:
//!
//! ```text
//! T_w = u·(C_ret + C_eb)         C_ret the retarder's torque at its (derated) ceiling,
//!                                C_eb the engine brake's full stage through the gear
//! engine_brake_first:  e = below(min(1, T_w/C_eb)),          T_ret = T_w − e·C_eb
//! retarder_first:      e = above((T_w − min(T_w, C_ret))/C_eb),
//!                      T_ret = min(C_ret, T_w − e·C_eb)
//! proportional:        e = below(u),   the retarder's command for u as without an engine brake
//! ```
//! An engine brake has steps, not a continuum (`engine_brake.stages`, fractions of the full
//! stage). `below(s)` is the largest stage that gives at most the share `s` (0 if none does):
//! engine brake first, it takes the largest step the demand covers and the retarder, which is
//! continuous, the rest, so the total is what was asked. `above(s)` is the smallest stage
//! that gives at least `s` (the top one if none does): retarder first, the engine brake covers
//! what the retarder cannot and the retarder gives back what the step exceeds. All torques at
//! the propeller shaft. The driver's service brakes take what both leave, as without blending.
//!
//! **Hysteresis**: a step that the change of stage would make only because the share crossed
//! a stage's edge waits until the share is [`STAGE_HYSTERESIS`] past it (up for `below`, down
//! for `above`; the other way at once, so that the engine brake never gives more than asked
//! first, nor less than needed second). A held demand near an edge therefore does not make the
//! engine brake chatter between two stages while the slower retarder chases it.

use serde::Serialize;

/// The blending strategy (`control.blending`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Blending {
    /// The engine brake first, the retarder for the rest (the lever of most trucks: its first
    /// step is the engine brake; the retarder's oil stays cool on gentle grades).
    #[default]
    EngineBrakeFirst,
    /// The retarder first, the engine brake for what the retarder cannot give.
    RetarderFirst,
    /// Both at the demand's share of their own capacity.
    Proportional,
}

/// How far below a lower stage the share needed must fall before the engine brake steps down
/// to it (a fraction of the full stage) [-].
pub const STAGE_HYSTERESIS: f64 = 0.05;

/// What the control unit knows of the engine brake it blends with.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineBrakeLaw {
    /// Its stages' fractions of the full-stage torque, strictly increasing, the last 1.
    pub stages: Vec<f64>,
    /// The strategy.
    pub blending: Blending,
}

/// The shares of one sample: the engine brake's stage fraction and, under an ordered
/// strategy, the retarder's torque [N m] (`None`: the retarder's command for the demand, as
/// without an engine brake).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// The engine brake's commanded fraction e [-].
    pub engine_brake: f64,
    /// The retarder's torque T_ret at the propeller shaft [N m], under an ordered strategy.
    pub retarder_torque_nm: Option<f64>,
}

impl EngineBrakeLaw {
    /// The largest stage giving at most `share` of the full stage (0 if none does).
    pub fn below(&self, share: f64) -> f64 {
        self.stages.iter().copied().filter(|&s| s <= share + 1e-12).fold(0.0, f64::max)
    }

    /// The smallest stage giving at least `share` (the top one if none does; 0 for share ≤ 0).
    pub fn above(&self, share: f64) -> f64 {
        if share <= 1e-12 {
            return 0.0;
        }
        self.stages.iter().copied().find(|&s| s >= share - 1e-12).unwrap_or(1.0)
    }

    /// [`Self::below`] from stage `previous`: a step up only with [`STAGE_HYSTERESIS`] to spare
    /// (the full stage at once when all of it is asked).
    fn below_from(&self, previous: f64, share: f64) -> f64 {
        let e = self.below(share);
        if e > previous && share < 1.0 - 1e-12 {
            self.below(share - STAGE_HYSTERESIS).max(previous)
        } else {
            e
        }
    }

    /// [`Self::above`] from stage `previous`: a step down only with [`STAGE_HYSTERESIS`] to
    /// spare (off at once when nothing is needed).
    fn above_from(&self, previous: f64, share: f64) -> f64 {
        let e = self.above(share);
        if e < previous && share > 1e-12 {
            self.above(share + STAGE_HYSTERESIS).min(previous)
        } else {
            e
        }
    }

    /// The split of demand `u` with the retarder's capacity `c_ret` and the engine brake's
    /// `c_eb` at the propeller shaft [N m], the engine brake at stage `previous` until now (see
    /// the module's documentation).
    pub fn split(&self, u: f64, c_ret: f64, c_eb: f64, previous: f64) -> Split {
        let u = u.clamp(0.0, 1.0);
        let (c_ret, c_eb) = (c_ret.max(0.0), c_eb.max(0.0));
        let wanted = u * (c_ret + c_eb);
        let share = |t: f64| if c_eb > 0.0 { t / c_eb } else { 0.0 };
        match self.blending {
            Blending::Proportional => Split { engine_brake: self.below_from(previous, u), retarder_torque_nm: None },
            Blending::EngineBrakeFirst => {
                let e = if c_eb > 0.0 { self.below_from(previous, share(wanted)) } else { 0.0 };
                Split { engine_brake: e, retarder_torque_nm: Some((wanted - e * c_eb).max(0.0)) }
            }
            Blending::RetarderFirst => {
                let e = self.above_from(previous, share(wanted - wanted.min(c_ret)));
                Split { engine_brake: e, retarder_torque_nm: Some((wanted - e * c_eb).clamp(0.0, c_ret)) }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(blending: Blending) -> EngineBrakeLaw {
        EngineBrakeLaw { stages: vec![0.5, 1.0], blending }
    }

    #[test]
    fn each_strategy_shares_as_stated() {
        // Capacities 3000 N m (retarder) and 1000 N m (engine brake); u = 0.4 asks 1600 N m.
        let eb = law(Blending::EngineBrakeFirst).split(0.4, 3000.0, 1000.0, 0.0);
        // The engine brake's full stage (1000 ≤ 1600), the retarder the other 600.
        assert_eq!(eb, Split { engine_brake: 1.0, retarder_torque_nm: Some(600.0) });
        // u = 0.1 asks 400 N m: even the half stage (500) is more: the retarder alone.
        let low = law(Blending::EngineBrakeFirst).split(0.1, 3000.0, 1000.0, 0.0);
        assert_eq!(low, Split { engine_brake: 0.0, retarder_torque_nm: Some(400.0) });
        // u = 0.15 asks 600: the half stage (500) and 100 from the retarder.
        let mid = law(Blending::EngineBrakeFirst).split(0.15, 3000.0, 1000.0, 0.0);
        assert_eq!(mid.engine_brake, 0.5);
        assert!((mid.retarder_torque_nm.unwrap() - 100.0).abs() < 1e-9);
        let rf = law(Blending::RetarderFirst).split(0.4, 3000.0, 1000.0, 0.0);
        assert_eq!(rf, Split { engine_brake: 0.0, retarder_torque_nm: Some(1600.0) });
        // u = 0.9 asks 3600: the retarder's 3000 leaves 600, more than the half stage gives →
        // the full stage (1000), and the retarder gives back what it exceeds: 2600.
        let rf_hi = law(Blending::RetarderFirst).split(0.9, 3000.0, 1000.0, 0.0);
        assert_eq!(rf_hi, Split { engine_brake: 1.0, retarder_torque_nm: Some(2600.0) });
        let pr = law(Blending::Proportional).split(0.6, 3000.0, 1000.0, 0.0);
        assert_eq!(pr, Split { engine_brake: 0.5, retarder_torque_nm: None });
        // Full demand: both full under every strategy; in neutral (C_eb = 0) the retarder alone.
        for b in [Blending::EngineBrakeFirst, Blending::RetarderFirst] {
            assert_eq!(
                law(b).split(1.0, 3000.0, 1000.0, 0.0),
                Split { engine_brake: 1.0, retarder_torque_nm: Some(3000.0) }
            );
            assert_eq!(
                law(b).split(0.5, 3000.0, 0.0, 0.0),
                Split { engine_brake: 0.0, retarder_torque_nm: Some(1500.0) }
            );
        }
        assert_eq!(law(Blending::EngineBrakeFirst).split(0.0, 3000.0, 1000.0, 1.0).engine_brake, 0.0);
    }

    #[test]
    fn a_stage_changes_only_with_room_to_spare() {
        let l = law(Blending::EngineBrakeFirst);
        // Engine brake first, off: a share of 0.53 is within 0.05 past the half stage: stay
        // off; 0.56 is past it: the half stage. At the half stage, 0.97: stay; all of it
        // asked (1.0): the full stage at once.
        assert_eq!(l.below_from(0.0, 0.53), 0.0);
        assert_eq!(l.below_from(0.0, 0.56), 0.5);
        assert_eq!(l.below_from(0.5, 0.97), 0.5);
        assert_eq!(l.below_from(0.5, 1.0), 1.0);
        // Down at once: never more than asked.
        assert_eq!(l.below_from(1.0, 0.9), 0.5);
        // Retarder first: down only with room to spare, off at once.
        assert_eq!(l.above_from(1.0, 0.48), 1.0);
        assert_eq!(l.above_from(1.0, 0.44), 0.5);
        assert_eq!(l.above_from(0.5, 0.51), 1.0);
        assert_eq!(l.above_from(0.5, 0.0), 0.0);
    }
}

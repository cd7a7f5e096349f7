//! Gearbox, engine drag ("shuffle torque", paper eq 12) and automatic shifting (docs/physics.md §1).
//!
//! ```text
//! T_drag = G·(c_0·tanh(ω_p/ω_reg) + c_1·ω_p)   in gear,   0 in neutral           (12)
//! ```
//! The paper writes `c_0` without the tanh; it is the regularised sign of docs/physics.md §0 so that
//! the engine's friction does not push a vehicle at rest backwards.

use crate::constants::RPM_PER_RAD_S;
use serde::Serialize;

/// Fixed gear or automatic shifting (`vehicle.gearbox.mode`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum ShiftMode {
    /// The gear `vehicle.gearbox.gear` (1-based) stays engaged; 0 is neutral.
    Fixed {
        /// Engaged gear, 1-based; 0 = neutral.
        gear: usize,
    },
    /// Shift up when the engine speed `G·ω_p` exceeds `upshift_rpm`, down when it falls
    /// below `downshift_rpm` (events with hysteresis).
    Automatic {
        /// Engine speed that triggers an upshift [rpm].
        upshift_rpm: f64,
        /// Engine speed that triggers a downshift [rpm].
        downshift_rpm: f64,
    },
}

/// Gearbox parameters (`vehicle.gearbox.*`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GearboxParams {
    /// Gear ratios G, first gear first, strictly decreasing [-] (`vehicle.gearbox.ratios`).
    pub ratios: Vec<f64>,
    /// Shift mode and its setting.
    pub shift: ShiftMode,
    /// Constant part of the engine drag c_0 [N m] (`vehicle.gearbox.drag_c0_nm`).
    pub drag_c0_nm: f64,
    /// Speed-proportional part of the engine drag c_1 [N m s/rad] (`vehicle.gearbox.drag_c1_nm_s_rad`).
    pub drag_c1_nm_s_rad: f64,
    /// The engine's highest allowed speed [rpm] (`vehicle.gearbox.max_engine_rpm`; the
    /// retarding chart uses a gear only below it).
    pub max_engine_rpm: f64,
    /// Whether an automatic gearbox shifts down to brake (`vehicle.gearbox.braking_downshift`):
    /// while a brake that acts through the gear (an engine brake, a primary retarder) is
    /// applied, it takes the lowest gear that keeps the engine at most at its upshift speed.
    pub braking_downshift: bool,
}

impl GearboxParams {
    /// Ratio of the 1-based gear `gear`; `None` in neutral (gear 0).
    pub fn ratio(&self, gear: usize) -> Option<f64> {
        if gear == 0 {
            None
        } else {
            self.ratios.get(gear - 1).copied()
        }
    }

    /// Engine drag at the gearbox output [N m], positive braking a forward-turning shaft
    /// (eq 12), for propshaft speed `omega_p` [rad/s]; `omega_reg` regularises the sign.
    pub fn drag_torque(&self, gear: usize, omega_p: f64, omega_reg: f64) -> f64 {
        match self.ratio(gear) {
            None => 0.0,
            Some(g) => g * (self.drag_c0_nm * (omega_p / omega_reg).tanh() + self.drag_c1_nm_s_rad * omega_p),
        }
    }

    /// [`Self::drag_torque`] for any number type, with the reciprocal `inv_omega_reg = 1/ω_reg`
    /// [s/rad] formed once by the caller.
    pub fn drag_torque_of<D: crate::real::Real>(&self, gear: usize, omega_p: D, inv_omega_reg: f64) -> D {
        match self.ratio(gear) {
            None => D::from(0.0),
            Some(g) => {
                (crate::real::tanh(omega_p * inv_omega_reg) * self.drag_c0_nm + omega_p * self.drag_c1_nm_s_rad) * g
            }
        }
    }

    /// Engine speed [rpm] in `gear` at propshaft speed `omega_p` [rad/s] (0 in neutral).
    pub fn engine_rpm(&self, gear: usize, omega_p: f64) -> f64 {
        self.ratio(gear).map_or(0.0, |g| g * omega_p * RPM_PER_RAD_S)
    }

    /// The gear to brake in at propshaft speed `omega_p`, engaged in `gear` (docs/brakes.md):
    /// in automatic mode with `braking_downshift`, the lowest gear whose engine speed stays at
    /// most at the upshift speed when that is lower than `gear`; `gear` otherwise.
    pub fn braking_gear(&self, gear: usize, omega_p: f64) -> usize {
        match self.shift {
            ShiftMode::Automatic { .. } if self.braking_downshift && gear > 1 => self.initial_gear(omega_p).min(gear),
            _ => gear,
        }
    }

    /// Initial gear at propshaft speed `omega_p`: the fixed gear, or in automatic mode the
    /// lowest gear whose engine speed does not exceed the upshift speed.
    pub fn initial_gear(&self, omega_p: f64) -> usize {
        match self.shift {
            ShiftMode::Fixed { gear } => gear,
            ShiftMode::Automatic { upshift_rpm, .. } => (1..=self.ratios.len())
                .find(|&g| self.engine_rpm(g, omega_p) <= upshift_rpm)
                .unwrap_or(self.ratios.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_is_eq_12_in_gear_and_zero_in_neutral() {
        let g = crate::scenario::Scenario::default().vehicle.gearbox;
        // Gear 1: 3.51·(20 + 1.52·30) = 230.256 N m at ω_p = 30 rad/s (tanh(3000) = 1).
        let t = g.drag_torque(1, 30.0, 0.01);
        assert!((t - 3.51 * (20.0 + 1.52 * 30.0)).abs() < 1e-9);
        assert_eq!(g.drag_torque(0, 30.0, 0.01), 0.0);
    }

    #[test]
    fn automatic_initial_gear_respects_upshift_speed() {
        let g = GearboxParams {
            shift: ShiftMode::Automatic { upshift_rpm: 2100.0, downshift_rpm: 1000.0 },
            ..crate::scenario::Scenario::default().vehicle.gearbox
        };
        // ω_p = 50 rad/s: engine rpm in gears 1..: 1676, ... → gear 1 fits (≤ 2100).
        assert_eq!(g.initial_gear(50.0), 1);
        // ω_p = 100 rad/s: gear 1 3352, gear 2 1814 → gear 2.
        assert_eq!(g.initial_gear(100.0), 2);
    }

    #[test]
    fn a_braking_downshift_keeps_the_engine_below_its_upshift_speed() {
        let g = GearboxParams {
            shift: ShiftMode::Automatic { upshift_rpm: 2100.0, downshift_rpm: 1000.0 },
            braking_downshift: true,
            ..crate::scenario::Scenario::default().vehicle.gearbox
        };
        // ω_p = 100 rad/s in 4th (ratio 1.0, 955 rpm): 2nd turns the engine at 1814 rpm
        // (≤ 2100), 1st at 3352: brake in 2nd. Never up: from 2nd it stays in 2nd.
        assert_eq!(g.braking_gear(4, 100.0), 2);
        assert_eq!(g.braking_gear(2, 100.0), 2);
        assert_eq!(GearboxParams { braking_downshift: false, ..g.clone() }.braking_gear(4, 100.0), 4);
    }
}

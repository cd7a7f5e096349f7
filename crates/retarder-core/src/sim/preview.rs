//! The route map's preview (`control.grade_preview_s`, docs/control.md "Preview"): what the
//! control unit of a predictive downhill speed control knows of the road ahead.
//!
//! At a sample at distance `x` and speed `v` the unit looks `t_p` ahead, to `x_p = x + v·t_p`,
//! and asks for the brakes' torque at the propeller shaft that holds the set speed there, the
//! root of the force balance (V1, docs/physics.md §1) with the vehicle not accelerating:
//!
//! ```text
//! a(v_set, θ(x_p), T_h + T_drag) = 0      a affine in the propeller-shaft torque:
//! T_h + T_drag = T₁·a(0)/(a(0) − a(T₁))   (T₁ = 1000 N m; exact, two evaluations)
//! ```
//! `T_drag` the engine's drag through the engaged gear. The unit turns `T_h` into a demand
//! ([`super::unit::Sensed::hold_torque_nm`]) and adds it to the PID's, which corrects what
//! the map does not know (the other drags, a wrong mass, the grade between the map's points).
//! With `t_p` about the chain's response (the filling's ~0.5 s and the speed loop's delay) the
//! brake is already changing its torque when the grade changes under the wheels.
//!
//! Within a speed band ±δ (`control.preview_band_km_h`) the grade `θ(x_p)` is replaced by the
//! slope at `x_p` of the taut string through the energy tube `z ± v_set·δ/g`, started from the
//! vehicle's energy height `z(x) + (v² − v_set²)/(2g)` ([`taut_string::slope_at`]): the
//! braking that changes least and keeps the speed in the band (docs/control.md). A vehicle
//! outside the band plans its return over `v_set·t_e` (`control.preview_entry_s`,
//! [`taut_string::slope_with_entry`]).

use crate::control::unit::set_speed_at;
use crate::route::{taut_string, Route};
use crate::scenario::Scenario;
use crate::vehicle::{acceleration_on_grade, Ambient, VehicleParams};

/// The propeller-shaft torque the probe of the affine force balance uses [N m].
const PROBE_TORQUE_NM: f64 = 1000.0;

/// What the control unit knows for its preview: the preview time, the set speed and its
/// limits, and its model of the vehicle (the vehicle's own, with the mass it estimates,
/// `control.preview_mass_kg`).
#[derive(Debug, Clone)]
pub struct Preview {
    /// The preview time t_p [s].
    pub time_s: f64,
    /// The speed band ±δ the feedforward may use [m/s] (0: none).
    pub band_m_s: f64,
    /// The time over which the string plans the return into the band from outside it [s]
    /// (0: a start outside is taken at the band's edge).
    pub entry_s: f64,
    /// The set speed [m/s].
    pub set_speed_m_s: f64,
    /// The route pieces' speed limits (`control.speed_limits`).
    pub speed_limits: Vec<(f64, f64)>,
    /// The unit's model of the vehicle.
    pub vehicle: VehicleParams,
    /// The air and wind it assumes (the scenario's).
    pub ambient: Ambient,
}

impl Preview {
    /// The scenario's preview; `None` without one (`control.grade_preview_s = 0`) or outside
    /// constant-speed mode.
    pub fn of(sc: &Scenario) -> Option<Self> {
        let set_speed_m_s = sc.control.mode.set_speed_m_s()?;
        let (time_s, band_m_s) = (sc.control.grade_preview_s, sc.control.preview_band_m_s);
        (time_s > 0.0 || band_m_s > 0.0).then(|| {
            let mut vehicle = sc.vehicle.clone();
            vehicle.mass_kg = sc.control.preview_mass_kg.unwrap_or(vehicle.mass_kg);
            Self {
                time_s,
                band_m_s,
                entry_s: sc.control.preview_entry_s,
                set_speed_m_s,
                speed_limits: sc.control.speed_limits.clone(),
                vehicle,
                ambient: sc.ambient.clone(),
            }
        })
    }

    /// The brakes' torque [N m] at the propeller shaft that holds the set speed `t_p` ahead of
    /// distance `x` on `route` at speed `v` in `gear` (on the map's grade there, or within a
    /// band on the taut string's slope), net of the engine's drag (module docs);
    /// `None` where the model's torque does not act on it (never for a real vehicle).
    pub fn hold_torque(&self, route: &Route, gear: usize, x: f64, v: f64) -> Option<f64> {
        let x_p = x + v.max(0.0) * self.time_s;
        let v_set = set_speed_at(self.set_speed_m_s, &self.speed_limits, x_p);
        let grade = if self.band_m_s > 0.0 {
            // The energy height y = z + (v² − v_set²)/(2g) in the tube z ± v_set·δ/g.
            let g = crate::constants::G;
            let y = route.elevation_at(x) + (v * v - v_set * v_set) / (2.0 * g);
            let (w, entry_m) = (v_set * self.band_m_s / g, v_set * self.entry_s);
            100.0 * taut_string::slope_with_entry(route, x, y, w, x_p, entry_m)
        } else {
            route.grade_at(x_p)
        };
        let a = |torque: f64| acceleration_on_grade(&self.vehicle, &self.ambient, v_set, grade, torque);
        let (a0, a1) = (a(0.0), a(PROBE_TORQUE_NM));
        let t_drag = self.vehicle.engine_drag_at(gear, v_set);
        (a0 > a1).then(|| PROBE_TORQUE_NM * a0 / (a0 - a1) - t_drag)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::acceleration;
    use crate::control::ControlMode;

    /// The torque it returns holds the set speed: the force balance at v_set with T_h + T_drag
    /// accelerates by nothing (to rounding), on a steep and on a gentle grade, and it follows
    /// the grade `v·t_p` ahead, not the one under the wheels.
    #[test]
    fn the_hold_torque_is_the_force_balances_root_ahead() {
        let mut sc = Scenario::default();
        let pid = crate::control::PidParams::with_gains(1.0, 0.1, 0.0, 0.1);
        sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 15.0, pid };
        sc.control.grade_preview_s = 2.0;
        sc.route = crate::route::Route::from_segments(&[(100.0, -2.0), (1000.0, -7.0)], 0.0);
        let (gear, p) = (0, Preview::of(&sc).expect("a preview"));
        // At x = 80 m and 15 m/s the preview reaches 110 m: the −7 % piece.
        let t = p.hold_torque(&sc.route, gear, 80.0, 15.0).expect("a torque");
        let a = acceleration(&sc, 15.0, -7.0, t);
        assert!(a.abs() < 1e-12, "{a} m/s² with {t} N m");
        // Braking is needed there: gravity's pull m·g·0.07 is more than the resistances.
        assert!(t > 0.0, "{t}");
        // At x = 50 m the preview reaches 80 m, still −2 %: less torque.
        let t2 = p.hold_torque(&sc.route, gear, 50.0, 15.0).unwrap();
        assert!(acceleration(&sc, 15.0, -2.0, t2).abs() < 1e-12 && t2 < t);
        // A unit that takes the vehicle for 10 % lighter asks for less: on −7 % the grade's
        // pull and the rolling resistance scale with the mass, the air drag does not, so by
        // more than 10 % of the torque.
        sc.control.preview_mass_kg = Some(0.9 * sc.vehicle.mass_kg);
        let light = Preview::of(&sc).unwrap().hold_torque(&sc.route, gear, 80.0, 15.0).unwrap();
        assert!(light < 0.9 * t, "{light} against {t}");
        sc.control.grade_preview_s = 0.0;
        assert!(Preview::of(&sc).is_none());
    }
}

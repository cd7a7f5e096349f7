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

use crate::capability::acceleration;
use crate::control::unit::set_speed_at;
use crate::scenario::Scenario;

/// The propeller-shaft torque the probe of the affine force balance uses [N m].
const PROBE_TORQUE_NM: f64 = 1000.0;

/// The brakes' torque [N m] at the propeller shaft that holds the set speed `t_p` ahead of
/// distance `x` at speed `v` in `gear`, net of the engine's drag (module docs); `None` without
/// a preview (`control.grade_preview_s = 0`) or outside constant-speed mode.
pub fn hold_torque(sc: &Scenario, gear: usize, x: f64, v: f64) -> Option<f64> {
    let t_p = sc.control.grade_preview_s;
    let set = sc.control.mode.set_speed_m_s()?;
    if t_p <= 0.0 {
        return None;
    }
    let x_p = x + v.max(0.0) * t_p;
    let v_set = set_speed_at(set, &sc.control.speed_limits, x_p);
    let grade = sc.route.grade_at(x_p);
    let a0 = acceleration(sc, v_set, grade, 0.0);
    let a1 = acceleration(sc, v_set, grade, PROBE_TORQUE_NM);
    let veh = &sc.vehicle;
    let t_drag =
        veh.gearbox.drag_torque(gear, veh.propshaft_speed(v_set), veh.propshaft_speed(veh.regularisation_speed_m_s));
    (a0 > a1).then(|| PROBE_TORQUE_NM * a0 / (a0 - a1) - t_drag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControlMode;

    /// The torque it returns holds the set speed: the force balance at v_set with T_h + T_drag
    /// accelerates by nothing (to rounding), on a steep and on a gentle grade, and it follows
    /// the grade `v·t_p` ahead, not the one under the wheels.
    #[test]
    fn the_hold_torque_is_the_force_balances_root_ahead() {
        let mut sc = Scenario::default();
        sc.control.mode = ControlMode::ConstantSpeed {
            set_speed_m_s: 15.0,
            pid: crate::control::PidParams::with_gains(1.0, 0.1, 0.0, 0.1),
        };
        sc.control.grade_preview_s = 2.0;
        sc.route = crate::route::Route::from_segments(&[(100.0, -2.0), (1000.0, -7.0)], 0.0);
        let gear = 0;
        // At x = 80 m and 15 m/s the preview reaches 110 m: the −7 % piece.
        let t = hold_torque(&sc, gear, 80.0, 15.0).expect("a preview");
        let a = acceleration(&sc, 15.0, -7.0, t);
        assert!(a.abs() < 1e-12, "{a} m/s² with {t} N m");
        // Braking is needed there: gravity's pull m·g·0.07 is more than the resistances.
        assert!(t > 0.0, "{t}");
        // At x = 50 m the preview reaches 80 m, still −2 %: less torque.
        let t2 = hold_torque(&sc, gear, 50.0, 15.0).unwrap();
        assert!(acceleration(&sc, 15.0, -2.0, t2).abs() < 1e-12 && t2 < t);
        sc.control.grade_preview_s = 0.0;
        assert_eq!(hold_torque(&sc, gear, 80.0, 15.0), None);
    }
}

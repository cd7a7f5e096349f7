//! The retarding chart of truck and mining manuals (docs/chain.md): at each speed, the
//! steepest descent the vehicle holds at a steady speed,
//!
//! - **short term**: the brake at its limits, `T = min(T_static(i_max, ω_p), T_max, P_max/ω_p)`,
//!   where `T_static(i_max, ω_p)` is the torque of the filling the full coil current holds at
//!   that rotor speed (the brake's static characteristic, physics §5);
//! - **sustained**: the same, but at most the power the coolant takes for ever without
//!   derating, `T ≤ P_sust/ω_p` (physics §7, [`crate::thermal::ThermalParams::sustained_power_w`]);
//!
//! each without engine drag (neutral) and in every gear whose engine speed lies between idle
//! (600 rpm) and `vehicle.gearbox.max_engine_rpm`. The steady grade solves the force balance
//! (V1) with a = 0 and the service brakes off: `F_grade(θ) = F_roll(θ) + F_air(v) +
//! i_fd·(T + T_drag)/(η_fd·r)`, by bisection on θ; a grade beyond −50 % is reported as −50 %.

use crate::scenario::Scenario;
use crate::vehicle::{longitudinal, LongitudinalInput};
use serde::Serialize;

/// Engine speed below which a gear is not used in the chart (idle) [rpm].
pub const IDLE_RPM: f64 = 600.0;

/// The chart's grades at one speed [%] (negative: downhill).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChartRow {
    /// Vehicle speed [km/h].
    pub speed_km_h: f64,
    /// Propeller-shaft speed [rad/s].
    pub propshaft_speed_rad_s: f64,
    /// Retarder torque, short term [N m].
    pub short_term_torque_nm: f64,
    /// Retarder torque, sustained [N m].
    pub sustained_torque_nm: f64,
    /// Steepest grade held, short term, without engine drag [%].
    pub short_term_grade_percent: f64,
    /// Steepest grade held, sustained, without engine drag [%].
    pub sustained_grade_percent: f64,
    /// Per gear (1-based, index + 1): `(short term, sustained)` with the engine's drag, `None`
    /// where the engine speed is outside [idle, max].
    pub gears: Vec<Option<(f64, f64)>>,
}

/// The retarder torque of the brake at its limits at rotor speed `omega` [N m].
pub fn short_term_torque(sc: &Scenario, omega: f64) -> f64 {
    let r = &sc.retarder;
    let map = sc.static_map();
    let i_max = sc.control.max_current_a;
    let (p_y, _) = sc.valve.reachable_pressure(i_max);
    let p = if sc.valve.feedback_area_m2 > 0.0 && map.current_for_pressure(p_y) <= i_max + 1e-12 {
        map.filling_at_pressure(p_y, omega)
    } else {
        sc.circuit.max_filling(&sc.sump)
    };
    r.torque(p, omega).min(r.torque_limit(omega))
}

/// The steady grade [%] at speed `v` with the propeller-shaft braking torque `t_shaft` (retarder
/// plus engine drag) and gear `gear` (0: neutral).
pub fn steady_grade(sc: &Scenario, v: f64, t_ret: f64, gear: usize) -> f64 {
    let veh = &sc.vehicle;
    let omega = veh.propshaft_speed(v);
    let t_drag = veh.gearbox.drag_torque(gear, omega, veh.propshaft_speed(veh.regularisation_speed_m_s));
    let accel = |grade: f64| {
        let th = (grade / 100.0f64).atan();
        longitudinal(
            veh,
            &sc.ambient,
            &LongitudinalInput {
                speed_m_s: v,
                sin_theta: th.sin(),
                cos_theta: th.cos(),
                propshaft_torque_nm: t_drag + t_ret,
                service_force_n: 0.0,
            },
        )
        .accel_m_s2
    };
    // a(grade) falls as the grade rises: find a = 0 in [−50, 10] %.
    let (mut lo, mut hi) = (-50.0, 10.0);
    if accel(lo) <= 0.0 {
        return lo; // holds even −50 %
    }
    if accel(hi) >= 0.0 {
        return hi;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if accel(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The chart at the given speeds [m/s].
pub fn chart(sc: &Scenario, speeds_m_s: &[f64]) -> Vec<ChartRow> {
    let veh = &sc.vehicle;
    let p_sust = sc.thermal.sustained_power_w();
    speeds_m_s
        .iter()
        .map(|&v| {
            let omega = veh.propshaft_speed(v);
            let t_short = short_term_torque(sc, omega);
            let t_sust = if omega > 0.0 { t_short.min(p_sust / omega) } else { t_short };
            let gears = (1..=veh.gearbox.ratios.len())
                .map(|g| {
                    let rpm = veh.gearbox.engine_rpm(g, omega);
                    (IDLE_RPM..=veh.gearbox.max_engine_rpm)
                        .contains(&rpm)
                        .then(|| (steady_grade(sc, v, t_short, g), steady_grade(sc, v, t_sust, g)))
                })
                .collect();
            ChartRow {
                speed_km_h: v / crate::constants::KMH,
                propshaft_speed_rad_s: omega,
                short_term_torque_nm: t_short,
                sustained_torque_nm: t_sust,
                short_term_grade_percent: steady_grade(sc, v, t_short, 0),
                sustained_grade_percent: steady_grade(sc, v, t_sust, 0),
                gears,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_steady_grade_balances_the_forces() {
        let sc = Scenario::default();
        let v = 50.0 / 3.6;
        let g = steady_grade(&sc, v, 2000.0, 0);
        // At that grade the vehicle neither accelerates nor brakes.
        let th = (g / 100.0f64).atan();
        let f = longitudinal(
            &sc.vehicle,
            &sc.ambient,
            &LongitudinalInput {
                speed_m_s: v,
                sin_theta: th.sin(),
                cos_theta: th.cos(),
                propshaft_torque_nm: 0.0 + 2000.0,
                service_force_n: 0.0,
            },
        );
        assert!(f.accel_m_s2.abs() < 1e-9, "{}", f.accel_m_s2);
        // More torque holds a steeper grade; engine drag in a low gear adds to it.
        assert!(steady_grade(&sc, v, 3000.0, 0) < g);
        assert!(steady_grade(&sc, v, 2000.0, 1) < g);
    }
}

//! The retarding chart of truck and mining manuals (docs/chain.md): at each speed, the
//! steepest descent the vehicle holds at a steady speed on all its endurance brakes,
//!
//! - the **retarder** at its limits, `T = k·min(T_static(i_max, k·ω_p), T_max, P_max/(k·ω_p))`,
//!   where `T_static(i_max, ω)` is the torque of the filling the full coil current holds at
//!   rotor speed ω (the brake's static characteristic, physics §5) and `k` the rotor's speed
//!   per propshaft speed (1 on the propeller shaft, `G·s` on the gearbox input, 0 in neutral);
//! - the **engine brake** at its full stage, `G·T_eb(n_e)` ([`crate::engine_brake`]);
//! - three horizons of the retarder's heat ([`heat`]): **short term** (its capacity, before
//!   any heating), **1 min** (the largest power held for 60 s from the initial temperatures
//!   without the coolant's derating or the oil's protection), **sustained** (the largest held
//!   in the steady state); the engine brake's coolant share counts against both;
//!
//! in neutral (the retarder alone: a secondary retarder) and in every gear whose engine speed
//! lies between idle (600 rpm) and `vehicle.gearbox.max_engine_rpm`, with the engine's drag.
//! The steady grade solves the force balance (V1) with a = 0 and the service brakes off:
//! `F_grade(θ) = F_roll(θ) + F_air(v) + i_fd·(T + T_drag)/(η_fd·r)`, by bisection on θ; a
//! grade beyond −50 % is reported as −50 %.

pub mod heat;

use crate::scenario::Scenario;
use crate::vehicle::acceleration_on_grade;
use heat::{HeatPath, ONE_MINUTE_S};
use serde::Serialize;

/// Engine speed below which a gear is not used in the chart (idle) [rpm].
pub const IDLE_RPM: f64 = 600.0;

/// One figure at the chart's three horizons.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Horizons {
    /// Before any heating.
    pub short_term: f64,
    /// Held for 1 min from the initial temperatures.
    pub one_minute: f64,
    /// Held for ever.
    pub sustained: f64,
}

impl Horizons {
    /// Each horizon through `f`.
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Horizons { short_term: f(self.short_term), one_minute: f(self.one_minute), sustained: f(self.sustained) }
    }
}

/// The brakes in one gear (or neutral) at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GearCase {
    /// Engine speed [rpm] (0 in neutral).
    pub engine_rpm: f64,
    /// The engine brake's full-stage torque at the propeller shaft [N m] (0 if not fitted or
    /// in neutral).
    pub engine_brake_torque_nm: f64,
    /// The retarder's torque at the propeller shaft [N m], per horizon.
    pub retarder_torque_nm: Horizons,
    /// Steepest grade held [%] (negative: downhill), per horizon: the retarder, the engine
    /// brake and the engine's drag together.
    pub grade_percent: Horizons,
}

/// The chart at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChartRow {
    /// Vehicle speed [km/h].
    pub speed_km_h: f64,
    /// Propeller-shaft speed [rad/s].
    pub propshaft_speed_rad_s: f64,
    /// In neutral: the retarder alone (none for a primary retarder).
    pub neutral: GearCase,
    /// Per gear (1-based, index + 1), `None` where the engine speed is outside [idle, max].
    pub gears: Vec<Option<GearCase>>,
}

impl ChartRow {
    /// The gear (1-based) that holds the steepest sustained descent, and its case; `None`
    /// when no gear is within its engine-speed range.
    pub fn best_gear(&self) -> Option<(usize, &GearCase)> {
        self.best_gear_by(|h| h.sustained)
    }

    /// The gear (1-based) that holds the steepest descent at the horizon `of` picks.
    pub fn best_gear_by(&self, of: impl Fn(&Horizons) -> f64) -> Option<(usize, &GearCase)> {
        self.gears
            .iter()
            .enumerate()
            .filter_map(|(g, c)| c.as_ref().map(|c| (g + 1, c)))
            .min_by(|a, b| of(&a.1.grade_percent).total_cmp(&of(&b.1.grade_percent)))
    }
}

/// The retarder torque of the brake at its limits at rotor speed `omega` [N m].
pub fn short_term_torque(sc: &Scenario, omega: f64) -> f64 {
    let r = &sc.retarder;
    let map = sc.static_map();
    let i_max = sc.control.max_current_a;
    let p_y = map.full_current_sump_pressure();
    let p = if sc.valve.feedback_area_m2 > 0.0 && map.current_for_pressure(p_y) <= i_max + 1e-12 {
        map.filling_at_pressure(p_y, omega)
    } else {
        sc.circuit.max_filling(&sc.sump)
    };
    r.torque(p, omega).min(r.torque_limit(omega))
}

/// The acceleration [m/s²] at speed `v` on `grade` [%] with `torque` [N m] braking the propeller
/// shaft (drag and brakes) and the service brakes off: the force balance (V1).
pub fn acceleration(sc: &Scenario, v: f64, grade: f64, torque: f64) -> f64 {
    acceleration_on_grade(&sc.vehicle, &sc.ambient, v, grade, torque)
}

/// The steady grade [%] at speed `v` with the brakes' torque `t_ret` at the propeller shaft
/// (retarder and engine brake) in gear `gear` (0: neutral), the engine's drag added.
pub fn steady_grade(sc: &Scenario, v: f64, t_ret: f64, gear: usize) -> f64 {
    let t_drag = sc.vehicle.engine_drag_at(gear, v);
    let accel = |grade: f64| acceleration(sc, v, grade, t_drag + t_ret);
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

/// The brakes' short-term capacities at the propeller shaft in `gear` (0: neutral) at
/// propeller-shaft speed `omega`: the retarder's `k·T_static(k·ω_p)` (limited) and the engine
/// brake's full stage `G·T_eb(n_e)` [N m].
pub fn capacities(sc: &Scenario, omega: f64, gear: usize) -> (f64, f64) {
    let ratio = sc.vehicle.gearbox.ratio(gear);
    let k = sc.retarder.rotor_ratio(ratio);
    let t_eb = sc.engine_brake.capacity(ratio.unwrap_or(0.0), omega);
    let t_cap = if k > 0.0 { k * short_term_torque(sc, k * omega) } else { 0.0 };
    (t_cap, t_eb)
}

/// Whether `gear` (1 on) turns the engine between idle and its top speed at propeller-shaft
/// speed `omega`: the gears the chart (and the driver) may brake in.
pub fn usable_gear(sc: &Scenario, gear: usize, omega: f64) -> bool {
    let g = &sc.vehicle.gearbox;
    (IDLE_RPM..=g.max_engine_rpm).contains(&g.engine_rpm(gear, omega))
}

/// The brakes in `gear` (0: neutral) at speed `v` [m/s], their torques and grades.
pub fn gear_case(sc: &Scenario, heat: &HeatPath, v: f64, gear: usize) -> GearCase {
    let veh = &sc.vehicle;
    let omega = veh.propshaft_speed(v);
    let (t_cap, t_eb) = capacities(sc, omega, gear);
    let retarder = if omega > 0.0 && t_cap > 0.0 {
        let cap = t_cap * omega;
        let other = sc.engine_brake.coolant_heat_share * t_eb * omega;
        Horizons {
            short_term: t_cap,
            one_minute: heat.held_power(cap, other, Some(ONE_MINUTE_S)) / omega,
            sustained: heat.held_power(cap, other, None) / omega,
        }
    } else {
        Horizons { short_term: t_cap, one_minute: t_cap, sustained: t_cap }
    };
    GearCase {
        engine_rpm: veh.gearbox.engine_rpm(gear, omega),
        engine_brake_torque_nm: t_eb,
        retarder_torque_nm: retarder,
        grade_percent: retarder.map(|t| steady_grade(sc, v, t + t_eb, gear)),
    }
}

/// The chart at the given speeds [m/s].
pub fn chart(sc: &Scenario, speeds_m_s: &[f64]) -> Vec<ChartRow> {
    let veh = &sc.vehicle;
    let heat = HeatPath::of(sc);
    speeds_m_s
        .iter()
        .map(|&v| {
            let omega = veh.propshaft_speed(v);
            let gears = (1..=veh.gearbox.ratios.len())
                .map(|g| usable_gear(sc, g, omega).then(|| gear_case(sc, &heat, v, g)))
                .collect();
            ChartRow {
                speed_km_h: v / crate::constants::KMH,
                propshaft_speed_rad_s: omega,
                neutral: gear_case(sc, &heat, v, 0),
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
        let a = acceleration(&sc, v, g, 2000.0);
        assert!(a.abs() < 1e-9, "{a}");
        // More torque holds a steeper grade; engine drag in a low gear adds to it.
        assert!(steady_grade(&sc, v, 3000.0, 0) < g);
        assert!(steady_grade(&sc, v, 2000.0, 1) < g);
    }
}

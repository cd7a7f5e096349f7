//! Weight-specific speeds (docs/wss.md): for each mass, the highest constant speed at which a
//! descent leaves the service brakes below their limit at the bottom, by the GSRS
//! brake-temperature law ([`crate::thermal::gsrs`]):
//!
//! ```text
//! T_{k+1} = T_k + (T∞ + P_b,k/G(v) − T_k)·(1 − exp(−K1(v)·L_k/v))     stretch by stretch
//! safe(v) ⇔ T_end(v) + T_e(v) ≤ T_lim,    T_e = 3.11e-7·W·V² [°F, lb, mph]  (the emergency stop)
//! ```
//! - [`Method::Gsrs`], the published procedure: `P_b = (W·θ − F_drag)·V/375 − 63.3 hp`,
//!   `F_drag = 459.35 + 0.132·V²` lb, at least 0; T0 = 150 °F, T_lim = 500 °F.
//! - [`Method::Vehicle`], the scenario's vehicle: `P_b = m_eq·a(θ)·v`, at least 0, with `a` the
//!   acceleration of the force balance (V1) under rolling, air, the drivetrain's and engine's
//!   drag; the endurance brakes at full demand in the gear that brakes hardest (the engine
//!   between idle and its top speed; neutral for a secondary retarder alone), the engine brake
//!   first, the retarder at its capacity times the control unit's derating
//!   `min(f(T_cool), f_oil(T_oil))`, its coolant and oil followed in time from the scenario's
//!   initial temperatures (crate::capability::heat::Lumps, steps of at most 0.1 s); the
//!   service brakes take the rest, their temperature by the law with the scenario's
//!   `service_brakes.gsrs.*`, T0 and T_lim GSRS's.
//!
//! The highest safe speed: from the speed limit down in steps of 2 km/h to the first safe one,
//! then bisection to 1e-6 km/h between it and the unsafe one above. A descent that needs no
//! braking at the limit is safe at the limit; one unsafe even at 1 km/h has no safe speed (0).

use crate::capability::heat::{HeatPath, Lumps};
use crate::capability::{acceleration, capacities, steady_grade, usable_gear};
use crate::constants::KMH;
use crate::scenario::Scenario;
use crate::thermal::gsrs::{f_to_c, GsrsProcedure, HP, LB, MPH};
use serde::Serialize;

/// Which brake model the table follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// GSRS's published procedure (its drag and engine brake).
    Gsrs,
    /// The scenario's vehicle with its endurance brakes.
    Vehicle,
}

/// A stretch of the descent: horizontal length [m] and grade [%] (negative downhill).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stretch {
    /// Horizontal length [m].
    pub length_m: f64,
    /// Grade [%], negative downhill.
    pub grade_percent: f64,
}

/// One mass's row of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WssRow {
    /// The vehicle's mass [kg].
    pub mass_kg: f64,
    /// The highest safe constant speed [km/h] (the speed limit if every speed up to it is safe).
    pub max_safe_speed_km_h: f64,
    /// Posted: rounded down to 10 km/h.
    pub posted_speed_km_h: f64,
    /// Posted: rounded down to 5 mph.
    pub posted_speed_mph: f64,
    /// The service brakes' temperature at the bottom at that speed [°C].
    pub brake_temperature_c: f64,
    /// The emergency stop's rise at the bottom T_e [K].
    pub emergency_stop_k: f64,
    /// The limit T_lim [°C] (500 °F).
    pub limit_temperature_c: f64,
    /// The endurance brakes' share of the braking energy at that speed (the retarder's) [-].
    pub retarder_share: f64,
    /// The engine brake's share [-].
    pub engine_brake_share: f64,
    /// Whether the speed limit, not the brakes, sets the speed.
    pub speed_limited: bool,
    /// The gear the endurance brakes work through at that speed (0: neutral; vehicle method).
    pub gear: usize,
}

/// What the descent at one speed gives.
#[derive(Debug, Clone, Copy)]
struct Descent {
    /// T_end [°C].
    end_c: f64,
    /// T_e [K].
    stop_k: f64,
    /// Braking energies [J]: retarder, engine brake, service brakes.
    energies: [f64; 3],
    /// The gear (vehicle method).
    gear: usize,
}

/// The endurance brakes at speed `v`: the propeller-shaft torques of the retarder's capacity
/// and of the engine brake at full stage, in the gear that brakes hardest (neutral: a
/// secondary retarder alone; a gear: its engine between idle and its top speed).
fn endurance_brakes(sc: &Scenario, v: f64, with_retarder: bool) -> (f64, f64, usize) {
    let omega = sc.vehicle.propshaft_speed(v);
    let case = |gear: usize| {
        let (t_cap, t_eb) = capacities(sc, omega, gear);
        (if with_retarder { t_cap } else { 0.0 }, t_eb, gear)
    };
    std::iter::once(0)
        .chain((1..=sc.vehicle.gearbox.ratios.len()).filter(|&g| usable_gear(sc, g, omega)))
        .map(case)
        .max_by(|a, b| {
            let held = |c: &(f64, f64, usize)| -steady_grade(sc, v, c.0 + c.1, c.2);
            held(a).total_cmp(&held(b))
        })
        .unwrap_or((0.0, 0.0, 0))
}

/// The descent at speed `v` [m/s] for `sc`'s vehicle (its mass).
fn descend(sc: &Scenario, method: Method, stretches: &[Stretch], v: f64, with_retarder: bool) -> Descent {
    let g = GsrsProcedure::PUBLISHED;
    let (w_lb, v_mph) = (sc.vehicle.mass_kg / LB, v / MPH);
    let stop_k = g.emergency_stop_f(w_lb, v_mph) * crate::thermal::gsrs::K_PER_F;
    let t0 = f_to_c(g.initial_temperature_f);
    let mut energies = [0.0; 3];
    if method == Method::Gsrs {
        let mut t = t0;
        for s in stretches {
            let time = s.length_m / v;
            let theta = -s.grade_percent / 100.0;
            let drag = g.drag_lb + g.drag_lb_mph2 * v_mph * v_mph;
            let before = ((w_lb * theta - drag) * v_mph / 375.0).max(0.0);
            let p_b = g.brake_hp(w_lb, theta, v_mph) * HP;
            energies[1] += before.min(g.engine_brake_hp) * HP * time;
            energies[2] += p_b * time;
            t = g.law.after_stretch(t, v, p_b, s.length_m);
        }
        return Descent { end_c: t, stop_k, energies, gear: 0 };
    }
    // The scenario's vehicle: in time, the endurance brakes at full demand under the control
    // unit's derating, the engine brake first, the service brakes taking the rest.
    let law = sc.service_brakes.gsrs;
    let veh = &sc.vehicle;
    let (t_cap, t_eb, gear) = endurance_brakes(sc, v, with_retarder);
    let omega = veh.propshaft_speed(v);
    let t_drag = veh.engine_drag_at(gear, v);
    let (p_cap, p_eb_cap) = (t_cap * omega, t_eb * omega);
    let mut lumps = Lumps::start(&HeatPath::of(sc));
    let h_max = lumps.max_step_s().max(1e-3);
    let mut t = t0;
    for s in stretches {
        // The braking power the stretch needs at `v` with the drag alone: m_eq·a·v, at least 0.
        let a = acceleration(sc, v, s.grade_percent, t_drag);
        let need = (a * veh.equivalent_mass() * v).max(0.0);
        let p_eb = need.min(p_eb_cap);
        let q = sc.engine_brake.coolant_heat_share * p_eb;
        let time = s.length_m / v;
        let steps = (time / h_max).ceil().max(1.0) as usize;
        let h = time / steps as f64;
        for _ in 0..steps {
            let p_ret = (need - p_eb).min(lumps.factor() * p_cap).max(0.0);
            let p_b = need - p_eb - p_ret;
            energies[0] += p_ret * h;
            energies[1] += p_eb * h;
            energies[2] += p_b * h;
            t = law.after_stretch(t, v, p_b, v * h);
            lumps.step(p_ret, q, h);
        }
    }
    Descent { end_c: t, stop_k, energies, gear }
}

/// The slowest speed the table rates [km/h]: a mass unsafe even there gets 0 (no safe speed);
/// slower, a descent would take longer than a day.
pub const SLOWEST_KM_H: f64 = 1.0;

/// The limit T_lim [°C].
pub fn limit_temperature_c() -> f64 {
    f_to_c(GsrsProcedure::PUBLISHED.limit_temperature_f)
}

/// The highest safe speed for `sc`'s mass, and the row (module docs).
pub fn row(sc: &Scenario, method: Method, stretches: &[Stretch], speed_limit_km_h: f64, with_retarder: bool) -> WssRow {
    let lim = limit_temperature_c();
    let margin = |v: f64| {
        let d = descend(sc, method, stretches, v, with_retarder);
        lim - (d.end_c + d.stop_k)
    };
    let top = speed_limit_km_h * KMH;
    let step = 2.0 * KMH;
    let (v, limited) = if margin(top) >= 0.0 {
        (top, true)
    } else {
        let mut hi = top;
        let mut lo = (top - step).max(0.0);
        while lo > 0.0 && margin(lo) < 0.0 {
            hi = lo;
            lo = (lo - step).max(0.0);
        }
        if lo <= 0.0 {
            // Unsafe down to the last step: the root lies between the slowest speed rated
            // and it, or no speed is safe.
            lo = SLOWEST_KM_H * KMH;
            if margin(lo) < 0.0 {
                let mut r = finish(sc, method, stretches, lo, false, with_retarder);
                (r.max_safe_speed_km_h, r.posted_speed_km_h, r.posted_speed_mph) = (0.0, 0.0, 0.0);
                return r;
            }
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if margin(mid) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-6 * KMH {
                break;
            }
        }
        (lo, false)
    };
    finish(sc, method, stretches, v, limited, with_retarder)
}

fn finish(sc: &Scenario, method: Method, stretches: &[Stretch], v: f64, limited: bool, with_retarder: bool) -> WssRow {
    let d = descend(sc, method, stretches, v, with_retarder);
    let total: f64 = d.energies.iter().sum();
    let share = |k: usize| if total > 0.0 { d.energies[k] / total } else { 0.0 };
    let v_kmh = v / KMH;
    WssRow {
        mass_kg: sc.vehicle.mass_kg,
        max_safe_speed_km_h: v_kmh,
        posted_speed_km_h: (v_kmh / 10.0 + 1e-9).floor() * 10.0,
        posted_speed_mph: (v / MPH / 5.0 + 1e-9).floor() * 5.0,
        brake_temperature_c: d.end_c,
        emergency_stop_k: d.stop_k,
        limit_temperature_c: limit_temperature_c(),
        retarder_share: share(0),
        engine_brake_share: share(1),
        speed_limited: limited,
        gear: d.gear,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::thermal::gsrs::MILE;

    fn truck(mass_lb: f64) -> Scenario {
        let mut sc = Scenario::default();
        sc.vehicle.mass_kg = mass_lb * LB;
        sc
    }

    #[test]
    fn the_published_weight_specific_speed_of_80000_lb() {
        // 80 000 lb on 6 % for 5 miles: T(L) + T_e = 467.06 °F at 40 mph (thermal::gsrs), 498.9
        // at 55 mph and 509.2 at 60: the highest safe speed 55.55 mph (bisection by hand on
        // the closed form), posted 55 mph, 80 km/h (89.4 km/h rounded down to 10).
        let stretches = [Stretch { length_m: 5.0 * MILE, grade_percent: -6.0 }];
        let r = row(&truck(80_000.0), Method::Gsrs, &stretches, 130.0, true);
        let mph = r.max_safe_speed_km_h * KMH / MPH;
        assert!((mph - 55.554).abs() < 0.01, "{mph} mph");
        assert_eq!(r.posted_speed_mph, 55.0);
        assert_eq!(r.posted_speed_km_h, 80.0);
        assert!(!r.speed_limited);
        // At the root the bottom temperature plus the stop is the limit.
        assert!((r.brake_temperature_c + r.emergency_stop_k - r.limit_temperature_c).abs() < 1e-3);
        assert_eq!(r.retarder_share, 0.0);
        // A grade too gentle to need brakes: the speed limit (1 % : W·θ = 800 lb < the drag and
        // the engine brake at every speed).
        // Too heavy for the grade at any speed: 0, with the brakes' temperature at 1 km/h
        // far above the limit (800 000 lb on 30 % at 0.62 mph: HP_b = (240 000 − 459)·0.621/375
        // − 63.3 = 333.6 hp, T∞ + K2·HP_b = 90 + 333.6/0.16505 = 2111 °F, reached within 5 miles).
        let steep = [Stretch { length_m: 5.0 * MILE, grade_percent: -30.0 }];
        let r = row(&truck(800_000.0), Method::Gsrs, &steep, 130.0, true);
        assert_eq!((r.max_safe_speed_km_h, r.posted_speed_km_h, r.posted_speed_mph), (0.0, 0.0, 0.0), "{r:?}");
        assert!(r.brake_temperature_c + r.emergency_stop_k > r.limit_temperature_c, "{r:?}");
        let gentle = [Stretch { length_m: 5.0 * MILE, grade_percent: -1.0 }];
        let r = row(&truck(80_000.0), Method::Gsrs, &gentle, 100.0, true);
        assert!(r.speed_limited && (r.max_safe_speed_km_h - 100.0).abs() < 1e-9, "{r:?}");
    }
}

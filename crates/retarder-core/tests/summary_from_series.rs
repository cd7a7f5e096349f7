//! Every figure of summary.json, recomputed from the time series alone (and the scenario's
//! parameters), at every level: the vehicle, the whole chain, the valve and the brake.
//!
//! Each test flattens the summary into its leaves (JSON pointers) and requires each numeric or
//! boolean leaf either to be recomputed here from the rows, or to be named in a short list of
//! figures that are not the rows' (the solver's work, the wall time, echoes of the scenario), so a
//! figure added later without a recomputation fails here.

use retarder_core::constants::KMH;
use retarder_core::control::{ControlMode, Signal};
use retarder_core::params::Value;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::{run_level, TimeSeries};
use serde_json::Value as Json;
use std::collections::BTreeMap;

mod support;

/// The leaves of a JSON value: pointer → value (arrays of objects by index, arrays of numbers
/// as one leaf).
fn leaves(v: &Json, at: String, out: &mut BTreeMap<String, Json>) {
    match v {
        Json::Object(m) => m.iter().for_each(|(k, x)| leaves(x, format!("{at}/{k}"), out)),
        Json::Array(a) if a.iter().any(|x| x.is_object()) => {
            a.iter().enumerate().for_each(|(i, x)| leaves(x, format!("{at}/{i}"), out))
        }
        other => {
            out.insert(at, other.clone());
        }
    }
}

/// What the test expects of each leaf.
#[derive(Default)]
struct Expected {
    /// Recomputed numbers (with their relative tolerance).
    numbers: BTreeMap<String, (f64, f64)>,
    /// Recomputed flags and absent (null) figures.
    exact: BTreeMap<String, Json>,
}

impl Expected {
    fn num(&mut self, p: &str, x: f64) {
        self.numbers.insert(p.to_string(), (x, 1e-9));
    }
    fn near(&mut self, p: &str, x: f64, rel: f64) {
        self.numbers.insert(p.to_string(), (x, rel));
    }
    fn opt(&mut self, p: &str, x: Option<f64>) {
        match x {
            Some(x) => self.num(p, x),
            None => {
                self.exact.insert(p.to_string(), Json::Null);
            }
        }
    }
    fn flag(&mut self, p: &str, b: bool) {
        self.exact.insert(p.to_string(), Json::Bool(b));
    }

    /// Every leaf is recomputed or named as not the rows' figure.
    fn check(&self, summary: &Json, not_from_rows: &[&str]) {
        let mut all = BTreeMap::new();
        leaves(summary, String::new(), &mut all);
        for (p, v) in &all {
            if let Some(&(x, rel)) = self.numbers.get(p) {
                let got = v.as_f64().unwrap_or_else(|| panic!("{p} = {v}, expected {x}"));
                assert!((got - x).abs() <= rel * x.abs().max(1e-6), "{p}: summary {got}, from the rows {x}");
            } else if let Some(e) = self.exact.get(p) {
                assert_eq!(v, e, "{p}");
            } else if v.is_number() || v.is_boolean() {
                assert!(
                    not_from_rows.iter().any(|n| p.starts_with(n)),
                    "{p} = {v}: a summary figure that no test recomputes from the rows"
                );
            }
        }
        for p in self.numbers.keys().chain(self.exact.keys()) {
            assert!(all.contains_key(p), "{p} is not in the summary");
        }
    }
}

fn max(y: &[f64]) -> f64 {
    y.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}
fn min(y: &[f64]) -> f64 {
    y.iter().copied().fold(f64::INFINITY, f64::min)
}
fn time_mean(t: &[f64], y: &[f64]) -> f64 {
    let area: f64 = (1..t.len()).map(|i| 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1])).sum();
    area / (t[t.len() - 1] - t[0])
}
fn last(y: &[f64]) -> f64 {
    y[y.len() - 1]
}

/// The vehicle's figures (both the vehicle and the full level report them).
fn vehicle_figures(sc: &Scenario, s: &TimeSeries, e: &mut Expected) {
    let c = |n: &str| s.column(n);
    let (t, x, v, z) = (c("time_s"), c("distance_m"), c("speed_km_h"), c("elevation_m"));
    let n = t.len();
    e.num("/end_time_s", last(&t));
    e.num("/output_rows", n as f64);
    e.num("/distance_m", last(&x) - x[0]);
    e.num("/start_elevation_m", z[0]);
    e.num("/end_elevation_m", last(&z));
    e.num("/elevation_drop_m", z[0] - last(&z));
    e.num("/initial_speed_km_h", v[0]);
    e.num("/final_speed_km_h", last(&v));
    e.num("/min_speed_km_h", min(&v));
    e.num("/max_speed_km_h", max(&v));
    e.num("/mean_speed_km_h", time_mean(&t, &v));
    e.num("/max_retarder_torque_nm", max(&c("retarder_torque_nm")));
    e.num("/max_retarder_power_w", max(&c("retarder_power_w")));
    e.num("/mean_retarder_power_w", time_mean(&t, &c("retarder_power_w")));
    e.num("/max_filling", max(&c("filling")));
    e.num("/torque_limited_fraction", c("torque_limited").iter().sum::<f64>() / n as f64);
    let gear = c("gear");
    e.num("/gear_shifts", (1..n).filter(|&i| gear[i] != gear[i - 1]).count() as f64);
    e.num("/max_engine_speed_rpm", max(&c("engine_speed_rpm")).max(0.0));
    let fs = c("service_brake_force_n");
    e.num("/max_service_brake_force_n", max(&fs).max(0.0));
    e.num("/service_brake_time_s", (1..n).filter(|&i| fs[i - 1] > 0.0).map(|i| t[i] - t[i - 1]).sum());
    let mu = c("adhesion_used");
    e.num("/max_adhesion_used", max(&mu));
    e.num("/road_adhesion", sc.road.adhesion);
    // Adhesion intervals: the runs of rows with adhesion_exceeded = 1.
    let exceeded = c("adhesion_exceeded");
    let mut k = 0;
    let mut i = 0;
    while i < n {
        if exceeded[i] > 0.5 {
            let j = (i..n).take_while(|&j| exceeded[j] > 0.5).last().unwrap();
            e.num(&format!("/adhesion_exceeded/{k}/start_s"), t[i]);
            e.num(&format!("/adhesion_exceeded/{k}/end_s"), t[j]);
            e.num(&format!("/adhesion_exceeded/{k}/start_distance_m"), x[i]);
            e.num(&format!("/adhesion_exceeded/{k}/max_adhesion_used"), max(&mu[i..=j]));
            k += 1;
            i = j + 1;
        } else {
            i += 1;
        }
    }
    // The energy balance from the cumulative energy columns of the last row.
    let en = |k: &str| last(&c(&format!("energy_{k}_j")));
    let kin = c("kinetic_energy_j");
    let dk = last(&kin) - kin[0];
    let (g, r, d, a, ro, se, fd) =
        (en("gravity"), en("retarder"), en("drag"), en("air"), en("rolling"), en("service"), en("final_drive"));
    for (k, val) in [("gravity", g), ("retarder", r), ("drag", d), ("air", a), ("rolling", ro), ("service", se)] {
        e.num(&format!("/energy/{k}_j"), val);
    }
    e.num("/energy/final_drive_j", fd);
    e.num("/energy/kinetic_change_j", dk);
    // The parts' work at the propeller shaft: the engine brake's (the oil lump does none).
    let pw = s.index("engine_brake_energy_j").map_or(0.0, |_| last(&c("engine_brake_energy_j")));
    let residual = g - (dk + r + d + a + ro + se + fd + pw);
    e.near("/energy/residual_j", residual, 1e-6);
    let scale = g.abs().max(dk.abs() + r.abs() + d.abs() + a.abs() + ro.abs() + se.abs() + pw.abs());
    e.near("/energy/relative_residual", residual.abs() / scale, 1e-6);
    e.num("/energy/retarder_share", r / g);
    // The constant-speed figures: the first row after the last one outside ±0.5 km/h.
    if let ControlMode::ConstantSpeed { set_speed_m_s: set, .. } = sc.control.mode {
        let vset = c("set_speed_km_h");
        let err: Vec<f64> = (0..n).map(|i| v[i] - vset[i]).collect();
        e.num("/speed_hold/set_speed_m_s", set);
        e.num("/speed_hold/set_speed_km_h", set / KMH);
        e.num("/speed_hold/max_error_km_h", err.iter().map(|x| x.abs()).fold(0.0, f64::max));
        let band = 0.5;
        e.num("/speed_hold/band_km_h", band);
        let settle = match (0..n).rev().find(|&i| err[i].abs() > band + 1e-12) {
            None => Some(0),
            Some(i) if i + 1 < n => Some(i + 1),
            Some(_) => None,
        };
        e.opt("/speed_hold/settling_time_s", settle.map(|i| t[i]));
        // The hold counts from the row that ends the approach through the band: the first from
        // the settling row on whose error has changed sign or no longer shrinks (against the
        // row before); a run that starts in the band from its first row; an approach that
        // lasts to the end, its last row.
        let hold = settle.map(|i| {
            (i..n).find(|&k| k == 0 || err[k] * err[k - 1] <= 0.0 || err[k].abs() >= err[k - 1].abs()).map_or(
                (err[n - 1].abs(), err[n - 1]),
                |h| {
                    let mean = if h + 1 < n { time_mean(&t[h..], &err[h..]) } else { err[h] };
                    (err[h..].iter().map(|x| x.abs()).fold(0.0, f64::max), mean)
                },
            )
        });
        e.opt("/speed_hold/max_error_after_settling_km_h", hold.map(|h| h.0));
        e.opt("/speed_hold/mean_error_after_settling_km_h", hold.map(|h| h.1));
        // The ripple of the current the unit asks for (before the driver's jump): 10 s windows on the grid from 0 that hold the speed within
        // the band and brake in every row; in each, the range of the current about its
        // least-squares line; the median over them.
        let ripple = s.index("current_request_a").and_then(|_| {
            let i_c = c("current_request_a");
            let mut windows: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
            (0..n).for_each(|k| windows.entry((t[k] / 10.0).floor() as i64).or_default().push(k));
            let mut r: Vec<f64> = windows
                .values()
                .filter(|rows| rows.len() >= 3 && rows.iter().all(|&k| i_c[k] > 0.0 && err[k].abs() <= band + 1e-9))
                .map(|rows| {
                    let m = rows.len() as f64;
                    let mt = rows.iter().map(|&k| t[k]).sum::<f64>() / m;
                    let mi = rows.iter().map(|&k| i_c[k]).sum::<f64>() / m;
                    let sxx: f64 = rows.iter().map(|&k| (t[k] - mt).powi(2)).sum();
                    let b = rows.iter().map(|&k| (t[k] - mt) * (i_c[k] - mi)).sum::<f64>() / sxx;
                    let res: Vec<f64> = rows.iter().map(|&k| i_c[k] - mi - b * (t[k] - mt)).collect();
                    max(&res) - min(&res)
                })
                .collect();
            r.sort_by(f64::total_cmp);
            let m = r.len();
            (m > 0).then(|| if m % 2 == 1 { r[m / 2] } else { 0.5 * (r[m / 2 - 1] + r[m / 2]) })
        });
        match ripple {
            Some(x) => e.near("/speed_hold/current_ripple_a", x, 1e-6),
            None => e.opt("/speed_hold/current_ripple_a", None),
        }
    }
}

/// The coach holding 60 km/h on −4 % then −12 % with 150 kW of engine heat and the torque
/// limited to 1800 N m: the limit binds, the coolant derates, the service brakes help and fade.
fn hard_coach() -> Scenario {
    support::coach(&hard_coach_keys())
}

/// The keys of [`hard_coach`].
fn hard_coach_keys() -> Vec<(&'static str, Value)> {
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("initial.coolant_temperature_c", Value::Num(94.0)),
        ("thermal.engine_heat_w", Value::Num(150e3)),
        ("retarder.max_torque_nm", Value::Num(1800.0)),
        // Small brakes, poorly cooled, so that they fade.
        ("service_brakes.heat_capacity_j_k", Value::Num(60e3)),
        ("service_brakes.cooling_w_k", Value::Num(40.0)),
        ("service_brakes.cooling_speed_w_s_k_m", Value::Num(12.0)),
        ("simulation.output_interval_s", Value::Num(0.2)),
        ("route.segments", Value::Array(vec![support::piece(1500.0, -4.0), support::piece(3000.0, -12.0)])),
    ]);
    keys
}

/// The whole chain's figures, with its parts' where the run has them (the engine brake's work
/// and coolant heat, the oil lump's exchanger heat and protection).
fn chain_figures(sc: &Scenario, s: &TimeSeries, e: &mut Expected) {
    vehicle_figures(sc, s, e);
    let c = |n: &str| s.column(n);
    let (t, x, v) = (c("time_s"), c("distance_m"), c("speed_km_h"));
    let n = t.len();
    let (derate, cool, tb, fs, vset) = (
        c("derate_factor"),
        c("coolant_temperature_c"),
        c("service_brake_temperature_c"),
        c("service_brake_force_n"),
        c("set_speed_km_h"),
    );
    let first = |pred: &dyn Fn(usize) -> bool| (0..n).find(|&i| pred(i));
    let i_der = first(&|i| derate[i] < 1.0);
    e.opt("/thermal/derating_start_time_s", i_der.map(|i| t[i]));
    e.opt("/thermal/derating_start_distance_m", i_der.map(|i| x[i]));
    e.num("/thermal/min_derate_factor", min(&derate).min(1.0));
    e.num("/thermal/peak_coolant_temperature_c", max(&cool));
    e.num("/thermal/final_coolant_temperature_c", last(&cool));
    let e_ret = last(&c("energy_retarder_j"));
    let (e_rad, e_eng) = (last(&c("heat_radiator_j")), last(&c("heat_engine_j")));
    e.num("/thermal/retarder_heat_j", e_ret);
    e.num("/thermal/radiator_heat_j", e_rad);
    // The parts' heat into the coolant: the engine brake's share and the oil's exchanger; with
    // an oil lump the retarder's heat reaches the coolant only through it.
    let col_last = |n: &str| s.index(n).map(|_| last(&c(n)));
    let (q_eb, q_hx) = (col_last("engine_brake_coolant_heat_j"), col_last("retarder_oil_exchanger_heat_j"));
    let part_heat = (q_eb.is_some() || q_hx.is_some()).then(|| q_eb.unwrap_or(0.0) + q_hx.unwrap_or(0.0));
    if let Some(q) = part_heat {
        e.num("/thermal/part_heat_j", q);
    }
    let direct = if q_hx.is_some() { 0.0 } else { e_ret };
    let stored = sc.thermal.coolant_heat_capacity_j_k * (last(&cool) - cool[0]);
    let scale =
        e_ret.abs().max(e_rad.abs()).max(stored.abs()).max(e_eng.abs()).max(part_heat.unwrap_or(0.0).abs()).max(1.0);
    let sources = direct + e_eng + part_heat.unwrap_or(0.0);
    e.near("/thermal/heat_balance_relative_residual", (sources - stored - e_rad).abs() / scale, 1e-6);
    if s.index("retarder_oil_temperature_c").is_some() {
        let (t_oil, f_oil) = (c("retarder_oil_temperature_c"), c("oil_derate_factor"));
        e.num("/thermal/retarder_oil/peak_temperature_c", max(&t_oil));
        e.num("/thermal/retarder_oil/min_derate_factor", min(&f_oil).min(1.0));
        let i_oil = first(&|i| f_oil[i] < 1.0);
        e.opt("/thermal/retarder_oil/protection_start_time_s", i_oil.map(|i| t[i]));
        e.opt("/thermal/retarder_oil/protection_start_distance_m", i_oil.map(|i| x[i]));
    }
    e.num("/service_brakes/peak_temperature_c", max(&tb));
    e.flag("/service_brakes/fade_warning", max(&tb) > sc.service_brakes.fade_temperature_c);
    e.opt(
        "/service_brakes/fade_start_distance_m",
        first(&|i| tb[i] > sc.service_brakes.fade_temperature_c).map(|i| x[i]),
    );
    e.opt("/service_brakes/first_use_distance_m", first(&|i| fs[i] > 0.0).map(|i| x[i]));
    let total = last(&c("energy_gravity_j")) - (last(&c("kinetic_energy_j")) - c("kinetic_energy_j")[0]);
    for (k, col) in [
        ("retarder", "retarder"),
        ("engine_drag", "drag"),
        ("air", "air"),
        ("rolling", "rolling"),
        ("service_brakes", "service"),
        ("final_drive", "final_drive"),
    ] {
        e.num(&format!("/energy_shares/{k}"), last(&c(&format!("energy_{col}_j"))) / total);
    }
    // The sustained power is the radiator's at the derating start, less the engine's heat:
    // parameters.
    e.num(
        "/thermal/sustained_power_w",
        sc.thermal.radiator_conductance_w_k * (sc.thermal.derate_start_c - sc.thermal.ambient_temperature_c)
            - sc.thermal.engine_heat_w,
    );
    if let Some(w) = col_last("engine_brake_energy_j") {
        e.num("/energy_shares/by_part/engine_brake", w / total);
        e.num("/energy_shares/part", w / total);
        e.num("/energy/part_j", w);
    }
    let i_vmax = (0..n).find(|&i| v[i] == max(&v)).unwrap();
    e.num("/max_speed_distance_m", x[i_vmax]);
    let margin = sc.driver.margin_m_s / KMH;
    e.num("/time_above_limit_s", (1..n).filter(|&i| v[i - 1] > vset[i - 1] + margin).map(|i| t[i] - t[i - 1]).sum());
    // The brake's response is a brake-level run of its own (tested with that level below).
}

#[test]
fn the_whole_chains_summary_is_its_rows() {
    let sc = hard_coach();
    let r = run_level(&sc, &mut |_| {}).expect("run");
    let s = r.series();
    let summary = r.summary_json();
    let c = |n: &str| s.column(n);
    // A run that tests something: each of these happens in it.
    let limited = c("torque_limited");
    assert!(limited.iter().any(|&l| l > 0.5) && limited.iter().any(|&l| l < 0.5), "the limit binds at times");
    assert!(c("derate_factor").iter().any(|&d| d < 1.0), "the coolant derates");
    assert!(max(&c("service_brake_temperature_c")) > sc.service_brakes.fade_temperature_c, "the brakes fade");
    assert!(summary["speed_hold"]["current_ripple_a"].is_number(), "windows that hold the speed and brake");

    let mut e = Expected::default();
    chain_figures(&sc, s, &mut e);
    e.check(&summary, &["/solver/", "/wall_time_s", "/real_time_factor", "/brake_response/"]);
}

/// The hard coach with every endurance brake: a compression-release engine brake blended
/// with the retarder, and the retarder's oil as a lump behind a small exchanger (3 kW/K) with
/// its protection from 115 °C, so that it acts beside the coolant's derating.
#[test]
fn the_endurance_brakes_summary_is_its_rows() {
    let mut keys = hard_coach_keys();
    keys.extend([
        ("engine_brake.kind", Value::Str("compression_release".into())),
        ("retarder_oil.model", Value::Str("lump".into())),
        ("retarder_oil.exchanger_conductance_w_k", Value::Num(3e3)),
        ("control.oil_derate_start_c", Value::Num(115.0)),
    ]);
    let sc = support::coach(&keys);
    let r = run_level(&sc, &mut |_| {}).expect("run");
    let s = r.series();
    let c = |n: &str| s.column(n);
    assert!(max(&c("engine_brake_power_w")) > 0.0, "the engine brake brakes");
    assert!(min(&c("oil_derate_factor")) < 1.0, "the oil protection acts");
    let mut e = Expected::default();
    chain_figures(&sc, s, &mut e);
    e.check(&r.summary_json(), &["/solver/", "/wall_time_s", "/real_time_factor", "/brake_response/"]);
}

#[test]
fn the_vehicle_levels_summary_is_its_rows() {
    // The paper's bus holding 50 km/h over a sine route with the service brakes; the filling
    // limit binds on the steep half (T_max lowered to 450 N m).
    let mut keys = vec![
        ("control.mode", Value::Str("constant_speed".into())),
        ("retarder.max_torque_nm", Value::Num(450.0)),
        ("simulation.duration_s", Value::Num(900.0)),
    ];
    let mut sine = Value::table();
    sine.set_path("mean_percent", Value::Num(-2.0));
    sine.set_path("amplitude_percent", Value::Num(1.5));
    sine.set_path("wavelength_m", Value::Num(3000.0));
    keys.push(("route.sine", sine));
    let mut input = Value::table();
    for (k, x) in keys {
        input.set_path(k, x);
    }
    let sc = retarder_core::params::resolve(&input, "bus", &retarder_core::params::NoFiles).unwrap().scenario;
    assert_eq!(sc.level, ModelLevel::Vehicle);
    let r = run_level(&sc, &mut |_| {}).expect("run");
    let limited = r.series().column("torque_limited");
    assert!(limited.iter().any(|&l| l > 0.5), "the limit binds at times");
    let mut e = Expected::default();
    vehicle_figures(&sc, r.series(), &mut e);
    e.check(&r.summary_json(), &["/solver/", "/wall_time_s", "/real_time_factor"]);
}

/// The 10–90 % rise time, t95 and overshoot of a step, by linear interpolation between rows.
fn step(e: &mut Expected, at: &str, t: &[f64], y: &[f64], t_step: f64) {
    let i0 = t.iter().rposition(|&ti| ti <= t_step).unwrap();
    let (y0, yf) = (y[i0], last(y));
    let ch = yf - y0;
    let cross = |level: f64| {
        (i0..t.len() - 1).find_map(|i| {
            let (a, b) = ((y[i] - level) * ch.signum(), (y[i + 1] - level) * ch.signum());
            (a < 0.0 && b >= 0.0).then(|| t[i] + (y[i] - level) / (y[i] - y[i + 1]) * (t[i + 1] - t[i]))
        })
    };
    e.num(&format!("{at}/step_time_s"), t_step);
    e.num(&format!("{at}/initial_value"), y0);
    e.num(&format!("{at}/final_value"), yf);
    e.opt(&format!("{at}/rise_time_10_90_s"), cross(y0 + 0.9 * ch).zip(cross(y0 + 0.1 * ch)).map(|(b, a)| b - a));
    let last_out = (i0..y.len()).rev().find(|&i| (y[i] - yf).abs() > 0.05 * ch.abs());
    e.opt(&format!("{at}/t95_s"), last_out.map_or(Some(0.0), |i| (i + 1 < y.len()).then(|| t[i + 1] - t_step)));
    let peak = if ch > 0.0 { max(&y[i0..]) } else { min(&y[i0..]) };
    e.num(&format!("{at}/overshoot_percent"), ((peak - yf) / ch * 100.0).max(0.0));
}

/// The valve's figures: pressures, temperature, the air balance from the integrated mass flows.
fn valve_figures(sc: &Scenario, s: &TimeSeries, e: &mut Expected, volume: &dyn Fn(usize) -> f64) {
    let c = |n: &str| s.column(n);
    let (t, p, i) = (c("time_s"), c("sump_pressure_gauge_pa"), c("coil_current_a"));
    let n = t.len();
    e.num("/end_time_s", last(&t));
    e.num("/output_rows", n as f64);
    e.num("/final_pressure_gauge_pa", last(&p));
    e.num("/max_pressure_gauge_pa", max(&p));
    e.num("/final_chamber_temperature_k", last(&c("chamber_temperature_k")));
    let (reg, capped) = {
        let v = &sc.valve;
        let k = if v.feedback_area_m2 > 0.0 { v.coil_force_n_a * last(&i) / v.feedback_area_m2 } else { f64::INFINITY };
        (k.min(v.supply_pressure_gauge_pa), k > v.supply_pressure_gauge_pa)
    };
    e.num("/regulated_pressure_gauge_pa", reg);
    e.flag("/regulated_pressure_limited_by_supply", capped);
    // Isothermal air mass m = P·V/(R·T_s) (the air_mass_kg column, checked here) against the air
    // that came in and went out (the cumulative columns).
    let rt = sc.air.gas_constant_j_kg_k * sc.air.temperature_k;
    let m = |k: usize| (p[k] + sc.ambient.pressure_pa) * volume(k) / rt;
    let mass = c("air_mass_kg");
    assert!((0..n).all(|k| (mass[k] - m(k)).abs() <= 1e-9 * m(k)), "air_mass_kg is P·V/(R·T_s)");
    let (a_in, a_out) = (c("air_in_kg"), c("air_out_kg"));
    let moved = (last(&a_in) - a_in[0]) - (last(&a_out) - a_out[0]);
    let m1 = m(n - 1);
    e.near("/air_mass_balance_relative", ((m1 - m(0)) - moved).abs() / m1, 1e-6);
    // The mass flow columns integrate to the cumulative ones (trapezoids, to the rows' spacing).
    let (fin, fout) = (c("air_mass_flow_in_kg_s"), c("air_mass_flow_out_kg_s"));
    let traps: f64 = (1..n).map(|k| 0.5 * (fin[k] + fin[k - 1] - fout[k] - fout[k - 1]) * (t[k] - t[k - 1])).sum();
    assert!((traps - moved).abs() <= 0.05 * (last(&a_in) - a_in[0]).abs().max(1e-12), "{traps} vs {moved}");
    // Mode switches the rows show are at most the switches (two may fall between rows).
    let mode = c("spool_mode");
    let seen = (1..n).filter(|&k| mode[k] != mode[k - 1]).count() as f64;
    e.near("/spool_mode_switches", seen, 0.0);
}

#[test]
fn the_valve_and_brake_levels_summaries_are_their_rows() {
    // A current step into the sump's air space at the brake level, rows every 1 ms: the
    // pressure, the filling and the torque each step once.
    let mut input = Value::table();
    for (k, x) in [
        ("model.level", Value::Str("brake".into())),
        ("control.mode", Value::Str("current".into())),
        ("simulation.duration_s", Value::Num(4.0)),
        ("simulation.output_interval_s", Value::Num(0.001)),
    ] {
        input.set_path(k, x);
    }
    let mut step_signal = Value::table();
    for (k, x) in [
        ("kind", Value::Str("step".into())),
        ("time_s", Value::Num(0.5)),
        ("before", Value::Num(0.0)),
        ("after", Value::Num(0.8)),
    ] {
        step_signal.set_path(k, x);
    }
    input.set_path("control.current_a", step_signal);
    let sc = retarder_core::params::resolve(&input, "brake", &retarder_core::params::NoFiles)
        .unwrap_or_else(|e| panic!("{e:?}"))
        .scenario;
    assert!(matches!(sc.control.mode, ControlMode::Current { current: Signal::Step { .. } }));
    let r = run_level(&sc, &mut |_| {}).expect("run");
    let s = r.series();
    let c = |n: &str| s.column(n);
    let mut e = Expected::default();
    let vol = c("chamber_volume_m3");
    valve_figures(&sc, s, &mut e, &|k| vol[k]);
    let t = c("time_s");
    step(&mut e, "/pressure_step", &t, &c("sump_pressure_gauge_pa"), 0.5);
    step(&mut e, "/brake/torque_step", &t, &c("retarder_torque_nm"), 0.5);
    let q = c("retarder_torque_nm");
    e.num("/brake/final_filling", last(&c("filling")));
    e.num("/brake/final_torque_nm", last(&q));
    e.num("/brake/max_torque_nm", max(&q));
    let i0 = t.iter().rposition(|&ti| ti <= 0.5).unwrap();
    let target = q[i0] + 0.9 * (last(&q) - q[i0]);
    let r90 = (i0..t.len()).find(|&k| q[k] >= target).map(|k| t[k] - 0.5);
    e.opt("/brake/response_time_90_s", r90);
    e.flag("/brake/meets_1_s_requirement", r90.unwrap() <= 1.0);
    e.num(
        "/brake/max_oil_conservation_error_m3",
        c("oil_conservation_error_m3").iter().map(|x| x.abs()).fold(0.0, f64::max),
    );
    // The filling clamp's switches: rows at the clamp (0 or p_max) entered or left.
    let p_max = sc.circuit.max_filling(&sc.sump);
    let filling = c("filling");
    let at_clamp: Vec<bool> = filling.iter().map(|&p| p <= 0.0 || p >= p_max).collect();
    e.near(
        "/brake/filling_limit_switches",
        (1..t.len()).filter(|&k| at_clamp[k] != at_clamp[k - 1]).count() as f64,
        0.0,
    );
    e.check(&r.summary_json(), &["/solver/", "/wall_time_s", "/real_time_factor"]);
}

/// The valve level on a staircase of currents 0 → 1 → 0 A in 0.1 A steps held 1.5 s each: the
/// static curve's levels are the last row of each step, its gain and offset the least-squares
/// line through them, its linearity the largest deviation and its hysteresis the largest
/// rising–falling difference at equal currents, both in % of the output span.
#[test]
fn the_valve_levels_staircase_summary_is_its_rows() {
    let up: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
    let currents: Vec<f64> = up.iter().copied().chain(up.iter().rev().skip(1).copied()).collect();
    let times: Vec<f64> = (0..currents.len()).map(|k| 1.5 * k as f64).collect();
    let mut input = Value::table();
    input.set_path("model.level", Value::Str("valve".into()));
    input.set_path("control.mode", Value::Str("current".into()));
    input.set_path("simulation.duration_s", Value::Num(1.5 * currents.len() as f64));
    input.set_path("simulation.output_interval_s", Value::Num(0.01));
    let mut table = Value::table();
    table.set_path("kind", Value::Str("table".into()));
    table.set_path("time_s", Value::Array(times.iter().map(|&t| Value::Num(t)).collect()));
    table.set_path("value", Value::Array(currents.iter().map(|&i| Value::Num(i)).collect()));
    table.set_path("hold", Value::Bool(true));
    input.set_path("control.current_a", table);
    let sc = retarder_core::params::resolve(&input, "stairs", &retarder_core::params::NoFiles)
        .unwrap_or_else(|e| panic!("{e:?}"))
        .scenario;
    let r = run_level(&sc, &mut |_| {}).expect("run");
    let s = r.series();
    let c = |n: &str| s.column(n);
    let mut e = Expected::default();
    let v0 = sc.chamber_volume_m3;
    valve_figures(&sc, s, &mut e, &|_| v0);
    let (t, p) = (c("time_s"), c("sump_pressure_gauge_pa"));
    let t_end = last(&t);
    // Each level's steady value: its last row before the next level starts (the run's last row
    // for the last level).
    let levels: Vec<(f64, f64)> = currents
        .iter()
        .enumerate()
        .map(|(k, &i)| {
            let end = times.get(k + 1).copied().unwrap_or(f64::INFINITY);
            let row = (0..t.len()).rev().find(|&j| t[j] < end - 1e-9 || (end.is_infinite() && t[j] <= t_end)).unwrap();
            (i, p[row])
        })
        .collect();
    let n = levels.len() as f64;
    let (mx, my) = (levels.iter().map(|l| l.0).sum::<f64>() / n, levels.iter().map(|l| l.1).sum::<f64>() / n);
    let gain = levels.iter().map(|l| (l.0 - mx) * (l.1 - my)).sum::<f64>()
        / levels.iter().map(|l| (l.0 - mx).powi(2)).sum::<f64>();
    let offset = my - gain * mx;
    let span =
        levels.iter().map(|l| l.1).fold(f64::MIN, f64::max) - levels.iter().map(|l| l.1).fold(f64::MAX, f64::min);
    let linearity = levels.iter().map(|l| (l.1 - offset - gain * l.0).abs()).fold(0.0, f64::max) / span * 100.0;
    let hysteresis =
        (0..10).map(|k| (levels[k].1 - levels[levels.len() - 1 - k].1).abs()).fold(0.0, f64::max) / span * 100.0;
    e.num("/staircase/static_gain", gain);
    e.num("/staircase/offset", offset);
    e.num("/staircase/linearity_percent", linearity);
    e.num("/staircase/hysteresis_percent", hysteresis);
    // The levels themselves: one leaf, [[current, pressure], …].
    let summary = r.summary_json();
    let got: Vec<(f64, f64)> = serde_json::from_value(summary["staircase"]["levels"].clone()).unwrap();
    assert_eq!(got, levels);
    assert!(gain > 1.8e5 && hysteresis > 0.0, "a staircase that tests something: {gain}, {hysteresis}");
    e.check(&summary, &["/solver/", "/wall_time_s", "/real_time_factor", "/staircase/levels"]);
}

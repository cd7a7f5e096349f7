//! The whole chain (model.level = "full"): conservation of energy and heat, the derating law,
//! the retarding chart against runs, and the approach to the filling-input level.
#![allow(clippy::field_reassign_with_default)]

use retarder_core::capability::chart;
use retarder_core::constants::KMH;
use retarder_core::control::{ControlMode, Signal};
use retarder_core::params::{resolve, NoFiles, Value};
use retarder_core::route::Route;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::full_level::{simulate, FullRunResult};
use retarder_core::sim::vehicle_level;

mod support;
use support::coach;

fn run(sc: &Scenario) -> FullRunResult {
    simulate(sc, &mut |_| {}).expect("full run")
}

fn cs(kmh: f64) -> Vec<(&'static str, Value)> {
    support::constant_speed(kmh)
}

/// Energy on a full descent with the service brakes working: the work of gravity is the
/// kinetic energy's change plus every loss, and the coolant's heat balances,
/// `∫P_ret dt + ∫P_eng dt = C·ΔT + ∫Q_rad dt`, both to 1e-6 at a tight tolerance.
#[test]
fn energy_and_heat_close_on_a_descent_with_service_brakes() {
    let mut extra = cs(60.0);
    extra.push((
        "route.segments",
        Value::Array(vec![
            Value::from_pairs([("length_m", Value::Num(1500.0)), ("grade_percent", Value::Num(-4.0))]),
            Value::from_pairs([("length_m", Value::Num(2500.0)), ("grade_percent", Value::Num(-22.0))]),
        ]),
    ));
    extra.push(("thermal.engine_heat_w", Value::Num(20e3)));
    extra.push(("simulation.rtol", Value::Num(1e-8)));
    extra.push(("simulation.atol", Value::Num(1e-8)));
    extra.push(("simulation.duration_s", Value::Num(400.0)));
    let sc = coach(&extra);
    let r = run(&sc);
    let s = &r.summary;
    assert!(s.vehicle.energy.service_j > 1e6, "the service brakes must work: {:?}", s.vehicle.energy);
    assert!(s.vehicle.energy.relative_residual < 1e-6, "energy {:?}", s.vehicle.energy);
    // The heat balance is linear in the states: the solver keeps it to rounding (docs/numerics.md).
    assert!(s.thermal.heat_balance_relative_residual < 1e-10, "heat {:?}", s.thermal);
    // And gravity's work is m·g·Δz of the route as driven.
    let x_end = r.series.last("distance_m").unwrap();
    let mg_dz = sc.vehicle.mass_kg * 9.80665 * (sc.route.elevation_at(0.0) - sc.route.elevation_at(x_end));
    assert!((s.vehicle.energy.gravity_j - mg_dz).abs() / mg_dz < 1e-6);
    // The retarder's heat went into the coolant: it warmed.
    assert!(s.thermal.peak_coolant_temperature_c > sc.initial.coolant_temperature_c + 1.0);
}

/// Derating: with a huge radiator none; with a small one it starts when the coolant reaches
/// T_derate (within one output step) and the ceiling of the current follows the linear law
/// `f = 1 − (1 − f_min)·(T − T_derate)/ΔT`.
#[test]
fn derating_starts_at_its_temperature_and_follows_the_linear_law() {
    let base = |ua: f64| {
        let mut extra = cs(60.0);
        extra.push(("route.grade_percent", Value::Num(-7.0)));
        extra.push(("simulation.duration_s", Value::Num(600.0)));
        extra.push(("thermal.radiator_conductance_w_k", Value::Num(ua)));
        extra.push(("thermal.min_derate_factor", Value::Num(0.2)));
        extra.push(("driver.service_brakes", Value::Bool(false)));
        coach(&extra)
    };
    let cool = run(&base(1e5));
    assert!(cool.summary.thermal.derating_start_time_s.is_none(), "{:?}", cool.summary.thermal);
    assert_eq!(cool.summary.thermal.min_derate_factor, 1.0);
    let sc = base(1500.0);
    let hot = run(&sc);
    let th = &hot.summary.thermal;
    let t_start = th.derating_start_time_s.expect("derates");
    let s = &hot.series;
    let (t, temp, f) = (s.column("time_s"), s.column("coolant_temperature_c"), s.column("derate_factor"));
    let dt = sc.simulation.output_interval_s;
    // The coolant crosses 95 °C within one output step of the derating's start (the control
    // unit samples every 0.1 s).
    let i_cross = temp.iter().position(|&c| c >= sc.thermal.derate_start_c).expect("reaches T_derate");
    assert!((t[i_cross] - t_start).abs() <= dt + 0.1 + 1e-9, "crossing {} vs derating {t_start}", t[i_cross]);
    // The factor is the linear law of the coolant temperature sampled at most 0.1 s earlier.
    let rate =
        temp.windows(2).zip(t.windows(2)).map(|(c, w)| ((c[1] - c[0]) / (w[1] - w[0])).abs()).fold(0.0, f64::max);
    for i in 0..t.len() {
        let law = 1.0 - 0.8 * ((temp[i] - 95.0) / 10.0).clamp(0.0, 1.0);
        assert!((f[i] - law).abs() <= 0.08 * rate * 0.1 + 1e-9, "t = {}: f = {} vs {law}", t[i], f[i]);
    }
    assert!(th.min_derate_factor < 0.95, "{th:?}");
    // The current stays under its derated ceiling.
    let (i, full) = (s.column("current_command_a"), s.column("full_current_a"));
    assert!((0..t.len()).all(|k| i[k] <= f[k] * full[k] + 1e-12));
}

/// The length of a lead-in [m]: a descent steepens over 10 pieces of 60 m.
const LEAD_IN_M: f64 = 600.0;

/// A descent that steepens to `grade` over [`LEAD_IN_M`], as a pass does, then keeps it.
fn lead_in(grade: f64) -> Value {
    let piece =
        |length: f64, g: f64| Value::from_pairs([("length_m", Value::Num(length)), ("grade_percent", Value::Num(g))]);
    let mut pieces: Vec<Value> = (1..=10).map(|k| piece(LEAD_IN_M / 10.0, grade * f64::from(k) / 10.0)).collect();
    pieces.push(piece(20e3, grade));
    Value::Array(pieces)
}

/// The retarding chart against runs, on a grid of grades at 60 km/h in 4th gear: constant speed
/// holds within 1 km/h where the chart says the grade is held, and the verdict says "needs
/// service brakes" where it says it is not. Short term: a coolant too large to warm (10 MJ/K)
/// over 120 s, so only the torque and power limits count. Sustained: the default coolant over
/// 15 min (its time constant C/UA is 67 s), so the radiator's heat sets the limit.
#[test]
fn the_capability_chart_predicts_holding_and_service_braking() {
    let probe = coach(&cs(60.0));
    let row = &chart(&probe, &[60.0 * KMH])[0];
    let held = row.gears[3].expect("gear 4 at 60 km/h").grade_percent;
    let (short, sustained) = (held.short_term, held.sustained);
    // Grades are negative: the sustained line is the less steep one.
    assert!(short < -2.0 && sustained < -2.0 && sustained > short, "chart {row:?}");
    let cases = [
        (short, 0.8, true, true),
        (short, 1.15, true, false),
        (sustained, 0.85, false, true),
        (sustained, 1.2, false, false),
    ];
    for (line, factor, short_term, holds) in cases {
        let grade = factor * line;
        let mut extra = cs(60.0);
        extra.push(("route.segments", lead_in(grade)));
        if short_term {
            extra.push(("simulation.duration_s", Value::Num(120.0)));
            extra.push(("thermal.coolant_heat_capacity_j_k", Value::Num(1e7)));
        } else {
            extra.push(("simulation.duration_s", Value::Num(900.0)));
            extra.push(("simulation.output_interval_s", Value::Num(1.0)));
        }
        let r = run(&coach(&extra));
        let s = &r.summary;
        let what = format!("{} × {} grade {grade:.2} %", if short_term { "short-term" } else { "sustained" }, factor);
        if holds {
            let t = r.series.column("time_s");
            let v = r.series.column("speed_km_h");
            // After the lead-in.
            let x = r.series.column("distance_m");
            let worst = (0..t.len()).filter(|&k| x[k] > LEAD_IN_M).map(|k| (v[k] - 60.0).abs()).fold(0.0, f64::max);
            assert!(worst < 1.0, "{what}: off by {worst:.3} km/h");
            assert!(s.service_brakes.first_use_distance_m.is_none(), "{what}: {}", s.verdict);
            assert!(s.verdict.starts_with("holds"), "{what}: {}", s.verdict);
        } else {
            assert!(s.verdict.starts_with("needs service brakes"), "{what}: {}", s.verdict);
        }
    }
}

/// With a slowly varying demand the valve and oil dynamics (a second) are fast against the
/// vehicle's (minutes). With a valve without hysteresis (zero lap, no friction) the full level
/// in filling mode follows the filling-input level: speed within 3 % after the first 30 s.
/// The valve without its dither has a static hysteresis: in its overlap (|x| ≤ p_w − R_h = 0.5 mm) the
/// centring springs and the friction hold the sump pressure anywhere within
/// `|p_y − K_fc·i/A_fb| ≤ (2k_s·|x| + F_c)/A_fb` (8.6 kPa at the overlap's edge, against 30 to
/// 60 kPa here) while the spool sticks: the open-loop filling is off by up to 0.08, which
/// the constant-speed mode corrects and the filling mode cannot.
#[test]
fn the_full_level_approaches_the_filling_input_level() {
    let demand = Value::from_pairs([
        ("kind", Value::Str("sine".into())),
        ("offset", Value::Num(0.45)),
        ("amplitude", Value::Num(0.25)),
        ("omega_rad_s", Value::Num(0.02)),
    ]);
    let with = |valve: &[(&'static str, Value)]| {
        let mut extra = vec![
            ("control.filling", demand.clone()),
            ("route.grade_percent", Value::Num(-5.0)),
            ("simulation.duration_s", Value::Num(400.0)),
            ("simulation.output_interval_s", Value::Num(0.5)),
            ("driver.service_brakes", Value::Bool(false)),
        ];
        extra.extend_from_slice(valve);
        coach(&extra)
    };
    let worst_speed_gap = |full: &Scenario| {
        let mut vehicle = full.clone();
        vehicle.level = ModelLevel::Vehicle;
        let a = run(full);
        let b = vehicle_level::simulate(&vehicle, &mut |_| {}).unwrap();
        let (t, va, vb) = (a.series.column("time_s"), a.series.column("speed_m_s"), b.series.column("speed_m_s"));
        assert_eq!(t.len(), vb.len());
        let gap = (0..t.len()).filter(|&i| t[i] >= 30.0).map(|i| (va[i] - vb[i]).abs() / vb[i]).fold(0.0, f64::max);
        (a, gap)
    };
    // Zero lap: the land is as wide as the hole (2·R_h = 4 mm).
    let ideal = with(&[("valve.spool_land_width_m", Value::Num(0.004)), ("valve.coulomb_friction_n", Value::Num(0.0))]);
    let (a, gap) = worst_speed_gap(&ideal);
    assert!(gap < 0.03, "ideal valve: speeds differ by {:.2} %", 100.0 * gap);
    let p = a.series.column("filling");
    assert!(p.iter().copied().fold(0.0, f64::max) > 0.6, "the chain moved the filling");

    // The Karnopp spool: no dither (the default's dither keeps it sliding, mode 3).
    let sc = with(&[("valve.dither_amplitude_a", Value::Num(0.0))]);
    let (a, gap) = worst_speed_gap(&sc);
    let v = &sc.valve;
    let s = &a.series;
    let (t, mode, x, p_y, i) = (
        s.column("time_s"),
        s.column("spool_mode"),
        s.column("spool_position_m"),
        s.column("sump_pressure_gauge_pa"),
        s.column("coil_current_a"),
    );
    let mut stuck = 0;
    for k in (0..t.len()).filter(|&k| t[k] >= 30.0 && mode[k] == 0.0) {
        stuck += 1;
        let band = (2.0 * v.spring_rate_n_m * x[k].abs() + v.coulomb_friction_n) / v.feedback_area_m2;
        let off = (p_y[k] - v.coil_force_n_a * i[k] / v.feedback_area_m2).abs();
        assert!(off <= band * (1.0 + 1e-6), "t = {}: p_y off by {off:.0} Pa, band {band:.0} Pa", t[k]);
    }
    // The spool sticks most of the time, and the hysteresis is what separates the levels.
    assert!(stuck * 2 > t.len(), "stuck in {stuck} of {} rows", t.len());
    assert!(gap > 0.03, "the default valve's hysteresis should show: {:.2} %", 100.0 * gap);
}

/// Bad input names its keys.
#[test]
fn bad_full_level_input_names_the_keys() {
    let try_with = |pairs: &[(&str, Value)]| {
        let mut v = Value::table();
        v.set_path("model.level", Value::Str("full".into()));
        for (k, x) in pairs {
            v.set_path(k, x.clone());
        }
        resolve(&v, "bad", &NoFiles).err().map(|e| e.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))
    };
    let stage6 = try_with(&[("control.mode", Value::Str("stage".into())), ("control.stage", Value::Int(6))]);
    assert!(stage6.unwrap().contains("control.stage"));
    let neg = try_with(&[
        ("control.mode", Value::Str("constant_speed".into())),
        ("control.set_speed_km_h", Value::Num(-10.0)),
    ]);
    assert!(neg.unwrap().contains("control.set_speed_km_h: expected a number in (0, 300], got -10"));
    let out_of_order = try_with(&[
        ("control.mode", Value::Str("stage".into())),
        (
            "control.stage_schedule",
            Value::from_pairs([
                ("distance_m", Value::numbers(&[0.0, 2000.0, 1000.0])),
                ("stage", Value::numbers(&[1.0, 3.0, 2.0])),
            ]),
        ),
    ]);
    assert!(out_of_order.unwrap().contains("control.stage_schedule.distance_m[2]: expected strictly increasing"));
    let band0 = try_with(&[("thermal.derate_band_k", Value::Num(0.0))]);
    assert!(band0.unwrap().contains("thermal.derate_band_k: expected a number in (0, 100], got 0"));
    // A stage schedule replaces the single stage.
    let ok = try_with(&[
        ("control.mode", Value::Str("stage".into())),
        (
            "control.stage_schedule",
            Value::from_pairs([("time_s", Value::numbers(&[0.0, 60.0])), ("stage", Value::numbers(&[2.0, 5.0]))]),
        ),
    ]);
    assert!(ok.is_none(), "{ok:?}");
}

/// A stage schedule over distance changes the demand where it says.
#[test]
fn a_stage_schedule_over_distance_switches_the_stage() {
    let mut sc = coach(&[("control.mode", Value::Str("stage".into())), ("control.stage", Value::Int(1))]);
    sc.control.mode = ControlMode::Stage { stage: 1, demands: retarder_core::control::default_stage_demands() };
    sc.control.stage_schedule =
        Some(retarder_core::control::unit::StageSchedule::Distance { at: vec![0.0, 500.0], stage: vec![1, 5] });
    sc.route = Route::constant(-6.0, Some(1500.0));
    sc.simulation.duration_s = 200.0;
    let r = run(&sc);
    let (x, u) = (r.series.column("distance_m"), r.series.column("brake_demand"));
    for i in 0..x.len() {
        // The control unit samples every 0.1 s: the switch lands within one sample (≤ 2.5 m).
        if x[i] < 497.0 {
            assert_eq!(u[i], 0.2, "x = {}", x[i]);
        } else if x[i] > 503.0 {
            assert_eq!(u[i], 1.0, "x = {}", x[i]);
        }
    }
    let _ = Signal::Constant(0.0);
}

/// A speed limit on a route piece lowers the set speed there, at the vehicle level and the
/// full level alike: 60 km/h, then 40 km/h from km 2 on a constant −6 %; the speed settles
/// within 1 km/h of each, and the speed-hold figures are against the limit in force.
#[test]
fn a_speed_limit_lowers_the_set_speed_at_both_levels() {
    let mut extra = cs(60.0);
    extra.push(("route.grade_percent", Value::Num(-6.0)));
    extra.push((
        "control.speed_limits",
        Value::from_pairs([
            ("distance_m", Value::numbers(&[0.0, 2000.0])),
            ("speed_km_h", Value::numbers(&[80.0, 40.0])),
        ]),
    ));
    extra.push(("simulation.duration_s", Value::Num(400.0)));
    let full = coach(&extra);
    // The vehicle level with its own default gains.
    extra.push(("model.level", Value::Str("vehicle".into())));
    let vehicle = coach(&extra);
    let a = run(&full);
    let b = vehicle_level::simulate(&vehicle, &mut |_| {}).unwrap();
    for (name, series, hold) in
        [("full", &a.series, a.summary.vehicle.speed_hold), ("vehicle", &b.series, b.summary.speed_hold)]
    {
        let (x, v) = (series.column("distance_m"), series.column("speed_km_h"));
        let near = |lo: f64, hi: f64, target: f64| {
            (0..x.len()).filter(|&i| x[i] > lo && x[i] < hi).map(|i| (v[i] - target).abs()).fold(0.0, f64::max)
        };
        assert!(near(1000.0, 2000.0, 60.0) < 1.0, "{name}: before the limit {}", near(1000.0, 2000.0, 60.0));
        assert!(x.last().unwrap() > &3500.0, "{name}: the run must pass the limit well");
        assert!(
            near(3000.0, f64::INFINITY, 40.0) < 1.0,
            "{name}: under the limit {}",
            near(3000.0, f64::INFINITY, 40.0)
        );
        let hold = hold.expect("constant speed");
        let mean = hold.mean_error_after_settling_km_h.expect("settles under the limit");
        assert!(mean.abs() < 0.5, "{name}: {hold:?}");
    }
}

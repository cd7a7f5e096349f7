//! Weight-specific speeds (retarder_core::wss, docs/wss.md) against runs of the whole chain
//! with the GSRS brake law, and the retarder's part in them.

use retarder_core::scenario::Scenario;
use retarder_core::sim::{run_level, LevelResult};
use retarder_core::thermal::gsrs::{f_to_c, GsrsLaw};
use retarder_core::wss::{row, Method, Stretch};
use retarder_io::validate::load_scenario;
use std::path::PathBuf;

fn truck(sets: &[String]) -> Scenario {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/truck-vr3250-oil-heat.toml");
    load_scenario(&file, sets).unwrap_or_else(|e| panic!("{e}")).scenario
}

fn with_mass(m: f64) -> Scenario {
    truck(&[format!("vehicle.mass_kg={m}")])
}

/// The VR3250 truck (retarder, exhaust brake) on 7 % for 12 km from 20 to 60 t: the retarder
/// never lowers the safe speed, and where the brakes (not the speed limit) set it, it raises
/// it. Measured: 40 t 46.8 → 124 km/h on 8 % over 10 km (the command line's table).
#[test]
fn the_retarder_never_lowers_the_safe_speed() {
    let stretches = [Stretch { length_m: 12_000.0, grade_percent: -7.0 }];
    let mut raised = 0;
    for m in [20e3, 30e3, 40e3, 50e3, 60e3] {
        let sc = with_mass(m);
        let with = row(&sc, Method::Vehicle, &stretches, 130.0, true);
        let without = row(&sc, Method::Vehicle, &stretches, 130.0, false);
        assert!(with.max_safe_speed_km_h >= without.max_safe_speed_km_h - 1e-9, "{m} kg: {with:?} against {without:?}");
        assert_eq!(without.retarder_share, 0.0);
        if with.max_safe_speed_km_h > without.max_safe_speed_km_h + 5.0 {
            raised += 1;
            assert!(with.retarder_share > 0.2, "{with:?}");
        }
    }
    assert!(raised >= 2, "the retarder raised the safe speed of {raised} masses");
}

/// The table checked by the whole chain: the truck on 10 % over 10 km at 45, 50 and 55 t, each
/// at its safe speed from the table (81.9 and 68.6 km/h temperature-bound, T(L) + T_e = 260 °C;
/// 60.5 km/h where 9th gear reaches 2500 rpm, T(L) + T_e = 257.9 °C), run at the full level in the table's gear at constant speed with the
/// GSRS brake law from 150 °F, the driver's service brakes holding the set speed (margin 0):
/// each run's brakes end within 15 K of the table's T(L), and not hotter (measured 207.9, 215.9
/// and 217.0 °C against 215.6, 225.4 and 228.3: the run's control unit derates a current, and
/// 0.85 of the current gives 0.83 of the torque, so its oil settles at another point of its
/// protection's band than the table's power-based derating, and brakes a little more).
#[test]
fn the_table_is_what_the_runs_end_at() {
    let stretches = [Stretch { length_m: 10_000.0, grade_percent: -10.0 }];
    for m in [45e3, 50e3, 55e3] {
        let r = row(&with_mass(m), Method::Vehicle, &stretches, 130.0, true);
        assert!(!r.speed_limited);
        // At the limit, or at the speed above which the gear would over-rev (55 t: 9th gear at
        // 2500 rpm), below it.
        let margin = r.limit_temperature_c - (r.brake_temperature_c + r.emergency_stop_k);
        assert!(if m < 52e3 { margin.abs() < 0.01 } else { (0.0..10.0).contains(&margin) }, "{margin} K: {r:?}");
        let v = r.max_safe_speed_km_h;
        assert!(v > 20.0 && v < 130.0, "{v} km/h");
        let sc = truck(&[
            format!("vehicle.mass_kg={m}"),
            "route.segments=[{length_m=10000, grade_percent=-10}]".into(),
            format!("initial.speed_km_h={v}"),
            "control.mode=\"constant_speed\"".into(),
            format!("control.set_speed_km_h={v}"),
            "driver.service_brake_margin_m_s=0".into(),
            "service_brakes.model=\"gsrs\"".into(),
            format!("initial.service_brake_temperature_c={}", f_to_c(150.0)),
            "simulation.duration_s=2000".into(),
            format!("vehicle.gearbox.gear={}", r.gear),
        ]);
        let LevelResult::Full(run) = run_level(&sc, &mut |_| {}).expect("the run") else { panic!("a full-level run") };
        let end = *run.series.column("service_brake_temperature_c").last().unwrap();
        let table = r.brake_temperature_c;
        assert!(
            (end - table).abs() < 15.0 && end <= table + 1.0,
            "{m} kg: the run ends at {end} °C, the table {table} °C"
        );
        let x = *run.series.column("distance_m").last().unwrap();
        assert!((x - 10_000.0).abs() < 1.0, "the run reached {x} m");
    }
}

/// The GSRS law in a run (service_brakes.model = "gsrs"): the service-brake temperature column
/// is the law's solution for the rows' own service power `F_s·v`, interval by interval by its
/// closed form with the interval's mean power and speed (within 0.5 K over a 10 km descent).
#[test]
fn a_runs_brake_temperature_follows_the_gsrs_law_of_its_rows() {
    let sc = truck(&[
        "vehicle.mass_kg=50000".into(),
        "route.segments=[{length_m=10000, grade_percent=-10}]".into(),
        "initial.speed_km_h=60".into(),
        "control.mode=\"constant_speed\"".into(),
        "control.set_speed_km_h=60".into(),
        "service_brakes.model=\"gsrs\"".into(),
        "simulation.duration_s=2000".into(),
        "vehicle.gearbox.gear=10".into(),
    ]);
    let LevelResult::Full(run) = run_level(&sc, &mut |_| {}).expect("the run") else { panic!("a full-level run") };
    let s = &run.series;
    let (t, f, v, tb) = (
        s.column("time_s"),
        s.column("service_brake_force_n"),
        s.column("speed_m_s"),
        s.column("service_brake_temperature_c"),
    );
    let law: GsrsLaw = sc.service_brakes.gsrs;
    let mut temp = tb[0];
    let mut worst = 0.0f64;
    for k in 1..t.len() {
        let vm = 0.5 * (v[k] + v[k - 1]);
        let p = 0.5 * (f[k] * v[k] + f[k - 1] * v[k - 1]);
        temp = law.after_stretch(temp, vm, p, vm * (t[k] - t[k - 1]));
        worst = worst.max((temp - tb[k]).abs());
    }
    assert!(tb.last().unwrap() - tb[0] > 50.0, "the brakes worked: {} → {} °C", tb[0], tb.last().unwrap());
    assert!(worst < 0.5, "the rows' law is off the column by {worst} K");
}

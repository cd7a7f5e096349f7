//! Bad input gives one clear line per problem: file, line:column, key path, what was expected.

use retarder_io::{load_scenario, load_scenario_str, ScenarioError};
use std::path::Path;

fn load(text: &str) -> Result<retarder_io::Loaded, ScenarioError> {
    load_scenario_str(text, "s.toml", "s", Path::new("."), &[])
}

fn err(text: &str) -> String {
    match load(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn empty_file_is_the_paper_default() {
    let l = load("").unwrap();
    assert_eq!(l.scenario.vehicle.mass_kg, 25_650.0);
    assert_eq!(l.scenario.retarder.rotor_diameter_m, 0.32);
    assert!(l.explicit_keys.is_empty());
}

#[test]
fn out_of_range_filling_names_key_line_and_column() {
    let e = err("[control]\nmode = \"filling\"\nfilling = 1.7\n");
    assert_eq!(e, "s.toml:3:11: control.filling: expected values in [0, 1], got 1.7");
}

#[test]
fn negative_and_nan_values() {
    let e = err("[vehicle]\nmass_kg = -3\n");
    assert!(e.starts_with("s.toml:2:11: vehicle.mass_kg: expected a number in [100, 3e5], got -3"), "{e}");
    let e = err("[vehicle]\nwheel_radius_m = nan\n");
    assert!(e.starts_with("s.toml:2:18: vehicle.wheel_radius_m: expected a number in [0.1, 2], got NaN"), "{e}");
}

#[test]
fn unknown_key_suggests_the_right_one() {
    let e = err("[control]\nfillng = 0.5\n");
    assert!(e.contains("control.fillng"), "{e}");
    assert!(e.contains("did you mean `filling`"), "{e}");
    assert!(e.starts_with("s.toml:"), "{e}");
    let e = err("[vehicel]\nmass_kg = 1\n");
    assert!(e.contains("vehicel") && e.contains("did you mean `vehicle`"), "{e}");
}

#[test]
fn toml_syntax_error_has_line_and_column() {
    let e = err("[vehicle]\nmass_kg = = 3\n");
    assert!(e.starts_with("s.toml:2:"), "{e}");
    assert!(e.contains("TOML syntax error"), "{e}");
}

#[test]
fn wrong_type_names_the_key() {
    let e = err("[vehicle]\nmass_kg = \"heavy\"\n");
    assert!(e.contains("vehicle.mass_kg"), "{e}");
}

#[test]
fn several_errors_are_all_reported() {
    let e = err("[vehicle]\nmass_kg = -1\nwheel_radius_m = 0\n[road]\nadhesion = 3\n");
    assert_eq!(e.lines().count(), 3, "{e}");
}

#[test]
fn segment_errors_index_the_segment() {
    let e =
        err("[route]\nsegments = [ { length_m = 100, grade_percent = -4 }, { length_m = -5, grade_percent = -2 } ]\n");
    assert!(e.contains("route.segments[1].length_m: expected a number in (0, 1e7], got -5"), "{e}");
    assert!(e.starts_with("s.toml:2:"), "{e}");
}

#[test]
fn two_route_forms_are_rejected() {
    let e =
        err("[route]\ngrade_percent = -3\nsine = { mean_percent = -3, amplitude_percent = 1, wavelength_m = 500 }\n");
    assert!(e.contains("give one route form"), "{e}");
}

#[test]
fn missing_route_file() {
    let e = err("[route]\nfile = \"no/such/route.csv\"\n");
    assert!(e.starts_with("s.toml:2:8: route.file: ./no/such/route.csv: cannot read"), "{e}");
}

#[test]
fn gpx_without_elevation() {
    let dir = tempfile::tempdir().unwrap();
    let gpx = dir.path().join("flat.gpx");
    std::fs::write(&gpx, r#"<?xml version="1.0"?><gpx><trk><trkseg><trkpt lat="46.0" lon="7.0"/><trkpt lat="46.001" lon="7.0"/></trkseg></trk></gpx>"#).unwrap();
    let toml = dir.path().join("s.toml");
    std::fs::write(&toml, "[route]\nfile = \"flat.gpx\"\n").unwrap();
    let e = load_scenario(&toml, &[]).unwrap_err().to_string();
    assert!(e.contains("route.file") && e.contains("no elevation"), "{e}");
}

#[test]
fn overrides_apply_and_are_blamed() {
    let l = load_scenario_str(
        "[vehicle]\nmass_kg = 20000\n",
        "s.toml",
        "s",
        Path::new("."),
        &["vehicle.mass_kg=18000".into(), "control.mode=stage".into(), "control.stage=3".into()],
    )
    .unwrap();
    assert_eq!(l.scenario.vehicle.mass_kg, 18000.0);
    let e =
        load_scenario_str("", "s.toml", "s", Path::new("."), &["control.filling=1.7".into()]).unwrap_err().to_string();
    assert_eq!(e, "--set control.filling=1.7: control.filling: expected values in [0, 1], got 1.7");
    let e = load_scenario_str("", "s.toml", "s", Path::new("."), &["vehicle.mass=1".into()]).unwrap_err().to_string();
    assert!(e.contains("vehicle.mass") && e.contains("did you mean `mass_kg`"), "{e}");
}

#[test]
fn signal_errors() {
    let e = err("[control]\nfilling = { kind = \"sine\", offset = 0.5, amplitude = 0.7, omega_rad_s = 1 }\n");
    assert!(e.contains("control.filling") && e.contains("[-0.2, 1.2]"), "{e}");
    let e = err("[control]\nfilling = { kind = \"step\", time_s = 3, before = 0.1 }\n");
    assert!(e.contains("control.filling.after"), "{e}");
    let e = err("[control]\nfilling = { kind = \"steep\" }\n");
    assert!(e.contains("control.filling.kind"), "{e}");
}

#[test]
fn gearbox_hunting_is_rejected() {
    let e = err("[vehicle.gearbox]\nmode = \"automatic\"\nupshift_rpm = 2000\ndownshift_rpm = 1500\n");
    assert!(e.contains("vehicle.gearbox.downshift_rpm") && e.contains("hunts"), "{e}");
}

#[test]
fn stage_mode_needs_a_stage_in_range() {
    let e = err("[control]\nmode = \"stage\"\nstage = 6\n");
    assert!(
        e.contains("control.stage: expected an integer from 0 to 5 (the number of control.stage_demands), got 6"),
        "{e}"
    );
    // A lever of three: its stage 4 does not exist, in the schedule neither.
    let e = err("[control]\nmode = \"stage\"\nstage_demands = [0.4, 0.8, 1.0]\nstage = 4\n");
    assert!(e.contains("expected an integer from 0 to 3"), "{e}");
    let e = err("[model]\nlevel = \"full\"\n[control]\nmode = \"stage\"\nstage_demands = [0.4, 0.8, 1.0]\nstage_schedule = { time_s = [0, 10], stage = [1, 4] }\n");
    assert!(e.contains("control.stage_schedule.stage[1]") && e.contains("from 0 (off) to 3"), "{e}");
}

const VALVE: &str = "[model]\nlevel = \"valve\"\n[control]\nmode = \"current\"\ncurrent_a = 0.5\n";

#[test]
fn valve_scenario_loads() {
    let l = load(VALVE).unwrap();
    assert!(matches!(l.scenario.control.mode, retarder_core::control::ControlMode::Current { .. }));
    // The sump's air space at its initial level: 0.5e-3 + 0.03·(0.15 − 0.0833) = 2.5e-3 m³.
    assert!((l.scenario.chamber_volume_m3 - 2.5e-3).abs() < 1e-12);
}

#[test]
fn valve_bad_inputs_name_their_keys() {
    let e = err(&format!("{VALVE}[valve]\nhole_radius_m = -0.002\n"));
    assert!(e.contains("valve.hole_radius_m: expected a number in [1e-5, 0.05], got -0.002"), "{e}");
    let e = err(&format!("{VALVE}[valve]\nport_shape = \"table\"\narea_table = {{ position_m = [0.0005, 0.001, 0.002], area_m2 = [0, 2e-5, 1e-5] }}\n"));
    assert!(e.contains("valve.area_table.area_m2[2]") && e.contains("monotone"), "{e}");
    let e = err(&format!("{VALVE}[valve]\nsupply_pressure_gauge_pa = -2e4\n"));
    assert!(e.contains("valve.supply_pressure_gauge_pa") && e.contains("above atmospheric"), "{e}");
    let e = err("[model]\nlevel = \"valve\"\n[control]\nmode = \"current\"\ncurrent_a = nan\n");
    assert!(e.contains("control.current_a"), "{e}");
    let e = err("[model]\nlevel = \"valve\"\n[control]\nmode = \"current\"\ncurrent_a = { kind = \"sine\", offset = 0.5, amplitude = nan, omega_rad_s = 1 }\n");
    assert!(e.contains("control.current_a.amplitude"), "{e}");
    let e = err("[model]\nlevel = \"valve\"\n");
    assert!(e.contains("control.mode") && e.contains("current"), "{e}");
}

const BRAKE: &str = "[model]\nlevel = \"brake\"\n[control]\nmode = \"current\"\ncurrent_a = 0.5\n";

#[test]
fn brake_bad_inputs_name_their_keys() {
    let e = err(&format!("{BRAKE}[sump]\nreturn_height_m = 0.4\nrotor_inlet_height_m = 0.3\n"));
    assert!(e.contains("sump.return_height_m") && e.contains("below sump.rotor_inlet_height_m"), "{e}");
    let e = err(&format!("{BRAKE}[brake]\nrotor_speed_rad_s = -10\n"));
    assert!(e.contains("brake.rotor_speed_rad_s"), "{e}");
    let e = err(&format!("{BRAKE}[retarder]\nentry_area_m2 = -1e-4\n"));
    assert!(e.contains("retarder.entry_area_m2: expected a number in [1e-7, 0.01]"), "{e}");
    let e = err(&format!("{BRAKE}[sump]\noil_volume_m3 = 0.01\n"));
    assert!(e.contains("sump.oil_volume_m3") && e.contains("above sump.top_height_m"), "{e}");
}

#[test]
fn a_circuit_larger_than_the_oil_is_a_warning() {
    let l = load(&format!("{BRAKE}[retarder]\ncircuit_volume_m3 = 3e-3\n")).unwrap();
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("retarder.circuit_volume_m3") && w.contains("full filling is unreachable")),
        "{:?}",
        l.warnings
    );
    assert!(load(BRAKE).unwrap().warnings.is_empty());
}

#[test]
fn brake_level_needs_a_current_and_a_refused_level_says_only_that() {
    let e = err("[model]\nlevel = \"brake\"\n");
    assert!(e.contains("model.level = \"brake\" needs control.mode = \"current\""), "{e}");
    let e = err("[model]\nlevel = \"flight\"\n[control]\nmode = \"current\"\ncurrent_a = 0.5\n");
    assert_eq!(e.lines().count(), 1, "{e}");
    // The full level takes every control mode.
    for mode in ["[control]\nmode = \"current\"\ncurrent_a = 0.5\n", "[control]\nmode = \"stage\"\nstage = 3\n", ""] {
        load(&format!("[model]\nlevel = \"full\"\n{mode}")).unwrap_or_else(|e| panic!("{mode}: {e}"));
    }
}

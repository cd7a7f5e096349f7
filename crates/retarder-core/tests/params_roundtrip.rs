//! The declarations: every parameter once, defaults within their ranges, and a resolved
//! scenario that writes back to input and reads back to the same scenario, bit for bit, in
//! every mode and route form, with the same run.

use retarder_core::params::{params, resolve, to_value, NoFiles, Value};
use retarder_core::scenario::Scenario;
use retarder_core::sim::run_level;
use std::collections::BTreeSet;

fn s(x: &str) -> Value {
    Value::Str(x.into())
}
fn n(x: f64) -> Value {
    Value::Num(x)
}

fn input(pairs: &[(&str, Value)]) -> Value {
    let mut v = Value::table();
    for (k, x) in pairs {
        v.set_path(k, x.clone());
    }
    v
}

fn resolved(v: &Value) -> Scenario {
    resolve(v, "case", &NoFiles).unwrap_or_else(|e| panic!("{e:?}")).scenario
}

/// The cases: one per mode, form and table the declarations know.
fn cases() -> Vec<(&'static str, Value)> {
    let table = |pairs: &[(&str, Value)]| input(pairs);
    vec![
        ("defaults", Value::table()),
        ("stage", input(&[("control.mode", s("stage")), ("control.stage", Value::Int(3))])),
        (
            "constant speed in km/h, automatic gearbox, driver target",
            input(&[
                ("control.mode", s("constant_speed")),
                ("control.set_speed_km_h", n(60.0)),
                ("vehicle.final_drive_ratio", n(4.1)),
                ("vehicle.gearbox.mode", s("automatic")),
                ("driver.target_speed_km_h", n(62.0)),
                ("initial.speed_km_h", n(55.0)),
            ]),
        ),
        (
            "filling signal on a sine route with a length",
            input(&[
                (
                    "control.filling",
                    table(&[
                        ("kind", s("ramp")),
                        ("start_s", n(0.0)),
                        ("end_s", n(20.0)),
                        ("from", n(0.1)),
                        ("to", n(0.9)),
                    ]),
                ),
                (
                    "route.sine",
                    table(&[("mean_percent", n(-4.0)), ("amplitude_percent", n(2.0)), ("wavelength_m", n(900.0))]),
                ),
                ("route.length_m", n(3000.0)),
                ("route.start_elevation_m", n(1200.0)),
            ]),
        ),
        (
            "segments and a lambda table",
            input(&[
                (
                    "route.segments",
                    Value::Array(vec![
                        table(&[("length_m", n(500.0)), ("grade_percent", n(-6.0))]),
                        table(&[("length_m", n(700.0)), ("grade_percent", n(-2.5))]),
                    ]),
                ),
                ("route.start_elevation_m", n(800.0)),
                (
                    "retarder.lambda_table",
                    table(&[
                        ("filling", Value::numbers(&[0.0, 0.5, 1.0])),
                        ("lambda", Value::numbers(&[0.01, 0.15, 0.3])),
                    ]),
                ),
            ]),
        ),
        (
            "an elevation profile, constant grade length",
            input(&[(
                "route.profile",
                table(&[
                    ("distance_m", Value::numbers(&[0.0, 400.0, 900.0, 2000.0])),
                    ("elevation_m", Value::numbers(&[1000.0, 980.0, 950.0, 900.0])),
                ]),
            )]),
        ),
        ("a bounded constant grade", input(&[("route.grade_percent", n(-5.0)), ("route.length_m", n(2500.0))])),
        (
            "valve with rectangular ports and a staircase",
            input(&[
                ("model.level", s("valve")),
                ("control.mode", s("current")),
                (
                    "control.current_a",
                    table(&[
                        ("kind", s("table")),
                        ("time_s", Value::numbers(&[0.0, 1.0, 2.0])),
                        ("value", Value::numbers(&[0.2, 0.6, 0.4])),
                        ("hold", Value::Bool(true)),
                    ]),
                ),
                ("valve.port_shape", s("rectangular")),
                ("simulation.duration_s", n(3.0)),
                ("simulation.output_interval_s", n(0.01)),
            ]),
        ),
        (
            "brake with table ports and a rotor-speed step",
            input(&[
                ("model.level", s("brake")),
                ("control.mode", s("current")),
                ("control.current_a", n(0.7)),
                ("valve.port_shape", s("table")),
                (
                    "valve.area_table",
                    table(&[
                        ("position_m", Value::numbers(&[0.0005, 0.002, 0.0045])),
                        ("area_m2", Value::numbers(&[0.0, 2e-5, 5e-5])),
                    ]),
                ),
                (
                    "brake.rotor_speed_rad_s",
                    table(&[("kind", s("step")), ("time_s", n(1.0)), ("before", n(60.0)), ("after", n(80.0))]),
                ),
                ("simulation.duration_s", n(2.0)),
                ("simulation.output_interval_s", n(0.01)),
            ]),
        ),
    ]
}

#[test]
fn every_key_is_declared_once_with_a_unit_and_a_meaning() {
    let mut seen = BTreeSet::new();
    for p in params() {
        assert!(seen.insert(p.key), "{} declared twice", p.key);
        assert!(!p.unit.is_empty() && !p.doc.is_empty(), "{} lacks a unit or a meaning", p.key);
        // The key's suffix names its unit (keys carry their unit).
        for (suffix, unit) in
            [("_kg", "kg"), ("_m", "m"), ("_s", "s"), ("_pa", "Pa"), ("_a", "A"), ("_m_s", "m/s"), ("_km_h", "km/h")]
        {
            if p.key.ends_with(suffix) {
                assert!(p.unit.contains(unit), "{}: unit {} does not match its suffix {suffix}", p.key, p.unit);
            }
        }
    }
    // The defaults are a valid scenario.
    Scenario::default().check().expect("the defaults are valid");
}

#[test]
fn resolved_scenarios_write_back_and_read_back_identically() {
    for (name, v) in cases() {
        let sc = resolved(&v);
        let written = to_value(&sc);
        let again = resolved(&written);
        assert_eq!(sc, again, "{name}: the scenario changed on the way back");
        assert_eq!(written, to_value(&again), "{name}: the written form is not stable");
    }
}

#[test]
fn a_written_back_scenario_runs_the_same_bit_for_bit() {
    for (name, v) in cases() {
        let mut sc = resolved(&v);
        sc.simulation.duration_s = sc.simulation.duration_s.min(120.0);
        let again = resolved(&to_value(&sc));
        let a = run_level(&sc, &mut |_| {}).unwrap_or_else(|e| panic!("{name}: {e}"));
        let b = run_level(&again, &mut |_| {}).unwrap();
        let (sa, sb) = (a.series(), b.series());
        assert_eq!(sa.columns, sb.columns, "{name}");
        assert!(sa.data.iter().zip(&sb.data).all(|(x, y)| x.to_bits() == y.to_bits()), "{name}: the runs differ");
        assert_eq!(sa.data.len(), sb.data.len(), "{name}");
    }
}

#[test]
fn a_key_the_mode_ignores_is_a_warning_naming_that_key() {
    let v =
        input(&[("control.mode", s("filling")), ("control.set_speed_km_h", n(60.0)), ("control.stage", Value::Int(2))]);
    let r = resolve(&v, "case", &NoFiles).unwrap();
    let keys: Vec<&str> = r.warnings.iter().map(|w| w.key.as_str()).collect();
    assert!(keys.contains(&"control.set_speed_km_h") && keys.contains(&"control.stage"), "{:?}", r.warnings);
    assert!(r.warnings.iter().all(|w| w.message.contains("control.mode = ")), "{:?}", r.warnings);
}

#[test]
fn a_scenario_edited_in_code_is_checked_like_a_file() {
    let mut sc = Scenario::default();
    sc.valve.max_current_a = 2.0;
    sc.control.mode =
        retarder_core::control::ControlMode::Current { current: retarder_core::control::Signal::Constant(100.0) };
    sc.level = retarder_core::scenario::ModelLevel::Valve;
    let e = sc.check().unwrap_err();
    assert!(e.iter().any(|i| i.key == "control.current_a" && i.message.contains("[0, 2]")), "{e:?}");
}

/// A derived default is checked against physics, never refused for a fixed range: with any one
/// number at either end of its range (at the vehicle, full and brake levels), every default
/// derived from it resolves. (The rules between keys may still refuse a combination; a default
/// that was refused says "(the default: …)".) A 250 t vehicle among them.
#[test]
fn no_derived_default_is_refused_at_the_ends_of_the_ranges() {
    use retarder_core::params::spec::{Bound, Kind};
    let bases = [
        ("vehicle", vec![]),
        (
            "full",
            vec![
                ("model.level", s("full")),
                ("control.mode", s("constant_speed")),
                ("control.set_speed_km_h", n(60.0)),
            ],
        ),
        ("brake", vec![("model.level", s("brake")), ("control.mode", s("current")), ("control.current_a", n(0.5))]),
    ];
    let mut tried = 0;
    for (level, base) in &bases {
        for p in params() {
            let Kind::Num(num) = &p.kind else { continue };
            let ends = [
                match num.range.lo {
                    Bound::Incl(x) => Some(x),
                    Bound::Excl(x) => Some(x + 1e-9 * x.abs().max(1e-3)),
                    _ => None,
                },
                match num.range.hi {
                    Bound::Incl(x) => Some(x),
                    Bound::Excl(x) => Some(x - 1e-9 * x.abs().max(1e-3)),
                    _ => None,
                },
            ];
            for x in ends.into_iter().flatten() {
                let mut pairs = base.clone();
                pairs.push((p.key, n(x)));
                tried += 1;
                if let Err(issues) = resolve(&input(&pairs), "case", &NoFiles) {
                    let refused: Vec<_> = issues.iter().filter(|i| i.message.contains("(the default:")).collect();
                    assert!(refused.is_empty(), "{level}, {} = {x}: {refused:?}", p.key);
                }
            }
        }
    }
    assert!(tried > 200, "{tried} cases");
    // The issue's case: a 250 t vehicle (driver.max_force_n = 0.6·m·g = 1.47 MN) at every level.
    for (_, base) in &bases {
        let mut pairs = base.clone();
        pairs.push(("vehicle.mass_kg", n(250e3)));
        let sc = resolved(&input(&pairs));
        assert!((sc.driver.max_force_n - 0.6 * 250e3 * 9.80665).abs() < 1e-6);
    }
}

/// The numeric leaves of `v` with their paths.
fn leaves(v: &serde_json::Value, path: String, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(x) => out.push((path, x.as_f64().unwrap_or(f64::NAN))),
        serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| leaves(x, format!("{path}[{i}]"), out)),
        serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| leaves(x, format!("{path}.{k}"), out)),
        _ => {}
    }
}

/// Every number of the scenario is some parameter's: a field added to a component's struct
/// without its declaration fails here. Each number and integer row's setter writes a value no
/// default has; a numeric leaf of the serialized scenario that none of them changed is named
/// below with the row that owns it (lists, tables and signals are read whole by their rows).
#[test]
fn every_number_of_the_scenario_is_declared() {
    use retarder_core::params::spec::Kind;
    // Read whole by their rows: signals (a constant, a table, a step, a ramp), lists (the
    // gearbox's ratios, the stage demands, the engine brake's table and stages) and tables
    // (λ(filling), the ports' area), the route.
    // Not a parameter: the solver's cap on steps (MAX_STEPS, a constant of the program).
    let owned_whole = |path: &str| {
        [
            ".control.mode.current.",
            ".control.mode.demand.",
            ".control.mode.demands[",
            ".rotor_speed.",
            ".vehicle.gearbox.ratios[",
            ".engine_brake.speed_rpm[",
            ".engine_brake.torque_nm[",
            ".engine_brake.stages[",
            ".retarder.lambda.filling[",
            ".retarder.lambda.lambda[",
            ".valve.ports.shape.",
            ".route.",
            ".simulation.solver.max_steps",
        ]
        .iter()
        .any(|p| path.starts_with(p))
    };
    let mut uncovered = BTreeSet::new();
    for (name, v) in cases() {
        let sc = resolved(&v);
        let mut marked = sc.clone();
        for (i, p) in params().iter().enumerate() {
            match &p.kind {
                Kind::Num(x) => (x.set)(&mut marked, 7.0e5 + i as f64 * 0.125),
                Kind::Int(x) => (x.set)(&mut marked, 700_000 + i as i64),
                _ => {}
            }
        }
        let (mut a, mut b) = (vec![], vec![]);
        leaves(&serde_json::to_value(&sc).unwrap(), String::new(), &mut a);
        leaves(&serde_json::to_value(&marked).unwrap(), String::new(), &mut b);
        let b: std::collections::BTreeMap<String, f64> = b.into_iter().collect();
        for (path, x) in &a {
            if b.get(path) == Some(x) && !owned_whole(path) {
                uncovered.insert(format!("{path} ({name})"));
            }
        }
    }
    assert!(uncovered.is_empty(), "numbers no declaration writes: {uncovered:#?}");
}

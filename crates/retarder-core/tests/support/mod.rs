//! Scenarios shared by the tests and benchmarks of the whole chain.
#![allow(dead_code)]

use retarder_core::params::{resolve, NoFiles, Value};
use retarder_core::scenario::Scenario;

/// The coach of the examples (18 t, 4.1 final drive, fourth gear, λ law and dynamic pressure)
/// at the full level, built from keys as a file would give them, with `extra` keys on top.
pub fn coach(extra: &[(&str, Value)]) -> Scenario {
    let mut v = Value::table();
    let n = Value::Num;
    for (k, x) in [
        ("model.level", Value::Str("full".into())),
        ("vehicle.mass_kg", n(18000.0)),
        ("vehicle.final_drive_ratio", n(4.1)),
        ("vehicle.final_drive_efficiency", n(0.97)),
        ("vehicle.gearbox.gear", Value::Int(4)),
        ("retarder.max_power_w", n(500e3)),
        ("retarder.lambda0", n(0.0005)),
        ("retarder.lambda1", n(0.1399)),
        ("retarder.dynamic_pressure_coefficient", n(6.9)),
        ("initial.speed_km_h", n(60.0)),
    ] {
        v.set_path(k, x);
    }
    for (k, x) in extra {
        v.set_path(k, x.clone());
    }
    resolve(&v, "coach", &NoFiles).unwrap_or_else(|e| panic!("{e:?}")).scenario
}

/// A route piece `{ length_m, grade_percent }`.
pub fn piece(length_m: f64, grade_percent: f64) -> Value {
    Value::from_pairs([("length_m", Value::Num(length_m)), ("grade_percent", Value::Num(grade_percent))])
}

/// The keys of constant-speed control at `kmh`.
pub fn constant_speed(kmh: f64) -> Vec<(&'static str, Value)> {
    vec![("control.mode", Value::Str("constant_speed".into())), ("control.set_speed_km_h", Value::Num(kmh))]
}

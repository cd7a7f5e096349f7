//! The full level's verdict and its class on runs whose answer is known by hand: a set speed
//! the vehicle never reaches, a runaway with an over-revving engine, a boiling coolant.

use retarder_core::params::Value;
use retarder_core::sim::chain_summary::VerdictClass;
use retarder_core::sim::full_level::simulate;

mod support;

fn pieces(p: &[(f64, f64)]) -> Value {
    Value::Array(p.iter().map(|&(l, g)| support::piece(l, g)).collect())
}

/// The coach with the paper's λ_0 = 0.025 behind its 4.1 axle, asked to hold 60 km/h from 50 on
/// −6 % then −2 %: released, the empty brake alone brakes with 0.025·850·0.32⁵·ω² =
/// 0.07130·(4.1·13.889/0.54)² = 0.07130·11 121 = 793 N m at 50 km/h, 793·4.1/0.54 = 6.0 kN at the
/// wheels, more than the 18 t's 18 000·9.81·0.02 = 3.5 kN of slope on the −2 %: it never reaches
/// 60 km/h, and the verdict says so (a warning, not a pass).
#[test]
fn a_set_speed_never_reached_is_said() {
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("retarder.lambda0", Value::Num(0.025)),
        ("initial.speed_km_h", Value::Num(50.0)),
        ("driver.service_brakes", Value::Bool(false)),
        ("route.segments", pieces(&[(1500.0, -6.0), (800.0, -2.0)])),
    ]);
    let r = simulate(&support::coach(&keys), &mut |_| {}).expect("run");
    let s = &r.summary;
    assert!(s.vehicle.max_speed_km_h < 59.5 && s.vehicle.final_speed_km_h < 30.0, "{:?}", s.vehicle);
    assert!(s.verdict.starts_with("never reaches its set speed of 60 km/h"), "{}", s.verdict);
    assert!(s.verdict.contains("empty brake"), "{}", s.verdict);
    assert_eq!(s.verdict_class, VerdictClass::Warning);
    // With a realistic λ_0 = 0.0005 and the set speed as the initial speed the same coach holds.
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("driver.service_brakes", Value::Bool(false)),
        ("route.segments", pieces(&[(3000.0, -7.0), (2000.0, -4.0)])),
    ]);
    let held = simulate(&support::coach(&keys), &mut |_| {}).expect("run").summary;
    assert!(held.verdict.starts_with("holds 60 km/h"), "{}", held.verdict);
    assert_eq!(held.verdict_class, VerdictClass::Pass);
    assert!(held.vehicle.alerts.is_empty(), "{:?}", held.vehicle.alerts);
}

/// The coach in fixed fourth gear (ratio 1) without service brakes, its retarder capped at
/// 600 N m, down 4 km of −12 %: the slope's 18 000·9.81·0.12 = 21 kN far exceed what the
/// retarder (600·4.1/0.54 = 4.6 kN) and the drag take, so it runs away; at the engine's
/// 2600 rpm it is doing 2600/(60/2π)/4.1·0.54 = 35.9 m/s = 129 km/h in that gear, so the engine
/// over-revs before it passes 130 km/h. Both alerts and a "fail".
#[test]
fn a_runaway_and_an_over_revving_engine_fail() {
    let keys = [
        ("driver.service_brakes", Value::Bool(false)),
        ("retarder.max_torque_nm", Value::Num(600.0)),
        ("control.mode", Value::Str("stage".into())),
        ("control.stage", Value::Int(5)),
        ("simulation.duration_s", Value::Num(400.0)),
        ("route.segments", pieces(&[(4000.0, -12.0)])),
    ];
    let r = simulate(&support::coach(&keys), &mut |_| {}).expect("run");
    let s = &r.summary;
    let rpm = r.series.column("engine_speed_rpm").iter().copied().fold(0.0, f64::max);
    assert!(rpm > 2600.0 && s.vehicle.max_speed_km_h > 130.0, "{rpm} rpm, {} km/h", s.vehicle.max_speed_km_h);
    assert_eq!(s.vehicle.alerts.len(), 2, "{:?}", s.vehicle.alerts);
    assert!(s.vehicle.alerts[0].contains("vehicle.gearbox.max_engine_rpm = 2600"), "{:?}", s.vehicle.alerts);
    assert!(
        s.vehicle.alerts[1].starts_with("a runaway") && s.vehicle.alerts[1].contains("driver.service_brakes = false")
    );
    assert!(s.verdict.starts_with("a runaway") && s.verdict.contains("over-revs"), "{}", s.verdict);
    assert_eq!(s.verdict_class, VerdictClass::Fail);
}

/// Without derating (f_min = 1) and with a tenth of the radiator, 8 km of −8 % at 60 km/h put
/// about 190 kW into a coolant that rejects at most 420·(T − 25) W: it passes the 120 °C boiling
/// point (its equilibrium would be near 480 °C), and the run says so.
#[test]
fn a_boiling_coolant_fails() {
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("thermal.min_derate_factor", Value::Num(1.0)),
        ("thermal.radiator_conductance_w_k", Value::Num(420.0)),
        ("route.segments", pieces(&[(8000.0, -8.0)])),
    ]);
    let s = simulate(&support::coach(&keys), &mut |_| {}).expect("run").summary;
    assert!(s.thermal.peak_coolant_temperature_c > 120.0, "{:?}", s.thermal);
    assert!(s.vehicle.alerts.iter().any(|a| a.contains("thermal.coolant_boiling_c = 120")), "{:?}", s.vehicle.alerts);
    assert!(s.verdict.contains("the coolant boils"), "{}", s.verdict);
    assert_eq!(s.verdict_class, VerdictClass::Fail);
}

//! A user's rated retarder reaches its rating at full current, or the scenario says why not
//! (docs/physics.md §5a): the static map current → sump pressure → filling → torque, and the
//! dynamic-pressure coefficient derived from the rating.

use retarder_core::params::rating::{derived_dynamic_pressure_coefficient, shortfall_warning, FullCurrentMap};
use retarder_core::params::{resolve, NoFiles, Value};
use retarder_core::scenario::Scenario;

fn scenario(keys: &[(&str, Value)]) -> (Scenario, Vec<String>) {
    let mut v = Value::table();
    for (k, x) in keys {
        v.set_path(k, x.clone());
    }
    let r = resolve(&v, "rated", &NoFiles).unwrap_or_else(|e| panic!("{e:?}"));
    (r.scenario, r.warnings.iter().map(|w| w.to_string()).collect())
}

/// The truck: 40 t, a 0.32 m retarder rated 3200 N m and 450 kW with λ_0 = 5e-4 and
/// λ_1 = 0.112, axle 3.08, tyres 0.485 m, holding 60 km/h at the full level.
fn truck(extra: &[(&str, Value)]) -> (Scenario, Vec<String>) {
    let n = Value::Num;
    let mut keys = vec![
        ("model.level", Value::Str("full".into())),
        ("vehicle.mass_kg", n(40000.0)),
        ("vehicle.wheel_radius_m", n(0.485)),
        ("vehicle.final_drive_ratio", n(3.08)),
        ("retarder.max_torque_nm", n(3200.0)),
        ("retarder.max_power_w", n(450e3)),
        ("retarder.lambda0", n(5e-4)),
        ("retarder.lambda1", n(0.112)),
        ("initial.speed_km_h", n(60.0)),
        ("control.mode", Value::Str("constant_speed".into())),
        ("control.set_speed_km_h", n(60.0)),
    ];
    keys.extend(extra.iter().cloned());
    scenario(&keys)
}

/// The paper's brake behind the default regulating valve: c_din = 15 stands for "2 bar hold
/// p = 0.99 at ω_N", and the derived default keeps that proportion at the pressure the valve
/// really holds at full current (docs/physics.md §4 "The regulator's droop", §5a):
/// c_din = 15·N(p_y,max)/N(2 bar), N(p_y) = (1 + a)·p_y − ρg·(H_1 − H) + a·ρg·(h(p_max) − H_1),
/// a = (740/290)² = 6.5113, ρg = 8335.65, h(1) = (2.5e-3 − 2.2e-3)/0.03 = 0.01 m:
/// N(2 bar) = 7.5113·200 000 − 1 750.5 − 6.5113·8335.65·0.30 = 1 484 226;
/// with the default dither the spool slides, so the droop is the springs' alone,
/// Δp_d = 2·100·0.5e-3/1.39e-5 = 7 194.2 Pa, N(192 805.8) = 1 484 226 − 7.5113·7 194.2
/// = 1 430 188; c_din = 15·0.963592 = 14.4539 (without the dither, Δp_d = (0.1 − 0.02)/1.39e-5
/// = 5 755.4 Pa: N = 1 440 995, c_din = 14.5631).
#[test]
fn the_papers_brake_keeps_its_proportion_at_the_valves_real_pressure() {
    let (sc, _) = scenario(&[("model.level", Value::Str("full".into()))]);
    let c = sc.circuit.dynamic_pressure_coefficient;
    assert!((c - 14.4539).abs() < 2e-4, "c_din {c}");
    assert_eq!(Scenario::default().circuit.dynamic_pressure_coefficient, c);
    let (plain, _) =
        scenario(&[("model.level", Value::Str("full".into())), ("valve.dither_amplitude_a", Value::Num(0.0))]);
    let c = plain.circuit.dynamic_pressure_coefficient;
    assert!((c - 14.5631).abs() < 2e-4, "c_din without the dither {c}");
    // Given, the paper's 15 is kept.
    let (given, _) = scenario(&[
        ("model.level", Value::Str("full".into())),
        ("retarder.dynamic_pressure_coefficient", Value::Num(15.0)),
    ]);
    assert_eq!(given.circuit.dynamic_pressure_coefficient, 15.0);
}

/// With the paper's sump, valve and circuit, Π = (the pressure terms)/(ρ·(D/2)²·ω_N²·p_max)
/// scales as 1/ω_N², so the truck's c_din is 14.4539·(ω_N,paper/ω_N,truck)²:
/// ω_N,paper = √(4000/(0.305·850·0.32⁵)) = √(4000/0.86990) = 67.810 rad/s,
/// ω_N,truck = √(3200/(0.1125·850·0.32⁵)) = √(3200/0.32086) = 99.865 rad/s,
/// c_din = 14.4539·(67.810/99.865)² = 6.6642.
#[test]
fn the_derived_coefficient_scales_with_the_rated_speed() {
    let (sc, warnings) = truck(&[]);
    let c = sc.circuit.dynamic_pressure_coefficient;
    assert!((c - 6.6642).abs() < 5e-4, "c_din {c}");
    assert_eq!(c, derived_dynamic_pressure_coefficient(&sc));
    assert!(warnings.iter().all(|w| !w.contains("cannot reach")), "{warnings:?}");
    // A coefficient given is kept.
    let (given, _) = truck(&[("retarder.dynamic_pressure_coefficient", Value::Num(9.0))]);
    assert_eq!(given.circuit.dynamic_pressure_coefficient, 9.0);
}

/// With the derived c_din full current gives the rating within the tolerance at every speed
/// from ω_N on (torque limit 3200 N m up to 450e3/3200 = 140.6 rad/s, then P_max/ω).
#[test]
fn a_rated_truck_reaches_its_rating_at_full_current() {
    let (sc, _) = truck(&[]);
    let map = FullCurrentMap::of(&sc);
    let w_n = map.rated_speed().unwrap();
    assert!((w_n - 99.865).abs() < 1e-3, "{w_n}");
    for k in 0..=100 {
        let w = w_n * (1.0 + 2.0 * k as f64 / 100.0);
        let (_, t) = map.at(w);
        let lim = sc.retarder.torque_limit(w);
        assert!(t >= 0.985 * lim, "{w} rad/s: {t} N m of {lim}");
    }
    assert!(map.shortfall(3.0 * w_n).is_none());
}

/// With the paper's c_din = 15 the truck's valve cannot fill its circuit: at ω_N the static
/// filling at p_y = K_fc·i/A_fb − Δp_d = 2.000 bar − 7 194.2 Pa = 192 805.8 Pa is
/// p = ((1+a)·p_y + a·ρg·(h₀ − H_1) − ρg·(H_1 − H))/(K·ω² + a·ρg·V_wc/(l·b)),
/// a = (740/290)² = 6.5113, ρg = 8335.7, h₀ = 2.5e-3/0.03 = 0.08333 m, K = 15·850·0.16² = 326.4:
/// p = (1 448 220 − 12 303 − 1 750.5)/(326.4·9973.1 + 3 980.2) = 1 434 167/3 259 188 = 0.4400,
/// T = (5e-4 + 0.112·0.4400)·2.8521·9973.1 = 1416 N m against 3200 (44 %). The warning says so,
/// names the speeds (ω_N = 99.9 rad/s is 99.865·0.485/3.08·3.6 = 56.6 km/h; the check goes to
/// 60 + 10 km/h) and the keys.
#[test]
fn the_papers_coefficient_on_the_truck_warns_with_the_speeds_and_the_keys() {
    let (sc, warnings) = truck(&[("retarder.dynamic_pressure_coefficient", Value::Num(15.0))]);
    let s = FullCurrentMap::of(&sc).shortfall(sc.vehicle.propshaft_speed(70.0 / 3.6)).expect("a shortfall");
    assert!((s.from_rad_s - 99.865).abs() < 1e-3, "{s:?}");
    assert!((s.worst_filling - 0.4400).abs() < 5e-4, "{s:?}");
    assert!((s.worst_torque_nm - 1416.0).abs() < 1.0, "{s:?}");
    assert_eq!(s.worst_limit_nm, 3200.0);
    let w = warnings.iter().find(|w| w.contains("cannot reach its torque limit")).expect("a warning");
    for part in ["57–70 km/h", "1416 N m", "3200 N m", "0.44", "c_din = 15", "6.66", "valve.feedback_area_m2"] {
        assert!(w.contains(part), "{part:?} not in {w}");
    }
    assert_eq!(shortfall_warning(&sc).as_deref(), Some(w.split_once(": ").unwrap().1));
}

/// Where the power limit binds first, ω_N solves λ(1)·ρ·D⁵·ω³ = P_max: the paper's brake rated
/// 200 kW reaches 4000 N m at 67.81 rad/s, where 4000·67.81 = 271 kW > 200 kW, so
/// ω_N = ∛(200e3/0.86990) = 61.26 rad/s.
#[test]
fn a_power_limited_rating_sets_the_rated_speed_by_the_power() {
    let (sc, _) = scenario(&[("retarder.max_power_w", Value::Num(200e3))]);
    let w = FullCurrentMap::of(&sc).rated_speed().unwrap();
    assert!((w - 61.26).abs() < 0.01, "{w}");
}

/// A balanced spool (A_fb = 0) regulates no pressure: full current gives the supply's 8 bar,
/// and the default brake then reaches its limit with room to spare.
#[test]
fn a_balanced_valve_fills_at_the_supply_pressure() {
    let (sc, warnings) =
        scenario(&[("model.level", Value::Str("full".into())), ("valve.feedback_area_m2", Value::Num(0.0))]);
    assert_eq!(FullCurrentMap::of(&sc).sump_pressure_pa, 8e5);
    assert!(warnings.iter().all(|w| !w.contains("cannot reach")), "{warnings:?}");
}

/// The warning belongs to the levels that simulate the valve: the vehicle level takes the
/// filling itself.
#[test]
fn the_vehicle_level_does_not_check_the_valve() {
    let (_, warnings) = truck(&[
        ("model.level", Value::Str("vehicle".into())),
        ("retarder.dynamic_pressure_coefficient", Value::Num(15.0)),
    ]);
    assert!(warnings.iter().all(|w| !w.contains("cannot reach")), "{warnings:?}");
}

/// A rating given that the route's speeds never reach: the truck with λ_1 = 0.04 (λ(1) =
/// 0.0405, ρ·D⁵ = 2.8521) would reach 3200 N m at √(3200/(0.0405·2.8521)) = 166.4 rad/s, where
/// 3200·166.4 = 533 kW is above its 450 kW, so the power binds first: ω_N = ∛(450e3/(0.0405·
/// 2.8521)) = 157.35 rad/s = 157.35·0.485/3.08·3.6 = 89.2 km/h, the limit there 450e3/157.35 =
/// 2860 N m; the run goes to 60 + 10 km/h = 123.48 rad/s, where the full brake gives
/// 0.0405·2.8521·123.48² = 1761 N m. Without a rating in the file (the paper's default) no warning.
#[test]
fn a_rating_above_every_speed_of_the_run_is_said() {
    let (_, warnings) = truck(&[("retarder.lambda1", Value::Num(0.04))]);
    let w = warnings.iter().find(|w| w.contains("reaches its limit")).expect("a warning");
    assert!(w.starts_with("retarder.max_torque_nm: "), "{w}");
    for part in ["λ(p_max) = 0.0405", "2860 N m", "from 89 km/h (propshaft 157 rad/s)", "at most 70 km/h", "1761 N m"]
    {
        assert!(w.contains(part), "{part:?} not in {w}");
    }
    let (_, warnings) = scenario(&[("vehicle.final_drive_ratio", Value::Num(1.0))]);
    assert!(warnings.iter().all(|w| !w.contains("reaches its limit")), "{warnings:?}");
}

//! The endurance brakes beside the retarder (docs/brakes.md): the engine brake and its
//! blending, and the retarder's oil lump with its protection, against the figures published
//! for such trucks (examples/truck-intarder-engine-brake.toml, truck-vr3250-oil-heat.toml) and
//! against their own laws: a first-order response, the torque through the gear and none in
//! neutral, the oil's heat balance and exchanger law, energy and heat in the closures, the
//! blending strategies' order, and refused bad input.

use retarder_core::sim::full_level::FullRunResult;
use retarder_core::sim::{run_level, LevelResult};
use retarder_io::validate::load_scenario;
use std::path::PathBuf;

fn example() -> PathBuf {
    named("truck-intarder-engine-brake")
}

fn named(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/{name}.toml"))
}

fn run(sets: &[&str]) -> FullRunResult {
    run_file(&example(), sets)
}

fn strings(sets: &[&str]) -> Vec<String> {
    sets.iter().map(|s| s.to_string()).collect()
}

/// Asserts that example `file` with `sets` is refused, the error naming `key` and saying `says`.
fn refused(file: &str, sets: &[&str], key: &str, says: &str) {
    let e =
        load_scenario(&named(file), &strings(sets)).err().unwrap_or_else(|| panic!("{sets:?} accepted")).to_string();
    assert!(e.contains(key) && e.contains(says), "{sets:?}: {e}");
}

fn run_file(file: &std::path::Path, sets: &[&str]) -> FullRunResult {
    let loaded = load_scenario(file, &strings(sets)).unwrap_or_else(|e| panic!("{e}"));
    match run_level(&loaded.scenario, &mut |_| {}).expect("the run") {
        LevelResult::Full(r) => *r,
        _ => panic!("the example is a full-level run"),
    }
}

/// The value of column `name` at the first row at or after `t`.
fn at(r: &FullRunResult, name: &str, t: f64) -> f64 {
    let time = r.series.column("time_s");
    let i = time.iter().position(|&x| x >= t - 1e-9).expect("a row at t");
    r.series.column(name)[i]
}

/// ZF Intarder in a DAF truck: at most 500 kW; DAF MX-13 engine brake: 360 kW. Held in 10th
/// gear at 83 km/h (2300 rpm) down 11 %, both at full stage.
#[test]
fn the_published_powers_of_retarder_and_engine_brake() {
    let r = run(&[]);
    let s = &r.summary;
    // The retarder is power-limited here (ω_p = 151 rad/s > 500 kW/4000 N m = 125 rad/s):
    // 500 kW within 2 %. The control unit's static map takes the regulator's droop (the spool
    // at the supply port's edge, docs/physics.md §4), so its ceiling current gives the limit;
    // without the droop in the map the chain gave 96 % of it.
    for t in [2.0, 10.0, 19.0] {
        let p = at(&r, "retarder_power_w", t);
        assert!((p - 500e3).abs() < 0.02 * 500e3, "retarder {p} W at {t} s");
        assert!(p <= 500e3 * (1.0 + 1e-6), "above the rating: {p} W");
    }
    // The engine brake's 360 kW at 2300 rpm (our table, placed at the top of the braking
    // range): where the engine passes 2300 rpm, within 2 % (its response has settled, r = 1).
    let rpm = r.series.column("engine_speed_rpm");
    let i = rpm.iter().position(|&n| n < 2300.0).expect("the engine slows through 2300 rpm");
    let p_eb = r.series.column("engine_brake_power_w")[i];
    assert!((p_eb - 360e3).abs() < 0.02 * 360e3, "engine brake {p_eb} W at {} rpm", rpm[i]);
    // Nothing derates in these 20 s, and the closures hold with the engine brake fitted.
    assert_eq!(s.thermal.min_derate_factor, 1.0);
    assert!(s.vehicle.energy.relative_residual < 1e-6, "{}", s.vehicle.energy.relative_residual);
    // The coolant's heat is a linear invariant of the states, kept by the solver's Newton
    // iteration to rounding (docs/numerics.md): 1e-10, not the tolerance.
    assert!(s.thermal.heat_balance_relative_residual < 1e-10, "{}", s.thermal.heat_balance_relative_residual);
}

/// ZF Intarder: "4000 N m, available within 1 s". At 60 km/h (ω_p = 109 rad/s, below the
/// power limit's corner) the full stage from an empty circuit reaches 90 % of the rated torque
/// within 1 s (measured: 0.8 s), and holds it within 3 % (98 %: the spool stays past the
/// port's edge while the chamber still draws air); the brake's own apply time at its nominal
/// speed is under 1 s too.
#[test]
fn the_rated_torque_within_one_second() {
    let r = run(&["initial.speed_km_h=60", "simulation.duration_s=6"]);
    let time = r.series.column("time_s");
    let torque = r.series.column("retarder_torque_nm");
    let t90 = time.iter().zip(&torque).find(|(_, &q)| q >= 0.9 * 4000.0).map(|(&t, _)| t).expect("reaches 3600 N m");
    assert!(t90 <= 1.0, "90 % of 4000 N m after {t90} s");
    let held = at(&r, "retarder_torque_nm", 5.0);
    assert!((held - 4000.0).abs() < 0.03 * 4000.0 && held <= 4000.0, "{held} N m");
    let apply = r.summary.brake_response.apply_time_s.expect("an apply time");
    assert!(apply < 1.0, "{apply} s");
}

/// The engine brake's laws, from the rows: `T_P = G·r·T_eb(n_e)` (the default table), the
/// response `r = 1 − exp(−t/τ)` after the full stage is commanded at t = 0 (τ = 0.15 s), its
/// own balance `E = Q_cool + Q_exhaust` with `Q_cool = φ·E` (φ = 0.15), and its share of the
/// energy in the summary recomputed from its column.
#[test]
fn the_engine_brake_follows_its_laws() {
    let r = run(&["simulation.duration_s=3", "simulation.output_interval_s=0.01"]);
    let col = |n: &str| r.series.column(n);
    let (time, rpm, resp, crank, shaft) = (
        col("time_s"),
        col("engine_speed_rpm"),
        col("engine_brake_response"),
        col("engine_brake_crank_torque_nm"),
        col("engine_brake_torque_nm"),
    );
    let table = |n: f64| {
        let (x, y) = ([800.0, 1200.0, 1600.0, 2000.0, 2300.0], [700.0, 1050.0, 1300.0, 1450.0, 1495.0]);
        if n >= x[4] {
            return y[4];
        }
        let k = x.iter().rposition(|&v| v <= n).unwrap();
        y[k] + (n - x[k]) * (y[k + 1] - y[k]) / (x[k + 1] - x[k])
    };
    for i in 0..time.len() {
        assert!((crank[i] - resp[i] * table(rpm[i])).abs() < 1e-9 * 1500.0, "crank torque at {} s", time[i]);
        assert!((shaft[i] - 1.6 * crank[i]).abs() < 1e-9 * 2400.0, "through the 10th gear at {} s", time[i]);
        let exact = 1.0 - (-time[i] / 0.15).exp();
        assert!((resp[i] - exact).abs() < 2e-4, "response {} against {exact} at {} s", resp[i], time[i]);
    }
    let last = time.len() - 1;
    let (e, q_cool, q_exh) = (
        col("engine_brake_energy_j")[last],
        col("engine_brake_coolant_heat_j")[last],
        col("engine_brake_exhaust_heat_j")[last],
    );
    assert!((e - q_cool - q_exh).abs() < 1e-9 * e, "{e} {q_cool} {q_exh}");
    assert!((q_cool - 0.15 * e).abs() < 1e-9 * e);
    let en = &r.summary.vehicle.energy;
    let total = (en.gravity_j - en.kinetic_change_j).abs();
    let share = r.summary.energy_shares.by_part["engine_brake"];
    assert!((share - e / total).abs() < 1e-12, "{share} against {}", e / total);
}

/// In neutral the engine brake cannot brake: no torque, and engine brake first leaves all of
/// the demand to the retarder (which then brakes as without an engine brake).
#[test]
fn no_engine_brake_in_neutral() {
    let r = run(&["vehicle.gearbox.gear=0", "simulation.duration_s=4"]);
    assert!(r.series.column("engine_brake_torque_nm").iter().all(|&t| t == 0.0));
    assert_eq!(r.summary.energy_shares.by_part["engine_brake"], 0.0);
    let none = run(&["vehicle.gearbox.gear=0", "simulation.duration_s=4", "engine_brake.kind=none"]);
    let (a, b) = (r.series.column("retarder_torque_nm"), none.series.column("retarder_torque_nm"));
    let last = a.len() - 1;
    assert!((a[last] - b[last]).abs() < 1e-6 * b[last], "{} against {}", a[last], b[last]);
}

/// Holding 70 km/h down 7 % in 10th gear (1940 rpm; about 400 kW for the endurance brakes),
/// engine brake first gives the engine brake the larger share of the energy and the retarder
/// the smaller (measured: 54 % and 22 %), retarder first the other way round (12 % and 65 %,
/// and the coolant derates the retarder); both hold the speed within 1 km/h.
#[test]
fn the_blending_strategies_share_in_their_order() {
    let hold = |blending: &str| {
        let b = format!("control.blending={blending}");
        let r = run(&[
            "control.mode=constant_speed",
            "control.set_speed_km_h=70",
            "initial.speed_km_h=70",
            "route.segments=[{length_m=3000, grade_percent=-7}]",
            "simulation.duration_s=90",
            &b,
        ]);
        let v = r.series.column("speed_km_h");
        let settled = &v[v.len() / 2..];
        let band = settled.iter().fold(0.0_f64, |m, &x| m.max((x - 70.0).abs()));
        assert!(band < 1.0, "{blending}: {band} km/h off");
        (r.summary.energy_shares.by_part["engine_brake"], r.summary.energy_shares.retarder)
    };
    let (eb_first, ret_in_eb_first) = hold("engine_brake_first");
    let (eb_in_ret_first, ret_first) = hold("retarder_first");
    assert!(eb_first > eb_in_ret_first + 0.1, "{eb_first} against {eb_in_ret_first}");
    assert!(ret_first > ret_in_eb_first + 0.1, "{ret_first} against {ret_in_eb_first}");
}

/// Impossible combinations are refused with the key path.
#[test]
fn bad_engine_brake_input_is_refused() {
    let refused = |sets: &[&str], key: &str, says: &str| refused("truck-intarder-engine-brake", sets, key, says);
    refused(&["engine_brake.speed_rpm=[1000, 900, 2000]"], "engine_brake.speed_rpm", "strictly increasing");
    refused(&["engine_brake.torque_nm=[1000, 1200]"], "engine_brake.torque_nm", "one per engine_brake.speed_rpm");
    refused(&["engine_brake.stages=[0.5, 0.8]"], "engine_brake.stages", "the last stage to be 1");
    refused(
        &["engine_brake.kind=none", "control.blending=retarder_first"],
        "control.blending",
        "an engine brake is fitted",
    );
}

/// Volvo VR3250 on an FH12 at 40 t with its exhaust brake, 90 km/h (Commercial Motor, 1 July
/// 1999): about 600 kW for about 20 s on cool oil, then about 400 kW as the oil and coolant heat.
/// Within 15 % at 10 s and at 120 s (the oil's heat capacity and the exchanger's conductance
/// are not published: the example's header says how they were chosen). Measured: 581 kW at
/// 10 s, above 540 kW until 18 s, 422 kW at 120 s.
#[test]
fn the_vr3250_peak_on_cool_oil_and_its_sustained_power() {
    let r = run_file(&named("truck-vr3250-oil-heat"), &[]);
    let p10 = at(&r, "retarder_power_w", 10.0);
    let p120 = at(&r, "retarder_power_w", 120.0);
    assert!((p10 - 600e3).abs() < 0.15 * 600e3, "{p10} W at 10 s");
    assert!((p120 - 400e3).abs() < 0.15 * 400e3, "{p120} W at 120 s");
    // The peak lasts "about 20 s": at least 90 % of 600 kW from 3 s to 15 s, then it falls.
    for t in [3.0, 8.0, 15.0] {
        assert!(at(&r, "retarder_power_w", t) > 0.9 * 600e3, "{} W at {t} s", at(&r, "retarder_power_w", t));
    }
    assert!(at(&r, "retarder_power_w", 30.0) < 0.8 * 600e3);
    // What ends the peak is the oil, not the coolant: the oil protection lowers the ceiling
    // from about 16 s, while the coolant stays below its derating's 95 °C.
    let oil = r.summary.thermal.retarder_oil.expect("the oil's figures");
    let start = oil.protection_start_time_s.expect("the oil protection acts");
    assert!((10.0..25.0).contains(&start), "{start} s");
    assert!(r.summary.thermal.peak_coolant_temperature_c < 95.0);
    assert!(r.summary.thermal.heat_balance_relative_residual < 1e-10);
    assert!(r.summary.vehicle.energy.relative_residual < 1e-6);
}

/// The oil lump's laws, from the rows: the exchanger's heat is `UA·(T_oil − T_cool)` in every
/// row (6.5 kW/K), the oil's balance `C_oil·(T_oil(t) − T_oil(0)) = ∫P_ret − ∫Q_hx` holds to
/// the integration error, the recorded ∫P_ret is the vehicle's retarder work, its protection's
/// factor is `1 − 0.73·clamp((T_oil − 149 °C)/20 K, 0, 1)` of the oil at the last sample
/// (within the oil's change over the 0.1 s sample time), and once steady the retarder brakes
/// with what the exchanger carries away. The oil's figures in the summary are the columns'.
#[test]
fn the_retarder_oil_follows_its_laws() {
    let r = run_file(&named("truck-vr3250-oil-heat"), &[]);
    let col = |n: &str| r.series.column(n);
    let (t_oil, t_cool, q_hx, f_oil, p_ret) = (
        col("retarder_oil_temperature_c"),
        col("coolant_temperature_c"),
        col("retarder_oil_coolant_heat_w"),
        col("oil_derate_factor"),
        col("retarder_power_w"),
    );
    let (e_in, e_out) = (col("retarder_oil_retarder_heat_j"), col("retarder_oil_exchanger_heat_j"));
    // The balance's residual is the integration's (Newton stops at its tolerance): measured as
    // the summary's closures are, against the run's largest heat (measured: 1.2e-7).
    let scale = e_in[e_in.len() - 1];
    for i in 0..t_oil.len() {
        assert!((q_hx[i] - 6.5e3 * (t_oil[i] - t_cool[i])).abs() < 1e-6 * 6.5e3 * 100.0, "row {i}");
        let stored = 65e3 * (t_oil[i] - t_oil[0]);
        assert!((stored - (e_in[i] - e_out[i])).abs() < 1e-6 * scale, "row {i}: {stored} {}", e_in[i] - e_out[i]);
        // The factor is the last sample's: between the law at this row's oil and at the row
        // before's (rows a sample apart), to rounding.
        let law = |t: f64| 1.0 - 0.73 * ((t - 149.0) / 20.0).clamp(0.0, 1.0);
        let (f, f_before) = (law(t_oil[i]), law(t_oil[i.saturating_sub(1)]));
        let off = (f_oil[i] - f).abs().min((f_oil[i] - f_before).abs());
        assert!(off < 1e-3, "row {i}: {} against {f} and {f_before}", f_oil[i]);
    }
    let last = t_oil.len() - 1;
    let e_ret = r.summary.vehicle.energy.retarder_j;
    assert!((e_in[last] - e_ret).abs() < 1e-6 * e_ret, "{} against {e_ret}", e_in[last]);
    assert!((p_ret[last] - q_hx[last]).abs() < 0.01 * p_ret[last], "{} against {}", p_ret[last], q_hx[last]);
    let oil = r.summary.thermal.retarder_oil.expect("the oil's figures");
    assert_eq!(oil.peak_temperature_c, t_oil.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    assert_eq!(oil.min_derate_factor, f_oil.iter().copied().fold(1.0, f64::min));
    let time = col("time_s");
    let i = f_oil.iter().position(|&f| f < 1.0).expect("the protection acts");
    assert_eq!(oil.protection_start_time_s, Some(time[i]));
    assert_eq!(oil.protection_start_distance_m, Some(col("distance_m")[i]));
}

/// Voith SWR water retarder (manufacturer's data): 750 kW together with the engine brake, and
/// 20–30 % more continuous braking power than the oil retarder VR 115 H of the same 3500 N m.
/// The oil retarder is this truck with retarder.fluid = "oil" and the oil lump that reproduced
/// the VR3250's figures (65 kJ/K, 6.5 kW/K). Measured: 729 kW at 10 s; after 600 s 545 against
/// 427 kW, 1.28 times.
#[test]
fn the_water_retarders_peak_and_its_gain_over_an_oil_retarder() {
    let file = named("truck-water-retarder");
    let water = run_file(&file, &[]);
    let both = at(&water, "retarder_power_w", 10.0) + at(&water, "engine_brake_power_w", 10.0);
    assert!((both - 750e3).abs() < 0.05 * 750e3, "{both} W");
    let oil = run_file(
        &file,
        &[
            "retarder.fluid=oil",
            "retarder_oil.model=lump",
            "retarder_oil.heat_capacity_j_k=65e3",
            "retarder_oil.exchanger_conductance_w_k=6.5e3",
        ],
    );
    let last = |r: &FullRunResult| *r.series.column("retarder_power_w").last().expect("rows");
    let gain = last(&water) / last(&oil);
    assert!((1.2..=1.3).contains(&gain), "{gain}: {} against {} W", last(&water), last(&oil));
    // The water retarder's heat enters the coolant at once: no oil columns, and its coolant
    // balance closes with P_ret as the source.
    assert!(water.series.index("retarder_oil_temperature_c").is_none());
    assert!(water.summary.thermal.heat_balance_relative_residual < 1e-10);
}

/// A primary retarder turns at `k·ω_p` with `k = G·s` and brakes the propeller shaft with
/// `k·T(p, k·ω_p)` (the coach's 0.24 m rotor, s = 1.6, λ = 0.0005 + 0.0733·p, ρ = 850): row by
/// row, in whichever gear the automatic gearbox holds.
#[test]
fn a_primary_retarder_brakes_through_the_gear() {
    let r = run_file(&named("coach-primary-retarder"), &["simulation.duration_s=200"]);
    let col = |n: &str| r.series.column(n);
    let (gear, w_p, p, torque) = (col("gear"), col("propshaft_speed_rad_s"), col("filling"), col("retarder_torque_nm"));
    let ratios = [3.51, 1.9, 1.43, 1.0, 0.74, 0.64];
    let scale = 850.0 * 0.24_f64.powi(5);
    let mut gears = std::collections::BTreeSet::new();
    for i in 0..gear.len() {
        let k = ratios[gear[i] as usize - 1] * 1.6;
        let w = k * w_p[i];
        let expected = k * (0.0005 + 0.0733 * p[i]) * scale * w * w;
        assert!((torque[i] - expected).abs() < 1e-9 * expected.max(1.0), "row {i}: {} against {expected}", torque[i]);
        gears.insert(gear[i] as usize);
    }
    assert!(!gears.is_empty());
}

/// Water retarders have no oil, primary retarders need a gear: refused with the key.
#[test]
fn impossible_retarders_are_refused() {
    refused("truck-water-retarder", &["retarder_oil.model=lump"], "retarder_oil.model", "no oil");
    // Every other key of the oil and its protection, though only unused without a lump.
    for key in [
        "retarder_oil.heat_capacity_j_k=6e4",
        "retarder_oil.exchanger_conductance_w_k=5e3",
        "initial.retarder_oil_temperature_c=60",
        "control.oil_derate_start_c=140",
        "control.oil_derate_band_k=10",
        "control.oil_min_derate_factor=0.3",
    ] {
        refused("truck-water-retarder", &[key], key.split('=').next().unwrap(), "a water retarder has no oil");
    }
    // On an oil retarder without a lump the same keys are only unused (a warning).
    let oil = load_scenario(&named("truck-intarder-engine-brake"), &strings(&["retarder_oil.heat_capacity_j_k=6e4"]));
    let warnings = oil.expect("accepted").warnings;
    assert!(warnings.iter().any(|w| w.to_string().contains("retarder_oil.heat_capacity_j_k")), "{warnings:?}");
    refused(
        "coach-primary-retarder",
        &["vehicle.gearbox.mode=fixed", "vehicle.gearbox.gear=0"],
        "retarder.mounting",
        "never brakes",
    );
}

/// The braking downshift: slowing down 8 % on both brakes with an automatic gearbox (upshift
/// 1900 rpm, downshift 1000 rpm), the gearbox holds, at every row after the first sample, the
/// lowest gear that keeps the engine at most at 1900 rpm (one sample's lag allowed: the gear
/// is the braking gear at the speed 0.1 s earlier, or the one below it), so the engine brakes
/// harder than without the rule, where the engine falls to 1000 rpm before each downshift.
#[test]
fn a_braking_downshift_holds_the_lowest_gear_below_the_upshift_speed() {
    let sets = |on: &'static str| {
        vec![
            "vehicle.gearbox.mode=automatic",
            "vehicle.gearbox.upshift_rpm=1900",
            "vehicle.gearbox.downshift_rpm=1000",
            "route.segments=[{length_m=3000, grade_percent=-8}]",
            "simulation.duration_s=30",
            on,
        ]
    };
    let with = run(&sets("vehicle.gearbox.braking_downshift=true"));
    let without = run(&sets("vehicle.gearbox.braking_downshift=false"));
    let ratios = [14.93, 11.67, 9.02, 7.08, 5.64, 4.4, 3.39, 2.65, 2.05, 1.6, 1.28, 1.0];
    let (time, gear, w_p) =
        (with.series.column("time_s"), with.series.column("gear"), with.series.column("propshaft_speed_rad_s"));
    let braking_gear =
        |w: f64| (1..=12).find(|&g| ratios[g - 1] * w * 60.0 / (2.0 * std::f64::consts::PI) <= 1900.0).unwrap_or(12);
    let mut lowered = 0;
    for i in 1..time.len() {
        if time[i] < 0.2 {
            continue;
        }
        let g = gear[i] as usize;
        let lag = time.iter().rposition(|&t| t <= time[i] - 0.1).unwrap_or(i);
        let (now, before) = (braking_gear(w_p[i]), braking_gear(w_p[lag]));
        assert!(
            g == now || g == before || g + 1 == before,
            "{} s: gear {g}, braking gear {now} ({before} 0.1 s before)",
            time[i]
        );
        lowered += usize::from(g < gear[0] as usize);
    }
    assert!(lowered > 0, "never shifted down");
    let e = |r: &FullRunResult| *r.series.column("engine_brake_energy_j").last().unwrap();
    assert!(e(&with) > 1.05 * e(&without), "{} against {}", e(&with), e(&without));
    assert!(with.summary.vehicle.gear_shifts > without.summary.vehicle.gear_shifts);
}

/// The retarding chart of every brake (retarder_core::capability) against the published
/// figures and the runs. VR3250 at 90 km/h: short term 600 kW (its limit), sustained about
/// 400 kW (Commercial Motor), within 15 %; the run's power after 120 s, its protections in
/// their bands, is at least the chart's sustained power (which is held without any derating)
/// and the chart's 1 min lies between. The chart's transient against the run: the largest
/// power held from the initial temperatures until the run's oil protection starts equals the
/// run's mean retarder power over that time, within 3 %. The engine brake's chart torque in
/// the held gear is the run's at full stage. A primary retarder gives nothing in neutral.
/// Measured: 600, 380 (1 min) and 373 kW (sustained); the run 418 kW at 120 s.
#[test]
fn the_capability_chart_of_every_brake_against_published_figures_and_runs() {
    use retarder_core::capability::{chart, heat::HeatPath};
    let file = named("truck-vr3250-oil-heat");
    let sc = load_scenario(&file, &[]).expect("the example").scenario;
    let row = &chart(&sc, &[90.0 / 3.6])[0];
    let omega = row.propshaft_speed_rad_s;
    let kw = |t: f64| t * omega;
    let neutral = row.neutral.retarder_torque_nm;
    let (short, minute, sustained) = (kw(neutral.short_term), kw(neutral.one_minute), kw(neutral.sustained));
    assert!((short - 600e3).abs() < 1e-6 * 600e3, "{short} W short term");
    assert!((sustained - 400e3).abs() < 0.15 * 400e3, "{sustained} W sustained");
    assert!(sustained <= minute && minute <= short, "{sustained} ≤ {minute} ≤ {short}");
    let r = run_file(&file, &[]);
    let p120 = at(&r, "retarder_power_w", 120.0);
    assert!(p120 >= sustained && p120 < 1.15 * sustained, "{p120} W run at 120 s against {sustained} W");
    // The transient: the run brakes at its ceiling until its oil protection starts at t_s.
    let t_s = r.summary.thermal.retarder_oil.and_then(|o| o.protection_start_time_s).expect("the protection acts");
    let time = r.series.column("time_s");
    let (p, q) =
        (r.series.column("retarder_power_w").to_vec(), r.series.column("engine_brake_coolant_heat_w").to_vec());
    let n = time.iter().position(|&t| t >= t_s).expect("rows to t_s");
    let mean = |y: &[f64]| (1..=n).map(|k| 0.5 * (y[k] + y[k - 1]) * (time[k] - time[k - 1])).sum::<f64>() / time[n];
    let (p_mean, q_mean) = (mean(&p), mean(&q));
    let held = HeatPath::of(&sc).held_power(1e9, q_mean, Some(time[n]));
    assert!((held - p_mean).abs() < 0.03 * p_mean, "held {held} W for {} s against the run's {p_mean} W", time[n]);
    // The engine brake in the held 11th gear: the chart's torque is the run's at full stage.
    let eb = row.gears[10].expect("11th gear at 90 km/h").engine_brake_torque_nm;
    let (torque, response) = (r.series.column("engine_brake_torque_nm"), r.series.column("engine_brake_response"));
    let (v, k) = (r.series.column("speed_km_h"), response.iter().position(|&x| x > 0.999).expect("full stage"));
    // Both engine speeds are at the table's top (2300 rpm, 600 N m at the crank, held beyond).
    assert!((torque[k] - eb).abs() < 0.02 * eb, "{} N m at {} km/h in the run against {eb} N m", torque[k], v[k]);
    // A primary retarder in neutral brakes nothing; in gear its torque is k·T(k·ω_p).
    let coach = load_scenario(&named("coach-primary-retarder"), &[]).expect("the example").scenario;
    let row = &chart(&coach, &[60.0 / 3.6])[0];
    assert_eq!(row.neutral.retarder_torque_nm.short_term, 0.0);
    let (g, case) = row.best_gear().expect("a gear at 60 km/h");
    let k = coach.retarder.rotor_ratio(coach.vehicle.gearbox.ratio(g));
    let t = k * retarder_core::capability::short_term_torque(&coach, k * row.propshaft_speed_rad_s);
    assert_eq!(case.retarder_torque_nm.short_term, t);
}

/// DAF's retarder stages, "about 40 %, 80 % and 100 % of the maximum": the lever of three
/// (control.stage_demands = [0.4, 0.8, 1.0], the example's) without the engine brake, at
/// 83 km/h where the retarder is power-limited (500 kW): each stage's power after 5 s is its
/// share of the full stage's, within 0.03 (the valve's static band is a fixed ±8.6 kPa of
/// sump pressure, so the smaller fillings are off by more of themselves). Measured: 0.404 and
/// 0.799. As a share of the coil current (the paper's stage switch) the first stage gives
/// more than half (0.4 A fills the brake to λ(0.4)/λ(p_max) of its ceiling). A fourth stage
/// is refused.
#[test]
fn the_daf_lever_of_three_stages() {
    let power_with = |sets: &[&str]| {
        let all: Vec<&str> = ["engine_brake.kind=none"].into_iter().chain(sets.iter().copied()).collect();
        at(&run(&all), "retarder_power_w", 5.0)
    };
    let power = |stage: &str| power_with(&[stage]);
    let full = power("control.stage=3");
    for (stage, share) in [("control.stage=1", 0.4), ("control.stage=2", 0.8)] {
        let got = power(stage) / full;
        assert!((got - share).abs() < 0.03, "{stage}: {got} of the full stage's {full} W");
    }
    let by_current = power_with(&["control.stage=1", "control.stage_reference=current"]) / full;
    assert!(by_current > 0.5, "{by_current}");
    refused("truck-intarder-engine-brake", &["control.stage=4"], "control.stage", "from 0 to 3");
}

/// Scania R4100 (manufacturer's data): 4100 N m; the earlier model 3500 N m. At full stage
/// from 70 km/h (ω_p ≥ 100 rad/s throughout, where a full circuit exceeds the rating) the
/// torque reaches 90 % of the rating within 1 s and holds within 3 % of it until the coolant
/// derates the brake (the valve's static band keeps the chain 4 % under, docs/brakes.md);
/// the same truck rated 3500 N m holds 3500. No warning that the rating is out of reach; the
/// energy and heat closures below 1e-6 with the retarder, its oil lump and the exhaust brake.
#[test]
fn the_scania_r4100_reaches_its_rating() {
    let file = named("truck-scania-r4100");
    let loaded = load_scenario(&file, &[]).expect("the example");
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    for rating in [4100.0, 3500.0] {
        let r = run_file(&file, &[&format!("retarder.max_torque_nm={rating}")]);
        let col = |n: &str| r.series.column(n);
        let (t, torque, w, f) =
            (col("time_s"), col("retarder_torque_nm"), col("propshaft_speed_rad_s"), col("derate_factor"));
        let reach = (0..t.len()).find(|&k| torque[k] >= 0.9 * rating).map(|k| t[k]).expect("reaches 90 %");
        assert!(reach <= 1.0, "{rating} N m: 90 % after {reach} s");
        for k in (0..t.len()).filter(|&k| t[k] >= 2.0 && f[k] == 1.0) {
            assert!(w[k] >= 100.0, "row {k}: {} rad/s", w[k]);
            assert!((torque[k] - rating).abs() < 0.03 * rating, "{rating} N m: {} N m at {} s", torque[k], t[k]);
        }
        assert!(r.summary.thermal.heat_balance_relative_residual < 1e-10);
        assert!(r.summary.vehicle.energy.relative_residual < 1e-6);
    }
}

//! The route map's preview (sim::preview, docs/control.md "Preview"): the feedforward of
//! the torque that holds the set speed ahead, against the PID alone, on the examples'
//! grade steps.

mod common;

use retarder_io::validate::load_scenario;

type Run = retarder_core::sim::full_level::FullRunResult;

/// The example `name` with the PID alone (common::PID_ALONE), then `sets`; a preview time
/// set is the apply's too (the point preview of one horizon these tests measure).
fn run(name: &str, sets: &[&str]) -> Run {
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    for s in sets {
        if let Some(t) = s.strip_prefix("control.grade_preview_s=") {
            all.push(format!("control.grade_preview_apply_s={t}"));
        }
    }
    common::run_pid_alone(name, &all.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The largest |v − v_set| [km/h] over the rows from `from_s` on.
fn worst_error(r: &Run, from_s: f64) -> f64 {
    largest_error(r, from_s, f64::INFINITY, f64::abs)
}

/// The largest `f(v − v_set)` [km/h] over the rows from `from_s` to `to_s`.
fn largest_error(r: &Run, from_s: f64, to_s: f64, f: fn(f64) -> f64) -> f64 {
    let (t, v, set) = (r.series.column("time_s"), r.series.column("speed_km_h"), r.series.column("set_speed_km_h"));
    (0..t.len()).filter(|&k| (from_s..=to_s).contains(&t[k])).map(|k| f(v[k] - set[k])).fold(f64::MIN, f64::max)
}

/// The 40 t truck at 60 km/h: 2 km at −3 %, 7 km at −6 %, then −2 %. At the −6 → −2 % step the
/// brake must give back m·g·0.04 ≈ 15.7 kN (0.39 m/s² of the 40 t) and the retarder's release
/// takes about 1.1 s: on the PID alone the truck slows by ~0.39·1.1 s ≈ 1.5 km/h before the
/// loop catches it (measured 1.41 km/h). With the map's torque 0.5 s ahead the release starts
/// before the step: the truck stays within 0.25 km/h of the set speed for the whole route
/// (measured 0.19 km/h), six times better. Off (0 s), the run is the PID's, bit for bit.
#[test]
fn the_preview_holds_the_truck_through_its_grade_steps() {
    let pid = run("truck-40t-full", &[]);
    let preview = run("truck-40t-full", &["control.grade_preview_s=0.5"]);
    let off = run("truck-40t-full", &["control.grade_preview_s=0"]);
    let (e_pid, e_preview) = (worst_error(&pid, 0.0), worst_error(&preview, 0.0));
    assert!(e_pid > 1.0, "the PID alone: {e_pid} km/h");
    assert!(e_preview < 0.25, "with the preview: {e_preview} km/h");
    assert_eq!(pid.series.column("speed_km_h"), off.series.column("speed_km_h"));
    assert_eq!(pid.series.column("coil_current_a"), off.series.column("coil_current_a"));
}

/// The coach on the pass: the grade steps every 50 m of its profile (up to 4.6 %) are what
/// the PID follows with an error. After it has come back to the set speed from the flatter
/// stretch (at about 339 s) to the end of the pass the coach stays within 0.2 km/h with the
/// map's torque 0.3 s ahead (measured from 340 s: 0.175 km/h at the −8.1 → −3.9 % step at
/// 600 s, median 0.009; 0.06 km/h from 678 s); on the PID alone it leaves the ±0.5 km/h band
/// at that step (1.44 km/h) and at the −4.5 → −7.1 % step at 671 s (0.77 km/h), median 0.093.
#[test]
fn the_preview_holds_the_coach_on_the_pass() {
    let pid = run("coach-full-pass", &[]);
    let preview = run("coach-full-pass", &["control.grade_preview_s=0.3"]);
    let (e_pid, e_preview) = (worst_error(&pid, 340.0), worst_error(&preview, 340.0));
    assert!(e_pid > 1.0, "the PID alone: {e_pid} km/h");
    assert!(e_preview < 0.2, "with the preview: {e_preview} km/h");
}

/// The current's ripple of a run (speed_hold.current_ripple_a: of the current the unit asks for,
/// before the driver's jump across the overlap) [A].
fn ripple(r: &Run) -> f64 {
    r.summary.vehicle.speed_hold.as_ref().expect("a speed hold").current_ripple_a.expect("held windows")
}

/// Within a speed band (`control.preview_band_km_h`, route::taut_string) the feedforward
/// holds the set speed on the taut string's slope through the band's energy tube: its braking
/// turns from rising to falling only where the road makes it, not at every turn of the map's
/// grade. On the coach's pass the grade turns within most 10 s windows, the string in 4 % of
/// them (docs/control.md): with the point preview (0.3 s) the current the unit asks for swings
/// by 0.015 A about its trend, with a ±0.05 km/h band (t_p 0.5 s, the PID's dead band
/// 0.03 km/h) by half of it, 0.007 A (on the examples' 0.1 s rows), and the coach stays within
/// 0.3 km/h from 340 s (measured 0.277 km/h, at the −8.1 → −3.9 % release at 598 s). The truck,
/// the same keys: within 0.2 km/h over its whole route (measured 0.189, at the −3 → −6 % step)
/// with no ripple (7e-6 A). A start outside the band is taken at its edge here
/// (`control.preview_entry_s = 0`; the next test plans the entry), and one preview time serves
/// both ways (the test after it takes an apply's).
#[test]
fn a_band_preview_holds_both_vehicles_without_a_ripple() {
    let band = [
        "control.preview_band_km_h=0.05",
        "control.grade_preview_s=0.5",
        "control.pid.dead_band_km_h=0.03",
        "control.preview_entry_s=0",
    ];
    let point = run("coach-full-pass", &["control.grade_preview_s=0.3"]);
    let coach = run("coach-full-pass", &band);
    let truck = run("truck-40t-full", &band);
    assert!(ripple(&point) > 1.5 * ripple(&coach), "the point preview: {} A", ripple(&point));
    assert!(ripple(&coach) < 0.01, "the coach with a band: {} A", ripple(&coach));
    assert!(worst_error(&coach, 340.0) < 0.3, "the coach from 340 s: {} km/h", worst_error(&coach, 340.0));
    assert!(ripple(&truck) < 0.02, "the truck with a band: {} A", ripple(&truck));
    assert!(worst_error(&truck, 0.0) < 0.2, "the truck: {} km/h", worst_error(&truck, 0.0));
}

/// The planned entry into the band (`control.preview_entry_s`, route::taut_string::
/// slopes_with_entry), on the coach's pass as shipped. After the flatter stretch the coach has
/// slowed to 45 km/h; on the −8.5 % after it, brake off, it gains 0.55 m/s² (2 km/h a second),
/// and the brake needs about 0.9 s from empty to apply. Taken at the band's edge, the plan
/// asks for the hold torque at once and only the PID's proportional term keeps the brake off
/// until about 2 km/h below; the brake then reaches the hold torque only above the set speed:
/// the overshoot (330–345 s, from the series) is over 0.3 km/h (measured 0.373), and so is the
/// summary's `max_error_after_settling_km_h`, counted from the end of the approach into the band at
/// about 334 s. Planned over 1.5 s (25 m at 60 km/h), the string brakes less than the grade asks
/// by the speed still missing (`g + E/L`), so the demand rises with the plan while the speed
/// comes up: an overshoot under 0.2 km/h (measured 0.133), and the summary's figure under
/// 0.25 km/h (measured 0.144, now at the −8.1 → −3.9 % release at 599 s). No ripple either way.
#[test]
fn the_band_preview_plans_the_entry_after_the_flatter_stretch() {
    let run = |sets: &[&str]| {
        let r = common::run_full("coach-full-pass", sets);
        (largest_error(&r, 330.0, 345.0, |e| e), r.summary.vehicle.speed_hold.expect("a speed hold"))
    };
    let ((o_plan, planned), (o_edge, edge)) = (run(&[]), run(&["control.preview_entry_s=0"]));
    let after = |h: &retarder_core::sim::summary::SpeedHold| h.max_error_after_settling_km_h.expect("settled");
    assert!(o_edge > 0.3 && after(&edge) > 0.3, "at the band's edge: {o_edge}, {} km/h", after(&edge));
    assert!(o_plan < 0.2, "planned: an overshoot of {o_plan} km/h");
    assert!(after(&planned) < 0.25, "planned: {} km/h after settling", after(&planned));
    assert!(planned.current_ripple_a.expect("held windows") < 0.02);
}

/// The torque's response to a step of the coil current on the brake alone (model.level =
/// "brake") of example `name` at rotor speed `omega` [rad/s]: its mean response `∫(1 − r) dt`
/// and its 50 % time [s], `r` the torque's share of its change.
fn step_response(name: &str, omega: f64, before: f64, after: f64) -> (f64, f64) {
    let step = format!("control.current_a={{ kind = \"step\", time_s = 5.0, before = {before}, after = {after} }}");
    let speed = format!("brake.rotor_speed_rad_s={omega}");
    let sets = [
        "model.level=brake",
        &speed,
        "control.mode=current",
        &step,
        "simulation.duration_s=12",
        "simulation.output_interval_s=0.005",
    ];
    let retarder_core::sim::LevelResult::Valve(r) = common::run_example(name, &sets) else {
        panic!("a brake-level run")
    };
    let (t, torque) = (r.series.column("time_s"), r.series.column("retarder_torque_nm"));
    let k0 = t.iter().position(|&x| x >= 5.0).expect("the step");
    let (t0, t1) = (torque[k0 - 1], torque[torque.len() - 1]);
    let left = |k: usize| 1.0 - (torque[k] - t0) / (t1 - t0);
    let mean = (k0..t.len() - 1).map(|k| 0.5 * (left(k) + left(k + 1)) * (t[k + 1] - t[k])).sum::<f64>();
    let half = (k0..t.len()).find(|&k| left(k) <= 0.5).expect("half the change");
    (mean, t[half] - 5.0)
}

/// The chain applies faster than it releases, and the examples preview each way by its brake's
/// response. Up, the supply's 8 bar drives the sump's air in choked; down, the sump's own
/// 1.5 bar pushes it out to the atmosphere, and the oil drains out of the circuit rather than
/// being pushed in. Each brake at its rotor speed at 60 km/h (coach 4.1·16.67/0.54 = 126.5 rad/s,
/// truck 3.4·16.67/0.52 = 109 rad/s), between the currents that hold the grades on either side
/// of its big steps (coach 0.158 ↔ 0.279 A, truck 0.312 ↔ 0.80 A; down to 0.065 A below the
/// lower one, the driver's jump across the overlap, 2·0.9·0.036 A). Measured: mean response
/// up 0.155 s and 0.38 s, down 0.69 s and 0.80 s; 50 % times up 0.09 s and 0.25 s, down 0.32 s
/// and 0.45 s. The peak error of a grade step is the fast part's, so the examples' preview
/// times are the 50 % times plus half the 0.1 s sample (a step ahead is seen at the first
/// sample after the horizon crosses it): within 0.03 s.
#[test]
fn each_brake_applies_faster_than_it_releases_and_is_previewed_by_it() {
    for (name, omega, low, high) in [("coach-full-pass", 126.5, 0.158, 0.279), ("truck-40t-full", 109.0, 0.312, 0.80)] {
        let ((mean_up, half_up), (mean_down, half_down)) =
            (step_response(name, omega, low, high), step_response(name, omega, high, low - 0.065));
        assert!(mean_up < 0.6 * mean_down, "{name}: up {mean_up} s, down {mean_down} s");
        assert!(half_up < 0.6 * half_down, "{name}: half up {half_up} s, down {half_down} s");
        let file = common::example_file(name);
        let control = load_scenario(&file, &[]).expect("the example").scenario.control;
        let (t_a, t_p) = (control.grade_preview_apply_s.expect("an apply's preview"), control.grade_preview_s);
        assert!((t_a - (half_up + 0.05)).abs() <= 0.03, "{name}: t_a {t_a} s against {half_up} s");
        assert!((t_p - (half_down + 0.05)).abs() <= 0.03, "{name}: t_p {t_p} s against {half_down} s");
    }
}

/// An apply's preview time shorter than the release's (`control.grade_preview_apply_s`), on the
/// examples as shipped (the coach t_a 0.15 s, t_p 0.35 s; the truck 0.3 s and 0.5 s) against one
/// time of 0.5 s for both ways. Before a steepening the demand steps 0.5 s ahead and the partly
/// filled brake takes its torque within τ̄ = 0.155 s (the test above), so it brakes too much for
/// about `t_p − τ̄ − T_s/2` = 0.3 s: at the coach's −4.5 → −7.1 % step (671 s) the hold needs
/// 520 N m more at the propeller shaft, 4.1 kN at the wheels (i_fd/(η_fd·r) = 4.1/(0.97·0.54)
/// per N m), which over 0.3 s takes about 0.068 m/s = 0.24 km/h off the 18 t coach (measured
/// 0.24 km/h between 665 and 675 s). With t_a = 0.15 s that time is gone (measured 0.07 km/h).
/// The truck's −3 → −6 % step (120 s): 0.19 km/h, and 0.11 km/h with t_a = 0.3 s.
#[test]
fn an_apply_previewed_nearer_takes_the_dip_out_of_a_steepening() {
    let one = ["control.grade_preview_s=0.5", "control.grade_preview_apply_s=0.5"];
    for (name, from, to) in [("coach-full-pass", 665.0, 675.0), ("truck-40t-full", 115.0, 125.0)] {
        let (shipped, single) = (common::run_full(name, &[]), common::run_full(name, &one));
        let (e_two, e_one) = (largest_error(&shipped, from, to, f64::abs), largest_error(&single, from, to, f64::abs));
        assert!(e_one > 0.15, "{name}, one preview time: {e_one} km/h at the steepening");
        assert!(e_two < 0.65 * e_one, "{name}, an apply's: {e_two} against {e_one} km/h");
    }
}

/// The map is exact, the mass is an estimate (`control.preview_mass_kg`): with a unit that
/// takes the 40 t truck for 36 t or 44 t the feedforward is off by about a tenth of the grade's
/// pull and the PID's integral takes the rest. The truck still holds within 0.3 km/h over the
/// whole route (measured 0.26 and 0.18 km/h, with the 0.02 km/h dead band), against 1.41 km/h
/// on the PID alone.
#[test]
fn the_preview_is_robust_to_a_wrong_mass() {
    for mass in ["36000", "44000"] {
        let r = run(
            "truck-40t-full",
            &[
                "control.grade_preview_s=0.5",
                "control.pid.dead_band_km_h=0.02",
                &format!("control.preview_mass_kg={mass}"),
            ],
        );
        let e = worst_error(&r, 0.0);
        assert!(e < 0.3, "estimated {mass} kg: {e} km/h");
    }
}

/// Whether the example `name` with `key = value` loads (it must) with a warning on `key` that
/// says `words`.
fn warns(name: &str, key: &str, value: &str, words: &str) -> bool {
    let file = common::example_file(name);
    let loaded = load_scenario(&file, &[format!("{key}={value}")]).expect("accepted");
    loaded.warnings.iter().any(|w| w.contains(key) && w.contains(words))
}

/// Rows coarser than the control unit's 0.1 s samples are warned about in constant-speed mode
/// (the hold's figures are the rows'; docs/control.md "The rows matter"): 0.5 s is, the
/// example's 0.1 s and 0.05 s are not; both accepted. With the preview the coach had before
/// its brake's 50 % times set it (t_p 0.5 s, t_a 0.3 s), its worst error from 340 s on 0.5 s
/// rows is half of what 0.1 s rows show (0.115 against 0.202 km/h, the same run: the peak at
/// the 598 s release falls between the coarse rows).
#[test]
fn rows_coarser_than_the_samples_are_warned_about() {
    let warned = |dt: &str| warns("coach-full-pass", "simulation.output_interval_s", dt, "miss the peaks");
    assert!(warned("0.5"));
    assert!(!warned("0.1") && !warned("0.05"));
    let former = ["control.grade_preview_s=0.5", "control.grade_preview_apply_s=0.3"];
    let coarse = common::run_full("coach-full-pass", &[former[0], former[1], "simulation.output_interval_s=0.5"]);
    let fine = common::run_full("coach-full-pass", &former);
    let (e_coarse, e_fine) = (worst_error(&coarse, 340.0), worst_error(&fine, 340.0));
    assert!(e_coarse < 0.7 * e_fine, "{e_coarse} against {e_fine} km/h");
}

/// A preview longer than four times the chain's 0.5 s delay is warned about (the brake changes
/// its torque seconds before the grade does; the coach's hold is already worse at 1 s than at
/// 0.3 s), 2 s is not; both are accepted.
#[test]
fn a_long_preview_is_warned_about() {
    let warned = |t_p: &str| warns("truck-40t-full", "control.grade_preview_s", t_p, "before the grade does");
    assert!(warned("3"));
    assert!(!warned("2"));
}

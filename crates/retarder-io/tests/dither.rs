//! The coil driver's dither (pneumatics::dither, docs/physics.md §4): its averaged effect on
//! the spool's friction against the dither resolved in time, where both apply (the valve
//! level), and what it does to the chain's constant-speed hold.

mod common;

use retarder_core::sim::LevelResult;

/// The example `name` (with the PID alone, common::PID_ALONE, for the full-level ones), then
/// `sets`.
fn run(name: &str, sets: &[&str]) -> LevelResult {
    if name.contains("full") {
        LevelResult::Full(Box::new(common::run_pid_alone(name, sets)))
    } else {
        common::run_example(name, sets)
    }
}

/// The valve's static staircase (0 → 1 A → 0 in steps of 0.1 A, 1.5 s each) with a 0.05 A,
/// 200 Hz dither, averaged and resolved: at the end of every level the chamber pressures
/// agree within 0.3 kPa (0.15 % of the 190 kPa span; the resolved one is taken at an instant
/// of its ripple), and so do the static gain (0.1 %) and the hysteresis (0.2 % of the span).
/// The resolved spool sticks and slips twice a period (thousands of mode switches), the
/// averaged one never sticks. Why 200 Hz and 0.05 A hold the averaging: F_d = 2.78·0.05 =
/// 0.139 N, 7 times the friction; ω_d = 1257 rad/s, 12.6 times the spool's natural frequency
/// √(2·100/0.02) = 100 rad/s; V_d = 0.139/√((0.02·1257 − 200/1257)² + 2²) = 5.5 mm/s, a
/// position ripple of 4.4 µm against the 0.5 mm overlap (with the friction's first harmonic,
/// pneumatics::dither: 5.4 mm/s).
///
/// With three times the friction (0.06 N, F_d = 2.3·F_c) the friction's first harmonic cuts the
/// dither's velocity to 3.6 mm/s; the two agree less well, each level within 2.5 kPa (the
/// largest, 2.1 kPa at 0.8 A, half the friction's band F_c/A_fb = 4.3 kPa), the hysteresis
/// within 0.3 % of the span: the averaging wants a dither force well above the friction.
#[test]
fn the_averaged_dither_is_the_resolved_one_on_average() {
    agree("valve.coulomb_friction_n=0.02", 300.0, 0.2);
    agree("valve.coulomb_friction_n=0.06", 2500.0, 0.3);
}

/// Averaged and resolved agree with `friction`: each level's pressure within `level_pa`, the
/// hysteresis within `hysteresis_percent` of the span.
fn agree(friction: &str, level_pa: f64, hysteresis_percent: f64) {
    let staircase = |model: &str| match run("valve-staircase", &["valve.dither_amplitude_a=0.05", friction, model]) {
        LevelResult::Valve(r) => r.summary,
        _ => panic!("a valve-level run"),
    };
    let averaged = staircase("valve.dither_model=averaged");
    let resolved = staircase("valve.dither_model=resolved");
    let (a, r) = (averaged.staircase.expect("levels"), resolved.staircase.expect("levels"));
    assert_eq!(a.levels.len(), r.levels.len());
    for (x, y) in a.levels.iter().zip(&r.levels) {
        assert!((x.1 - y.1).abs() < level_pa, "{friction}: at {} A: {} against {} Pa", x.0, x.1, y.1);
    }
    assert!((a.static_gain - r.static_gain).abs() < 1e-3 * r.static_gain, "{} {}", a.static_gain, r.static_gain);
    let (ha, hr) = (a.hysteresis_percent.expect("down again"), r.hysteresis_percent.expect("down again"));
    assert!((ha - hr).abs() < hysteresis_percent, "{friction}: hysteresis {ha} % against {hr} %");
    assert_eq!(averaged.spool_mode_switches, 0);
    assert!(resolved.spool_mode_switches > 1000, "{}", resolved.spool_mode_switches);
}

/// The 40 t truck holding 60 km/h down 6 % (examples/truck-40t-full.toml): without a dither
/// the valve's stiction under the PID's integral action is a limit cycle, the coil current
/// creeping and jumping (more than 0.05 A between 200 and 500 s, measured 0.108 A on the 0.1 s
/// rows, 0.09 A on the former 0.5 s ones); with the averaged 0.05 A dither the spool never
/// sticks and the current settles (within 0.005 A, measured constant to 1e-4 A) and the speed
/// within ±0.05 km/h of the set speed.
#[test]
fn the_dither_ends_the_trucks_limit_cycle() {
    let swing = |sets: &[&str]| {
        let LevelResult::Full(r) = run("truck-40t-full", sets) else { panic!("a full-level run") };
        let (t, i, v) =
            (r.series.column("time_s"), r.series.column("current_command_a"), r.series.column("speed_km_h"));
        let held: Vec<usize> = (0..t.len()).filter(|&k| (200.0..=500.0).contains(&t[k])).collect();
        let range = |y: &[f64]| {
            let (lo, hi) =
                held.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &k| (a.min(y[k]), b.max(y[k])));
            hi - lo
        };
        let worst = held.iter().map(|&k| (v[k] - 60.0).abs()).fold(0.0, f64::max);
        (range(&i), worst)
    };
    let (off, _) = swing(&["valve.dither_amplitude_a=0"]);
    assert!(off > 0.05, "without a dither the current swings by {off} A");
    let (on, speed) = swing(&["valve.dither_amplitude_a=0.05"]);
    assert!(on < 0.005, "with the dither the current swings by {on} A");
    assert!(speed < 0.05, "{speed} km/h off the set speed");
}

/// What the dither leaves, the overlap's play (control::overlap): to turn from filling to
/// emptying the spool crosses the overlap, `4k_s·x_o/K_fc = 4·100·0.5e-3/2.78 = 0.072 A` of
/// coil current in which the sump pressure holds. The coach on the pass
/// (examples/coach-full-pass.toml), whose grade changes every 50 m, turns many times a minute:
/// without the driver's jump across the play the integral sweeps it at each turn, the current
/// ripple (speed_hold.current_ripple_a) is above the verdict's 0.02 A (measured 0.029 A) and
/// the speed's median error on the last 250 s 0.145 km/h; with it, below (0.010 A) and
/// 0.095 km/h. On the truck's constant grade the jump starts no cycle (ripple below 0.005 A,
/// measured 0).
#[test]
fn the_jump_across_the_overlap_follows_the_pass() {
    let hold = |name: &str, sets: &[&str]| {
        let LevelResult::Full(r) = run(name, sets) else { panic!("a full-level run") };
        let (t, v) = (r.series.column("time_s"), r.series.column("speed_km_h"));
        let mut late: Vec<f64> = (0..t.len()).filter(|&k| t[k] >= 600.0).map(|k| (v[k] - 60.0).abs()).collect();
        late.sort_by(f64::total_cmp);
        let median = late.get(late.len() / 2).copied().unwrap_or(f64::NAN);
        (r.summary.vehicle.speed_hold.as_ref().expect("a speed hold").current_ripple_a.expect("held windows"), median)
    };
    let (ripple_off, median_off) = hold("coach-full-pass", &["control.overlap_compensation=false"]);
    let (ripple_on, median_on) = hold("coach-full-pass", &[]);
    assert!(ripple_off > 0.02, "without the jump the coach's current ripple is {ripple_off} A");
    assert!(ripple_on < 0.02, "with the jump the coach's current ripple is {ripple_on} A");
    assert!(median_on < 0.8 * median_off, "median speed error {median_on} against {median_off} km/h");
    let (truck, _) = hold("truck-40t-full", &[]);
    assert!(truck < 0.005, "the truck's ripple with the jump: {truck} A");
}

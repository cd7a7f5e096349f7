//! One control unit for the vehicle and the full level (docs/control.md): a stage schedule
//! over the route is taken at the control unit's samples at both levels; at the vehicle level
//! the ideal actuator sets the stage's filling, within the torque limit.

use retarder_core::params::Value;
use retarder_core::sim::{run_level_into, TimeSeries};

mod support;
use support::{coach, piece};

/// The coach at 60 km/h on −8 %, stage 5 from the start (it brakes hard), stage 1 from
/// 100 m on (the coach gathers speed again), the control unit sampled every 0.1 s, rows every
/// 0.1 s.
const SWITCH_M: f64 = 100.0;

fn scheduled(level: &str) -> retarder_core::scenario::Scenario {
    let n = Value::Num;
    let schedule = Value::from_pairs([
        ("distance_m", Value::Array(vec![n(0.0), n(SWITCH_M)])),
        ("stage", Value::Array(vec![Value::Int(5), Value::Int(1)])),
    ]);
    coach(&[
        ("model.level", Value::Str(level.into())),
        ("control.mode", Value::Str("stage".into())),
        ("control.stage_schedule", schedule),
        ("control.sample_time_s", n(0.1)),
        ("route.segments", Value::Array(vec![piece(3000.0, -8.0)])),
        ("simulation.duration_s", n(40.0)),
        ("simulation.output_interval_s", n(0.1)),
    ])
}

/// The time at which the distance column first reaches `x` (linear between rows).
fn crossing(series: &TimeSeries, x: f64) -> f64 {
    let (t, d) = (series.column("time_s"), series.column("distance_m"));
    let k = d.iter().position(|&v| v >= x).expect("the coach passes the switch");
    t[k - 1] + (t[k] - t[k - 1]) * (x - d[k - 1]) / (d[k] - d[k - 1])
}

/// Stage 5's demand (1) before the switch, stage 1's (0.2) from the first sample after it on.
fn check_switch(series: &TimeSeries, level: &str) -> (Vec<usize>, Vec<usize>) {
    let t_cross = crossing(series, SWITCH_M);
    let t_sample = (t_cross / 0.1).ceil() * 0.1;
    let (t, u) = (series.column("time_s"), series.column("brake_demand"));
    let before: Vec<usize> = (0..t.len()).filter(|&k| t[k] < t_cross - 1e-9).collect();
    let after: Vec<usize> = (0..t.len()).filter(|&k| t[k] > t_sample + 0.05).collect();
    assert!(before.len() > 40 && after.len() > 100, "{level}: the switch at {t_cross} s splits the run");
    for &k in &before {
        assert_eq!(u[k], 1.0, "{level}: stage 5 at {} s", t[k]);
    }
    for &k in &after {
        assert_eq!(u[k], 0.2, "{level}: stage 1 at {} s", t[k]);
    }
    (before, after)
}

#[test]
fn a_stage_schedule_over_the_route_holds_at_the_vehicle_and_the_full_level() {
    // The vehicle level: the ideal actuator sets the stage's filling, capped at the torque
    // limit. λ(p) = λ₀ + λ₁·p, T = λ(p)·ρ·ω²·D⁵ (docs/physics.md §3), T_lim = min(T_max, P_max/ω).
    let sc = scheduled("vehicle");
    let r = &sc.retarder;
    let (l0, l1) = (0.0005, 0.1399);
    let k_t = r.oil_density_kg_m3 * r.rotor_diameter_m.powi(5);
    let mut series = TimeSeries::default();
    run_level_into(&sc, &mut |_| {}, &mut series).expect("vehicle run");
    let (before, after) = check_switch(&series, "vehicle");
    let (w, torque, filling) =
        (series.column("propshaft_speed_rad_s"), series.column("retarder_torque_nm"), series.column("filling"));
    let mut limited = 0;
    for &k in &before {
        // At 60 km/h, ω = 126.5 rad/s: a full circuit would give (λ₀ + λ₁)·ρ·ω²·D⁵ ≈ 6.4 kN m,
        // above the limit, so the limit holds until the coach has slowed down.
        let limit = r.max_torque_nm.min(r.max_power_w / w[k]);
        let full = (l0 + l1) * k_t * w[k] * w[k];
        let expected = full.min(limit);
        assert!((torque[k] - expected).abs() < 1e-6 * expected, "{} N m against {expected} N m", torque[k]);
        if full > limit {
            limited += 1;
            assert!(filling[k] < 1.0);
        } else {
            assert_eq!(filling[k], 1.0);
        }
    }
    assert!(limited > 10, "{limited} rows at the limit");
    for &k in &after {
        let expected = (l0 + l1 * 0.2) * k_t * w[k] * w[k];
        assert_eq!(filling[k], 0.2);
        assert!((torque[k] - expected).abs() < 1e-9 * expected, "{} N m against {expected} N m", torque[k]);
    }

    // The full level: the same control unit, the same switch; its command is a coil current,
    // u·i_max (here 0.2 A) after the switch and the torque limit's current i_full before.
    let sc = scheduled("full");
    let mut series = TimeSeries::default();
    run_level_into(&sc, &mut |_| {}, &mut series).expect("full run");
    let (before, after) = check_switch(&series, "full");
    let (cmd, full) = (series.column("current_command_a"), series.column("full_current_a"));
    for &k in &before[1..] {
        assert_eq!(cmd[k], full[k].min(sc.control.max_current_a));
    }
    for &k in &after {
        assert_eq!(cmd[k], 0.2 * sc.control.max_current_a);
    }
}

//! One-hour descents at the vehicle level, without output writing (issue: ≥ 100 000× real
//! time at rtol 1e-6). Run with `cargo bench -p retarder-core`.
//!
//! - `constant_filling_route`: a 60-minute descent over a route of 60 grade segments with
//!   constant filling (events at every segment boundary).
//! - `constant_speed_pid`: the same with the constant-speed PID sampled every 0.1 s
//!   (36 000 controller samples, each a restart of the integrator).
//! - `output_every_0_1_s`: the PID run with a 0.1 s output grid (36 000 rows in memory), to
//!   show that recording does not dominate a run.

use criterion::{criterion_group, criterion_main, Criterion};
use retarder_core::constants::KMH;
use retarder_core::control::pid::{DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S, DEFAULT_SAMPLE_TIME_S};
use retarder_core::control::{ControlMode, PidParams, Signal};
use retarder_core::route::Route;
use retarder_core::scenario::Scenario;
use retarder_core::sim::run;
use std::hint::black_box;

fn hour_descent() -> Scenario {
    // 60 segments alternating −0.9 … −1.5 %, 1 km each: the paper bus needs about an hour.
    let pieces: Vec<(f64, f64)> = (0..60).map(|k| (1000.0, -0.9 - 0.6 * ((k * 7 % 10) as f64 / 10.0))).collect();
    let mut sc = Scenario { name: "bench".into(), route: Route::from_segments(&pieces, 1000.0), ..Scenario::default() };
    sc.simulation.duration_s = 3600.0;
    sc.simulation.output_interval_s = 10.0;
    sc.control.mode = ControlMode::Filling { demand: Signal::Constant(0.5) };
    sc
}

fn bench(c: &mut Criterion) {
    // The solver alone: filling 0.5 on a constant −3 % for an hour, rtol 1e-6, two rows.
    let mut plain = Scenario { name: "bench".into(), route: Route::constant(-3.0, None), ..Scenario::default() };
    plain.simulation.duration_s = 3600.0;
    plain.simulation.output_interval_s = 3600.0;
    plain.control.mode = ControlMode::Filling { demand: Signal::Constant(0.5) };
    let r = run(&plain, &mut |_| {}).unwrap();
    eprintln!(
        "solver alone: {} steps, {} RHS evaluations, {} rows",
        r.summary.solver.steps,
        r.summary.solver.rhs_evaluations,
        r.series.len()
    );
    c.bench_function("solver_alone_minus_3_percent_1_h", |b| {
        b.iter(|| black_box(run(black_box(&plain), &mut |_| {}).unwrap()))
    });

    let sc = hour_descent();
    let r = run(&sc, &mut |_| {}).unwrap();
    assert!(r.summary.end_time_s >= 3599.0, "the bench route must last the hour: {}", r.summary.end_time_s);
    c.bench_function("constant_filling_route", |b| b.iter(|| black_box(run(black_box(&sc), &mut |_| {}).unwrap())));

    let mut pid = sc.clone();
    let gains = PidParams::simc(
        &pid.vehicle,
        &pid.retarder,
        50.0 * KMH,
        DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S,
        DEFAULT_SAMPLE_TIME_S,
    );
    pid.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 50.0 * KMH, pid: gains };
    c.bench_function("constant_speed_pid", |b| b.iter(|| black_box(run(black_box(&pid), &mut |_| {}).unwrap())));

    let mut dense = pid.clone();
    dense.simulation.output_interval_s = 0.1;
    c.bench_function("output_every_0_1_s", |b| b.iter(|| black_box(run(black_box(&dense), &mut |_| {}).unwrap())));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);

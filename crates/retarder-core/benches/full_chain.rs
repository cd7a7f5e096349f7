//! The whole chain (model.level = "full"): a 30-minute descent of the coach of the examples
//! under constant-speed control, output every 0.1 s (18 000 rows). The target is
//! under 1 s on one core. Run with `cargo bench -p retarder-core --bench full_chain`; the
//! solver statistics and the real-time factor of one run are printed first.
//!
//! The route: 30 pieces of 1 km alternating −3 … −8 %, which the coach holds at 60 km/h on
//! the retarder alone (its sustained limit at 60 km/h is −11.5 %), with the control unit
//! sampled every 0.1 s (18 000 samples, each a restart of the integrator).

use criterion::{criterion_group, criterion_main, Criterion};
use retarder_core::params::Value;
use retarder_core::scenario::Scenario;
use retarder_core::sim::full_level::simulate;
use retarder_core::solver::Method;
#[path = "../tests/support/mod.rs"]
mod support;

use std::hint::black_box;
use std::time::Instant;

fn coach_descent() -> Scenario {
    let n = Value::Num;
    let pieces: Vec<Value> =
        (0..30).map(|k| support::piece(1000.0, -3.0 - 5.0 * f64::from((k * 7) % 10) / 9.0)).collect();
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("route.segments", Value::Array(pieces)),
        ("simulation.duration_s", n(1800.0)),
        ("simulation.output_interval_s", n(0.1)),
    ]);
    support::coach(&keys)
}

fn bench(c: &mut Criterion) {
    let sc = coach_descent();
    let t0 = Instant::now();
    let r = simulate(&sc, &mut |_| {}).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let s = &r.summary.vehicle;
    assert!(s.end_time_s >= 1799.0, "the descent must last 30 min: {}", s.end_time_s);
    let st = &s.solver;
    eprintln!(
        "full level, 30 min: {} rows; {} steps ({} rejected), {} Jacobians, {} LU, {} Newton iterations, {} restarts; \
         one run {:.3} s ({:.0}× real time); verdict: {}",
        r.series.len(),
        st.steps,
        st.rejected_steps,
        st.jacobian_evaluations,
        st.lu_decompositions,
        st.newton_iterations,
        st.restarts,
        wall,
        1800.0 / wall,
        r.summary.verdict
    );
    c.bench_function("full_level_30_min_constant_speed", |b| {
        b.iter(|| black_box(simulate(black_box(&sc), &mut |_| {}).unwrap()))
    });
    for method in [Method::TrBdf2, Method::Radau5] {
        let mut m = sc.clone();
        m.simulation.solver.method = method;
        let r = simulate(&m, &mut |_| {}).unwrap();
        let st = &r.summary.vehicle.solver;
        eprintln!(
            "  {method:?}: {} steps ({} rejected), {} Jacobians, {} LU, {} Newton iterations",
            st.steps, st.rejected_steps, st.jacobian_evaluations, st.lu_decompositions, st.newton_iterations
        );
        c.bench_function(&format!("full_level_30_min_constant_speed_{method:?}").to_lowercase(), |b| {
            b.iter(|| black_box(simulate(black_box(&m), &mut |_| {}).unwrap()))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);

//! The valve level: a 10 s current step response (0 → 0.5 A at 0.5 s) at rtol 1e-6 with the
//! paper's valve, 0.01 s output (issue: well under 50 ms). `cargo bench -p retarder-core
//! --bench valve`; with `RETARDER_WORK_PRECISION=1` it first prints the work-precision table of
//! both stiff methods (docs/numerics.md).

use criterion::{criterion_group, criterion_main, Criterion};
use retarder_core::control::{ControlMode, Signal};
use retarder_core::pneumatics::PortShape;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::valve_level::simulate;
use retarder_core::solver::Method;
use std::hint::black_box;
use std::time::Instant;

fn step(shape: PortShape) -> Scenario {
    let mut sc = Scenario { level: ModelLevel::Valve, ..Scenario::default() };
    sc.control.mode = ControlMode::Current { current: Signal::Step { time_s: 0.5, before: 0.0, after: 0.5 } };
    sc.valve.ports.shape = shape;
    sc.simulation.duration_s = 10.0;
    sc.simulation.output_interval_s = 0.01;
    sc
}

/// Work against precision: the final sump pressure's error against a Radau IIA run at rtol
/// 1e-12, and the time of a run (the fastest of several), for both stiff methods, without
/// output rows.
fn work_precision() {
    let mut base = step(PortShape::Circular);
    // The solver's work: two rows, not the 0.01 s output grid.
    base.simulation.output_interval_s = 10.0;
    let with = |method: Method, tol: f64| {
        let mut sc = base.clone();
        sc.simulation.solver.method = method;
        sc.simulation.solver.rtol = tol;
        sc.simulation.solver.atol = tol;
        sc
    };
    let reference = simulate(&with(Method::Radau5, 1e-12), &mut |_| {}).unwrap().summary.final_pressure_gauge_pa;
    eprintln!("work-precision, valve step 10 s (method, rtol = atol, steps, |Δp_end| [Pa], time per run):");
    for method in [Method::TrBdf2, Method::Radau5] {
        for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
            let sc = with(method, tol);
            let r = simulate(&sc, &mut |_| {}).unwrap();
            let reps = 50;
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let t0 = Instant::now();
                for _ in 0..reps {
                    black_box(simulate(black_box(&sc), &mut |_| {}).unwrap());
                }
                best = best.min(t0.elapsed().as_secs_f64() / reps as f64);
            }
            eprintln!(
                "  {method:?} {tol:e}: {} steps, error {:.2e} Pa, {:.3} ms",
                r.summary.solver.steps,
                (r.summary.final_pressure_gauge_pa - reference).abs(),
                best * 1e3
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    if std::env::var_os("RETARDER_WORK_PRECISION").is_some() {
        work_precision();
    }
    let circ = step(PortShape::Circular);
    c.bench_function("valve_step_10s_circular", |b| {
        b.iter(|| black_box(simulate(black_box(&circ), &mut |_| {}).unwrap()))
    });
    let rect = step(PortShape::Rectangular { slot_width_m: 0.004 });
    c.bench_function("valve_step_10s_rectangular", |b| {
        b.iter(|| black_box(simulate(black_box(&rect), &mut |_| {}).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

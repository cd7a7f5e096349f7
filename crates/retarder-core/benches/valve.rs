//! The valve level: a 10 s current step response (0 → 0.5 A at 0.5 s) at rtol 1e-6 with the
//! paper's valve (issue: well under 50 ms). `cargo bench -p retarder-core --bench valve`.

use criterion::{criterion_group, criterion_main, Criterion};
use retarder_core::control::{ControlMode, Signal};
use retarder_core::pneumatics::PortShape;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::valve_level::simulate;
use std::hint::black_box;

fn step(shape: PortShape) -> Scenario {
    let mut sc = Scenario { level: ModelLevel::Valve, ..Scenario::default() };
    sc.control.mode = ControlMode::Current { current: Signal::Step { time_s: 0.5, before: 0.0, after: 0.5 } };
    sc.valve.ports.shape = shape;
    sc.simulation.duration_s = 10.0;
    sc.simulation.output_interval_s = 0.01;
    sc
}

fn bench(c: &mut Criterion) {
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

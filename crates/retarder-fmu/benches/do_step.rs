//! How long one `fmi2DoStep` takes, median and worst case, for 1 ms and 10 ms communication
//! steps: the valve, the brake and the whole chain, with the inputs left alone and with a host
//! changing the coil current at every step (a control loop). `cargo bench -p retarder-fmu`.
//!
//! Each case runs the FMU's instance (the code behind `fmi2DoStep`, without the C call's few
//! nanoseconds) over its scenario and times every step with `Instant`.

use retarder_fmu::instance::Instance;
use retarder_fmu::variables::{Kind, Role};
use std::path::Path;
use std::time::Instant;

struct Case {
    name: &'static str,
    file: &'static str,
    duration_s: f64,
    /// The host sets the current: 0.5 + 0.3·sin(2π·2·t) A, every step.
    drive: bool,
}

fn instance(file: &Path, dir: &Path, stop: f64) -> Instance {
    let loaded = retarder_io::load_scenario(file, &[]).expect("example loads");
    let text = serde_json::to_string_pretty(&retarder_core::params::to_value(&loaded.scenario)).expect("json") + "\n";
    std::fs::write(dir.join("scenario.json"), &text).expect("write");
    let guid = retarder_fmu::description::guid(&text);
    let mut i = Instance::new(&guid, dir).expect("instance");
    i.setup(0.0, Some(stop)).expect("setup");
    i
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let cases = [
        Case { name: "valve, inputs unchanged", file: "valve-step.toml", duration_s: 10.0, drive: false },
        Case { name: "valve, current set every step", file: "valve-step.toml", duration_s: 10.0, drive: true },
        Case { name: "brake, inputs unchanged", file: "brake-step.toml", duration_s: 10.0, drive: false },
        Case { name: "brake, current set every step", file: "brake-step.toml", duration_s: 10.0, drive: true },
        Case { name: "full chain (coach)", file: "coach-full-pass.toml", duration_s: 120.0, drive: false },
    ];
    println!(
        "{:<34} {:>6} {:>8} {:>10} {:>10} {:>10} {:>10}",
        "case", "step", "steps", "median", "p99", "p99.9", "max"
    );
    for case in &cases {
        for h in [1e-3, 1e-2] {
            let dir = tempfile::tempdir().expect("tmp");
            let mut fmu = instance(&root.join(case.file), dir.path(), case.duration_s);
            let vr = |name: &str| fmu.vars.iter().position(|v| v.name == name).expect(name) as u32;
            let (cur, use_cur) =
                if case.drive { (Some(vr("current_in_a")), Some(vr("use_current_in"))) } else { (None, None) };
            if let Some(u) = use_cur {
                fmu.set(u, Kind::Boolean, 1.0).expect("switch");
            }
            fmu.enter_initialization().expect("init");
            fmu.exit_initialization().expect("init");
            let n = (case.duration_s / h).round() as usize;
            let mut times = Vec::with_capacity(n);
            let out = fmu.vars.iter().position(|v| matches!(v.role, Role::Output(_))).expect("output") as u32;
            for k in 0..n {
                let t = k as f64 * h;
                let t0 = Instant::now();
                if let Some(c) = cur {
                    let i = 0.5 + 0.3 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
                    fmu.set(c, Kind::Real, i).expect("input");
                }
                fmu.do_step(t, h).expect("step");
                let y = fmu.get(out, Kind::Real).expect("output");
                times.push(t0.elapsed().as_secs_f64());
                std::hint::black_box(y);
            }
            times.sort_by(f64::total_cmp);
            let us = |x: f64| format!("{:.1} µs", x * 1e6);
            println!(
                "{:<34} {:>6} {:>8} {:>10} {:>10} {:>10} {:>10}",
                case.name,
                format!("{} ms", h * 1e3),
                n,
                us(percentile(&times, 0.5)),
                us(percentile(&times, 0.99)),
                us(percentile(&times, 0.999)),
                us(*times.last().unwrap_or(&0.0))
            );
        }
    }
}

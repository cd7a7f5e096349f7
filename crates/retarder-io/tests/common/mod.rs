//! What the chain's tests share: an example run with `--set`s, and the examples' control unit
//! without its map.

use retarder_core::sim::full_level::FullRunResult;
use retarder_core::sim::{run_level, LevelResult};
use retarder_io::validate::load_scenario;
use std::path::PathBuf;

/// The full-level examples' control unit without its map (they preview the road within a band,
/// docs/control.md): the PID alone, as the tests of the PID, the dither, the jump across the
/// overlap and the point preview measure it. The band's dead band also makes the loop's
/// decisions at its edges fall a sample apart between two runs (the truck under Radau IIA
/// 0.074 km/h off the reference with it, within the band), which the tolerance tests avoid.
pub const PID_ALONE: [&str; 4] = [
    "control.preview_band_km_h=0",
    "control.grade_preview_s=0",
    "control.grade_preview_apply_s=0",
    "control.pid.dead_band_km_h=0",
];

/// The file of the example `name`, `examples/{name}.toml`.
pub fn example_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/{name}.toml"))
}

/// The example `examples/{name}.toml` with `sets` (`key=value`), run.
pub fn run_example(name: &str, sets: &[&str]) -> LevelResult {
    let file = example_file(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let loaded = load_scenario(&file, &sets).unwrap_or_else(|e| panic!("{e}"));
    run_level(&loaded.scenario, &mut |_| {}).expect("the run")
}

/// A full-level example with `sets`, run.
pub fn run_full(name: &str, sets: &[&str]) -> FullRunResult {
    let LevelResult::Full(r) = run_example(name, sets) else { panic!("{name}: a full-level run") };
    *r
}

/// A full-level example with the PID alone ([`PID_ALONE`]), then `sets`.
pub fn run_pid_alone(name: &str, sets: &[&str]) -> FullRunResult {
    let all: Vec<&str> = PID_ALONE.iter().copied().chain(sets.iter().copied()).collect();
    run_full(name, &all)
}

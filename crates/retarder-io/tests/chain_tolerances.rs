//! The whole chain's tolerances (sim::actuator::ValveState::CHAIN_ATOL_SCALE, docs/numerics.md
//! "Tolerances"): the chamber pressure is a hundred times looser in the chain than at the valve
//! level and the spool chooses no steps, and what the chain computes does not move.

use retarder_core::sim::{run_level, LevelResult};
use retarder_io::validate::load_scenario;
use std::path::PathBuf;

fn coach(sets: &[&str]) -> retarder_core::sim::full_level::FullRunResult {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/coach-full-pass.toml");
    let mut all: Vec<String> = vec!["simulation.duration_s=300".into()];
    all.extend(sets.iter().map(|s| s.to_string()));
    let sc = load_scenario(&file, &all).unwrap_or_else(|e| panic!("{e}")).scenario;
    let LevelResult::Full(r) = run_level(&sc, &mut |_| {}).expect("the run") else { panic!("a full-level run") };
    *r
}

/// The coach on the first 300 s of the pass at the default tolerances (rtol = atol = 1e-6)
/// against a reference a hundred times tighter (1e-8): on every row the speed within
/// 0.005 km/h, the coil current within 0.002 A (a fifth of its ripple, 0.010 A), the sump
/// pressure within 100 Pa (the valve's static band is ±7 kPa), the retarder's torque within
/// 2 N m. Measured on these 300 s: 8e-4 km/h, 1.2e-4 A, 26 Pa, 0.53 N m (9 306 steps against the
/// reference's 31 634). Over the whole pass, against a reference that also weighs the spool
/// (the former scales at 1e-8): 1.8e-3 km/h, 77 Pa, 1.5 N m, and on 99 % of the rows 1.2e-4 A;
/// the worst current, 3.6e-3 A at 605 s, is the controller leaving zero one sample (0.1 s)
/// earlier in the reference.
#[test]
fn the_chains_tolerances_leave_its_results_where_a_tighter_run_has_them() {
    let run = coach(&[]);
    let reference = coach(&["simulation.rtol=1e-8", "simulation.atol=1e-8"]);
    let (a, b) = (&run.series, &reference.series);
    assert_eq!(a.len(), b.len());
    for (column, tolerance) in [
        ("speed_km_h", 0.005),
        ("coil_current_a", 0.002),
        ("sump_pressure_gauge_pa", 100.0),
        ("retarder_torque_nm", 2.0),
    ] {
        let (x, y) = (a.column(column), b.column(column));
        let worst = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(worst < tolerance, "{column}: {worst} off the reference");
    }
    assert!(reference.summary.vehicle.solver.steps > 2 * run.summary.vehicle.solver.steps);
}

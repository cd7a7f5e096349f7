//! The whole chain's tolerances (sim::actuator::ValveState::CHAIN_ATOL_SCALE, docs/numerics.md
//! "Tolerances"): the chamber pressure is a hundred times looser in the chain than at the valve
//! level and the spool chooses no steps, and what the chain computes does not move.

mod common;

fn coach(sets: &[&str]) -> retarder_core::sim::full_level::FullRunResult {
    first_300_s("coach-full-pass", sets)
}

/// The example's first 300 s with the PID alone (common::PID_ALONE), then `sets`, on rows 0.5 s
/// apart (the figures below were measured on them; on the examples' 0.1 s rows one row falls
/// where the two runs turn the command a sample apart, and the driver's 0.065 A jump across
/// the overlap is then between them: a discrete decision at a threshold, not an error that
/// tightening the tolerances removes).
fn first_300_s(name: &str, sets: &[&str]) -> retarder_core::sim::full_level::FullRunResult {
    let all: Vec<&str> = ["simulation.duration_s=300", "simulation.output_interval_s=0.5"]
        .into_iter()
        .chain(sets.iter().copied())
        .collect();
    common::run_pid_alone(name, &all)
}

type Run = retarder_core::sim::full_level::FullRunResult;

/// Each `(column, every row, 99 % of the rows)`: `run`'s rows within those of `reference`.
fn assert_within(run: &Run, reference: &Run, bounds: &[(&str, f64, f64)]) {
    let (a, b) = (&run.series, &reference.series);
    assert_eq!(a.len(), b.len());
    for &(column, every_row, most_rows) in bounds {
        let (x, y) = (a.column(column), b.column(column));
        let mut off: Vec<f64> = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).collect();
        off.sort_by(f64::total_cmp);
        let (worst, p99) = (off[off.len() - 1], off[off.len() * 99 / 100]);
        assert!(worst < every_row, "{column}: {worst} off the reference");
        assert!(p99 < most_rows, "{column}: {p99} off the reference on 1 % of the rows");
    }
}

/// The coach on the first 300 s of the pass at the default tolerances (rtol = atol = 1e-6)
/// against a reference a hundred times tighter (1e-8). On every row the speed within
/// 0.003 km/h, the coil current within 3e-4 A (a thirtieth of its former ripple, 0.010 A), the
/// sump pressure within 60 Pa (the valve's static band is ±7 kPa), the retarder's torque within
/// 1.5 N m; on 99 % of the rows within 0.002 km/h, 1e-4 A, 25 Pa and 0.4 N m. Measured
/// (2026-12-22, a resumed sample going on with the step proposed last): every row 1.3e-3 km/h,
/// 7.5e-5 A, 23.5 Pa, 0.55 N m (at 267–300 s); 99 % of the rows 1.2e-3 km/h, 2.8e-5 A, 10 Pa,
/// 0.17 N m. Before, with each sample's first step from the restart's estimate (338873c), the
/// onset of braking at 27 s was the worst: 3.8e-3 km/h, 7.4e-4 A, 119 Pa, 2.4 N m. Without the
/// averaged dither's kinks as events (2026-12-25; the reference steps over them too): every row
/// 2.0e-3 km/h (from 280 s, where the two runs turn the command a sample apart), 4.0e-5 A,
/// 13.3 Pa, 0.34 N m; 99 % of the rows 1.9e-3 km/h, 2.5e-5 A, 5.0 Pa, 0.12 N m.
#[test]
fn the_chains_tolerances_leave_its_results_where_a_tighter_run_has_them() {
    let run = coach(&[]);
    let reference = coach(&["simulation.rtol=1e-8", "simulation.atol=1e-8"]);
    assert_within(
        &run,
        &reference,
        &[
            ("speed_km_h", 0.003, 0.002),
            ("coil_current_a", 3e-4, 1e-4),
            ("sump_pressure_gauge_pa", 60.0, 25.0),
            ("retarder_torque_nm", 1.5, 0.4),
        ],
    );
    assert!(reference.summary.vehicle.solver.steps > 2 * run.summary.vehicle.solver.steps);
}

/// Under Radau IIA the chain weighs the spool (ValveState::CHAIN_ATOL_SCALE_RADAU): left out,
/// its steps of a whole sample stepped over the ports' openings, and the 40 t truck's first
/// 300 s were 11.8 kPa (sump pressure) and 102 N m off a TR-BDF2 run at rtol = atol = 1e-8, the
/// current 0.077 A off on 1 % of the rows. Weighed: every row within 301 Pa (at the onset of the
/// −6 % grade, 121 s) and 1.45 N m, the speed within 4.3e-4 km/h, 99 % of the currents within
/// 9e-5 A (one row is 0.065 A off: the driver's jump across the overlap one sample apart).
/// Since the reference no longer locates the averaged dither's kinks (TR-BDF2 in the chain,
/// 2026-12-25): 296 Pa, 3.3 N m, 1.5e-3 km/h on every row, 1.45 N m and 7e-4 A on 99 %. The
/// torque's bound on 99 % of the rows is 2 N m: the references themselves differ by as much
/// (at rtol = atol = 1e-8 and 1e-9, with and without the kinks' events: up to 1.3 N m on 1 %
/// of the rows, 5.8 N m on one), where the driver takes its jump a sample apart; the failure
/// this test is for was 102 N m.
#[test]
fn radau_in_the_chain_weighs_the_spool() {
    let run = first_300_s("truck-40t-full", &["simulation.method=radau5"]);
    let reference = first_300_s("truck-40t-full", &["simulation.rtol=1e-8", "simulation.atol=1e-8"]);
    assert_within(
        &run,
        &reference,
        &[
            ("speed_km_h", 0.005, 0.002),
            ("coil_current_a", f64::INFINITY, 1e-3),
            ("sump_pressure_gauge_pa", 1000.0, 100.0),
            ("retarder_torque_nm", 5.0, 2.0),
        ],
    );
}

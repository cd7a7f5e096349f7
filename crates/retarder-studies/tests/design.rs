//! The design search finds an optimum known from a sweep: the spring rate that brings the
//! valve's final pressure to 1.8 bar, read off a fine one-parameter sweep.

use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_studies::fit::design::{design, Constraint, Goal, Problem};
use retarder_studies::fit::Knob;

fn valve_step() -> Scenario {
    let mut sc = Scenario { level: ModelLevel::Valve, ..Scenario::default() };
    sc.control.mode = ControlMode::Current { current: Signal::Step { time_s: 0.2, before: 0.0, after: 1.0 } };
    sc.simulation.duration_s = 3.0;
    sc.simulation.output_interval_s = 0.01;
    sc
}

#[test]
fn finds_the_minimum_a_sweep_shows() {
    let sc = valve_step();
    let key = "valve.spring_rate_n_m";
    let knob = Knob::new(&sc, key).unwrap().bounded(50.0, 500.0).unwrap();
    let knobs = [knob];
    let target = 180_000.0;
    let problem = Problem {
        base: &sc,
        also: vec![],
        knobs: &knobs,
        goal: Goal::Target("final_pressure_gauge_pa".into(), target),
        constraints: vec![],
    };
    // The sweep: 91 springs, 5 N/m apart.
    let grid: Vec<(f64, f64)> = (0..=90)
        .map(|k| {
            let v = 50.0 + 5.0 * k as f64;
            let mut s = sc.clone();
            knobs[0].set(&mut s, v);
            let e = problem.evaluate_scenario(&s, &[v]);
            (v, (e.objective.expect("final pressure") - target).abs())
        })
        .collect();
    let (v_grid, best_grid) = grid.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(v_grid > 60.0 && v_grid < 490.0, "an interior optimum ({v_grid})");
    let d = design(&problem, 60).unwrap();
    let v = d.best.values[key];
    let miss = (d.best.objective.unwrap() - target).abs();
    assert!((v - v_grid).abs() <= 5.0, "design {v} N/m, sweep {v_grid} N/m");
    assert!(miss <= best_grid, "design misses by {miss} Pa, the sweep's best by {best_grid} Pa");
    assert!(d.evaluations <= 60);
}

/// With a constraint the design keeps it: the fastest response within a pressure floor ranks
/// every feasible design above every infeasible one.
#[test]
fn keeps_its_constraint() {
    let sc = valve_step();
    let knobs = [Knob::new(&sc, "valve.spring_rate_n_m").unwrap().bounded(50.0, 500.0).unwrap()];
    let problem = Problem {
        base: &sc,
        also: vec![],
        knobs: &knobs,
        goal: Goal::Maximize("final_pressure_gauge_pa".into()),
        constraints: vec![Constraint::parse("final_pressure_gauge_pa<=185000").unwrap()],
    };
    let d = design(&problem, 60).unwrap();
    assert!(d.best.feasible);
    let p = d.best.objective.unwrap();
    assert!(p <= 185_000.0 && p > 184_000.0, "{p}");
}

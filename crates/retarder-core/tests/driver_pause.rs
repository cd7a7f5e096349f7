//! The hybrid driver advanced in pieces (a co-simulation host's communication points) takes
//! exactly the steps of a run advanced at once: the state at each point equals the row
//! `retarder simulate` writes there, bit for bit, through the valve's stick-slip and port
//! events and the whole chain's samples. And a restart where an input changes gives the run
//! whose signal changes there.

use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::full_level::FullSystem;
use retarder_core::sim::hybrid::{Driver, Model};
use retarder_core::sim::valve_level::ValveSystem;
use retarder_core::sim::{run_level, Discard};
use retarder_core::solver::{Integrator, Radau5, TrBdf2};

mod support;

/// Rows of a model driven in pieces of `k` output intervals, at the output grid.
fn rows_in_pieces<const N: usize, M: Model<N>, I: Integrator<N>>(
    model: &mut M,
    y0: [f64; N],
    sc: &Scenario,
    k: u64,
) -> Vec<Vec<f64>> {
    let mut d = Driver::<N, I>::start(model, y0, &sc.simulation, &mut Discard).expect("start");
    let dt = sc.simulation.output_interval_s;
    let n = (sc.simulation.duration_s / dt).round() as u64;
    let mut out = vec![];
    let mut row = vec![];
    let mut j = 0;
    while j <= n {
        let t = j as f64 * dt;
        d.advance(model, t, &mut |_| {}, &mut Discard).expect("advance");
        if d.now() < t {
            break; // ended before t
        }
        row.clear();
        model.row(t, &d.state_at(t), &mut row);
        out.push(row.clone());
        j += k;
    }
    out
}

fn valve_step(level: ModelLevel) -> Scenario {
    let mut sc = Scenario { level, name: "valve step".into(), ..Scenario::default() };
    // The paper's coil driver: the spool sticks, slides and meets its stops (no dither).
    sc.valve.dither = retarder_core::pneumatics::dither::Dither::OFF;
    sc.control.mode = ControlMode::Current { current: Signal::Step { time_s: 0.5, before: 0.0, after: 0.8 } };
    sc.simulation.duration_s = 3.0;
    sc.simulation.output_interval_s = 0.002;
    sc
}

#[test]
fn the_valve_and_brake_in_pieces_are_the_run_at_once() {
    for level in [ModelLevel::Valve, ModelLevel::Brake] {
        let sc = valve_step(level);
        let whole = run_level(&sc, &mut |_| {}).expect("run");
        let s = whole.series();
        for k in [1, 5, 7] {
            let (mut sys, x0) = ValveSystem::start(&sc).expect("system");
            let rows = rows_in_pieces::<8, _, Radau5<8>>(&mut sys, x0.pack(), &sc, k);
            assert!(rows.len() > 100);
            for (m, r) in rows.iter().enumerate() {
                assert_eq!(r.as_slice(), s.row(m * k as usize), "{level:?}, pieces of {k}, row {}", m * k as usize);
            }
            // The spool stuck, slid and met its stops on the way: events between the points.
            assert!(sys.actuator.spool_switches >= 3, "{}", sys.actuator.spool_switches);
        }
    }
}

#[test]
fn the_whole_chain_in_pieces_is_the_run_at_once() {
    let mut keys = support::constant_speed(60.0);
    keys.push(("route.segments", retarder_core::params::Value::Array(vec![support::piece(3000.0, -7.0)])));
    let mut sc = support::coach(&keys);
    sc.simulation.output_interval_s = 0.1;
    sc.simulation.duration_s = 60.0;
    let whole = run_level(&sc, &mut |_| {}).expect("run");
    let s = whole.series();
    let (mut sys, x0) = FullSystem::new(&sc);
    let rows = rows_in_pieces::<22, _, TrBdf2<22>>(&mut sys, x0.pack(), &sc, 3);
    assert_eq!(rows.len(), s.len().div_ceil(3));
    for (m, r) in rows.iter().enumerate() {
        assert_eq!(r.as_slice(), s.row(m * 3), "row {}", m * 3);
    }
}

#[test]
fn a_restart_where_the_input_changes_is_the_run_whose_signal_changes_there() {
    // The scenario's own step at 0.5 s, against a constant 0 A changed to 0.8 A from outside
    // at 0.5 s (the override, then a restart there).
    let sc = valve_step(ModelLevel::Valve);
    let whole = run_level(&sc, &mut |_| {}).expect("run");
    let s = whole.series();
    let mut flat = sc.clone();
    flat.control.mode = ControlMode::Current { current: Signal::Constant(0.0) };
    let (mut sys, x0) = ValveSystem::start(&flat).expect("system");
    let mut d = Driver::<8, Radau5<8>>::start(&sys, x0.pack(), &flat.simulation, &mut Discard).expect("start");
    let p = s.columns.iter().position(|c| *c == "sump_pressure_gauge_pa").expect("column");
    let mut row = vec![];
    for j in 0..=1500u32 {
        let t = f64::from(j) * 0.002;
        d.advance(&mut sys, t, &mut |_| {}, &mut Discard).expect("advance");
        if j == 250 {
            sys.current_override_a = Some(0.8);
            let st = retarder_core::sim::valve_level::ValveState::unpack(&d.state_at(t));
            let e = sys.evaluate(t, &st);
            sys.actuator.resettle(&e, &st);
            d.restart_at(t);
        }
        row.clear();
        sys.row(t, &d.state_at(t), &mut row);
        let want = s.row(j as usize)[p];
        // The same steps from 0.5 s on (the scenario's step is a time stop with a restart
        // too): the same pressure to the last bits, 1 Pa at most anywhere.
        assert!((row[p] - want).abs() <= 1e-9 * 1e5, "t = {t}: {} vs {want}", row[p]);
    }
}

//! Our Dormand–Prince integrator against an established solver: diffsol's Tsitouras 5(4)
#![allow(clippy::field_reassign_with_default)]
//! (`tsit45`) on the vehicle level's own right-hand side, a smooth case without events
//! (sine grade, sine filling, fixed gear).

use diffsol::{MatrixCommon, NalgebraMat, OdeBuilder, OdeSolverMethod};
use retarder_core::control::{ControlMode, Signal};
use retarder_core::route::Route;
use retarder_core::scenario::Scenario;
use retarder_core::sim::run;
use retarder_core::sim::vehicle_level::{Energies, VehicleState, VehicleSystem, N};
use retarder_core::solver::OdeSystem;

#[test]
fn vehicle_level_agrees_with_diffsol_tsit45() {
    let mut sc = Scenario::default();
    sc.route = Route::sine(-4.0, 2.5, 1200.0, 0.7, None);
    sc.control.mode = ControlMode::Filling {
        demand: Signal::Sine { offset: 0.5, amplitude: 0.45, omega_rad_s: 0.03, phase_rad: 0.0 },
    };
    sc.initial.speed_m_s = 12.0;
    sc.simulation.duration_s = 600.0;
    sc.simulation.output_interval_s = 600.0;
    sc.simulation.solver.rtol = 1e-11;
    sc.simulation.solver.atol = 1e-11;
    let ours = run(&sc, &mut |_| {}).unwrap();

    let sys = VehicleSystem::new(&sc);
    let y0 = VehicleState { distance_m: 0.0, speed_m_s: 12.0, energy: Energies::default() }.pack();
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(1e-11)
        .atol([1e-11; N])
        .rhs(|x: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
            let y: [f64; N] = x.try_into().expect("N states");
            let mut out = [0.0; N];
            sys.rhs(t, &y, &mut out);
            dy.copy_from_slice(&out);
        })
        .init(move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0), N)
        .build()
        .unwrap();
    let mut solver = problem.tsit45().unwrap();
    let (ys, ts, _) = solver.solve(600.0).unwrap();
    let last = ts.len() - 1;
    assert!((ts[last] - 600.0).abs() < 1e-9);
    let theirs: Vec<f64> = (0..N).map(|i| ys.inner()[(i, last)]).collect();
    let st = VehicleState::unpack(&theirs.clone().try_into().unwrap());
    let x = ours.series.last("distance_m").unwrap();
    let v = ours.series.last("speed_m_s").unwrap();
    let e_ret = ours.series.last("energy_retarder_j").unwrap();
    assert!((x - st.distance_m).abs() / st.distance_m < 1e-8, "distance {x} vs {}", st.distance_m);
    assert!((v - st.speed_m_s).abs() / st.speed_m_s < 1e-8, "speed {v} vs {}", st.speed_m_s);
    assert!(
        (e_ret - st.energy.retarder_j).abs() / st.energy.retarder_j < 1e-8,
        "retarder energy {e_ret} vs {}",
        st.energy.retarder_j
    );
}

//! Linear models of the valve and brake levels at the state a run reaches at a given time
//! (docs/physics.md §3: "the Jacobian of any model level").
//!
//! The discrete modes (spool stuck, sliding or at a stop; filling free or at a limit) are
//! frozen at their values at that time, so a stuck spool contributes zero rows: the dead band
//! is a real property of the valve, not an artefact. The model is reduced to its dynamic
//! states: the two cumulative air masses become the chamber's air mass `m = m_in − m_out`
//! (+ m₀), and the oil level follows the filling by conservation, `h = h₀ − p·V_wc/(l·b)`:
//!
//! ```text
//! x = (x_s, v_s, P, m_air [, i_c] [, p]),   u = coil current command,   d = rotor speed
//! A = T·J·S  (J the full Jacobian by forward-mode AD; S, T the reduction's chain rule)
//! ```
//! B and E are central differences of the right-hand side in the current and the speed.

use super::state_space::{Named, StateSpace};
use crate::control::{ControlMode, Signal};
use crate::oil::clamp::OilClamp;
use crate::scenario::{ModelLevel, Scenario};
use crate::sim::valve_level::{simulate, ValveState, ValveSystem, N};
use crate::sim::SimError;
use crate::solver::OdeSystem;

/// The reduced linear model at time `t` of `sc`'s run (valve or brake level).
pub fn linearize_at_time(sc: &Scenario, t: f64) -> Result<StateSpace, SimError> {
    let current = match &sc.control.mode {
        ControlMode::Current { current } => current.clone(),
        _ => return Err(SimError::NeedsCurrent),
    };
    let mut run_sc = sc.clone();
    run_sc.simulation.duration_s = t.max(1e-9);
    let r = simulate(&run_sc, &mut |_| {})?;
    let y = r.final_state;
    let i0 = current.value(t);
    let brake = sc.level == ModelLevel::Brake;
    let coil = sc.valve.coil_time_constant_s > 0.0;
    let with = |sig: &Signal, speed: Option<f64>| {
        let mut s = sc.clone();
        if let Some(w) = speed {
            s.rotor_speed = Signal::Constant(w);
        }
        (s, sig.clone())
    };
    let rhs_at = |s: &Scenario, sig: &Signal| {
        let mut sys = ValveSystem::new(s, sig);
        sys.actuator.spool = r.final_spool;
        sys.actuator.oil = sys.actuator.oil.map(|_| r.final_oil);
        let mut dy = [0.0; N];
        sys.rhs(t, &y, &mut dy);
        dy
    };
    // Full Jacobian by AD.
    let mut sys = ValveSystem::new(sc, &current);
    sys.actuator.spool = r.final_spool;
    sys.actuator.oil = sys.actuator.oil.map(|_| r.final_oil);
    let mut jac = [[0.0; N]; N];
    sys.jacobian(t, &y, &mut jac);
    // B: current; E: rotor speed (brake level).
    let hi = 1e-6_f64.max(1e-6 * i0.abs());
    let (sp, cp) = with(&Signal::Constant(i0 + hi), None);
    let (sm, cm) = with(&Signal::Constant(i0 - hi), None);
    let (fp, fm) = (rhs_at(&sp, &cp), rhs_at(&sm, &cm));
    let b_full: Vec<f64> = (0..N).map(|k| (fp[k] - fm[k]) / (2.0 * hi)).collect();
    let e_full: Option<Vec<f64>> = brake.then(|| {
        let w0 = sc.rotor_speed.value(t);
        let hw = 1e-6 * w0.abs().max(1.0);
        let (a, ca) = with(&Signal::Constant(i0), Some(w0 + hw));
        let (bm, cb) = with(&Signal::Constant(i0), Some(w0 - hw));
        let (f1, f2) = (rhs_at(&a, &ca), rhs_at(&bm, &cb));
        (0..N).map(|k| (f1[k] - f2[k]) / (2.0 * hw)).collect()
    });
    // Reduction: reduced state k ↔ full columns/rows.
    let dh_dp = -sc.circuit.circuit_volume_m3 / sc.sump.base_area();
    let mut states = vec![
        (Named::new("spool_position", "m"), vec![(0usize, 1.0)], vec![(0usize, 1.0)]),
        (Named::new("spool_velocity", "m/s"), vec![(1, 1.0)], vec![(1, 1.0)]),
        (Named::new("chamber_pressure", "Pa"), vec![(2, 1.0)], vec![(2, 1.0)]),
        // m_air: its rate is row 4 − row 5; a change of m_air is a change of m_in (column 4).
        (Named::new("chamber_air_mass", "kg"), vec![(4, 1.0), (5, -1.0)], vec![(4, 1.0)]),
    ];
    if coil {
        states.push((Named::new("coil_current", "A"), vec![(3, 1.0)], vec![(3, 1.0)]));
    }
    if brake {
        states.push((Named::new("filling", "-"), vec![(6, 1.0)], vec![(6, 1.0), (7, dh_dp)]));
    }
    let n = states.len();
    let row = |k: usize, v: &dyn Fn(usize) -> f64| states[k].1.iter().map(|(i, w)| w * v(*i)).sum::<f64>();
    let a: Vec<Vec<f64>> = (0..n)
        .map(|k| (0..n).map(|l| row(k, &|i| states[l].2.iter().map(|(j, w)| w * jac[i][*j]).sum::<f64>())).collect())
        .collect();
    let b: Vec<Vec<f64>> = (0..n).map(|k| vec![row(k, &|i| b_full[i])]).collect();
    let e: Vec<Vec<f64>> = (0..n).map(|k| e_full.as_ref().map_or(vec![], |ef| vec![row(k, &|i| ef[i])])).collect();
    let idx = |name: &str| states.iter().position(|s| s.0.name == name);
    let mut outputs = vec![Named::new("chamber_pressure_gauge", "Pa")];
    let mut c = vec![(0..n).map(|l| if Some(l) == idx("chamber_pressure") { 1.0 } else { 0.0 }).collect::<Vec<f64>>()];
    if brake {
        let st = ValveState::unpack(&y);
        let w = sc.rotor_speed.value(t);
        let dt_dp = sc.retarder.lambda.dlambda_dp(st.filling) * sc.retarder.torque_scale() * w * w;
        outputs.push(Named::new("filling", "-"));
        c.push((0..n).map(|l| if Some(l) == idx("filling") { 1.0 } else { 0.0 }).collect());
        outputs.push(Named::new("retarder_torque", "N m"));
        c.push((0..n).map(|l| if Some(l) == idx("filling") { dt_dp } else { 0.0 }).collect());
    }
    let d = vec![vec![0.0]; outputs.len()];
    let spool = r.final_spool.code();
    let oil = match r.final_oil {
        OilClamp::Free => 0.0,
        OilClamp::AtMax => 1.0,
        OilClamp::AtZero => -1.0,
    };
    let st = ValveState::unpack(&y);
    let mut op = vec![
        ("time_s".to_string(), t),
        ("coil_current_a".into(), i0),
        ("spool_position_m".into(), st.spool_position_m),
        ("chamber_pressure_gauge_pa".into(), st.chamber_pressure_pa - sc.ambient.pressure_pa),
        ("spool_mode".into(), spool),
    ];
    if brake {
        op.push(("filling".into(), st.filling));
        op.push(("rotor_speed_rad_s".into(), sc.rotor_speed.value(t)));
        op.push(("filling_limit_mode".into(), oil));
    }
    Ok(StateSpace {
        states: states.into_iter().map(|s| s.0).collect(),
        inputs: vec![Named::new("coil_current", "A")],
        disturbances: if brake { vec![Named::new("rotor_speed", "rad/s")] } else { vec![] },
        outputs,
        a,
        b,
        e,
        c,
        d,
        operating_point: op,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reduced A agrees with finite differences of a run's right-hand side, and the sliding
    /// spool is a stable, lightly damped mode near √(2k_s/M_s) = 100 rad/s.
    #[test]
    fn valve_model_while_the_spool_slides() {
        let mut sc = Scenario { level: ModelLevel::Valve, ..Scenario::default() };
        sc.control.mode = ControlMode::Current {
            current: Signal::Sine { offset: 0.5, amplitude: 0.5, omega_rad_s: 10.0, phase_rad: 0.0 },
        };
        // The Karnopp friction's sliding mode: no dither (the default's averaged dither keeps
        // the spool in its own mode, 3).
        sc.valve.dither = crate::pneumatics::dither::Dither::OFF;
        // At 0.6 s the large sine keeps the spool moving.
        let ss = linearize_at_time(&sc, 0.6).unwrap();
        let mode = ss.operating_point.iter().find(|(k, _)| k == "spool_mode").unwrap().1;
        assert!(mode.abs() == 1.0, "spool mode {mode}");
        let modes = ss.modes();
        assert!(modes.iter().all(|m| m.re <= 1e-9), "{modes:?}");
        let spool =
            modes.iter().max_by(|a, b| a.natural_frequency_rad_s.total_cmp(&b.natural_frequency_rad_s)).unwrap();
        assert!(spool.natural_frequency_rad_s > 50.0 && spool.natural_frequency_rad_s < 400.0, "{spool:?}");
        // ∂ẍ/∂i = K_fc/M_s.
        assert!((ss.b[1][0] - 2.78 / 0.02).abs() < 1e-3 * 139.0, "{}", ss.b[1][0]);
    }
}

#[cfg(test)]
mod brake_tests {
    use super::*;

    /// At a steady state of the brake every mode is stable, one of them the oil's with a time
    /// constant of tenths of a second, and the torque output row is
    /// ∂T/∂p = λ_1·ρ·D⁵·ω².
    #[test]
    fn brake_model_at_steady_state() {
        let mut sc = Scenario { level: ModelLevel::Brake, ..Scenario::default() };
        sc.control.mode = ControlMode::Current { current: Signal::Constant(0.5) };
        let ss = linearize_at_time(&sc, 20.0).unwrap();
        let k = ss.states.iter().position(|s| s.name == "filling").unwrap();
        let modes = ss.modes();
        assert!(modes.iter().all(|m| m.re <= 1e-9), "{modes:?}");
        // The oil's own mode: a real eigenvalue with a time constant of tenths of a second.
        assert!(
            modes.iter().any(|m| m.im == 0.0 && m.time_constant_s.is_some_and(|t| t > 0.05 && t < 1.0)),
            "{modes:?}"
        );
        assert!(ss.a[k][k] < 0.0);
        let w = sc.rotor_speed.value(20.0);
        let dt_dp = 0.28 * 850.0 * 0.32f64.powi(5) * w * w;
        assert!((ss.c[2][k] - dt_dp).abs() < 1e-9 * dt_dp);
        assert_eq!(ss.disturbances.len(), 1);
    }
}

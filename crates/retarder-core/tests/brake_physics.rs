//! Physics checks of the brake level (docs/physics.md §5): oil conservation, the static balance, the
//! limits of the filling, the torque property at constant sump pressure, sump sizes.
#![allow(clippy::field_reassign_with_default)]

use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::valve_level::{simulate, ValveRunResult};

fn brake(current: Signal, omega: f64, duration: f64) -> Scenario {
    let mut sc = Scenario::default();
    sc.level = ModelLevel::Brake;
    sc.control.mode = ControlMode::Current { current };
    sc.rotor_speed = Signal::Constant(omega);
    sc.simulation.duration_s = duration;
    sc.simulation.output_interval_s = 0.005;
    sc
}

fn run(sc: &Scenario) -> ValveRunResult {
    simulate(sc, &mut |_| {}).expect("brake run")
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

/// ∫ y dt by the trapezoidal rule over the output rows.
fn integral(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; t.len()];
    for i in 1..t.len() {
        out[i] = out[i - 1] + 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
    }
    out
}

/// Oil volume: the net flow into the circuit, integrated here from the flow columns
/// (independently of the solver), equals the circuit's oil change V_wc·Δp from the filling
/// column, and the sump's loss −l·b·Δh from the level column. The solver integrates p and h
/// as separate states from the flows; the flows are recomputed at the output times.
///
/// Sensitivity (checked below): a 1 % error in either flow — a wrong discharge coefficient in
/// the rate but not in the column, or oil lost in a clamp — shows up as a balance error of
/// ~1 % of the oil moved in one direction, 30× the tolerance.
#[test]
fn oil_volume_balances_against_the_integrated_flows() {
    let mut sc = brake(Signal::Sine { offset: 0.5, amplitude: 0.5, omega_rad_s: 2.0, phase_rad: 0.0 }, 67.8, 10.0);
    sc.simulation.output_interval_s = 1e-3;
    sc.simulation.solver.rtol = 1e-9;
    sc.simulation.solver.atol = 1e-12;
    let r = run(&sc);
    let s = &r.series;
    let t = s.column("time_s");
    let (q_in, q_out) = (s.column("oil_flow_in_m3_s"), s.column("oil_flow_out_m3_s"));
    let net: Vec<f64> = q_in.iter().zip(&q_out).map(|(a, b)| a - b).collect();
    let moved = integral(&t, &net);
    let p = s.column("filling");
    let h = s.column("oil_level_m");
    let (v_wc, area) = (sc.circuit.circuit_volume_m3, sc.sump.base_area());
    // Scale: the oil that went in (one direction): max of the circuit's oil change.
    let scale = p.iter().map(|x| (x - p[0]).abs() * v_wc).fold(0.0, f64::max);
    assert!(scale > 0.3 * v_wc, "the run must move oil: {scale}");
    let tol = 3e-4 * scale;
    let worst_circuit = (0..t.len()).map(|i| (moved[i] - v_wc * (p[i] - p[0])).abs()).fold(0.0, f64::max);
    let worst_sump = (0..t.len()).map(|i| (moved[i] + area * (h[i] - h[0])).abs()).fold(0.0, f64::max);
    assert!(worst_circuit < tol, "circuit: {worst_circuit:e} m³ vs tolerance {tol:e}");
    assert!(worst_sump < tol, "sump: {worst_sump:e} m³ vs tolerance {tol:e}");
    // A seeded 1 % error in the inflow would be caught.
    let seeded: Vec<f64> = q_in.iter().zip(&q_out).map(|(a, b)| 1.01 * a - b).collect();
    let moved_seeded = integral(&t, &seeded);
    let worst_seeded = (0..t.len()).map(|i| (moved_seeded[i] - v_wc * (p[i] - p[0])).abs()).fold(0.0, f64::max);
    assert!(worst_seeded > 10.0 * tol, "seeded error {worst_seeded:e} not caught by {tol:e}");
}

/// Air mass with every α = 1 (isothermal chamber): the air that flowed in minus out, integrated
/// here from the mass-flow columns, equals the change of P·V/(R·T_s) from the pressure column
/// and the chamber volume, which follows the oil level at the brake level. The summary's
/// balance (from the solver's cumulative states) agrees. Computing it with the fixed volume
/// instead (the error the summary once had) fails by far.
#[test]
fn air_mass_balances_with_the_volume_that_follows_the_oil() {
    let mut sc = brake(Signal::Sine { offset: 0.5, amplitude: 0.5, omega_rad_s: 2.0, phase_rad: 0.0 }, 67.8, 6.0);
    sc.chamber.alpha_in = 1.0;
    sc.chamber.alpha_out = 1.0;
    sc.chamber.alpha_volume = 1.0;
    sc.simulation.output_interval_s = 2e-4;
    sc.simulation.solver.rtol = 1e-9;
    sc.simulation.solver.atol = 1e-12;
    let r = run(&sc);
    assert!(r.summary.air_mass_balance_relative < 1e-6, "summary balance {}", r.summary.air_mass_balance_relative);
    assert!((r.summary.final_chamber_temperature_k - sc.air.temperature_k).abs() < 1e-4);
    let s = &r.series;
    let t = s.column("time_s");
    let net: Vec<f64> =
        s.column("air_mass_flow_in_kg_s").iter().zip(s.column("air_mass_flow_out_kg_s")).map(|(a, b)| a - b).collect();
    let moved = integral(&t, &net);
    let rt = sc.air.gas_constant_j_kg_k * sc.air.temperature_k;
    let p_abs: Vec<f64> = s.column("sump_pressure_gauge_pa").iter().map(|g| g + sc.ambient.pressure_pa).collect();
    let v = s.column("chamber_volume_m3");
    let mass = |i: usize| p_abs[i] * v[i] / rt;
    let inflow_total = integral(&t, &s.column("air_mass_flow_in_kg_s")).last().copied().unwrap();
    let tol = 1e-4 * inflow_total;
    let worst = (0..t.len()).map(|i| (moved[i] - (mass(i) - mass(0))).abs()).fold(0.0, f64::max);
    assert!(worst < tol, "air balance {worst:e} kg vs tolerance {tol:e}");
    // The seeded error: the fixed chamber volume of the valve level.
    let fixed = |i: usize| p_abs[i] * sc.chamber_volume_m3 / rt;
    let worst_fixed = (0..t.len()).map(|i| (moved[i] - (fixed(i) - fixed(0))).abs()).fold(0.0, f64::max);
    assert!(worst_fixed > 100.0 * tol, "the fixed-volume error {worst_fixed:e} would not be caught");
}

/// The balance Q_in = Q_out solved directly equals the end of a long run (at the run's own
/// final sump pressure).
#[test]
fn static_balance_equals_the_end_of_a_long_run() {
    for &(i, w) in &[(0.5, 67.8), (0.3, 50.0), (0.8, 90.0)] {
        let sc = brake(Signal::Constant(i), w, 20.0);
        let r = run(&sc);
        let p_y = r.summary.final_pressure_gauge_pa;
        let p_static = sc.circuit.static_filling(&sc.sump, 850.0, 0.32, p_y, w);
        let p_dyn = r.series.last("filling").unwrap();
        assert!((p_dyn - p_static).abs() < 1e-4, "i={i} ω={w}: {p_dyn} vs {p_static}");
        assert!(p_dyn > 0.05 && p_dyn < 1.0);
    }
}

#[test]
fn filling_stays_within_its_limits() {
    // At a low rotor speed 2 bar fills the circuit completely: the clamp holds p = 1.
    let r = run(&brake(Signal::Step { time_s: 0.2, before: 0.0, after: 1.0 }, 30.0, 8.0));
    let p = r.series.column("filling");
    assert!(p.iter().all(|&x| (0.0..=1.0 + 1e-12).contains(&x)));
    assert!((r.series.last("filling").unwrap() - 1.0).abs() < 1e-12);
    // Clamping moves no oil: the sump and circuit still hold V_oil between them.
    assert!(max_abs(&r.series.column("oil_conservation_error_m3")) < 1e-9);
}

#[test]
fn an_empty_sump_lets_no_more_oil_in() {
    // A circuit larger than the oil: the largest filling is V_oil/V_wc = 2.5/3.0.
    let mut sc = brake(Signal::Step { time_s: 0.2, before: 0.0, after: 1.0 }, 30.0, 8.0);
    sc.circuit.circuit_volume_m3 = 3.0e-3;
    let r = run(&sc);
    let p_max = 2.5 / 3.0;
    let p = r.series.column("filling");
    let h = r.series.column("oil_level_m");
    assert!(p.iter().all(|&x| x <= p_max + 1e-12));
    assert!(h.iter().all(|&x| x >= -1e-12));
    assert!((r.series.last("filling").unwrap() - p_max).abs() < 1e-9);
    // The empty sump passes on only what returns: no net inflow.
    let (q_in, q_out) = (r.series.last("oil_flow_in_m3_s").unwrap(), r.series.last("oil_flow_out_m3_s").unwrap());
    assert!((q_in - q_out).abs() < 1e-15, "net inflow from an empty sump: {q_in} − {q_out}");
}

/// With the sump vented the rotor pumps the circuit empty. At zero current the default
/// valve's dead band traps up to (2k_s·(p_w − R_h) + F_c)/A_fb ≈ 8.6 kPa, which holds a
/// residual filling of about 2 %; a critically lapped, frictionless spool (p_w = R_h, F_c = 0)
/// has no dead band, so any gauge pressure opens the exhaust and p_y → 0.
#[test]
fn without_air_pressure_the_circuit_drains() {
    let mut sc = brake(Signal::Constant(0.0), 67.8, 10.0);
    sc.valve.ports.land_half_width_m = sc.valve.ports.hole_radius_m;
    sc.valve.coulomb_friction_n = 0.0;
    sc.initial.filling = 0.8;
    let r = run(&sc);
    assert_eq!(r.series.last("filling").unwrap(), 0.0);
    let h = r.series.last("oil_level_m").unwrap();
    assert!((h - sc.sump.full_level()).abs() < 1e-9);
}

/// At constant sump pressure the torque depends on speed only through λ_0 (docs/physics.md §5): the
/// filling falls like 1/ω², so λ_1·p·ρ·ω²·D⁵ is nearly constant. (Not exactly: the oil level
/// term a·ρ·g·V_wc/(l·b) of the balance adds ~0.3 %.)
#[test]
fn torque_at_constant_pressure_varies_only_through_lambda0() {
    let sc = Scenario::default();
    let r = &sc.retarder;
    let p_y = 1.0e5;
    let rest: Vec<f64> = [70.0, 90.0, 120.0]
        .iter()
        .map(|&w| {
            let p = sc.circuit.static_filling(&sc.sump, 850.0, 0.32, p_y, w);
            assert!(p < 1.0, "not full at {w}");
            r.torque(p, w) - 0.025 * r.torque_scale() * w * w
        })
        .collect();
    for x in &rest {
        assert!((x / rest[0] - 1.0).abs() < 0.01, "{rest:?}");
    }
    // Whereas the whole torque grows by far more than 1 %.
    let total = |w: f64| r.torque(sc.circuit.static_filling(&sc.sump, 850.0, 0.32, p_y, w), w);
    assert!(total(120.0) / total(70.0) > 1.2);
}

/// The paper: the larger sump responds more slowly, the smaller one faster. Time for the oil
/// level to make 63 % of its change after a current step.
#[test]
fn sump_size_orders_the_level_time_constants() {
    let t63 = |design: fn(&mut Scenario)| {
        let mut sc = brake(Signal::Step { time_s: 0.1, before: 0.0, after: 0.5 }, 67.8, 20.0);
        design(&mut sc);
        let r = run(&sc);
        let t = r.series.column("time_s");
        let h = r.series.column("oil_level_m");
        let (h0, h1) = (h[0], *h.last().unwrap());
        let target = h0 + 0.63 * (h1 - h0);
        let i = h.iter().position(|&x| x <= target).expect("level falls");
        t[i] - 0.1
    };
    let default = t63(|_| {});
    let larger = t63(|sc| {
        sc.sump.width_m = 0.2;
        sc.sump.length_m = 0.6;
        sc.sump.rotor_inlet_height_m = 0.45;
    });
    let smaller = t63(|sc| {
        sc.sump.width_m = 0.05;
        sc.sump.length_m = 0.15;
        sc.sump.rotor_inlet_height_m = 0.21;
        sc.sump.oil_volume_m3 = 0.75e-3;
        sc.sump.top_height_m = 0.2;
    });
    assert!(larger > default && default > smaller, "larger {larger}, default {default}, smaller {smaller}");
}

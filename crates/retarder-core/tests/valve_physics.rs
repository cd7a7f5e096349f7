//! Physics checks of the valve level (docs/physics.md §4): closed forms for choked charging and
//! adiabatic blowdown, air-mass conservation, stiction, and the regulated pressure.
#![allow(clippy::field_reassign_with_default)]

use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::valve_level::{simulate, ValveRunResult};

fn valve(current: Signal, duration: f64) -> Scenario {
    let mut sc = Scenario::default();
    sc.level = ModelLevel::Valve;
    sc.control.mode = ControlMode::Current { current };
    sc.simulation.duration_s = duration;
    sc.simulation.output_interval_s = 0.001;
    sc
}

fn run(sc: &Scenario) -> ValveRunResult {
    simulate(sc, &mut |_| {}).expect("valve run")
}

/// Spool driven hard against the supply-side stop (A_fb = 0, 2 A): the port is fully open and
/// fixed, the flow choked while P/P_s < P_cr, so
/// `dP/dt = (R·T_s/V)·α_in·C_f·A·C_1·P_s/√T_s`, a constant.
#[test]
fn choked_charging_rises_linearly() {
    let mut sc = valve(Signal::Constant(2.0), 0.2);
    sc.valve.feedback_area_m2 = 0.0;
    // The closed form has no heat exchange with the walls.
    sc.chamber.wall_conductance_w_k = 0.0;
    let r = run(&sc);
    let t = r.series.column("time_s");
    let p = r.series.column("sump_pressure_gauge_pa");
    let x = r.series.column("spool_position_m");
    let a = sc.valve.ports.full_area();
    let (rr, ts) = (sc.air.gas_constant_j_kg_k, sc.air.temperature_k);
    let ps = sc.ambient.pressure_pa + sc.valve.supply_pressure_gauge_pa;
    let rate = rr * ts / sc.chamber_volume_m3 * 1.4 * 0.8 * a * sc.air.c1() * ps / ts.sqrt();
    // Pick two rows with the spool at its stop and the chamber still choked.
    let pcr_gauge = sc.air.p_cr() * ps - sc.ambient.pressure_pa;
    let at_stop: Vec<usize> =
        (0..t.len()).filter(|&i| (x[i] - sc.valve.max_stroke_m).abs() < 1e-15 && p[i] < 0.95 * pcr_gauge).collect();
    assert!(at_stop.len() > 20, "spool must reach its stop while choked");
    let (i, j) = (at_stop[0], at_stop[at_stop.len() - 1]);
    let slope = (p[j] - p[i]) / (t[j] - t[i]);
    assert!((slope - rate).abs() / rate < 1e-6, "slope {slope} vs {rate}");
}

/// Adiabatic blowdown (α_out = k) of the chamber through the fully open exhaust port, choked:
/// `dP/dt = −k·R·T_c·ṁ/V` with `ṁ = C_f·A·C_1·P/√T_c` and the isentrope
/// `T_c = T_0·(P/P_0)^((k−1)/k)`, so with u = P/P_0, β = (k−1)/(2k) and
/// `τ₀ = V/(k·R·C_f·A·C_1·√T_0)`: `u' = −u^(1+β)/τ₀`, whence
/// `u = (1 + β·t/τ₀)^(−1/β) = [1 + (k−1)/2 · t/τ]^(−2k/(k−1))` with `τ = k·τ₀`.
#[test]
fn adiabatic_blowdown_matches_closed_form() {
    // At zero current the pressure feedback A_fb·(P − p_atm) (9.7 N at 7 bar) pushes the spool
    // against the exhaust-side stop and holds it there while the springs (2k_s·x_max = 0.9 N)
    // are weaker, i.e. above 0.65 bar gauge, through the whole choked blowdown (which ends at
    // p_atm/P_cr − p_atm = 0.91 bar gauge).
    let mut sc = valve(Signal::Constant(0.0), 0.3);
    sc.chamber.alpha_out = 1.4;
    // The isentrope holds without heat exchange with the walls.
    sc.chamber.wall_conductance_w_k = 0.0;
    sc.initial.chamber_pressure_gauge_pa = 7e5;
    sc.simulation.solver.rtol = 1e-8;
    sc.simulation.solver.atol = 1e-10;
    let r = run(&sc);
    let t = r.series.column("time_s");
    let p = r.series.column("sump_pressure_gauge_pa");
    let x = r.series.column("spool_position_m");
    let patm = sc.ambient.pressure_pa;
    let k = 1.4;
    let a = sc.valve.ports.full_area();
    // Start the clock when the spool reaches the exhaust-side stop.
    let i0 = (0..t.len()).find(|&i| (x[i] + sc.valve.max_stroke_m).abs() < 1e-15).expect("reaches the stop");
    let (t0, p0) = (t[i0], p[i0] + patm);
    let temp0 = r.series.column("chamber_temperature_k")[i0];
    let tau0 = sc.chamber_volume_m3 / (k * sc.air.gas_constant_j_kg_k * 0.8 * a * sc.air.c1() * temp0.sqrt());
    let beta = (k - 1.0) / (2.0 * k);
    let mut checked = 0;
    for i in i0..t.len() {
        let pa = p[i] + patm;
        if patm / pa > sc.air.p_cr() * 0.98 {
            break; // leaving the choked regime
        }
        assert!((x[i] + sc.valve.max_stroke_m).abs() < 1e-15, "the spool left the stop at t = {}", t[i]);
        let exact = p0 * (1.0 + beta * (t[i] - t0) / tau0).powf(-1.0 / beta);
        assert!((pa - exact).abs() / exact < 1e-5, "t={} P={pa} exact={exact}", t[i]);
        checked += 1;
    }
    assert!(checked > 30, "{checked}");
    // And the chamber cooled along the isentrope.
    let tc = r.series.column("chamber_temperature_k");
    let j = i0 + checked - 1;
    let iso = temp0 * ((p[j] + patm) / p0).powf((k - 1.0) / k);
    assert!((tc[j] - iso).abs() / iso < 1e-6);
}

/// With α = 1 the chamber is isothermal and holds exactly the air that flowed in minus out.
#[test]
fn air_mass_is_conserved() {
    let mut sc = valve(Signal::Sine { offset: 0.5, amplitude: 0.5, omega_rad_s: 10.0, phase_rad: 0.0 }, 5.0);
    sc.chamber.alpha_in = 1.0;
    sc.chamber.alpha_out = 1.0;
    sc.simulation.solver.rtol = 1e-9;
    sc.simulation.solver.atol = 1e-12;
    sc.simulation.output_interval_s = 1e-4;
    let r = run(&sc);
    assert!(r.summary.air_mass_balance_relative < 1e-9, "{}", r.summary.air_mass_balance_relative);
    assert!((r.summary.final_chamber_temperature_k - sc.air.temperature_k).abs() < 1e-6);
    // The run moved air both ways.
    assert!(r.series.column("air_mass_flow_out_kg_s").iter().any(|&m| m > 0.0));
    // Independently of the solver's cumulative states: the flow columns integrated by the
    // trapezoidal rule against the change of P·V/(R·T_s) from the pressure column. A 1 %
    // error in the inflow (e.g. C_f applied to the rate but not the column) is caught.
    let s = &r.series;
    let t = s.column("time_s");
    let (m_in, m_out) = (s.column("air_mass_flow_in_kg_s"), s.column("air_mass_flow_out_kg_s"));
    let pg = s.column("sump_pressure_gauge_pa");
    let rt = sc.air.gas_constant_j_kg_k * sc.air.temperature_k;
    let balance = |k_in: f64| {
        let (mut moved, mut worst, mut total) = (0.0, 0.0f64, 0.0);
        for i in 1..t.len() {
            let dt = t[i] - t[i - 1];
            moved += 0.5 * dt * (k_in * (m_in[i] + m_in[i - 1]) - (m_out[i] + m_out[i - 1]));
            total += 0.5 * dt * (m_in[i] + m_in[i - 1]);
            worst = worst.max((moved - (pg[i] - pg[0]) * sc.chamber_volume_m3 / rt).abs());
        }
        (worst, total)
    };
    let (worst, total) = balance(1.0);
    assert!(worst < 1e-4 * total, "air balance {worst:e} kg of {total:e} kg moved in");
    assert!(balance(1.01).0 > 1e-3 * total, "a seeded 1 % inflow error would not be caught");
}

/// A coil force below the Coulomb friction leaves the spool where it is, without chatter.
#[test]
fn stiction_holds_the_spool() {
    let mut sc = valve(Signal::Constant(0.9 * 0.02 / 2.78), 10.0);
    // The Karnopp stiction: no dither (the default's keeps the spool sliding).
    sc.valve.dither = retarder_core::pneumatics::dither::Dither::OFF;
    sc.simulation.output_interval_s = 0.01;
    let r = run(&sc);
    let x = r.series.column("spool_position_m");
    assert!(x.iter().all(|v| v.abs() < 1e-9));
    assert_eq!(r.summary.spool_mode_switches, 0);
    assert!(r.summary.solver.steps < 100, "{:?}", r.summary.solver);
}

/// The paper's balanced spool (A_fb = 0) is a flow valve: the chamber runs up to supply.
#[test]
fn balanced_spool_runs_up_to_supply() {
    let mut sc = valve(Signal::Constant(0.5), 10.0);
    sc.valve.feedback_area_m2 = 0.0;
    sc.simulation.output_interval_s = 0.01;
    let r = run(&sc);
    assert!(
        r.summary.final_pressure_gauge_pa > 0.99 * sc.valve.supply_pressure_gauge_pa,
        "{}",
        r.summary.final_pressure_gauge_pa
    );
}

/// With pressure feedback the steady pressure lies in the band the overlap and friction
/// leave: `(K_fc·i ± 2k_s·(p_w − R_h) ± F_coulomb)/A_fb`.
#[test]
fn feedback_regulates_within_the_overlap_band() {
    for &i in &[0.25, 0.5, 0.75, 1.0] {
        let mut sc = valve(Signal::Step { time_s: 0.1, before: 0.0, after: i }, 10.0);
        sc.simulation.output_interval_s = 0.01;
        let r = run(&sc);
        let v = &sc.valve;
        let centre = v.coil_force_n_a * i / v.feedback_area_m2;
        let half = (2.0 * v.spring_rate_n_m * v.ports.opening_position() + v.coulomb_friction_n) / v.feedback_area_m2;
        let p = r.summary.final_pressure_gauge_pa;
        assert!((p - centre).abs() <= half, "i = {i}: p = {p}, band {centre} ± {half}");
        let m = r.summary.pressure_step.expect("step metrics");
        assert!(m.t95_s.is_some() && m.rise_time_10_90_s.is_some());
    }
}

/// A staircase 0 → 1 → 0 A in 0.05 A steps held 2 s, rectangular ports (the run
/// `retarder valve-curve` makes). Each step moves the spool a little: it slips, slides past a
/// port edge or two, sticks — a handful of events per step. When the sliding spool's
/// "turned round" test resolved 1e-12 m/s (below the integrator's tolerance of the velocity),
/// one level's stick-slip decision repeated 593 000 times at one instant: the run took 60×
/// longer with the same curve. The curve itself: rising with the current on the way up,
/// falling on the way down, the falling branch above the rising one (friction and the
/// ports' overlap hold the spool back: hysteresis), and at 1 A near the regulated
/// K_fc·i/A_fb = 2.78·1/1.39e-5 = 2 bar (eq 26).
#[test]
fn a_staircase_with_rectangular_ports_does_not_chatter() {
    use retarder_core::params::{resolve, NoFiles, Value};
    let levels: Vec<f64> = (0..=20).chain((0..20).rev()).map(|k| 0.05 * f64::from(k)).collect();
    let times: Vec<f64> = (0..levels.len()).map(|k| 2.0 * k as f64).collect();
    let mut v = Value::table();
    v.set_path("model.level", Value::Str("valve".into()));
    v.set_path("valve.port_shape", Value::Str("rectangular".into()));
    v.set_path("simulation.duration_s", Value::Num(2.0 * levels.len() as f64));
    v.set_path("simulation.output_interval_s", Value::Num(0.005));
    v.set_path("control.mode", Value::Str("current".into()));
    let table = Value::from_pairs([
        ("kind", Value::Str("table".into())),
        ("time_s", Value::Array(times.iter().map(|&t| Value::Num(t)).collect())),
        ("value", Value::Array(levels.iter().map(|&i| Value::Num(i)).collect())),
        ("hold", Value::Bool(true)),
    ]);
    v.set_path("control.current_a", table);
    let sc = resolve(&v, "staircase", &NoFiles).unwrap_or_else(|e| panic!("{e:?}")).scenario;
    let r = run(&sc);
    let s = &r.summary.solver;
    assert!(s.events < 20 * levels.len() as u64, "{s:?}");
    assert!(s.steps < 200 * levels.len() as u64, "{s:?}");
    let stair = r.summary.staircase.as_ref().expect("a held table gives the static curve");
    let (up, down) = stair.levels.split_at(21);
    assert!(up.windows(2).all(|w| w[1].1 > w[0].1), "{up:?}");
    assert!(down.windows(2).all(|w| w[1].1 < w[0].1), "{down:?}");
    for (k, &(i, p_down)) in down.iter().enumerate() {
        let p_up = up[19 - k].1;
        assert!(p_down > p_up, "{i} A: falling {p_down} Pa, rising {p_up} Pa");
    }
    let regulated = sc.valve.coil_force_n_a * 1.0 / sc.valve.feedback_area_m2;
    assert!((up[20].1 / regulated - 1.0).abs() < 0.03, "{} against {regulated}", up[20].1);
}

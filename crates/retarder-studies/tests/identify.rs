//! Identification recovers parameters the model itself generated data with, within the
//! standard errors it reports: over several noise seeds the coverage is near nominal.

use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::run_level;
use retarder_studies::fit::{identify, knobs, Measured};

/// The valve's step 0 → 0.5 A at 0.2 s, 2 s, rows every 5 ms.
fn valve_step() -> Scenario {
    let mut sc = Scenario { level: ModelLevel::Valve, ..Scenario::default() };
    sc.control.mode = ControlMode::Current { current: Signal::Step { time_s: 0.2, before: 0.0, after: 0.5 } };
    sc.simulation.duration_s = 2.0;
    sc.simulation.output_interval_s = 0.005;
    sc.simulation.solver.rtol = 1e-9;
    sc.simulation.solver.atol = 1e-9;
    sc
}

/// A seeded normal sampler (splitmix64 and Box–Muller): the test needs no random crate.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[test]
fn recovers_the_discharge_coefficient_and_the_viscous_friction_within_their_errors() {
    let truth = valve_step();
    let (cf, cs) = (truth.valve.discharge_coefficient, truth.valve.viscous_friction_n_s_m);
    let clean = run_level(&truth, &mut |_| {}).unwrap();
    let s = clean.series();
    let t = s.column("time_s");
    let (p, x) = (s.column("sump_pressure_gauge_pa"), s.column("spool_position_m"));
    // Noise of about 1 % of each signal's swing.
    let (sigma_p, sigma_x) = (2000.0, 3e-5);
    let keys = vec!["valve.discharge_coefficient".to_string(), "valve.viscous_friction_n_s_m".to_string()];
    let (mut within_1, mut within_2, mut cases) = (0, 0, 0);
    for seed in 1..=6u64 {
        let mut n = Normal(seed);
        let data = Measured {
            time_s: t.clone(),
            columns: vec![
                ("sump_pressure_gauge_pa".into(), p.iter().map(|v| v + sigma_p * n.sample()).collect()),
                ("spool_position_m".into(), x.iter().map(|v| v + sigma_x * n.sample()).collect()),
            ],
        };
        // Start away from the truth.
        let mut start = valve_step();
        start.valve.discharge_coefficient = 0.65;
        start.valve.viscous_friction_n_s_m = 3.5;
        let k = knobs(&start, &keys, &[]).unwrap();
        let (fit, _) = identify(&start, &k, &data).unwrap();
        for (key, truth) in [(&keys[0], cf), (&keys[1], cs)] {
            let f = &fit.parameters[key];
            let se = f.std_error.expect("a standard error");
            let z = (f.value - truth) / se;
            eprintln!(
                "seed {seed}: {key} = {:.5} ± {:.2e} (truth {truth}, z = {z:.2}); {} runs",
                f.value, se, fit.evaluations
            );
            assert!(z.abs() < 4.0, "seed {seed}: {key} {} is {z:.1} standard errors from {truth}", f.value);
            within_1 += usize::from(z.abs() <= 1.0);
            within_2 += usize::from(z.abs() <= 2.0);
            cases += 1;
        }
        assert!(fit.warnings.is_empty(), "{:?}", fit.warnings);
        assert!(fit.converged);
    }
    // Nominal: 68 % within one standard error, 95 % within two.
    assert!(within_1 * 100 >= 40 * cases, "{within_1} of {cases} within 1 σ");
    assert!(within_2 * 100 >= 75 * cases, "{within_2} of {cases} within 2 σ");
}

/// A parameter the measured columns do not depend on (the vehicle's mass, at the valve level)
/// is reported as not identifiable instead of given a value with a fake error.
#[test]
fn a_parameter_the_data_do_not_see_is_reported() {
    let sc = valve_step();
    let r = run_level(&sc, &mut |_| {}).unwrap();
    let s = r.series();
    let mut n = Normal(7);
    let data = Measured {
        time_s: s.column("time_s"),
        columns: vec![(
            "sump_pressure_gauge_pa".into(),
            s.column("sump_pressure_gauge_pa").iter().map(|v| v + 2000.0 * n.sample()).collect(),
        )],
    };
    let keys = vec!["valve.discharge_coefficient".to_string(), "vehicle.mass_kg".to_string()];
    let k = knobs(&sc, &keys, &[]).unwrap();
    let (fit, _) = identify(&sc, &k, &data).unwrap();
    assert!(fit.warnings.iter().any(|w| w.contains("vehicle.mass_kg")), "{:?}", fit.warnings);
    assert!(fit.parameters["vehicle.mass_kg"].std_error.is_none_or(|s| s >= 18000.0), "{:?}", fit.parameters);
}

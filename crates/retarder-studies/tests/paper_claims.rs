//! The paper's §2 statements, checked on the studies' own findings.

use serde_json::Value;

fn findings(name: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    retarder_studies::run(name, &dir.path().join(name)).unwrap().findings
}

#[test]
fn fig_2_6_speed_follows_filling_brake_and_mass() {
    let f = findings("paper-fig-2.6");
    // The claims, recomputed from the speeds the study reports (runs: the large brake laden, the
    // small brake laden, the large brake empty; fillings 0.25, 0.5, 0.75, 1).
    let speeds: Vec<Vec<f64>> = f["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["speed_end_of_hold_km_h"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    // More filling, less speed: by more than 3 km/h a step (the torque grows with λ(p) by
    // λ_1·0.25/λ(p) = 0.07/0.095…0.305, so the steady speed by a good part of that).
    for v in &speeds {
        assert!(v.windows(2).all(|w| w[0] - w[1] > 3.0), "{v:?}");
    }
    assert_eq!(f["speed_falls_as_filling_rises"], true);
    // The small brake (D⁵ = 0.31 of the large one's) holds a higher speed at every filling.
    assert!(speeds[1].iter().zip(&speeds[0]).all(|(s, l)| s > l), "{speeds:?}");
    assert_eq!(f["small_brake_holds_higher_speed_at_every_filling"], true);
    // Paper §2.1: "the lighter the vehicle, the bigger the velocity loss".
    assert!(speeds[2].iter().zip(&speeds[0]).all(|(e, l)| e < l), "{speeds:?}");
    assert_eq!(f["empty_bus_slower_than_laden_at_every_filling"], true);
}

#[test]
fn fig_2_7_speed_swings_with_the_slope() {
    let f = findings("paper-fig-2.7");
    for run in f["runs"].as_array().unwrap() {
        let swing = run["speed_swing_km_h"].as_f64().unwrap();
        // A ±1 % grade swing at constant filling moves the speed by several km/h.
        assert!(swing > 3.0, "{run}");
    }
}

/// Fig 2.9/2.10 with both brakes, each at the filling-input level (runs 0, 2) and as the whole
/// chain (runs 1, 3: PID → coil current → valve → sump → filling).
#[test]
fn fig_2_9_and_2_10_large_brake_holds_small_brake_runs_out() {
    for name in ["paper-fig-2.9", "paper-fig-2.10"] {
        let f = findings(name);
        let runs = f["runs"].as_array().unwrap();
        let num = |k: usize, key: &str| runs[k][key].as_f64().unwrap();
        // D = 0.32 m holds within ±0.5 km/h with the filling as input.
        assert_eq!(runs[0]["holds_within_band"], true, "{name}: {}", runs[0]);
        assert!(num(0, "max_filling") < 1.0, "{name}");
        // D = 0.25 m saturates (filling 1) at both levels: once full, the valve does not
        // matter, and the speed is the same.
        for k in [2, 3] {
            assert!(num(k, "max_filling") > 1.0 - 1e-9, "{name}: {}", runs[k]);
            assert!(num(k, "max_speed_km_h") > 51.0, "{name}");
        }
        assert!((num(2, "max_speed_km_h") - num(3, "max_speed_km_h")).abs() < 0.1, "{name}");
        // On the constant slope (2.9) the valve's pressure hysteresis (±8.6 kPa, a large part of
        // the 0.1 A that fills this brake at ω_p = 25 rad/s) under the PID's integral action
        // made the whole chain hunt (0.35 km/h); the valve driver's dither and its jump across
        // the overlap (docs/control.md) leave under 0.1 km/h of it (measured 0.04 km/h). On the
        // sine slope (2.10) the chain's delay under the paper's slow PI (τ_c = 3 s) swings the
        // speed more than the filling input does (measured 1.48 against 0.46 km/h).
        let (swing_filling, swing_chain) =
            (num(0, "speed_swing_after_400_s_km_h"), num(1, "speed_swing_after_400_s_km_h"));
        if name == "paper-fig-2.9" {
            assert!(swing_chain < swing_filling + 0.1, "{name}: swing {swing_chain} vs {swing_filling}");
        } else {
            assert!(swing_chain > swing_filling + 0.1, "{name}: swing {swing_chain} vs {swing_filling}");
        }
    }
    // On the constant slope the hunting stays inside the ±0.5 km/h band.
    let f = findings("paper-fig-2.9");
    assert_eq!(f["runs"][1]["holds_within_band"], true, "{}", f["runs"][1]);
}

/// §3: "for two step inputs the pressures are proportional with the inputs".
#[test]
fn fig_3_3_and_3_4_pressure_is_proportional_to_current() {
    for name in ["paper-fig-3.3", "paper-fig-3.4"] {
        let f = findings(name);
        let ratio = f["pressure_ratio_1a_over_0_5a"].as_f64().unwrap();
        assert!((ratio - 2.0).abs() < 0.1, "{name}: ratio {ratio}");
    }
}

/// The valve's static curve: gain K_fc/A_fb = 2 bar/A within the overlap band.
#[test]
fn static_curve_gain_is_the_feedback_design() {
    let dir = tempfile::tempdir().unwrap();
    let c = retarder_studies::valve::valve_curve(&retarder_core::scenario::Scenario::default(), &dir.path().join("vc"))
        .unwrap();
    for (name, m) in &c.metrics {
        assert!((m.static_gain / 2e5 - 1.0).abs() < 0.03, "{name}: gain {}", m.static_gain);
        // Hysteresis is bounded by the dead band 2·(2k_s·(p_w − R_h) + F_c)/A_fb over the span.
        let band = 2.0 * (200.0 * 0.0005 + 0.02) / 1.39e-5;
        assert!(m.hysteresis_percent.unwrap() <= 100.0 * band / 2e5, "{name}: {:?}", m.hysteresis_percent);
    }
}

//! The paper's §2 statements, checked on the studies' own findings.

use serde_json::Value;

fn findings(name: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    retarder_studies::run(name, &dir.path().join(name)).unwrap().findings
}

#[test]
fn fig_2_6_speed_follows_filling_brake_and_mass() {
    let f = findings("paper-fig-2.6");
    assert_eq!(f["speed_falls_as_filling_rises"], true);
    assert_eq!(f["small_brake_holds_higher_speed_at_every_filling"], true);
    // Paper §2.1: "the lighter the vehicle, the bigger the velocity loss".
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

#[test]
fn fig_2_9_and_2_10_large_brake_holds_small_brake_runs_out() {
    for name in ["paper-fig-2.9", "paper-fig-2.10"] {
        let f = findings(name);
        let runs = f["runs"].as_array().unwrap();
        // Run 0: D = 0.32 m holds within ±0.5 km/h; run 1: D = 0.25 m saturates (filling 1).
        assert_eq!(runs[0]["holds_within_band"], true, "{name}: {}", runs[0]);
        assert!(runs[0]["max_filling"].as_f64().unwrap() < 1.0, "{name}");
        assert_eq!(runs[1]["max_filling"].as_f64().unwrap(), 1.0, "{name}");
        assert!(runs[1]["max_speed_km_h"].as_f64().unwrap() > 51.0, "{name}");
    }
}

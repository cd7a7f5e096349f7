//! `retarder identify` end to end on the bundled measurement (made by the model with
//! C_f = 0.72, c_s = 3 N s/m and noise: docs/identify.md), and its refusals of bad input.

mod common;
use common::{assert_refused, examples, run, stderr};

#[test]
fn identify_recovers_the_bundled_measurements_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let (ex, data) = (examples().join("valve-step.toml"), examples().join("valve-measured.csv"));
    let o = run(
        &[
            "identify",
            ex.to_str().unwrap(),
            "--data",
            data.to_str().unwrap(),
            "--fit",
            "valve.discharge_coefficient,valve.viscous_friction_n_s_m",
            "--out",
            "fit",
            "-q",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("fit/fit.json")).unwrap()).unwrap();
    for (key, truth) in [("valve.discharge_coefficient", 0.72), ("valve.viscous_friction_n_s_m", 3.0)] {
        let p = &fit["parameters"][key];
        let (v, se) = (p["value"].as_f64().unwrap(), p["std_error"].as_f64().unwrap());
        assert!((v - truth).abs() < 4.0 * se, "{key}: {v} ± {se}, truth {truth}");
        assert!(se < 0.01 * truth, "{key}: a standard error of {se} tells little");
    }
    assert!(fit["residual_rms"].as_f64().unwrap() > 0.0);
    for f in ["fit.csv", "fit.png", "residuals.png", "report.html"] {
        assert!(tmp.path().join("fit").join(f).is_file(), "{f}");
    }
}

#[test]
fn bad_identify_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (ex, data) = (examples().join("valve-step.toml"), examples().join("valve-measured.csv"));
    let (ex, data) = (ex.to_str().unwrap(), data.to_str().unwrap());
    for (extra, says) in [
        (vec!["--fit", "valve.discharge_coefficient", "--columns", "oil_level_m"], "no column oil_level_m"),
        (vec!["--fit", "valve.discharge_coeff"], "unknown key `valve.discharge_coeff`"),
        (
            vec!["--fit", "valve.discharge_coefficient", "--bounds", "valve.discharge_coefficient=0.9:0.5"],
            "lower bound is above the upper",
        ),
        (vec!["--fit", "valve.discharge_coefficient", "--bounds", "vehicle.mass_kg=1:2"], "not among --fit"),
        (vec!["--fit", "valve.port_shape"], "not a number"),
    ] {
        let mut args = vec!["identify", ex, "--data", data, "--out", "x"];
        args.extend(extra);
        assert_refused(&args, tmp.path(), says, "x");
    }
}

/// `retarder design` writes `design.json` with the best values under `best`, the paper's two
/// port designs beside it, and refuses a goal-less call, an unknown figure and bounds with
/// min > max.
#[test]
fn design_writes_the_best_and_refuses_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("brake-step.toml");
    let ex = ex.to_str().unwrap();
    let o = run(
        &[
            "design",
            ex,
            "--minimize",
            "brake.response_time_90_s",
            "--over",
            "valve.spring_rate_n_m=20:500",
            "--over",
            "valve.hole_count=2:8",
            "--subject-to",
            "brake.final_torque_nm>=3500",
            "--budget",
            "40",
            "--out",
            "d",
            "-q",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("d/design.json")).unwrap()).unwrap();
    let best = &d["best"];
    assert_eq!(best["feasible"], true);
    let holes = best["values"]["valve.hole_count"].as_f64().unwrap();
    assert_eq!(holes, holes.round(), "a whole number of holes");
    assert!(best["constraints"]["brake.final_torque_nm"].as_f64().unwrap() >= 3500.0);
    assert_eq!(d["references"].as_array().unwrap().len(), 2);
    let t_best = best["objective"].as_f64().unwrap();
    for r in d["references"].as_array().unwrap() {
        if r["design"]["feasible"] == true {
            assert!(t_best <= r["design"]["objective"].as_f64().unwrap(), "the paper's design beats the optimum: {r}");
        }
    }
    for (extra, says) in [
        (vec!["--over", "valve.spring_rate_n_m=20:500"], "give one goal"),
        (
            vec!["--minimize", "brake.no_such_figure", "--over", "valve.spring_rate_n_m=20:500"],
            "no figure `brake.no_such_figure`",
        ),
        (
            vec!["--minimize", "brake.response_time_90_s", "--over", "valve.spring_rate_n_m=500:20"],
            "lower bound is above the upper",
        ),
    ] {
        let mut args = vec!["design", ex, "--out", "x"];
        args.extend(extra);
        assert_refused(&args, tmp.path(), says, "x");
    }
}

/// `--also` judges a design by several runs: the static curve's linearity under both response
/// times, each companion's figures read under its file's stem.
#[test]
fn design_over_several_runs_keeps_every_runs_constraint() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = |f: &str| examples().join(f).display().to_string();
    let (stair, apply, release) = (ex("valve-staircase.toml"), ex("valve-apply.toml"), ex("valve-release.toml"));
    let o = run(
        &[
            "design",
            &stair,
            "--also",
            &apply,
            "--also",
            &release,
            "--minimize",
            "staircase.linearity_percent",
            "--subject-to",
            "valve-apply.pressure_step.t95_s<=1",
            "--subject-to",
            "valve-release.pressure_step.t95_s<=1",
            "--over",
            "valve.spring_rate_n_m=20:500",
            "--over",
            "valve.hole_count=2:8",
            "--budget",
            "30",
            "--out",
            "d",
            "-q",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("d/design.json")).unwrap()).unwrap();
    let best = &d["best"];
    assert_eq!(best["feasible"], true, "{best}");
    for c in ["valve-apply.pressure_step.t95_s", "valve-release.pressure_step.t95_s"] {
        assert!(best["constraints"][c].as_f64().unwrap() <= 1.0, "{c}");
    }
    let start = d["start"]["objective"].as_f64().unwrap();
    assert!(best["objective"].as_f64().unwrap() <= start, "no worse than where it started");
}

//! The binary end to end: outputs on success; on bad input exit code 2, one line per
//! problem naming the key, nothing written, no panic.

use polars_arrow_format::ipc::{self, planus::ReadAsRoot};
use std::path::Path;

mod common;
use common::{examples, run, stderr};

#[test]
fn simulate_writes_series_summary_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("res");
    let ex = examples().join("paper-bus-descent.toml");
    let o = run(
        &["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap(), "--set", "simulation.duration_s=120"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "timeseries.csv",
        "summary.json",
        "scenario.json",
        "over_time.png",
        "over_time.svg",
        "over_distance.png",
        "over_distance.svg",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for col in [
        "time_s",
        "distance_m",
        "speed_m_s",
        "filling",
        "retarder_torque_nm",
        "rear_axle_load_n",
        "adhesion_used",
        "energy_gravity_j",
        "kinetic_energy_j",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    // 120 s at 0.1 s: 1201 rows and the header; no NaN anywhere.
    assert_eq!(csv.lines().count(), 1202);
    assert!(!csv.contains("NaN"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["end_reason"], "duration");
    assert!(summary["energy"]["relative_residual"].as_f64().unwrap() < 1e-6);
    // The summary's final speed is the CSV's last speed.
    let last = csv.lines().last().unwrap().split(',').collect::<Vec<_>>();
    let j = header.iter().position(|c| *c == "speed_km_h").unwrap();
    let v: f64 = last[j].parse().unwrap();
    assert!((summary["final_speed_km_h"].as_f64().unwrap() - v).abs() < 1e-9);
}

fn bad_input_case(body: &str, sets: &[&str], expect: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("bad.toml");
    std::fs::write(&file, body).unwrap();
    let mut args = vec!["simulate", "bad.toml", "--out", "res"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = run(&args, tmp.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(expect), "expected '{expect}' in: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.lines().all(|l| l.starts_with("error: ") || l.starts_with("warning: ")), "{err}");
    // Nothing written: neither the result folder nor a partial one.
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

#[test]
fn bad_inputs_fail_cleanly() {
    bad_input_case(
        "[control]\nfilling = 1.7\n",
        &[],
        "bad.toml:2:11: control.filling: expected values in [0, 1], got 1.7",
    );
    bad_input_case("[vehicle]\nmass_kg = -25650\n", &[], "bad.toml:2:11: vehicle.mass_kg");
    bad_input_case("[vehicle]\nmass_kg = nan\n", &[], "vehicle.mass_kg: expected a number in [100, 3e5], got NaN");
    bad_input_case("[vehicle]\nmas_kg = 1\n", &[], "did you mean `mass_kg`");
    bad_input_case("[vehicle\nmass_kg = 1\n", &[], "bad.toml:1:");
    bad_input_case("[route]\nfile = \"missing.gpx\"\n", &[], "bad.toml:2:8: route.file: missing.gpx: cannot read");
    bad_input_case("", &["control.filling=1.7"], "--set control.filling=1.7: control.filling");
    bad_input_case("", &["vehicle.mass_kg"], "expected key=value");
}

#[test]
fn missing_file_is_an_input_error() {
    let tmp = tempfile::tempdir().unwrap();
    let o = run(&["simulate", "nope.toml"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.toml: cannot read"));
}

#[test]
fn check_prints_resolved_parameters_with_units() {
    let ex = examples().join("paper-bus-descent.toml");
    let o = run(&["check", ex.to_str().unwrap(), "--set", "vehicle.mass_kg=18000"], Path::new("."));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("vehicle.mass_kg") && s.contains("18000 [kg]"), "{s}");
    assert!(s.contains("vehicle.wheel_radius_m") && s.contains("0.54 [m]") && s.contains("(default)"), "{s}");
    // Derived values without float noise: p_w + R_h = 0.0025 + 0.002, 0.6·m·g = 0.6·18000·9.80665.
    assert!(s.contains("= 0.0045 [m]") && s.contains("= 1.0591182e5 [N]"), "{s}");
    assert!(!s.contains("00000000") && !s.contains("99999999"), "{s}");
    // A route from a file is not a default.
    let ex = examples().join("coach-pass-constant-speed.toml");
    let o = run(&["check", ex.to_str().unwrap()], Path::new("."));
    let s = String::from_utf8_lossy(&o.stdout);
    let line = s.lines().find(|l| l.trim_start().starts_with("route.profile")).expect("route.profile");
    assert!(line.ends_with("(from route.file)"), "{line}");
}

#[test]
fn study_list_names_the_paper_figures() {
    let o = run(&["study", "--list"], Path::new("."));
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for n in ["paper-fig-2.6", "paper-fig-2.7", "paper-fig-2.9", "paper-fig-2.10"] {
        assert!(s.contains(n), "{s}");
    }
    let o = run(&["study", "no-such-study"], Path::new("."));
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn study_writes_runs_figure_and_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    let o = run(&["study", "paper-fig-2.9", "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("figure.png").is_file() && out.join("figure.svg").is_file());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let runs = summary["runs"].as_array().unwrap();
    // Both brakes, at the filling-input level and as the whole chain.
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert!(out.join(r["file"].as_str().unwrap()).is_file());
    }
}

#[test]
fn valve_step_reports_its_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("v");
    let ex = examples().join("valve-step.toml");
    let o = run(
        &["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap(), "--set", "simulation.duration_s=3"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("valve.png").is_file() && out.join("timeseries.csv").is_file());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let step = &s["pressure_step"];
    for k in ["final_value", "rise_time_10_90_s", "t95_s", "overshoot_percent"] {
        assert!(step[k].is_number(), "{k}: {step}");
    }
    for k in ["steps", "rejected_steps", "rhs_evaluations", "jacobian_evaluations"] {
        assert!(s["solver"][k].as_u64().unwrap() > 0, "{k}");
    }
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "spool_position_m",
        "supply_area_m2",
        "exhaust_area_m2",
        "air_mass_flow_in_kg_s",
        "air_mass_flow_out_kg_s",
        "sump_pressure_gauge_pa",
    ] {
        assert!(header.contains(col), "{col}");
    }
}

#[test]
fn valve_curve_writes_branches_and_areas() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("vc");
    let o = run(&["valve-curve", "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("circular: gain") && s.contains("rectangular: gain"), "{s}");
    for f in
        ["static_curve.csv", "static_curve.png", "static_curve.svg", "port_area.csv", "port_area.png", "summary.json"]
    {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn static_characteristics_and_the_response_check() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("st");
    let o = run(&["static", "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("Current [A] for a torque"), "{s}");
    assert!(s.contains("the paper's brake (D = 0.32 m, 4000 N m) at ω_N = 67.8 rad/s: apply"), "{s}");
    assert!(s.contains("the paper's second brake (D = 0.25 m, 2000 N m)"), "{s}");
    for f in [
        "torque_over_speed.csv",
        "torque_over_speed.png",
        "over_filling.csv",
        "over_filling.svg",
        "inverse_map.csv",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let sum: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for c in sum["response_checks"].as_array().unwrap() {
        let (a, r) = (c["apply_time_s"].as_f64().unwrap(), c["release_time_s"].as_f64().unwrap());
        assert_eq!(c["meets_1_s_requirement"].as_bool().unwrap(), a <= 1.0 && r <= 1.0);
    }
    // A scenario's own brake is the one checked, at its own nominal speed: the truck's 3500 N m
    // with λ(1) = 0.1015 reaches it at √(3500/(0.1015·850·0.32⁵)) = 110.0 rad/s.
    let out2 = tmp.path().join("st2");
    let truck = examples().join("truck-40t-full.toml");
    let o = run(&["static", truck.to_str().unwrap(), "--out", out2.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("this scenario's brake (D = 0.32 m, 3500 N m, λ(p_max) = 0.1015) at ω_N = 110.0 rad/s"), "{s}");
    assert!(!s.contains("the paper's"), "{s}");
    // Full filling at the nominal speed needs about 2 bar (docs/physics.md §5).
    let p = sum["sump_pressure_for_full_filling_at_nominal_pa"].as_f64().unwrap();
    assert!((p - 2e5).abs() < 0.1e5, "{p}");
}

#[test]
fn brake_example_runs_and_conserves_oil() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let ex = examples().join("brake-step.toml");
    let o = run(&["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("brake.png").is_file() && out.join("scenario.json").is_file());
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["brake"]["max_oil_conservation_error_m3"].as_f64().unwrap() < 1e-9);
    assert!(s["brake"]["response_time_90_s"].is_number());
}

#[test]
fn filling_mode_writes_its_scenario() {
    // A filling signal must serialise into scenario.json (a regression of the signal format).
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("f.toml"), "[control]\nfilling = { kind = \"ramp\", start_s = 0, end_s = 20, from = 0.2, to = 0.9 }\n[simulation]\nduration_s = 30\n").unwrap();
    let o = run(&["simulate", "f.toml", "--out", "r", "--no-plot"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let sc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/scenario.json")).unwrap()).unwrap();
    assert_eq!(sc["control"]["mode"], "filling", "{}", sc["control"]);
    assert_eq!(sc["control"]["filling"]["kind"], "ramp", "{}", sc["control"]);
    assert_eq!(sc["control"]["filling"]["to"], 0.9, "{}", sc["control"]);
}

#[test]
fn linearize_paper_set_and_bad_operating_points() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ps");
    let o = run(&["linearize", "--paper-set", "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("paper_set.json")).unwrap()).unwrap();
    assert_eq!(j["models"].as_array().unwrap().len(), 8);
    assert!(out.join("paper_set.m").is_file() && out.join("paper_set.png").is_file());
    let o = run(&["linearize", "--at", "speed_km_h=50"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("give two of"), "{}", stderr(&o));
    let o = run(&["linearize", "--at", "speed=50", "--at", "filling=0.5"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn linearize_the_brake_at_a_time_of_its_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("lb");
    let ex = examples().join("brake-step.toml");
    let o = run(&["linearize", ex.to_str().unwrap(), "--at", "time_s=5", "--out", out.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("linear_model.json")).unwrap()).unwrap();
    let states: Vec<&str> =
        j["model"]["states"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(states, ["spool_position", "spool_velocity", "chamber_pressure", "chamber_air_mass", "filling"]);
    assert!(j["eigenvalues"].as_array().unwrap().iter().all(|m| m["re"].as_f64().unwrap() <= 1e-9));
    assert!(out.join("linear_model.m").is_file());
    let o = run(&["linearize", ex.to_str().unwrap(), "--at", "speed_km_h=50"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
}

/// `scenario.json` is a scenario: simulating it reproduces the run bit for bit, for every
/// example (every level the program has), and writes the same scenario again.
#[test]
fn every_example_reproduces_from_its_scenario_json() {
    let tmp = tempfile::tempdir().unwrap();
    let mut n = 0;
    for e in std::fs::read_dir(examples()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let (a, b) = (format!("{stem}-a"), format!("{stem}-b"));
        let o = run(
            &["simulate", p.to_str().unwrap(), "--out", &a, "--no-plot", "-q", "--set", "simulation.duration_s=60"],
            tmp.path(),
        );
        assert!(o.status.success(), "{stem}: {}", stderr(&o));
        let json = tmp.path().join(&a).join("scenario.json");
        let o = run(&["simulate", json.to_str().unwrap(), "--out", &b, "--no-plot", "-q"], tmp.path());
        assert!(o.status.success(), "{stem} from scenario.json: {}", stderr(&o));
        for f in ["timeseries.csv", "scenario.json"] {
            let x = std::fs::read(tmp.path().join(&a).join(f)).unwrap();
            let y = std::fs::read(tmp.path().join(&b).join(f)).unwrap();
            assert!(x == y, "{stem}: {f} differs when run from scenario.json");
        }
        n += 1;
    }
    assert!(n >= 5);
}

/// A key the chosen mode ignores is named as written, at its own line.
#[test]
fn an_ignored_key_warns_with_its_own_name_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("w.toml"), "[control]\nmode = \"filling\"\n\nset_speed_km_h = 60\n").unwrap();
    let o = run(&["check", "w.toml"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: w.toml:4:18: control.set_speed_km_h: not used: it applies only when control.mode = \"constant_speed\""),
        "{}",
        stderr(&o)
    );
}

#[test]
fn contradictory_arguments_are_refused() {
    let o = run(&["study", "paper-fig-2.6", "--all"], Path::new("."));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("either a study name or --all"), "{}", stderr(&o));
    let o = run(&["linearize", "--paper-set", "--at", "speed_km_h=50"], Path::new("."));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--paper-set"), "{}", stderr(&o));
}

/// `simulate` streams the rows to `timeseries.csv` while it runs (formatted on other threads,
/// in blocks): the file holds exactly the rows of the same run kept in memory, in order, to
/// the bit, across many blocks; the summary counts them.
#[test]
fn streamed_csv_is_the_in_memory_series_to_the_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let sets = ["simulation.output_interval_s=0.05".to_string()];
    let out = tmp.path().join("res");
    let o = run(
        &["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plot", "-q", "--set", &sets[0]],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let loaded = retarder_io::load_scenario(&ex, &sets).unwrap();
    let kept = retarder_core::sim::run_level(&loaded.scenario, &mut |_| {}).unwrap();
    let s = kept.series();
    assert!(s.len() > 5 * 2048, "{} rows: not many blocks", s.len());
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), s.columns.join(","));
    let mut n = 0;
    for (i, line) in lines.enumerate() {
        let bits: Vec<u64> = line.split(',').map(|x| x.parse::<f64>().unwrap().to_bits()).collect();
        let want: Vec<u64> = s.row(i).iter().map(|x| x.to_bits()).collect();
        assert_eq!(bits, want, "row {i}");
        n += 1;
    }
    assert_eq!(n, s.len());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["output_rows"].as_u64(), Some(n as u64));
}

/// `--repeat N` runs the simulation N times for timing: the results are the same files; a
/// repeat of 0 is refused as bad input, before anything is written.
#[test]
fn repeat_gives_the_same_results() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("valve-step.toml");
    for (dir, extra) in [("one", vec![]), ("many", vec!["--repeat", "5"])] {
        let out = tmp.path().join(dir);
        let mut args = vec!["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plot", "-q"];
        args.extend(extra);
        let o = run(&args, tmp.path());
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let a = std::fs::read(tmp.path().join("one/timeseries.csv")).unwrap();
    let b = std::fs::read(tmp.path().join("many/timeseries.csv")).unwrap();
    assert!(a == b, "the CSV differs with --repeat");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("many/summary.json")).unwrap()).unwrap();
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);
    let o = run(&["simulate", ex.to_str().unwrap(), "--out", "x", "--repeat", "0"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!tmp.path().join("x").exists());
}

/// With stderr not a terminal, progress comes as plain lines (simulated time, real-time
/// factor, time left) and the writing phase is named; `--quiet` prints nothing.
/// `RETARDER_PROGRESS_INTERVAL_S=0` asks for lines from the start (a run here is short).
#[test]
fn progress_is_plain_lines_when_piped_and_silent_when_quiet() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let run_with = |quiet: bool| {
        let mut cmd = common::bin();
        cmd.args(["simulate", ex.to_str().unwrap(), "--out", "res", "--no-plot"]).current_dir(tmp.path());
        if quiet {
            cmd.arg("--quiet");
        }
        cmd.env("RETARDER_PROGRESS_INTERVAL_S", "0").output().unwrap()
    };
    let o = run_with(false);
    assert!(o.status.success());
    let err = stderr(&o);
    assert!(
        err.lines().any(|l| l.starts_with("retarder: ") && l.contains("s, ") && l.contains("× real time")),
        "{err}"
    );
    assert!(err.contains("retarder: writing timeseries.csv"), "{err}");
    let o = run_with(true);
    assert!(o.status.success());
    assert_eq!(stderr(&o), "", "--quiet prints nothing");
    assert!(o.stdout.is_empty());
}

/// Headless Chromium, if this machine has it (`.ci/run` installs it; in CI its absence is
/// an error, elsewhere the rendering check is skipped with a note).
fn chromium() -> Option<std::path::PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|n| std::path::Path::new("/usr/bin").join(n))
        .find(|p| p.exists());
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "CI needs Chromium for the report test (.ci/run installs it)");
        eprintln!("note: no Chromium here; the report's rendering is not checked");
    }
    found
}

/// Every command's folder holds `report.html`: self-contained (no script, no link, no
/// external asset), every figure of the folder inline, the summary table; and it renders in
/// a real browser: headless Chromium loads it, its DOM after rendering has every figure, and a
/// screenshot is written.
#[test]
fn report_page_is_self_contained_and_renders() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("coach-full-pass.toml");
    let cases: Vec<(&str, Vec<String>)> = vec![
        ("sim", vec!["simulate".into(), ex.display().to_string(), "--set".into(), "simulation.duration_s=60".into()]),
        ("static", vec!["static".into()]),
        ("study", vec!["study".into(), "paper-fig-3.3".into()]),
    ];
    let browser = chromium();
    for (dir, mut args) in cases {
        args.extend(["--out".to_string(), dir.to_string()]);
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&argv, tmp.path());
        assert!(o.status.success(), "{dir}: {}", stderr(&o));
        let folder = tmp.path().join(dir);
        let html = std::fs::read_to_string(folder.join("report.html")).expect("report.html");
        let svgs = std::fs::read_dir(&folder)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "svg"))
            .count();
        assert!(svgs > 0, "{dir}: no figures");
        assert_eq!(html.matches("<svg").count(), svgs, "{dir}: every figure inline");
        for external in ["<script", "<link", "src=\"http", "href=\"http", "url(http", "@import"] {
            assert!(!html.contains(external), "{dir}: {external}");
        }
        assert!(html.contains("<table id=\"summary\">"), "{dir}: the summary table");
        let Some(chrome) = &browser else { continue };
        let page = format!("file://{}", folder.join("report.html").display());
        let dom = std::process::Command::new(chrome)
            .args(["--headless", "--no-sandbox", "--disable-gpu", "--dump-dom", &page])
            .output()
            .expect("run chromium");
        assert!(dom.status.success(), "{dir}: chromium failed: {}", String::from_utf8_lossy(&dom.stderr));
        let dom = String::from_utf8_lossy(&dom.stdout);
        assert_eq!(dom.matches("<svg").count(), svgs, "{dir}: every figure in the rendered page");
        assert!(dom.contains("<h1>"), "{dir}: rendered");
        let shot = folder.join("screenshot.png");
        let o = std::process::Command::new(chrome)
            .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1200,1600"])
            .arg(format!("--screenshot={}", shot.display()))
            .arg(&page)
            .output()
            .expect("run chromium");
        assert!(o.status.success(), "{dir}: screenshot");
        let png = std::fs::read(&shot).expect("a screenshot");
        assert!(png.len() > 10_000 && &png[1..4] == b"PNG", "{dir}: an empty screenshot");
    }
}

/// `--format csv,arrow` writes `timeseries.arrow` beside the CSV: an Arrow IPC file of float64
/// columns with the CSV's names, in several record batches, holding the CSV's rows to the bit,
/// each field's unit and the scenario in its metadata. `--format arrow` writes no CSV; an
/// unknown format is refused before anything is written.
#[test]
fn arrow_file_holds_the_csv_rows_to_the_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let out = tmp.path().join("both");
    let dense = "simulation.output_interval_s=0.05";
    let args = ["simulate", ex.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plot", "-q", "--set", dense];
    let o = run(&[&args[..], &["--format", "csv,arrow"]].concat(), tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let file = read_arrow_file(&std::fs::read(out.join("timeseries.arrow")).unwrap());
    let meta = |kv: &Option<Vec<ipc::KeyValue>>, k: &str| {
        kv.iter().flatten().find(|x| x.key.as_deref() == Some(k)).and_then(|x| x.value.clone())
    };
    assert_eq!(meta(&file.schema.custom_metadata, "scenario").as_deref(), Some("paper-bus-descent"));
    let fields = file.schema.fields.clone().unwrap();
    let speed = fields.iter().find(|f| f.name.as_deref() == Some("speed_km_h")).unwrap();
    assert_eq!(meta(&speed.custom_metadata, "unit").as_deref(), Some("km/h"));
    let names: Vec<String> = fields.iter().map(|f| f.name.clone().unwrap()).collect();
    let columns: Vec<Vec<u64>> = (0..names.len())
        .map(|c| file.batches.iter().flat_map(|b| b[c].iter().map(|v| v.to_bits())).collect())
        .collect();
    let batches = file.batches.len();
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), names.join(","));
    let mut n = 0;
    for (i, line) in lines.enumerate() {
        for (c, x) in line.split(',').enumerate() {
            assert_eq!(x.parse::<f64>().unwrap().to_bits(), columns[c][i], "row {i}, {}", names[c]);
        }
        n += 1;
    }
    assert!(batches >= 2, "{n} rows in {batches} batch(es)");
    assert_eq!(columns[0].len(), n);

    let only = tmp.path().join("arrow");
    let o = run(
        &["simulate", ex.to_str().unwrap(), "--out", only.to_str().unwrap(), "--no-plot", "-q", "--format", "arrow"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(only.join("timeseries.arrow").is_file() && !only.join("timeseries.csv").exists());
    let marker = std::fs::read_to_string(only.join(".retarder-results.json")).unwrap();
    assert!(marker.contains("timeseries.arrow"), "{marker}");

    common::assert_refused(
        &["simulate", ex.to_str().unwrap(), "--out", "x", "--format", "xlsx"],
        tmp.path(),
        "xlsx",
        "x",
    );
}

/// An Arrow IPC file read by the format's definitions: its schema and, per record batch, each
/// column's float64 values.
struct ArrowFile {
    schema: ipc::Schema,
    batches: Vec<Vec<Vec<f64>>>,
}

/// Reads an Arrow IPC file of non-null float64 columns the way the format prescribes: the magic
/// at both ends, the footer before its length, each block's message (continuation marker,
/// metadata length, flatbuffer) and the body's buffers at their offsets, checking every
/// alignment the format requires.
fn read_arrow_file(bytes: &[u8]) -> ArrowFile {
    assert_eq!(&bytes[..6], b"ARROW1");
    assert_eq!(&bytes[bytes.len() - 6..], b"ARROW1");
    let i32_at = |at: usize| i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    let footer_len = i32_at(bytes.len() - 10) as usize;
    let footer_at = bytes.len() - 10 - footer_len;
    let footer =
        ipc::Footer::try_from(ipc::FooterRef::read_as_root(&bytes[footer_at..footer_at + footer_len]).unwrap())
            .unwrap();
    assert_eq!(footer.version, ipc::MetadataVersion::V5);
    let schema = *footer.schema.unwrap();
    let mut batches = vec![];
    for block in footer.record_batches.unwrap() {
        let at = block.offset as usize;
        assert_eq!(at % 8, 0, "a message starts on an 8-byte boundary");
        assert_eq!(&bytes[at..at + 4], &[0xFF; 4], "continuation marker");
        let len = i32_at(at + 4) as usize;
        assert_eq!(8 + len, block.meta_data_length as usize);
        assert_eq!(block.meta_data_length % 8, 0);
        let message =
            ipc::Message::try_from(ipc::MessageRef::read_as_root(&bytes[at + 8..at + 8 + len]).unwrap()).unwrap();
        let Some(ipc::MessageHeader::RecordBatch(rb)) = message.header else { panic!("a record batch") };
        assert_eq!(message.body_length, block.body_length);
        let body = &bytes[at + 8 + len..at + 8 + len + block.body_length as usize];
        let (nodes, buffers) = (rb.nodes.unwrap(), rb.buffers.unwrap());
        assert_eq!(buffers.len(), 2 * nodes.len(), "validity and values per column");
        let columns = nodes
            .iter()
            .zip(buffers.chunks(2))
            .map(|(node, b)| {
                assert_eq!((node.null_count, b[0].length), (0, 0), "no nulls, no validity buffer");
                assert_eq!(node.length, rb.length);
                let (o, l) = (b[1].offset as usize, b[1].length as usize);
                assert_eq!((o % 8, l), (0, 8 * rb.length as usize));
                body[o..o + l].chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
            })
            .collect();
        batches.push(columns);
    }
    ArrowFile { schema, batches }
}

/// The README's "scenario format in short" is a sensible run: it holds its set speed on the
/// retarder alone, with a pass and no warning.
#[test]
fn the_readmes_scenario_is_a_sensible_run() {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md")).unwrap();
    let start = readme.find("```toml\nname = \"my-descent\"").expect("the README's scenario") + "```toml\n".len();
    let toml = &readme[start..start + readme[start..].find("```").unwrap()];
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("my-descent.toml");
    std::fs::write(&file, toml).unwrap();
    let out = tmp.path().join("out");
    let o = run(&["simulate", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-plot", "-q"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["verdict_class"], "pass", "{}", s["verdict"]);
    assert!(s["verdict"].as_str().unwrap().starts_with("holds 60 km/h"), "{}", s["verdict"]);
    assert!(s["speed_hold"]["settling_time_s"].is_number(), "{}", s["speed_hold"]);
    assert_eq!(s["warnings"], serde_json::json!([]), "{}", stderr(&o));
}

/// A reader that has gone (`retarder study --list | head -0`): the output ends quietly with
/// status 0, no panic and no signal death. The pipe's read end is closed before the program
/// starts, so its first write fails with EPIPE every time.
#[test]
fn a_closed_standard_output_ends_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let ex = examples().join("brake-step.toml");
    for args in [vec!["study", "--list"], vec!["check", ex.to_str().unwrap()]] {
        let o = common::bin()
            .args(&args)
            .current_dir(tmp.path())
            .stdout(writer.try_clone().unwrap())
            .stderr(std::process::Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {:?} {}", o.status, stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
}

/// `retarder wss`: a mass out of vehicle.mass_kg's range, or half a descent, is refused with
/// exit code 2 and the key, and nothing is written; a good call writes the table, its summary,
/// the sign and the report.
#[test]
fn wss_refuses_what_it_cannot_rate_and_writes_its_table() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("w");
    let o = tmp.path().to_str().unwrap();
    let bad = run(
        &["wss", "--grade-percent", "6", "--length-km", "8", "--masses-kg", "20000,-5", "--out", out.to_str().unwrap()],
        tmp.path(),
    );
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("vehicle.mass_kg") && stderr(&bad).contains("--masses-kg"), "{}", stderr(&bad));
    let half = run(&["wss", "--grade-percent", "6", "--out", out.to_str().unwrap()], tmp.path());
    assert_eq!(half.status.code(), Some(2), "{}", stderr(&half));
    assert!(stderr(&half).contains("--length-km"), "{}", stderr(&half));
    assert!(!out.exists(), "nothing written in {o}");
    let good = run(
        &["wss", "--grade-percent", "6", "--length-km", "8", "--method", "gsrs", "--out", out.to_str().unwrap()],
        tmp.path(),
    );
    assert!(good.status.success(), "{}", stderr(&good));
    for f in ["wss.csv", "wss.json", "wss_sign.png", "wss_sign.svg", "report.html"] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let csv = std::fs::read_to_string(out.join("wss.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for c in [
        "mass_kg",
        "max_safe_speed_km_h",
        "posted_speed_km_h",
        "posted_speed_mph",
        "brake_temperature_c",
        "limit_temperature_c",
        "retarder_share",
    ] {
        assert!(header.contains(&c), "{c} not in {header:?}");
    }
    // The paper's bus at 50 … 100 % of its mass: five rows.
    assert_eq!(csv.lines().count(), 6);
}

//! Linear models against the nonlinear plant, the paper set's names, the `.m` file's syntax.

use retarder_core::scenario::Scenario;
use retarder_studies::linearize::{linearize_at, nonlinear_step, operating_point, paper_set_to, plant};
use serde_json::Value;

/// A 1 % filling step: the linear response stays within 1 % of the change of the nonlinear
/// simulator's, and the eigenvalue a equals the decay rate fitted to the nonlinear response.
#[test]
fn linear_step_matches_the_nonlinear_plant() {
    let sc = Scenario::default();
    let pl = plant(&sc);
    let (w, p, g) = operating_point(&pl, &[("speed_km_h".into(), 50.0), ("grade_percent".into(), -1.2)]).unwrap();
    let k = pl.analytic(w, p, g);
    let (a, b) = (k.a_per_s, k.b_rad_s2);
    let dp = 0.01;
    let t: Vec<f64> = (0..=400).map(|i| i as f64 * (-6.0 / a) / 400.0).collect();
    let nl = nonlinear_step(&sc, &pl, w, p + dp, g, &t).unwrap();
    let change = -b / a * dp;
    for (ti, y) in t.iter().zip(&nl) {
        let lin = change * (1.0 - (a * ti).exp());
        assert!((lin - y).abs() <= 0.01 * change.abs(), "t={ti}: {lin} vs {y}");
    }
    // Fit ln|Δ∞ − Δω(t)| over 1…4 time constants: its slope is the decay rate.
    let fin = *nl.last().unwrap() / (1.0 - (a * t[t.len() - 1]).exp());
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(&nl)
        .filter(|(ti, _)| **ti > -1.0 / a && **ti < -4.0 / a)
        .map(|(ti, y)| (*ti, (fin - y).abs().ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let slope =
        pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((slope - a).abs() < 0.02 * a.abs(), "fitted {slope} vs a = {a}");
}

#[test]
fn paper_set_json_has_the_names_scripts_rely_on() {
    let dir = tempfile::tempdir().unwrap();
    let o = paper_set_to(&dir.path().join("ps"), 0.05).unwrap();
    let j: Value = serde_json::from_str(&std::fs::read_to_string(o.dir.join("paper_set.json")).unwrap()).unwrap();
    let models = j["models"].as_array().unwrap();
    assert_eq!(models.len(), 8);
    for m in models {
        for k in [
            "rotor_diameter_m",
            "nominal_filling",
            "nominal_speed_rad_s",
            "nominal_grade_percent",
            "a_per_s",
            "b_rad_s2",
            "e",
        ] {
            assert!(m[k].is_number(), "{k}: {m}");
        }
        let v = m["validity_filling"].as_array().unwrap();
        let (lo, hi, p) = (v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), m["nominal_filling"].as_f64().unwrap());
        assert!(lo <= p && p <= hi);
        // A descent: θ_N negative, a stable plant, braking input.
        assert!(m["nominal_grade_percent"].as_f64().unwrap() < 0.0);
        assert!(m["a_per_s"].as_f64().unwrap() < 0.0 && m["b_rad_s2"].as_f64().unwrap() < 0.0);
    }
    check_m_syntax(&std::fs::read_to_string(o.dir.join("paper_set.m")).unwrap());
}

/// A minimal MATLAB syntax check: every statement is a comment, a matrix literal whose rows
/// have equal length and whose entries are numbers, or an `ss(...)` call with balanced
/// brackets and quotes; each ends with `;`. (Octave is not on this machine.)
fn check_m_syntax(text: &str) {
    let mut sizes = std::collections::HashMap::new();
    for line in text.lines().filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('%')) {
        assert!(line.trim_end().ends_with(';'), "no ; in {line}");
        let (lhs, rhs) = line.split_once(" = ").unwrap_or_else(|| panic!("no assignment: {line}"));
        assert!(lhs.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'), "{lhs}");
        let rhs = rhs.trim_end_matches(';');
        if let Some(body) = rhs.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            if body.starts_with("zeros(") {
                continue;
            }
            let rows: Vec<Vec<f64>> = body
                .split(';')
                .map(|r| {
                    r.split_whitespace()
                        .map(|x| x.parse::<f64>().unwrap_or_else(|_| panic!("not a number: {x}")))
                        .collect()
                })
                .collect();
            assert!(rows.iter().all(|r| r.len() == rows[0].len()), "ragged {lhs}");
            sizes.insert(lhs.to_string(), (rows.len(), rows[0].len()));
        } else {
            assert!(rhs.starts_with("ss("), "{rhs}");
            let depth = rhs.chars().fold(0i32, |d, c| match c {
                '(' | '[' | '{' => d + 1,
                ')' | ']' | '}' => d - 1,
                _ => d,
            });
            assert_eq!(depth, 0, "unbalanced: {rhs}");
            assert_eq!(rhs.matches('\'').count() % 2, 0, "unbalanced quotes: {rhs}");
        }
    }
    // A is square and B has as many rows as A.
    for (k, (r, c)) in &sizes {
        if let Some(suffix) = k.strip_prefix('A') {
            assert_eq!(r, c);
            if let Some((rb, _)) = sizes.get(&format!("B{suffix}")) {
                assert_eq!(rb, r);
            }
        }
    }
}

#[test]
fn linearize_writes_model_bode_steps_and_snippet() {
    let dir = tempfile::tempdir().unwrap();
    let o = linearize_at(
        &Scenario::default(),
        &[("speed_km_h".into(), 50.0), ("filling".into(), 0.5)],
        3.0,
        &dir.path().join("l"),
    )
    .unwrap();
    for f in ["linear_model.json", "linear_model.m", "bode.csv", "bode.png", "steps.png", "pid_snippet.toml"] {
        assert!(o.dir.join(f).is_file(), "{f}");
    }
    check_m_syntax(&std::fs::read_to_string(o.dir.join("linear_model.m")).unwrap());
    // The snippet is a scenario fragment that loads.
    let snippet = std::fs::read_to_string(o.dir.join("pid_snippet.toml")).unwrap();
    let l = retarder_io::load_scenario_str(&snippet, "snippet", "s", std::path::Path::new("."), &[]).unwrap();
    assert!(matches!(l.scenario.control.mode, retarder_core::control::ControlMode::ConstantSpeed { .. }));
    // A PI on a first-order lag with half a sample of delay: finite gain margin, a healthy phase margin.
    assert!(o.margins.phase_margin_deg.unwrap() > 45.0);
    assert!(o.margins.gain_margin.unwrap() > 2.0);
    let j: Value = serde_json::from_str(&std::fs::read_to_string(o.dir.join("linear_model.json")).unwrap()).unwrap();
    let small = &j["steps"][0];
    assert!(small["max_difference_relative_to_change"].as_f64().unwrap() < 0.01, "{small}");
    let large = &j["steps"][1];
    assert!(
        large["max_difference_relative_to_change"].as_f64().unwrap()
            > small["max_difference_relative_to_change"].as_f64().unwrap()
    );
}

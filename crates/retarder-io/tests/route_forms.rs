//! The same descent as segments, as a CSV elevation profile, as a CSV grade profile and as
//! a GPX track gives the same distance and elevation drop, and (unsmoothed) the same run.

use retarder_core::sim::run;
use retarder_io::load_scenario;
use retarder_io::routefile::EARTH_RADIUS_M;
use std::fmt::Write;

const PIECES: &[(f64, f64)] = &[(1000.0, -4.0), (2000.0, -7.0), (500.0, -2.0), (1500.0, -5.5)];
const Z0: f64 = 900.0;

/// Profile points every 50 m along the pieces: (distance, elevation).
fn points() -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, Z0)];
    let (mut x, mut z) = (0.0, Z0);
    for &(len, g) in PIECES {
        let n = (len / 50.0) as usize;
        for _ in 0..n {
            x += len / n as f64;
            z += g / 100.0 * len / n as f64;
            out.push((x, z));
        }
    }
    out
}

#[test]
fn route_forms_agree() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut seg = String::from("[route]\nstart_elevation_m = 900\nsegments = [\n");
    for (l, g) in PIECES {
        writeln!(seg, "  {{ length_m = {l}, grade_percent = {g} }},").unwrap();
    }
    seg.push_str("]\n");
    let mut csv = String::from("distance_m,elevation_m\n");
    for (x, z) in points() {
        writeln!(csv, "{x},{z}").unwrap();
    }
    let mut grade_csv = String::from("distance_km,grade_percent\n");
    let mut x = 0.0;
    for (l, g) in PIECES {
        writeln!(grade_csv, "{},{g}", x / 1000.0).unwrap();
        x += l;
    }
    writeln!(grade_csv, "{},0", x / 1000.0).unwrap();
    // A track due north along the meridian 7°E: haversine distance = R·Δφ exactly.
    let mut gpx = String::from("<?xml version=\"1.0\"?>\n<gpx version=\"1.1\"><trk><trkseg>\n");
    for (x, z) in points() {
        let lat = 46.0 + (x / EARTH_RADIUS_M).to_degrees();
        writeln!(gpx, "<trkpt lat=\"{lat:.12}\" lon=\"7.0\"><ele>{z}</ele></trkpt>").unwrap();
    }
    gpx.push_str("</trkseg></trk></gpx>\n");
    std::fs::write(d.join("p.csv"), csv).unwrap();
    std::fs::write(d.join("g.csv"), grade_csv).unwrap();
    std::fs::write(d.join("t.gpx"), gpx).unwrap();
    let common = "[control]\nfilling = 0.8\n[simulation]\nduration_s = 2000\nrtol = 1e-9\natol = 1e-9\n";
    let files = [
        ("seg.toml", seg),
        ("csv.toml", "[route]\nfile = \"p.csv\"\n".to_string()),
        ("grade.toml", "[route]\nfile = \"g.csv\"\nstart_elevation_m = 900\n".to_string()),
        ("gpx0.toml", "[route]\nfile = \"t.gpx\"\nsmoothing_window_m = 0\n".to_string()),
        ("gpx.toml", "[route]\nfile = \"t.gpx\"\n".to_string()),
    ];
    let mut results = vec![];
    for (name, body) in &files {
        let p = d.join(name);
        std::fs::write(&p, format!("{body}{common}")).unwrap();
        let sc = load_scenario(&p, &[]).unwrap_or_else(|e| panic!("{name}: {e}")).scenario;
        let len = sc.route.length_m.unwrap();
        let drop = sc.route.elevation_at(0.0) - sc.route.end_elevation().unwrap();
        let r = run(&sc, &mut |_| {}).unwrap();
        results.push((*name, len, drop, r.summary.end_time_s, r.summary.final_speed_km_h));
    }
    // 1000·0.04 + 2000·0.07 + 500·0.02 + 1500·0.055 = 272.5 m over 5000 m.
    for (name, len, drop, ..) in &results {
        assert!((len - 5000.0).abs() < 1e-6, "{name}: length {len}");
        assert!((drop - 272.5).abs() < 1e-6, "{name}: drop {drop}");
    }
    // Unsmoothed forms describe the same profile: the runs agree to the solver tolerance.
    let (_, _, _, t_ref, v_ref) = results[0];
    for (name, _, _, t, v) in &results[..4] {
        assert!((t - t_ref).abs() / t_ref < 1e-6, "{name}: time {t} vs {t_ref}");
        assert!((v - v_ref).abs() / v_ref < 1e-6, "{name}: speed {v} vs {v_ref}");
    }
    // Smoothing rounds the grade corners but keeps the drop: the run is close, not equal.
    let (_, _, _, t_s, _) = results[4];
    assert!((t_s - t_ref).abs() / t_ref < 0.01);
}

//! `retarder sweep` and `retarder merge` end to end: the rows are the runs, the table does not
//! depend on threads or shards, a failed run is a row, bad input is refused before anything
//! runs.

use std::path::Path;

mod common;
use common::{assert_refused, examples, run, stderr};

fn sweep(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    let ex = examples().join("brake-step.toml");
    let mut args = vec![
        "sweep",
        ex.to_str().unwrap(),
        "--vary",
        "valve.spring_rate_n_m=50:350:3",
        "--vary",
        "valve.port_shape=circular,rectangular",
        "--out",
        out,
        "-q",
    ];
    args.extend_from_slice(extra);
    run(&args, dir)
}

fn read(dir: &Path, f: &str) -> String {
    std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
}

/// Each row holds what a separate `simulate` of that point reports, to the digit.
#[test]
fn rows_are_the_separate_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let o = sweep(tmp.path(), "sw", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(tmp.path(), "sw/sweep.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    assert_eq!(rows.len(), 6, "3 springs × 2 shapes");
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap_or_else(|| panic!("no column {name}"));
    // The product runs the last key fastest.
    assert_eq!(
        (rows[1][col("valve.spring_rate_n_m")].as_str(), rows[1][col("valve.port_shape")].as_str()),
        ("50.0", "rectangular")
    );
    for (i, row) in rows.iter().enumerate().filter(|(i, _)| i % 2 == 0 || *i == 5) {
        let spring = &row[col("valve.spring_rate_n_m")];
        let shape = &row[col("valve.port_shape")];
        let out = format!("one{i}");
        let ex = examples().join("brake-step.toml");
        let o = run(
            &[
                "simulate",
                ex.to_str().unwrap(),
                "--set",
                &format!("valve.spring_rate_n_m={spring}"),
                "--set",
                &format!("valve.port_shape={shape}"),
                "--out",
                &out,
                "--no-plot",
                "-q",
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let s: serde_json::Value = serde_json::from_str(&read(tmp.path(), &format!("{out}/summary.json"))).unwrap();
        for figure in [
            "brake.final_torque_nm",
            "brake.response_time_90_s",
            "pressure_step.t95_s",
            "solver.steps",
            "final_pressure_gauge_pa",
        ] {
            let v = figure.split('.').fold(&s, |v, k| &v[k]);
            assert_eq!(row[col(figure)], v.to_string(), "run {i}, {figure}");
        }
        assert_eq!(row[col("status")], "ok");
    }
}

/// The table is the same, byte for byte, with one thread or two, and sharded in three then
/// merged; a shard missing or given twice is refused.
#[test]
fn threads_and_shards_do_not_change_the_table() {
    let tmp = tempfile::tempdir().unwrap();
    for (out, extra) in [("t1", vec!["--threads", "1"]), ("t2", vec!["--threads", "2"])] {
        let o = sweep(tmp.path(), out, &extra);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let one = read(tmp.path(), "t1/sweep.csv");
    assert_eq!(one, read(tmp.path(), "t2/sweep.csv"), "1 thread vs 2");
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let o = sweep(tmp.path(), &format!("s{k}"), &["--shard", &shard]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(read(tmp.path(), &format!("s{k}/sweep.csv")).lines().count(), 3, "shard {k}: header and 2 runs");
    }
    let o = run(&["merge", "s1", "s2", "s3", "--out", "merged", "-q"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(tmp.path(), "merged/sweep.csv"), one, "sharded and merged vs whole");
    for (shards, says) in [(vec!["s1", "s3"], "shard 2/3 is missing"), (vec!["s1", "s2", "s2", "s3"], "given 2 times")]
    {
        let mut args = vec!["merge"];
        args.extend(shards);
        args.extend(["--out", "bad"]);
        assert_refused(&args, tmp.path(), says, "bad");
    }
}

/// A run that cannot run is a row with its error; the others go on.
#[test]
fn a_failed_run_is_a_row() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("brake-step.toml");
    let o = run(
        &["sweep", ex.to_str().unwrap(), "--vary", "valve.spring_rate_n_m=-5,100", "--out", "sw", "-q"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let mut r = csv_rows(&read(tmp.path(), "sw/sweep.csv"));
    let header = r.remove(0);
    let (status, error) = (header.len() - 2, header.len() - 1);
    assert_eq!(r[0][status], "error");
    assert!(r[0][error].contains("valve.spring_rate_n_m"), "{}", r[0][error]);
    assert_eq!(r[1][status], "ok");
    assert!(r[1][error].is_empty());
}

/// Splits CSV text into fields, honouring quotes (an error message may hold commas).
fn csv_rows(text: &str) -> Vec<Vec<String>> {
    let mut rows = vec![];
    for line in text.lines() {
        let (mut row, mut cur, mut quoted) = (vec![], String::new(), false);
        for c in line.chars() {
            match c {
                '"' => quoted = !quoted,
                ',' if !quoted => row.push(std::mem::take(&mut cur)),
                c => cur.push(c),
            }
        }
        row.push(cur);
        rows.push(row);
    }
    rows
}

/// Bad input is refused with the flag named, exit code 2, nothing written.
#[test]
fn bad_sweep_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("brake-step.toml");
    for (args, says) in [
        (vec!["--vary", "valve.sprin_rate=1:2:3"], "unknown key `valve.sprin_rate`"),
        (vec!["--vary", "valve.spring_rate_n_m=50:500:0"], "the count must be at least 1"),
        (vec!["--vary", "valve.spring_rate_n_m=50:500:3", "--shard", "5/4"], "--shard 5/4: expected 1 ≤ K ≤ N"),
        (
            vec!["--vary", "valve.spring_rate_n_m=1,2", "--vary", "vehicle.mass_kg=1,2,3", "--zip"],
            "--zip needs as many values",
        ),
    ] {
        let mut all = vec!["sweep", ex.to_str().unwrap(), "--out", "x"];
        all.extend(args);
        assert_refused(&all, tmp.path(), says, "x");
    }
}

/// `--keep-series` keeps each run's time series: the file `simulate` writes for that point.
#[test]
fn kept_series_are_the_simulate_files() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("valve-step.toml");
    let o = run(
        &[
            "sweep",
            ex.to_str().unwrap(),
            "--vary",
            "valve.spring_rate_n_m=50,120",
            "--keep-series",
            "--out",
            "sw",
            "-q",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(
        &["simulate", ex.to_str().unwrap(), "--set", "valve.spring_rate_n_m=120", "--out", "one", "--no-plot", "-q"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(tmp.path(), "sw/runs/run-000001.csv"), read(tmp.path(), "one/timeseries.csv"));
    assert!(tmp.path().join("sw/runs/run-000000.csv").is_file());
}

/// A sweep over the set speed says that every run starts at the base's initial speed (and how
/// to start each at its set speed); varying the initial speed with it silences that. An unknown
/// key suggests the nearest.
#[test]
fn a_set_speed_sweep_says_where_its_runs_start() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let ex = ex.to_str().unwrap();
    let short = ["--set", "simulation.duration_s=5", "-q"];
    let o =
        run(&[&["sweep", ex, "--vary", "control.set_speed_km_h=40,60", "--out", "a"][..], &short].concat(), tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("every run starts at the base's initial speed, 50 km/h"), "{}", stderr(&o));
    let o = run(
        &[
            &[
                "sweep",
                ex,
                "--vary",
                "control.set_speed_km_h=40,60",
                "--vary",
                "initial.speed_km_h=40,60",
                "--zip",
                "--out",
                "b",
            ][..],
            &short,
        ]
        .concat(),
        tmp.path(),
    );
    assert!(o.status.success() && !stderr(&o).contains("starts at"), "{}", stderr(&o));
    let o = run(&["sweep", ex, "--vary", "vehicle.mas_kg=1,2", "--out", "c"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean `vehicle.mass_kg`?"), "{}", stderr(&o));
}

//! Output folders end to end: a user's files are never touched, a killed run leaves the
//! previous results whole, concurrent runs into one folder leave one whole result.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, examples, run, stderr};

/// Every file below `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.strip_prefix(dir).unwrap().to_path_buf(), fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn partials(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".old-"))
        .collect()
}

#[test]
fn every_example_refuses_a_folder_holding_a_users_file() {
    let tmp = tempfile::tempdir().unwrap();
    let mine = tmp.path().join("mine");
    fs::create_dir(&mine).unwrap();
    fs::write(mine.join("report.docx"), "my report").unwrap();
    let mut n = 0;
    for e in fs::read_dir(examples()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let o = run(&["simulate", p.to_str().unwrap(), "--out", "mine", "-q"], tmp.path());
            assert_eq!(o.status.code(), Some(2), "{}: {}", p.display(), stderr(&o));
            assert!(stderr(&o).contains("holds files not written by retarder (report.docx)"), "{}", stderr(&o));
            n += 1;
        }
    }
    assert!(n >= 5, "found {n} examples");
    assert_eq!(fs::read_to_string(mine.join("report.docx")).unwrap(), "my report");
    assert_eq!(fs::read_dir(&mine).unwrap().count(), 1);
    assert_eq!(fs::read_dir(tmp.path()).unwrap().count(), 1, "nothing else written");
}

#[test]
fn the_current_folder_and_a_folder_holding_the_scenario_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    fs::copy(examples().join("paper-bus-descent.toml"), tmp.path().join("scenario.toml")).unwrap();
    let o = run(&["simulate", "scenario.toml", "--out", ".", "-q"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--out . holds files not written by retarder (scenario.toml)"), "{}", stderr(&o));
    // The scenario inside a result folder of ours: still refused.
    let o = run(&["simulate", "scenario.toml", "--out", "res", "-q", "--no-plot"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    fs::rename(tmp.path().join("scenario.toml"), tmp.path().join("res/scenario.toml")).unwrap();
    let o = run(&["simulate", "res/scenario.toml", "--out", "res", "-q"], tmp.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds"), "{}", stderr(&o));
    assert!(tmp.path().join("res/scenario.toml").is_file());
    // The tool commands check too.
    fs::create_dir(tmp.path().join("u")).unwrap();
    fs::write(tmp.path().join("u/x.txt"), "x").unwrap();
    for args in [
        vec!["static", "--out", "u"],
        vec!["valve-curve", "--out", "u"],
        vec!["linearize", "--paper-set", "--out", "u"],
        vec!["study", "paper-fig-2.6", "--out", "u"],
    ] {
        let o = run(&args, tmp.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert_eq!(fs::read_to_string(tmp.path().join("u/x.txt")).unwrap(), "x");
    }
}

/// A folder that cannot be made (a file stands where its parent would be; as root, permissions
/// would not stop it) is bad input: exit code 2, the user's folder named (not a staging path),
/// nothing run or written; so for the tool commands. Without write permission on the parent
/// (only testable as a user other than root) likewise.
#[test]
fn an_output_folder_that_cannot_be_written_is_refused_with_its_name() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(tmp.path().join("notes"), "mine").unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let mut cases = vec![
        vec!["simulate".to_string(), ex.display().to_string(), "--out".into(), "notes/res".into(), "-q".into()],
        vec!["static".into(), "--out".into(), "notes/st".into()],
        vec!["study".into(), "paper-fig-2.6".into(), "--out".into(), "notes/fig".into()],
    ];
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::create_dir(tmp.path().join("ro")).unwrap();
        fs::set_permissions(tmp.path().join("ro"), fs::Permissions::from_mode(0o555)).unwrap();
        // Root writes anyway: the case only says something for other users.
        if fs::create_dir(tmp.path().join("ro/probe")).is_err() {
            cases.push(vec!["simulate".into(), ex.display().to_string(), "--out".into(), "ro/res".into(), "-q".into()]);
        }
    }
    for args in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args, tmp.path());
        let err = stderr(&o);
        let dir = args[args.iter().position(|a| *a == "--out").unwrap() + 1];
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&format!("--out {dir} cannot be written")), "{args:?}: {err}");
        assert!(!err.contains(".partial-") && !err.contains(".probe-"), "{args:?}: {err}");
    }
    assert_eq!(fs::read_to_string(tmp.path().join("notes")).unwrap(), "mine");
    let left: Vec<_> = fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.len() <= 2, "{left:?}");
}

/// A scenario that runs long enough in a debug build to be interrupted while writing.
fn long_scenario(dir: &Path) -> PathBuf {
    let p = dir.join("long.toml");
    fs::write(&p, "[control]\nfilling = 0.5\n[route]\ngrade_percent = -1.2\n[simulation]\nduration_s = 300000\n")
        .unwrap();
    p
}

fn wait_for_partial(dir: &Path, child: &mut std::process::Child) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(120) {
        if !partials(dir).is_empty() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    false
}

#[cfg(unix)]
fn signal(child: &std::process::Child, sig: &str) {
    let ok = Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap().success();
    assert!(ok);
}

#[cfg(unix)]
#[test]
fn a_run_killed_while_writing_leaves_the_previous_results_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = long_scenario(tmp.path());
    let sc = sc.to_str().unwrap();
    let o = run(&["simulate", sc, "--out", "res", "-q", "--no-plot", "--set", "simulation.duration_s=100"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&tmp.path().join("res"));
    let mut interrupted = 0;
    // SIGTERM while the new results are being written: exit 130, partial folder removed.
    for sig in ["-TERM", "-INT"] {
        let mut child = bin()
            .args(["simulate", sc, "--out", "res", "-q", "--no-plot"])
            .current_dir(tmp.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        if wait_for_partial(tmp.path(), &mut child) {
            signal(&child, sig);
            let out = child.wait_with_output().unwrap();
            // Either the signal arrived while writing (130), or the run had just committed.
            if out.status.code() == Some(130) {
                interrupted += 1;
                assert_eq!(snapshot(&tmp.path().join("res")), before, "{sig}: previous results changed");
                assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
            }
            assert!(partials(tmp.path()).is_empty(), "{sig}: left {:?}", partials(tmp.path()));
        } else {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
    // SIGKILL cannot be caught: the partial folder stays until the next run into `res`.
    let mut child =
        bin().args(["simulate", sc, "--out", "res", "-q", "--no-plot"]).current_dir(tmp.path()).spawn().unwrap();
    if wait_for_partial(tmp.path(), &mut child) {
        signal(&child, "-KILL");
        let status = child.wait().unwrap();
        if status.code().is_none() {
            interrupted += 1;
            assert_eq!(snapshot(&tmp.path().join("res")), before, "previous results changed");
            assert!(!partials(tmp.path()).is_empty());
        }
    }
    // The writing takes long enough that the signals land while it goes on.
    assert!(interrupted >= 2, "only {interrupted} of 3 signals arrived while writing");
    let o = run(&["simulate", sc, "--out", "res", "-q", "--no-plot", "--set", "simulation.duration_s=50"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(partials(tmp.path()).is_empty(), "left {:?}", partials(tmp.path()));
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(tmp.path().join("res/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["end_time_s"], 50.0);
}

#[test]
fn concurrent_runs_into_one_folder_leave_one_whole_result() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let ex = ex.to_str().unwrap();
    let durations = ["60", "90", "120", "150"];
    let children: Vec<_> = durations
        .iter()
        .map(|d| {
            bin()
                .args([
                    "simulate",
                    ex,
                    "--out",
                    "res",
                    "-q",
                    "--no-plot",
                    "--set",
                    &format!("simulation.duration_s={d}"),
                ])
                .current_dir(tmp.path())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // One run's files, all of them: the summary's end time is the series' last time and the
    // scenario's duration.
    let res = tmp.path().join("res");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(res.join("summary.json")).unwrap()).unwrap();
    let scenario: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(res.join("scenario.json")).unwrap()).unwrap();
    let csv = fs::read_to_string(res.join("timeseries.csv")).unwrap();
    let last_t: f64 = csv.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
    let end = summary["end_time_s"].as_f64().unwrap();
    assert_eq!(last_t, end);
    assert_eq!(scenario["simulation"]["duration_s"].as_f64().unwrap(), end);
    assert!(partials(tmp.path()).is_empty(), "left {:?}", partials(tmp.path()));
}

/// The README's table of exit codes is what the program does: 0, 1 (results that cannot be
/// written), 2 (bad input), 130 (interrupted: see the kill test above).
#[test]
fn exit_codes_are_the_documented_ones() {
    let readme = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md")).unwrap();
    let section = readme.split("## Exit codes").nth(1).expect("README has an exit-code table");
    let codes: Vec<u8> = section
        .lines()
        .skip_while(|l| !l.starts_with("| code"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').next().unwrap().trim().parse().unwrap())
        .collect();
    assert_eq!(codes, vec![0, 1, 2, 130]);
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("paper-bus-descent.toml");
    let ex = ex.to_str().unwrap();
    let short = ["--set", "simulation.duration_s=10", "-q", "--no-plot"];
    let with = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = vec!["simulate".into(), ex.into()];
        v.extend(extra.iter().map(|s| s.to_string()));
        v.extend(short.iter().map(|s| s.to_string()));
        v
    };
    let code = |args: Vec<String>| bin().args(&args).current_dir(tmp.path()).output().unwrap().status.code();
    assert_eq!(code(with(&["--out", "ok"])), Some(0));
    // An output folder that cannot be made (its parent is a file) is refused like bad input.
    fs::write(tmp.path().join("plain"), "x").unwrap();
    assert_eq!(code(with(&["--out", "plain/res"])), Some(2));
    // The results cannot be made: the FMU's library is missing.
    let fmu = bin()
        .args(["fmu", &examples().join("brake-step.toml").display().to_string(), "--out", "b.fmu"])
        .env("RETARDER_FMU_LIBRARY", tmp.path().join("no-such-library.so"))
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert_eq!(fmu.status.code(), Some(1), "{}", String::from_utf8_lossy(&fmu.stderr));
    assert_eq!(code(with(&["--out", "bad", "--set", "vehicle.mass_kg=1e308"])), Some(2));
    assert_eq!(code(vec!["simulate".into(), "--no-such-flag".into()]), Some(2));
    assert!(!tmp.path().join("bad").exists());
}

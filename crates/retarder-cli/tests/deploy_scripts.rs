//! The cluster scripts of `deploy/` do what docs/cluster.md says: run as SLURM array tasks or
//! Kubernetes Indexed Job pods would run them (the scheduler's variables set by hand here),
//! their slices merge into the table an unsharded sweep writes.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::examples;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_retarder"))
}

/// The unsharded sweep of the same keys, for comparison.
fn whole(tmp: &Path, vary: &[&str]) -> String {
    let mut args = vec!["sweep".to_string(), examples().join("brake-step.toml").display().to_string()];
    args.extend(vary.iter().map(|s| s.to_string()));
    args.extend(["--out".into(), tmp.join("whole").display().to_string(), "-q".into()]);
    let o = Command::new(bin()).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(tmp.join("whole/sweep.csv")).unwrap()
}

fn ok(o: std::process::Output, what: &str) {
    assert!(o.status.success(), "{what}: {}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
}

#[test]
fn slurm_array_tasks_and_merge_give_the_whole_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let vary = ["--vary", "valve.spring_rate_n_m=50:500:4", "--vary", "valve.port_shape=circular,rectangular"];
    let shards = tmp.path().join("shards");
    let n = 3;
    for k in 1..=n {
        let o = Command::new("bash")
            .arg(repo().join("deploy/slurm/sweep.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", n.to_string())
            .env("SLURM_CPUS_PER_TASK", "1")
            .env("SCENARIO", examples().join("brake-step.toml"))
            .env("VARY", vary.join(" "))
            .env("SHARDS", &shards)
            .env("RETARDER", bin())
            .output()
            .unwrap();
        ok(o, &format!("array task {k}"));
    }
    let out = tmp.path().join("sweep");
    let o = Command::new("bash")
        .arg(repo().join("deploy/slurm/merge.sbatch"))
        .env("SHARDS", &shards)
        .env("OUT", &out)
        .env("RETARDER", bin())
        .output()
        .unwrap();
    ok(o, "merge");
    assert_eq!(std::fs::read_to_string(out.join("sweep.csv")).unwrap(), whole(tmp.path(), &vary));
}

/// The folded shell command of a Job's container (`- >-` block), with the image's paths put
/// where this test keeps them.
fn job_command(yaml: &str, scenarios: &Path, data: &Path) -> String {
    let mut lines = yaml.lines().skip_while(|l| !l.trim_start().starts_with("- sh")).skip(2);
    let first = lines.next().unwrap().trim();
    let cmd = if first == "- >-" {
        lines
            .take_while(|l| !l.trim().is_empty() && !l.trim_start().ends_with(':'))
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(" ")
    } else {
        first.trim_start_matches("- ").to_string()
    };
    cmd.replace("/scenarios", &scenarios.display().to_string()).replace("/data", &data.display().to_string())
}

#[test]
fn kubernetes_indexed_job_pods_and_merge_give_the_whole_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep_yaml = std::fs::read_to_string(repo().join("deploy/kubernetes/sweep-job.yaml")).unwrap();
    let merge_yaml = std::fs::read_to_string(repo().join("deploy/kubernetes/merge-job.yaml")).unwrap();
    let completions: usize = sweep_yaml
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions:"))
        .and_then(|v| v.trim().parse().ok())
        .expect("completions");
    let data = tmp.path().join("data");
    let path = format!("{}:{}", bin().parent().unwrap().display(), std::env::var("PATH").unwrap_or_default());
    let cmd = job_command(&sweep_yaml, &examples(), &data);
    assert!(cmd.contains("--shard") && cmd.contains("JOB_COMPLETION_INDEX"), "{cmd}");
    for i in 0..completions {
        let o = Command::new("sh")
            .args(["-c", &cmd])
            .env("JOB_COMPLETION_INDEX", i.to_string())
            .env("SHARDS", completions.to_string())
            .env("PATH", &path)
            .output()
            .unwrap();
        ok(o, &format!("pod {i}"));
    }
    let o = Command::new("sh")
        .args(["-c", &job_command(&merge_yaml, &examples(), &data)])
        .env("PATH", &path)
        .output()
        .unwrap();
    ok(o, "merge job");
    let vary = ["--vary", "valve.spring_rate_n_m=50:500:10", "--vary", "valve.port_shape=circular,rectangular"];
    assert_eq!(std::fs::read_to_string(data.join("sweep/sweep.csv")).unwrap(), whole(tmp.path(), &vary));
}

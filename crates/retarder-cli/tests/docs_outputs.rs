//! The outputs the docs show are the program's: each documented command is run and its
//! output compared with the docs' block line by line, the wall time and real-time factor (which
//! depend on the machine) masked. A change that moves a figure fails here until the docs show
//! it (`RETARDER_BLESS=1` rewrites the blocks; the wall times it writes are the test build's, so
//! put a release build's back by hand).

use std::path::{Path, PathBuf};

mod common;
use common::{run, stderr};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The text with every "0.004 s wall (166433× real time)" as "<wall>".
fn masked(text: &str) -> String {
    text.lines()
        .map(|l| match l.find(" s wall (") {
            Some(i) => {
                let start = l[..i].rfind(' ').map_or(0, |s| s + 1);
                let end = l[i..].find(')').map_or(l.len(), |e| i + e + 1);
                format!("{}<wall>{}", &l[..start], &l[end..])
            }
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The ```text block that follows `after` in `doc`, and where it is.
fn block(doc: &str, after: &str) -> (usize, usize) {
    let at = doc.find(after).unwrap_or_else(|| panic!("{after:?} not in the docs"));
    let start = doc[at..].find("```text\n").expect("a text block") + at + "```text\n".len();
    let end = doc[start..].find("```").expect("its end") + start;
    (start, end)
}

/// Runs `args` (from the repository's root) and compares its output (stdout, without the
/// `wrote …` line) with the block after `after` in `file`.
fn check(file: &str, after: &str, args: &[&str], keep: impl Fn(&str) -> bool) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", out.to_str().unwrap()]);
    let o = run(&all, &root());
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    let printed: String = String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| !l.trim_start().starts_with("wrote ") && keep(l))
        .map(|l| format!("{l}\n"))
        .collect();
    let path = root().join(file);
    let doc = std::fs::read_to_string(&path).unwrap();
    let (s, e) = block(&doc, after);
    if masked(&doc[s..e]) != masked(&printed) {
        if std::env::var("RETARDER_BLESS").is_ok_and(|v| v == "1") {
            std::fs::write(&path, format!("{}{printed}{}", &doc[..s], &doc[e..])).unwrap();
        } else {
            panic!(
                "{file}: the block after {after:?} is not what `retarder {}` prints (RETARDER_BLESS=1 rewrites it):\n--- docs\n{}\n--- program\n{}",
                args.join(" "),
                &doc[s..e],
                printed
            );
        }
    }
}

#[test]
fn the_readmes_outputs_are_the_programs() {
    check("README.md", "## The two commands", &["simulate", "examples/paper-bus-descent.toml", "--no-plot"], |_| true);
    check("README.md", "## The whole chain", &["simulate", "examples/coach-full-pass.toml", "--no-plot"], |_| true);
}

#[test]
fn the_identification_guides_output_is_the_programs() {
    check(
        "docs/identify.md",
        "--fit valve.discharge_coefficient,valve.viscous_friction_n_s_m",
        &[
            "identify",
            "examples/valve-step.toml",
            "--data",
            "examples/valve-measured.csv",
            "--fit",
            "valve.discharge_coefficient,valve.viscous_friction_n_s_m",
        ],
        |l| l.starts_with("  "),
    );
}

#[test]
fn masking_hides_only_the_wall_time() {
    assert_eq!(masked("a; 6699 steps; 0.004 s wall (166433× real time)"), "a; 6699 steps; <wall>");
    assert_eq!(masked("x 1.2 s"), "x 1.2 s");
}

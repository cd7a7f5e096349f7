//! The architecture's rules (docs/architecture.md), checked on the sources: the core's
//! top-level modules import each other without a cycle, no component reaches into the
//! scenario, and no crate but the FMI boundary (`retarder-fmu`) has `unsafe`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src is readable") {
        let p = e.expect("an entry").path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The file's code outside its unit tests and comments.
fn code(path: &Path) -> String {
    let s = std::fs::read_to_string(path).expect("a source file");
    let s = match s.find("#[cfg(test)]\nmod tests") {
        Some(i) => &s[..i],
        None => &s[..],
    };
    s.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// Each top-level module and the top-level modules it names.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// Each top-level module of the core and the top-level modules its code names (`crate::x`),
/// with every file's code (path under src, text).
fn graph() -> (Graph, Vec<(String, String)>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    sources(&src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut texts = vec![];
    for f in files {
        let rel = f.strip_prefix(&src).expect("under src");
        let top = rel
            .components()
            .next()
            .expect("a component")
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        let text = code(&f);
        let deps = g.entry(top.clone()).or_default();
        for (i, _) in text.match_indices("crate::") {
            let name: String = text[i + 7..].chars().take_while(|c| c.is_ascii_lowercase() || *c == '_').collect();
            if !name.is_empty() && name != top && name != "named_state" {
                deps.insert(name);
            }
        }
        texts.push((rel.to_string_lossy().into_owned(), text));
    }
    (g, texts)
}

#[test]
fn the_core_modules_import_each_other_without_a_cycle() {
    let (g, _) = graph();
    for start in g.keys() {
        // Depth-first from each module: reaching it again is a cycle; report its path.
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((m, path)) = stack.pop() {
            for d in g.get(&m).into_iter().flatten() {
                assert!(d != start, "an import cycle: {} → {d}", path.join(" → "));
                if seen.insert(d.clone()) {
                    let mut p = path.clone();
                    p.push(d.clone());
                    stack.push((d.clone(), p));
                }
            }
        }
    }
    // The components depend on no part of the input layer.
    for c in ["vehicle", "pneumatics", "oil", "retarder", "thermal", "control", "route", "solver"] {
        let deps = &g[c];
        for layer in ["scenario", "params", "sim"] {
            assert!(!deps.contains(layer), "the component module {c} imports {layer}: {deps:?}");
        }
    }
}

#[test]
fn no_component_reaches_into_the_scenario_and_the_core_has_no_unsafe() {
    let (_, texts) = graph();
    for (file, text) in &texts {
        let component =
            !["scenario.rs", "params/", "sim/", "linear/", "capability/", "wss.rs"].iter().any(|p| file.starts_with(p));
        if component {
            assert!(!text.contains("Scenario"), "{file} names the Scenario outside its tests");
        }
        assert!(
            !text.replace("#![forbid(unsafe_code)]", "").contains("unsafe"),
            "{file} has unsafe code (only the FMI boundary may)"
        );
    }
}

/// `unsafe` only at the FMI boundary: the command line and the result writer reach the OS
/// through safe wrappers (rustix), the core has none.
#[test]
fn unsafe_code_only_in_the_fmi_boundary() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut checked = 0;
    for krate in ["retarder-core", "retarder-io", "retarder-cli", "retarder-plot", "retarder-studies", "../python"] {
        let mut files = vec![];
        sources(&crates.join(krate).join("src"), &mut files);
        for f in files {
            assert!(
                !code(&f).replace("#![forbid(unsafe_code)]", "").contains("unsafe"),
                "{} has unsafe code (only the FMI boundary may)",
                f.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} source files found: the crate layout moved");
}

/// `Checked` exists only after the check: an invalid scenario gets its issues instead, and the
/// entry points that take a bare scenario refuse it with the same ones.
#[test]
fn a_checked_scenario_exists_only_after_the_check() {
    use retarder_core::scenario::Scenario;
    let mut sc = Scenario::default();
    assert_eq!(sc.checked().expect("the defaults are valid").vehicle.mass_kg, sc.vehicle.mass_kg);
    sc.vehicle.mass_kg = -1.0;
    let issues = sc.checked().expect_err("a negative mass is refused");
    assert!(issues.iter().any(|i| i.to_string().contains("vehicle.mass_kg")), "{issues:?}");
    match retarder_core::sim::run_level(&sc, &mut |_| {}) {
        Err(retarder_core::sim::SimError::Invalid(v)) => assert_eq!(v, issues),
        other => panic!("expected the same issues, got {other:?}"),
    }
}

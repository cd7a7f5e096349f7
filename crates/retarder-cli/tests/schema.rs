//! summary.json has a schema: generated from the types, checked in under docs/schema/, every
//! key documented, and the summaries of all examples valid against it with no key left out.
//! `RETARDER_BLESS=1 cargo test -p retarder-cli --test schema` rewrites the checked-in files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn schema(name: &str) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_retarder")).args(["schema", name]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// Resolves `#/$defs/X`.
fn deref<'a>(root: &'a Value, s: &'a Value) -> &'a Value {
    match s.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.trim_start_matches("#/$defs/");
            deref(root, &root["$defs"][name])
        }
        None => s,
    }
}

fn type_ok(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "integer" => v.as_i64().is_some() || v.as_u64().is_some(),
        "number" => v.is_number(),
        "string" => v.is_string(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        _ => false,
    }
}

/// Validates `v` against schema `s` (the subset schemars emits), strictly: an object may hold
/// only the properties its schema names. Returns the first problem.
fn validate(root: &Value, s: &Value, v: &Value, path: &str) -> Result<(), String> {
    let s = deref(root, s);
    for key in ["anyOf", "oneOf"] {
        if let Some(alts) = s.get(key).and_then(Value::as_array) {
            let errs: Vec<String> = alts.iter().filter_map(|a| validate(root, a, v, path).err()).collect();
            if errs.len() == alts.len() {
                return Err(format!("{path}: matches none of {key}: {}", errs.join(" | ")));
            }
            if s.get("properties").is_none() && s.get("type").is_none() {
                return Ok(());
            }
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            return Err(format!("{path}: expected {c}, got {v}"));
        }
    }
    if let Some(e) = s.get("enum").and_then(Value::as_array) {
        if !e.contains(v) {
            return Err(format!("{path}: {v} is not one of {e:?}"));
        }
    }
    match s.get("type") {
        Some(Value::String(t)) if !type_ok(t, v) => return Err(format!("{path}: expected {t}, got {v}")),
        Some(Value::Array(ts)) if !ts.iter().any(|t| type_ok(t.as_str().unwrap_or(""), v)) => {
            return Err(format!("{path}: expected one of {ts:?}, got {v}"))
        }
        _ => {}
    }
    if let (Some(props), Some(obj)) = (s.get("properties").and_then(Value::as_object), v.as_object()) {
        for req in s.get("required").and_then(Value::as_array).into_iter().flatten() {
            let r = req.as_str().unwrap_or("");
            if !obj.contains_key(r) {
                return Err(format!("{path}: missing {r}"));
            }
        }
        for (k, x) in obj {
            match props.get(k) {
                Some(ps) => validate(root, ps, x, &format!("{path}.{k}"))?,
                None => return Err(format!("{path}: key `{k}` is not in the schema")),
            }
        }
    }
    if let (Some(items), Some(arr)) = (s.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            validate(root, items, x, &format!("{path}[{i}]"))?;
        }
    }
    if let (Some(prefix), Some(arr)) = (s.get("prefixItems").and_then(Value::as_array), v.as_array()) {
        for (i, (ps, x)) in prefix.iter().zip(arr).enumerate() {
            validate(root, ps, x, &format!("{path}[{i}]"))?;
        }
    }
    Ok(())
}

/// Every property of every object in the schema has a description.
fn undocumented(root: &Value, s: &Value, path: &str, out: &mut Vec<String>) {
    if let Some(props) = s.get("properties").and_then(Value::as_object) {
        for (k, p) in props {
            let described = p.get("description").and_then(Value::as_str).is_some_and(|d| !d.trim().is_empty());
            if !described {
                out.push(format!("{path}.{k}"));
            }
            undocumented(root, deref(root, p), &format!("{path}.{k}"), out);
        }
    }
    for key in ["anyOf", "oneOf"] {
        for a in s.get(key).and_then(Value::as_array).into_iter().flatten() {
            undocumented(root, deref(root, a), path, out);
        }
    }
    if let Some(defs) = s.get("$defs").and_then(Value::as_object) {
        for (k, d) in defs {
            undocumented(root, d, &format!("$defs.{k}"), out);
        }
    }
}

#[test]
fn the_checked_in_schemas_are_the_generated_ones_and_document_every_key() {
    let help = String::from_utf8_lossy(
        &Command::new(env!("CARGO_BIN_EXE_retarder")).args(["schema", "--help"]).output().unwrap().stdout,
    )
    .to_string();
    let outputs = std::fs::read_to_string(root().join("docs/outputs.md")).unwrap();
    for name in ["summary-vehicle", "summary-valve", "summary-full"] {
        // Each is named where a user looks for it: `schema --help` and docs/outputs.md.
        assert!(help.contains(name), "schema --help omits {name}: {help}");
        assert!(outputs.contains(&format!("docs/schema/{name}.schema.json")), "docs/outputs.md omits {name}");
        let s = schema(name);
        let mut missing = vec![];
        undocumented(&s, &s, name, &mut missing);
        assert!(missing.is_empty(), "keys without a description: {missing:?}");
        let path = root().join(format!("docs/schema/{name}.schema.json"));
        let text = serde_json::to_string_pretty(&s).unwrap() + "\n";
        if std::env::var("RETARDER_BLESS").is_ok_and(|v| v == "1") {
            std::fs::write(&path, &text).unwrap();
        }
        let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            checked_in == text,
            "{} differs from `retarder schema {name}`; rerun with RETARDER_BLESS=1",
            path.display()
        );
    }
}

#[test]
fn every_examples_summary_validates_against_its_schema() {
    let tmp = tempfile::tempdir().unwrap();
    let (vehicle, valve, full) = (schema("summary-vehicle"), schema("summary-valve"), schema("summary-full"));
    let mut n = 0;
    for e in std::fs::read_dir(root().join("examples")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let out = tmp.path().join(p.file_stem().unwrap());
        let o = Command::new(env!("CARGO_BIN_EXE_retarder"))
            .args(["simulate", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q", "--no-plot"])
            .args(["--set", "simulation.duration_s=60"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        let s = match summary["level"].as_str() {
            Some("vehicle") => &vehicle,
            Some("full") => &full,
            _ => &valve,
        };
        validate(s, s, &summary, "summary").unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        n += 1;
    }
    assert!(n >= 5);
    // The validator is strict: an undocumented key is caught.
    let mut extra: Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("paper-bus-descent/summary.json")).unwrap())
            .unwrap();
    extra["undocumented"] = 1.into();
    assert!(validate(&vehicle, &vehicle, &extra, "summary").is_err());
}

/// The project documents itself: every relative link of the README and docs/ resolves inside
/// the repository, and none leads outside it.
#[test]
fn documentation_links_stay_inside_the_repository() {
    let mut pages = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            pages.push(p);
        }
    }
    for page in pages {
        let text = std::fs::read_to_string(&page).unwrap();
        assert!(!text.contains("shared/MODEL.md"), "{} refers to a file outside the project", page.display());
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let target = &rest[..rest.find(')').unwrap_or(rest.len())];
            assert!(!target.contains("://"), "{}: links outside the repository: {target}", page.display());
            let file = target.split('#').next().unwrap_or("");
            if file.is_empty() {
                continue;
            }
            let resolved = page.parent().unwrap().join(file);
            assert!(resolved.exists(), "{}: dead link {target}", page.display());
            let canon = std::fs::canonicalize(&resolved).unwrap();
            assert!(
                canon.starts_with(std::fs::canonicalize(root()).unwrap()),
                "{}: {target} leaves the repository",
                page.display()
            );
        }
    }
}

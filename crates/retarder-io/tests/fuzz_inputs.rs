//! Property tests of every reader of user input: scenario TOML, `--set`, CSV and GPX routes,
//! signal tables. Random and mutated inputs (truncation, byte flips, spliced tokens such as
//! `nan`, `inf`, `1e308`, deep nesting, long strings) must never panic and must end, in
//! bounded time, in either a checked scenario or an error that says where: a line and column,
//! a key path, or a `--set` argument.
//!
//! `RETARDER_FUZZ_CASES` sets the number of cases per property (default 1500 in CI; e.g.
//! `RETARDER_FUZZ_CASES=100000 cargo test --release -p retarder-io --test fuzz_inputs` for a
//! long run).

use proptest::prelude::*;
use retarder_io::routefile::{parse_csv, parse_gpx};
use retarder_io::{load_scenario_str, ScenarioError};
use std::path::Path;
use std::time::{Duration, Instant};

fn cases() -> u32 {
    std::env::var("RETARDER_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(1500)
}

fn config() -> ProptestConfig {
    ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() }
}

/// Longest any one input may take: a hang detector (cases take microseconds to milliseconds),
/// not a performance figure.
const HANG: Duration = Duration::from_secs(20);

fn examples() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
}

fn example_texts() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(examples())
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "toml").then(|| std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// Tokens that break parsers and validators when spliced in.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "[[",
    "]]",
    "=",
    ",",
    ".",
    "\n",
    "\r\n",
    "\t",
    "#",
    "\\",
    "\"\"\"",
    "0x7fffffffffffffff",
    "-9223372036854775808",
    "true",
    "1979-05-27T07:32:00Z",
    "é",
    "\u{0}",
    "ﾟ",
    "[vehicle]",
    "[route]",
    "file = \"/dev/null\"",
    "kind = \"table\"",
    "mass_kg = ",
    "level = \"full\"",
    "mode = \"current\"",
];

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    Flip(usize, u8),
    Insert(usize, usize),
    DeepNesting(usize, usize),
    LongString(usize, usize),
    HugeNumber(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(i, t)| Mutation::Insert(i, t)),
        (any::<usize>(), 1usize..400).prop_map(|(i, d)| Mutation::DeepNesting(i, d)),
        (any::<usize>(), 1usize..20_000).prop_map(|(i, n)| Mutation::LongString(i, n)),
        any::<usize>().prop_map(Mutation::HugeNumber),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let at = |i: usize, len: usize| if len == 0 { 0 } else { i % (len + 1) };
    match m {
        Mutation::Truncate(i) => {
            let n = at(*i, bytes.len());
            bytes.truncate(n);
        }
        Mutation::Flip(i, b) => {
            if !bytes.is_empty() {
                let n = *i % bytes.len();
                bytes[n] ^= b | 1;
            }
        }
        Mutation::Insert(i, t) => {
            let n = at(*i, bytes.len());
            bytes.splice(n..n, TOKENS[*t].bytes());
        }
        Mutation::DeepNesting(i, d) => {
            let n = at(*i, bytes.len());
            let s = format!("x = {}1{}\n", "[".repeat(*d), "]".repeat(*d));
            bytes.splice(n..n, s.bytes());
        }
        Mutation::LongString(i, len) => {
            let n = at(*i, bytes.len());
            let s = format!("name = \"{}\"\n", "a".repeat(*len));
            bytes.splice(n..n, s.bytes());
        }
        Mutation::HugeNumber(i) => {
            // Replace the first digit at or after i with 1e308.
            if let Some(p) = (0..bytes.len()).map(|k| (k + i) % bytes.len()).find(|&k| bytes[k].is_ascii_digit()) {
                bytes.splice(p..p + 1, b"1e308".iter().copied());
            }
        }
    }
}

/// The property every reader's outcome must have.
fn check_outcome(r: &Result<retarder_io::Loaded, ScenarioError>, started: Instant) -> Result<(), TestCaseError> {
    prop_assert!(started.elapsed() < HANG, "took {:?}", started.elapsed());
    match r {
        Ok(l) => {
            // A checked scenario: the things the models divide by are positive and finite.
            let sc = &l.scenario;
            prop_assert!(sc.vehicle.mass_kg.is_finite() && sc.vehicle.mass_kg > 0.0);
            prop_assert!(sc.simulation.duration_s > 0.0 && sc.simulation.output_interval_s > 0.0);
            prop_assert!(sc.initial.speed_m_s.is_finite());
        }
        Err(ScenarioError::Syntax { line, col, .. }) => prop_assert!(*line >= 1 && *col >= 1),
        Err(ScenarioError::NotUtf8 { line, col, .. }) => prop_assert!(*line >= 1 && *col >= 1),
        Err(ScenarioError::Override { message, .. }) => prop_assert!(!message.is_empty()),
        Err(ScenarioError::Invalid(errs)) => {
            prop_assert!(!errs.is_empty());
            for e in errs {
                prop_assert!(!e.key.is_empty(), "an error without a key: {e}");
                prop_assert!(!e.message.is_empty());
            }
        }
        Err(ScenarioError::Io { .. }) => {}
    }
    Ok(())
}

/// Loads bytes as a scenario file would be: UTF-8 first (with its position), then TOML.
fn load_bytes(bytes: Vec<u8>, sets: &[String]) -> Result<retarder_io::Loaded, ScenarioError> {
    let text = retarder_io::text::decode(bytes).map_err(|e| match e {
        retarder_io::text::TextError::NotUtf8 { offset, line, col } => {
            ScenarioError::NotUtf8 { path: "fuzz.toml".into(), offset, line, col }
        }
        retarder_io::text::TextError::Io(source) => ScenarioError::Io { path: "fuzz.toml".into(), source },
    })?;
    load_scenario_str(&text, "fuzz.toml", "fuzz", examples(), sets)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_examples_never_panic(which in 0usize..5, muts in prop::collection::vec(mutation(), 1..6)) {
        let texts = example_texts();
        let mut bytes = texts[which % texts.len()].clone().into_bytes();
        for m in &muts {
            apply(&mut bytes, m);
        }
        let t0 = Instant::now();
        let r = load_bytes(bytes, &[]);
        check_outcome(&r, t0)?;
    }

    #[test]
    fn random_text_never_panics(s in "\\PC{0,300}") {
        let t0 = Instant::now();
        let r = load_scenario_str(&s, "fuzz.toml", "fuzz", examples(), &[]);
        check_outcome(&r, t0)?;
    }

    #[test]
    fn random_overrides_never_panic(
        key in prop_oneof![
            Just("vehicle.mass_kg".to_string()), Just("control.filling".to_string()),
            Just("route.segments".to_string()), Just("control.current_a".to_string()),
            Just("route.file".to_string()), Just("simulation.duration_s".to_string()),
            Just("model.level".to_string()), Just("control".to_string()),
            "[a-z_]{1,12}(\\.[a-z_]{1,12}){0,4}", "\\PC{0,20}",
        ],
        value in prop_oneof![
            Just("nan".to_string()), Just("inf".to_string()), Just("1e308".to_string()),
            Just("[1, 2, \"x\"]".to_string()), Just("{ kind = \"step\", time_s = nan }".to_string()),
            Just("\"../../../../etc/passwd\"".to_string()), "-?[0-9]{1,30}(\\.[0-9]{0,10})?(e-?[0-9]{1,4})?",
            "\\PC{0,40}",
        ],
        base in 0usize..5,
    ) {
        let texts = example_texts();
        let sets = vec![format!("{key}={value}")];
        let t0 = Instant::now();
        let r = load_bytes(texts[base % texts.len()].clone().into_bytes(), &sets);
        check_outcome(&r, t0)?;
    }

    #[test]
    fn random_signals_never_panic(
        target in prop_oneof![Just("filling"), Just("current_a")],
        kind in prop_oneof![Just("step"), Just("ramp"), Just("sine"), Just("table"), Just("constant"), Just("bogus")],
        a in prop_oneof![Just("nan".to_string()), Just("-inf".to_string()), Just("1e308".to_string()), (-1e3f64..1e3).prop_map(|x| x.to_string())],
        b in (-10f64..10.0).prop_map(|x| x.to_string()),
        n in 0usize..50,
        hold in any::<bool>(),
    ) {
        let level = if target == "current_a" { "[model]\nlevel = \"valve\"\n" } else { "" };
        let mode = if target == "current_a" { "mode = \"current\"\n" } else { "" };
        let times: Vec<String> = (0..n).map(|i| format!("{}", i as f64 * 0.5)).collect();
        let values: Vec<String> = (0..n).map(|i| if i == n / 2 { a.clone() } else { b.clone() }).collect();
        let body = match kind {
            "step" => format!("{{ kind = \"step\", time_s = {b}, before = {a}, after = {b} }}"),
            "ramp" => format!("{{ kind = \"ramp\", start_s = {a}, end_s = {b}, from = 0, to = 1 }}"),
            "sine" => format!("{{ kind = \"sine\", offset = {b}, amplitude = {a}, omega_rad_s = {b} }}"),
            "table" => format!("{{ kind = \"table\", time_s = [{}], value = [{}], hold = {hold} }}", times.join(", "), values.join(", ")),
            "constant" => format!("{{ kind = \"constant\", value = {a} }}"),
            _ => format!("{{ kind = \"{kind}\", x = {a} }}"),
        };
        let text = format!("{level}[control]\n{mode}{target} = {body}\n");
        let t0 = Instant::now();
        let r = load_scenario_str(&text, "fuzz.toml", "fuzz", examples(), &[]);
        check_outcome(&r, t0)?;
        if let Ok(l) = &r {
            // An accepted signal stays within its documented range everywhere.
            let sig = match &l.scenario.control.mode {
                retarder_core::control::ControlMode::Filling { demand } => demand.clone(),
                retarder_core::control::ControlMode::Current { current } => current.clone(),
                _ => return Ok(()),
            };
            let (lo, hi) = sig.range();
            prop_assert!(lo.is_finite() && hi.is_finite() && lo >= 0.0);
        }
    }

    #[test]
    fn mutated_csv_routes_never_panic(muts in prop::collection::vec(mutation(), 1..5), rows in 2usize..60) {
        let full = std::fs::read_to_string(examples().join("routes/pass-descent.csv")).unwrap();
        let mut bytes: Vec<u8> = full.lines().take(rows + 2).collect::<Vec<_>>().join("\n").into_bytes();
        for m in &muts {
            apply(&mut bytes, m);
        }
        let t0 = Instant::now();
        if let Ok(text) = retarder_io::text::decode(bytes) {
            match parse_csv(&text) {
                Ok(p) => {
                    prop_assert!(p.points.len() >= 2 && p.points.len() == p.lines.len());
                    prop_assert!(p.points.windows(2).all(|w| w[1].distance_m > w[0].distance_m));
                    prop_assert!(p.points.iter().all(|q| q.value.is_finite() && q.distance_m.is_finite()));
                    prop_assert!(p.lines.iter().all(|&l| l >= 2));
                }
                Err(e) => prop_assert!(!e.message.is_empty()),
            }
        }
        prop_assert!(t0.elapsed() < HANG);
    }

    #[test]
    fn mutated_gpx_tracks_never_panic(muts in prop::collection::vec(mutation(), 1..5), points in 2usize..40) {
        let full = std::fs::read_to_string(examples().join("routes/valley-descent.gpx")).unwrap();
        let lines: Vec<&str> = full.lines().collect();
        // The header, some points, the closing tags.
        let mut text: Vec<&str> = lines[..5].to_vec();
        text.extend(lines.iter().skip(5).take(points));
        text.extend(&lines[lines.len() - 2..]);
        let mut bytes = text.join("\n").into_bytes();
        for m in &muts {
            apply(&mut bytes, m);
        }
        let t0 = Instant::now();
        if let Ok(text) = retarder_io::text::decode(bytes) {
            match parse_gpx(&text) {
                Ok(p) => {
                    prop_assert!(p.points.len() >= 2 && p.points.len() == p.lines.len());
                    prop_assert!(p.points.windows(2).all(|w| w[1].distance_m > w[0].distance_m));
                    prop_assert!(p.points.iter().all(|q| q.value.is_finite()));
                }
                Err(e) => prop_assert!(!e.message.is_empty()),
            }
        }
        prop_assert!(t0.elapsed() < HANG);
    }
}

/// A scenario file with a byte that is not UTF-8 is refused with its line, column and offset.
#[test]
fn non_utf8_scenario_reports_its_position() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.toml");
    std::fs::write(&p, b"[vehicle]\nmass_kg = 1\xff8000\n").unwrap();
    let e = retarder_io::load_scenario(&p, &[]).unwrap_err().to_string();
    assert!(e.ends_with("s.toml:2:12: not UTF-8 text (invalid byte at byte offset 21)"), "{e}");
    let r = dir.path().join("r.csv");
    std::fs::write(&r, b"distance_m,elevation_m\n0,100\n10,9\xe9\n").unwrap();
    std::fs::write(&p, "[route]\nfile = \"r.csv\"\n").unwrap();
    let e = retarder_io::load_scenario(&p, &[]).unwrap_err().to_string();
    assert!(e.contains("r.csv:3:5: not UTF-8 text (invalid byte at byte offset 33)"), "{e}");
}

//! docs/scenario.md's reference tables are the declarations: regenerated here and compared.
//! `RETARDER_BLESS=1 cargo test -p retarder-core --test docs_reference` rewrites them.

use retarder_core::params::doc::reference;

const BEGIN: &str = "<!-- BEGIN GENERATED: cargo test -p retarder-core --test docs_reference -->\n";
const END: &str = "<!-- END GENERATED -->";

#[test]
fn scenario_reference_matches_the_declarations() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenario.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) else {
        panic!("docs/scenario.md has no generated block");
    };
    let current = &text[b + BEGIN.len()..e];
    let wanted = reference();
    if current != wanted {
        if std::env::var("RETARDER_BLESS").is_ok_and(|v| v == "1") {
            let new = format!("{}{BEGIN}{wanted}{}", &text[..b], &text[e..]);
            std::fs::write(&path, new).unwrap();
        } else {
            panic!(
                "docs/scenario.md's reference differs from the declarations; run with RETARDER_BLESS=1 to regenerate"
            );
        }
    }
}

/// The names in backticks in `text` from the first `after` on, until a '.', ';' or '(' outside
/// the backticks ends the sentence (a span may hold several names, comma-separated).
fn listed(text: &str, after: &str) -> Vec<String> {
    let start = text.find(after).unwrap_or_else(|| panic!("{after:?} not in the docs")) + after.len();
    let (mut names, mut span, mut inside) = (vec![], String::new(), false);
    for ch in text[start..].chars() {
        match (ch, inside) {
            ('`', true) => {
                names.extend(span.split(',').map(|n| n.trim().to_string()).filter(|n| !n.is_empty()));
                span.clear();
                inside = false;
            }
            ('`', false) => inside = true,
            (c, true) => span.push(c),
            ('.' | ';' | '(', false) => break,
            _ => {}
        }
    }
    names
}

/// The column lists of docs/scenario.md and docs/chain.md are the program's columns, in order.
#[test]
fn the_documented_columns_are_the_written_ones() {
    use retarder_core::sim::{full_level, valve_level, vehicle_level};
    let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
    let scenario = std::fs::read_to_string(docs.join("scenario.md")).unwrap();
    let chain = std::fs::read_to_string(docs.join("chain.md")).unwrap();
    let strs = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(listed(&scenario, "one row per output time. Columns:"), strs(vehicle_level::COLUMNS));
    assert_eq!(listed(&scenario, "At the valve level: `timeseries.csv` has"), strs(valve_level::COLUMNS));
    assert_eq!(listed(&scenario, "The brake level adds"), strs(valve_level::BRAKE_COLUMNS));
    let extra: Vec<String> = full_level::EXTRA_COLUMNS
        .iter()
        .filter(|c| !valve_level::COLUMNS.contains(c) && !valve_level::BRAKE_COLUMNS.contains(c))
        .map(|s| s.to_string())
        .collect();
    assert_eq!(listed(&chain, "Time series (beyond the vehicle's and the brake's columns):"), extra);
}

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

//! The reference tables of docs/scenario.md, generated from the declarations.

use super::resolve::sections;
use super::table::{exclusive_groups, rules, warning_rules};
use std::fmt::Write;

/// Markdown: one table per section (key, default, range, unit, meaning), then the rules.
pub fn reference() -> String {
    let mut out = String::new();
    for (_, (section, ps)) in sections() {
        let title = if section.is_empty() { "top level".to_string() } else { format!("`[{section}]`") };
        let _ = writeln!(out, "### {title}\n");
        let _ = writeln!(out, "| key | default | range | unit | meaning |");
        let _ = writeln!(out, "|---|---|---|---|---|");
        for p in ps {
            let key = p.key.strip_prefix(&format!("{section}.")).unwrap_or(p.key);
            let mut meaning = p.doc.to_string();
            if let Some(w) = p.when {
                meaning.push_str(&format!(" (only when {})", w.text));
            }
            if let Some(no) = p.refused_where {
                meaning.push_str(&format!("; refused where {}", no.text));
            }
            if let Some(a) = p.alias_of {
                meaning.push_str(&format!("; instead of `{a}`"));
            }
            if let Some(h) = p.hint {
                meaning.push_str(&format!("; {h}"));
            }
            let _ = writeln!(
                out,
                "| `{key}` | {} | {} | {} | {} |",
                cell(&p.default_doc()),
                cell(&p.rule_doc()),
                cell(p.unit),
                cell(&meaning)
            );
        }
        out.push('\n');
    }
    let _ = writeln!(out, "### Rules between keys\n");
    for (group, message) in exclusive_groups() {
        let keys: Vec<String> = group.iter().map(|g| format!("`{}`", g.replace('|', "`/`"))).collect();
        let _ = writeln!(out, "- {}: {message}.", keys.join(", "));
    }
    for r in rules() {
        let _ = writeln!(out, "- `{}`: {}.", r.key, r.doc);
    }
    for r in warning_rules() {
        let _ = writeln!(out, "- `{}` (a warning): {}.", r.key, r.doc);
    }
    out
}

/// A table cell: pipes escaped.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

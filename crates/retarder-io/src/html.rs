//! `report.html`: one self-contained page per result folder — the key figures, the verdict
//! and warnings, every figure of the folder inline (its SVG), the summary table with units and
//! the resolved parameters. No script, no network, no external file: it opens anywhere and
//! can be mailed as it is.

use serde_json::Value;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// What a page says besides the figures (which are the folder's `*.svg` files).
#[derive(Debug, Clone, Default)]
pub struct Page {
    /// The heading: the scenario's or the study's name.
    pub title: String,
    /// The command that wrote the folder, e.g. `retarder simulate examples/coach.toml`.
    pub command: String,
    /// The one-line verdict, if the run has one.
    pub verdict: Option<String>,
    /// The verdict's class, which colours its box: "pass" (green), "warning" (amber), "fail"
    /// (red); none: neutral.
    pub verdict_class: Option<String>,
    /// The key figures, one line each (the run's report for a person).
    pub lines: Vec<String>,
    /// The loader's and the run's warnings.
    pub warnings: Vec<String>,
    /// The figures of merit (`summary.json`), shown as a table.
    pub summary: Option<Value>,
    /// The resolved parameters (`scenario.json`), shown as a table.
    pub parameters: Option<Value>,
}

/// The unit a key's name carries (the project's naming rule: `mass_kg`, `speed_km_h`), or "".
pub fn unit_of(key: &str) -> &'static str {
    // Longest suffixes first: `_m_s` before `_s`, `_kg_s` before `_s`.
    const UNITS: &[(&str, &str)] = &[
        ("_gauge_pa", "Pa (gauge)"),
        ("_m_s2", "m/s²"),
        ("_km_h", "km/h"),
        ("_rad_s", "rad/s"),
        ("_kg_s", "kg/s"),
        ("_m3_s", "m³/s"),
        ("_n_s_m", "N·s/m"),
        ("_n_m", "N/m"),
        ("_n_a", "N/A"),
        ("_w_k", "W/K"),
        ("_j_k", "J/K"),
        ("_j_kg_k", "J/(kg·K)"),
        ("_percent", "%"),
        ("_m_s", "m/s"),
        ("_rpm", "rpm"),
        ("_deg", "°"),
        ("_db", "dB"),
        ("_hz", "Hz"),
        ("_nm", "N·m"),
        ("_kw", "kW"),
        ("_kg", "kg"),
        ("_m2", "m²"),
        ("_m3", "m³"),
        ("_pa", "Pa"),
        ("_w", "W"),
        ("_j", "J"),
        ("_k", "K"),
        ("_c", "°C"),
        ("_s", "s"),
        ("_m", "m"),
        ("_a", "A"),
        ("_n", "N"),
    ];
    let last = key.rsplit('.').next().unwrap_or(key);
    UNITS.iter().find(|(suffix, _)| last.ends_with(suffix)).map_or("", |(_, u)| u)
}

/// [`unit_of`] for an axis label: `-` where the name carries no unit.
pub fn unit_or_dash(key: &str) -> &'static str {
    match unit_of(key) {
        "" => "-",
        u => u,
    }
}

/// `x` to `digits` significant digits, without an exponent between 1e-4 and 1e6.
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{:.*e}", digits.saturating_sub(1), x);
    }
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A JSON value flattened to `(dotted.key, text)` rows, numbers to six significant digits;
/// arrays of more than `max_items` entries are cut (the file has them all).
pub fn flatten(v: &Value, max_items: usize) -> Vec<(String, String)> {
    flatten_to(v, max_items, 6)
}

/// [`flatten`] with numbers to `digits` significant digits.
pub fn flatten_to(v: &Value, max_items: usize, digits: usize) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    walk("", v, max_items, digits, &mut rows);
    rows
}

fn walk(prefix: &str, v: &Value, max_items: usize, digits: usize, out: &mut Vec<(String, String)>) {
    let key = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    let scalar = |x: &Value| scalar(x, digits);
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| walk(&key(k), x, max_items, digits, out)),
        Value::Array(a) if a.iter().all(|x| !x.is_object() && !x.is_array()) => {
            let mut items: Vec<String> = a.iter().take(max_items).map(scalar).collect();
            if a.len() > max_items {
                items.push(format!("… {} more", a.len() - max_items));
            }
            out.push((prefix.to_string(), items.join(", ")));
        }
        Value::Array(a) => {
            for (i, x) in a.iter().take(max_items).enumerate() {
                walk(&key(&i.to_string()), x, max_items, digits, out);
            }
            if a.len() > max_items {
                out.push((key("…"), format!("{} more", a.len() - max_items)));
            }
        }
        x => out.push((prefix.to_string(), scalar(x))),
    }
}

/// A scalar for reading: numbers to `digits` significant digits, strings as they are.
fn scalar(v: &Value, digits: usize) -> String {
    match v {
        Value::Number(n) if n.is_i64() || n.is_u64() => n.to_string(),
        Value::Number(n) => n.as_f64().map_or(n.to_string(), |x| significant(x, digits)),
        Value::String(s) => s.clone(),
        Value::Null => "—".into(),
        x => x.to_string(),
    }
}

/// Text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

const STYLE: &str = "
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, 'DejaVu Sans', sans-serif; margin: 0 auto; max-width: 1180px; padding: 24px; color: #1b1b1b; background: #fff; }
h1 { font-size: 1.7em; margin: 0 0 4px; } h2 { font-size: 1.25em; margin: 28px 0 8px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
.command { color: #555; font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.9em; }
.verdict { font-size: 1.15em; background: #f2f2f2; border-left: 5px solid #777; padding: 10px 14px; margin: 16px 0; }
.verdict.pass { background: #eef5ee; border-left-color: #2c7a2c; }
.verdict.warning { background: #fff6e0; border-left-color: #c98a00; }
.verdict.fail { background: #fdecea; border-left-color: #b3261e; }
.warnings { background: #fff6e0; border-left: 5px solid #c98a00; padding: 8px 14px; }
ul.lines { line-height: 1.55; padding-left: 20px; }
figure { margin: 18px 0; } figure svg { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; }
table { border-collapse: collapse; font-size: 0.92em; } td, th { padding: 3px 12px 3px 0; border-bottom: 1px solid #eee; text-align: left; vertical-align: top; }
td.num { font-variant-numeric: tabular-nums; text-align: right; } th { color: #555; font-weight: 600; }
code { font-family: ui-monospace, 'DejaVu Sans Mono', monospace; font-size: 0.95em; }
footer { margin-top: 32px; color: #777; font-size: 0.85em; }
";

/// The page for the folder `dir`: every `*.svg` in it, in name order, inline.
pub fn render(dir: &Path, page: &Page) -> io::Result<String> {
    let mut svgs: Vec<_> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    svgs.sort();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{} — retarder</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        escape(&page.title)
    );
    let _ = writeln!(
        h,
        "<header><h1>{}</h1><div class=\"command\">{}</div></header>",
        escape(&page.title),
        escape(&page.command)
    );
    if let Some(v) = &page.verdict {
        let class = match page.verdict_class.as_deref() {
            Some(c @ ("pass" | "warning" | "fail")) => format!("verdict {c}"),
            _ => "verdict".to_string(),
        };
        let _ = writeln!(h, "<div class=\"{class}\" id=\"verdict\">{}</div>", escape(v));
    }
    if !page.lines.is_empty() {
        let _ = writeln!(h, "<h2>Key figures</h2>\n<ul class=\"lines\">");
        for l in &page.lines {
            let _ = writeln!(h, "<li>{}</li>", escape(l.trim()));
        }
        let _ = writeln!(h, "</ul>");
    }
    if !page.warnings.is_empty() {
        let _ = writeln!(h, "<h2>Warnings</h2>\n<div class=\"warnings\"><ul>");
        for w in &page.warnings {
            let _ = writeln!(h, "<li>{}</li>", escape(w));
        }
        let _ = writeln!(h, "</ul></div>");
    }
    if !svgs.is_empty() {
        let _ = writeln!(h, "<h2>Figures</h2>");
        for p in &svgs {
            let svg = std::fs::read_to_string(p)?;
            let svg = svg.trim_start_matches(|c: char| c != '<');
            let svg = if svg.starts_with("<?xml") { svg.split_once("?>").map_or(svg, |x| x.1) } else { svg };
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("figure");
            let _ = writeln!(
                h,
                "<figure class=\"figure\">{}<figcaption>{} (also as PNG beside this page)</figcaption></figure>",
                svg.trim(),
                escape(name)
            );
        }
    }
    let table = |h: &mut String, id: &str, rows: Vec<(String, String)>| {
        let _ = writeln!(h, "<table id=\"{id}\">\n<tr><th>key</th><th>value</th><th>unit</th></tr>");
        for (k, v) in rows {
            let num = v.parse::<f64>().is_ok();
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td{}>{}</td><td>{}</td></tr>",
                escape(&k),
                if num { " class=\"num\"" } else { "" },
                escape(&v),
                unit_of(&k)
            );
        }
        let _ = writeln!(h, "</table>");
    };
    if let Some(s) = &page.summary {
        let _ = writeln!(h, "<h2>Summary</h2>\n<p>Every figure of <code>summary.json</code> (units from the key names; the file has every digit).</p>");
        table(&mut h, "summary", flatten(s, 20));
    }
    if let Some(p) = &page.parameters {
        let rows = flatten(p, 40);
        let _ = writeln!(
            h,
            "<h2>Parameters</h2>\n<details><summary>All {} resolved parameters (<code>scenario.json</code>: run it to reproduce these results)</summary>",
            rows.len()
        );
        table(&mut h, "parameters", rows);
        let _ = writeln!(h, "</details>");
    }
    let _ = writeln!(
        h,
        "<footer>Written by retarder {}. Self-contained: no scripts, no links.</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
    Ok(h)
}

/// Writes `report.html` into `dir` (a staging folder).
pub fn write_report(dir: &Path, page: &Page) -> io::Result<()> {
    std::fs::write(dir.join("report.html"), render(dir, page)?)
}

/// Writes `report.html` for a folder from what it holds: `summary.json` (the table, and its
/// `verdict` or `description` on top), `scenario.json` (the parameters) and its figures.
pub fn write_folder_report(dir: &Path, title: &str, command: &str) -> io::Result<()> {
    let read = |name: &str| -> Option<Value> {
        let text = std::fs::read_to_string(dir.join(name)).ok()?;
        serde_json::from_str(&text).ok()
    };
    let summary = read("summary.json");
    let verdict = summary
        .as_ref()
        .and_then(|s| s.get("verdict").or_else(|| s.get("description")))
        .and_then(|v| v.as_str())
        .map(str::to_string);
    let verdict_class =
        summary.as_ref().and_then(|s| s.get("verdict_class")).and_then(|v| v.as_str()).map(str::to_string);
    let page = Page {
        title: title.to_string(),
        command: command.to_string(),
        verdict,
        verdict_class,
        summary,
        parameters: read("scenario.json"),
        ..Default::default()
    };
    write_report(dir, &page)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_key_names() {
        assert_eq!(unit_of("max_speed_km_h"), "km/h");
        assert_eq!(unit_of("vehicle.mass_kg"), "kg");
        assert_eq!(unit_of("final_pressure_gauge_pa"), "Pa (gauge)");
        assert_eq!(unit_of("brake.max_torque_nm"), "N·m");
        assert_eq!(unit_of("air_mass_flow_in_kg_s"), "kg/s");
        assert_eq!(unit_of("settling_time_s"), "s");
        assert_eq!(unit_of("peak_coolant_temperature_c"), "°C");
        assert_eq!(unit_of("verdict"), "");
        assert_eq!(unit_of("gear_shifts"), "");
    }

    /// A page holds every figure of its folder inline, escapes text and links nothing.
    #[test]
    fn page_inlines_the_figures_and_escapes_text() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("b.svg"), "<svg viewBox=\"0 0 1 1\"><rect/></svg>").unwrap();
        std::fs::write(dir.path().join("a.svg"), "<?xml version=\"1.0\"?><svg viewBox=\"0 0 1 1\"></svg>").unwrap();
        let page = Page {
            title: "a <test>".into(),
            command: "retarder simulate x.toml".into(),
            verdict: Some("holds 60 km/h & more".into()),
            summary: Some(serde_json::json!({ "max_speed_km_h": 61.23456789, "n": [1, 2, 3] })),
            ..Default::default()
        };
        let html = render(dir.path(), &page).unwrap();
        assert_eq!(html.matches("<svg").count(), 2);
        assert!(html.find("a.svg").unwrap() < html.find("b.svg").unwrap(), "name order");
        assert!(!html.contains("<?xml"));
        assert!(html.contains("a &lt;test&gt;") && html.contains("holds 60 km/h &amp; more"));
        assert!(html.contains("61.2346") && html.contains("km/h"));
        assert!(
            !html.contains("http://")
                || html.matches("http://").count() == html.matches("xmlns=\"http://www.w3.org").count()
        );
        assert!(!html.contains("<script") && !html.contains("<link"));
    }
}

//! Findings printed for a person: nested JSON flattened to `key.path  value` lines, numbers
//! to four significant digits (the files keep every digit).

use serde_json::Value;

/// The lines of a findings value, indented by two spaces.
pub fn findings_lines(v: &Value) -> Vec<String> {
    let rows = retarder_io::html::flatten_to(v, usize::MAX, 4);
    let w = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    rows.into_iter().map(|(k, v)| format!("  {k:<w$}  {v}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use retarder_io::html::significant;

    #[test]
    fn findings_read_as_a_table() {
        let v = serde_json::json!({
            "speed": { "max_km_h": 57.812345678, "min_km_h": 49.99 },
            "runs": 4,
            "label": "0.32 m",
            "swing_m": 0.000123456,
            "levels": [1.0, 2.5],
            "none": null
        });
        let lines = findings_lines(&v);
        assert!(lines.contains(&"  speed.max_km_h  57.81".to_string()), "{lines:?}");
        assert!(lines.iter().any(|l| l.ends_with("  4") && l.contains("runs")));
        assert!(lines.iter().any(|l| l.contains("swing_m") && l.ends_with("0.0001235")), "{lines:?}");
        assert!(lines.iter().any(|l| l.contains("levels") && l.ends_with("1, 2.5")), "{lines:?}");
        assert!(lines.iter().any(|l| l.contains("none") && l.ends_with("—")));
        assert_eq!(significant(1.23456e9, 4), "1.235e9");
        assert_eq!(significant(-0.5, 4), "-0.5");
    }
}

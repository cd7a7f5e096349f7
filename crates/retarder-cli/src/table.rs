//! Findings printed for a person: nested JSON flattened to `key.path  value` lines, numbers
//! to four significant digits (the files keep every digit).

use serde_json::Value;

/// The lines of a findings value, indented by two spaces.
pub fn findings_lines(v: &Value) -> Vec<String> {
    let mut rows = Vec::new();
    flatten("", v, &mut rows);
    let w = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    rows.into_iter().map(|(k, v)| format!("  {k:<w$}  {v}")).collect()
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    let key = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                flatten(&key(k), x, out);
            }
        }
        Value::Array(a) if a.iter().all(|x| x.is_number()) => {
            let items: Vec<String> = a.iter().map(scalar).collect();
            out.push((prefix.to_string(), items.join(", ")));
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&key(&i.to_string()), x, out);
            }
        }
        x => out.push((prefix.to_string(), scalar(x))),
    }
}

/// A scalar for reading: numbers to four significant digits, strings as they are.
fn scalar(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_i64() || n.is_u64() => format!("{}", x as i64),
            Some(x) => significant(x, 4),
            None => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => "—".into(),
        x => x.to_string(),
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

#[cfg(test)]
mod tests {
    use super::*;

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

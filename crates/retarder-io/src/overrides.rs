//! `--set key=value` overrides: dotted key paths, TOML value syntax.
//!
//! `--set vehicle.mass_kg=18000`, `--set control.mode='"stage"'` or simply
//! `--set control.mode=stage` (a value that is not valid TOML is taken as a string),
//! `--set 'route.sine={mean_percent=-4, amplitude_percent=2, wavelength_m=1500}'`.

use crate::error::ScenarioError;
use toml::{Table, Value};

/// One parsed override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given.
    pub arg: String,
    /// Dotted key path.
    pub key: String,
    /// The value.
    pub value: Value,
}

/// Parses `key=value`.
pub fn parse(arg: &str) -> Result<Override, ScenarioError> {
    let bad = |m: &str| ScenarioError::Override { arg: arg.to_string(), message: m.to_string() };
    let (key, raw) = arg.split_once('=').ok_or_else(|| bad("expected key=value, e.g. vehicle.mass_kg=18000"))?;
    let key = key.trim();
    if key.is_empty()
        || key.split('.').any(|p| p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
    {
        return Err(bad("the key must be a dotted path of names, e.g. control.pid.kp"));
    }
    let raw = raw.trim();
    if raw.is_empty() {
        return Err(bad("the value is empty"));
    }
    let value = match format!("v = {raw}").parse::<Table>() {
        Ok(mut t) => t.remove("v").expect("parsed key"),
        Err(_) if raw.chars().all(|c| c.is_ascii_alphanumeric() || "_-./".contains(c)) => {
            Value::String(raw.to_string())
        }
        Err(e) => return Err(bad(&format!("not a TOML value: {}", e.message()))),
    };
    Ok(Override { arg: arg.to_string(), key: key.to_string(), value })
}

/// Writes the override into the table, creating tables on the way.
pub fn apply(root: &mut Table, ov: &Override) -> Result<(), ScenarioError> {
    let mut parts: Vec<&str> = ov.key.split('.').collect();
    let last = parts.pop().expect("non-empty key");
    let mut table = root;
    let mut walked = String::new();
    for p in parts {
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(p);
        let entry = table.entry(p.to_string()).or_insert_with(|| Value::Table(Table::new()));
        table = match entry {
            Value::Table(t) => t,
            _ => {
                return Err(ScenarioError::Override {
                    arg: ov.arg.clone(),
                    message: format!("{walked} is a value, not a table"),
                })
            }
        };
    }
    table.insert(last.to_string(), ov.value.clone());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_values_and_bare_strings() {
        assert_eq!(parse("vehicle.mass_kg=18000").unwrap().value, Value::Integer(18000));
        assert_eq!(parse("control.mode=stage").unwrap().value, Value::String("stage".into()));
        assert_eq!(parse("control.mode=\"stage\"").unwrap().value, Value::String("stage".into()));
        assert!(parse("a..b=1").is_err());
        assert!(parse("novalue").is_err());
        let mut t = Table::new();
        apply(&mut t, &parse("control.pid.kp=2.5").unwrap()).unwrap();
        assert_eq!(t["control"]["pid"]["kp"], Value::Float(2.5));
    }
}

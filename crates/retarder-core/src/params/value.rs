//! A format-neutral tree of input values (what a TOML or JSON scenario, a Python dict or an
//! FMU's parameters become before they are checked).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One input value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// `true` / `false`.
    Bool(bool),
    /// An integer literal.
    Int(i64),
    /// A floating-point literal.
    Num(f64),
    /// A string.
    Str(String),
    /// An array.
    Array(Vec<Value>),
    /// A table of named values.
    Table(BTreeMap<String, Value>),
}

impl Value {
    /// An empty table.
    pub fn table() -> Self {
        Value::Table(BTreeMap::new())
    }

    /// The kind of value, for messages ("a number", "a string", …).
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Bool(_) => "a boolean",
            Value::Int(_) | Value::Num(_) => "a number",
            Value::Str(_) => "a string",
            Value::Array(_) => "an array",
            Value::Table(_) => "a table",
        }
    }

    /// The number, if this is one (integers included).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::Num(x) => Some(*x),
            _ => None,
        }
    }

    /// The value at a dotted key path (`vehicle.gearbox.mode`), if present.
    pub fn get_path(&self, path: &str) -> Option<&Value> {
        let mut v = self;
        for part in path.split('.') {
            match v {
                Value::Table(t) => v = t.get(part)?,
                _ => return None,
            }
        }
        Some(v)
    }

    /// Sets the value at a dotted key path, creating tables on the way (replacing non-tables).
    pub fn set_path(&mut self, path: &str, value: Value) {
        let parts: Vec<&str> = path.split('.').collect();
        let mut v = self;
        for (i, part) in parts.iter().enumerate() {
            if !matches!(v, Value::Table(_)) {
                *v = Value::table();
            }
            let Value::Table(t) = v else { unreachable!("made a table above") };
            if i + 1 == parts.len() {
                t.insert(part.to_string(), value);
                return;
            }
            v = t.entry(part.to_string()).or_insert_with(Value::table);
        }
    }

    /// A number as written in a resolved scenario: infinity as the string `"inf"` (JSON has no
    /// infinity), everything else as itself.
    pub fn number(x: f64) -> Self {
        if x == f64::INFINITY {
            Value::Str("inf".into())
        } else {
            Value::Num(x)
        }
    }

    /// An array of numbers.
    pub fn numbers(xs: &[f64]) -> Self {
        Value::Array(xs.iter().map(|&x| Value::number(x)).collect())
    }

    /// A table from `(name, value)` pairs.
    pub fn from_pairs(pairs: impl IntoIterator<Item = (&'static str, Value)>) -> Self {
        Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_get_and_set() {
        let mut v = Value::table();
        v.set_path("vehicle.gearbox.mode", Value::Str("automatic".into()));
        v.set_path("vehicle.mass_kg", Value::Num(18000.0));
        assert_eq!(v.get_path("vehicle.gearbox.mode"), Some(&Value::Str("automatic".into())));
        assert_eq!(v.get_path("vehicle.mass_kg").and_then(Value::as_f64), Some(18000.0));
        assert_eq!(v.get_path("vehicle.nope"), None);
    }
}

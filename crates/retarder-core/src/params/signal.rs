//! Signals as input: a number, or `{ kind = "constant" | "step" | "ramp" | "sine" | "table", … }`.

use super::resolve::Resolver;
use super::spec::{short, Issue, Range};
use super::value::Value;
use crate::control::Signal;
use crate::scenario::Scenario;

/// The names each kind of signal table takes.
pub const FIELDS: &[(&str, &[&str])] = &[
    ("constant", &["kind", "value"]),
    ("step", &["kind", "time_s", "before", "after"]),
    ("ramp", &["kind", "start_s", "end_s", "from", "to"]),
    ("sine", &["kind", "offset", "amplitude", "omega_rad_s", "phase_rad"]),
    ("table", &["kind", "time_s", "value", "file", "hold"]),
];

/// Reads a signal at `key`.
pub fn read(key: &str, v: &Value, r: &mut Resolver<'_>) -> Option<Signal> {
    let t = match v {
        Value::Int(i) => return Some(Signal::Constant(*i as f64)),
        Value::Num(x) => return Some(Signal::Constant(*x)),
        Value::Table(t) => t,
        other => {
            r.err(
                key,
                format!(
                    "expected a number or a signal table {{ kind = \"step\" | \"ramp\" | \"sine\" | \"table\", … }}, got {}",
                    other.kind()
                ),
            );
            return None;
        }
    };
    let kind = match t.get("kind") {
        Some(Value::Str(k)) => k.clone(),
        _ => {
            r.err(
                &format!("{key}.kind"),
                "a signal table needs kind = \"constant\" | \"step\" | \"ramp\" | \"sine\" | \"table\"",
            );
            return None;
        }
    };
    let Some((_, allowed)) = FIELDS.iter().find(|(k, _)| *k == kind) else {
        r.err(
            &format!("{key}.kind"),
            format!("expected \"constant\", \"step\", \"ramp\", \"sine\" or \"table\", got \"{kind}\""),
        );
        return None;
    };
    for k in t.keys() {
        if !allowed.contains(&k.as_str()) {
            r.err(
                &format!("{key}.{k}"),
                format!("unknown key `{k}` for a \"{kind}\" signal; expected {}", allowed[1..].join(", ")),
            );
            return None;
        }
    }
    let mut ok = true;
    let mut num = |r: &mut Resolver<'_>, name: &str, default: Option<f64>| -> f64 {
        let k = format!("{key}.{name}");
        match t.get(name) {
            Some(v) => match v.as_f64() {
                Some(x) if x.is_finite() => x,
                Some(x) => {
                    r.err(
                        &k,
                        format!("expected a finite number, got {}", if x.is_nan() { "NaN".into() } else { short(x) }),
                    );
                    ok = false;
                    0.0
                }
                None => {
                    r.err(&k, format!("expected a number, got {}", v.kind()));
                    ok = false;
                    0.0
                }
            },
            None => default.unwrap_or_else(|| {
                r.err(&k, format!("a \"{kind}\" signal needs {name}"));
                ok = false;
                0.0
            }),
        }
    };
    let sig = match kind.as_str() {
        "constant" => Signal::Constant(num(r, "value", None)),
        "step" => Signal::Step {
            time_s: num(r, "time_s", None),
            before: num(r, "before", None),
            after: num(r, "after", None),
        },
        "ramp" => Signal::Ramp {
            start_s: num(r, "start_s", None),
            end_s: num(r, "end_s", None),
            from: num(r, "from", None),
            to: num(r, "to", None),
        },
        "sine" => Signal::Sine {
            offset: num(r, "offset", None),
            amplitude: num(r, "amplitude", None),
            omega_rad_s: num(r, "omega_rad_s", None),
            phase_rad: num(r, "phase_rad", Some(0.0)),
        },
        _ => {
            let hold = match t.get("hold") {
                None => false,
                Some(Value::Bool(b)) => *b,
                Some(_) => {
                    r.err(&format!("{key}.hold"), "expected true or false");
                    return None;
                }
            };
            let (times, values) = match (t.get("file"), t.get("time_s"), t.get("value")) {
                (Some(Value::Str(f)), None, None) => match r.loader().signal_table(f) {
                    Ok(tv) => tv,
                    Err(e) => {
                        r.err(&format!("{key}.file"), e);
                        return None;
                    }
                },
                (None, Some(ts), Some(vs)) => {
                    (r.numbers(&format!("{key}.time_s"), ts)?, r.numbers(&format!("{key}.value"), vs)?)
                }
                _ => {
                    r.err(key, "a \"table\" signal needs either file = \"….csv\" or both time_s = […] and value = […]");
                    return None;
                }
            };
            Signal::Table { time_s: times, value: values, hold }
        }
    };
    if !ok {
        return None;
    }
    let mut issues = vec![];
    check(key, &sig, &mut issues);
    let good = issues.is_empty();
    r.issues.extend(issues);
    good.then_some(sig)
}

/// Checks a signal's own structure (finite values, a ramp that ends after it starts, table
/// times increasing).
pub fn check(key: &str, sig: &Signal, issues: &mut Vec<Issue>) {
    match sig {
        Signal::Ramp { start_s, end_s, .. } if end_s <= start_s => {
            issues
                .push(Issue::new(format!("{key}.end_s"), format!("expected end_s > start_s = {start_s}, got {end_s}")));
        }
        Signal::Table { time_s, value, .. } => {
            if time_s.len() != value.len() || time_s.is_empty() {
                issues.push(Issue::new(
                    key,
                    format!(
                        "expected equally long, non-empty time_s and value, got {} and {}",
                        time_s.len(),
                        value.len()
                    ),
                ));
            } else if time_s.windows(2).any(|w| w[1] <= w[0]) {
                issues.push(Issue::new(format!("{key}.time_s"), "expected strictly increasing times"));
            }
        }
        _ => {}
    }
}

/// Checks that every value the signal takes lies in `range`.
pub fn in_range(key: &str, sig: &Signal, range: &Range, sc: &Scenario, issues: &mut Vec<Issue>) -> bool {
    if let Signal::Table { time_s, value, .. } = sig {
        if time_s.len() != value.len() || value.is_empty() {
            return false;
        }
    }
    let (lo, hi) = sig.range();
    if range.allows(sc, lo) && range.allows(sc, hi) {
        return true;
    }
    let what = if matches!(sig, Signal::Constant(_)) {
        format!("got {}", if lo.is_nan() { "NaN".into() } else { short(lo) })
    } else {
        format!("the signal spans [{}, {}]", tidy(lo), tidy(hi))
    };
    issues.push(Issue::new(key, format!("expected values in {}, {what}", range.at(sc))));
    false
}

/// A number rounded to 1e-9 for messages (so 0.5 − 0.7 reads −0.2).
fn tidy(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// A signal as input.
pub fn to_value(sig: &Signal) -> Value {
    let s = |x: &str| Value::Str(x.into());
    match sig {
        Signal::Constant(c) => Value::number(*c),
        Signal::Step { time_s, before, after } => Value::from_pairs([
            ("kind", s("step")),
            ("time_s", Value::number(*time_s)),
            ("before", Value::number(*before)),
            ("after", Value::number(*after)),
        ]),
        Signal::Ramp { start_s, end_s, from, to } => Value::from_pairs([
            ("kind", s("ramp")),
            ("start_s", Value::number(*start_s)),
            ("end_s", Value::number(*end_s)),
            ("from", Value::number(*from)),
            ("to", Value::number(*to)),
        ]),
        Signal::Sine { offset, amplitude, omega_rad_s, phase_rad } => Value::from_pairs([
            ("kind", s("sine")),
            ("offset", Value::number(*offset)),
            ("amplitude", Value::number(*amplitude)),
            ("omega_rad_s", Value::number(*omega_rad_s)),
            ("phase_rad", Value::number(*phase_rad)),
        ]),
        Signal::Table { time_s, value, hold } => Value::from_pairs([
            ("kind", s("table")),
            ("time_s", Value::numbers(time_s)),
            ("value", Value::numbers(value)),
            ("hold", Value::Bool(*hold)),
        ]),
    }
}

/// A signal in one line, for `retarder check`.
pub fn describe(s: &Signal) -> String {
    match s {
        Signal::Constant(c) => short(*c),
        Signal::Step { time_s, before, after } => format!("step {before} → {after} at {time_s} s"),
        Signal::Ramp { start_s, end_s, from, to } => format!("ramp {from} → {to} from {start_s} s to {end_s} s"),
        Signal::Sine { offset, amplitude, omega_rad_s, phase_rad } => {
            format!("{offset} + {amplitude}·sin({omega_rad_s}·t + {phase_rad})")
        }
        Signal::Table { time_s, hold, .. } => {
            format!("table of {} points{}", time_s.len(), if *hold { " (held)" } else { "" })
        }
    }
}

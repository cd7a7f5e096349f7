//! Input values → checked [`Scenario`], and back.
//!
//! [`resolve`] walks the declarations of [`super::table::params`] in order: each parameter
//! takes its value from the input or its default (computed from the parameters before it),
//! checked against its range; keys the chosen modes do not use are warnings; unknown keys
//! are errors with a suggestion. [`Scenario::check`] then checks every value and every rule
//! between values, on any scenario, however it was built. [`to_value`] writes the resolved
//! parameters back as input: resolving that again gives the same scenario, bit for bit.

use super::signal;
use super::spec::{short, Dflt, Issue, Kind, Order, Param, Range};
use super::table::{exclusive_groups, params, rules, warning_rules};
use super::value::Value;
use crate::route::ProfilePoint;
use crate::scenario::Scenario;
use std::collections::{BTreeMap, BTreeSet};

/// What a route file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    /// Elevation [m] over distance, joined by straight lines.
    Elevation,
    /// Grade [%] over distance, held until the next distance.
    Grade,
}

/// A route file as read by a [`Loader`].
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedProfile {
    /// What the values are.
    pub kind: ProfileKind,
    /// The points, strictly increasing in distance.
    pub points: Vec<ProfilePoint>,
    /// The file line of each point (1-based).
    pub lines: Vec<usize>,
    /// The file as messages name it.
    pub label: String,
    /// The file's name, for summaries.
    pub name: String,
    /// The smoothing window for this kind of file when none is given [m].
    pub default_window_m: f64,
}

/// Reads the files a scenario names (route profiles, signal tables). The core has no I/O of
/// its own: the file layer (`retarder-io`) provides one; [`NoFiles`] refuses.
pub trait Loader {
    /// Reads a route file.
    fn route(&self, path: &str) -> Result<LoadedProfile, String>;
    /// Reads a `time_s, value` table.
    fn signal_table(&self, path: &str) -> Result<(Vec<f64>, Vec<f64>), String>;
}

/// A loader that reads nothing: scenarios must give their data inline.
pub struct NoFiles;

impl Loader for NoFiles {
    fn route(&self, path: &str) -> Result<LoadedProfile, String> {
        Err(format!("cannot read '{path}' here; give the profile inline as route.profile"))
    }
    fn signal_table(&self, path: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
        Err(format!("cannot read '{path}' here; give time_s and value inline"))
    }
}

/// A resolved scenario with what else the resolver noticed.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The checked scenario.
    pub scenario: Scenario,
    /// Keys given but not used by the chosen modes, and other remarks.
    pub warnings: Vec<Issue>,
    /// Parameters given in the input (their canonical keys); the rest took their defaults.
    pub explicit: BTreeSet<String>,
}

/// The state of one resolution: the input, the file loader, the problems found.
pub struct Resolver<'a> {
    /// The whole input.
    pub input: &'a Value,
    loader: &'a dyn Loader,
    /// Errors.
    pub issues: Vec<Issue>,
    /// Warnings.
    pub warnings: Vec<Issue>,
    /// Computed defaults out of range: reported only when nothing else is wrong (they are
    /// often the consequence of another error).
    deferred: Vec<Issue>,
    stem: String,
}

impl<'a> Resolver<'a> {
    /// Reports an error at `key`.
    pub fn err(&mut self, key: &str, message: impl Into<String>) {
        self.issues.push(Issue::new(key, message));
    }

    /// Reports a warning at `key`.
    pub fn warn(&mut self, key: &str, message: impl Into<String>) {
        self.warnings.push(Issue::new(key, message));
    }

    /// The file loader.
    pub fn loader(&self) -> &dyn Loader {
        self.loader
    }

    /// A number at `key` within `range`, or an error (`inf` allowed as a number or the string
    /// "inf" where the range allows it).
    pub fn number(&mut self, key: &str, v: &Value, range: &Range, sc: &Scenario) -> Option<f64> {
        let x = match v {
            Value::Int(i) => *i as f64,
            Value::Num(x) => *x,
            Value::Str(s) if range.inf && (s == "inf" || s == "unlimited") => f64::INFINITY,
            other => {
                self.err(key, format!("expected a number, got {}", other.kind()));
                return None;
            }
        };
        if range.allows(sc, x) {
            Some(x)
        } else {
            self.err(key, format!("expected a number in {}, got {}", range.at(sc), show(x)));
            None
        }
    }

    /// A list of numbers at `key`, each a number.
    pub fn numbers(&mut self, key: &str, v: &Value) -> Option<Vec<f64>> {
        let Value::Array(items) = v else {
            self.err(key, format!("expected an array of numbers, got {}", v.kind()));
            return None;
        };
        let mut out = Vec::with_capacity(items.len());
        for (i, x) in items.iter().enumerate() {
            match x.as_f64() {
                Some(f) if f.is_finite() => out.push(f),
                Some(f) => {
                    self.err(&format!("{key}[{i}]"), format!("expected a finite number, got {}", show(f)));
                    return None;
                }
                None => {
                    self.err(&format!("{key}[{i}]"), format!("expected a number, got {}", x.kind()));
                    return None;
                }
            }
        }
        Some(out)
    }
}

/// A value for messages (NaN as `NaN`).
fn show(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else {
        short(x)
    }
}

/// Levenshtein distance (for "did you mean").
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for j in 0..b.len() {
            cur[j + 1] = (prev[j] + usize::from(ca != b[j])).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// "unknown key `x` (did you mean `y`?); expected one of `a`, `b`".
pub fn unknown_key_message(name: &str, expected: &[&str]) -> String {
    let list = expected.iter().map(|e| format!("`{e}`")).collect::<Vec<_>>().join(", ");
    match expected.iter().min_by_key(|c| edit_distance(name, c)) {
        Some(best) if edit_distance(name, best) <= 3 => {
            format!("unknown key `{name}` (did you mean `{best}`?); expected one of {list}")
        }
        _ => format!("unknown key `{name}`; expected one of {list}"),
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// Refuses keys that no parameter declares, with a suggestion.
fn unknown_keys(r: &mut Resolver<'_>, v: &Value, prefix: &str) {
    let Value::Table(t) = v else {
        if !prefix.is_empty() {
            r.err(prefix, format!("expected a table, got {}", v.kind()));
        }
        return;
    };
    let all = params();
    for (name, child) in t {
        let key = join(prefix, name);
        if let Some(p) = all.iter().find(|p| p.key == key) {
            if let Kind::Custom(c) = &p.kind {
                if let Value::Table(ct) = child {
                    for f in ct.keys() {
                        if !c.fields.contains(&f.as_str()) {
                            r.err(&format!("{key}.{f}"), unknown_key_message(f, c.fields));
                        }
                    }
                }
            }
            continue;
        }
        let nested = format!("{key}.");
        if all.iter().any(|p| p.key.starts_with(&nested)) {
            unknown_keys(r, child, &key);
            continue;
        }
        let mut siblings: Vec<&str> = all
            .iter()
            .filter_map(|p| {
                let rest = if prefix.is_empty() { Some(p.key) } else { p.key.strip_prefix(&format!("{prefix}.")) };
                rest.map(|s| s.split('.').next().unwrap_or(s))
            })
            .collect();
        siblings.dedup();
        let mut seen = BTreeSet::new();
        siblings.retain(|s| seen.insert(*s));
        r.err(&key, unknown_key_message(name, &siblings));
    }
}

/// Whether a key that may stand in for `key` (its partner in an exclusive group) is given: a
/// required key is then not missing.
fn alternative_given(input: &Value, key: &str) -> bool {
    exclusive_groups().iter().any(|(group, _)| {
        group.iter().any(|alts| alts.split('|').any(|k| k == key))
            && group
                .iter()
                .filter(|alts| !alts.split('|').any(|k| k == key))
                .any(|alts| alts.split('|').any(|k| present(input, k)))
    })
}

fn present(input: &Value, key: &str) -> bool {
    input.get_path(key).is_some()
}

/// Resolves input values into a checked scenario. `stem` is the default name (the file's
/// stem); `loader` reads the files the input names.
pub fn resolve(input: &Value, stem: &str, loader: &dyn Loader) -> Result<Resolved, Vec<Issue>> {
    let mut r = Resolver { input, loader, issues: vec![], warnings: vec![], deferred: vec![], stem: stem.to_string() };
    unknown_keys(&mut r, input, "");
    if !r.issues.is_empty() {
        return Err(r.issues);
    }
    for (group, message) in exclusive_groups() {
        let given: Vec<&str> =
            group.iter().filter(|alts| alts.split('|').any(|k| present(input, k))).copied().collect();
        if given.len() > 1 {
            let first_key = |alts: &str| alts.split('|').find(|k| present(input, k)).unwrap_or(alts).to_string();
            let names: Vec<String> = given.iter().map(|g| first_key(g)).collect();
            r.err(&names[1], format!("{message} (found {})", names.join(" and ")));
        }
    }
    let mut sc = Scenario::blank();
    let mut explicit = BTreeSet::new();
    for p in params() {
        let v = input.get_path(p.key);
        if let Kind::Aside(a) = &p.kind {
            if v.is_some() && !present(input, a.owner) {
                r.warn(p.key, format!("only used with {}", a.owner));
            }
            continue;
        }
        if let Some(no) = p.refused_where.filter(|no| v.is_some() && (no.test)(&sc)) {
            r.err(p.key, format!("expected no such key where {}", no.text));
            continue;
        }
        if !p.applies(&sc) {
            if v.is_some() {
                let w = p.when.map_or("", |w| w.text);
                if p.when.is_some_and(|w| w.refused) {
                    r.err(p.key, format!("it applies only when {w}"));
                } else {
                    r.warn(p.key, format!("not used: it applies only when {w}"));
                }
            }
            // The model still holds the default (what a tool reading it gets), quietly.
            if p.alias_of.is_none() && p.when.is_some_and(|w| w.keeps_default) {
                let mut quiet = Resolver {
                    input: r.input,
                    loader: r.loader,
                    issues: vec![],
                    warnings: vec![],
                    deferred: vec![],
                    stem: r.stem.clone(),
                };
                read(p, None, &mut quiet, &mut sc);
            }
            continue;
        }
        if v.is_some() {
            explicit.insert(p.alias_of.unwrap_or(p.key).to_string());
        } else if p.alias_of.is_some() {
            continue;
        }
        read(p, v, &mut r, &mut sc);
    }
    if r.issues.is_empty() {
        // Rules between parameters first (a broken rule often explains an out-of-range
        // computed default), then those defaults, then the full check of the result.
        r.issues.extend(sc.rule_issues());
        // A computed default out of its range where a rule is broken is the rule's consequence:
        // the rule's message says what to change.
        if r.issues.is_empty() {
            r.issues.append(&mut r.deferred);
        }
        if r.issues.is_empty() {
            if let Err(issues) = sc.check() {
                r.issues.extend(issues);
            }
        }
    }
    for rule in warning_rules() {
        if let Some(m) = (rule.test)(&sc) {
            r.warn(rule.key, m);
        }
    }
    // A rating given (not the paper's default) that the run's speeds never reach.
    let rated = ["retarder.max_torque_nm", "retarder.max_power_w"].into_iter().find(|k| explicit.contains(*k));
    if let (Some(key), true) = (rated, r.issues.is_empty()) {
        if let Some(m) = crate::params::rating::unreachable_rating_warning(&sc) {
            r.warn(key, m);
        }
    }
    if r.issues.is_empty() {
        Ok(Resolved { scenario: sc, warnings: r.warnings, explicit })
    } else {
        Err(r.issues)
    }
}

/// Reads one parameter (given or defaulted) into the scenario.
fn read(p: &Param, v: Option<&Value>, r: &mut Resolver<'_>, sc: &mut Scenario) {
    let key = p.key;
    let with_hint = |r: &mut Resolver<'_>, before: usize| {
        if let Some(h) = p.hint {
            for i in r.issues.iter_mut().skip(before) {
                i.message.push_str(&format!(" ({h})"));
            }
        }
    };
    match &p.kind {
        Kind::Num(n) => {
            let before = r.issues.len();
            let default = |r: &mut Resolver<'_>, sc: &Scenario| match n.default {
                Dflt::Value(x) => Some(x),
                Dflt::Computed(f, text) => {
                    let x = f(sc);
                    // An alias given in its place (set_speed_km_h for set_speed_m_s) replaces
                    // the default: its range does not matter.
                    if !n.range.allows(sc, x) && !alternative_given(r.input, key) {
                        r.deferred.push(Issue::new(
                            key,
                            format!(
                                "expected a number in {}, got {} (the default: {text}); give {key}",
                                n.range.at(sc),
                                show(x)
                            ),
                        ));
                    }
                    Some(x)
                }
                Dflt::Absent(_) => None,
                Dflt::Required(_) if alternative_given(r.input, key) => None,
                Dflt::Required(m) => {
                    r.err(key, m);
                    None
                }
            };
            let x = match v {
                // An invalid value is reported; its default stands in so that the parameters
                // after it do not fail as a consequence.
                Some(v) => r.number(key, v, &n.range, sc).or_else(|| {
                    let mut quiet = Resolver {
                        input: r.input,
                        loader: r.loader,
                        issues: vec![],
                        warnings: vec![],
                        deferred: vec![],
                        stem: String::new(),
                    };
                    default(&mut quiet, sc)
                }),
                None => default(r, sc),
            };
            with_hint(r, before);
            if let Some(x) = x {
                (n.set)(sc, x);
            }
        }
        Kind::Int(i) => {
            let x = match v {
                Some(Value::Int(x)) => Some(*x),
                Some(other) => {
                    r.err(key, format!("expected an integer, got {}", other.kind()));
                    None
                }
                None => match i.default {
                    Dflt::Value(x) => Some(x),
                    Dflt::Computed(f, _) => Some(f(sc)),
                    Dflt::Absent(_) => None,
                    Dflt::Required(_) if alternative_given(r.input, key) => None,
                    Dflt::Required(m) => {
                        r.err(key, m);
                        None
                    }
                },
            };
            let fallback = match i.default {
                Dflt::Value(x) => Some(x),
                Dflt::Computed(f, _) => Some(f(sc)),
                _ => None,
            };
            if let Some(x) = x {
                let hi = (i.hi.0)(sc);
                if x < i.lo || x > hi {
                    let named = if i.hi.1 == hi.to_string() { String::new() } else { format!(" ({})", i.hi.1) };
                    r.err(key, format!("expected an integer from {} to {hi}{named}, got {x}", i.lo));
                    if let Some(d) = fallback {
                        (i.set)(sc, d);
                    }
                } else {
                    (i.set)(sc, x);
                }
            }
        }
        Kind::Flag(f) => match v {
            None => (f.set)(sc, f.default),
            Some(Value::Bool(b)) => (f.set)(sc, *b),
            Some(other) => r.err(key, format!("expected true or false, got {}", other.kind())),
        },
        Kind::Text(t) => {
            let s = match v {
                None => (t.default.0)(sc, &r.stem),
                Some(Value::Str(s)) => s.clone(),
                Some(other) => {
                    r.err(key, format!("expected a string, got {}", other.kind()));
                    return;
                }
            };
            match (t.check)(&s) {
                Ok(()) => (t.set)(sc, s),
                Err(m) => r.err(key, m),
            }
        }
        Kind::Choice(c) => {
            let word = match v {
                None => c.default,
                Some(Value::Str(s)) => match c.options.iter().find(|o| **o == s) {
                    Some(o) => o,
                    None => {
                        let list = c.options.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", ");
                        r.err(key, format!("expected one of {list}, got \"{s}\""));
                        c.default
                    }
                },
                Some(other) => {
                    r.err(key, format!("expected a string, got {}", other.kind()));
                    c.default
                }
            };
            (c.set)(sc, word);
        }
        Kind::List(l) => {
            let Some(v) = v else {
                (l.set)(sc, (l.default)());
                return;
            };
            match r.numbers(key, v) {
                Some(xs) if list_ok(key, &xs, l, sc, &mut r.issues) => (l.set)(sc, xs),
                _ => (l.set)(sc, (l.default)()),
            }
        }
        Kind::Signal(s) => {
            let sig = match v {
                Some(v) => signal::read(key, v, r),
                None => match s.default {
                    Dflt::Value(x) => Some(crate::control::Signal::Constant(x)),
                    Dflt::Computed(f, _) => Some(crate::control::Signal::Constant(f(sc))),
                    Dflt::Absent(_) => None,
                    Dflt::Required(_) if alternative_given(r.input, key) => None,
                    Dflt::Required(m) => {
                        r.err(key, m);
                        None
                    }
                },
            };
            match sig {
                Some(sig) if signal::in_range(key, &sig, &s.range, sc, &mut r.issues) => (s.set)(sc, sig),
                _ => {
                    if let Dflt::Value(x) = s.default {
                        (s.set)(sc, crate::control::Signal::Constant(x));
                    }
                }
            }
        }
        Kind::Custom(c) => match v {
            Some(v) => (c.read)(v, r, sc),
            None => {
                if let Some(m) = c.required {
                    r.err(key, m);
                }
            }
        },
        Kind::Aside(_) => {}
    }
}

/// Checks a list against its declaration, reporting at `key[i]`.
fn list_ok(key: &str, xs: &[f64], l: &super::spec::List, sc: &Scenario, issues: &mut Vec<Issue>) -> bool {
    match l.len {
        Some(n) if xs.len() != n => {
            issues.push(Issue::new(key, format!("expected {n} values, got {}", xs.len())));
            return false;
        }
        None if xs.is_empty() => {
            issues.push(Issue::new(key, "expected at least one value"));
            return false;
        }
        _ => {}
    }
    let mut ok = true;
    for (i, &x) in xs.iter().enumerate() {
        if !l.item.allows(sc, x) {
            issues.push(Issue::new(
                format!("{key}[{i}]"),
                format!("expected a number in {}, got {}", l.item.at(sc), show(x)),
            ));
            ok = false;
        }
    }
    if ok && l.order == Order::StrictlyDecreasing && xs.windows(2).any(|w| w[1] >= w[0]) {
        issues.push(Issue::new(key, "expected strictly decreasing values (first gear first)"));
        ok = false;
    }
    if ok && l.order == Order::StrictlyIncreasing && xs.windows(2).any(|w| w[1] <= w[0]) {
        issues.push(Issue::new(key, "expected strictly increasing values"));
        ok = false;
    }
    ok
}

impl Scenario {
    /// The rules between parameters that this scenario breaks.
    pub fn rule_issues(&self) -> Vec<Issue> {
        rules().iter().filter_map(|rule| (rule.test)(self).map(|m| Issue::new(rule.key, m))).collect()
    }

    /// The scenario as [`Checked`](crate::scenario::Checked) if it passes [`Self::check`]:
    /// what the simulations take.
    pub fn checked(&self) -> Result<crate::scenario::Checked<'_>, Vec<Issue>> {
        self.check().map(|()| crate::scenario::Checked::after_check(self))
    }

    /// Checks every parameter against its declared range and every rule between parameters.
    /// Every simulation entry point that takes a bare scenario calls this first, so a scenario
    /// built or edited in code gets the same checks as one read from a file.
    pub fn check(&self) -> Result<(), Vec<Issue>> {
        let mut issues = vec![];
        for p in params() {
            if p.alias_of.is_some() || !p.applies(self) {
                continue;
            }
            match &p.kind {
                Kind::Num(n) => {
                    if let Some(x) = (n.get)(self) {
                        if !n.range.allows(self, x) {
                            issues.push(Issue::new(
                                p.key,
                                format!("expected a number in {}, got {}", n.range.at(self), show(x)),
                            ));
                        }
                    }
                }
                Kind::Int(i) => {
                    let (x, hi) = ((i.get)(self), (i.hi.0)(self));
                    if x < i.lo || x > hi {
                        issues.push(Issue::new(p.key, format!("expected an integer from {} to {hi}, got {x}", i.lo)));
                    }
                }
                Kind::List(l) => {
                    list_ok(p.key, &(l.get)(self), l, self, &mut issues);
                }
                Kind::Signal(s) => {
                    if let Some(sig) = (s.get)(self) {
                        signal::check(p.key, sig, &mut issues);
                        signal::in_range(p.key, sig, &s.range, self, &mut issues);
                    }
                }
                Kind::Text(t) => {
                    if let Err(m) = (t.check)(&(t.get)(self)) {
                        issues.push(Issue::new(p.key, m));
                    }
                }
                Kind::Custom(c) => (c.check)(self, &mut issues),
                Kind::Flag(_) | Kind::Choice(_) | Kind::Aside(_) => {}
            }
        }
        issues.extend(self.rule_issues());
        if issues.is_empty() {
            Ok(())
        } else {
            Err(issues)
        }
    }
}

/// The resolved parameters of a scenario as input values: every parameter the scenario
/// uses, under its canonical key. Resolving the result gives the same scenario.
pub fn to_value(sc: &Scenario) -> Value {
    let mut out = Value::table();
    for p in params() {
        if p.alias_of.is_some() || !p.applies(sc) {
            continue;
        }
        if let Some(v) = value_of(p, sc) {
            out.set_path(p.key, v);
        }
    }
    out
}

/// One parameter's value in `sc`, as input.
pub fn value_of(p: &Param, sc: &Scenario) -> Option<Value> {
    Some(match &p.kind {
        Kind::Num(n) => Value::number((n.get)(sc)?),
        Kind::Int(i) => Value::Int((i.get)(sc)),
        Kind::Flag(f) => Value::Bool((f.get)(sc)),
        Kind::Text(t) => Value::Str((t.get)(sc)),
        Kind::Choice(c) => Value::Str((c.get)(sc).to_string()),
        Kind::List(l) => Value::numbers(&(l.get)(sc)),
        Kind::Signal(s) => signal::to_value((s.get)(sc)?),
        Kind::Custom(c) => (c.get)(sc)?,
        Kind::Aside(_) => return None,
    })
}

/// Every parameter the scenario uses with its value as `retarder check` prints it:
/// `(key, value, unit)`.
pub fn listing(sc: &Scenario) -> Vec<(&'static str, String, &'static str)> {
    params()
        .iter()
        .filter(|p| p.alias_of.is_none() && p.applies(sc))
        .filter_map(|p| {
            let text = match (&p.kind, value_of(p, sc)?) {
                (Kind::Signal(_), _) => signal::describe(
                    (match &p.kind {
                        Kind::Signal(s) => (s.get)(sc),
                        _ => None,
                    })?,
                ),
                (_, v) => compact(&v),
            };
            Some((p.key, text, p.unit))
        })
        .collect()
}

/// A value in one short line (long arrays summarised).
fn compact(v: &Value) -> String {
    match v {
        Value::Bool(b) => b.to_string(),
        Value::Int(i) => i.to_string(),
        Value::Num(x) => super::spec::readable(*x),
        Value::Str(s) if s == "inf" => "unlimited".into(),
        Value::Str(s) => s.clone(),
        Value::Array(a) if a.len() > 8 => format!("[{} values]", a.len()),
        Value::Array(a) => format!("[{}]", a.iter().map(compact).collect::<Vec<_>>().join(", ")),
        Value::Table(t) => {
            let parts: Vec<String> = t.iter().map(|(k, v)| format!("{k} = {}", compact(v))).collect();
            format!("{{ {} }}", parts.join(", "))
        }
    }
}

/// The parameters by section (`vehicle`, `vehicle.gearbox`, …) in declaration order.
pub fn sections() -> BTreeMap<usize, (&'static str, Vec<&'static Param>)> {
    let mut out: BTreeMap<usize, (&'static str, Vec<&'static Param>)> = BTreeMap::new();
    let mut order: Vec<&'static str> = vec![];
    for p in params() {
        let section = section_of(p.key);
        let i = order.iter().position(|s| *s == section).unwrap_or_else(|| {
            order.push(section);
            order.len() - 1
        });
        out.entry(i).or_insert((section, vec![])).1.push(p);
    }
    out
}

/// The table a key sits in: `vehicle.gearbox` for `vehicle.gearbox.mode`, `` for `name`.
pub fn section_of(key: &'static str) -> &'static str {
    match key.rfind('.') {
        Some(i) if !key.starts_with("vehicle.rolling_resistance.") && !key.starts_with("control.pid.") => &key[..i],
        Some(_) => &key[..key.find('.').unwrap_or(0)],
        None => "",
    }
}

impl Default for crate::scenario::Scenario {
    /// The paper's bus with the 0.32 m brake on a −1.2 % grade: every parameter at the default
    /// of its declaration (`params::table`, listed in docs/scenario.md).
    fn default() -> Self {
        static DEFAULT: std::sync::LazyLock<crate::scenario::Scenario> =
            std::sync::LazyLock::new(|| match resolve(&Value::table(), "scenario", &NoFiles) {
                Ok(r) => r.scenario,
                Err(issues) => panic!("the declared defaults are not a valid scenario: {issues:?}"),
            });
        DEFAULT.clone()
    }
}

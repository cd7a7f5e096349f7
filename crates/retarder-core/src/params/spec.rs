//! The shape of a parameter declaration: key, unit, default, range, doc, where it lives.

use super::value::Value;
use crate::control::Signal;
use crate::scenario::Scenario;

/// One problem (or warning) with one key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Issue {
    /// The key path as written, e.g. `control.filling` or `route.segments[2].grade_percent`.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl Issue {
    /// An issue with `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), message: message.into() }
    }
}

impl std::fmt::Display for Issue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// A condition on the scenario under which a parameter is used.
#[derive(Clone, Copy)]
pub struct When {
    /// Whether the parameter is used.
    pub test: fn(&Scenario) -> bool,
    /// The condition as a person reads it: `control.mode = "stage"`.
    pub text: &'static str,
    /// Whether the model holds the default even where the parameter is not used (a plain
    /// field of a level's component; not a field of a mode's variant, whose setter would
    /// switch the mode).
    pub keeps_default: bool,
    /// Whether giving it where it is not used is an error rather than a warning (it names
    /// a part that is not fitted: a blending strategy without an engine brake).
    pub refused: bool,
}

/// One bound of a range.
#[derive(Clone, Copy)]
pub enum Bound {
    /// No bound (beyond finiteness).
    None,
    /// `≥ x` or `≤ x`.
    Incl(f64),
    /// `> x` or `< x`.
    Excl(f64),
    /// Inclusive, given by another parameter (with its name for the docs).
    InclOf(fn(&Scenario) -> f64, &'static str),
    /// Exclusive, given by another parameter.
    ExclOf(fn(&Scenario) -> f64, &'static str),
}

impl Bound {
    fn value(&self, sc: &Scenario) -> Option<(f64, bool)> {
        match self {
            Bound::None => None,
            Bound::Incl(x) => Some((*x, true)),
            Bound::Excl(x) => Some((*x, false)),
            Bound::InclOf(f, _) => Some((f(sc), true)),
            Bound::ExclOf(f, _) => Some((f(sc), false)),
        }
    }

    fn doc(&self) -> Option<(String, bool)> {
        match self {
            Bound::None => None,
            Bound::Incl(x) => Some((short(*x), true)),
            Bound::Excl(x) => Some((short(*x), false)),
            Bound::InclOf(_, t) => Some((t.to_string(), true)),
            Bound::ExclOf(_, t) => Some((t.to_string(), false)),
        }
    }
}

/// The values a number may take: finite (or `inf` where allowed) and within the bounds.
#[derive(Clone, Copy)]
pub struct Range {
    /// Lower bound.
    pub lo: Bound,
    /// Upper bound.
    pub hi: Bound,
    /// Whether +∞ is allowed ("no limit").
    pub inf: bool,
}

/// `[lo, hi]`.
pub const fn closed(lo: f64, hi: f64) -> Range {
    Range { lo: Bound::Incl(lo), hi: Bound::Incl(hi), inf: false }
}

/// `(lo, hi]`.
pub const fn open_closed(lo: f64, hi: f64) -> Range {
    Range { lo: Bound::Excl(lo), hi: Bound::Incl(hi), inf: false }
}

/// `> 0`, or `inf` for no limit.
pub const POSITIVE_OR_INF: Range = Range { lo: Bound::Excl(0.0), hi: Bound::None, inf: true };

impl Range {
    /// Whether `x` is allowed in `sc`.
    pub fn allows(&self, sc: &Scenario, x: f64) -> bool {
        if x.is_nan() || (x.is_infinite() && !(self.inf && x > 0.0)) {
            return false;
        }
        if x == f64::INFINITY {
            return true;
        }
        let lo_ok = self.lo.value(sc).is_none_or(|(b, incl)| if incl { x >= b } else { x > b });
        let hi_ok = self.hi.value(sc).is_none_or(|(b, incl)| if incl { x <= b } else { x < b });
        lo_ok && hi_ok
    }

    fn text(&self, lo: Option<(String, bool)>, hi: Option<(String, bool)>) -> String {
        let inf = if self.inf { " (inf for no limit)" } else { "" };
        match (lo, hi) {
            (Some((a, ai)), Some((b, bi))) => {
                format!("{}{a}, {b}{}{inf}", if ai { "[" } else { "(" }, if bi { "]" } else { ")" })
            }
            (Some((a, true)), None) => format!("≥ {a}{inf}"),
            (Some((a, false)), None) => format!("> {a}{inf}"),
            (None, Some((b, true))) => format!("≤ {b}"),
            (None, Some((b, false))) => format!("< {b}"),
            (None, None) => format!("finite{inf}"),
        }
    }

    /// The range as the reference tables print it: `[0, L]` with parameter names.
    pub fn doc(&self) -> String {
        self.text(self.lo.doc(), self.hi.doc())
    }

    /// The range with its bounds evaluated in `sc`, for messages: `[0, 6]`.
    pub fn at(&self, sc: &Scenario) -> String {
        let f = |b: &Bound| b.value(sc).map(|(x, i)| (short(x), i));
        self.text(f(&self.lo), f(&self.hi))
    }
}

/// A number as a person writes it: `0.01`, `300`, `1e-7`, `3e5`.
pub fn short(x: f64) -> String {
    let a = x.abs();
    if x.is_infinite() {
        if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A number for reading (`retarder check`'s listing): as [`short`], to 12 significant digits, so
/// that a derived value shows without the last bits' noise (`0.0045`, not
/// `0.0045000000000000005`; `1.0591182e5`). Error messages keep [`short`]'s every digit.
pub fn readable(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return short(x);
    }
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    short(rounded)
}

/// Where an absent parameter's value comes from.
#[derive(Clone, Copy)]
pub enum Dflt<T: 'static> {
    /// A fixed value.
    Value(T),
    /// Computed from the parameters declared before it (with the rule for the docs).
    Computed(fn(&Scenario) -> T, &'static str),
    /// No value: the model's "none" (with what that means for the docs).
    Absent(&'static str),
    /// The parameter must be given (with the message).
    Required(&'static str),
}

impl<T: Copy + std::fmt::Debug> Dflt<T> {
    /// The default as the docs print it.
    pub fn doc(&self, show: impl Fn(T) -> String) -> String {
        match self {
            Dflt::Value(v) => show(*v),
            Dflt::Computed(_, t) | Dflt::Absent(t) => t.to_string(),
            Dflt::Required(_) => "required".into(),
        }
    }
}

/// Order a list's values must have.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// Any order.
    Any,
    /// Strictly decreasing (gear ratios, first gear first).
    StrictlyDecreasing,
    /// Strictly increasing (a table's abscissae).
    StrictlyIncreasing,
}

/// Number parameter.
#[derive(Clone, Copy)]
pub struct Num {
    /// Default.
    pub default: Dflt<f64>,
    /// Allowed values.
    pub range: Range,
    /// The value in the model (`None`: absent).
    pub get: fn(&Scenario) -> Option<f64>,
    /// Puts a value into the model.
    pub set: fn(&mut Scenario, f64),
}

/// Integer parameter.
#[derive(Clone, Copy)]
pub struct Int {
    /// Default.
    pub default: Dflt<i64>,
    /// Smallest value.
    pub lo: i64,
    /// Largest value, from the scenario, with its name for the docs.
    pub hi: (fn(&Scenario) -> i64, &'static str),
    /// The value in the model.
    pub get: fn(&Scenario) -> i64,
    /// Puts a value into the model.
    pub set: fn(&mut Scenario, i64),
}

/// Boolean parameter.
#[derive(Clone, Copy)]
pub struct Flag {
    /// Default.
    pub default: bool,
    /// The value in the model.
    pub get: fn(&Scenario) -> bool,
    /// Puts a value into the model.
    pub set: fn(&mut Scenario, bool),
}

/// Free text parameter.
#[derive(Clone, Copy)]
pub struct Text {
    /// Default from the scenario and the file's stem, with its description.
    pub default: (fn(&Scenario, &str) -> String, &'static str),
    /// Checks a value (`Err(expected …)`).
    pub check: fn(&str) -> Result<(), String>,
    /// The value in the model.
    pub get: fn(&Scenario) -> String,
    /// Puts a value into the model.
    pub set: fn(&mut Scenario, String),
}

/// One of a fixed set of words.
#[derive(Clone, Copy)]
pub struct Choice {
    /// The words.
    pub options: &'static [&'static str],
    /// Default.
    pub default: &'static str,
    /// The value in the model.
    pub get: fn(&Scenario) -> &'static str,
    /// Puts a value into the model (one of `options`).
    pub set: fn(&mut Scenario, &str),
}

/// A list of numbers.
#[derive(Clone, Copy)]
pub struct List {
    /// Default values.
    pub default: fn() -> Vec<f64>,
    /// Required length (`None`: at least one).
    pub len: Option<usize>,
    /// Each value's range.
    pub item: Range,
    /// Required order.
    pub order: Order,
    /// The values in the model.
    pub get: fn(&Scenario) -> Vec<f64>,
    /// Puts values into the model.
    pub set: fn(&mut Scenario, Vec<f64>),
}

/// A signal of time: a number or `{ kind = "step" | "ramp" | "sine" | "table", … }`.
#[derive(Clone, Copy)]
pub struct SignalParam {
    /// Default (a constant).
    pub default: Dflt<f64>,
    /// Every value the signal takes must lie in this range.
    pub range: Range,
    /// The signal in the model.
    pub get: fn(&Scenario) -> Option<&Signal>,
    /// Puts a signal into the model.
    pub set: fn(&mut Scenario, Signal),
}

/// A structured parameter with its own reader (tables, route forms).
#[derive(Clone, Copy)]
pub struct Custom {
    /// The default as the docs print it.
    pub default: &'static str,
    /// The rule as the docs print it.
    pub rule: &'static str,
    /// Message when the parameter must be given and is not (`None`: optional).
    pub required: Option<&'static str>,
    /// Reads the value at `key` into the model, reporting problems to the resolver.
    pub read: fn(&Value, &mut super::resolve::Resolver<'_>, &mut Scenario),
    /// The value in the model, as it would be written (`None`: not in this form).
    pub get: fn(&Scenario) -> Option<Value>,
    /// Checks the model's value (for scenarios built in code).
    pub check: fn(&Scenario, &mut Vec<Issue>),
    /// Names allowed inside its table (for "unknown key" and "did you mean").
    pub fields: &'static [&'static str],
}

/// A key that another parameter's reader consumes (documented and known, never written back).
#[derive(Clone, Copy)]
pub struct Aside {
    /// The parameter whose reader uses it.
    pub owner: &'static str,
    /// Default as the docs print it.
    pub default: &'static str,
    /// Allowed values.
    pub range: Range,
}

/// What kind of value a parameter takes.
#[derive(Clone, Copy)]
pub enum Kind {
    /// A number.
    Num(Num),
    /// An integer.
    Int(Int),
    /// `true` / `false`.
    Flag(Flag),
    /// Free text.
    Text(Text),
    /// One of a set of words.
    Choice(Choice),
    /// A list of numbers.
    List(List),
    /// A signal of time.
    Signal(SignalParam),
    /// A structured value.
    Custom(Custom),
    /// Consumed by another parameter's reader.
    Aside(Aside),
}

/// One scenario parameter, declared once: everything else (reading, checking, `retarder
/// check`, the reference tables of docs/scenario.md, `scenario.json`) derives from this.
#[derive(Clone, Copy)]
pub struct Param {
    /// Dotted key path, e.g. `vehicle.mass_kg`.
    pub key: &'static str,
    /// Unit (`-` for none).
    pub unit: &'static str,
    /// One-line meaning (with the symbol of docs/physics.md).
    pub doc: &'static str,
    /// When the parameter is used (`None`: always).
    pub when: Option<When>,
    /// Another spelling of this key (`initial.speed_km_h` of `initial.speed_m_s`): read, never
    /// written back, and not given together with it.
    pub alias_of: Option<&'static str>,
    /// Value kind, default, range and place in the model.
    pub kind: Kind,
    /// Added to a range error: why the range is what it is.
    pub hint: Option<&'static str>,
    /// Refused wherever this holds, even where the parameter would otherwise be only unused:
    /// the part it describes cannot exist in that scenario (an oil key of a water retarder).
    /// `text` says why.
    pub refused_where: Option<When>,
}

impl Param {
    /// Only used when `text` holds (a mode's variant).
    pub const fn when(mut self, test: fn(&Scenario) -> bool, text: &'static str) -> Self {
        self.when = Some(When { test, text, keeps_default: false, refused: false });
        self
    }

    /// Only meaningful when `text` holds, and refused elsewhere (it would name a part that
    /// is not fitted); the model holds the default.
    pub const fn only_with(mut self, test: fn(&Scenario) -> bool, text: &'static str) -> Self {
        self.when = Some(When { test, text, keeps_default: true, refused: true });
        self
    }

    /// Refused, with `text` as the reason, wherever `test` holds.
    pub const fn refused_where(mut self, test: fn(&Scenario) -> bool, text: &'static str) -> Self {
        self.refused_where = Some(When { test, text, keeps_default: true, refused: true });
        self
    }

    /// Only used at some levels; elsewhere the model still holds the default.
    pub const fn at_level(mut self, test: fn(&Scenario) -> bool, text: &'static str) -> Self {
        self.when = Some(When { test, text, keeps_default: true, refused: false });
        self
    }

    /// Explains the range in errors.
    pub const fn hint(mut self, hint: &'static str) -> Self {
        self.hint = Some(hint);
        self
    }

    /// Another spelling of `canonical`.
    pub const fn alias(mut self, canonical: &'static str) -> Self {
        self.alias_of = Some(canonical);
        self
    }

    /// Whether the parameter is used in `sc`.
    pub fn applies(&self, sc: &Scenario) -> bool {
        self.when.is_none_or(|w| (w.test)(sc))
    }

    /// The default as the docs print it.
    pub fn default_doc(&self) -> String {
        match &self.kind {
            Kind::Num(n) => n.default.doc(short),
            Kind::Int(i) => i.default.doc(|v| v.to_string()),
            Kind::Flag(f) => f.default.to_string(),
            Kind::Text(t) => t.default.1.to_string(),
            Kind::Choice(c) => format!("\"{}\"", c.default),
            Kind::List(l) => format!("{:?}", (l.default)()),
            Kind::Signal(s) => s.default.doc(short),
            Kind::Custom(c) => c.default.to_string(),
            Kind::Aside(a) => a.default.to_string(),
        }
    }

    /// The rule as the docs print it.
    pub fn rule_doc(&self) -> String {
        match &self.kind {
            Kind::Num(n) => n.range.doc(),
            Kind::Int(i) => format!("{} to {}", i.lo, i.hi.1),
            Kind::Flag(_) => "true or false".into(),
            Kind::Text(_) => "text".into(),
            Kind::Choice(c) => c.options.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", "),
            Kind::List(l) => {
                let n = l.len.map_or("one or more".to_string(), |n| n.to_string());
                let order = match l.order {
                    Order::StrictlyDecreasing => ", strictly decreasing",
                    Order::StrictlyIncreasing => ", strictly increasing",
                    Order::Any => "",
                };
                format!("{n} values, each {}{order}", l.item.doc())
            }
            Kind::Signal(s) => format!("a number or a signal; values {}", s.range.doc()),
            Kind::Custom(c) => c.rule.to_string(),
            Kind::Aside(a) => a.range.doc(),
        }
    }
}

/// Declares a number parameter.
pub const fn num(
    key: &'static str,
    unit: &'static str,
    default: Dflt<f64>,
    range: Range,
    get: fn(&Scenario) -> Option<f64>,
    set: fn(&mut Scenario, f64),
    doc: &'static str,
) -> Param {
    Param {
        key,
        unit,
        doc,
        when: None,
        alias_of: None,
        kind: Kind::Num(Num { default, range, get, set }),
        hint: None,
        refused_where: None,
    }
}

/// Declares a parameter of another kind.
pub const fn param(key: &'static str, unit: &'static str, kind: Kind, doc: &'static str) -> Param {
    Param { key, unit, doc, when: None, alias_of: None, kind, hint: None, refused_where: None }
}

#[cfg(test)]
mod readable_tests {
    use super::readable;

    #[test]
    fn derived_numbers_read_without_float_noise() {
        // 0.0025 + 0.002 (p_w + R_h) is 0.0045000000000000005 in binary; 0.6·18 000·9.80665.
        assert_eq!(readable(0.0025 + 0.002), "0.0045");
        assert_eq!(readable(0.6 * 18000.0 * 9.80665), "1.0591182e5");
        assert_eq!(readable(15.0), "15");
        assert_eq!(readable(6.915983606557379), "6.91598360656");
        assert_eq!(readable(f64::INFINITY), "inf");
        assert_eq!(readable(1e-7), "1e-7");
    }
}

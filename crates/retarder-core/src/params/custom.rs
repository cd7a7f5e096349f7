//! Readers of the structured parameters: λ and port-area tables, the route forms.

use super::resolve::{unknown_key_message, ProfileKind, Resolver};
use super::spec::{closed, open_closed, short, Custom, Issue, Kind, Range};
use super::table::{params, GRADE};
use super::value::Value;
use crate::control::unit::StageSchedule;
use crate::pneumatics::PortShape;
use crate::retarder::LambdaLaw;
use crate::route::{smooth_elevation, steep_piece, ProfilePoint, Route, RouteForm, RouteProfile};
use crate::scenario::Scenario;

const FILLING: Range = closed(0.0, 1.0);
const LAMBDA: Range = closed(0.0, 5.0);
const POSITION: Range = closed(-0.1, 0.1);
const AREA: Range = closed(0.0, 0.01);
const LENGTH: Range = open_closed(0.0, 1e7);
const AMPLITUDE: Range = closed(0.0, 50.0);
const PHASE: Range = closed(-1e3, 1e3);
/// Elevations of profiles [m].
const ELEVATION: Range = closed(-1e4, 1e4);

fn table<'v>(
    key: &str,
    v: &'v Value,
    shape: &str,
    r: &mut Resolver<'_>,
) -> Option<&'v std::collections::BTreeMap<String, Value>> {
    match v {
        Value::Table(t) => Some(t),
        other => {
            r.err(key, format!("expected a table {shape}, got {}", other.kind()));
            None
        }
    }
}

/// The array `name` of table `t` at `key`, as numbers.
fn column(
    key: &str,
    t: &std::collections::BTreeMap<String, Value>,
    name: &str,
    r: &mut Resolver<'_>,
) -> Option<Vec<f64>> {
    match t.get(name) {
        Some(v) => r.numbers(&format!("{key}.{name}"), v),
        None => {
            r.err(key, format!("needs {name} = […]"));
            None
        }
    }
}

/// Issues of two equally long columns: each in its range.
fn columns_issues(
    key: &str,
    (xn, xs, xr): (&str, &[f64], Range),
    (yn, ys, yr): (&str, &[f64], Range),
    sc: &Scenario,
) -> Vec<Issue> {
    let mut out = vec![];
    if xs.len() != ys.len() || xs.len() < 2 {
        out.push(Issue::new(
            key,
            format!("expected equally long {xn} and {yn} of at least 2 values, got {} and {}", xs.len(), ys.len()),
        ));
        return out;
    }
    for (name, vals, range) in [(xn, xs, xr), (yn, ys, yr)] {
        for (i, &x) in vals.iter().enumerate() {
            if !range.allows(sc, x) {
                out.push(Issue::new(
                    format!("{key}.{name}[{i}]"),
                    format!("expected a number in {}, got {}", range.at(sc), short(x)),
                ));
            }
        }
    }
    out
}

fn lambda_issues(filling: &[f64], lambda: &[f64], sc: &Scenario) -> Vec<Issue> {
    let key = "retarder.lambda_table";
    let mut out = columns_issues(key, ("filling", filling, FILLING), ("lambda", lambda, LAMBDA), sc);
    if out.is_empty() {
        if filling.windows(2).any(|w| w[1] <= w[0]) || lambda.windows(2).any(|w| w[1] <= w[0]) {
            out.push(Issue::new(key, "expected 'filling' and 'lambda' both strictly increasing"));
        } else if filling[0] != 0.0 || filling[filling.len() - 1] != 1.0 {
            out.push(Issue::new(format!("{key}.filling"), "expected the table to span fillings 0 to 1"));
        }
    }
    out
}

/// `retarder.lambda_table`.
pub const LAMBDA_TABLE: Custom = Custom {
    default: "none (the linear law)",
    rule: "fillings from 0 to 1 and λ in [0, 5], both strictly increasing",
    required: None,
    read: |v, r, sc| {
        let key = "retarder.lambda_table";
        let Some(t) = table(key, v, "{ filling = […], lambda = […] }", r) else { return };
        let (Some(filling), Some(lambda)) = (column(key, t, "filling", r), column(key, t, "lambda", r)) else { return };
        let issues = lambda_issues(&filling, &lambda, sc);
        if issues.is_empty() {
            sc.retarder.lambda = LambdaLaw::Table { filling, lambda };
        }
        r.issues.extend(issues);
    },
    get: |sc| match &sc.retarder.lambda {
        LambdaLaw::Table { filling, lambda } => {
            Some(Value::from_pairs([("filling", Value::numbers(filling)), ("lambda", Value::numbers(lambda))]))
        }
        LambdaLaw::Linear { .. } => None,
    },
    check: |sc, out| {
        if let LambdaLaw::Table { filling, lambda } = &sc.retarder.lambda {
            out.extend(lambda_issues(filling, lambda, sc));
        }
    },
    fields: &["filling", "lambda"],
};

fn area_issues(position: &[f64], area: &[f64], sc: &Scenario) -> Vec<Issue> {
    let key = "valve.area_table";
    let mut out = columns_issues(key, ("position_m", position, POSITION), ("area_m2", area, AREA), sc);
    if out.is_empty() {
        if let Some(i) = position.windows(2).position(|w| w[1] <= w[0]) {
            out.push(Issue::new(format!("{key}.position_m[{}]", i + 1), "expected strictly increasing positions"));
        } else if let Some(i) = area.windows(2).position(|w| w[1] < w[0]) {
            out.push(Issue::new(
                format!("{key}.area_m2[{}]", i + 1),
                format!("expected a monotone (non-decreasing) area, got {} after {}", area[i + 1], area[i]),
            ));
        } else if area[0] != 0.0 {
            out.push(Issue::new(
                format!("{key}.area_m2[0]"),
                "expected 0: the port is closed before the table's first position",
            ));
        }
    }
    out
}

/// `valve.area_table`.
pub const AREA_TABLE: Custom = Custom {
    default: "required with port_shape = \"table\"",
    rule: "positions in [−0.1, 0.1] m strictly increasing; areas in [0, 0.01] m², non-decreasing from 0",
    required: Some("valve.port_shape = \"table\" needs valve.area_table = { position_m = […], area_m2 = […] }"),
    read: |v, r, sc| {
        let key = "valve.area_table";
        let Some(t) = table(key, v, "{ position_m = […], area_m2 = […] }", r) else { return };
        let (Some(position_m), Some(area_m2)) = (column(key, t, "position_m", r), column(key, t, "area_m2", r)) else {
            return;
        };
        let issues = area_issues(&position_m, &area_m2, sc);
        if issues.is_empty() {
            sc.valve.ports.shape = PortShape::Table { position_m, area_m2 };
        }
        r.issues.extend(issues);
    },
    get: |sc| match &sc.valve.ports.shape {
        PortShape::Table { position_m, area_m2 } => {
            Some(Value::from_pairs([("position_m", Value::numbers(position_m)), ("area_m2", Value::numbers(area_m2))]))
        }
        _ => None,
    },
    check: |sc, out| {
        if let PortShape::Table { position_m, area_m2 } = &sc.valve.ports.shape {
            out.extend(area_issues(position_m, area_m2, sc));
        }
    },
    fields: &["position_m", "area_m2"],
};

/// `route.segments`.
pub const SEGMENTS: Custom = Custom {
    default: "—",
    rule: "one or more; length_m in (0, 1e7], grade_percent in [−50, 50]",
    required: None,
    read: |v, r, sc| {
        let key = "route.segments";
        let Value::Array(items) = v else {
            r.err(key, format!("expected an array of {{ length_m, grade_percent }}, got {}", v.kind()));
            return;
        };
        if items.is_empty() {
            r.err(key, "expected at least one segment");
            return;
        }
        let mut pieces = vec![];
        for (i, item) in items.iter().enumerate() {
            let k = format!("{key}[{i}]");
            let Some(t) = table(&k, item, "{ length_m, grade_percent }", r) else { return };
            for f in t.keys() {
                if !["length_m", "grade_percent"].contains(&f.as_str()) {
                    r.err(&format!("{k}.{f}"), unknown_key_message(f, &["length_m", "grade_percent"]));
                }
            }
            let get = |name: &str, range: &Range, r: &mut Resolver<'_>| match t.get(name) {
                Some(x) => r.number(&format!("{k}.{name}"), x, range, sc),
                None => {
                    r.err(&k, format!("a segment needs {name}"));
                    None
                }
            };
            let (l, g) = (get("length_m", &LENGTH, r), get("grade_percent", &GRADE, r));
            if let (Some(l), Some(g)) = (l, g) {
                pieces.push((l, g));
            }
        }
        if pieces.len() == items.len() {
            sc.route = Route::from_segments(&pieces, sc.route.start_elevation_m);
        }
    },
    get: |sc| match (&sc.route.profile, sc.route.form) {
        (RouteProfile::Segments { segments }, RouteForm::Segments) => Some(Value::Array(
            segments
                .iter()
                .map(|s| {
                    Value::from_pairs([
                        ("length_m", Value::number(s.length_m)),
                        ("grade_percent", Value::number(s.grade_percent)),
                    ])
                })
                .collect(),
        )),
        _ => None,
    },
    check: |sc, out| {
        if let (RouteProfile::Segments { segments }, RouteForm::Segments | RouteForm::Constant | RouteForm::Profile) =
            (&sc.route.profile, sc.route.form)
        {
            let mut x = 0.0;
            for (i, s) in segments.iter().enumerate() {
                let k = format!("route.segments[{i}]");
                let last_unbounded = i + 1 == segments.len() && s.length_m == f64::INFINITY;
                if !(LENGTH.allows(sc, s.length_m) || last_unbounded) {
                    out.push(Issue::new(
                        format!("{k}.length_m"),
                        format!("expected a number in {}, got {}", LENGTH.at(sc), short(s.length_m)),
                    ));
                }
                if !GRADE.allows(sc, s.grade_percent) {
                    out.push(Issue::new(
                        format!("{k}.grade_percent"),
                        format!("expected a number in {}, got {}", GRADE.at(sc), short(s.grade_percent)),
                    ));
                }
                if (s.start_m - x).abs() > 1e-9 * x.abs().max(1.0) {
                    out.push(Issue::new(
                        k,
                        format!("starts at {} m, not where the previous one ends ({x} m)", s.start_m),
                    ));
                }
                x = s.end_m();
            }
        }
    },
    fields: &[],
};

fn sine_issues(mean: f64, amp: f64, sc: &Scenario) -> Vec<Issue> {
    if mean.abs() + amp > GRADE.at_most() {
        vec![Issue::new("route.sine.amplitude_percent", "mean ± amplitude must stay within ±50 %")]
    } else {
        let _ = sc;
        vec![]
    }
}

impl Range {
    /// The upper bound when it is a fixed inclusive number (50 for grades).
    fn at_most(&self) -> f64 {
        match self.hi {
            super::spec::Bound::Incl(x) => x,
            _ => f64::INFINITY,
        }
    }
}

/// `route.sine`.
pub const SINE: Custom = Custom {
    default: "—",
    rule: "mean_percent and mean ± amplitude within ±50, amplitude_percent [0, 50], wavelength_m (0, 1e7], phase_rad [−1000, 1000]",
    required: None,
    read: |v, r, sc| {
        let key = "route.sine";
        let Some(t) = table(key, v, "{ mean_percent, amplitude_percent, wavelength_m, phase_rad }", r) else { return };
        let get = |name: &str, range: &Range, default: Option<f64>, r: &mut Resolver<'_>| match t.get(name) {
            Some(x) => r.number(&format!("{key}.{name}"), x, range, sc),
            None => default.or_else(|| {
                r.err(key, format!("needs {name}"));
                None
            }),
        };
        let mean = get("mean_percent", &GRADE, None, r);
        let amp = get("amplitude_percent", &AMPLITUDE, None, r);
        let wl = get("wavelength_m", &LENGTH, None, r);
        let phase = get("phase_rad", &PHASE, Some(0.0), r);
        let (Some(mean), Some(amp), Some(wl), Some(phase)) = (mean, amp, wl, phase) else { return };
        let issues = sine_issues(mean, amp, sc);
        if issues.is_empty() {
            let z0 = sc.route.start_elevation_m;
            sc.route = Route::sine(mean, amp, wl, phase, None);
            sc.route.start_elevation_m = z0;
        }
        r.issues.extend(issues);
    },
    get: |sc| match sc.route.profile {
        RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad } => Some(Value::from_pairs([
            ("mean_percent", Value::number(mean_percent)),
            ("amplitude_percent", Value::number(amplitude_percent)),
            ("wavelength_m", Value::number(wavelength_m)),
            ("phase_rad", Value::number(phase_rad)),
        ])),
        RouteProfile::Segments { .. } => None,
    },
    check: |sc, out| {
        if let RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad } = sc.route.profile {
            for (name, x, range) in [
                ("mean_percent", mean_percent, GRADE),
                ("amplitude_percent", amplitude_percent, AMPLITUDE),
                ("wavelength_m", wavelength_m, LENGTH),
                ("phase_rad", phase_rad, PHASE),
            ] {
                if !range.allows(sc, x) {
                    out.push(Issue::new(format!("route.sine.{name}"), format!("expected a number in {}, got {}", range.at(sc), short(x))));
                }
            }
            out.extend(sine_issues(mean_percent, amplitude_percent, sc));
        }
    },
    fields: &["mean_percent", "amplitude_percent", "wavelength_m", "phase_rad"],
};

/// Issues of a profile's points (the index names the point).
fn profile_issues(key: &str, pts: &[ProfilePoint], sc: &Scenario) -> Vec<Issue> {
    let mut out = vec![];
    if pts.len() < 2 {
        out.push(Issue::new(key, format!("needs at least two points, found {}", pts.len())));
        return out;
    }
    for (i, p) in pts.iter().enumerate() {
        if !ELEVATION.allows(sc, p.value) {
            out.push(Issue::new(
                format!("{key}.elevation_m[{i}]"),
                format!("expected a number in {}, got {}", ELEVATION.at(sc), short(p.value)),
            ));
        }
        if !p.distance_m.is_finite() || p.distance_m.abs() > 1e7 {
            out.push(Issue::new(
                format!("{key}.distance_m[{i}]"),
                format!("expected a number in [−1e7, 1e7], got {}", short(p.distance_m)),
            ));
        }
    }
    if let Some(i) = pts.windows(2).position(|w| w[1].distance_m <= w[0].distance_m) {
        out.push(Issue::new(format!("{key}.distance_m[{}]", i + 1), "expected strictly increasing distances"));
    } else if out.is_empty() {
        if let Some((i, g)) = steep_piece(pts) {
            out.push(Issue::new(
                format!("{key}.elevation_m[{}]", i + 1),
                format!(
                    "a grade of {g:.1} % from point {i} to {}, outside ±50 % (the limit of route.grade_percent)",
                    i + 1
                ),
            ));
        }
    }
    out
}

/// `route.profile`.
pub const PROFILE: Custom = Custom {
    default: "—",
    rule: "two or more points, distances increasing, elevations in [−1e4, 1e4], every grade within ±50 %",
    required: None,
    read: |v, r, sc| {
        let key = "route.profile";
        let Some(t) = table(key, v, "{ distance_m = […], elevation_m = […] }", r) else { return };
        let (Some(x), Some(z)) = (column(key, t, "distance_m", r), column(key, t, "elevation_m", r)) else { return };
        if x.len() != z.len() {
            r.err(key, format!("expected equally long distance_m and elevation_m, got {} and {}", x.len(), z.len()));
            return;
        }
        let pts: Vec<ProfilePoint> =
            x.iter().zip(&z).map(|(&d, &e)| ProfilePoint { distance_m: d, value: e }).collect();
        let issues = profile_issues(key, &pts, sc);
        if issues.is_empty() {
            sc.route = Route::from_elevation_points(&pts, "profile");
        }
        r.issues.extend(issues);
    },
    get: |sc| match (&sc.route.points, sc.route.form) {
        (Some(pts), RouteForm::Profile) => Some(Value::from_pairs([
            ("distance_m", Value::Array(pts.iter().map(|p| Value::number(p.distance_m)).collect())),
            ("elevation_m", Value::Array(pts.iter().map(|p| Value::number(p.value)).collect())),
        ])),
        _ => None,
    },
    check: |sc, out| {
        if sc.route.form == RouteForm::Profile {
            match &sc.route.points {
                Some(pts) => out.extend(profile_issues("route.profile", pts, sc)),
                None => out.push(Issue::new("route.profile", "a profile route needs its points")),
            }
        }
    },
    fields: &["distance_m", "elevation_m"],
};

/// `route.file`: read by the loader, smoothed, checked with its file lines, and kept as the
/// profile (or segments) it describes.
pub const FILE: Custom = Custom {
    default: "—",
    rule: "every grade as simulated (after smoothing) within ±50 %",
    required: None,
    read: |v, r, sc| {
        let key = "route.file";
        let Value::Str(path) = v else {
            r.err(key, format!("expected a file name, got {}", v.kind()));
            return;
        };
        let loaded = match r.loader().route(path) {
            Ok(l) => l,
            Err(e) => {
                r.err(key, e);
                return;
            }
        };
        let window = match r.input.get_path("route.smoothing_window_m") {
            Some(w) => match r.number("route.smoothing_window_m", w, &smoothing_range(), sc) {
                Some(w) => w,
                None => return,
            },
            None => loaded.default_window_m,
        };
        match loaded.kind {
            ProfileKind::Elevation => {
                if r.input.get_path("route.start_elevation_m").is_some() {
                    r.warn("route.start_elevation_m", "not used with route.file (the file gives the elevation)");
                }
                let pts = smooth_elevation(&loaded.points, window);
                if let Some((i, g)) = steep_piece(&pts) {
                    let (a, b) = (pts[i], pts[i + 1]);
                    let smoothed =
                        if window > 0.0 { format!(" after smoothing over {window} m") } else { String::new() };
                    r.err(
                        key,
                        format!(
                            "{}:{}: the elevation changes by {:.2} m over {:.2} m from this point to the next (lines {}–{}){smoothed}: a grade of {g:.1} %, outside ±50 % (the limit of route.grade_percent)",
                            loaded.label,
                            loaded.lines[i],
                            b.value - a.value,
                            b.distance_m - a.distance_m,
                            loaded.lines[i],
                            loaded.lines[i + 1],
                        ),
                    );
                    return;
                }
                sc.route = Route::from_elevation_points(&pts, &loaded.name);
            }
            ProfileKind::Grade => {
                if let Some(i) = loaded.points.iter().position(|p| !GRADE.allows(sc, p.value)) {
                    r.err(
                        key,
                        format!(
                            "{}:{}: grade {} % is outside ±50 % (the limit of route.grade_percent)",
                            loaded.label, loaded.lines[i], loaded.points[i].value
                        ),
                    );
                    return;
                }
                let pieces: Vec<(f64, f64)> =
                    loaded.points.windows(2).map(|w| (w[1].distance_m - w[0].distance_m, w[0].value)).collect();
                let mut rt = Route::from_segments(&pieces, sc.route.start_elevation_m);
                rt.source = loaded.name.clone();
                sc.route = rt;
            }
        }
    },
    get: |_| None,
    check: |_, _| {},
    fields: &[],
};

/// The declared range of `route.smoothing_window_m`.
fn smoothing_range() -> Range {
    params()
        .iter()
        .find_map(|p| match (&p.kind, p.key) {
            (Kind::Aside(a), "route.smoothing_window_m") => Some(a.range),
            _ => None,
        })
        .unwrap_or(closed(0.0, 1e5))
}

fn ordered_from_zero(key: &str, name: &str, at: &[f64]) -> Vec<Issue> {
    if at.is_empty() {
        return vec![Issue::new(key, format!("needs {name} = […]"))];
    }
    if at[0] != 0.0 {
        return vec![Issue::new(format!("{key}.{name}[0]"), "expected 0: the schedule starts at the start")];
    }
    match at.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => vec![Issue::new(
            format!("{key}.{name}[{}]", i + 1),
            format!("expected strictly increasing values, got {} after {}", at[i + 1], at[i]),
        )],
        None => vec![],
    }
}

/// The lever's number of stages: the length of `control.stage_demands` (5 outside stage mode).
fn lever_stages(sc: &Scenario) -> usize {
    match &sc.control.mode {
        crate::control::ControlMode::Stage { demands, .. } => demands.len(),
        _ => 5,
    }
}

fn schedule_issues(s: &StageSchedule, n: usize) -> Vec<Issue> {
    let key = "control.stage_schedule";
    let (name, at, stage) = match s {
        StageSchedule::Time { at, stage } => ("time_s", at, stage),
        StageSchedule::Distance { at, stage } => ("distance_m", at, stage),
    };
    let mut out = ordered_from_zero(key, name, at);
    if at.len() != stage.len() {
        out.push(Issue::new(
            key,
            format!("expected equally long {name} and stage, got {} and {}", at.len(), stage.len()),
        ));
    }
    for (i, &k) in stage.iter().enumerate() {
        if k > n {
            out.push(Issue::new(
                format!("{key}.stage[{i}]"),
                format!("expected a stage from 0 (off) to {n} (the number of control.stage_demands), got {k}"),
            ));
        }
    }
    out
}

/// `control.stage_schedule`.
pub const STAGE_SCHEDULE: Custom = Custom {
    default: "none: control.stage throughout",
    rule: "times or distances from 0, strictly increasing; stages from 0 to the number of control.stage_demands",
    required: None,
    read: |v, r, sc| {
        let key = "control.stage_schedule";
        let Some(t) = table(key, v, "{ time_s = […], stage = […] } or { distance_m = […], stage = […] }", r)
        else {
            return;
        };
        let by_time = t.contains_key("time_s");
        if by_time == t.contains_key("distance_m") {
            r.err(key, "give either time_s = […] or distance_m = […]");
            return;
        }
        let name = if by_time { "time_s" } else { "distance_m" };
        let (Some(at), Some(stages)) = (column(key, t, name, r), column(key, t, "stage", r)) else { return };
        let mut stage = Vec::with_capacity(stages.len());
        for (i, &k) in stages.iter().enumerate() {
            if k.fract() != 0.0 || !(0.0..=lever_stages(sc) as f64).contains(&k) {
                let n = lever_stages(sc);
                r.err(
                    &format!("{key}.stage[{i}]"),
                    format!("expected a stage from 0 (off) to {n} (the number of control.stage_demands), got {k}"),
                );
                return;
            }
            stage.push(k as usize);
        }
        let s = if by_time { StageSchedule::Time { at, stage } } else { StageSchedule::Distance { at, stage } };
        let issues = schedule_issues(&s, lever_stages(sc));
        if issues.is_empty() {
            sc.control.stage_schedule = Some(s);
        }
        r.issues.extend(issues);
    },
    get: |sc| {
        sc.control.stage_schedule.as_ref().map(|s| {
            let (name, at, stage) = match s {
                StageSchedule::Time { at, stage } => ("time_s", at, stage),
                StageSchedule::Distance { at, stage } => ("distance_m", at, stage),
            };
            Value::from_pairs([
                (name, Value::numbers(at)),
                ("stage", Value::Array(stage.iter().map(|&k| Value::Int(k as i64)).collect())),
            ])
        })
    },
    check: |sc, out| {
        if let Some(s) = &sc.control.stage_schedule {
            out.extend(schedule_issues(s, lever_stages(sc)));
        }
    },
    fields: &["time_s", "distance_m", "stage"],
};

fn limits_issues(limits: &[(f64, f64)]) -> Vec<Issue> {
    let key = "control.speed_limits";
    let at: Vec<f64> = limits.iter().map(|l| l.0).collect();
    let mut out = ordered_from_zero(key, "distance_m", &at);
    for (i, l) in limits.iter().enumerate() {
        if !(l.1 > 0.0 && l.1 <= 85.0) {
            out.push(Issue::new(
                format!("{key}.speed_km_h[{i}]"),
                format!("expected a number in (0, 300], got {}", short(l.1 / crate::constants::KMH)),
            ));
        }
    }
    out
}

/// `control.speed_limits`.
pub const SPEED_LIMITS: Custom = Custom {
    default: "none",
    rule: "distances from 0, strictly increasing; limits in (0, 300] km/h",
    required: None,
    read: |v, r, sc| {
        let key = "control.speed_limits";
        let Some(t) = table(key, v, "{ distance_m = […], speed_km_h = […] }", r) else { return };
        let (Some(at), Some(kmh)) = (column(key, t, "distance_m", r), column(key, t, "speed_km_h", r)) else { return };
        if at.len() != kmh.len() {
            r.err(key, format!("expected equally long distance_m and speed_km_h, got {} and {}", at.len(), kmh.len()));
            return;
        }
        let limits: Vec<(f64, f64)> = at.iter().zip(&kmh).map(|(&x, &k)| (x, k * crate::constants::KMH)).collect();
        let issues = limits_issues(&limits);
        if issues.is_empty() {
            sc.control.speed_limits = limits;
        }
        r.issues.extend(issues);
    },
    get: |sc| {
        (!sc.control.speed_limits.is_empty()).then(|| {
            let l = &sc.control.speed_limits;
            Value::from_pairs([
                ("distance_m", Value::Array(l.iter().map(|x| Value::number(x.0)).collect())),
                ("speed_km_h", Value::Array(l.iter().map(|x| Value::number(x.1 / crate::constants::KMH)).collect())),
            ])
        })
    },
    check: |sc, out| {
        if !sc.control.speed_limits.is_empty() {
            out.extend(limits_issues(&sc.control.speed_limits));
        }
    },
    fields: &["distance_m", "speed_km_h"],
};

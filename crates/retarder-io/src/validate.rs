//! Raw scenario → checked [`Scenario`]: every key validated once, with its key path,
//! file, line and column in the error.

use crate::error::{ConfigError, Origin, ScenarioError};
use crate::overrides;
use crate::raw::*;
use crate::routefile::{self, ProfileKind};
use crate::spans::{line_col, SpanIndex};
use retarder_core::constants::KMH;
use retarder_core::control::pid::{DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S, DEFAULT_SAMPLE_TIME_S};
use retarder_core::control::{default_stage_demands, ControlMode, ControlParams, DriverParams, PidParams, Signal};
use retarder_core::oil::{CircuitParams, SumpParams};
use retarder_core::pneumatics::chamber::ChamberCoefficients;
use retarder_core::pneumatics::{Air, PortGeometry, PortShape, ValveParams};
use retarder_core::retarder::{LambdaLaw, RetarderParams};
use retarder_core::route::{smooth_elevation, ProfilePoint, Route};
use retarder_core::scenario::{InitialState, ModelLevel, Road, Scenario, SimulationParams};
use retarder_core::solver::SolverOptions;
use retarder_core::vehicle::{Ambient, GearboxParams, RollingLoad, ShiftMode, VehicleParams};
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

/// Default smoothing window for GPX elevation [m].
pub const GPX_SMOOTHING_M: f64 = 100.0;

/// A validated scenario with what else the loader noticed.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The checked scenario.
    pub scenario: Scenario,
    /// Non-fatal remarks (keys that the chosen mode does not use, …).
    pub warnings: Vec<String>,
    /// Keys set in the file or by `--set` (the rest are defaults).
    pub explicit_keys: BTreeSet<String>,
    /// Every file the scenario was read from: the scenario itself, route and signal files.
    pub input_files: Vec<PathBuf>,
}

/// Loads and validates a scenario file with `--set` overrides.
pub fn load_scenario(path: &Path, sets: &[String]) -> Result<Loaded, ScenarioError> {
    let label = path.display().to_string();
    let text = crate::text::read(path).map_err(|e| match e {
        crate::text::TextError::Io(source) => ScenarioError::Io { path: label.clone(), source },
        crate::text::TextError::NotUtf8 { offset, line, col } => {
            ScenarioError::NotUtf8 { path: label.clone(), offset, line, col }
        }
    })?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into());
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut loaded = load_scenario_str(&text, &label, &stem, &base, sets)?;
    loaded.input_files.insert(0, path.to_path_buf());
    Ok(loaded)
}

/// Loads and validates scenario text; `label` names it in errors, `stem` is the default name,
/// relative files are resolved against `base_dir`.
pub fn load_scenario_str(
    text: &str,
    label: &str,
    stem: &str,
    base_dir: &Path,
    sets: &[String],
) -> Result<Loaded, ScenarioError> {
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let (line, col) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        ScenarioError::Syntax { path: label.to_string(), line, col, message: e.message().trim().to_string() }
    })?;
    let mut overridden = HashMap::new();
    for s in sets {
        let ov = overrides::parse(s)?;
        overrides::apply(&mut table, &ov)?;
        overridden.insert(ov.key.clone(), ov.arg.clone());
    }
    let mut explicit = BTreeSet::new();
    collect_keys(&toml::Value::Table(table.clone()), "", &mut explicit);
    let mut ctx = Ctx {
        label: label.to_string(),
        text: text.to_string(),
        spans: SpanIndex::new(text),
        overridden,
        base_dir: base_dir.to_path_buf(),
        errors: vec![],
        warnings: vec![],
        inputs: vec![],
    };
    let raw: RawScenario = match serde_path_to_error::deserialize(toml::Value::Table(table)) {
        Ok(r) => r,
        Err(e) => {
            let key = e.path().to_string();
            let msg = serde_message(&e.inner().to_string());
            let unknown = unknown_field(&msg);
            let key = match (&unknown, key.as_str()) {
                (Some(u), k) if !k.ends_with(u.as_str()) => join(k, u),
                _ => key,
            };
            ctx.err(&key, msg);
            return Err(ScenarioError::Invalid(ctx.errors));
        }
    };
    let scenario = ctx.scenario(raw, stem);
    if ctx.errors.is_empty() {
        Ok(Loaded { scenario, warnings: ctx.warnings, explicit_keys: explicit, input_files: ctx.inputs })
    } else {
        Err(ScenarioError::Invalid(ctx.errors))
    }
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() || a == "." {
        b.to_string()
    } else {
        format!("{a}.{b}")
    }
}

fn collect_keys(v: &toml::Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                collect_keys(v, &join(prefix, k), out);
            }
        }
        _ => {
            out.insert(prefix.to_string());
        }
    }
}

/// Keeps serde's message to one line and adds a suggestion for unknown fields.
fn serde_message(msg: &str) -> String {
    let first = msg.lines().next().unwrap_or(msg).trim().to_string();
    if let (Some(u), Some(i)) = (unknown_field(&first), first.find("expected")) {
        let expected: Vec<&str> = first[i..].split('`').skip(1).step_by(2).collect();
        if let Some(best) = expected.iter().min_by_key(|c| edit_distance(&u, c)) {
            if edit_distance(&u, best) <= 3 {
                return format!("unknown key `{u}` (did you mean `{best}`?); {}", &first[i..]);
            }
        }
        return format!("unknown key `{u}`; {}", &first[i..]);
    }
    first
}

fn unknown_field(msg: &str) -> Option<String> {
    let rest = msg.strip_prefix("unknown field `")?;
    Some(rest[..rest.find('`')?].to_string())
}

/// Levenshtein distance (for "did you mean").
fn edit_distance(a: &str, b: &str) -> usize {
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

/// Allowed range of a number.
#[derive(Debug, Clone, Copy)]
enum Rule {
    /// Any finite number.
    Finite,
    /// In [lo, hi].
    Closed(f64, f64),
    /// In (lo, hi].
    OpenClosed(f64, f64),
    /// > 0, infinity allowed (limits that may be absent).
    PositiveOrInf,
}

impl Rule {
    fn ok(self, x: f64) -> bool {
        if x.is_nan() {
            return false;
        }
        match self {
            Rule::PositiveOrInf => x > 0.0,
            _ if !x.is_finite() => false,
            Rule::Finite => true,
            Rule::Closed(lo, hi) => x >= lo && x <= hi,
            Rule::OpenClosed(lo, hi) => x > lo && x <= hi,
        }
    }

    fn expected(self) -> String {
        match self {
            Rule::Finite => "a finite number".into(),
            Rule::Closed(lo, hi) => format!("a number in [{}, {}]", short(lo), short(hi)),
            Rule::OpenClosed(lo, hi) => format!("a number in ({}, {}]", short(lo), short(hi)),
            Rule::PositiveOrInf => "a number > 0 (inf for no limit)".into(),
        }
    }
}

struct Ctx {
    label: String,
    text: String,
    spans: SpanIndex,
    overridden: HashMap<String, String>,
    base_dir: PathBuf,
    errors: Vec<ConfigError>,
    warnings: Vec<String>,
    inputs: Vec<PathBuf>,
}

impl Ctx {
    fn origin(&self, key: &str) -> Origin {
        // The key itself or one of its parents may have been set from the command line.
        let mut k = key.to_string();
        loop {
            if let Some(arg) = self.overridden.get(&k) {
                return Origin::Override(arg.clone());
            }
            match k.rfind(['.', '[']) {
                Some(i) => k.truncate(i),
                None => break,
            }
        }
        Origin::File { path: self.label.clone(), line_col: self.spans.span(key).map(|s| line_col(&self.text, s.start)) }
    }

    fn err(&mut self, key: &str, msg: impl Into<String>) {
        let origin = self.origin(key);
        self.errors.push(ConfigError { origin, key: key.to_string(), message: msg.into() });
    }

    fn warn(&mut self, key: &str, msg: &str) {
        let e = ConfigError { origin: self.origin(key), key: key.to_string(), message: msg.to_string() };
        self.warnings.push(format!("warning: {e}"));
    }

    fn check(&mut self, key: &str, x: f64, rule: Rule) -> bool {
        if rule.ok(x) {
            true
        } else {
            self.err(key, format!("expected {}, got {x}", rule.expected()));
            false
        }
    }

    /// The value of an optional number, or its default; an invalid value is reported.
    fn num(&mut self, key: &str, v: Option<f64>, default: f64, rule: Rule) -> f64 {
        match v {
            Some(x) if self.check(key, x, rule) => x,
            _ => default,
        }
    }

    fn choice<'a>(&mut self, key: &str, v: &Option<String>, options: &[&'a str], default: &'a str) -> &'a str {
        match v {
            None => default,
            Some(s) => match options.iter().find(|o| **o == s) {
                Some(o) => o,
                None => {
                    self.err(
                        key,
                        format!(
                            "expected one of {}, got \"{s}\"",
                            options.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", ")
                        ),
                    );
                    default
                }
            },
        }
    }

    /// The path of a file the scenario names (relative to the scenario's folder), noted as
    /// one of the run's inputs.
    fn path(&mut self, file: &str) -> PathBuf {
        let p = Path::new(file);
        let p = if p.is_absolute() { p.to_path_buf() } else { self.base_dir.join(p) };
        self.inputs.push(p.clone());
        p
    }

    fn scenario(&mut self, raw: RawScenario, stem: &str) -> Scenario {
        let level =
            match self.choice("model.level", &raw.model.level, &["vehicle", "valve", "brake", "full"], "vehicle") {
                "vehicle" => ModelLevel::Vehicle,
                "valve" => ModelLevel::Valve,
                "brake" => ModelLevel::Brake,
                other => {
                    self.err(
                        "model.level",
                        format!(
                            "\"{other}\" is not available in this version; use \"vehicle\", \"valve\" or \"brake\""
                        ),
                    );
                    ModelLevel::Vehicle
                }
            };
        let name = match raw.name {
            Some(n) if n.trim().is_empty() || n.contains(['/', '\\']) => {
                self.err("name", "expected a non-empty name without path separators");
                stem.to_string()
            }
            Some(n) => n,
            None => stem.to_string(),
        };
        let vehicle = self.vehicle(&raw.vehicle);
        let ambient = self.ambient(&raw.ambient);
        let retarder = self.retarder(&raw.retarder);
        let road = Road { adhesion: self.num("road.adhesion", raw.road.adhesion, 0.8, Rule::OpenClosed(0.0, 1.5)) };
        let route = self.route(&raw.route);
        let simulation = self.simulation(&raw.simulation);
        let initial = self.initial(&raw.initial, &route);
        let valve = self.valve(&raw.valve, ambient.pressure_pa);
        let control = self.control(&raw.control, initial.speed_m_s, simulation.duration_s, &vehicle, &retarder, &valve);
        let driver = self.driver(&raw.driver, &vehicle, simulation.duration_s);
        let air = self.air(&raw.pneumatic);
        let chamber = self.chamber_coefficients(&raw.pneumatic, air.heat_capacity_ratio);
        let sump = self.sump(&raw.sump);
        let chamber_volume_m3 = match raw.valve.chamber_volume_m3 {
            Some(v) => self.num("valve.chamber_volume_m3", Some(v), 1e-3, Rule::Closed(1e-6, 1.0)),
            None => sump.air_volume(sump.full_level()),
        };
        let is_current = matches!(control.mode, ControlMode::Current { .. });
        // A refused model.level already has its error; do not add a consequence of the default.
        let level_refused = self.errors.iter().any(|e| e.key == "model.level");
        let circuit = self.circuit(&raw.retarder, &sump, level);
        let nominal = retarder.speed_for_torque(1.0, retarder.max_torque_nm);
        let rotor_speed = match &raw.brake.rotor_speed_rad_s {
            None => Signal::Constant(nominal),
            Some(v) => self
                .signal("brake.rotor_speed_rad_s", v, Rule::Closed(0.0, 2000.0))
                .unwrap_or(Signal::Constant(nominal)),
        };
        match level {
            _ if level_refused => {}
            ModelLevel::Valve | ModelLevel::Brake if !is_current => self.err(
                "control.mode",
                format!("model.level = \"{}\" needs control.mode = \"current\" (and control.current_a)", level.name()),
            ),
            ModelLevel::Vehicle if is_current => {
                self.err("control.mode", "\"current\" drives the valve: set model.level = \"valve\" or \"brake\"")
            }
            _ => {}
        }
        Scenario {
            name,
            level,
            vehicle,
            ambient,
            retarder,
            road,
            valve,
            air,
            chamber,
            chamber_volume_m3,
            sump,
            circuit,
            rotor_speed,
            route,
            control,
            driver,
            simulation,
            initial,
        }
    }

    fn vehicle(&mut self, r: &RawVehicle) -> VehicleParams {
        let d = VehicleParams::default();
        let wheelbase = self.num("vehicle.wheelbase_m", r.wheelbase_m, d.wheelbase_m, Rule::Closed(1.0, 20.0));
        let rolling_load = match self.choice(
            "vehicle.rolling_resistance_load",
            &r.rolling_resistance_load,
            &["all_wheels", "driven_axle"],
            "all_wheels",
        ) {
            "driven_axle" => RollingLoad::DrivenAxle,
            _ => RollingLoad::AllWheels,
        };
        VehicleParams {
            mass_kg: self.num("vehicle.mass_kg", r.mass_kg, d.mass_kg, Rule::Closed(100.0, 3e5)),
            wheel_radius_m: self.num(
                "vehicle.wheel_radius_m",
                r.wheel_radius_m,
                d.wheel_radius_m,
                Rule::Closed(0.1, 2.0),
            ),
            wheel_inertia_kg_m2: self.num(
                "vehicle.wheel_inertia_kg_m2",
                r.wheel_inertia_kg_m2,
                d.wheel_inertia_kg_m2,
                Rule::Closed(0.0, 1e4),
            ),
            drag_coefficient: self.num(
                "vehicle.drag_coefficient",
                r.drag_coefficient,
                d.drag_coefficient,
                Rule::Closed(0.0, 3.0),
            ),
            frontal_area_m2: self.num(
                "vehicle.frontal_area_m2",
                r.frontal_area_m2,
                d.frontal_area_m2,
                Rule::Closed(0.0, 30.0),
            ),
            rolling_c0: self.num(
                "vehicle.rolling_resistance.c0",
                r.rolling_resistance.c0,
                d.rolling_c0,
                Rule::Closed(0.0, 0.5),
            ),
            rolling_c2_s2_m2: self.num(
                "vehicle.rolling_resistance.c2_s2_m2",
                r.rolling_resistance.c2_s2_m2,
                d.rolling_c2_s2_m2,
                Rule::Closed(0.0, 1e-3),
            ),
            rolling_load,
            wheelbase_m: wheelbase,
            cog_to_front_axle_m: self.num(
                "vehicle.cog_to_front_axle_m",
                r.cog_to_front_axle_m,
                d.cog_to_front_axle_m.min(wheelbase),
                Rule::Closed(0.0, wheelbase),
            ),
            cog_height_m: self.num("vehicle.cog_height_m", r.cog_height_m, d.cog_height_m, Rule::Closed(0.0, 5.0)),
            drag_height_m: self.num("vehicle.drag_height_m", r.drag_height_m, d.drag_height_m, Rule::Closed(0.0, 6.0)),
            final_drive_ratio: self.num(
                "vehicle.final_drive_ratio",
                r.final_drive_ratio,
                d.final_drive_ratio,
                Rule::Closed(0.2, 20.0),
            ),
            final_drive_efficiency: self.num(
                "vehicle.final_drive_efficiency",
                r.final_drive_efficiency,
                d.final_drive_efficiency,
                Rule::Closed(0.5, 1.0),
            ),
            regularisation_speed_m_s: self.num(
                "vehicle.regularisation_speed_m_s",
                r.regularisation_speed_m_s,
                d.regularisation_speed_m_s,
                Rule::OpenClosed(0.0, 1.0),
            ),
            gearbox: self.gearbox(&r.gearbox),
        }
    }

    fn air(&mut self, r: &RawPneumatic) -> Air {
        let d = Air::default();
        Air {
            gas_constant_j_kg_k: self.num(
                "pneumatic.gas_constant_j_kg_k",
                r.gas_constant_j_kg_k,
                d.gas_constant_j_kg_k,
                Rule::Closed(50.0, 5000.0),
            ),
            heat_capacity_ratio: self.num(
                "pneumatic.heat_capacity_ratio",
                r.heat_capacity_ratio,
                d.heat_capacity_ratio,
                Rule::OpenClosed(1.0, 2.0),
            ),
            temperature_k: self.num(
                "pneumatic.air_temperature_k",
                r.air_temperature_k,
                d.temperature_k,
                Rule::Closed(150.0, 600.0),
            ),
            laminar_ratio: self.num(
                "pneumatic.laminar_ratio",
                r.laminar_ratio,
                d.laminar_ratio,
                Rule::Closed(0.9, 0.99999),
            ),
        }
    }

    fn chamber_coefficients(&mut self, r: &RawPneumatic, k: f64) -> ChamberCoefficients {
        let d = ChamberCoefficients::default();
        let range = Rule::Closed(1.0, k);
        ChamberCoefficients {
            alpha_in: self.num("pneumatic.alpha_in", r.alpha_in, d.alpha_in.min(k), range),
            alpha_out: self.num("pneumatic.alpha_out", r.alpha_out, d.alpha_out.min(k), range),
            alpha_volume: self.num("pneumatic.alpha_volume", r.alpha_volume, d.alpha_volume.min(k), range),
        }
    }

    fn circuit(&mut self, r: &RawRetarder, sump: &SumpParams, level: ModelLevel) -> CircuitParams {
        let d = CircuitParams::default();
        let c = CircuitParams {
            circuit_volume_m3: self.num(
                "retarder.circuit_volume_m3",
                r.circuit_volume_m3,
                d.circuit_volume_m3,
                Rule::Closed(1e-5, 0.1),
            ),
            entry_area_m2: self.num(
                "retarder.entry_area_m2",
                r.entry_area_m2,
                d.entry_area_m2,
                Rule::Closed(1e-7, 0.01),
            ),
            exit_area_m2: self.num("retarder.exit_area_m2", r.exit_area_m2, d.exit_area_m2, Rule::Closed(1e-7, 0.01)),
            entry_discharge_coefficient: self.num(
                "retarder.entry_discharge_coefficient",
                r.entry_discharge_coefficient,
                d.entry_discharge_coefficient,
                Rule::OpenClosed(0.0, 1.0),
            ),
            exit_discharge_coefficient: self.num(
                "retarder.exit_discharge_coefficient",
                r.exit_discharge_coefficient,
                d.exit_discharge_coefficient,
                Rule::OpenClosed(0.0, 1.0),
            ),
            dynamic_pressure_coefficient: self.num(
                "retarder.dynamic_pressure_coefficient",
                r.dynamic_pressure_coefficient,
                d.dynamic_pressure_coefficient,
                Rule::OpenClosed(0.0, 100.0),
            ),
            laminar_pressure_pa: self.num(
                "retarder.oil_laminar_pressure_pa",
                r.oil_laminar_pressure_pa,
                d.laminar_pressure_pa,
                Rule::OpenClosed(0.0, 1e4),
            ),
        };
        if level == ModelLevel::Brake && c.circuit_volume_m3 > sump.oil_volume_m3 {
            self.warn(
                "retarder.circuit_volume_m3",
                &format!(
                    "the circuit ({} m³) is larger than the oil it can receive (sump.oil_volume_m3 = {} m³): full filling is unreachable, the largest is {:.3}",
                    c.circuit_volume_m3,
                    sump.oil_volume_m3,
                    c.max_filling(sump)
                ),
            );
        }
        c
    }

    fn sump(&mut self, r: &RawSump) -> SumpParams {
        let d = SumpParams::default();
        let s = SumpParams {
            length_m: self.num("sump.length_m", r.length_m, d.length_m, Rule::Closed(0.01, 2.0)),
            width_m: self.num("sump.width_m", r.width_m, d.width_m, Rule::Closed(0.01, 2.0)),
            oil_volume_m3: self.num("sump.oil_volume_m3", r.oil_volume_m3, d.oil_volume_m3, Rule::Closed(1e-5, 0.5)),
            top_height_m: self.num("sump.top_height_m", r.top_height_m, d.top_height_m, Rule::Closed(0.01, 2.0)),
            dead_volume_m3: self.num("sump.dead_volume_m3", r.dead_volume_m3, d.dead_volume_m3, Rule::Closed(0.0, 0.5)),
            rotor_inlet_height_m: self.num(
                "sump.rotor_inlet_height_m",
                r.rotor_inlet_height_m,
                d.rotor_inlet_height_m,
                Rule::OpenClosed(0.0, 2.0),
            ),
            return_height_m: self.num(
                "sump.return_height_m",
                r.return_height_m,
                d.return_height_m,
                Rule::Closed(0.0, 2.0),
            ),
        };
        if s.full_level() > s.top_height_m {
            self.err(
                "sump.oil_volume_m3",
                format!(
                    "the oil stands {:.3} m high in the sump (V_oil/(l·b)), above sump.top_height_m = {} m",
                    s.full_level(),
                    s.top_height_m
                ),
            );
        }
        if s.return_height_m >= s.rotor_inlet_height_m {
            self.err(
                "sump.return_height_m",
                format!(
                    "expected below sump.rotor_inlet_height_m = {} m (the oil returns below the rotor), got {}",
                    s.rotor_inlet_height_m, s.return_height_m
                ),
            );
        }
        if s.air_volume(s.full_level()) <= 0.0 {
            self.err("sump.dead_volume_m3", "the sump leaves no air volume above the oil");
        }
        s
    }

    fn valve(&mut self, r: &RawValve, p_atm: f64) -> ValveParams {
        let d = ValveParams::default();
        let dg = PortGeometry::default();
        let radius = self.num("valve.hole_radius_m", r.hole_radius_m, dg.hole_radius_m, Rule::Closed(1e-5, 0.05));
        let land = self.num(
            "valve.spool_land_width_m",
            r.spool_land_width_m,
            2.0 * dg.land_half_width_m,
            Rule::Closed(1e-5, 0.1),
        );
        let count = match r.hole_count {
            None => dg.hole_count,
            Some(n) if (1..=1000).contains(&n) => n as u32,
            Some(n) => {
                self.err("valve.hole_count", format!("expected 1 to 1000 holes, got {n}"));
                dg.hole_count
            }
        };
        let shape =
            match self.choice("valve.port_shape", &r.port_shape, &["circular", "rectangular", "table"], "circular") {
                "rectangular" => PortShape::Rectangular {
                    slot_width_m: self.num("valve.slot_width_m", r.slot_width_m, 2.0 * radius, Rule::Closed(1e-5, 0.1)),
                },
                "table" => match &r.area_table {
                    None => {
                        self.err(
                            "valve.area_table",
                            "valve.port_shape = \"table\" needs valve.area_table = { position_m = […], area_m2 = […] }",
                        );
                        PortShape::Circular
                    }
                    Some(t) => self.area_table(t).unwrap_or(PortShape::Circular),
                },
                _ => PortShape::Circular,
            };
        if r.area_table.is_some() && !matches!(shape, PortShape::Table { .. }) {
            self.warn("valve.area_table", "only used with valve.port_shape = \"table\"");
        }
        let ports = PortGeometry { shape, hole_radius_m: radius, hole_count: count, land_half_width_m: 0.5 * land };
        let supply = match r.supply_pressure_gauge_pa {
            Some(p) if p.is_finite() && p <= 0.0 => {
                self.err(
                    "valve.supply_pressure_gauge_pa",
                    format!(
                        "expected a supply above atmospheric (gauge > 0), got {p} Pa gauge ({} Pa absolute)",
                        p + p_atm
                    ),
                );
                d.supply_pressure_gauge_pa
            }
            other => self.num(
                "valve.supply_pressure_gauge_pa",
                other,
                d.supply_pressure_gauge_pa,
                Rule::OpenClosed(0.0, 5e6),
            ),
        };
        ValveParams {
            spool_mass_kg: self.num("valve.spool_mass_kg", r.spool_mass_kg, d.spool_mass_kg, Rule::Closed(1e-4, 10.0)),
            spring_rate_n_m: self.num(
                "valve.spring_rate_n_m",
                r.spring_rate_n_m,
                d.spring_rate_n_m,
                Rule::Closed(0.01, 1e6),
            ),
            viscous_friction_n_s_m: self.num(
                "valve.viscous_friction_n_s_m",
                r.viscous_friction_n_s_m,
                d.viscous_friction_n_s_m,
                Rule::Closed(0.0, 1e4),
            ),
            coulomb_friction_n: self.num(
                "valve.coulomb_friction_n",
                r.coulomb_friction_n,
                d.coulomb_friction_n,
                Rule::Closed(0.0, 1e3),
            ),
            coil_force_n_a: self.num(
                "valve.coil_force_n_a",
                r.coil_force_n_a,
                d.coil_force_n_a,
                Rule::OpenClosed(0.0, 1e3),
            ),
            max_current_a: self.num(
                "valve.max_current_a",
                r.max_current_a,
                d.max_current_a,
                Rule::OpenClosed(0.0, 50.0),
            ),
            coil_time_constant_s: self.num(
                "valve.coil_time_constant_s",
                r.coil_time_constant_s,
                0.0,
                Rule::Closed(0.0, 10.0),
            ),
            spool_diameter_m: self.num(
                "valve.spool_diameter_m",
                r.spool_diameter_m,
                d.spool_diameter_m,
                Rule::Closed(1e-4, 0.1),
            ),
            max_stroke_m: self.num(
                "valve.max_stroke_m",
                r.max_stroke_m,
                ports.full_position().max(1e-6),
                Rule::Closed(1e-6, 0.1),
            ),
            ports,
            feedback_area_m2: self.num(
                "valve.feedback_area_m2",
                r.feedback_area_m2,
                d.feedback_area_m2,
                Rule::Closed(0.0, 0.01),
            ),
            discharge_coefficient: self.num(
                "valve.discharge_coefficient",
                r.discharge_coefficient,
                d.discharge_coefficient,
                Rule::OpenClosed(0.0, 1.0),
            ),
            supply_pressure_gauge_pa: supply,
        }
    }

    fn area_table(&mut self, t: &RawAreaTable) -> Option<PortShape> {
        let key = "valve.area_table";
        if t.position_m.len() != t.area_m2.len() || t.position_m.len() < 2 {
            self.err(
                key,
                format!(
                    "expected equally long position_m and area_m2 of at least 2 values, got {} and {}",
                    t.position_m.len(),
                    t.area_m2.len()
                ),
            );
            return None;
        }
        let mut ok = true;
        for (i, &x) in t.position_m.iter().enumerate() {
            ok &= self.check(&format!("{key}.position_m[{i}]"), x, Rule::Closed(-0.1, 0.1));
        }
        for (i, &a) in t.area_m2.iter().enumerate() {
            ok &= self.check(&format!("{key}.area_m2[{i}]"), a, Rule::Closed(0.0, 0.01));
        }
        if !ok {
            return None;
        }
        if let Some(i) = t.position_m.windows(2).position(|w| w[1] <= w[0]) {
            self.err(&format!("{key}.position_m[{}]", i + 1), "expected strictly increasing positions");
            return None;
        }
        if let Some(i) = t.area_m2.windows(2).position(|w| w[1] < w[0]) {
            self.err(
                &format!("{key}.area_m2[{}]", i + 1),
                format!("expected a monotone (non-decreasing) area, got {} after {}", t.area_m2[i + 1], t.area_m2[i]),
            );
            return None;
        }
        if t.area_m2[0] != 0.0 {
            self.err(&format!("{key}.area_m2[0]"), "expected 0: the port is closed before the table's first position");
            return None;
        }
        Some(PortShape::Table { position_m: t.position_m.clone(), area_m2: t.area_m2.clone() })
    }

    fn driver(&mut self, r: &RawDriver, vehicle: &VehicleParams, duration: f64) -> DriverParams {
        let d = DriverParams::for_vehicle(vehicle);
        let target = match (r.target_speed_m_s, r.target_speed_km_h) {
            (Some(_), Some(_)) => {
                self.err("driver.target_speed_km_h", "give either driver.target_speed_m_s or driver.target_speed_km_h");
                None
            }
            (Some(v), None) => Some(self.num("driver.target_speed_m_s", Some(v), 1.0, Rule::OpenClosed(0.0, 85.0))),
            (None, Some(k)) => {
                Some(self.num("driver.target_speed_km_h", Some(k), 1.0, Rule::OpenClosed(0.0, 300.0)) * KMH)
            }
            (None, None) => None,
        };
        DriverParams {
            service_brakes: r.service_brakes.unwrap_or(d.service_brakes),
            target_speed_m_s: target,
            margin_m_s: self.num(
                "driver.service_brake_margin_m_s",
                r.service_brake_margin_m_s,
                d.margin_m_s,
                Rule::Closed(0.0, 30.0),
            ),
            kp_n_s_m: self.num("driver.kp_n_s_m", r.kp_n_s_m, d.kp_n_s_m, Rule::Closed(0.0, 1e7)),
            ki_n_m: self.num("driver.ki_n_m", r.ki_n_m, d.ki_n_m, Rule::Closed(0.0, 1e7)),
            max_force_n: self.num("driver.max_force_n", r.max_force_n, d.max_force_n, Rule::OpenClosed(0.0, 1e6)),
            sample_time_s: self.num(
                "driver.sample_time_s",
                r.sample_time_s,
                d.sample_time_s.min(duration),
                Rule::OpenClosed(0.0, duration),
            ),
        }
    }

    fn gearbox(&mut self, r: &RawGearbox) -> GearboxParams {
        let d = GearboxParams::default();
        let mut ratios = d.ratios.clone();
        if let Some(rs) = &r.ratios {
            let mut ok = !rs.is_empty();
            if rs.is_empty() {
                self.err("vehicle.gearbox.ratios", "expected at least one gear ratio");
            }
            for (i, &g) in rs.iter().enumerate() {
                ok &= self.check(&format!("vehicle.gearbox.ratios[{i}]"), g, Rule::OpenClosed(0.0, 20.0));
            }
            if ok && rs.windows(2).any(|w| w[1] >= w[0]) {
                self.err("vehicle.gearbox.ratios", "expected strictly decreasing ratios, first gear first");
                ok = false;
            }
            if ok {
                ratios = rs.clone();
            }
        }
        let shift = match self.choice("vehicle.gearbox.mode", &r.mode, &["fixed", "automatic"], "fixed") {
            "automatic" => {
                let up = self.num("vehicle.gearbox.upshift_rpm", r.upshift_rpm, 2100.0, Rule::Closed(300.0, 1e4));
                let down = self.num("vehicle.gearbox.downshift_rpm", r.downshift_rpm, 1000.0, Rule::Closed(100.0, 1e4));
                // After an upshift the engine speed falls to up·G_{n+1}/G_n; it must stay
                // above the downshift speed or the gearbox hunts.
                let worst = ratios.windows(2).map(|w| up * w[1] / w[0]).fold(f64::INFINITY, f64::min);
                if down >= worst {
                    self.err(
                        "vehicle.gearbox.downshift_rpm",
                        format!("expected below {worst:.0} rpm (the engine speed just after the largest upshift step, upshift_rpm·G(n+1)/G(n)); otherwise the gearbox hunts"),
                    );
                }
                if r.gear.is_some() {
                    self.warn(
                        "vehicle.gearbox.gear",
                        "not used in automatic mode (the initial gear is chosen from the speed)",
                    );
                }
                ShiftMode::Automatic { upshift_rpm: up, downshift_rpm: down }
            }
            _ => {
                let gear = match r.gear {
                    None => 4.min(ratios.len()),
                    Some(g) if g >= 0 && (g as usize) <= ratios.len() => g as usize,
                    Some(g) => {
                        self.err(
                            "vehicle.gearbox.gear",
                            format!("expected 0 (neutral) to {} (the number of ratios), got {g}", ratios.len()),
                        );
                        4.min(ratios.len())
                    }
                };
                ShiftMode::Fixed { gear }
            }
        };
        GearboxParams {
            ratios,
            shift,
            drag_c0_nm: self.num("vehicle.gearbox.drag_c0_nm", r.drag_c0_nm, d.drag_c0_nm, Rule::Closed(0.0, 1e4)),
            drag_c1_nm_s_rad: self.num(
                "vehicle.gearbox.drag_c1_nm_s_rad",
                r.drag_c1_nm_s_rad,
                d.drag_c1_nm_s_rad,
                Rule::Closed(0.0, 1e3),
            ),
        }
    }

    fn ambient(&mut self, r: &RawAmbient) -> Ambient {
        let d = Ambient::default();
        Ambient {
            air_density_kg_m3: self.num(
                "ambient.air_density_kg_m3",
                r.air_density_kg_m3,
                d.air_density_kg_m3,
                Rule::Closed(0.1, 2.0),
            ),
            wind_speed_m_s: self.num(
                "ambient.wind_speed_m_s",
                r.wind_speed_m_s,
                d.wind_speed_m_s,
                Rule::Closed(-60.0, 60.0),
            ),
            pressure_pa: self.num("ambient.pressure_pa", r.pressure_pa, d.pressure_pa, Rule::Closed(3e4, 1.2e5)),
        }
    }

    fn retarder(&mut self, r: &RawRetarder) -> RetarderParams {
        let d = RetarderParams::default();
        let lambda = match (&r.lambda_table, r.lambda0.is_some() || r.lambda1.is_some()) {
            (Some(_), true) => {
                self.err("retarder.lambda_table", "give either lambda0/lambda1 or lambda_table, not both");
                d.lambda.clone()
            }
            (Some(t), false) => self.lambda_table(t).unwrap_or(d.lambda.clone()),
            (None, _) => {
                let l0 = self.num("retarder.lambda0", r.lambda0, 0.025, Rule::Closed(0.0, 5.0));
                let l1 = self.num("retarder.lambda1", r.lambda1, 0.28, Rule::Closed(0.0, 5.0));
                LambdaLaw::Linear { lambda0: l0, lambda1: l1 }
            }
        };
        RetarderParams {
            rotor_diameter_m: self.num(
                "retarder.rotor_diameter_m",
                r.rotor_diameter_m,
                d.rotor_diameter_m,
                Rule::Closed(0.05, 2.0),
            ),
            oil_density_kg_m3: self.num(
                "retarder.oil_density_kg_m3",
                r.oil_density_kg_m3,
                d.oil_density_kg_m3,
                Rule::Closed(500.0, 1500.0),
            ),
            lambda,
            max_torque_nm: self.num(
                "retarder.max_torque_nm",
                r.max_torque_nm,
                d.max_torque_nm,
                Rule::OpenClosed(0.0, 1e5),
            ),
            max_power_w: self.num("retarder.max_power_w", r.max_power_w, d.max_power_w, Rule::PositiveOrInf),
        }
    }

    fn lambda_table(&mut self, t: &RawLambdaTable) -> Option<LambdaLaw> {
        let key = "retarder.lambda_table";
        if t.filling.len() != t.lambda.len() || t.filling.len() < 2 {
            self.err(
                key,
                format!(
                    "expected equally long 'filling' and 'lambda' arrays of at least 2 values, got {} and {}",
                    t.filling.len(),
                    t.lambda.len()
                ),
            );
            return None;
        }
        let mut ok = true;
        for (i, &p) in t.filling.iter().enumerate() {
            ok &= self.check(&format!("{key}.filling[{i}]"), p, Rule::Closed(0.0, 1.0));
        }
        for (i, &l) in t.lambda.iter().enumerate() {
            ok &= self.check(&format!("{key}.lambda[{i}]"), l, Rule::Closed(0.0, 5.0));
        }
        if !ok {
            return None;
        }
        if t.filling.windows(2).any(|w| w[1] <= w[0]) || t.lambda.windows(2).any(|w| w[1] <= w[0]) {
            self.err(key, "expected 'filling' and 'lambda' both strictly increasing");
            return None;
        }
        if t.filling[0] != 0.0 || t.filling[t.filling.len() - 1] != 1.0 {
            self.err(&format!("{key}.filling"), "expected the table to span fillings 0 to 1");
            return None;
        }
        Some(LambdaLaw::Table { filling: t.filling.clone(), lambda: t.lambda.clone() })
    }

    fn grade(&mut self, key: &str, g: f64) -> bool {
        let m = routefile::MAX_GRADE_PERCENT;
        self.check(key, g, Rule::Closed(-m, m))
    }

    fn route(&mut self, r: &RawRoute) -> Route {
        let forms: Vec<&str> = [
            ("grade_percent", r.grade_percent.is_some()),
            ("segments", r.segments.is_some()),
            ("sine", r.sine.is_some()),
            ("file", r.file.is_some()),
        ]
        .iter()
        .filter(|(_, on)| *on)
        .map(|(n, _)| *n)
        .collect();
        if forms.len() > 1 {
            self.err(&format!("route.{}", forms[1]), format!("give one route form, found {}", forms.join(" and ")));
            return Route::constant(-1.2, None);
        }
        let length = r.length_m.and_then(|l| self.check("route.length_m", l, Rule::OpenClosed(0.0, 1e7)).then_some(l));
        let z0 = self.num("route.start_elevation_m", r.start_elevation_m, 0.0, Rule::Closed(-1e4, 1e4));
        if r.smoothing_window_m.is_some() && r.file.is_none() {
            self.warn("route.smoothing_window_m", "only used with route.file");
        }
        let mut route = match forms.first().copied() {
            None | Some("grade_percent") => {
                let g = r.grade_percent.unwrap_or(-1.2);
                if !self.grade("route.grade_percent", g) {
                    return Route::constant(-1.2, None);
                }
                let mut rt = Route::constant(g, length);
                shift_elevation(&mut rt, z0);
                rt
            }
            Some("segments") => {
                let segs = r.segments.as_ref().expect("checked");
                if segs.is_empty() {
                    self.err("route.segments", "expected at least one segment");
                    return Route::constant(-1.2, None);
                }
                let mut ok = true;
                for (i, s) in segs.iter().enumerate() {
                    ok &= self.check(&format!("route.segments[{i}].length_m"), s.length_m, Rule::OpenClosed(0.0, 1e7));
                    ok &= self.grade(&format!("route.segments[{i}].grade_percent"), s.grade_percent);
                }
                if !ok {
                    return Route::constant(-1.2, None);
                }
                let pieces: Vec<(f64, f64)> = segs.iter().map(|s| (s.length_m, s.grade_percent)).collect();
                Route::from_segments(&pieces, z0)
            }
            Some("sine") => {
                let s = r.sine.as_ref().expect("checked");
                let ok = self.grade("route.sine.mean_percent", s.mean_percent)
                    & self.check("route.sine.amplitude_percent", s.amplitude_percent, Rule::Closed(0.0, 50.0))
                    & self.check("route.sine.wavelength_m", s.wavelength_m, Rule::OpenClosed(0.0, 1e7))
                    & self.check("route.sine.phase_rad", s.phase_rad, Rule::Closed(-1e3, 1e3));
                if !ok {
                    return Route::constant(-1.2, None);
                }
                if (s.mean_percent.abs() + s.amplitude_percent) > 50.0 {
                    self.err("route.sine.amplitude_percent", "mean ± amplitude must stay within ±50 %");
                }
                let mut rt = Route::sine(s.mean_percent, s.amplitude_percent, s.wavelength_m, s.phase_rad, length);
                rt.start_elevation_m = z0;
                rt
            }
            Some(_) => match self.route_file(r) {
                Some(rt) => rt,
                None => return Route::constant(-1.2, None),
            },
        };
        if let (Some(l), Some(own)) = (length, route_own_length(&route, r)) {
            if l > own + 1e-9 {
                self.err("route.length_m", format!("expected at most the route's own length {own} m, got {l}"));
            } else {
                route.length_m = Some(l);
            }
        }
        route
    }

    fn route_file(&mut self, r: &RawRoute) -> Option<Route> {
        let key = "route.file";
        let file = r.file.as_ref().expect("checked");
        let path = self.path(file);
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let window =
            r.smoothing_window_m.map(|w| self.num("route.smoothing_window_m", Some(w), 0.0, Rule::Closed(0.0, 1e5)));
        if r.start_elevation_m.is_some() {
            self.warn("route.start_elevation_m", "not used with route.file (the file gives the elevation)");
        }
        let name = Path::new(file).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let shown_path = path.display().to_string();
        let shown = shown_path.as_str();
        let result = match ext.as_str() {
            "csv" => routefile::read_csv(&path).and_then(|p| match p.kind {
                ProfileKind::Elevation => {
                    let w = window.unwrap_or(0.0);
                    let pts = smooth_elevation(&p.points, w);
                    check_steepness(&pts, &p.lines, shown, w, "row")?;
                    Ok(Route::from_elevation_points(&pts, &name))
                }
                ProfileKind::Grade => {
                    let pieces: Vec<(f64, f64)> =
                        p.points.windows(2).map(|w| (w[1].distance_m - w[0].distance_m, w[0].value)).collect();
                    let mut rt = Route::from_segments(&pieces, self_z0(r));
                    rt.source = name.clone();
                    Ok(rt)
                }
            }),
            "gpx" => routefile::read_gpx(&path).and_then(|p| {
                let w = window.unwrap_or(GPX_SMOOTHING_M);
                let pts = smooth_elevation(&p.points, w);
                check_steepness(&pts, &p.lines, shown, w, "point")?;
                Ok(Route::from_elevation_points(&pts, &name))
            }),
            _ => Err(format!("expected a .csv or .gpx file, got '{file}'")),
        };
        match result {
            Ok(rt) => Some(rt),
            Err(e) => {
                self.err(key, e);
                None
            }
        }
    }

    fn simulation(&mut self, r: &RawSimulation) -> SimulationParams {
        let d = SimulationParams::default();
        let duration = self.num("simulation.duration_s", r.duration_s, d.duration_s, Rule::OpenClosed(0.0, 1e8));
        let dt = self.num(
            "simulation.output_interval_s",
            r.output_interval_s,
            d.output_interval_s.min(duration),
            Rule::OpenClosed(0.0, duration),
        );
        if duration / dt > 2e7 {
            self.err(
                "simulation.output_interval_s",
                format!("{} output rows would be written; expected at most 2e7", (duration / dt) as u64),
            );
        }
        let rtol = self.num("simulation.rtol", r.rtol, d.solver.rtol, Rule::Closed(1e-14, 0.1));
        let atol = self.num("simulation.atol", r.atol, d.solver.atol, Rule::OpenClosed(0.0, 1e3));
        let max_step = self.num("simulation.max_step_s", r.max_step_s, f64::INFINITY, Rule::PositiveOrInf);
        SimulationParams {
            duration_s: duration,
            output_interval_s: dt,
            solver: SolverOptions { rtol, atol, max_step, ..SolverOptions::default() },
        }
    }

    fn initial(&mut self, r: &RawInitial, route: &Route) -> InitialState {
        let d = InitialState::default();
        let speed = match (r.speed_m_s, r.speed_km_h) {
            (Some(_), Some(_)) => {
                self.err("initial.speed_km_h", "give either initial.speed_m_s or initial.speed_km_h");
                d.speed_m_s
            }
            (None, Some(k)) => {
                self.num("initial.speed_km_h", Some(k), d.speed_m_s / KMH, Rule::Closed(0.0, 300.0)) * KMH
            }
            (s, None) => self.num("initial.speed_m_s", s, d.speed_m_s, Rule::Closed(0.0, 85.0)),
        };
        let max_x = route.length_m.unwrap_or(f64::INFINITY);
        let x = self.num("initial.distance_m", r.distance_m, 0.0, Rule::Closed(0.0, 1e7));
        if x >= max_x {
            self.err("initial.distance_m", format!("expected less than the route's length {max_x} m, got {x}"));
        }
        let p0 =
            self.num("initial.chamber_pressure_gauge_pa", r.chamber_pressure_gauge_pa, 0.0, Rule::Closed(-0.99e5, 5e6));
        let filling = self.num("initial.filling", r.filling, 0.0, Rule::Closed(0.0, 1.0));
        InitialState { speed_m_s: speed, distance_m: x, chamber_pressure_gauge_pa: p0, filling }
    }

    fn control(
        &mut self,
        r: &RawControl,
        initial_speed: f64,
        duration: f64,
        vehicle: &VehicleParams,
        retarder: &RetarderParams,
        valve: &ValveParams,
    ) -> ControlParams {
        let rating = valve.max_current_a;
        let max_current_a = self.num(
            "control.max_current_a",
            r.max_current_a,
            ControlParams::default().max_current_a.min(rating),
            Rule::OpenClosed(0.0, rating),
        );
        let mode_name =
            self.choice("control.mode", &r.mode, &["filling", "stage", "constant_speed", "current"], "filling");
        let unused = |ctx: &mut Ctx, present: bool, key: &str| {
            if present {
                ctx.warn(key, &format!("not used with control.mode = \"{mode_name}\""));
            }
        };
        let mode = match mode_name {
            "stage" => {
                unused(self, r.filling.is_some(), "control.filling");
                let demands = match &r.stage_demands {
                    None => default_stage_demands(),
                    Some(v) if v.len() != 5 => {
                        self.err(
                            "control.stage_demands",
                            format!("expected 5 values (stages 1 to 5), got {}", v.len()),
                        );
                        default_stage_demands()
                    }
                    Some(v) => {
                        let mut ok = true;
                        for (i, &u) in v.iter().enumerate() {
                            ok &= self.check(&format!("control.stage_demands[{i}]"), u, Rule::Closed(0.0, 1.0));
                        }
                        if ok {
                            v.clone()
                        } else {
                            default_stage_demands()
                        }
                    }
                };
                let stage = match r.stage {
                    None => {
                        self.err("control.stage", "control.mode = \"stage\" needs control.stage (0 = off, 1 to 5)");
                        0
                    }
                    Some(s) if (0..=5).contains(&s) => s as usize,
                    Some(s) => {
                        self.err("control.stage", format!("expected 0 (off) to 5, got {s}"));
                        0
                    }
                };
                ControlMode::Stage { stage, demands }
            }
            "constant_speed" => {
                unused(self, r.filling.is_some(), "control.filling");
                unused(self, r.stage.is_some(), "control.stage");
                let set = match (r.set_speed_m_s, r.set_speed_km_h) {
                    (Some(_), Some(_)) => {
                        self.err(
                            "control.set_speed_km_h",
                            "give either control.set_speed_m_s or control.set_speed_km_h",
                        );
                        initial_speed
                    }
                    (None, Some(k)) => {
                        self.num("control.set_speed_km_h", Some(k), initial_speed / KMH, Rule::OpenClosed(0.0, 300.0))
                            * KMH
                    }
                    (s, None) => self.num("control.set_speed_m_s", s, initial_speed, Rule::OpenClosed(0.0, 85.0)),
                };
                if set <= 0.0 {
                    self.err(
                        "control.set_speed_m_s",
                        "the set speed defaults to the initial speed, which is 0; give control.set_speed_m_s",
                    );
                }
                let p = &r.pid;
                let tau = self.num(
                    "control.pid.closed_loop_time_constant_s",
                    p.closed_loop_time_constant_s,
                    DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S,
                    Rule::OpenClosed(0.0, 1e3),
                );
                let ts = self.num(
                    "control.pid.sample_time_s",
                    p.sample_time_s,
                    DEFAULT_SAMPLE_TIME_S.min(duration),
                    Rule::OpenClosed(0.0, duration),
                );
                // Absent gains take the SIMC values for this vehicle at the set speed.
                let d = PidParams::simc(vehicle, retarder, set.max(0.1), tau, ts);
                let pid = PidParams {
                    kp: self.num("control.pid.kp", p.kp, d.kp, Rule::Closed(0.0, 1e4)),
                    ki: self.num("control.pid.ki", p.ki, d.ki, Rule::Closed(0.0, 1e4)),
                    kd: self.num("control.pid.kd", p.kd, d.kd, Rule::Closed(0.0, 1e4)),
                    sample_time_s: ts,
                };
                ControlMode::ConstantSpeed { set_speed_m_s: set, pid }
            }
            "current" => {
                unused(self, r.filling.is_some(), "control.filling");
                let current = match &r.current_a {
                    None => {
                        self.err(
                            "control.current_a",
                            "control.mode = \"current\" needs control.current_a (a number or a signal)",
                        );
                        Signal::Constant(0.0)
                    }
                    Some(v) => {
                        // The coil's rating (valve.max_current_a) bounds every current.
                        self.signal("control.current_a", v, Rule::Closed(0.0, rating)).unwrap_or(Signal::Constant(0.0))
                    }
                };
                ControlMode::Current { current }
            }
            _ => {
                unused(self, r.stage.is_some(), "control.stage");
                let demand = match &r.filling {
                    None => Signal::Constant(0.5),
                    Some(v) => {
                        self.signal("control.filling", v, Rule::Closed(0.0, 1.0)).unwrap_or(Signal::Constant(0.5))
                    }
                };
                ControlMode::Filling { demand }
            }
        };
        if mode_name != "constant_speed" && (r.set_speed_m_s.is_some() || r.set_speed_km_h.is_some()) {
            self.warn("control.set_speed_m_s", &format!("not used with control.mode = \"{mode_name}\""));
        }
        ControlParams { mode, max_current_a }
    }

    /// A signal: a number, or a table `{ kind = "step" | "ramp" | "sine" | "table", … }`.
    /// Every value the signal can take must satisfy `range`.
    fn signal(&mut self, key: &str, v: &toml::Value, range: Rule) -> Option<Signal> {
        let sig = match v {
            toml::Value::Integer(i) => Signal::Constant(*i as f64),
            toml::Value::Float(f) => Signal::Constant(*f),
            toml::Value::Table(t) => self.signal_table(key, t)?,
            other => {
                self.err(key, format!("expected a number or a signal table {{ kind = \"step\" | \"ramp\" | \"sine\" | \"table\", … }}, got {}", other.type_str()));
                return None;
            }
        };
        let (lo, hi) = sig.range();
        if !(range.ok(lo) && range.ok(hi)) {
            let what = if matches!(sig, Signal::Constant(_)) {
                format!("got {lo}")
            } else {
                format!("the signal spans [{}, {}]", tidy(lo), tidy(hi))
            };
            self.err(
                key,
                format!("expected values in {}, {what}", range.expected().trim_start_matches("a number in ")),
            );
            return None;
        }
        Some(sig)
    }

    fn signal_table(&mut self, key: &str, t: &toml::Table) -> Option<Signal> {
        let kind = match t.get("kind").and_then(|k| k.as_str()) {
            Some(k) => k.to_string(),
            None => {
                self.err(
                    &format!("{key}.kind"),
                    "a signal table needs kind = \"constant\" | \"step\" | \"ramp\" | \"sine\" | \"table\"",
                );
                return None;
            }
        };
        let allowed: &[&str] = match kind.as_str() {
            "constant" => &["kind", "value"],
            "step" => &["kind", "time_s", "before", "after"],
            "ramp" => &["kind", "start_s", "end_s", "from", "to"],
            "sine" => &["kind", "offset", "amplitude", "omega_rad_s", "phase_rad"],
            "table" => &["kind", "time_s", "value", "file", "hold"],
            other => {
                self.err(
                    &format!("{key}.kind"),
                    format!("expected \"constant\", \"step\", \"ramp\", \"sine\" or \"table\", got \"{other}\""),
                );
                return None;
            }
        };
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                self.err(
                    &format!("{key}.{k}"),
                    format!("unknown key `{k}` for a \"{kind}\" signal; expected {}", allowed[1..].join(", ")),
                );
                return None;
            }
        }
        let mut ok = true;
        let mut num = |ctx: &mut Ctx, name: &str, default: Option<f64>| -> f64 {
            let k = format!("{key}.{name}");
            match t.get(name) {
                Some(toml::Value::Float(f)) => {
                    ok &= ctx.check(&k, *f, Rule::Finite);
                    *f
                }
                Some(toml::Value::Integer(i)) => *i as f64,
                Some(other) => {
                    ctx.err(&k, format!("expected a number, got {}", other.type_str()));
                    ok = false;
                    0.0
                }
                None => default.unwrap_or_else(|| {
                    ctx.err(&k, format!("a \"{kind}\" signal needs {name}"));
                    ok = false;
                    0.0
                }),
            }
        };
        let sig = match kind.as_str() {
            "constant" => Signal::Constant(num(self, "value", None)),
            "step" => Signal::Step {
                time_s: num(self, "time_s", None),
                before: num(self, "before", None),
                after: num(self, "after", None),
            },
            "ramp" => {
                let s = Signal::Ramp {
                    start_s: num(self, "start_s", None),
                    end_s: num(self, "end_s", None),
                    from: num(self, "from", None),
                    to: num(self, "to", None),
                };
                if let Signal::Ramp { start_s, end_s, .. } = s {
                    if end_s <= start_s {
                        self.err(&format!("{key}.end_s"), format!("expected end_s > start_s = {start_s}, got {end_s}"));
                        return None;
                    }
                }
                s
            }
            "sine" => Signal::Sine {
                offset: num(self, "offset", None),
                amplitude: num(self, "amplitude", None),
                omega_rad_s: num(self, "omega_rad_s", None),
                phase_rad: num(self, "phase_rad", Some(0.0)),
            },
            _ => {
                let hold = match t.get("hold") {
                    None => false,
                    Some(toml::Value::Boolean(b)) => *b,
                    Some(_) => {
                        self.err(&format!("{key}.hold"), "expected true or false");
                        return None;
                    }
                };
                let (times, values) = match (t.get("file"), t.get("time_s"), t.get("value")) {
                    (Some(toml::Value::String(f)), None, None) => match read_signal_csv(&self.path(f)) {
                        Ok(tv) => tv,
                        Err(e) => {
                            self.err(&format!("{key}.file"), e);
                            return None;
                        }
                    },
                    (None, Some(ts), Some(vs)) => {
                        (self.num_array(&format!("{key}.time_s"), ts)?, self.num_array(&format!("{key}.value"), vs)?)
                    }
                    _ => {
                        self.err(
                            key,
                            "a \"table\" signal needs either file = \"….csv\" or both time_s = […] and value = […]",
                        );
                        return None;
                    }
                };
                if times.len() != values.len() || times.is_empty() {
                    self.err(
                        key,
                        format!(
                            "expected equally long, non-empty time_s and value, got {} and {}",
                            times.len(),
                            values.len()
                        ),
                    );
                    return None;
                }
                if times.windows(2).any(|w| w[1] <= w[0]) {
                    self.err(&format!("{key}.time_s"), "expected strictly increasing times");
                    return None;
                }
                Signal::Table { time_s: times, value: values, hold }
            }
        };
        ok.then_some(sig)
    }

    fn num_array(&mut self, key: &str, v: &toml::Value) -> Option<Vec<f64>> {
        let arr = match v.as_array() {
            Some(a) => a,
            None => {
                self.err(key, format!("expected an array of numbers, got {}", v.type_str()));
                return None;
            }
        };
        let mut out = Vec::with_capacity(arr.len());
        for (i, x) in arr.iter().enumerate() {
            let k = format!("{key}[{i}]");
            let f = match x {
                toml::Value::Integer(n) => *n as f64,
                toml::Value::Float(f) => *f,
                other => {
                    self.err(&k, format!("expected a number, got {}", other.type_str()));
                    return None;
                }
            };
            if !self.check(&k, f, Rule::Finite) {
                return None;
            }
            out.push(f);
        }
        Some(out)
    }
}

/// A range bound as a person writes it: `0.01`, `300`, `1e-7`, `3e5`.
pub(crate) fn short(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A number rounded to 1e-9 for messages (so 0.5 − 0.7 reads −0.2).
fn tidy(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// Refuses a profile (as simulated, after smoothing over `window` m) with a piece steeper
/// than `route.grade_percent` allows, naming the file line where the piece starts.
fn check_steepness(pts: &[ProfilePoint], lines: &[usize], file: &str, window: f64, what: &str) -> Result<(), String> {
    match routefile::steep_piece(pts) {
        None => Ok(()),
        Some((i, g)) => {
            let (a, b) = (pts[i], pts[i + 1]);
            let smoothed = if window > 0.0 { format!(" after smoothing over {window} m") } else { String::new() };
            Err(format!(
                "{file}:{}: the elevation changes by {:.2} m over {:.2} m from this {what} to the next (lines {}–{}){smoothed}: a grade of {:.1} %, outside ±{} % (the limit of route.grade_percent)",
                lines[i],
                b.value - a.value,
                b.distance_m - a.distance_m,
                lines[i],
                lines[i + 1],
                g,
                routefile::MAX_GRADE_PERCENT
            ))
        }
    }
}

fn self_z0(r: &RawRoute) -> f64 {
    r.start_elevation_m.filter(|z| z.is_finite()).unwrap_or(0.0)
}

fn shift_elevation(rt: &mut Route, z0: f64) {
    rt.start_elevation_m = z0;
    if let retarder_core::route::RouteProfile::Segments { segments } = &mut rt.profile {
        for s in segments {
            s.start_elevation_m += z0;
        }
    }
}

/// The route's intrinsic length (segments and files), None for unbounded forms.
fn route_own_length(route: &Route, r: &RawRoute) -> Option<f64> {
    if r.segments.is_some() || r.file.is_some() {
        route.length_m
    } else {
        None
    }
}

/// Reads a `time_s,value` CSV for table signals.
fn read_signal_csv(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let text = crate::text::read_text(path)?;
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| e.to_string())?.clone();
    let tcol = header
        .iter()
        .position(|h| h == "time_s")
        .ok_or_else(|| format!("{}: the header must name 'time_s' and a value column", path.display()))?;
    let vcol = (0..header.len()).find(|&i| i != tcol).ok_or_else(|| format!("{}: no value column", path.display()))?;
    let (mut ts, mut vs) = (vec![], vec![]);
    for rec in rdr.records() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        let line = rec.position().map_or(0, |p| routefile::line_of(&text, p.byte()));
        let parse = |i: usize| -> Result<f64, String> {
            rec.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{}:{line}: not a finite number", path.display()))
        };
        ts.push(parse(tcol)?);
        vs.push(parse(vcol)?);
    }
    Ok((ts, vs))
}

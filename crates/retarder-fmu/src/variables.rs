//! The FMU's variables for a scenario: the level's output columns, its inputs with their
//! `use_…` switches, and the scenario's parameters. A variable's value reference is its index
//! in [`table`], so the model description and the library agree by construction.

use crate::units::{self, Unit};
use retarder_core::control::ControlMode;
use retarder_core::params::{self, Value};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::{full_level, valve_level, vehicle_level};

/// An input a host may drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The commanded coil current [A] (valve, brake), instead of `control.current_a`.
    Current,
    /// The rotor (propshaft) speed [rad/s] (brake), instead of `rotor_speed_rad_s`.
    RotorSpeed,
    /// The stage switch (full, stage mode): 0 off, k the k-th of `control.stage_demands`.
    Stage,
    /// The brake demand in [0, 1] (full), instead of the control mode's.
    Demand,
    /// The road grade [%] (full), instead of the route's (the run then has no route end).
    Grade,
}

impl Input {
    /// The input's name.
    pub fn name(self) -> &'static str {
        match self {
            Input::Current => "current_in_a",
            Input::RotorSpeed => "rotor_speed_in_rad_s",
            Input::Stage => "stage_in",
            Input::Demand => "demand_in",
            Input::Grade => "grade_in_percent",
        }
    }

    /// What it is.
    pub fn doc(self) -> &'static str {
        match self {
            Input::Current => "commanded coil current, used when use_current_in",
            Input::RotorSpeed => "rotor speed, used when use_rotor_speed_in",
            Input::Stage => "stage switch (0 off, k: control.stage_demands[k-1]), used when use_stage_in",
            Input::Demand => "brake demand 0..1 through torque limit and derating, used when use_demand_in",
            Input::Grade => "road grade (negative downhill), used when use_grade_in",
        }
    }

    /// The inputs of a level.
    pub fn of_level(level: ModelLevel) -> &'static [Input] {
        match level {
            ModelLevel::Valve => &[Input::Current],
            ModelLevel::Brake => &[Input::Current, Input::RotorSpeed],
            ModelLevel::Full => &[Input::Stage, Input::Demand, Input::Grade],
            ModelLevel::Vehicle => &[],
        }
    }
}

/// A variable's FMI type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
}

/// What a variable is.
#[derive(Debug, Clone, PartialEq)]
pub enum Role {
    /// The level's output column of this index.
    Output(usize),
    /// An input.
    Input(Input),
    /// The switch that makes an input act.
    Switch(Input),
    /// A scenario parameter (its key).
    Parameter(&'static str),
}

/// One FMI variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Its type.
    pub kind: Kind,
    /// Start value (Booleans as 0/1; outputs: the value at t = 0 is computed).
    pub start: f64,
    /// Unit, from the name's suffix.
    pub unit: Option<Unit>,
    /// One line saying what it is.
    pub description: String,
}

/// The output columns of a level.
pub fn columns(level: ModelLevel) -> Vec<&'static str> {
    match level {
        ModelLevel::Valve => valve_level::columns(false),
        ModelLevel::Brake => valve_level::columns(true),
        ModelLevel::Full => {
            let mut c = vehicle_level::COLUMNS.to_vec();
            c.extend_from_slice(full_level::EXTRA_COLUMNS);
            c
        }
        ModelLevel::Vehicle => vec![],
    }
}

/// An input's start value: what the scenario has at t = 0.
fn input_start(sc: &Scenario, input: Input) -> f64 {
    match input {
        Input::Current => match &sc.control.mode {
            ControlMode::Current { current } => current.value(0.0),
            _ => 0.0,
        },
        Input::RotorSpeed => sc.rotor_speed.value(0.0),
        Input::Stage => match &sc.control.mode {
            ControlMode::Stage { stage, .. } => *stage as f64,
            _ => 0.0,
        },
        Input::Demand => 0.0,
        Input::Grade => sc.route.grade_at(sc.initial.distance_m),
    }
}

/// The variables of a scenario's FMU, in value-reference order; an error if its level has
/// no FMU (the vehicle level: use `full`).
pub fn table(sc: &Scenario) -> Result<Vec<Variable>, String> {
    if sc.level == ModelLevel::Vehicle {
        return Err("an FMU is made of model.level = \"full\", \"brake\" or \"valve\"; the vehicle level's brake is a filling map without the valve (use model.level = \"full\" for the vehicle with the whole chain)".into());
    }
    if sc.engine_brake.fitted() {
        return Err("engine_brake.kind: the FMU does not carry an engine brake yet (its variables are those of the chain without one); export the scenario with engine_brake.kind = \"none\"".into());
    }
    if sc.retarder_oil.lumped {
        return Err("retarder_oil.model: the FMU does not carry the retarder's oil lump yet; export the scenario with retarder_oil.model = \"none\"".into());
    }
    let mut vars = vec![];
    for (k, c) in columns(sc.level).into_iter().enumerate() {
        vars.push(Variable {
            name: c.to_string(),
            role: Role::Output(k),
            kind: Kind::Real,
            start: 0.0,
            unit: units::of_name(c),
            description: format!("output column {c} of timeseries.csv"),
        });
    }
    for &input in Input::of_level(sc.level) {
        vars.push(Variable {
            name: input.name().into(),
            role: Role::Input(input),
            kind: if input == Input::Stage { Kind::Integer } else { Kind::Real },
            start: input_start(sc, input),
            unit: units::of_name(input.name()),
            description: input.doc().into(),
        });
    }
    for &input in Input::of_level(sc.level) {
        vars.push(Variable {
            name: switch_name(input),
            role: Role::Switch(input),
            kind: Kind::Boolean,
            start: 0.0,
            unit: None,
            description: format!("drive the run with the input {} instead of the scenario", input.name()),
        });
    }
    for p in params::params() {
        if p.alias_of.is_some() || !p.applies(sc) {
            continue;
        }
        let (kind, start) = match params::resolve::value_of(p, sc) {
            Some(Value::Num(x)) if x.is_finite() => (Kind::Real, x),
            Some(Value::Int(i)) => (Kind::Integer, i as f64),
            Some(Value::Bool(b)) => (Kind::Boolean, f64::from(u8::from(b))),
            _ => continue,
        };
        vars.push(Variable {
            name: p.key.to_string(),
            role: Role::Parameter(p.key),
            kind,
            start,
            unit: units::of_name(p.key),
            description: p.doc.to_string(),
        });
    }
    Ok(vars)
}

/// The name of an input's switch, `use_<input without its unit>`.
pub fn switch_name(input: Input) -> String {
    let n = input.name();
    let base = ["_a", "_rad_s", "_percent"].iter().find_map(|s| n.strip_suffix(s)).unwrap_or(n);
    format!("use_{base}")
}

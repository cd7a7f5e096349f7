//! One FMU instance: its scenario and parameter settings, its inputs, its run, and the FMI
//! state machine (instantiated → initialisation → stepping → terminated). Every error is a
//! message for the host's logger; nothing here panics on a host's input.

use crate::stepper::{build, Inputs, Stepping};
use crate::variables::{table, Input, Kind, Role, Variable};
use retarder_core::route::Route;
use retarder_core::scenario::Scenario;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Where an instance is in FMI's state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After `fmi2Instantiate` (and `fmi2Reset`).
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    Stepping,
    /// After `fmi2Terminate`.
    Terminated,
}

/// What a step did.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// Reached the communication point.
    Done,
    /// The run ended before it (route end, vehicle stopped, the scenario's duration): the
    /// reason; the outputs are those of the end.
    Ended(String),
}

/// One instance.
pub struct Instance {
    /// The scenario file's text (`resources/scenario.json`).
    base_text: String,
    base_dir: PathBuf,
    /// The variables, by value reference.
    pub vars: Vec<Variable>,
    /// Parameters set by the host: key → value text.
    sets: BTreeMap<String, String>,
    /// Values of inputs, switches and parameters, by value reference.
    values: Vec<f64>,
    /// Where it is.
    pub phase: Phase,
    stop_time: Option<f64>,
    run: Option<Box<dyn Stepping>>,
    /// The current communication point [s].
    pub time: f64,
    outputs: Vec<f64>,
    /// Whether the run ended (`fmi2Terminated` status).
    pub ended: bool,
    inputs_dirty: bool,
    /// Whether a parameter or switch changed since the run was built.
    stale: bool,
}

fn load(text: &str, dir: &Path, sets: &[String]) -> Result<Scenario, String> {
    retarder_io::validate::load_json_str(text, "scenario.json", "scenario", dir, sets)
        .map(|l| l.scenario)
        .map_err(|e| e.one_line())
}

impl Instance {
    /// An instance of the FMU whose resources are in `resources` (its `scenario.json`);
    /// `guid` must be the model description's.
    pub fn new(guid: &str, resources: &Path) -> Result<Self, String> {
        let path = resources.join("scenario.json");
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let want = crate::description::guid(&text);
        if guid != want {
            return Err(format!("GUID {guid} is not this FMU's ({want}): the model description and resources/scenario.json do not belong together"));
        }
        let sc = load(&text, resources, &[])?;
        let vars = table(&sc)?;
        let values = vars.iter().map(|v| v.start).collect();
        Ok(Self {
            base_text: text,
            base_dir: resources.to_path_buf(),
            vars,
            sets: BTreeMap::new(),
            values,
            phase: Phase::Instantiated,
            stop_time: None,
            run: None,
            time: 0.0,
            outputs: vec![],
            ended: false,
            inputs_dirty: true,
            stale: true,
        })
    }

    /// Back to the state after instantiation, parameters at their start values.
    pub fn reset(&mut self) {
        self.sets.clear();
        self.values = self.vars.iter().map(|v| v.start).collect();
        self.phase = Phase::Instantiated;
        self.stop_time = None;
        self.run = None;
        self.time = 0.0;
        self.outputs.clear();
        self.ended = false;
        self.inputs_dirty = true;
        self.stale = true;
    }

    fn var(&self, vr: u32) -> Result<&Variable, String> {
        self.vars.get(vr as usize).ok_or_else(|| format!("no variable with value reference {vr}"))
    }

    /// `fmi2SetupExperiment`: the stop time, if the host defines one, ends the run there.
    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<(), String> {
        if self.phase != Phase::Instantiated {
            return Err("fmi2SetupExperiment is only allowed after fmi2Instantiate".into());
        }
        if start != 0.0 {
            return Err(format!("the start time must be 0 (the scenario's t = 0), got {start}"));
        }
        if let Some(s) = stop {
            if !(s.is_finite() && s > 0.0) {
                return Err(format!("the stop time must be a positive finite number, got {s}"));
            }
        }
        self.stop_time = stop;
        Ok(())
    }

    /// The overrides of the host's parameters, then the run's duration.
    fn all_sets(&self) -> Vec<String> {
        let mut s: Vec<String> = self.sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        if let Some(stop) = self.stop_time {
            s.push(format!("simulation.duration_s={stop:?}"));
        }
        s
    }

    fn scenario(&self) -> Result<Scenario, String> {
        let mut sc = load(&self.base_text, &self.base_dir, &self.all_sets())?;
        // The output grid of `simulate` does not exist here (outputs are read at the host's
        // points): one row, so that no row count limits the run.
        sc.simulation.output_interval_s = sc.simulation.duration_s;
        let used =
            |i: Input| self.vars.iter().position(|v| v.role == Role::Switch(i)).is_some_and(|k| self.values[k] != 0.0);
        if used(Input::Grade) {
            // The host's grade replaces the route: no route end.
            sc.route = Route::constant(sc.route.grade_at(sc.initial.distance_m), None);
        }
        if used(Input::Stage) && !matches!(sc.control.mode, retarder_core::control::ControlMode::Stage { .. }) {
            return Err("use_stage_in needs control.mode = \"stage\" (its control.stage_demands give each stage's demand); use demand_in for a demand".into());
        }
        // `build` checks it (after the route's replacement).
        Ok(sc)
    }

    /// Sets a value (any type, as f64; Booleans 0/1).
    pub fn set(&mut self, vr: u32, kind: Kind, value: f64) -> Result<(), String> {
        let v = self.var(vr)?.clone();
        if v.kind != kind {
            return Err(format!("{} is of type {:?}, not {kind:?}", v.name, v.kind));
        }
        match v.role {
            Role::Output(_) => Err(format!("{} is an output; it cannot be set", v.name)),
            Role::Input(_) => {
                if !value.is_finite() {
                    return Err(format!("{}: expected a finite number, got {value}", v.name));
                }
                self.values[vr as usize] = value;
                self.inputs_dirty = true;
                Ok(())
            }
            Role::Switch(_) | Role::Parameter(_) => {
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) {
                    return Err(format!("{} is a fixed parameter: set it before fmi2ExitInitializationMode", v.name));
                }
                if let Role::Parameter(key) = v.role {
                    let text = match kind {
                        Kind::Boolean => (if value != 0.0 { "true" } else { "false" }).to_string(),
                        Kind::Integer => format!("{}", value as i64),
                        Kind::Real => format!("{value:?}"),
                    };
                    let old = self.sets.insert(key.to_string(), text);
                    // Checked at once, as `retarder check` would: a bad value is refused.
                    if let Err(e) = load(&self.base_text, &self.base_dir, &self.all_sets()) {
                        match old {
                            Some(o) => self.sets.insert(key.to_string(), o),
                            None => self.sets.remove(key),
                        };
                        return Err(e);
                    }
                }
                self.values[vr as usize] = value;
                self.stale = true;
                Ok(())
            }
        }
    }

    /// Reads a value (outputs at the current communication point).
    pub fn get(&mut self, vr: u32, kind: Kind) -> Result<f64, String> {
        let v = self.var(vr)?;
        if v.kind != kind {
            return Err(format!("{} is of type {:?}, not {kind:?}", v.name, v.kind));
        }
        match v.role {
            Role::Output(k) => {
                if self.outputs.is_empty() {
                    self.prepare()?;
                }
                Ok(self.outputs.get(k).copied().unwrap_or(0.0))
            }
            _ => Ok(self.values[vr as usize]),
        }
    }

    fn inputs(&self) -> Inputs {
        let mut inp = Inputs::default();
        for (k, v) in self.vars.iter().enumerate() {
            match v.role {
                Role::Input(i) => inp.value[Inputs::index(i)] = self.values[k],
                Role::Switch(i) => inp.used[Inputs::index(i)] = self.values[k] != 0.0,
                _ => {}
            }
        }
        inp
    }

    /// Builds the run from the parameters as they are, with the inputs at t = 0.
    fn prepare(&mut self) -> Result<(), String> {
        let mut run = build(self.scenario()?)?;
        run.apply(0.0, &self.inputs());
        self.inputs_dirty = false;
        run.outputs(0.0, &mut self.outputs);
        self.run = Some(run);
        self.time = 0.0;
        self.ended = false;
        self.stale = false;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`: every parameter is checked together.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Instantiated {
            return Err("fmi2EnterInitializationMode is only allowed after fmi2Instantiate or fmi2Reset".into());
        }
        self.prepare()?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: the run starts with the parameters and inputs set.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Initialization {
            return Err("fmi2ExitInitializationMode is only allowed in initialization mode".into());
        }
        // Built again only if a parameter, switch or input changed since
        // fmi2EnterInitializationMode built it.
        if self.stale || self.inputs_dirty {
            self.prepare()?;
        }
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// `fmi2DoStep` from `t` by `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome, String> {
        if self.phase != Phase::Stepping {
            return Err("fmi2DoStep is only allowed after fmi2ExitInitializationMode".into());
        }
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("the communication step must be positive, got {h}"));
        }
        if (t - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            return Err(format!("the step starts at {t} s but the FMU stands at {} s", self.time));
        }
        if self.ended {
            return Ok(StepOutcome::Ended(format!("the run ended at {} s", self.time)));
        }
        let inputs = self.inputs();
        let run = self.run.as_mut().ok_or("the FMU has no run (initialisation failed)")?;
        if self.inputs_dirty {
            run.apply(self.time, &inputs);
            self.inputs_dirty = false;
        }
        let target = t + h;
        let ended = run.advance(target)?;
        match (ended, run.end_time()) {
            (Some(reason), Some(end)) if end < target - 1e-9 * target.abs().max(1.0) => {
                self.time = end;
                self.ended = true;
                run.outputs(end, &mut self.outputs);
                Ok(StepOutcome::Ended(format!("the run ended at {end} s ({reason:?})")))
            }
            _ => {
                self.time = target;
                run.outputs(target, &mut self.outputs);
                Ok(StepOutcome::Done)
            }
        }
    }
}

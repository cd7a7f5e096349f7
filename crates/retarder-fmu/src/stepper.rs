//! A level's model and the hybrid driver, advanced from one communication point to the next.

use crate::variables::Input;
use retarder_core::control::ControlMode;
use retarder_core::scenario::{ModelLevel, Scenario, ScenarioRef, SimulationParams};
use retarder_core::sim::full_level::{self, FullState, FullSystem};
use retarder_core::sim::hybrid::{method_of, Driver, Model};
use retarder_core::sim::valve_level::{self, ValveState, ValveSystem};
use retarder_core::sim::{Discard, EndReason};
use retarder_core::solver::{Dopri5, Integrator, Method, Radau5, TrBdf2};
use std::sync::Arc;

/// The inputs a host set and whether each acts (its `use_…` switch).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// Value of each [`Input`] (by its index in [`Inputs::index`]).
    pub value: [f64; 5],
    /// Whether it acts.
    pub used: [bool; 5],
}

impl Inputs {
    /// The slot of an input.
    pub fn index(input: Input) -> usize {
        match input {
            Input::Current => 0,
            Input::RotorSpeed => 1,
            Input::Stage => 2,
            Input::Demand => 3,
            Input::Grade => 4,
        }
    }

    /// The input's value if it acts.
    pub fn get(&self, input: Input) -> Option<f64> {
        let i = Self::index(input);
        self.used[i].then_some(self.value[i])
    }
}

/// A model whose inputs a host may set.
trait Driven<const N: usize>: Model<N> {
    /// Takes the inputs at `(t, y)`; whether the continuous model changed (the integrator
    /// must restart at `t`).
    fn apply(&mut self, t: f64, y: &[f64; N], inputs: &Inputs) -> bool;
}

impl Driven<{ valve_level::N }> for ValveSystem<'_> {
    fn apply(&mut self, t: f64, y: &[f64; valve_level::N], inputs: &Inputs) -> bool {
        let (i, w) = (inputs.get(Input::Current), inputs.get(Input::RotorSpeed));
        if i == self.current_override_a && w == self.rotor_speed_override_rad_s {
            return false;
        }
        self.current_override_a = i;
        self.rotor_speed_override_rad_s = w;
        // The inputs jumped: modes whose switching condition now holds switch.
        let st = ValveState::unpack(y);
        let e = self.evaluate(t, &st);
        self.actuator.resettle(&e, &st);
        true
    }
}

/// The demand of the stage switch at `k` (0: off).
fn stage_demand(sc: &Scenario, k: f64) -> f64 {
    match &sc.control.mode {
        ControlMode::Stage { demands, .. } if k >= 1.0 => demands.get(k as usize - 1).copied().unwrap_or(1.0),
        _ => 0.0,
    }
}

impl Driven<{ full_level::N }> for FullSystem<'_> {
    fn apply(&mut self, t: f64, y: &[f64; full_level::N], inputs: &Inputs) -> bool {
        // The lever and the stage switch act at the control unit's next sample, as in a
        // vehicle (at t = 0 that is now: the first sample); the demand input wins over the
        // stage switch when both are used.
        let stage = inputs.get(Input::Stage).map(|k| stage_demand(self.scenario(), k));
        let demand = inputs.get(Input::Demand).or(stage);
        let resample = t == 0.0 && demand != self.unit.demand_override;
        self.unit.demand_override = demand;
        let g = inputs.get(Input::Grade);
        let regraded = g != self.mode.grade_override_percent;
        self.mode.grade_override_percent = g;
        if resample {
            self.sample_unit(t, y);
        }
        resample || regraded
    }
}

/// A level's run, advanced by the host.
pub trait Stepping: Send {
    /// Advances to `until` (or the run's end): `Some(reason)` once it ended.
    fn advance(&mut self, until: f64) -> Result<Option<EndReason>, String>;
    /// The output row at `t` (a communication point not after the integrator's time).
    fn outputs(&self, t: f64, out: &mut Vec<f64>);
    /// Takes the inputs at `t`, restarting the integration there if they changed it.
    fn apply(&mut self, t: f64, inputs: &Inputs);
    /// The run's end time if it ended.
    fn end_time(&self) -> Option<f64>;
}

/// A model (which shares ownership of its scenario: no borrow into this value) and its driver.
struct Stepper<const N: usize, M: Driven<N>, I: Integrator<N>> {
    model: M,
    driver: Driver<N, I>,
}

impl<const N: usize, M: Driven<N> + Send, I: Integrator<N>> Stepping for Stepper<N, M, I>
where
    Driver<N, I>: Send,
{
    fn advance(&mut self, until: f64) -> Result<Option<EndReason>, String> {
        self.driver.advance(&mut self.model, until, &mut |_| {}, &mut Discard).map_err(|e| e.to_string())
    }

    fn outputs(&self, t: f64, out: &mut Vec<f64>) {
        out.clear();
        let t = t.min(self.driver.now());
        self.model.row(t, &self.driver.state_at(t), out);
    }

    fn apply(&mut self, t: f64, inputs: &Inputs) {
        let y = self.driver.state_at(t);
        if self.model.apply(t, &y, inputs) {
            self.driver.restart_at(t);
        }
    }

    fn end_time(&self) -> Option<f64> {
        self.driver.ended().map(|_| self.driver.now())
    }
}

fn boxed<const N: usize, M: Driven<N> + Send + 'static>(
    model: M,
    y0: [f64; N],
    sim: &SimulationParams,
    default: Method,
) -> Result<Box<dyn Stepping>, String> {
    fn make<const N: usize, M: Driven<N> + Send + 'static, I: Integrator<N> + 'static>(
        model: M,
        y0: [f64; N],
        sim: &SimulationParams,
    ) -> Result<Box<dyn Stepping>, String>
    where
        Driver<N, I>: Send,
    {
        let driver = Driver::<N, I>::start(&model, y0, sim, &mut Discard).map_err(|e| e.to_string())?;
        Ok(Box::new(Stepper { model, driver }))
    }
    match method_of(sim, default) {
        Method::TrBdf2 => make::<N, M, TrBdf2<N>>(model, y0, sim),
        Method::Radau5 => make::<N, M, Radau5<N>>(model, y0, sim),
        _ => make::<N, M, Dopri5<N>>(model, y0, sim),
    }
}

/// The run of a checked scenario (the defaults of `retarder simulate`: Radau IIA for the
/// valve and brake, TR-BDF2 for the full level). The model shares the scenario
/// ([`ScenarioRef::Shared`]): the stepper may move and be sent to another thread freely.
pub fn build(scenario: Scenario) -> Result<Box<dyn Stepping>, String> {
    scenario.check().map_err(|v| v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))?;
    crate::variables::table(&scenario)?;
    let sc = Arc::new(scenario);
    let sim = sc.simulation;
    match sc.level {
        ModelLevel::Valve | ModelLevel::Brake => {
            let (sys, x0) = ValveSystem::start(ScenarioRef::Shared(sc)).map_err(|e| e.to_string())?;
            boxed(sys, x0.pack(), &sim, Method::Radau5)
        }
        ModelLevel::Full => {
            let (sys, x0): (FullSystem<'static>, FullState<f64>) = FullSystem::new(ScenarioRef::Shared(sc));
            boxed(sys, x0.pack(), &sim, Method::TrBdf2)
        }
        ModelLevel::Vehicle => Err("the vehicle level has no FMU (use model.level = \"full\")".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stepper moved between advances (into a Vec and out, into a fresh box) gives the rows
    /// of one that stays put: the model's scenario does not move with its owner.
    #[test]
    fn a_moved_stepper_steps_as_one_that_stays() {
        let mut sc = Scenario { level: ModelLevel::Full, ..Scenario::default() };
        sc.simulation.duration_s = 3.0;
        let mut still = build(sc.clone()).unwrap();
        let mut moved = vec![build(sc).unwrap()];
        still.advance(1.0).unwrap();
        moved[0].advance(1.0).unwrap();
        let mut moved = Box::new(moved.pop().unwrap());
        still.advance(2.5).unwrap();
        moved.advance(2.5).unwrap();
        let (mut a, mut b) = (vec![], vec![]);
        still.outputs(2.5, &mut a);
        moved.outputs(2.5, &mut b);
        assert!(!a.is_empty());
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
}

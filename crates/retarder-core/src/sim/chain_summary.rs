//! What a full-level run reports: the vehicle's figures, the heat, the service brakes, the
//! brake's response, the energy shares and a one-line verdict.

use super::hybrid::Run;
use super::sink::{column_index, OutputError, RowSink};
use super::summary::{summarize as vehicle_summary, RunSummary, SummaryInput, VehicleFigures};
use super::valve_level;
use crate::constants::KMH;
use crate::control::{ControlMode, Signal};
use crate::scenario::{ModelLevel, Scenario};
use crate::thermal::ZERO_C_K;
use schemars::JsonSchema;
use serde::Serialize;

/// The coolant and the derating.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
pub struct ThermalFigures {
    /// When the control unit first derated the retarder [s] (null: never).
    pub derating_start_time_s: Option<f64>,
    /// Where it first derated [m] (null: never).
    pub derating_start_distance_m: Option<f64>,
    /// The lowest derate factor of the run [-].
    pub min_derate_factor: f64,
    /// Highest coolant temperature [°C].
    pub peak_coolant_temperature_c: f64,
    /// Coolant temperature at the end [°C].
    pub final_coolant_temperature_c: f64,
    /// Heat the retarder put into the coolant, `∫P_ret dt` [J].
    pub retarder_heat_j: f64,
    /// Heat the radiator rejected [J].
    pub radiator_heat_j: f64,
    /// Heat the driveline part composed into the run put into the coolant (sim::part; absent
    /// without one) [J].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part_heat_j: Option<f64>,
    /// `|∫P_ret dt + ∫P_eng dt (+ ∫Q_P dt) − C·ΔT − ∫Q_rad dt|` over the largest term [-]: the
    /// coolant's heat balance, zero to the integration error.
    pub heat_balance_relative_residual: f64,
    /// Retarder power the coolant takes for ever without derating: the open radiator at the
    /// derating temperature less the engine's heat [W].
    pub sustained_power_w: f64,
    /// The retarder's oil (absent without an oil lump, `retarder_oil.model = "none"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retarder_oil: Option<OilFigures>,
}

/// The retarder's oil and its protection (docs/brakes.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
pub struct OilFigures {
    /// Highest oil temperature [°C].
    pub peak_temperature_c: f64,
    /// When the oil protection first lowered the retarder's ceiling [s] (null: never).
    pub protection_start_time_s: Option<f64>,
    /// Where it first did [m] (null: never).
    pub protection_start_distance_m: Option<f64>,
    /// The lowest oil derate factor of the run [-].
    pub min_derate_factor: f64,
}

/// The service brakes' heat.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
pub struct BrakeHeatFigures {
    /// Highest brake temperature [°C].
    pub peak_temperature_c: f64,
    /// Whether the brakes went above the fade temperature.
    pub fade_warning: bool,
    /// Where they first went above it [m] (null: never).
    pub fade_start_distance_m: Option<f64>,
    /// Where the driver first used them [m] (null: never).
    pub first_use_distance_m: Option<f64>,
}

/// The brake's own response at its nominal speed (a brake-level run of the same brake).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
pub struct ResponseFigures {
    /// Rotor speed of the test [rad/s].
    pub rotor_speed_rad_s: f64,
    /// 90 % of the torque change after a current step 0 → control.max_current_a [s].
    pub apply_time_s: Option<f64>,
    /// 90 % of the torque change after the step back to 0 [s].
    pub release_time_s: Option<f64>,
    /// Whether both are within the paper's 1 s.
    pub meets_1_s_requirement: Option<bool>,
}

/// Shares of the gravity work (plus the kinetic energy given up) [-].
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct EnergyShares {
    /// Retarder [-].
    pub retarder: f64,
    /// Engine drag [-].
    pub engine_drag: f64,
    /// Air drag [-].
    pub air: f64,
    /// Rolling resistance [-].
    pub rolling: f64,
    /// Service brakes [-].
    pub service_brakes: f64,
    /// Final drive [-].
    pub final_drive: f64,
    /// The driveline part composed into the run (sim::part; absent without one; all its
    /// members together) [-].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part: Option<f64>,
    /// Each member of the driveline part by its name (`engine_brake`; absent without a part) [-].
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub by_part: std::collections::BTreeMap<String, f64>,
}

/// Everything `summary.json` reports for a full-level run.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct FullSummary {
    /// The vehicle's figures (as at the vehicle level).
    #[serde(flatten)]
    pub vehicle: RunSummary,
    /// One line: does the retarder hold the speed, where the service brakes are needed, fade,
    /// derating, a runaway.
    pub verdict: String,
    /// The verdict's class: "pass", "warning" (the service brakes are needed, or the set speed
    /// is never reached) or "fail" (fade, the speed not held, a runaway, an engine over-speed,
    /// a boiling coolant).
    pub verdict_class: VerdictClass,
    /// The coolant and the derating.
    pub thermal: ThermalFigures,
    /// The service brakes' heat.
    pub service_brakes: BrakeHeatFigures,
    /// The brake's apply and release times.
    pub brake_response: ResponseFigures,
    /// Shares of the energy taken by each brake and loss.
    pub energy_shares: EnergyShares,
    /// Where the highest speed was reached [m].
    pub max_speed_distance_m: f64,
    /// Time above the set speed plus the driver's margin (constant-speed mode) [s].
    pub time_above_limit_s: f64,
}

/// How a verdict reads at a glance (the colour of the report's verdict box).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VerdictClass {
    /// The endurance brakes do what was asked.
    Pass,
    /// The run needs the service brakes (without fade), or never reaches its set speed.
    Warning,
    /// Fade, a speed not held, a runaway, an engine over-speed or a boiling coolant.
    Fail,
}

/// Column indices the chain's figures read.
#[derive(Debug, Clone, Copy, Default)]
struct Cols {
    t: usize,
    x: usize,
    v: usize,
    derate: usize,
    coolant: usize,
    /// The oil's temperature and derate factor (with an oil lump).
    oil: Option<(usize, usize)>,
    brake_t: usize,
    service: usize,
    vset: usize,
    demand: usize,
}

/// The full level's figures, accumulated row by row (a [`RowSink`]), the vehicle's with them.
#[derive(Debug, Clone)]
pub struct ChainFigures<'a> {
    sc: &'a Scenario,
    /// The vehicle's figures.
    pub vehicle: VehicleFigures<'a>,
    constant_speed: bool,
    c: Cols,
    /// Where and when the derate factor first fell under 1: (t, x).
    derating_start: Option<(f64, f64)>,
    min_derate: f64,
    coolant_max: f64,
    brake_t_max: f64,
    fade_start_x: Option<f64>,
    first_use_x: Option<f64>,
    /// Time, and whether the speed was above the set speed plus the margin, of the last row.
    prev_above: Option<(f64, bool)>,
    time_above: f64,
    /// The brake demand of the last row.
    last_demand: f64,
    /// The oil's figures so far (with an oil lump).
    oil: Option<OilFigures>,
}

impl<'a> ChainFigures<'a> {
    /// Figures of a full-level run of `sc`.
    pub fn new(sc: &'a Scenario) -> Self {
        let set_speed = set_speed(sc);
        Self {
            sc,
            vehicle: VehicleFigures::new(sc, set_speed),
            constant_speed: set_speed.is_some(),
            c: Cols::default(),
            derating_start: None,
            min_derate: 1.0,
            coolant_max: f64::NEG_INFINITY,
            brake_t_max: f64::NEG_INFINITY,
            fade_start_x: None,
            first_use_x: None,
            prev_above: None,
            time_above: 0.0,
            last_demand: 0.0,
            oil: None,
        }
    }
}

fn set_speed(sc: &Scenario) -> Option<f64> {
    sc.control.mode.set_speed_m_s()
}

impl RowSink for ChainFigures<'_> {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        self.vehicle.begin(columns)?;
        let i = |n| column_index(columns, n);
        self.c = Cols {
            t: i("time_s"),
            x: i("distance_m"),
            v: i("speed_km_h"),
            derate: i("derate_factor"),
            coolant: i("coolant_temperature_c"),
            brake_t: i("service_brake_temperature_c"),
            service: i("service_brake_force_n"),
            vset: i("set_speed_km_h"),
            demand: i("brake_demand"),
            oil: columns
                .iter()
                .position(|c| *c == "retarder_oil_temperature_c")
                .zip(columns.iter().position(|c| *c == "oil_derate_factor")),
        };
        if self.c.oil.is_some() {
            self.oil = Some(OilFigures {
                peak_temperature_c: f64::NEG_INFINITY,
                protection_start_time_s: None,
                protection_start_distance_m: None,
                min_derate_factor: 1.0,
            });
        }
        Ok(())
    }

    fn push(&mut self, r: &[f64]) -> Result<(), OutputError> {
        self.vehicle.push(r)?;
        let c = self.c;
        let (t, x, v) = (r[c.t], r[c.x], r[c.v]);
        let derate = r[c.derate];
        if derate < 1.0 && self.derating_start.is_none() {
            self.derating_start = Some((t, x));
        }
        self.min_derate = self.min_derate.min(derate);
        self.coolant_max = self.coolant_max.max(r[c.coolant]);
        let tb = r[c.brake_t];
        self.brake_t_max = self.brake_t_max.max(tb);
        if tb > self.sc.service_brakes.fade_temperature_c && self.fade_start_x.is_none() {
            self.fade_start_x = Some(x);
        }
        if r[c.service] > 0.0 && self.first_use_x.is_none() {
            self.first_use_x = Some(x);
        }
        // Time above the limit: the intervals that start above it.
        if let Some((t0, true)) = self.prev_above {
            self.time_above += t - t0;
        }
        self.last_demand = r[c.demand];
        if let (Some((ti, fi)), Some(o)) = (c.oil, self.oil.as_mut()) {
            o.peak_temperature_c = o.peak_temperature_c.max(r[ti]);
            if r[fi] < 1.0 && o.protection_start_time_s.is_none() {
                o.protection_start_time_s = Some(t);
                o.protection_start_distance_m = Some(x);
            }
            o.min_derate_factor = o.min_derate_factor.min(r[fi]);
        }
        let margin = self.sc.driver.margin_m_s / KMH;
        self.prev_above = Some((t, self.constant_speed && v > r[c.vset] + margin));
        Ok(())
    }
}

/// The final values of a full-level run that its summary uses.
#[derive(Debug, Clone)]
pub struct FinalState {
    /// The vehicle's cumulative energies.
    pub energy: super::vehicle_level::Energies,
    /// Coolant temperature [K].
    pub coolant_temperature_k: f64,
    /// Heat rejected by the radiator [J].
    pub heat_radiator_j: f64,
    /// Heat of the engine into the coolant [J].
    pub heat_engine_j: f64,
    /// The driveline part's energy audit (`None` without a part).
    pub part: Option<super::part::Audit>,
    /// Each member's audit by its name (empty without a part).
    pub named_parts: Vec<(String, super::part::Audit)>,
    /// Whether the retarder's heat entered the coolant at once (no part took it: no oil lump).
    pub retarder_heat_to_coolant: bool,
}

/// Summarises a full-level run from its accumulated figures and its brake's step response
/// ([`brake_response`]).
#[allow(clippy::too_many_arguments)]
pub fn summarize<const L: usize>(
    sc: &Scenario,
    run: &Run<L>,
    f: &ChainFigures<'_>,
    fin: &FinalState,
    initial_kinetic_j: f64,
    final_kinetic_j: f64,
    gear_shifts: u32,
    brake_response: ResponseFigures,
) -> FullSummary {
    let vehicle = vehicle_summary(
        &SummaryInput {
            scenario: sc,
            end_reason: run.end_reason,
            end_time_s: run.end_time_s,
            final_energy: fin.energy,
            part_work_j: fin.part.map(|a| a.shaft_work_j),
            initial_kinetic_j,
            final_kinetic_j,
            gear_shifts,
            set_speed_m_s: set_speed(sc),
            stats: run.stats,
        },
        &f.vehicle,
    );
    let th = &sc.thermal;
    let t0 = sc.initial.coolant_temperature_c + ZERO_C_K;
    let e_ret = fin.energy.retarder_j;
    let stored = th.coolant_heat_capacity_j_k * (fin.coolant_temperature_k - t0);
    let part_heat = fin.part.map(|a| a.coolant_heat_j);
    let scale = e_ret
        .abs()
        .max(fin.heat_radiator_j.abs())
        .max(stored.abs())
        .max(fin.heat_engine_j.abs())
        .max(part_heat.map_or(0.0, f64::abs))
        .max(1.0);
    // The retarder's heat is the coolant's own source unless its oil took it (the oil's
    // exchanger heat is then the part's).
    let direct = if fin.retarder_heat_to_coolant { e_ret } else { 0.0 };
    let sources = match part_heat {
        Some(q) => direct + fin.heat_engine_j + q,
        None => direct + fin.heat_engine_j,
    };
    let thermal = ThermalFigures {
        derating_start_time_s: f.derating_start.map(|d| d.0),
        derating_start_distance_m: f.derating_start.map(|d| d.1),
        min_derate_factor: f.min_derate,
        peak_coolant_temperature_c: f.coolant_max,
        final_coolant_temperature_c: fin.coolant_temperature_k - ZERO_C_K,
        retarder_heat_j: e_ret,
        radiator_heat_j: fin.heat_radiator_j,
        part_heat_j: part_heat,
        heat_balance_relative_residual: (sources - stored - fin.heat_radiator_j).abs() / scale,
        sustained_power_w: th.sustained_power_w(),
        retarder_oil: f.oil,
    };
    let service_brakes = BrakeHeatFigures {
        peak_temperature_c: f.brake_t_max,
        fade_warning: f.brake_t_max > sc.service_brakes.fade_temperature_c,
        fade_start_distance_m: f.fade_start_x,
        first_use_distance_m: f.first_use_x,
    };
    let e = &vehicle.energy;
    let total = (e.gravity_j - e.kinetic_change_j).abs().max(1e-9);
    let energy_shares = EnergyShares {
        retarder: e.retarder_j / total,
        engine_drag: e.drag_j / total,
        air: e.air_j / total,
        rolling: e.rolling_j / total,
        service_brakes: e.service_j / total,
        final_drive: e.final_drive_j / total,
        part: e.part_j.map(|w| w / total),
        by_part: fin.named_parts.iter().map(|(n, a)| (n.clone(), a.shaft_work_j / total)).collect(),
    };
    let mut vehicle = vehicle;
    if f.coolant_max > th.coolant_boiling_c {
        vehicle.alerts.push(format!(
            "the coolant reaches {:.0} °C, above its boiling point under pressure thermal.coolant_boiling_c = {:.0} °C: a \
             real cooling system boils over there, and the run's coolant lump no longer describes it{}",
            f.coolant_max,
            th.coolant_boiling_c,
            if th.min_derate_factor > 0.0 {
                format!(" (thermal.min_derate_factor = {} keeps the retarder braking however hot the coolant)", th.min_derate_factor)
            } else {
                String::new()
            }
        ));
    }
    let mut out = FullSummary {
        verdict: String::new(),
        verdict_class: VerdictClass::Pass,
        thermal,
        service_brakes,
        brake_response,
        energy_shares,
        max_speed_distance_m: f.vehicle.max_speed_distance_m(),
        time_above_limit_s: f.time_above,
        vehicle,
    };
    out.verdict = verdict(sc, &out, f.last_demand);
    out.verdict_class = verdict_class(&out);
    out
}

/// In constant-speed mode (the only one with a speed hold): the speed never settles into the
/// band and ends below it.
fn never_reaches(s: &FullSummary) -> bool {
    let band = super::summary::SPEED_BAND_M_S / KMH;
    matches!(&s.vehicle.speed_hold, Some(h) if h.settling_time_s.is_none() && s.vehicle.final_speed_km_h < h.set_speed_km_h - band)
}

/// The verdict's class (docs/chain.md).
fn verdict_class(s: &FullSummary) -> VerdictClass {
    // The alerts: an engine over-speed, a runaway, a boiling coolant.
    let alerted = !s.vehicle.alerts.is_empty();
    let not_held = s.time_above_limit_s > 0.0 && s.service_brakes.first_use_distance_m.is_none();
    if s.service_brakes.fade_warning || not_held || alerted {
        VerdictClass::Fail
    } else if s.service_brakes.first_use_distance_m.is_some() || never_reaches(s) {
        VerdictClass::Warning
    } else {
        VerdictClass::Pass
    }
}

/// The one-line verdict; `last_demand` is the brake demand at the end of the run.
pub fn verdict(sc: &Scenario, s: &FullSummary, last_demand: f64) -> String {
    let km = |x: f64| format!("km {:.1}", x / 1000.0);
    // What holds the speed: the retarder, or with an engine brake both endurance brakes.
    let (alone, released) = if sc.engine_brake.fitted() {
        ("the retarder and the engine brake", "endurance brakes released")
    } else {
        ("the retarder alone", "retarder released")
    };
    let whole = match s.vehicle.end_reason {
        super::EndReason::RouteEnd => "for the whole route".to_string(),
        super::EndReason::Duration => format!("for the whole {:.0} s simulated", s.vehicle.end_time_s),
        super::EndReason::Stopped => "until the vehicle stopped".to_string(),
    };
    let mut line = match (&sc.control.mode, &s.vehicle.speed_hold) {
        (ControlMode::ConstantSpeed { set_speed_m_s, .. }, Some(hold)) => {
            let set = set_speed_m_s / KMH;
            if let Some(x) = s.service_brakes.first_use_distance_m {
                format!(
                    "needs service brakes from {} ({:.0} s, {:.0} % of the energy); brakes peak at {:.0} °C",
                    km(x),
                    s.vehicle.service_brake_time_s,
                    100.0 * s.energy_shares.service_brakes,
                    s.service_brakes.peak_temperature_c
                )
            } else if s.time_above_limit_s > 0.0 {
                format!(
                    "cannot hold {set:.0} km/h on {alone}: up to {:.1} km/h at {}",
                    s.vehicle.max_speed_km_h,
                    km(s.max_speed_distance_m)
                )
            } else if hold.settling_time_s.is_some() {
                let cycle = match (hold.current_ripple_a, hold.max_error_after_settling_km_h) {
                    (Some(r), Some(e)) if r > super::ripple::LIMIT_CYCLE_A => format!(
                        ", but the coil current swings by {r:.3} A about its trend (the speed within ±{e:.2} km/h): \
                         a limit cycle, or a grade that changes within seconds"
                    ),
                    _ => String::new(),
                };
                format!("holds {set:.0} km/h on {alone} {whole}{cycle}")
            } else if never_reaches(s) {
                let why = if last_demand <= 0.0 {
                    &format!(
                        "with the {released}, the drag of the empty brake (λ_0) and of the engine, the air and the \
                         rolling resistance brake harder than the slope drives"
                    )
                } else {
                    "the retarder brakes too hard"
                };
                format!(
                    "never reaches its set speed of {set:.0} km/h: the speed falls to {:.1} km/h ({why})",
                    s.vehicle.min_speed_km_h
                )
            } else {
                format!("stays below {:.0} km/h on {alone} {whole}", set + sc.driver.margin_m_s / KMH)
            }
        }
        _ => {
            let what = match &sc.control.mode {
                ControlMode::Stage { stage, .. } if sc.control.stage_schedule.is_none() => format!("stage {stage}"),
                ControlMode::Stage { .. } => "the stage schedule".into(),
                ControlMode::Filling { .. } => "the filling signal".into(),
                _ => "the current signal".into(),
            };
            let mut l = format!(
                "with {what}: {:.0} km/h at the end, at most {:.0} km/h at {}",
                s.vehicle.final_speed_km_h,
                s.vehicle.max_speed_km_h,
                km(s.max_speed_distance_m)
            );
            if let Some(x) = s.service_brakes.first_use_distance_m {
                l.push_str(&format!(
                    "; service brakes from {}, peak {:.0} °C",
                    km(x),
                    s.service_brakes.peak_temperature_c
                ));
            }
            l
        }
    };
    if s.service_brakes.fade_warning {
        line.push_str(": fade risk");
    }
    if s.vehicle.max_speed_km_h > sc.vehicle.max_speed_m_s / KMH {
        line = format!("a runaway (above the {:.0} km/h it is built for): {line}", sc.vehicle.max_speed_m_s / KMH);
    }
    if s.vehicle.max_engine_speed_rpm > sc.vehicle.gearbox.max_engine_rpm {
        line.push_str(&format!(
            "; the engine over-revs ({:.0} rpm, its limit {:.0})",
            s.vehicle.max_engine_speed_rpm, sc.vehicle.gearbox.max_engine_rpm
        ));
    }
    if s.thermal.peak_coolant_temperature_c > sc.thermal.coolant_boiling_c {
        line.push_str(&format!("; the coolant boils ({:.0} °C)", s.thermal.peak_coolant_temperature_c));
    }
    if let Some(x) = s.thermal.derating_start_distance_m {
        line.push_str(&format!(
            "; the coolant derates the retarder from {} (down to {:.0} %)",
            km(x),
            100.0 * s.thermal.min_derate_factor
        ));
    }
    if let Some(OilFigures { protection_start_time_s: Some(t), peak_temperature_c, min_derate_factor, .. }) =
        s.thermal.retarder_oil
    {
        line.push_str(&format!(
            "; the retarder's oil reaches {peak_temperature_c:.0} °C and its protection lowers the retarder from {t:.0} s \
             (down to {:.0} %)",
            100.0 * min_derate_factor
        ));
    }
    line
}

/// The brake's apply and release times at its nominal speed: a brake-level run of the same
/// brake with the current 0 → i_max at 0.2 s and back to 0 at 3.2 s.
pub fn brake_response(sc: &Scenario) -> ResponseFigures {
    let omega = sc.retarder.speed_for_torque(1.0, sc.retarder.max_torque_nm).min(2000.0);
    let i_max = sc.control.max_current_a;
    let mut b = sc.clone();
    b.level = ModelLevel::Brake;
    b.control.mode = ControlMode::Current {
        current: Signal::Table { time_s: vec![0.0, 0.2, 3.2], value: vec![0.0, i_max, 0.0], hold: true },
    };
    b.rotor_speed = Signal::Constant(omega);
    b.simulation.duration_s = 6.2;
    b.simulation.output_interval_s = 0.002;
    b.initial.filling = 0.0;
    b.initial.chamber_pressure_gauge_pa = 0.0;
    let none = ResponseFigures {
        rotor_speed_rad_s: omega,
        apply_time_s: None,
        release_time_s: None,
        meets_1_s_requirement: None,
    };
    let Ok(r) = valve_level::simulate(&b, &mut |_| {}) else { return none };
    let t = r.series.column("time_s");
    let q = r.series.column("retarder_torque_nm");
    let at = |time: f64| t.iter().rposition(|&x| x <= time).map(|i| q[i]);
    let (Some(q0), Some(q1), Some(q2)) = (at(0.2 - 1e-9), at(3.2 - 1e-9), q.last().copied()) else { return none };
    let cross = |from: f64, target: f64, up: bool| {
        t.iter()
            .zip(&q)
            .find(|(ti, qi)| **ti >= from && if up { **qi >= target } else { **qi <= target })
            .map(|(ti, _)| ti - from)
    };
    let apply = (q1 - q0 > 1e-9 * q1.abs().max(1.0)).then(|| cross(0.2, q0 + 0.9 * (q1 - q0), true)).flatten();
    let release = (q1 - q2 > 1e-9 * q1.abs().max(1.0)).then(|| cross(3.2, q1 - 0.9 * (q1 - q2), false)).flatten();
    let meets = apply
        .zip(release)
        .map(|(a, r)| a <= valve_level::RESPONSE_REQUIREMENT_S && r <= valve_level::RESPONSE_REQUIREMENT_S);
    ResponseFigures {
        rotor_speed_rad_s: omega,
        apply_time_s: apply,
        release_time_s: release,
        meets_1_s_requirement: meets,
    }
}

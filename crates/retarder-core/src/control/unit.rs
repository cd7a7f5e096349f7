//! The control unit of the whole chain (docs/physics.md §6, docs/chain.md): every sample it
//! turns the driver's selection into a coil current,
//!
//! ```text
//! demand u        stage switch (a schedule over time or distance), speed PID, a filling signal
//! i_full(ω_p)     the current that gives the torque limit min(T_max, P_max/ω_p) at ω_p, from
//!                 the brake's static characteristic (torque → λ → filling → sump pressure →
//!                 current), at most control.max_current_a
//! i = u·i_max     capped at i_full(ω_p)            (filling mode: the current for the filling u)
//! i_c = min(i, f(T_cool)·i_full(ω_p))              derating: a hot coolant lowers the ceiling
//! ```
//! held until the next sample. **Decision:** derating caps the current rather than scaling
//! every demand: the paper says the pressure "decreases linearly over the range of
//! approximately 10 °C at the highest braking stage", which both readings give at the highest
//! stage; a cap leaves a low stage alone until the ceiling reaches it, as a retarder's
//! permitted torque does. In `current` mode (open loop) the current is the signal's, derated
//! by the same cap but without the torque limit.
//!
//! **One control unit for every level.** What the unit knows of the actuator it commands is
//! an [`Actuation`]: the unit of its command and the static laws that turn a filling or the
//! torque limit into one. The full level's actuator (valve, sump, circuit) is commanded in
//! coil current through its [`StaticMap`]; the vehicle level's ideal actuator, which sets the
//! filling itself, is commanded in filling ([`IdealFilling`]: `i_max` is a full circuit,
//! `i_full(ω)` is the filling limit `p_lim(ω)`, a filling is its own command). The demand,
//! the stage schedule, the speed limits, the PID and its limit are the same code for both.

use super::blending::{Blending, EngineBrakeLaw};
use super::pid::Pid;
use super::StageReference;
use super::{ControlMode, ControlParams, Signal};
use crate::oil::StaticMap;
use crate::retarder::RetarderParams;
use crate::thermal::{OilProtection, ThermalParams};
use crate::vehicle::VehicleParams;
use std::fmt::Debug;

/// What the control unit knows of the actuator it commands.
pub trait Actuation: Clone + Debug {
    /// The command at full demand: `i_max` [A], or a full circuit (1) [-].
    fn full_scale(&self) -> f64;
    /// The largest command that keeps the brake within its torque limit at rotor speed
    /// `omega`, at most [`Self::full_scale`]: `i_full(ω)` [A], or `p_lim(ω)` [-].
    fn ceiling(&self, omega: f64) -> f64;
    /// The command that gives filling `p` at rotor speed `omega` (statically).
    fn for_filling(&self, p: f64, omega: f64) -> f64;
    /// The retarder's torque at command `cmd` and rotor speed `omega` (statically) [N m].
    fn torque_at(&self, cmd: f64, omega: f64) -> f64;
    /// The command for retarder torque `torque` at `omega` (statically; 0 for a torque the
    /// empty brake already gives, the full scale for one beyond a full circuit).
    fn for_torque(&self, torque: f64, omega: f64) -> f64;
    /// The half-width of the actuator's play in its command, between the ends of an apply and
    /// of a release (control::overlap) [A]; 0: none.
    fn play_half_width(&self) -> f64 {
        0.0
    }
}

/// The filling for retarder torque `torque` at `omega`, in [0, 1] (the inverse of λ).
fn filling_for_torque(r: &RetarderParams, torque: f64, omega: f64) -> f64 {
    let w2 = omega * omega;
    if w2 <= 0.0 {
        return if torque > 0.0 { 1.0 } else { 0.0 };
    }
    r.lambda.filling_for_lambda(torque / (r.torque_scale() * w2))
}

impl Actuation for StaticMap {
    fn full_scale(&self) -> f64 {
        self.max_current_a
    }
    fn ceiling(&self, omega: f64) -> f64 {
        self.full_current(omega)
    }
    fn for_filling(&self, p: f64, omega: f64) -> f64 {
        self.current_for_filling(p, omega)
    }
    fn torque_at(&self, cmd: f64, omega: f64) -> f64 {
        self.retarder.torque(self.filling_at_pressure(self.sump_pressure_for_current(cmd), omega), omega)
    }
    fn for_torque(&self, torque: f64, omega: f64) -> f64 {
        if torque <= self.retarder.torque(0.0, omega) {
            return 0.0;
        }
        self.current_for_filling(filling_for_torque(&self.retarder, torque, omega), omega).min(self.max_current_a)
    }
    fn play_half_width(&self) -> f64 {
        if self.feedback_area_m2 > 0.0 {
            (self.droop_pa * self.feedback_area_m2 / self.coil_force_n_a).max(0.0)
        } else {
            0.0
        }
    }
}

/// An ideal actuator that sets the filling the control unit commands (the vehicle level):
/// its command is the filling.
#[derive(Debug, Clone)]
pub struct IdealFilling {
    /// The retarder (its torque limit gives the filling limit, docs/physics.md §6).
    pub retarder: RetarderParams,
}

impl Actuation for IdealFilling {
    fn full_scale(&self) -> f64 {
        1.0
    }
    fn ceiling(&self, omega: f64) -> f64 {
        self.retarder.filling_limit(omega)
    }
    fn for_filling(&self, p: f64, _omega: f64) -> f64 {
        p
    }
    fn torque_at(&self, cmd: f64, omega: f64) -> f64 {
        self.retarder.torque(cmd, omega)
    }
    fn for_torque(&self, torque: f64, omega: f64) -> f64 {
        filling_for_torque(&self.retarder, torque, omega)
    }
}

/// The delay the default gains of the full level allow for: the brake's own response
/// (valve, sump, circuit; its 90 % apply time is 0.86 s with the paper's brake, a first-order
/// lag of about 0.4 s plus dead time) [s].
pub const CHAIN_DELAY_S: f64 = 0.5;

/// Default PID gains of the full level by the SIMC rule for an integrating process with delay
/// (Skogestad 2003), with the gain of the whole chain: demand → current → sump pressure →
/// filling → torque by the static characteristic at the set speed,
///
/// ```text
/// b = i_fd·(∂T/∂u)/(η_fd·r·M),   ∂T/∂u at u_top/2 (central difference of the static map;
///                                 u_top: the demand that fills the brake or reaches the limit)
/// K_p = 1/(b·(τ_c + θ)),   K_i = K_p/(4·(τ_c + θ)),   K_d = 0,   θ = CHAIN_DELAY_S
/// ```
/// The full level's default τ_c is θ (SIMC's "tight control"): with the vehicle level's 3 s
/// the integral time is 14 s and a descent that steepens to 16 % over 600 m leaves the speed
/// 3 to 7 km/h above the set speed (the ramp error `ġ/(b·K_i)`); with τ_c = θ it stays within
/// 1 km/h (tests/full_chain.rs).
pub fn chain_simc(
    map: &StaticMap,
    veh: &VehicleParams,
    v_set: f64,
    tau_c: f64,
    sample_time_s: f64,
) -> super::PidParams {
    let omega = veh.propshaft_speed(v_set);
    let i_max = map.max_current_a;
    let torque =
        |u: f64| map.retarder.torque(map.filling_at_pressure(map.sump_pressure_for_current(u * i_max), omega), omega);
    // The demand range that moves the torque: up to where the filling saturates or the torque
    // reaches its limit (the paper's bus, i_fd = 1, fills completely at a tenth of the current).
    let top = torque(1.0).min(map.retarder.torque_limit(omega));
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if torque(mid) >= top * (1.0 - 1e-9) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (u_mid, du) = (0.5 * hi, 0.05 * hi);
    let dt_du = (torque(u_mid + du) - torque(u_mid - du)) / (2.0 * du);
    let b = veh.final_drive_ratio * dt_du / (veh.final_drive_efficiency * veh.wheel_radius_m * veh.equivalent_mass());
    let t = tau_c + CHAIN_DELAY_S;
    let kp = if b > 0.0 && b.is_finite() { 1.0 / (b * t) } else { 0.0 };
    super::PidParams {
        closed_loop_time_constant_s: tau_c,
        ..super::PidParams::with_gains(kp, kp / (4.0 * t), 0.0, sample_time_s)
    }
}

/// When the stage changes (`control.stage_schedule`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum StageSchedule {
    /// Stages from times [s] on.
    Time {
        /// Times, strictly increasing, the first 0.
        at: Vec<f64>,
        /// The stage from each time on (0–5).
        stage: Vec<usize>,
    },
    /// Stages from route distances [m] on.
    Distance {
        /// Distances, strictly increasing, the first 0.
        at: Vec<f64>,
        /// The stage from each distance on (0–5).
        stage: Vec<usize>,
    },
}

impl StageSchedule {
    /// The stage at time `t` and distance `x`.
    pub fn stage(&self, t: f64, x: f64) -> usize {
        let (at, stage, now) = match self {
            StageSchedule::Time { at, stage } => (at, stage, t),
            StageSchedule::Distance { at, stage } => (at, stage, x),
        };
        let i = at.partition_point(|&a| a <= now).saturating_sub(1);
        stage[i]
    }
}

/// The set speed at distance `x`: the set speed, or a lower limit of the route piece
/// (`control.speed_limits`: `(from distance [m], limit [m/s])`, in order).
pub fn set_speed_at(set: f64, limits: &[(f64, f64)], x: f64) -> f64 {
    let i = limits.partition_point(|l| l.0 <= x);
    if i == 0 {
        set
    } else {
        set.min(limits[i - 1].1)
    }
}

/// What the control unit commands, held from one sample to the next.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// The coil current commanded [A] (the filling, for an [`IdealFilling`] actuator).
    pub current_a: f64,
    /// The current the unit asks for before the driver's jump across the valve's overlap
    /// (control::overlap) [A]: `current_a` but for the jump, which moves the spool across the
    /// play and not the pressure.
    pub request_a: f64,
    /// The driver's demand u [-] (the target filling in filling mode).
    pub demand: f64,
    /// The ceiling of the current at this rotor speed before derating [A] (the filling
    /// limit, for an [`IdealFilling`] actuator).
    pub full_current_a: f64,
    /// The derate factor f(T_cool) [-].
    pub derate_factor: f64,
    /// Whether the torque limit or the derating cut the command.
    pub limited: bool,
    /// The speed held (constant-speed mode) [m/s].
    pub set_speed_m_s: Option<f64>,
    /// The engine brake's commanded fraction of its full-stage torque (a stage's; 0 when off
    /// or not fitted) [-].
    pub engine_brake_command: f64,
    /// The oil protection's factor f_oil(T_oil) [-] (1 without an oil lump): the ceiling is
    /// `min(f, f_oil)·i_full`.
    pub oil_derate_factor: f64,
}

/// What the control unit senses at a sample besides the speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    /// Coolant temperature [K] (in the coolant's return pipe).
    pub coolant_temperature_k: f64,
    /// The retarder's oil temperature [K] (in the oil duct; `None` without an oil lump).
    pub oil_temperature_k: Option<f64>,
    /// What the engine brake can give now at the propeller shaft [N m] (0 without one).
    pub engine_brake_capacity_nm: f64,
    /// The retarder's rotor speed per propeller-shaft speed k (1 on the propeller shaft;
    /// `G·s` on the gearbox input, 0 in neutral): its torque reaches the propeller shaft as
    /// k·T, the unit of the blending.
    pub rotor_ratio: f64,
    /// From the route map (`control.grade_preview_s`): the brakes' torque at the propeller
    /// shaft [N m] that holds the set speed on the grade where the vehicle will be after the
    /// preview time, net of the driveline's drag (positive: braking; `None`: no preview).
    pub hold_torque_nm: Option<f64>,
}

impl Default for Sensed {
    /// The coolant's temperature for the caller to set, no oil, no engine brake, the
    /// retarder on the propeller shaft (k = 1), no preview.
    fn default() -> Self {
        Self {
            coolant_temperature_k: 0.0,
            oil_temperature_k: None,
            engine_brake_capacity_nm: 0.0,
            rotor_ratio: 1.0,
            hold_torque_nm: None,
        }
    }
}

/// The control unit: its parameters, what it knows of the actuator (its [`Actuation`]: the
/// static map of the valve and oil circuit by default) and of the coolant (the derating law,
/// if there is a coolant), and its state between samples.
#[derive(Debug, Clone)]
pub struct ControlUnit<A: Actuation = StaticMap> {
    params: ControlParams,
    map: A,
    derating: Option<ThermalParams>,
    engine_brake: Option<EngineBrakeLaw>,
    oil_protection: Option<OilProtection>,
    pid: Option<Pid>,
    /// The driver's jump across the valve's overlap (`control.overlap_compensation`).
    overlap: super::overlap::OverlapCompensation,
    /// The last command.
    pub command: Command,
    /// A brake demand in [0, 1] from outside (a co-simulation host's lever or stage switch)
    /// that replaces the control mode's, through the same torque limit and derating; `None`
    /// in a scenario's own run.
    pub demand_override: Option<f64>,
}

impl<A: Actuation> ControlUnit<A> {
    /// The control unit with parameters `params`, the actuator's static map `map` and the
    /// coolant's derating law (`thermal.derate_*`; `None`: no coolant, no derating).
    pub fn new(params: &ControlParams, map: A, derating: Option<&ThermalParams>) -> Self {
        let pid = match &params.mode {
            ControlMode::ConstantSpeed { pid, .. } => Some(Pid::new(*pid)),
            _ => None,
        };
        let w = if params.overlap_compensation { map.play_half_width() } else { 0.0 };
        Self {
            params: params.clone(),
            overlap: super::overlap::OverlapCompensation::new(w),
            map,
            derating: derating.copied(),
            engine_brake: None,
            oil_protection: None,
            pid,
            command: Command { derate_factor: 1.0, oil_derate_factor: 1.0, ..Command::default() },
            demand_override: None,
        }
    }

    /// The unit blending its demand with an engine brake (`None`: the retarder alone).
    pub fn with_engine_brake(mut self, law: Option<EngineBrakeLaw>) -> Self {
        self.engine_brake = law;
        self
    }

    /// The unit protecting the retarder's oil (`None`: no oil lump to protect).
    pub fn with_oil_protection(mut self, law: Option<OilProtection>) -> Self {
        self.oil_protection = law;
        self
    }

    /// The sample time of its commands [s].
    pub fn sample_time_s(&self) -> f64 {
        self.params.sample_time_of_commands()
    }

    /// Whether its PID asked for more than the ceiling at its last sample.
    pub fn pid_limited(&self) -> bool {
        self.pid.as_ref().is_some_and(|p| p.limited)
    }

    /// One sample at time `t`, distance `x`, speed `v`, the retarder's rotor speed `omega`, coolant
    /// temperature `t_cool_k` [K], without an engine brake to blend with.
    pub fn sample(&mut self, t: f64, x: f64, v: f64, omega: f64, t_cool_k: f64) -> Command {
        self.sample_with(t, x, v, omega, &Sensed { coolant_temperature_k: t_cool_k, ..Sensed::default() })
    }

    /// One sample (as [`Self::sample`]) with what the unit senses besides: the engine brake's
    /// capacity (the demand is shared by [`EngineBrakeLaw::split`]) and the retarder's oil
    /// temperature (its protection lowers the ceiling).
    pub fn sample_with(&mut self, t: f64, x: f64, v: f64, omega: f64, sensed: &Sensed) -> Command {
        let control = &self.params;
        let (t_cool_k, c_eb) = (sensed.coolant_temperature_k, sensed.engine_brake_capacity_nm);
        let i_max = self.map.full_scale();
        let i_full = self.map.ceiling(omega);
        let f = self.derating.as_ref().map_or(1.0, |d| d.derate_factor(t_cool_k));
        let f_oil = match (&self.oil_protection, sensed.oil_temperature_k) {
            (Some(p), Some(t)) => p.factor(t),
            _ => 1.0,
        };
        let ceiling = f.min(f_oil) * i_full;
        let (demand, wanted, set_speed, open_loop) = match &control.mode {
            // A demand from outside (a co-simulation host's brake lever or stage switch).
            _ if self.demand_override.is_some() => {
                let u = self.demand_override.unwrap_or_default().clamp(0.0, 1.0);
                (u, u * i_max, None, false)
            }
            ControlMode::Stage { stage, demands } => {
                let k = control.stage_schedule.as_ref().map_or(*stage, |s| s.stage(t, x));
                let u = if k == 0 { 0.0 } else { demands[k - 1] };
                let wanted = match control.stage_reference {
                    StageReference::Current => u * i_max,
                    // A share of the torque at the undiminished ceiling; the derating caps it.
                    StageReference::Torque if u > 0.0 => {
                        self.map.for_torque(u * self.map.torque_at(i_full, omega), omega).min(i_full)
                    }
                    StageReference::Torque => 0.0,
                };
                (u, wanted, None, false)
            }
            ControlMode::ConstantSpeed { set_speed_m_s, .. } => {
                let vset = set_speed_at(*set_speed_m_s, &control.speed_limits, x);
                // Under an ordered blending the demand is a share of both brakes together.
                let ordered = self.engine_brake.as_ref().is_some_and(|l| l.blending != Blending::Proportional);
                let u_max = if ordered {
                    1.0
                } else if i_max > 0.0 {
                    (ceiling / i_max).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                // The rotor at the set speed (ω ∝ v): the feedforward is the set speed's, so that
                // on a steady grade it does not move with the speed's small swings.
                let omega_set = if v > 0.0 { omega * vset / v } else { omega };
                let u_ff = self.feedforward(sensed, ceiling, omega_set, ordered).min(u_max);
                let u = self.pid.as_mut().map_or(0.0, |p| p.update_with_feedforward(v - vset, u_ff, u_max));
                (u, u * i_max, Some(vset), false)
            }
            ControlMode::Filling { demand } => {
                let p = demand.value(t).clamp(0.0, 1.0);
                (p, self.map.for_filling(p, omega), None, false)
            }
            ControlMode::Current { current } => (current.value(t), current.value(t), None, true),
        };
        let cap = if open_loop { f.min(f_oil) * i_max } else { ceiling };
        // Blending: the engine brake's stage, and under an ordered strategy the retarder's
        // torque (docs/brakes.md); open loop (a coil-current signal) leaves the engine brake off.
        let mut engine_brake_command = 0.0;
        let mut wanted = wanted;
        if let (Some(law), false) = (&self.engine_brake, open_loop) {
            // In propeller-shaft torques: the retarder's rotor torque times k.
            let k = sensed.rotor_ratio;
            let split =
                law.split(demand, k * self.map.torque_at(ceiling, omega), c_eb, self.command.engine_brake_command);
            engine_brake_command = split.engine_brake;
            if let Some(t_ret) = split.retarder_torque_nm {
                wanted = if k > 0.0 { self.map.for_torque(t_ret / k, omega) } else { 0.0 };
            }
        }
        let current = wanted.min(cap).max(0.0);
        let request_a = current;
        // Across the valve's overlap when the PID's command turns (its feedback takes what the
        // jump leaves; a stage or filling command is held and does not turn).
        let pid_loop = self.demand_override.is_none() && matches!(control.mode, ControlMode::ConstantSpeed { .. });
        let current = if pid_loop { self.overlap.current(current) } else { current };
        // The PID's output is clamped to the ceiling before it becomes a current: it is limited
        // when it asked for more.
        let pid_limited = self.demand_override.is_none() && self.pid.as_ref().is_some_and(|p| p.limited);
        self.command = Command {
            current_a: current,
            request_a,
            demand,
            full_current_a: i_full,
            derate_factor: f,
            limited: wanted > cap + 1e-12 || pid_limited,
            set_speed_m_s: set_speed,
            engine_brake_command,
            oil_derate_factor: f_oil,
        };
        self.command
    }
}

impl<A: Actuation> ControlUnit<A> {
    /// The preview's feedforward `u_ff` [-]: the demand that gives the hold torque `T_h`
    /// ([`Sensed::hold_torque_nm`]) at the propeller shaft. Under an ordered blending the
    /// demand is a share of both brakes, `u_ff = T_h/(C_ret + C_eb)` (control::blending);
    /// otherwise the retarder's current for its rotor torque `T_h/k` over the full scale,
    /// `u_ff = i(T_h/k, ω)/i_max`. 0 without a preview or when the grade needs no brake.
    fn feedforward(&self, sensed: &Sensed, ceiling: f64, omega: f64, ordered: bool) -> f64 {
        let (Some(t_h), k, i_max) = (sensed.hold_torque_nm, sensed.rotor_ratio, self.map.full_scale()) else {
            return 0.0;
        };
        if t_h <= 0.0 || k <= 0.0 || i_max <= 0.0 {
            return 0.0;
        }
        if ordered {
            let total = k * self.map.torque_at(ceiling, omega) + sensed.engine_brake_capacity_nm.max(0.0);
            if total > 0.0 {
                (t_h / total).min(1.0)
            } else {
                0.0
            }
        } else {
            (self.map.for_torque(t_h / k, omega).min(ceiling) / i_max).max(0.0)
        }
    }
}

impl ControlParams {
    /// Every time at which a signal of the control mode jumps or kinks (time stops of the run).
    pub fn breakpoints(&self) -> Vec<f64> {
        let sig: Option<&Signal> = match &self.mode {
            ControlMode::Filling { demand } => Some(demand),
            ControlMode::Current { current } => Some(current),
            _ => None,
        };
        sig.map_or(vec![], |s| s.breakpoints())
    }

    /// The apply's preview time t_a [s]: `grade_preview_apply_s`, or t_p without one.
    pub fn apply_preview_s(&self) -> f64 {
        self.grade_preview_apply_s.unwrap_or(self.grade_preview_s)
    }

    /// Whether the unit reads its route map: a preview time either way, or a band.
    pub fn previews_map(&self) -> bool {
        self.grade_preview_s > 0.0 || self.apply_preview_s() > 0.0 || self.preview_band_m_s > 0.0
    }

    /// The sample time of the control unit's commands: the PID's in constant-speed mode,
    /// `control.sample_time_s` otherwise [s].
    pub fn sample_time_of_commands(&self) -> f64 {
        match &self.mode {
            ControlMode::ConstantSpeed { pid, .. } => pid.sample_time_s,
            _ => self.sample_time_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_current_gives_the_rated_torque() {
        let sc = crate::scenario::Scenario::default();
        let map = sc.static_map();
        // At 1.5× the nominal speed the rated 4000 N m needs less than full filling: the
        // current for it, put through the static balance, gives 4000 N m.
        let w = 1.5 * sc.retarder.speed_for_torque(1.0, 4000.0);
        let i = map.full_current(w);
        assert!(i > 0.0 && i < sc.control.max_current_a, "{i}");
        // The apply's side of the valve: p_y = K_fc·i/A_fb − Δp_d (docs/physics.md §4).
        let p_y = i * sc.valve.coil_force_n_a / sc.valve.feedback_area_m2 - sc.valve.apply_droop_pa();
        let r = &sc.retarder;
        let p = sc.circuit.static_filling(&sc.sump, r.oil_density_kg_m3, r.rotor_diameter_m, p_y, w);
        assert!((r.torque(p, w) - 4000.0).abs() < 1e-6 * 4000.0, "{}", r.torque(p, w));
        // Below the nominal speed even a full circuit stays below the rating: no cap.
        assert_eq!(map.full_current(0.5 * w), sc.control.max_current_a);
    }

    /// The preview's feedforward at the set speed (no error, no integral yet: the PID's output
    /// is u_ff alone). The retarder alone: the current it commands gives the hold torque on the
    /// static map (1500 N m at 100 rad/s, to 0.1 %). Under the engine brake first (ordered
    /// blending) the demand is the hold torque's share of both brakes, T_h/(C_ret + C_eb).
    #[test]
    fn the_feedforward_asks_for_the_hold_torque() {
        let mut sc = crate::scenario::Scenario::default();
        let pid = crate::control::PidParams::with_gains(1.0, 0.1, 0.0, 0.1);
        sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 15.0, pid };
        sc.control.overlap_compensation = false;
        let (omega, t_h, c_eb) = (100.0, 1500.0, 800.0);
        let sensed = Sensed { coolant_temperature_k: 300.0, hold_torque_nm: Some(t_h), ..Sensed::default() };
        let mut alone = ControlUnit::new(&sc.control, sc.static_map(), None);
        let cmd = alone.sample_with(0.0, 0.0, 15.0, omega, &sensed);
        let torque = sc.static_map().torque_at(cmd.current_a, omega);
        assert!((torque - t_h).abs() < 1e-3 * t_h, "{} A gives {torque} N m", cmd.current_a);
        let law = EngineBrakeLaw { stages: vec![0.5, 1.0], blending: Blending::EngineBrakeFirst };
        let mut both = ControlUnit::new(&sc.control, sc.static_map(), None).with_engine_brake(Some(law));
        let sensed = Sensed { engine_brake_capacity_nm: c_eb, ..sensed };
        let cmd = both.sample_with(0.0, 0.0, 15.0, omega, &sensed);
        let map = sc.static_map();
        let c_ret = map.torque_at(map.ceiling(omega), omega);
        assert!((cmd.demand - t_h / (c_ret + c_eb)).abs() < 1e-12, "{} against {}", cmd.demand, t_h / (c_ret + c_eb));
    }

    #[test]
    fn schedules_and_limits_hold_from_their_start_on() {
        let s = StageSchedule::Distance { at: vec![0.0, 1000.0, 2500.0], stage: vec![1, 5, 2] };
        assert_eq!(s.stage(0.0, 999.0), 1);
        assert_eq!(s.stage(0.0, 1000.0), 5);
        assert_eq!(s.stage(0.0, 9e9), 2);
        let limits = [(0.0, 20.0), (3000.0, 12.0)];
        assert_eq!(set_speed_at(16.0, &limits, 100.0), 16.0);
        assert_eq!(set_speed_at(16.0, &limits, 3000.0), 12.0);
    }
}

//! The control unit and its inputs (docs/physics.md §6).
//!
//! - [`signal`]: time signals for demands and currents (constant, step, ramp, sine, table)
//! - [`pid`]: the sampled constant-speed PID with anti-windup
//! - [`blending`]: how one demand is shared between the engine brake and the retarder
//!
//! The control unit turns a brake demand `u ∈ [0, 1]` into the plant's input (at the vehicle
//! level the filling `p = u`), capped so that the torque stays within
//! `min(T_max, P_max/ω_p)` ([`crate::retarder::RetarderParams::filling_limit`]).

pub mod blending;
pub mod driver;
pub mod overlap;
pub mod pid;
pub mod signal;
pub mod unit;

pub use driver::{Driver, DriverParams};
pub use pid::{AntiWindup, Pid, PidParams};
use serde::Serialize;
pub use signal::Signal;

/// Where the brake demand comes from (`control.mode`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum ControlMode {
    /// The demand (= filling at the vehicle level) is a signal of time (`control.filling`).
    Filling {
        /// Demand over time [-], values in [0, 1].
        demand: Signal,
    },
    /// The retarder stage switch (`control.stage`, 0 = off, 1…N).
    Stage {
        /// Selected stage.
        stage: usize,
        /// Demand of each stage 1…N (`control.stage_demands`, default five stages of k/5).
        demands: Vec<f64>,
    },
    /// The coil current is a signal of time (`control.current_a`; valve and brake levels).
    Current {
        /// Coil current [A].
        current: Signal,
    },
    /// "Constant speed": hold the set speed with a sampled PID (`control.set_speed_m_s`,
    /// `control.pid.*`).
    ConstantSpeed {
        /// Speed to hold [m/s] (default: the initial speed, "memorised when engaged").
        set_speed_m_s: f64,
        /// PID gains and sample time.
        pid: PidParams,
    },
}

impl ControlMode {
    /// The constant-speed function's set speed [m/s]; None in the other modes.
    pub fn set_speed_m_s(&self) -> Option<f64> {
        match self {
            ControlMode::ConstantSpeed { set_speed_m_s, .. } => Some(*set_speed_m_s),
            _ => None,
        }
    }
}

/// What a stage's demand `u_k` is a share of (`control.stage_reference`, docs/control.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StageReference {
    /// Of the coil current: `i = u_k·i_max` (the paper's stage switch).
    #[default]
    Current,
    /// Of the retarder's torque at its ceiling at the sample: `T = u_k·T(i_full(ω), ω)`
    /// (retarder control units' torque steps: DAF's "40, 80 and 100 % of the maximum").
    Torque,
}

/// Control-unit parameters (`control.*`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlParams {
    /// Demand source.
    pub mode: ControlMode,
    /// Coil current at full demand, `i_c = u·i_max` [A] (`control.max_current_a`; used by the
    /// valve and brake levels).
    pub max_current_a: f64,
    /// Sample time of the control unit at the full level, outside constant-speed mode (which
    /// samples at `control.pid.sample_time_s`) [s] (`control.sample_time_s`).
    pub sample_time_s: f64,
    /// The stage over time or distance (`control.stage_schedule`; full level, stage mode).
    pub stage_schedule: Option<unit::StageSchedule>,
    /// Speed limits of route pieces: `(from distance [m], limit [m/s])`, in order; the set
    /// speed is at most the limit in force (`control.speed_limits`; constant-speed mode).
    pub speed_limits: Vec<(f64, f64)>,
    /// What a stage's demand is a share of (`control.stage_reference`; stage mode).
    pub stage_reference: StageReference,
    /// How the demand is shared with an engine brake (`control.blending`; full level, with an
    /// engine brake).
    pub blending: blending::Blending,
    /// The oil-temperature protection (`control.oil_derate_*`; full level, with an oil lump).
    pub oil_protection: crate::thermal::OilProtection,
    /// Whether the valve driver jumps across the valve's overlap when the command turns
    /// (`control.overlap_compensation`; full level, control::overlap).
    pub overlap_compensation: bool,
    /// The route map's preview time t_p [s] (`control.grade_preview_s`; 0: off; full level,
    /// constant-speed mode): the unit adds to the PID's demand the brakes' torque that holds
    /// the set speed where the vehicle will be after t_p (control::unit, docs/control.md).
    pub grade_preview_s: f64,
    /// The apply's preview time t_a [s] (`control.grade_preview_apply_s`; `None`: t_p): the
    /// feedforward's torque rises t_a ahead and falls t_p ahead (sim::preview).
    pub grade_preview_apply_s: Option<f64>,
    /// The vehicle's mass the preview assumes [kg] (`control.preview_mass_kg`; `None`: the
    /// vehicle's own): the control unit's estimate.
    pub preview_mass_kg: Option<f64>,
    /// The speed band ±δ the preview may use [m/s] (`control.preview_band_km_h`; 0: none, the
    /// grade t_p ahead): the feedforward holds the set speed on the slope of the taut string
    /// through the band's energy tube instead (route::taut_string, docs/control.md).
    pub preview_band_m_s: f64,
    /// The time over which the band's preview plans the return into the band from outside it
    /// [s] (`control.preview_entry_s`; 0: a start outside is taken at the band's edge): the
    /// tube's edge is widened to take in the vehicle's energy height and narrows back over
    /// `v_set·t_e` (route::taut_string::slopes_with_entry, docs/control.md).
    pub preview_entry_s: f64,
}

/// Default of `control.preview_entry_s` [s]: three times the chain's delay
/// ([`unit::CHAIN_DELAY_S`]), about twice the brake's apply time from empty
/// (0.88 s for the coach's brake; the paper asks at most 1 s), so that the brake fills while the
/// speed comes up to the band (docs/control.md, "The entry": on the coach no entry from 0.5 to
/// 4 s leaves a ripple above 0.007 A; shorter ones overshoot less, 0.08 km/h at 0.5 s).
pub const DEFAULT_PREVIEW_ENTRY_S: f64 = 3.0 * unit::CHAIN_DELAY_S;

/// The default demand of each retarder stage: stage k gives u = k/5 (docs/physics.md §6).
pub fn default_stage_demands() -> Vec<f64> {
    (1..=5).map(|k| k as f64 / 5.0).collect()
}

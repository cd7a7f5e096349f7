//! Figures of merit of a run (written as `summary.json`).

use super::series::TimeSeries;
use super::vehicle_level::Energies;
use super::EndReason;
use crate::constants::KMH;
use crate::scenario::Scenario;
use crate::solver::SolverStats;
use serde::Serialize;

/// Band within which the constant-speed function counts as holding its speed [m/s]
/// (0.5 km/h, the acceptance band of the foundation issue).
pub const SPEED_BAND_M_S: f64 = 0.5 * KMH;

/// An interval of the run in which the driven axle needs more adhesion than the road has.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct AdhesionInterval {
    /// Start [s].
    pub start_s: f64,
    /// End [s].
    pub end_s: f64,
    /// Distance at the start [m].
    pub start_distance_m: f64,
    /// Highest adhesion use in the interval [-].
    pub max_adhesion_used: f64,
}

/// How well the constant-speed function held its set speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct SpeedHold {
    /// Set speed [m/s].
    pub set_speed_m_s: f64,
    /// Set speed [km/h].
    pub set_speed_km_h: f64,
    /// Band used for settling [km/h].
    pub band_km_h: f64,
    /// Time after which the speed stays within the band [s] (None: never settles).
    pub settling_time_s: Option<f64>,
    /// Largest |v − v_set| after settling [km/h] (v_set: the set speed in force, lowered by
    /// `control.speed_limits`).
    pub max_error_after_settling_km_h: Option<f64>,
    /// Largest |v − v_set| in the whole run [km/h].
    pub max_error_km_h: f64,
    /// Mean v − v_set over the second half of the run [km/h].
    pub mean_error_second_half_km_h: f64,
}

/// Energy balance at the end of the run [J].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct EnergyBalance {
    /// Work done by gravity [J].
    pub gravity_j: f64,
    /// Absorbed by the retarder [J].
    pub retarder_j: f64,
    /// Absorbed by the engine drag [J].
    pub drag_j: f64,
    /// Done against the air [J].
    pub air_j: f64,
    /// Done against rolling resistance [J].
    pub rolling_j: f64,
    /// Absorbed by the service brakes [J].
    pub service_j: f64,
    /// Lost in the final drive [J].
    pub final_drive_j: f64,
    /// Change of kinetic energy, with the rotating inertia [J].
    pub kinetic_change_j: f64,
    /// `gravity − (Δkinetic + all dissipated)`; zero up to the integration error [J].
    pub residual_j: f64,
    /// `|residual| / max(|gravity|, Σ|terms|)` [-].
    pub relative_residual: f64,
    /// Share of the gravity work taken by the retarder [-].
    pub retarder_share: f64,
}

/// Everything `summary.json` reports for a vehicle-level run.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Model level.
    pub level: &'static str,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Simulated time [s].
    pub end_time_s: f64,
    /// Horizontal distance covered [m].
    pub distance_m: f64,
    /// Elevation at the start [m].
    pub start_elevation_m: f64,
    /// Elevation at the end [m].
    pub end_elevation_m: f64,
    /// Start minus end elevation [m].
    pub elevation_drop_m: f64,
    /// Initial speed [km/h].
    pub initial_speed_km_h: f64,
    /// Final speed [km/h].
    pub final_speed_km_h: f64,
    /// Lowest speed on the output grid [km/h].
    pub min_speed_km_h: f64,
    /// Highest speed on the output grid [km/h].
    pub max_speed_km_h: f64,
    /// Time-mean speed [km/h].
    pub mean_speed_km_h: f64,
    /// Highest retarder torque [N m].
    pub max_retarder_torque_nm: f64,
    /// Highest retarder power [W].
    pub max_retarder_power_w: f64,
    /// Mean retarder power [W].
    pub mean_retarder_power_w: f64,
    /// Highest filling [-].
    pub max_filling: f64,
    /// Fraction of output rows in which the control unit's torque limit cut the demand [-].
    pub torque_limited_fraction: f64,
    /// Number of gear shifts [-].
    pub gear_shifts: u32,
    /// Highest service-brake force [N].
    pub max_service_brake_force_n: f64,
    /// Time with the service brakes applied (on the output grid) [s].
    pub service_brake_time_s: f64,
    /// Highest adhesion use of the driven axle [-].
    pub max_adhesion_used: f64,
    /// Road adhesion [-].
    pub road_adhesion: f64,
    /// Intervals where the adhesion use exceeds the road's adhesion.
    pub adhesion_exceeded: Vec<AdhesionInterval>,
    /// Constant-speed performance (constant_speed mode only).
    pub speed_hold: Option<SpeedHold>,
    /// Energy balance.
    pub energy: EnergyBalance,
    /// Solver work.
    pub solver: SolverStats,
    /// Number of rows in timeseries.csv [-].
    pub output_rows: usize,
}

/// What [`summarize`] needs.
pub struct SummaryInput<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The output rows.
    pub series: &'a TimeSeries,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Final time [s].
    pub end_time_s: f64,
    /// Final cumulative energies.
    pub final_energy: Energies,
    /// Initial kinetic energy [J].
    pub initial_kinetic_j: f64,
    /// Final kinetic energy [J].
    pub final_kinetic_j: f64,
    /// Gear shifts counted.
    pub gear_shifts: u32,
    /// Set speed of the constant-speed function.
    pub set_speed_m_s: Option<f64>,
    /// Solver statistics.
    pub stats: SolverStats,
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn min_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// Time mean of `y(t)` by the trapezoidal rule.
fn time_mean(t: &[f64], y: &[f64]) -> f64 {
    if t.len() < 2 || t[t.len() - 1] <= t[0] {
        return y.first().copied().unwrap_or(0.0);
    }
    let area: f64 = t.windows(2).zip(y.windows(2)).map(|(tw, yw)| 0.5 * (yw[0] + yw[1]) * (tw[1] - tw[0])).sum();
    area / (t[t.len() - 1] - t[0])
}

/// The energy balance from the final cumulative energies.
pub fn energy_balance(e: &Energies, kinetic_change_j: f64) -> EnergyBalance {
    let dissipated = e.retarder_j + e.drag_j + e.air_j + e.rolling_j + e.service_j + e.final_drive_j;
    let residual = e.gravity_j - (kinetic_change_j + dissipated);
    let scale = e.gravity_j.abs().max(
        kinetic_change_j.abs()
            + e.retarder_j.abs()
            + e.drag_j.abs()
            + e.air_j.abs()
            + e.rolling_j.abs()
            + e.service_j.abs(),
    );
    EnergyBalance {
        gravity_j: e.gravity_j,
        retarder_j: e.retarder_j,
        drag_j: e.drag_j,
        air_j: e.air_j,
        rolling_j: e.rolling_j,
        service_j: e.service_j,
        final_drive_j: e.final_drive_j,
        kinetic_change_j,
        residual_j: residual,
        relative_residual: if scale > 0.0 { residual.abs() / scale } else { 0.0 },
        retarder_share: if e.gravity_j.abs() > 0.0 { e.retarder_j / e.gravity_j } else { 0.0 },
    }
}

/// Settling of `v` into the band around the set speed in force at each row, `v_set_rows`
/// (the set speed `v_set`, lowered where `control.speed_limits` says).
pub fn speed_hold(t: &[f64], v: &[f64], v_set: f64, v_set_rows: &[f64]) -> SpeedHold {
    let err: Vec<f64> = v.iter().zip(v_set_rows).map(|(x, s)| x - s).collect();
    let last_out = err.iter().rposition(|e| e.abs() > SPEED_BAND_M_S);
    let (settling, after) = match last_out {
        None => (Some(t[0]), Some(max_of(&err.iter().map(|e| e.abs()).collect::<Vec<_>>()))),
        Some(i) if i + 1 < t.len() => {
            (Some(t[i + 1]), Some(max_of(&err[i + 1..].iter().map(|e| e.abs()).collect::<Vec<_>>())))
        }
        Some(_) => (None, None),
    };
    let half = t.len() / 2;
    SpeedHold {
        set_speed_m_s: v_set,
        set_speed_km_h: v_set / KMH,
        band_km_h: SPEED_BAND_M_S / KMH,
        settling_time_s: settling,
        max_error_after_settling_km_h: after.map(|a| a / KMH),
        max_error_km_h: max_of(&err.iter().map(|e| e.abs()).collect::<Vec<_>>()) / KMH,
        mean_error_second_half_km_h: time_mean(&t[half..], &err[half..]) / KMH,
    }
}

/// Builds the summary of a vehicle-level run.
pub fn summarize(inp: &SummaryInput<'_>) -> RunSummary {
    let s = inp.series;
    let sc = inp.scenario;
    let t = s.column("time_s");
    let x = s.column("distance_m");
    let v = s.column("speed_km_h");
    let torque = s.column("retarder_torque_nm");
    let power = s.column("retarder_power_w");
    let demand = s.column("brake_demand");
    let filling = s.column("filling");
    let mu = s.column("adhesion_used");
    let mut intervals: Vec<AdhesionInterval> = Vec::new();
    let mut open: Option<AdhesionInterval> = None;
    for i in 0..t.len() {
        if mu[i] > sc.road.adhesion {
            let iv = open.get_or_insert(AdhesionInterval {
                start_s: t[i],
                end_s: t[i],
                start_distance_m: x[i],
                max_adhesion_used: mu[i],
            });
            iv.end_s = t[i];
            iv.max_adhesion_used = iv.max_adhesion_used.max(mu[i]);
        } else if let Some(iv) = open.take() {
            intervals.push(iv);
        }
    }
    intervals.extend(open);
    let service = s.column("service_brake_force_n");
    let service_time: f64 =
        t.windows(2).zip(service.iter()).filter(|(_, f)| **f > 0.0).fold(0.0, |a, (w, _)| a + (w[1] - w[0]));
    let limited = demand.iter().zip(&filling).filter(|(d, f)| **d > **f + 1e-12).count();
    let z0 = sc.route.elevation_at(sc.initial.distance_m);
    let x_end = x.last().copied().unwrap_or(sc.initial.distance_m);
    let z1 = sc.route.elevation_at(x_end);
    let speed_hold = inp.set_speed_m_s.map(|vs| {
        let vm: Vec<f64> = v.iter().map(|k| k * KMH).collect();
        let rows: Vec<f64> =
            x.iter().map(|&xi| crate::control::unit::set_speed_at(vs, &sc.control.speed_limits, xi)).collect();
        speed_hold(&t, &vm, vs, &rows)
    });
    RunSummary {
        scenario: sc.name.clone(),
        level: sc.level.name(),
        end_reason: inp.end_reason,
        end_time_s: inp.end_time_s,
        distance_m: x_end - sc.initial.distance_m,
        start_elevation_m: z0,
        end_elevation_m: z1,
        elevation_drop_m: z0 - z1,
        initial_speed_km_h: sc.initial.speed_m_s / KMH,
        final_speed_km_h: v.last().copied().unwrap_or(0.0),
        min_speed_km_h: min_of(&v),
        max_speed_km_h: max_of(&v),
        mean_speed_km_h: time_mean(&t, &v),
        max_retarder_torque_nm: max_of(&torque),
        max_retarder_power_w: max_of(&power),
        mean_retarder_power_w: time_mean(&t, &power),
        max_filling: max_of(&filling),
        torque_limited_fraction: if t.is_empty() { 0.0 } else { limited as f64 / t.len() as f64 },
        gear_shifts: inp.gear_shifts,
        max_service_brake_force_n: max_of(&service).max(0.0),
        service_brake_time_s: service_time,
        max_adhesion_used: max_of(&mu),
        road_adhesion: sc.road.adhesion,
        adhesion_exceeded: intervals,
        speed_hold,
        energy: energy_balance(&inp.final_energy, inp.final_kinetic_j - inp.initial_kinetic_j),
        solver: inp.stats,
        output_rows: s.len(),
    }
}

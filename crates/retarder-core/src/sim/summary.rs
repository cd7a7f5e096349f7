//! Figures of merit of a run (written as `summary.json`).

use super::sink::{column_index, OutputError, RowSink};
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
    /// `control.speed_limits`): from the row that ends the approach through the band (the first
    /// after the settling time whose error has changed sign or no longer shrinks), so the
    /// overshoot counts and the band's edge crossed on the way in does not.
    pub max_error_after_settling_km_h: Option<f64>,
    /// Largest |v − v_set| in the whole run [km/h].
    pub max_error_km_h: f64,
    /// Mean v − v_set after settling (from the same row) to the end, the offset the function
    /// holds [km/h] (None: never settles).
    pub mean_error_after_settling_km_h: Option<f64>,
    /// The current's ripple while the speed is held [A] (the current the unit asks for,
    /// `current_request_a`: the coil's but for the driver's jump across the valve's overlap,
    /// which does not move the pressure): the median, over the 10 s
    /// windows that stay within the band and brake throughout, of the current's range about
    /// its linear trend (sim::ripple; the full level; None without such a window).
    pub current_ripple_a: Option<f64>,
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
    /// Taken by the driveline part composed into the run (sim::part; absent without one) [J].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part_j: Option<f64>,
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
    /// Fraction of output rows in which the control unit's torque limit (or the derating) cut
    /// the demand: the mean of the `torque_limited` column [-].
    pub torque_limited_fraction: f64,
    /// Number of gear shifts [-].
    pub gear_shifts: u32,
    /// Highest engine speed on the output grid, in gear [rpm] (0 in neutral).
    pub max_engine_speed_rpm: f64,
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
    /// What the answer rests on that the user probably did not mean (an engine over-speed, a
    /// runaway, a boiling coolant), one line each: summary.json lists them under `warnings`
    /// with the loader's.
    #[serde(skip)]
    pub alerts: Vec<String>,
}

/// What [`summarize`] needs besides the rows.
pub struct SummaryInput<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Why the run ended.
    pub end_reason: EndReason,
    /// Final time [s].
    pub end_time_s: f64,
    /// Final cumulative energies.
    pub final_energy: Energies,
    /// Work taken by the driveline part composed into the run [J] (`None` without one).
    pub part_work_j: Option<f64>,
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

/// The energy balance from the final cumulative energies, with the work `part_j` of the
/// driveline part composed into the run (one more sink; `None` without a part).
pub fn energy_balance(e: &Energies, kinetic_change_j: f64, part_j: Option<f64>) -> EnergyBalance {
    let mut dissipated = e.retarder_j + e.drag_j + e.air_j + e.rolling_j + e.service_j + e.final_drive_j;
    let mut terms = kinetic_change_j.abs()
        + e.retarder_j.abs()
        + e.drag_j.abs()
        + e.air_j.abs()
        + e.rolling_j.abs()
        + e.service_j.abs();
    if let Some(w) = part_j {
        dissipated += w;
        terms += w.abs();
    }
    let residual = e.gravity_j - (kinetic_change_j + dissipated);
    let scale = e.gravity_j.abs().max(terms);
    EnergyBalance {
        gravity_j: e.gravity_j,
        retarder_j: e.retarder_j,
        drag_j: e.drag_j,
        air_j: e.air_j,
        rolling_j: e.rolling_j,
        service_j: e.service_j,
        final_drive_j: e.final_drive_j,
        part_j,
        kinetic_change_j,
        residual_j: residual,
        relative_residual: if scale > 0.0 { residual.abs() / scale } else { 0.0 },
        retarder_share: if e.gravity_j.abs() > 0.0 { e.retarder_j / e.gravity_j } else { 0.0 },
    }
}

/// The trapezoidal integral of a sampled signal, row by row.
#[derive(Debug, Clone, Copy, Default)]
pub struct Trapezoid {
    /// ∫ y dt so far.
    pub area: f64,
    last: Option<(f64, f64)>,
    start_t: f64,
}

impl Trapezoid {
    /// Adds the sample `y` at `t` (times increasing).
    pub fn push(&mut self, t: f64, y: f64) {
        match self.last {
            Some((t0, y0)) => self.area += 0.5 * (y0 + y) * (t - t0),
            None => self.start_t = t,
        }
        self.last = Some((t, y));
    }

    /// The time mean since the first sample (the sample itself if only one, 0 if none).
    pub fn mean(&self) -> f64 {
        match self.last {
            Some((t, _)) if t > self.start_t => self.area / (t - self.start_t),
            Some((_, y)) => y,
            None => 0.0,
        }
    }
}

/// Settling of the speed into the band around the set speed in force, row by row: the first
/// row after the last one outside the band; then, from the row that ends the approach through
/// the band (the first whose error has changed sign or no longer shrinks), the largest and
/// mean error (a run that starts within the band has no approach).
#[derive(Debug, Clone, Copy)]
struct HoldTracker {
    set_speed_m_s: f64,
    max_error: f64,
    /// The last row's error [m/s] (None before the first row).
    last_error: Option<f64>,
    /// When the speed entered the band after its last row outside [s] (None: outside now).
    settled_s: Option<f64>,
    /// Once the approach is over, the largest |error| and ∫ error dt since (None while the
    /// speed still closes on the set speed, or is outside the band).
    hold: Option<(f64, Trapezoid)>,
}

impl HoldTracker {
    fn new(set_speed_m_s: f64) -> Self {
        Self { set_speed_m_s, max_error: 0.0, last_error: None, settled_s: None, hold: None }
    }

    fn push(&mut self, t: f64, err: f64) {
        self.max_error = self.max_error.max(err.abs());
        let prev = self.last_error.replace(err);
        if err.abs() > SPEED_BAND_M_S {
            (self.settled_s, self.hold) = (None, None);
            return;
        }
        self.settled_s.get_or_insert(t);
        // The approach ends at the first row that has crossed the set speed or closes on it no
        // more (the run's first row has none); that row is the hold's first.
        let over = prev.is_none_or(|p| err * p <= 0.0 || err.abs() >= p.abs());
        if self.hold.is_none() && over {
            self.hold = Some((0.0, Trapezoid::default()));
        }
        if let Some((max_after, mean)) = &mut self.hold {
            *max_after = max_after.max(err.abs());
            mean.push(t, err);
        }
    }

    /// The largest |error| and the mean error of the hold [m/s]; while the approach lasts to
    /// the end, the last row's (the closest it came).
    fn hold(&self) -> Option<(f64, f64)> {
        self.settled_s?;
        Some(match &self.hold {
            Some((max_after, mean)) => (*max_after, mean.mean()),
            None => {
                let e = self.last_error.unwrap_or_default();
                (e.abs(), e)
            }
        })
    }

    fn figures(&self, ripple: Option<&super::ripple::RippleTracker>) -> SpeedHold {
        SpeedHold {
            current_ripple_a: ripple.and_then(|r| r.median()),
            set_speed_m_s: self.set_speed_m_s,
            set_speed_km_h: self.set_speed_m_s / KMH,
            band_km_h: SPEED_BAND_M_S / KMH,
            settling_time_s: self.settled_s,
            max_error_after_settling_km_h: self.hold().map(|h| h.0 / KMH),
            max_error_km_h: self.max_error / KMH,
            mean_error_after_settling_km_h: self.hold().map(|h| h.1 / KMH),
        }
    }
}

/// Column indices the vehicle figures read.
#[derive(Debug, Clone, Copy, Default)]
struct Cols {
    t: usize,
    x: usize,
    v: usize,
    torque: usize,
    power: usize,
    limited: usize,
    filling: usize,
    mu: usize,
    service: usize,
    engine: usize,
    /// The column of the current the unit asks for (the full level).
    current: Option<usize>,
}

/// The vehicle's figures of merit, accumulated row by row (a [`RowSink`]): memory does not
/// grow with the run (the adhesion intervals aside, one per excursion).
#[derive(Debug, Clone)]
pub struct VehicleFigures<'a> {
    sc: &'a Scenario,
    c: Cols,
    rows: usize,
    x_last: Option<f64>,
    v_last: f64,
    v_min: f64,
    v_max: f64,
    v_mean: Trapezoid,
    torque_max: f64,
    power_max: f64,
    power_mean: Trapezoid,
    filling_max: f64,
    service_max: f64,
    mu_max: f64,
    /// The highest engine speed [rpm] and the speed [km/h] and distance [m] where it was.
    engine_max: (f64, f64, f64),
    /// The distance where the highest speed was reached [m].
    v_max_at: f64,
    limited: usize,
    /// Time and service-brake force of the previous row.
    prev: Option<(f64, f64)>,
    service_time: f64,
    intervals: Vec<AdhesionInterval>,
    open: Option<AdhesionInterval>,
    hold: Option<HoldTracker>,
    ripple: Option<super::ripple::RippleTracker>,
}

impl<'a> VehicleFigures<'a> {
    /// Figures of a run of `sc`; with a set speed, how well it was held.
    pub fn new(sc: &'a Scenario, set_speed_m_s: Option<f64>) -> Self {
        Self {
            sc,
            c: Cols::default(),
            rows: 0,
            x_last: None,
            v_last: 0.0,
            v_min: f64::INFINITY,
            v_max: f64::NEG_INFINITY,
            v_mean: Trapezoid::default(),
            torque_max: f64::NEG_INFINITY,
            power_max: f64::NEG_INFINITY,
            power_mean: Trapezoid::default(),
            filling_max: f64::NEG_INFINITY,
            service_max: f64::NEG_INFINITY,
            mu_max: f64::NEG_INFINITY,
            engine_max: (0.0, 0.0, 0.0),
            v_max_at: 0.0,
            limited: 0,
            prev: None,
            service_time: 0.0,
            intervals: Vec::new(),
            open: None,
            hold: set_speed_m_s.map(HoldTracker::new),
            ripple: None,
        }
    }
}

impl RowSink for VehicleFigures<'_> {
    fn begin(&mut self, columns: &[&'static str]) -> Result<(), OutputError> {
        let i = |n| column_index(columns, n);
        self.c = Cols {
            t: i("time_s"),
            x: i("distance_m"),
            v: i("speed_km_h"),
            torque: i("retarder_torque_nm"),
            power: i("retarder_power_w"),
            limited: i("torque_limited"),
            filling: i("filling"),
            mu: i("adhesion_used"),
            service: i("service_brake_force_n"),
            engine: i("engine_speed_rpm"),
            current: columns.iter().position(|c| *c == "current_request_a"),
        };
        if self.hold.is_some() && self.c.current.is_some() {
            self.ripple = Some(super::ripple::RippleTracker::default());
        }
        Ok(())
    }

    fn push(&mut self, r: &[f64]) -> Result<(), OutputError> {
        let c = self.c;
        let (t, x, v) = (r[c.t], r[c.x], r[c.v]);
        self.rows += 1;
        self.x_last = Some(x);
        self.v_last = v;
        self.v_min = self.v_min.min(v);
        if v > self.v_max {
            (self.v_max, self.v_max_at) = (v, x);
        }
        if r[c.engine] > self.engine_max.0 {
            self.engine_max = (r[c.engine], v, x);
        }
        self.v_mean.push(t, v);
        self.torque_max = self.torque_max.max(r[c.torque]);
        self.power_max = self.power_max.max(r[c.power]);
        self.power_mean.push(t, r[c.power]);
        self.filling_max = self.filling_max.max(r[c.filling]);
        self.service_max = self.service_max.max(r[c.service]);
        let mu = r[c.mu];
        self.mu_max = self.mu_max.max(mu);
        self.limited += usize::from(r[c.limited] > 0.5);
        // Service-brake time: the intervals that start with the brakes applied.
        if let Some((t0, f0)) = self.prev {
            if f0 > 0.0 {
                self.service_time += t - t0;
            }
        }
        self.prev = Some((t, r[c.service]));
        if mu > self.sc.road.adhesion {
            let iv = self.open.get_or_insert(AdhesionInterval {
                start_s: t,
                end_s: t,
                start_distance_m: x,
                max_adhesion_used: mu,
            });
            iv.end_s = t;
            iv.max_adhesion_used = iv.max_adhesion_used.max(mu);
        } else if let Some(iv) = self.open.take() {
            self.intervals.push(iv);
        }
        if let Some(h) = self.hold.as_mut() {
            let vset = crate::control::unit::set_speed_at(h.set_speed_m_s, &self.sc.control.speed_limits, x);
            let err = v * KMH - vset;
            h.push(t, err);
            if let (Some(rt), Some(ci)) = (self.ripple.as_mut(), c.current) {
                rt.push(t, r[ci], err.abs() <= SPEED_BAND_M_S);
            }
        }
        Ok(())
    }
}

impl VehicleFigures<'_> {
    /// Where the highest speed was first reached [m] (0 before any row).
    pub fn max_speed_distance_m(&self) -> f64 {
        self.v_max_at
    }
}

/// Builds the summary of a vehicle-level run from its accumulated figures.
pub fn summarize(inp: &SummaryInput<'_>, f: &VehicleFigures<'_>) -> RunSummary {
    let sc = inp.scenario;
    let mut intervals = f.intervals.clone();
    intervals.extend(f.open);
    let z0 = sc.route.elevation_at(sc.initial.distance_m);
    let x_end = f.x_last.unwrap_or(sc.initial.distance_m);
    let z1 = sc.route.elevation_at(x_end);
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
        final_speed_km_h: if f.rows > 0 { f.v_last } else { 0.0 },
        min_speed_km_h: f.v_min,
        max_speed_km_h: f.v_max,
        mean_speed_km_h: f.v_mean.mean(),
        max_retarder_torque_nm: f.torque_max,
        max_retarder_power_w: f.power_max,
        mean_retarder_power_w: f.power_mean.mean(),
        max_filling: f.filling_max,
        torque_limited_fraction: if f.rows == 0 { 0.0 } else { f.limited as f64 / f.rows as f64 },
        gear_shifts: inp.gear_shifts,
        max_engine_speed_rpm: f.engine_max.0,
        max_service_brake_force_n: f.service_max.max(0.0),
        service_brake_time_s: f.service_time,
        max_adhesion_used: f.mu_max,
        road_adhesion: sc.road.adhesion,
        adhesion_exceeded: intervals,
        speed_hold: f.hold.map(|h| h.figures(f.ripple.as_ref())),
        energy: energy_balance(&inp.final_energy, inp.final_kinetic_j - inp.initial_kinetic_j, inp.part_work_j),
        solver: inp.stats,
        output_rows: f.rows,
        alerts: alerts(sc, f),
    }
}

/// The vehicle's alerts: an engine over its highest speed, a speed above what the vehicle is
/// built for (docs/outputs.md, "warnings").
fn alerts(sc: &Scenario, f: &VehicleFigures<'_>) -> Vec<String> {
    let mut out = vec![];
    let km = |x: f64| x / 1000.0;
    let gb = &sc.vehicle.gearbox;
    let (rpm, v, x) = f.engine_max;
    if rpm > gb.max_engine_rpm {
        out.push(format!(
            "the engine reaches {rpm:.0} rpm at {v:.0} km/h (km {:.2}), above vehicle.gearbox.max_engine_rpm = {:.0}: \
             no engine is allowed to be driven so fast; a gearbox would shift up, or the brakes must hold the vehicle slower",
            km(x),
            gb.max_engine_rpm
        ));
    }
    let v_top = sc.vehicle.max_speed_m_s / KMH;
    if f.v_max > v_top {
        let alone = if sc.driver.service_brakes {
            ""
        } else {
            " (driver.service_brakes = false: the retarder and the engine alone)"
        };
        out.push(format!(
            "a runaway: the vehicle reaches {:.0} km/h (km {:.2}), above vehicle.max_speed_km_h = {v_top:.0}: its brakes \
             cannot hold it on this route{alone}",
            f.v_max,
            km(f.v_max_at)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hold's figures count from the row that ends the approach through the ±0.5 km/h band:
    /// coming up from −0.6 km/h, the rows at −0.4, −0.3 and −0.1 close on the set speed and are
    /// the approach; +0.05 crossed it and is the hold's first, so the largest error after
    /// settling is the overshoot's 0.1 km/h, not the −0.4 at which the band was entered (on
    /// rows half as far apart the band's edge would be met nearer −0.5). The settling time is
    /// still the band's entry. A run that starts within the band has no approach.
    #[test]
    fn the_hold_counts_from_the_end_of_the_approach() {
        let rows = |errors_km_h: &[f64]| {
            let mut h = HoldTracker::new(10.0);
            for (k, e) in errors_km_h.iter().enumerate() {
                h.push(k as f64, e * KMH);
            }
            h.figures(None)
        };
        let up = rows(&[-0.6, -0.4, -0.3, -0.1, 0.05, 0.1, 0.02]);
        assert_eq!(up.settling_time_s, Some(1.0));
        assert!((up.max_error_after_settling_km_h.unwrap() - 0.1).abs() < 1e-12);
        // From the row at +0.05 (t = 4) to the end: the trapezoids' mean of 0.05, 0.1, 0.02.
        let mean = (0.5 * (0.05 + 0.1) + 0.5 * (0.1 + 0.02)) / 2.0;
        assert!((up.mean_error_after_settling_km_h.unwrap() - mean).abs() < 1e-12);
        // Within the band from the first row: every row counts.
        let within = rows(&[-0.4, -0.3, -0.1]);
        assert!((within.max_error_after_settling_km_h.unwrap() - 0.4).abs() < 1e-12);
        // An approach that lasts to the end: the closest it came.
        let closing = rows(&[-0.6, -0.4, -0.3, -0.2]);
        assert!((closing.max_error_after_settling_km_h.unwrap() - 0.2).abs() < 1e-12);
    }
}

//! Does the brake reach its rating at full current? The static map of docs/physics.md §5a:
//! coil current → sump pressure → filling → λ → torque, at full current.
//!
//! ```text
//! p_y,max = min(K_fc·i_max/A_fb, P_s)          the sump pressure at full current (§4)
//! p_full(ω) = static filling at p_y,max        (§5, dp/dt = 0, clamped to [0, p_max])
//! T_full(ω) = λ(p_full)·ρ·ω²·D⁵                the most the valve can make the brake give
//! T_lim(ω)  = min(T_max, P_max/ω)              what the control unit allows (§6)
//! ```
//! The dynamic pressure `c_din·ρ·(ω·D/2)²·p` grows with ω², so at a fixed sump pressure the
//! filling falls with speed: T_full rises towards `4·λ_1·D³·((1 + a)·p_y,max − …)/c_din` while
//! T_lim falls. The brake reaches its limit at every speed where a full circuit would if the
//! sump pressure holds the full circuit at ω_N, the lowest speed at which the full brake
//! reaches its limit (`λ(p_max)·ρ·ω_N²·D⁵ = T_lim(ω_N)`): `p_y(p_max, ω_N) ≤ p_y,max`.
//!
//! **The derived c_din** ([`derived_dynamic_pressure_coefficient`]): nobody knows a retarder's
//! dynamic-pressure coefficient; its rating and size they do. The default is the paper's 15
//! scaled by that condition: with `Π = ((1 + a)·p_y,max − ρg·(H_1 − H) + a·ρg·(h(p_max) − H_1))
//! / (ρ·(D/2)²·ω_N²·p_max)`, the c_din that makes p_y,max hold the full circuit at ω_N,
//! `c_din = 15·Π/Π_paper`: the paper's brake keeps its 15 (Π_paper = 14.84: its 2 bar hold
//! p = 0.99 at 67.8 rad/s), and any other brake gets the same proportion between its valve's
//! pressure and its dynamic pressure at the speed where it reaches its rating.

use crate::constants::{KMH, RPM_PER_RAD_S};
use crate::oil::{CircuitParams, SumpParams};
use crate::params::Value;
use crate::retarder::{Mounting, RetarderParams};
use crate::scenario::{ModelLevel, Scenario};
use crate::vehicle::ShiftMode;
use std::sync::LazyLock;

/// The key of c_din.
pub const KEY: &str = "retarder.dynamic_pressure_coefficient";

/// The paper's dynamic-pressure coefficient (docs/physics.md §5).
pub const PAPER_DYNAMIC_PRESSURE_COEFFICIENT: f64 = 15.0;

/// Below this share of the limit the brake counts as not reaching it (the paper's own brake
/// reaches 99 % of its 4000 N m just above its nominal 67.8 rad/s).
pub const SHORTFALL_TOLERANCE: f64 = 0.03;

/// The parts of a brake its static map at full current needs.
#[derive(Debug, Clone, Copy)]
pub struct FullCurrentMap<'a> {
    /// The retarder (torque law, rating).
    pub retarder: &'a RetarderParams,
    /// Its working circuit.
    pub circuit: &'a CircuitParams,
    /// Its sump.
    pub sump: &'a SumpParams,
    /// The sump's gauge pressure at full current, p_y,max [Pa].
    pub sump_pressure_pa: f64,
}

impl<'a> FullCurrentMap<'a> {
    /// The map of a scenario's brake.
    pub fn of(sc: &'a Scenario) -> Self {
        Self {
            retarder: &sc.retarder,
            circuit: &sc.circuit,
            sump: &sc.sump,
            sump_pressure_pa: sc.static_map().full_current_sump_pressure(),
        }
    }

    /// Filling and torque at full current at rotor speed `omega` [-, N m].
    pub fn at(&self, omega: f64) -> (f64, f64) {
        let r = self.retarder;
        let p = self.circuit.static_filling(
            self.sump,
            r.oil_density_kg_m3,
            r.rotor_diameter_m,
            self.sump_pressure_pa,
            omega,
        );
        (p, r.torque(p, omega))
    }

    /// ω_N: the lowest rotor speed at which the full circuit reaches the torque limit
    /// [rad/s]; None without a finite rating.
    pub fn rated_speed(&self) -> Option<f64> {
        let r = self.retarder;
        let k = r.lambda.lambda(self.circuit.max_filling(self.sump)) * r.torque_scale();
        if k <= 0.0 || k.is_nan() || !r.max_torque_nm.is_finite() && !r.max_power_w.is_finite() {
            return None;
        }
        // T_max reached at ω_T = √(T_max/k) unless the power limit binds before: k·ω³ = P_max.
        let w_t = (r.max_torque_nm / k).sqrt();
        let w_p = (r.max_power_w / k).cbrt();
        Some(if w_t * r.max_torque_nm <= r.max_power_w { w_t } else { w_p })
    }

    /// Π: the c_din that makes the full-current sump pressure hold the full circuit at
    /// ω_N (module docs); None without a rating or where no pressure fills the circuit.
    fn filling_coefficient(&self) -> Option<f64> {
        let r = self.retarder;
        let w = self.rated_speed()?;
        let p_max = self.circuit.max_filling(self.sump);
        // The static sump pressure that holds p_max at ω_N is linear in c_din (§5): from its
        // values at c_din = 0 and 1, the c_din at which it is p_y,max.
        let p_y = |c_din: f64| {
            let circuit = CircuitParams { dynamic_pressure_coefficient: c_din, ..*self.circuit };
            circuit.static_sump_pressure(self.sump, r.oil_density_kg_m3, r.rotor_diameter_m, p_max, w)
        };
        let (p0, p1) = (p_y(0.0), p_y(1.0));
        let pi = (self.sump_pressure_pa - p0) / (p1 - p0);
        (pi.is_finite() && pi > 0.0).then_some(pi)
    }

    /// Where the brake falls short of its limit at full current, over rotor speeds up to
    /// `omega_top`: only speeds where the full circuit would reach the limit count (below ω_N
    /// no filling can).
    pub fn shortfall(&self, omega_top: f64) -> Option<Shortfall> {
        let w_n = self.rated_speed()?;
        if omega_top <= w_n || omega_top.is_nan() {
            return None;
        }
        const N: usize = 200;
        let mut out: Option<Shortfall> = None;
        for k in 0..=N {
            let w = w_n + (omega_top - w_n) * k as f64 / N as f64;
            let (p, t) = self.at(w);
            let lim = self.retarder.torque_limit(w);
            if t >= (1.0 - SHORTFALL_TOLERANCE) * lim {
                continue;
            }
            let s = out.get_or_insert(Shortfall {
                from_rad_s: w,
                to_rad_s: w,
                worst_rad_s: w,
                worst_filling: p,
                worst_torque_nm: t,
                worst_limit_nm: lim,
            });
            s.to_rad_s = w;
            if t / lim < s.worst_torque_nm / s.worst_limit_nm {
                (s.worst_rad_s, s.worst_filling, s.worst_torque_nm, s.worst_limit_nm) = (w, p, t, lim);
            }
        }
        out
    }
}

/// Speeds at which full current leaves the brake below its limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shortfall {
    /// The lowest such rotor speed [rad/s].
    pub from_rad_s: f64,
    /// The highest [rad/s].
    pub to_rad_s: f64,
    /// Where the torque is the smallest share of the limit [rad/s].
    pub worst_rad_s: f64,
    /// The filling there [-].
    pub worst_filling: f64,
    /// The torque there [N m].
    pub worst_torque_nm: f64,
    /// The limit there [N m].
    pub worst_limit_nm: f64,
}

/// The default c_din of a scenario: the paper's 15 scaled by Π/Π_paper (module docs); the
/// paper's 15 where the brake has no rating or no sump pressure fills its circuit.
pub fn derived_dynamic_pressure_coefficient(sc: &Scenario) -> f64 {
    // The paper's brake: every default, with the paper's c_din given (so that resolving it does
    // not come back here).
    static PI_PAPER: LazyLock<Option<f64>> = LazyLock::new(|| {
        let mut input = Value::table();
        input.set_path(KEY, Value::Num(PAPER_DYNAMIC_PRESSURE_COEFFICIENT));
        let paper = crate::params::resolve(&input, "paper", &crate::params::NoFiles).ok()?.scenario;
        // At the paper's nominal 2 bar (its balanced valve has no droop): the paper's
        // statement that this pressure holds p = 0.99 at ω_N is what c_din = 15 stands for.
        let map = paper.static_map();
        let nominal = FullCurrentMap {
            sump_pressure_pa: map.full_current_sump_pressure() + map.droop_pa,
            ..FullCurrentMap::of(&paper)
        };
        nominal.filling_coefficient()
    });
    match (FullCurrentMap::of(sc).filling_coefficient(), *PI_PAPER) {
        (Some(pi), Some(p0)) => PAPER_DYNAMIC_PRESSURE_COEFFICIENT * (pi / p0),
        _ => PAPER_DYNAMIC_PRESSURE_COEFFICIENT,
    }
}

/// The highest rotor speed a run of `sc` may ask the brake at [rad/s]: at the full and vehicle
/// levels the propshaft at 10 km/h above the highest of the initial, set and driver's target
/// speeds, at the brake level the rotor speed signal's highest; None at the valve level.
pub fn top_rotor_speed(sc: &Scenario) -> Option<f64> {
    match sc.level {
        ModelLevel::Brake => Some(sc.rotor_speed.range().1),
        ModelLevel::Full | ModelLevel::Vehicle => {
            let set = sc.control.mode.set_speed_m_s().unwrap_or(0.0);
            let v = sc.initial.speed_m_s.max(set).max(sc.driver.target_speed_m_s.unwrap_or(0.0));
            let w_p = sc.vehicle.propshaft_speed(v + 10.0 * KMH);
            Some(match sc.retarder.mounting {
                Mounting::Secondary => w_p,
                // On the gearbox input: the engine's speed times the step-up; an automatic
                // gearbox keeps the engine below its upshift speed except in the top gear.
                Mounting::Primary { step_up_ratio } => {
                    let g = &sc.vehicle.gearbox;
                    let engine = match g.shift {
                        ShiftMode::Fixed { gear } => g.ratio(gear).unwrap_or(0.0) * w_p,
                        ShiftMode::Automatic { upshift_rpm, .. } => {
                            let first = g.ratios.first().copied().unwrap_or(0.0) * w_p;
                            let top = g.ratios.last().copied().unwrap_or(0.0) * w_p;
                            first.min(upshift_rpm / RPM_PER_RAD_S).max(top)
                        }
                    };
                    step_up_ratio * engine
                }
            })
        }
        ModelLevel::Valve => None,
    }
}

/// A rating the user gave that the full brake reaches only above every speed the run needs
/// (λ(p_max)·ρ·D⁵·ω² stays below it): the warning names the speed where it is reached and what
/// the brake gives at the run's top speed. Below ω_N every retarder is weaker than its rating
/// (the torque grows with ω²); a rating never reached on the route usually means a λ law meant
/// for another speed.
pub fn unreachable_rating_warning(sc: &Scenario) -> Option<String> {
    let map = FullCurrentMap::of(sc);
    let (w_n, w_top) = (map.rated_speed()?, top_rotor_speed(sc)?);
    if w_top >= w_n {
        return None;
    }
    let r = &sc.retarder;
    let p_max = sc.circuit.max_filling(&sc.sump);
    let speed = |w: f64| match (sc.level, sc.retarder.mounting) {
        (ModelLevel::Brake, _) | (_, Mounting::Primary { .. }) => format!("rotor {w:.0} rad/s"),
        _ => format!("{:.0} km/h (propshaft {w:.0} rad/s)", sc.vehicle.speed_from_propshaft(w) / KMH),
    };
    Some(format!(
        "the full brake (λ(p_max) = {:.4}) reaches its limit of {:.0} N m only from {}, above every speed of this run \
         (at most {}: {:.0} N m there); if the data sheet rates it at a lower speed, λ(1) = T_max/(ρ·D⁵·ω²) at that \
         speed (retarder.lambda1, retarder.lambda0, retarder.rotor_diameter_m)",
        r.lambda.lambda(p_max),
        r.torque_limit(w_n),
        speed(w_n),
        speed(w_top),
        r.torque(p_max, w_top),
    ))
}

/// The warning of `check` and of every run when full current leaves the brake below its limit
/// (docs/scenario.md, rules between keys): at which speeds, what it reaches, which keys set it.
pub fn shortfall_warning(sc: &Scenario) -> Option<String> {
    // The vehicle level takes the filling itself: no valve to fall short.
    if sc.level == ModelLevel::Vehicle {
        return None;
    }
    let map = FullCurrentMap::of(sc);
    let s = map.shortfall(top_rotor_speed(sc)?)?;
    let speeds = |w0: f64, w1: f64| {
        let rad = if (w1 - w0).abs() < 0.05 { format!("{w0:.0} rad/s") } else { format!("{w0:.0}–{w1:.0} rad/s") };
        match sc.level {
            ModelLevel::Full if sc.retarder.mounting == Mounting::Secondary => {
                let kmh = |w: f64| sc.vehicle.speed_from_propshaft(w) / KMH;
                format!("{:.0}–{:.0} km/h (propshaft {rad})", kmh(w0), kmh(w1))
            }
            _ => format!("rotor {rad}"),
        }
    };
    let at = match sc.level {
        ModelLevel::Full if sc.retarder.mounting == Mounting::Secondary => {
            format!("{:.0} km/h", sc.vehicle.speed_from_propshaft(s.worst_rad_s) / KMH)
        }
        _ => format!("{:.0} rad/s", s.worst_rad_s),
    };
    Some(format!(
        "the brake cannot reach its torque limit at full current ({} A, {:.2} bar in the sump) at {}: at {at} the \
         dynamic pressure of the circuit holds the filling at {:.2}, {:.0} N m ({:.0} kW) where the limit is {:.0} N m \
         ({:.0} kW). The keys that set it: retarder.dynamic_pressure_coefficient (c_din = {}; for this brake the \
         default is {:.2}, docs/physics.md §5a), valve.coil_force_n_a, valve.feedback_area_m2, control.max_current_a \
         and valve.supply_pressure_gauge_pa (the sump pressure), retarder.entry_area_m2 and retarder.exit_area_m2",
        sc.control.max_current_a,
        map.sump_pressure_pa / 1e5,
        speeds(s.from_rad_s, s.to_rad_s),
        s.worst_filling,
        s.worst_torque_nm,
        s.worst_torque_nm * s.worst_rad_s / 1e3,
        s.worst_limit_nm,
        s.worst_limit_nm * s.worst_rad_s / 1e3,
        crate::params::spec::short(sc.circuit.dynamic_pressure_coefficient),
        derived_dynamic_pressure_coefficient(sc),
    ))
}

//! **Every scenario parameter, declared once**: key, unit, default, range, one-line meaning,
//! and where it lives in the model. The order is the order of resolution: a computed default
//! or a range bound may use only parameters declared above it.
//!
//! Symbols and equations are those of docs/physics.md (section numbers in the docs).

use super::custom;
use super::spec::{
    closed, num, open_closed, param, Aside, Bound, Choice, Dflt, Flag, Int, Kind, List, Order, Param, Range,
    SignalParam, Text, POSITIVE_OR_INF,
};
use crate::constants::{G, KMH};
use crate::control::blending::Blending;
use crate::control::StageReference;
use crate::control::{AntiWindup, ControlMode, PidParams, Signal};
use crate::engine_brake::EngineBrakeKind;
use crate::pneumatics::dither::DitherModel;
use crate::pneumatics::PortShape;
use crate::retarder::{Fluid, LambdaLaw, Mounting};
use crate::route::RouteForm;
use crate::scenario::{ModelLevel, Scenario};
use crate::solver::Method;
use crate::thermal::gsrs::GsrsLaw;
use crate::thermal::BrakeModel;
use crate::vehicle::{RollingLoad, ShiftMode};
use std::sync::LazyLock;

use Dflt::{Absent, Computed, Required, Value as V};

/// A number parameter that is one field of the scenario, written once: the key, the field's
/// path (its getter and setter follow from it), unit, default, range and meaning.
/// `field!(vehicle.mass_kg, …)` is the key `"vehicle.mass_kg"` at `Scenario::vehicle.mass_kg`;
/// `field!("simulation.rtol" => simulation.solver.rtol, …)` names a key that differs from its
/// path (the input's grouping is the user's, the struct's the model's).
macro_rules! field {
    ($key:expr => $($seg:ident).+, $unit:expr, $dflt:expr, $range:expr, $doc:expr $(,)?) => {
        num($key, $unit, $dflt, $range, |s| Some(s.$($seg).+), |s, v| s.$($seg).+ = v, $doc)
    };
    ($($seg:ident).+, $unit:expr, $dflt:expr, $range:expr, $doc:expr $(,)?) => {
        num(stringify!($($seg).+), $unit, $dflt, $range, |s| Some(s.$($seg).+), |s, v| s.$($seg).+ = v, $doc)
    };
}

/// Output intervals and sample times [s] (longer than the run is allowed: only its start and
/// end are then written, or sampled).
const INTERVAL: Range = open_closed(0.0, 1e8);
/// Controller sample times [s].
const SAMPLE_TIME: Range = open_closed(0.0, 1e3);
/// `[−50, 50]`: the steepest grade any route may have [%].
pub const GRADE: Range = closed(-50.0, 50.0);
/// Speeds in m/s and km/h.
const SPEED_M_S: Range = open_closed(0.0, 85.0);
const SPEED_KM_H: Range = open_closed(0.0, 300.0);
/// `> 0` (finite): the range of a quantity with a derived default that physics bounds only by
/// its sign (a derived default is never refused for a fixed upper bound).
const POSITIVE: Range = Range { lo: Bound::Excl(0.0), hi: Bound::None, inf: false };
/// `≥ 0` (finite).
const NON_NEGATIVE: Range = Range { lo: Bound::Incl(0.0), hi: Bound::None, inf: false };
/// Polytropic coefficients, `[1, k]`.
const ALPHA: Range = Range { lo: Bound::Incl(1.0), hi: Bound::InclOf(|s| s.air.heat_capacity_ratio, "k"), inf: false };
/// Coil currents, `[0, valve.max_current_a]`.
const CURRENT: Range =
    Range { lo: Bound::Incl(0.0), hi: Bound::InclOf(|s| s.valve.max_current_a, "valve.max_current_a"), inf: false };

fn cs(sc: &Scenario) -> bool {
    matches!(sc.control.mode, ControlMode::ConstantSpeed { .. })
}
fn pid(sc: &Scenario) -> Option<&PidParams> {
    match &sc.control.mode {
        ControlMode::ConstantSpeed { pid, .. } => Some(pid),
        _ => None,
    }
}
fn pid_mut(sc: &mut Scenario) -> Option<&mut PidParams> {
    match &mut sc.control.mode {
        ControlMode::ConstantSpeed { pid, .. } => Some(pid),
        _ => None,
    }
}
fn set_speed(sc: &Scenario) -> Option<f64> {
    sc.control.mode.set_speed_m_s()
}
fn set_set_speed(sc: &mut Scenario, v: f64) {
    if let ControlMode::ConstantSpeed { set_speed_m_s, .. } = &mut sc.control.mode {
        *set_speed_m_s = v;
    }
}
/// The SIMC gains at the set speed with the τ_c and sample time resolved so far.
fn simc(sc: &Scenario) -> PidParams {
    let p = pid(sc).copied().unwrap_or(PidParams::with_gains(0.0, 0.0, 0.0, 0.1));
    let v = set_speed(sc).unwrap_or(1.0).max(0.1);
    if full(sc) {
        crate::control::unit::chain_simc(
            &sc.static_map(),
            &sc.vehicle,
            v,
            p.closed_loop_time_constant_s,
            p.sample_time_s,
        )
    } else {
        PidParams::simc(&sc.vehicle, &sc.retarder, v, p.closed_loop_time_constant_s, p.sample_time_s)
    }
}
fn gsrs(sc: &Scenario) -> bool {
    full(sc) && sc.service_brakes.model == BrakeModel::Gsrs
}
const GSRS: &str = "model.level = \"full\" and service_brakes.model = \"gsrs\"";

/// The warning for a preview time `t_p` over four times the chain's delay (full level,
/// constant-speed mode).
fn long_preview(s: &Scenario, t_p: f64) -> Option<String> {
    let delay = crate::control::unit::CHAIN_DELAY_S;
    (s.level == ModelLevel::Full && cs(s) && t_p > 4.0 * delay).then(|| format!(
        "a preview of {t_p} s is more than four times the chain's delay ({delay} s): the brake will change its torque about {:.1} s before the grade does, and the hold is worse than with 0.3–0.5 s",
        t_p - delay))
}

/// Whether the control unit previews the route map (a preview time or a band).
fn previewed(sc: &Scenario) -> bool {
    sc.control.previews_map()
}

fn full(sc: &Scenario) -> bool {
    sc.level == ModelLevel::Full
}
const FULL: &str = "model.level = \"full\"";
fn lump(sc: &Scenario) -> bool {
    full(sc) && sc.retarder_oil.lumped
}
const LUMP: &str = "model.level = \"full\" and retarder_oil.model = \"lump\"";

/// The retarder's rated power for its exchanger [W]: `P_max`, or without one (infinite) the
/// rated torque at the run's top rotor speed (params/rating.rs), what the brake can give.
fn rated_power_w(sc: &Scenario) -> f64 {
    let p = sc.retarder.max_power_w;
    if p.is_finite() {
        return p;
    }
    let w_top = super::rating::top_rotor_speed(sc).unwrap_or(0.0);
    sc.retarder.max_torque_nm * w_top
}

/// Where the dither does not do what its keys suggest (pneumatics::dither).
fn dither_warning(s: &Scenario) -> Option<String> {
    let v = &s.valve;
    let d = &v.dither;
    if !d.on() || s.level == ModelLevel::Vehicle {
        return None;
    }
    let f_d = v.dither_force_n();
    let sliding = 4.0 * v.coulomb_friction_n / std::f64::consts::PI;
    if f_d <= sliding {
        return Some(format!(
            "the dither's force at the spool, K_fc·i_d/√(1 + (ω_d·τ_c)²) = {f_d:.3e} N, does not exceed 4/π of the friction \
             valve.coulomb_friction_n = {} N: it does not keep the spool sliding, and the spool sticks as without it",
            v.coulomb_friction_n
        ));
    }
    if d.model == DitherModel::Averaged && f_d < 3.0 * v.coulomb_friction_n {
        return Some(format!(
            "the dither's force at the spool ({f_d:.3e} N) is less than three times the friction ({} N): its averaged effect \
             is an approximation here (at 2.3 times, pressures off the resolved dither's by half the friction's band); raise \
             valve.dither_amplitude_a or check with valve.dither_model = \"resolved\"",
            v.coulomb_friction_n
        ));
    }
    if d.model == DitherModel::Resolved {
        return None;
    }
    let w_n = (2.0 * v.spring_rate_n_m / v.spool_mass_kg).sqrt().max(v.viscous_friction_n_s_m / v.spool_mass_kg);
    if d.omega() < 5.0 * w_n {
        return Some(format!(
            "the dither's {} Hz are not fast against the spool's own dynamics ({:.0} Hz): its averaged effect on the \
             friction is an approximation here; raise valve.dither_frequency_hz or check with valve.dither_model = \"resolved\"",
            d.frequency_hz,
            w_n / (2.0 * std::f64::consts::PI)
        ));
    }
    let ripple = v.dither_velocity_m_s() / d.omega();
    let overlap = v.ports.opening_position();
    (overlap > 0.0 && ripple > 0.1 * overlap).then(|| {
        format!(
        "the dither moves the spool by ±{ripple:.2e} m, more than a tenth of the port's overlap ({overlap:.2e} m): it \
         opens the ports within each period, which its averaged effect on the friction does not include"
    )
    })
}

/// A water retarder: its working fluid is the coolant, there is no oil.
fn water(sc: &Scenario) -> bool {
    sc.retarder.fluid == Fluid::Coolant
}
const NO_OIL: &str = "retarder.fluid = \"coolant\" (a water retarder has no oil and no oil-to-coolant exchanger: its heat enters the coolant at once)";
fn eb(sc: &Scenario) -> bool {
    full(sc) && sc.engine_brake.fitted()
}
const EB: &str = "model.level = \"full\" and an engine brake is fitted (engine_brake.kind)";
fn automatic(sc: &Scenario) -> bool {
    matches!(sc.vehicle.gearbox.shift, ShiftMode::Automatic { .. })
}
fn linear_lambda(sc: &Scenario) -> bool {
    matches!(sc.retarder.lambda, LambdaLaw::Linear { .. })
}

/// The declarations, in resolution order.
pub fn params() -> &'static [Param] {
    static PARAMS: LazyLock<Vec<Param>> = LazyLock::new(declare);
    &PARAMS
}

#[rustfmt::skip]
fn declare() -> Vec<Param> {
    vec![
        // ── top level ───────────────────────────────────────────────────────────────────────
        param("name", "-", Kind::Text(Text {
            default: (|_, stem| stem.to_string(), "the file's stem"),
            check: |s| if s.trim().is_empty() || s.contains(['/', '\\']) { Err("expected a non-empty name without path separators".into()) } else { Ok(()) },
            get: |s| s.name.clone(), set: |s, v| s.name = v,
        }), "scenario name; results go to `out/NAME/`"),
        param("model.level", "-", Kind::Choice(Choice {
            options: &["vehicle", "valve", "brake", "full"], default: "vehicle",
            get: |s| s.level.name(),
            set: |s, v| s.level = match v { "valve" => ModelLevel::Valve, "brake" => ModelLevel::Brake, "full" => ModelLevel::Full, _ => ModelLevel::Vehicle },
        }), "what is simulated: \"vehicle\" (the filling is the input, physics §1–2), \"valve\" (current → chamber pressure, §4), \"brake\" (current → filling → torque at a rotor speed, §4–5), \"full\" (the whole chain on the route with the coolant, §1–7, docs/chain.md)"),

        // ── simulation ──────────────────────────────────────────────────────────────────────
        field!(simulation.duration_s, "s", V(600.0), open_closed(0.0, 1e8),
            "longest simulated time; a run also ends at the route's end or at standstill"),
        field!(simulation.output_interval_s, "s", Computed(|s| s.simulation.duration_s.min(1.0), "1 (at most the duration)"), INTERVAL,
            "output grid of timeseries.csv (the final instant is always written)"),
        param("simulation.method", "-", Kind::Choice(Choice {
            options: &["auto", "dopri5", "trbdf2", "radau5"], default: "auto",
            get: |s| match s.simulation.solver.method {
                Method::Auto => "auto", Method::Dopri5 => "dopri5", Method::TrBdf2 => "trbdf2", Method::Radau5 => "radau5",
            },
            set: |s, v| s.simulation.solver.method = match v {
                "dopri5" => Method::Dopri5, "trbdf2" => Method::TrBdf2, "radau5" => Method::Radau5, _ => Method::Auto,
            },
        }), "the integrator: \"auto\" (Dormand–Prince 5(4) for the vehicle level, Radau IIA for the valve and brake levels, TR-BDF2 for the full level), \"dopri5\", \"trbdf2\" or \"radau5\" (docs/numerics.md)"),
        field!("simulation.rtol" => simulation.solver.rtol, "-", V(1e-6), closed(1e-14, 0.1),
            "relative tolerance of the integrator"),
        field!("simulation.atol" => simulation.solver.atol, "-", V(1e-6), open_closed(0.0, 1e3),
            "absolute tolerance, in each state's SI unit (m, m/s, J, Pa, kg)"),
        field!("simulation.max_step_s" => simulation.solver.max_step, "s", V(f64::INFINITY), POSITIVE_OR_INF,
            "largest integrator step"),

        // ── vehicle (physics §1) ────────────────────────────────────────────────────────────
        field!(vehicle.mass_kg, "kg", V(25_650.0), closed(100.0, 3e5),
            "total mass m (the paper's bus: 18 000 empty, 25 650 laden)"),
        field!(vehicle.wheel_radius_m, "m", V(0.54), closed(0.1, 2.0),
            "rolling radius r"),
        field!(vehicle.wheel_inertia_kg_m2, "kg m²", V(40.0), closed(0.0, 1e4),
            "all rotating inertia referred to the wheels, J_w"),
        field!(vehicle.drag_coefficient, "-", V(0.7), closed(0.0, 3.0),
            "aerodynamic drag coefficient C_D (the paper: 0.5–1.1)"),
        field!(vehicle.frontal_area_m2, "m²", V(6.4), closed(0.0, 30.0),
            "frontal area A (2.56 m × 2.5 m)"),
        field!("vehicle.rolling_resistance.c0" => vehicle.rolling_c0, "-", V(0.007), closed(0.0, 0.5),
            "rolling resistance c_r0 in C_r = c_r0 + c_r2·v²"),
        field!("vehicle.rolling_resistance.c2_s2_m2" => vehicle.rolling_c2_s2_m2, "s²/m²", V(0.0), closed(0.0, 1e-3),
            "speed term c_r2 of the rolling resistance"),
        param("vehicle.rolling_resistance_load", "-", Kind::Choice(Choice {
            options: &["all_wheels", "driven_axle"], default: "all_wheels",
            get: |s| match s.vehicle.rolling_load { RollingLoad::AllWheels => "all_wheels", RollingLoad::DrivenAxle => "driven_axle" },
            set: |s, v| s.vehicle.rolling_load = if v == "driven_axle" { RollingLoad::DrivenAxle } else { RollingLoad::AllWheels },
        }), "normal force of the rolling resistance: m·g·cos θ (\"all_wheels\") or the rear axle load F_ra (\"driven_axle\", the paper's eq 8/13)"),
        field!(vehicle.wheelbase_m, "m", V(6.0), closed(1.0, 20.0),
            "wheelbase L"),
        field!(vehicle.cog_to_front_axle_m, "m", Computed(|s| s.vehicle.wheelbase_m.min(3.0), "3 (at most L)"),
            Range { lo: Bound::Incl(0.0), hi: Bound::InclOf(|s| s.vehicle.wheelbase_m, "L"), inf: false },
            "distance of the centre of gravity behind the front axle, l_f"),
        field!(vehicle.cog_height_m, "m", V(0.854), closed(0.0, 5.0),
            "height of the centre of gravity h_g"),
        field!(vehicle.drag_height_m, "m", V(1.28), closed(0.0, 6.0),
            "height at which the air drag acts, h_a"),
        field!(vehicle.final_drive_ratio, "-", V(1.0), closed(0.2, 20.0),
            "axle ratio i_fd = ω_p/ω_w (the paper assumes 1; real buses 3–5)"),
        field!(vehicle.final_drive_efficiency, "-", V(1.0), closed(0.5, 1.0),
            "axle efficiency η_fd; the braking force is i_fd·T/(η_fd·r)"),
        field!(vehicle.regularisation_speed_m_s, "m/s", V(0.01), open_closed(0.0, 1.0),
            "v_reg of tanh(v/v_reg), the regularised sign of rolling resistance and engine drag"),
        num("vehicle.max_speed_km_h", "km/h", V(130.0), open_closed(0.0, 500.0), |s| Some(s.vehicle.max_speed_m_s / KMH), |s, v| s.vehicle.max_speed_m_s = v * KMH,
            "the highest speed the vehicle is built for: a run above it is flagged as a runaway (heavy vehicles are limited to 90–100 km/h; none is built for much more than 120)"),
        param("vehicle.gearbox.ratios", "-", Kind::List(List {
            default: || vec![3.51, 1.9, 1.43, 1.0, 0.74, 0.64], len: None, item: open_closed(0.0, 20.0), order: Order::StrictlyDecreasing,
            get: |s| s.vehicle.gearbox.ratios.clone(), set: |s, v| s.vehicle.gearbox.ratios = v,
        }), "gear ratios G, first gear first"),
        param("vehicle.gearbox.mode", "-", Kind::Choice(Choice {
            options: &["fixed", "automatic"], default: "fixed",
            get: |s| if automatic(s) { "automatic" } else { "fixed" },
            set: |s, v| s.vehicle.gearbox.shift = if v == "automatic" { ShiftMode::Automatic { upshift_rpm: 0.0, downshift_rpm: 0.0 } } else { ShiftMode::Fixed { gear: 0 } },
        }), "a fixed gear, or automatic shifting at engine speeds"),
        param("vehicle.gearbox.gear", "-", Kind::Int(Int {
            default: Computed(|s| s.vehicle.gearbox.ratios.len().min(4) as i64, "4 (at most the number of ratios)"),
            lo: 0, hi: (|s| s.vehicle.gearbox.ratios.len() as i64, "the number of ratios"),
            get: |s| match s.vehicle.gearbox.shift { ShiftMode::Fixed { gear } => gear as i64, _ => 0 },
            set: |s, v| s.vehicle.gearbox.shift = ShiftMode::Fixed { gear: v as usize },
        }), "the engaged gear, 1-based; 0 = neutral (no engine drag)").when(|s| !automatic(s), "vehicle.gearbox.mode = \"fixed\""),
        num("vehicle.gearbox.upshift_rpm", "rpm", V(2100.0), closed(300.0, 1e4),
            |s| match s.vehicle.gearbox.shift { ShiftMode::Automatic { upshift_rpm, .. } => Some(upshift_rpm), _ => None },
            |s, v| if let ShiftMode::Automatic { upshift_rpm, .. } = &mut s.vehicle.gearbox.shift { *upshift_rpm = v },
            "shift up when the engine speed G·ω_p exceeds it").when(automatic, "vehicle.gearbox.mode = \"automatic\""),
        num("vehicle.gearbox.downshift_rpm", "rpm", V(1000.0), closed(100.0, 1e4),
            |s| match s.vehicle.gearbox.shift { ShiftMode::Automatic { downshift_rpm, .. } => Some(downshift_rpm), _ => None },
            |s, v| if let ShiftMode::Automatic { downshift_rpm, .. } = &mut s.vehicle.gearbox.shift { *downshift_rpm = v },
            "shift down below it; must be below upshift_rpm·G(n+1)/G(n) for every step, or the gearbox would hunt").when(automatic, "vehicle.gearbox.mode = \"automatic\""),
        param("vehicle.gearbox.braking_downshift", "-", Kind::Flag(Flag { default: true, get: |s| s.vehicle.gearbox.braking_downshift, set: |s, v| s.vehicle.gearbox.braking_downshift = v }),
            "while a brake that acts through the gear (an engine brake, a primary retarder) is applied, shift down at the control unit's samples to the lowest gear that keeps the engine at most at upshift_rpm (full level; docs/brakes.md)").when(automatic, "vehicle.gearbox.mode = \"automatic\""),
        field!(vehicle.gearbox.drag_c0_nm, "N m", V(20.0), closed(0.0, 1e4),
            "engine drag T_drag = G·(c_0 + c_1·ω_p) (eq 12), in gear only: c_0"),
        field!(vehicle.gearbox.drag_c1_nm_s_rad, "N m s/rad", V(1.52), closed(0.0, 1e3),
            "engine drag: c_1"),

        field!(vehicle.gearbox.max_engine_rpm, "rpm", V(2600.0), closed(1000.0, 1e4),
            "the engine's highest allowed speed: the retarding chart uses a gear only below it (and above 600 rpm idle)"),

        // ── ambient ─────────────────────────────────────────────────────────────────────────
        field!(ambient.air_density_kg_m3, "kg/m³", V(1.25), closed(0.1, 2.0),
            "air density ρ_a"),
        field!(ambient.wind_speed_m_s, "m/s", V(0.0), closed(-60.0, 60.0),
            "wind along the direction of travel, tailwind positive: F_air = ½ρC_DA(v − v_w)|v − v_w|"),
        field!(ambient.pressure_pa, "Pa", V(crate::constants::P_ATM), closed(3e4, 1.2e5),
            "atmospheric pressure p_atm"),

        // ── retarder (physics §2) and its working circuit (§5) ──────────────────────────────
        field!(retarder.rotor_diameter_m, "m", V(0.32), closed(0.05, 2.0),
            "rotor profile diameter D (the paper's second brake: 0.25 with max_torque_nm = 2000)"),
        param("retarder.fluid", "-", Kind::Choice(Choice {
            options: &["oil", "coolant"], default: "oil",
            get: |s| match s.retarder.fluid { Fluid::Oil => "oil", Fluid::Coolant => "coolant" },
            set: |s, v| s.retarder.fluid = if v == "coolant" { Fluid::Coolant } else { Fluid::Oil },
        }), "the working fluid: oil (cooled through an oil-to-coolant heat exchanger) or the engine's coolant itself (a water retarder: its heat enters the coolant at once)"),
        field!(retarder.oil_density_kg_m3, "kg/m³", Computed(|s| if s.retarder.fluid == Fluid::Coolant { 1050.0 } else { 850.0 }, "850 (oil); 1050 for a water retarder (a water–glycol coolant)"), closed(500.0, 1500.0),
            "density of the working fluid ρ (the oil's, or the coolant's in a water retarder)"),
        param("retarder.lambda_table", "-", Kind::Custom(custom::LAMBDA_TABLE),
            "instead of lambda0/lambda1: λ(p) by linear interpolation in { filling = [0, …, 1], lambda = […] }"),
        num("retarder.lambda0", "-", V(0.025), closed(0.0, 5.0),
            |s| match s.retarder.lambda { LambdaLaw::Linear { lambda0, .. } => Some(lambda0), _ => None },
            |s, v| if let LambdaLaw::Linear { lambda0, .. } = &mut s.retarder.lambda { *lambda0 = v },
            "λ of the empty brake in λ(p) = λ_0 + λ_1·p (eq 11); T = λ·ρ·ω_p²·D⁵ (eq 2)").when(linear_lambda, "retarder.lambda_table is not given"),
        num("retarder.lambda1", "-", V(0.28), closed(0.0, 5.0),
            |s| match s.retarder.lambda { LambdaLaw::Linear { lambda1, .. } => Some(lambda1), _ => None },
            |s, v| if let LambdaLaw::Linear { lambda1, .. } = &mut s.retarder.lambda { *lambda1 = v },
            "dλ/dp, λ_1").when(linear_lambda, "retarder.lambda_table is not given"),
        field!(retarder.max_torque_nm, "N m", V(4000.0), Range { inf: true, ..open_closed(0.0, 1e5) },
            "rated torque T_max: the control unit keeps T ≤ min(T_max, P_max/ω_p)"),
        field!(retarder.max_power_w, "W", V(f64::INFINITY), POSITIVE_OR_INF,
            "rated power P_max"),
        param("retarder.mounting", "-", Kind::Choice(Choice {
            options: &["secondary", "primary"], default: "secondary",
            get: |s| match s.retarder.mounting { Mounting::Secondary => "secondary", Mounting::Primary { .. } => "primary" },
            set: |s, v| s.retarder.mounting = if v == "primary" { Mounting::Primary { step_up_ratio: 1.0 } } else { Mounting::Secondary },
        }), "where it sits: secondary on the propeller shaft (the paper), or primary on the gearbox input, turning at engine speed times the step-up ratio, braking through the gear and not in neutral (full and vehicle levels)"),
        num("retarder.step_up_ratio", "-", V(1.0), open_closed(0.0, 10.0),
            |s| match s.retarder.mounting { Mounting::Primary { step_up_ratio } => Some(step_up_ratio), _ => None },
            |s, v| if let Mounting::Primary { step_up_ratio } = &mut s.retarder.mounting { *step_up_ratio = v },
            "a primary retarder's rotor speed per engine speed, s").when(|s| matches!(s.retarder.mounting, Mounting::Primary { .. }), "retarder.mounting = \"primary\""),
        field!("retarder.circuit_volume_m3" => circuit.circuit_volume_m3, "m³", V(2.2e-3), closed(1e-5, 0.1),
            "oil in the full working circuit V_wc (brake level)"),
        field!("retarder.entry_area_m2" => circuit.entry_area_m2, "m²", V(740e-6), closed(1e-7, 0.01),
            "entry openings A_ul"),
        field!("retarder.exit_area_m2" => circuit.exit_area_m2, "m²", V(290e-6), closed(1e-7, 0.01),
            "exit openings A_iz"),
        field!("retarder.entry_discharge_coefficient" => circuit.entry_discharge_coefficient, "-", V(0.6), open_closed(0.0, 1.0),
            "discharge coefficient of the entry openings C_d,in"),
        field!("retarder.exit_discharge_coefficient" => circuit.exit_discharge_coefficient, "-", V(0.6), open_closed(0.0, 1.0),
            "discharge coefficient of the exit openings C_d,out"),
        field!("retarder.oil_laminar_pressure_pa" => circuit.laminar_pressure_pa, "Pa", V(10.0), open_closed(0.0, 1e4),
            "Δp_lam: below it the oil orifices' flow is linear in the pressure difference"),

        // ── road ────────────────────────────────────────────────────────────────────────────
        field!(road.adhesion, "-", V(0.8), open_closed(0.0, 1.5),
            "adhesion μ available to the driven (rear) axle; exceeding it is flagged"),

        // ── pneumatic (physics §4) ──────────────────────────────────────────────────────────
        field!("pneumatic.gas_constant_j_kg_k" => air.gas_constant_j_kg_k, "J/(kg K)", V(287.05), closed(50.0, 5000.0),
            "specific gas constant R"),
        field!("pneumatic.heat_capacity_ratio" => air.heat_capacity_ratio, "-", V(1.4), open_closed(1.0, 2.0),
            "heat capacity ratio k"),
        field!("pneumatic.air_temperature_k" => air.temperature_k, "K", V(293.15), closed(150.0, 600.0),
            "supply and initial chamber air temperature T_s"),
        field!("pneumatic.laminar_ratio" => air.laminar_ratio, "-", V(0.999), closed(0.9, 0.99999),
            "pressure ratio above which the orifice flow is linear in (1 − r)"),
        field!("pneumatic.alpha_in" => chamber.alpha_in, "-", Computed(|s| s.air.heat_capacity_ratio.min(1.4), "1.4 (at most k)"), ALPHA,
            "polytropic coefficient of the inflow in eq 18"),
        field!("pneumatic.alpha_out" => chamber.alpha_out, "-", V(1.0), ALPHA,
            "polytropic coefficient of the outflow in eq 18"),
        field!("pneumatic.alpha_volume" => chamber.alpha_volume, "-", Computed(|s| s.air.heat_capacity_ratio.min(1.2), "1.2 (at most k)"), ALPHA,
            "polytropic coefficient of the volume change in eq 18"),

        field!("pneumatic.wall_heat_conductance_w_k" => chamber.wall_conductance_w_k, "W/K", V(1.0), closed(0.0, 1e3),
            "heat conductance hA_w between the chamber air and its walls: a time constant m·c_v/hA_w of ~2 s for 2.5 l at 1 atm; 0 = no exchange"),
        field!("pneumatic.wall_temperature_k" => chamber.wall_temperature_k, "K", Computed(|s| s.air.temperature_k, "pneumatic.air_temperature_k"), closed(150.0, 600.0), "wall temperature T_w"),

        // ── sump (physics §5) ───────────────────────────────────────────────────────────────
        field!(sump.length_m, "m", V(0.3), closed(0.01, 2.0), "base length l"),
        field!(sump.width_m, "m", V(0.1), closed(0.01, 2.0), "base width b"),
        field!(sump.oil_volume_m3, "m³", V(2.5e-3), closed(1e-5, 0.5),
            "oil volume V_oil (it must fit below top_height_m)"),
        field!(sump.top_height_m, "m", V(0.15), closed(0.01, 2.0),
            "height of the sump's top H_top; air space V = V_dead + l·b·(H_top − h)"),
        field!(sump.dead_volume_m3, "m³", V(0.5e-3), closed(0.0, 0.5),
            "air volume above H_top (lines, valve body) V_dead"),
        field!(sump.rotor_inlet_height_m, "m", V(0.31), open_closed(0.0, 2.0),
            "height of the brake's entry openings H_1"),
        field!(sump.return_height_m, "m", V(0.10), closed(0.0, 2.0),
            "height of the return (non-return valve) H, below H_1"),

        // ── valve (physics §4) ──────────────────────────────────────────────────────────────
        field!(valve.spool_mass_kg, "kg", V(0.02), closed(1e-4, 10.0), "spool and armature mass M_s"),
        field!(valve.spring_rate_n_m, "N/m", V(100.0), closed(0.01, 1e6),
            "rate k_s of each centring spring (the pair: −2k_s·x)"),
        field!(valve.viscous_friction_n_s_m, "N s/m", V(2.0), closed(0.0, 1e4), "viscous friction c_s"),
        field!(valve.coulomb_friction_n, "N", V(0.02), closed(0.0, 1e3),
            "Coulomb friction F_coulomb, also the stiction limit"),
        field!(valve.coil_force_n_a, "N/A", V(2.78), open_closed(0.0, 1e3), "coil force per current K_fc"),
        field!(valve.coil_time_constant_s, "s", V(0.0), closed(0.0, 10.0),
            "L/R lag of the coil current; 0 = ideal current source"),
        field!(valve.max_current_a, "A", V(crate::pneumatics::valve::DEFAULT_MAX_CURRENT_A), open_closed(0.0, 50.0),
            "the coil's rated current: no current may exceed it"),
        field!(valve.spool_diameter_m, "m", V(0.01), closed(1e-4, 0.1), "spool diameter D_k (informative)"),
        num("valve.spool_land_width_m", "m", V(0.005), closed(1e-5, 0.1), |s| Some(2.0 * s.valve.ports.land_half_width_m), |s, v| s.valve.ports.land_half_width_m = 0.5 * v,
            "land width 2·p_w; the hole centres lie p_w from the land edge"),
        field!("valve.hole_radius_m" => valve.ports.hole_radius_m, "m", V(0.002), closed(1e-5, 0.05), "hole radius R_h"),
        param("valve.hole_count", "-", Kind::Int(Int {
            default: V(4), lo: 1, hi: (|_| 1000, "1000"),
            get: |s| i64::from(s.valve.ports.hole_count), set: |s, v| s.valve.ports.hole_count = v as u32,
        }), "number of holes n_h"),
        param("valve.port_shape", "-", Kind::Choice(Choice {
            options: &["circular", "rectangular", "table"], default: "circular",
            get: |s| match s.valve.ports.shape { PortShape::Circular => "circular", PortShape::Rectangular { .. } => "rectangular", PortShape::Table { .. } => "table" },
            set: |s, v| s.valve.ports.shape = match v {
                "rectangular" => PortShape::Rectangular { slot_width_m: 0.0 },
                "table" => PortShape::Table { position_m: vec![], area_m2: vec![] },
                _ => PortShape::Circular,
            },
        }), "port area law (eq 22): round holes, rectangular slots of axial length 2R_h, or a table"),
        num("valve.slot_width_m", "m", Computed(|s| 2.0 * s.valve.ports.hole_radius_m, "2·R_h"), closed(1e-5, 0.1),
            |s| match s.valve.ports.shape { PortShape::Rectangular { slot_width_m } => Some(slot_width_m), _ => None },
            |s, v| if let PortShape::Rectangular { slot_width_m } = &mut s.valve.ports.shape { *slot_width_m = v },
            "width w of the rectangular slots").when(|s| matches!(s.valve.ports.shape, PortShape::Rectangular { .. }), "valve.port_shape = \"rectangular\""),
        param("valve.area_table", "m, m²", Kind::Custom(custom::AREA_TABLE),
            "table ports: { position_m = […], area_m2 = […] }").when(|s| matches!(s.valve.ports.shape, PortShape::Table { .. }), "valve.port_shape = \"table\""),
        field!(valve.feedback_area_m2, "m²", V(1.39e-5), closed(0.0, 0.01),
            "pressure-feedback area A_fb (P − p_atm ≈ K_fc·i/A_fb); 0 = the paper's balanced spool, a flow valve"),
        field!(valve.max_stroke_m, "m", Computed(|s| s.valve.ports.full_position().max(1e-6), "p_w + R_h (ports fully open)"), POSITIVE, "end stops at ±x_max"),
        field!(valve.discharge_coefficient, "-", V(0.8), open_closed(0.0, 1.0),
            "discharge coefficient C_f of the ports"),
        field!(valve.supply_pressure_gauge_pa, "Pa", V(8e5), open_closed(0.0, 5e6),
            "reservoir pressure P_s, gauge").hint("the supply must be above atmospheric: a gauge pressure > 0"),
        field!("valve.dither_amplitude_a" => valve.dither.amplitude_a, "A", V(0.05), closed(0.0, 50.0),
            "amplitude i_d of the coil driver's dither, a current oscillation that breaks the spool's stiction (default 2.5 % of the coil's 2 A rating: seven times the friction at the spool, docs/physics.md §4); 0 = none, the paper's driver"),
        field!("valve.dither_frequency_hz" => valve.dither.frequency_hz, "Hz", V(200.0), open_closed(0.0, 1e5),
            "the dither's frequency f_d"),
        param("valve.dither_model", "-", Kind::Choice(Choice {
            options: &["averaged", "resolved"], default: "averaged",
            get: |s| match s.valve.dither.model { DitherModel::Averaged => "averaged", DitherModel::Resolved => "resolved" },
            set: |s, v| s.valve.dither.model = if v == "resolved" { DitherModel::Resolved } else { DitherModel::Averaged },
        }), "averaged: its mean effect on the spool's friction (the default); resolved: the current's oscillation itself, in time (valve and brake levels; a check of the averaging)"),
        field!("valve.chamber_volume_m3" => chamber_volume_m3, "m³", Computed(|s| s.sump.air_volume(s.sump.full_level()), "the sump's air space with the circuit empty"), POSITIVE, "fixed chamber volume at the valve level"),

        // ── route (physics §8) ──────────────────────────────────────────────────────────────
        field!(route.start_elevation_m, "m", V(0.0), closed(-1e4, 1e4),
            "elevation at distance 0 (constant grade, segments, sine, CSV grade profiles)").when(|s| s.route.form != RouteForm::Profile, "the route is not an elevation profile"),
        param("route.smoothing_window_m", "m", Kind::Aside(Aside { owner: "route.file", default: "100 for GPX, 0 for CSV", range: closed(0.0, 1e5) }),
            "file routes: window of the local linear fit that smooths the elevation"),
        param("route.segments", "m, %", Kind::Custom(custom::SEGMENTS), "array of { length_m, grade_percent }, driven in order"),
        param("route.sine", "%, m, rad", Kind::Custom(custom::SINE),
            "{ mean_percent, amplitude_percent, wavelength_m, phase_rad = 0 }: grade = mean + amplitude·sin(2πx/λ + φ)"),
        param("route.profile", "m", Kind::Custom(custom::PROFILE),
            "elevation points { distance_m = […], elevation_m = […] } joined by straight lines"),
        param("route.file", "-", Kind::Custom(custom::FILE), "a .csv (distance_m|distance_km, elevation_m|grade_percent) or .gpx file, relative to the scenario"),
        num("route.grade_percent", "%", V(-1.2), GRADE,
            |s| match &s.route.profile { crate::route::RouteProfile::Segments { segments } if s.route.form == RouteForm::Constant => Some(segments[0].grade_percent), _ => None },
            |s, v| { let z0 = s.route.start_elevation_m; s.route = crate::route::Route::constant(v, None); s.route.shift_elevation(z0) },
            "constant grade, negative downhill").when(|s| s.route.form == RouteForm::Constant, "no other route form is given"),
        num("route.length_m", "m", Absent("unbounded (constant, sine); the profile's own length"),
            Range { lo: Bound::Excl(0.0), hi: Bound::InclOf(|s| s.route.own_length().min(1e7), "the route's own length, 1e7"), inf: false },
            |s| s.route.length_m,
            |s, v| match (&s.route.profile, s.route.form) {
                (crate::route::RouteProfile::Segments { segments }, RouteForm::Constant) => {
                    let (g, z0) = (segments[0].grade_percent, s.route.start_elevation_m);
                    s.route = crate::route::Route::constant(g, Some(v));
                    s.route.shift_elevation(z0);
                }
                _ => s.route.length_m = Some(v),
            },
            "where the route ends (horizontal distance); at most its own length"),
        param("route.source", "-", Kind::Text(Text {
            default: (|s, _| s.route.source.clone(), "the form or the file's name"),
            check: |v| if v.trim().is_empty() { Err("expected a non-empty label".into()) } else { Ok(()) },
            get: |s| s.route.source.clone(), set: |s, v| s.route.source = v,
        }), "the route's label in summaries"),

        // ── heat (physics §7; full level) ───────────────────────────────────────────────────
        field!(thermal.coolant_heat_capacity_j_k, "J/K", V(280e3), closed(1e3, 1e7),
            "heat capacity of the coolant circuit C_cool (engine block, coolant, heat exchanger)").at_level(full, FULL),
        param("thermal.thermostat", "-", Kind::Flag(Flag { default: true, get: |s| s.thermal.thermostat, set: |s, v| s.thermal.thermostat = v }),
            "whether a thermostat throttles the radiator (false: always fully open)").at_level(full, FULL),
        field!(thermal.thermostat_open_c, "°C", V(83.0), closed(0.0, 150.0),
            "the thermostat starts to open, T_open").at_level(full, FULL),
        field!(thermal.thermostat_full_c, "°C", V(93.0),
            Range { lo: Bound::ExclOf(|s| s.thermal.thermostat_open_c, "thermal.thermostat_open_c"), hi: Bound::Incl(160.0), inf: false }, "the thermostat is fully open, T_full").at_level(full, FULL),
        field!(thermal.engine_heat_w, "W", V(0.0), closed(0.0, 1e6),
            "heat of the dragging or idling engine into the coolant, P_eng").at_level(full, FULL),
        field!(thermal.radiator_conductance_w_k, "W/K", V(4200.0), closed(0.0, 1e5),
            "radiator conductance UA, fully open (294 kW at 95 °C in 25 °C air)").at_level(full, FULL),
        field!(thermal.ambient_temperature_c, "°C", V(25.0), closed(-50.0, 60.0),
            "ambient air temperature T_amb").at_level(full, FULL),
        field!(thermal.derate_start_c, "°C", V(95.0), closed(0.0, 150.0),
            "coolant temperature at which the control unit starts to derate the retarder, T_derate").at_level(full, FULL),
        field!(thermal.derate_band_k, "K", V(10.0), open_closed(0.0, 100.0),
            "band over which the ceiling falls linearly to min_derate_factor (the paper: about 10 °C)").at_level(full, FULL),
        field!(thermal.min_derate_factor, "-", V(0.0), closed(0.0, 1.0),
            "the ceiling's smallest fraction, f_min").at_level(full, FULL),
        field!(thermal.coolant_boiling_c, "°C", V(120.0), closed(50.0, 200.0),
            "boiling point of the coolant under the radiator cap's pressure (a water–glycol mix under a 1 bar cap: about 120 °C): a run above it is flagged").at_level(full, FULL),
        field!(service_brakes.heat_capacity_j_k, "J/K", V(600e3), closed(1e3, 1e7),
            "heat capacity of all drums or discs, C_b (600 kJ/K: the GSRS law's C = 1/(K1·K2) at 60 km/h, docs/wss.md)").at_level(full, FULL),
        field!(service_brakes.cooling_w_k, "W/K", V(215.0), closed(0.0, 1e5),
            "their cooling at standstill, h_0 (215 W/K: GSRS's 1/K2 at V = 0)").at_level(full, FULL),
        field!(service_brakes.cooling_speed_w_s_k_m, "W s/(K m)", V(23.4), closed(0.0, 1e4),
            "their cooling per speed, h_1 in (h_0 + h_1·v)·(T_b − T_amb) (23.4: GSRS's 1/K2 grows by 0.0078 hp/°F per mph)").at_level(full, FULL),
        field!(service_brakes.fade_temperature_c, "°C", V(260.0), closed(50.0, 1000.0),
            "above it the brakes fade (260 °C = 500 °F, the GSRS limit): a warning").at_level(full, FULL),
        param("service_brakes.model", "-", Kind::Choice(Choice {
            options: &["lumped", "gsrs"], default: "lumped",
            get: |s| match s.service_brakes.model { BrakeModel::Lumped => "lumped", BrakeModel::Gsrs => "gsrs" },
            set: |s, v| s.service_brakes.model = if v == "gsrs" { BrakeModel::Gsrs } else { BrakeModel::Lumped },
        }), "the service brakes' temperature law: one lump (heat_capacity_j_k, cooling_*) or the FHWA GSRS law fitted to measured truck descents, dT/dt = K1(v)/3600·(T∞ + K2(v)·P_b − T) (docs/wss.md)").at_level(full, FULL),
        field!(service_brakes.gsrs.k1_factor, "-", V(1.5), open_closed(0.0, 100.0),
            "GSRS: a in K1 = a·(b + c·V) [1/h], V in mph (the updated Wyoming GSRS program: 1.5)").at_level(gsrs, GSRS),
        field!(service_brakes.gsrs.k1_intercept_per_h, "1/h", V(1.1852), closed(0.0, 100.0),
            "GSRS: b in K1 = a·(b + c·V) (1.1852)").at_level(gsrs, GSRS),
        field!(service_brakes.gsrs.k1_slope_per_h_mph, "1/(h mph)", V(0.0331), closed(0.0, 10.0),
            "GSRS: c in K1 = a·(b + c·V) (0.0331)").at_level(gsrs, GSRS),
        field!(service_brakes.gsrs.k2_intercept_hp_f, "hp/°F", V(0.1602), open_closed(0.0, 100.0),
            "GSRS: d in K2 = 1/(d + e·V) [°F/hp] (0.1602)").at_level(gsrs, GSRS),
        field!(service_brakes.gsrs.k2_slope_hp_f_mph, "hp/(°F mph)", V(0.0078), closed(0.0, 10.0),
            "GSRS: e in K2 = 1/(d + e·V) (0.0078)").at_level(gsrs, GSRS),
        field!(service_brakes.gsrs.ambient_temperature_c, "°C", V(GsrsLaw::PUBLISHED.ambient_temperature_c), closed(-60.0, 60.0),
            "GSRS: T∞, the temperature the brakes tend to without braking (90 °F = 32.2 °C)").at_level(gsrs, GSRS),

        // ── engine brake (docs/brakes.md) ───────────────────────────────────────────────────
        param("engine_brake.kind", "-", Kind::Choice(Choice {
            options: &["none", "exhaust_flap", "compression_release"], default: "none",
            get: |s| match s.engine_brake.kind { EngineBrakeKind::None => "none", EngineBrakeKind::ExhaustFlap => "exhaust_flap", EngineBrakeKind::CompressionRelease => "compression_release" },
            set: |s, v| s.engine_brake.kind = match v { "exhaust_flap" => EngineBrakeKind::ExhaustFlap, "compression_release" => EngineBrakeKind::CompressionRelease, _ => EngineBrakeKind::None },
        }), "the engine brake fitted: none, an exhaust flap, or a compression-release brake with its flap; it brakes the crankshaft, through the engaged gear").at_level(full, FULL),
        param("engine_brake.speed_rpm", "rpm", Kind::List(List {
            default: || vec![800.0, 1200.0, 1600.0, 2000.0, 2300.0], len: None, item: closed(100.0, 1e4), order: Order::StrictlyIncreasing,
            get: |s| s.engine_brake.speed_rpm.clone(), set: |s, v| s.engine_brake.speed_rpm = v,
        }), "engine speeds of its torque table (default: a 13-litre compression-release brake, 360 kW at 2300 rpm)").at_level(eb, EB),
        param("engine_brake.torque_nm", "N m", Kind::List(List {
            default: || vec![700.0, 1050.0, 1300.0, 1450.0, 1495.0], len: None, item: closed(0.0, 2e4), order: Order::Any,
            get: |s| s.engine_brake.torque_nm.clone(), set: |s, v| s.engine_brake.torque_nm = v,
        }), "braking torque at the crank at full stage at each speed (linear between, constant beyond the ends)").at_level(eb, EB),
        param("engine_brake.stages", "-", Kind::List(List {
            default: || vec![0.5, 1.0], len: None, item: open_closed(0.0, 1.0), order: Order::StrictlyIncreasing,
            get: |s| s.engine_brake.stages.clone(), set: |s, v| s.engine_brake.stages = v,
        }), "each stage's fraction of the full-stage torque, the last 1 (default: the flap alone, then flap and compression release)").at_level(eb, EB),
        field!(engine_brake.time_constant_s, "s", Computed(|s| if s.engine_brake.kind == EngineBrakeKind::ExhaustFlap { 0.4 } else { 0.15 }, "0.4 for an exhaust flap (its back pressure builds up), 0.15 for a compression-release brake"), closed(0.0, 60.0),
            "time constant of its response to a stage change, τ").at_level(eb, EB),
        field!(engine_brake.coolant_heat_share, "-", V(0.15), closed(0.0, 1.0),
            "share φ of its braking power that heats the coolant; the rest leaves with the exhaust").at_level(eb, EB),

        // ── initial state ───────────────────────────────────────────────────────────────────
        field!(initial.speed_m_s, "m/s", V(50.0 * KMH), closed(0.0, 85.0), "initial speed v(0)"),
        num("initial.speed_km_h", "km/h", Absent("initial.speed_m_s"), closed(0.0, 300.0), |s| Some(s.initial.speed_m_s / KMH), |s, v| s.initial.speed_m_s = v * KMH,
            "initial speed in km/h").alias("initial.speed_m_s"),
        field!(initial.distance_m, "m", V(0.0), closed(0.0, 1e7),
            "initial horizontal distance along the route, before its end"),
        field!(initial.chamber_pressure_gauge_pa, "Pa", V(0.0), closed(-0.99e5, 5e6),
            "valve and brake levels: chamber gauge pressure at t = 0"),
        field!(initial.filling, "-", V(0.0), closed(0.0, 1.0),
            "brake and full levels: filling of the working circuit at t = 0 (the sump holds the rest)"),
        field!(initial.coolant_temperature_c, "°C", V(85.0), closed(-40.0, 150.0),
            "coolant temperature at t = 0 (a warm engine)").at_level(full, FULL),
        field!(initial.service_brake_temperature_c, "°C", Computed(|s| s.thermal.ambient_temperature_c, "thermal.ambient_temperature_c"), closed(-60.0, 800.0), "service-brake temperature at t = 0").at_level(full, FULL),

        // ── control unit (physics §6) ───────────────────────────────────────────────────────
        field!(control.max_current_a, "A", Computed(|s| s.valve.max_current_a.min(1.0), "1 (at most valve.max_current_a)"), Range { lo: Bound::Excl(0.0), ..CURRENT },
            "coil current at full demand, i_c = u·i_max (valve and brake levels)"),
        // Declared after the valve, the sump and the control unit's current: its default is derived
        // from all of them and the rating (docs/physics.md §5a).
        num(crate::params::rating::KEY, "-", Computed(crate::params::rating::derived_dynamic_pressure_coefficient, "the paper's 15, scaled so that full current fills the circuit where the full brake reaches its rating (docs/physics.md §5a)"),
            POSITIVE, |s| Some(s.circuit.dynamic_pressure_coefficient), |s, v| s.circuit.dynamic_pressure_coefficient = v,
            "c_din in p_din = c_din·ρ·(ω·D/2)²·p"),
        param("control.mode", "-", Kind::Choice(Choice {
            options: &["filling", "stage", "constant_speed", "current"], default: "filling",
            get: |s| match s.control.mode { ControlMode::Filling { .. } => "filling", ControlMode::Stage { .. } => "stage", ControlMode::ConstantSpeed { .. } => "constant_speed", ControlMode::Current { .. } => "current" },
            set: |s, v| s.control.mode = match v {
                "stage" => ControlMode::Stage { stage: 0, demands: vec![] },
                "constant_speed" => ControlMode::ConstantSpeed { set_speed_m_s: 0.0, pid: PidParams::with_gains(0.0, 0.0, 0.0, 0.1) },
                "current" => ControlMode::Current { current: Signal::Constant(0.0) },
                _ => ControlMode::Filling { demand: Signal::Constant(0.0) },
            },
        }), "where the brake demand comes from: a filling signal, the stage switch, the constant-speed PID, or a coil current (valve and brake levels)"),
        param("control.filling", "-", Kind::Signal(SignalParam {
            default: V(0.5), range: closed(0.0, 1.0),
            get: |s| match &s.control.mode { ControlMode::Filling { demand } => Some(demand), _ => None },
            set: |s, v| if let ControlMode::Filling { demand } = &mut s.control.mode { *demand = v },
        }), "the brake demand u (= the filling at the vehicle level)").when(|s| matches!(s.control.mode, ControlMode::Filling { .. }), "control.mode = \"filling\""),
        param("control.stage_demands", "-", Kind::List(List {
            default: crate::control::default_stage_demands, len: None, item: closed(0.0, 1.0), order: Order::Any,
            get: |s| match &s.control.mode { ControlMode::Stage { demands, .. } => demands.clone(), _ => vec![] },
            set: |s, v| if let ControlMode::Stage { demands, .. } = &mut s.control.mode { *demands = v },
        }), "the demand of each stage of the lever, 1 to N (N: how many are given; DAF's three: [0.4, 0.8, 1.0])").when(|s| matches!(s.control.mode, ControlMode::Stage { .. }), "control.mode = \"stage\""),
        param("control.stage_reference", "-", Kind::Choice(Choice {
            options: &["current", "torque"], default: "current",
            get: |s| match s.control.stage_reference { StageReference::Current => "current", StageReference::Torque => "torque" },
            set: |s, v| s.control.stage_reference = if v == "torque" { StageReference::Torque } else { StageReference::Current },
        }), "what a stage's demand is a share of: the coil current (the paper's stage switch) or the retarder's torque at its ceiling (retarder control units' torque steps, DAF's 40/80/100 %)").at_level(|s| matches!(s.control.mode, ControlMode::Stage { .. }), "control.mode = \"stage\""),
        param("control.stage", "-", Kind::Int(Int {
            default: Required("control.mode = \"stage\" needs control.stage (0 = off, 1 to the number of control.stage_demands) or control.stage_schedule"), lo: 0, hi: (|s| match &s.control.mode { ControlMode::Stage { demands, .. } => demands.len() as i64, _ => 5 }, "the number of control.stage_demands"),
            get: |s| match s.control.mode { ControlMode::Stage { stage, .. } => stage as i64, _ => 0 },
            set: |s, v| if let ControlMode::Stage { stage, .. } = &mut s.control.mode { *stage = v as usize },
        }), "the selected stage: 0 = off, 1 to the number of control.stage_demands").when(|s| matches!(s.control.mode, ControlMode::Stage { .. }), "control.mode = \"stage\""),
        num("control.set_speed_m_s", "m/s", Computed(|s| s.initial.speed_m_s, "the initial speed"), SPEED_M_S, set_speed, set_set_speed,
            "the speed to hold (\"memorised when engaged\")").when(cs, "control.mode = \"constant_speed\""),
        num("control.set_speed_km_h", "km/h", Absent("control.set_speed_m_s"), SPEED_KM_H, |s| set_speed(s).map(|v| v / KMH), |s, v| set_set_speed(s, v * KMH),
            "the speed to hold, in km/h").alias("control.set_speed_m_s").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.sample_time_s", "s", Computed(|s| s.simulation.duration_s.min(0.1), "0.1 (at most the duration)"), SAMPLE_TIME,
            |s| pid(s).map(|p| p.sample_time_s), |s, v| if let Some(p) = pid_mut(s) { p.sample_time_s = v },
            "controller sample time T_s (zero-order hold between samples)").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.closed_loop_time_constant_s", "s", Computed(|s| if full(s) { crate::control::unit::CHAIN_DELAY_S } else { crate::control::pid::DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S }, "3 (the full level: 0.5, the chain's delay: SIMC's tight control τ_c = θ)"), open_closed(0.0, 1e3),
            |s| pid(s).map(|p| p.closed_loop_time_constant_s), |s, v| if let Some(p) = pid_mut(s) { p.closed_loop_time_constant_s = v },
            "τ_c of the SIMC rule that gives the default gains (docs/control.md)").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.kp", "1/(m/s)", Computed(|s| simc(s).kp, "SIMC at the set speed (the full level: with the chain's static gain and 0.5 s delay)"), NON_NEGATIVE,
            |s| pid(s).map(|p| p.kp), |s, v| if let Some(p) = pid_mut(s) { p.kp = v },
            "proportional gain K_p").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.ki", "1/m", Computed(|s| simc(s).ki, "SIMC: K_p/(4·τ_c)"), NON_NEGATIVE,
            |s| pid(s).map(|p| p.ki), |s, v| if let Some(p) = pid_mut(s) { p.ki = v },
            "integral gain K_i").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.kd", "s/m", V(0.0), closed(0.0, 1e4),
            |s| pid(s).map(|p| p.kd), |s, v| if let Some(p) = pid_mut(s) { p.kd = v },
            "derivative gain K_d").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.dead_band_m_s", "m/s", V(0.0), closed(0.0, 10.0),
            |s| pid(s).map(|p| p.dead_band_m_s), |s, v| if let Some(p) = pid_mut(s) { p.dead_band_m_s = v },
            "dead band δ on the speed error: the PID acts on the error past ±δ, so within it the command holds (docs/control.md)").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.dead_band_km_h", "km/h", Absent("control.pid.dead_band_m_s"), closed(0.0, 36.0),
            |s| pid(s).map(|p| p.dead_band_m_s / KMH), |s, v| if let Some(p) = pid_mut(s) { p.dead_band_m_s = v * KMH },
            "the dead band in km/h").alias("control.pid.dead_band_m_s").when(cs, "control.mode = \"constant_speed\""),
        param("control.pid.anti_windup", "-", Kind::Choice(Choice {
            options: &["conditional", "back_calculation", "none"], default: "conditional",
            get: |s| match pid(s).map(|p| p.anti_windup) { Some(AntiWindup::BackCalculation { .. }) => "back_calculation", Some(AntiWindup::None) => "none", _ => "conditional" },
            set: |s, v| if let Some(p) = pid_mut(s) { p.anti_windup = match v { "back_calculation" => AntiWindup::BackCalculation { tracking_time_s: 0.0 }, "none" => AntiWindup::None, _ => AntiWindup::Conditional } },
        }), "how the integral is kept from winding up against the ceiling f(T)·i_full: conditional integration (clamping), back-calculation with a tracking time, or none (docs/control.md)").when(cs, "control.mode = \"constant_speed\""),
        num("control.pid.tracking_time_s", "s", Computed(|s| pid(s).map_or(1.0, |p| if p.ki > 0.0 { p.kp / p.ki } else { p.sample_time_s }), "T_i = K_p/K_i (T_s without integral action)"), open_closed(0.0, 1e4),
            |s| match pid(s).map(|p| p.anti_windup) { Some(AntiWindup::BackCalculation { tracking_time_s }) => Some(tracking_time_s), _ => None },
            |s, v| if let Some(PidParams { anti_windup: AntiWindup::BackCalculation { tracking_time_s }, .. }) = pid_mut(s) { *tracking_time_s = v },
            "the back-calculation's tracking time T_t: the integral follows the output's limit with this time constant").when(|s| matches!(pid(s).map(|p| p.anti_windup), Some(AntiWindup::BackCalculation { .. })), "control.pid.anti_windup = \"back_calculation\""),
        param("control.current_a", "A", Kind::Signal(SignalParam {
            default: Required("control.mode = \"current\" needs control.current_a (a number or a signal)"), range: CURRENT,
            get: |s| match &s.control.mode { ControlMode::Current { current } => Some(current), _ => None },
            set: |s, v| if let ControlMode::Current { current } = &mut s.control.mode { *current = v },
        }), "the coil current").when(|s| matches!(s.control.mode, ControlMode::Current { .. }), "control.mode = \"current\""),
        param("control.stage_schedule", "s or m", Kind::Custom(custom::STAGE_SCHEDULE),
            "the stage over time { time_s = […], stage = […] } or distance { distance_m = […], stage = […] }, taken at the control unit's samples")
            .when(|s| matches!(s.control.mode, ControlMode::Stage { .. }), "control.mode = \"stage\""),
        field!(control.sample_time_s, "s", Computed(|s| s.simulation.duration_s.min(0.1), "0.1 (at most the duration)"), SAMPLE_TIME,
            "the control unit's sample time at the full level, and at the vehicle level under a stage schedule (constant-speed mode samples at control.pid.sample_time_s)")
            .at_level(|s| !cs(s) && (full(s) || s.level == ModelLevel::Vehicle && s.control.stage_schedule.is_some()), "model.level = \"full\" outside constant-speed mode, or a stage schedule"),
        param("control.overlap_compensation", "-", Kind::Flag(Flag { default: true, get: |s| s.control.overlap_compensation, set: |s, v| s.control.overlap_compensation = v }),
            "whether the valve driver jumps across the valve's overlap when the PID's command turns (0.9·2Δp_d·A_fb/K_fc down when it falls, back when it rises), so the sump pressure follows the command both ways (docs/control.md)")
            .at_level(|s| full(s) && cs(s), "model.level = \"full\" and control.mode = \"constant_speed\""),
        field!(control.grade_preview_s, "s", V(0.0), NON_NEGATIVE,
            "the route map's preview time t_p: the unit adds to the PID's demand the brakes' torque that holds the set speed on the grade where the vehicle will be after t_p (a feedforward; 0: off; docs/control.md)")
            .at_level(|s| full(s) && cs(s), "model.level = \"full\" and control.mode = \"constant_speed\""),
        num("control.grade_preview_apply_s", "s", Absent("control.grade_preview_s"), NON_NEGATIVE,
            |s| Some(s.control.apply_preview_s()), |s, v| s.control.grade_preview_apply_s = Some(v),
            "the apply's preview time t_a: the feedforward's torque rises t_a ahead and falls control.grade_preview_s ahead (a chain that applies faster than it releases; docs/control.md)")
            .at_level(|s| full(s) && cs(s), "model.level = \"full\" and control.mode = \"constant_speed\""),
        num("control.preview_mass_kg", "kg", Computed(|s| s.vehicle.mass_kg, "vehicle.mass_kg"), POSITIVE,
            |s| Some(s.control.preview_mass_kg.unwrap_or(s.vehicle.mass_kg)), |s, v| s.control.preview_mass_kg = Some(v),
            "the vehicle's mass the preview assumes, the control unit's estimate (its error is left to the PID's integral)")
            .at_level(|s| full(s) && cs(s) && previewed(s), "model.level = \"full\", control.mode = \"constant_speed\" and a preview (control.grade_preview_s or control.preview_band_km_h > 0)"),
        num("control.preview_band_km_h", "km/h", V(0.0), NON_NEGATIVE,
            |s| Some(s.control.preview_band_m_s / KMH), |s, v| s.control.preview_band_m_s = v * KMH,
            "the speed band ±δ the preview may use: the feedforward holds the set speed on the slope of the taut string through the band's energy tube about the map's profile, the braking that changes least and keeps the speed within ±δ (0: the grade control.grade_preview_s ahead; docs/control.md)")
            .at_level(|s| full(s) && cs(s), "model.level = \"full\" and control.mode = \"constant_speed\""),
        field!(control.preview_entry_s, "s", V(crate::control::DEFAULT_PREVIEW_ENTRY_S), NON_NEGATIVE,
            "the time over which the band's preview plans the return into the band from outside it (after a stretch too gentle to hold the set speed, or a start off it): the tube's edge on that side is widened to take in the vehicle's energy height and narrows back over v_set·t_e, so the brake applies before the speed reaches the band (0: the start is taken at the band's edge; docs/control.md)")
            .at_level(|s| full(s) && cs(s) && s.control.preview_band_m_s > 0.0, "model.level = \"full\", control.mode = \"constant_speed\" and control.preview_band_km_h > 0"),
        param("control.blending", "-", Kind::Choice(Choice {
            options: &["engine_brake_first", "retarder_first", "proportional"], default: "engine_brake_first",
            get: |s| match s.control.blending { Blending::EngineBrakeFirst => "engine_brake_first", Blending::RetarderFirst => "retarder_first", Blending::Proportional => "proportional" },
            set: |s, v| s.control.blending = match v { "retarder_first" => Blending::RetarderFirst, "proportional" => Blending::Proportional, _ => Blending::EngineBrakeFirst },
        }), "how the demand is shared between the engine brake and the retarder (docs/brakes.md)").only_with(eb, EB),
        param("control.speed_limits", "m, km/h", Kind::Custom(custom::SPEED_LIMITS),
            "speed limits of route pieces { distance_m = […], speed_km_h = […] }: the set speed is at most the limit in force").when(cs, "control.mode = \"constant_speed\""),

        // ── driver: the service brakes (physics §6) ─────────────────────────────────────────
        param("driver.service_brakes", "-", Kind::Flag(Flag { default: true, get: |s| s.driver.service_brakes, set: |s, v| s.driver.service_brakes = v }),
            "whether the driver uses the service brakes (false: the retarder alone)"),
        num("driver.target_speed_m_s", "m/s", Absent("the set speed in constant-speed mode, else none (no service braking)"), SPEED_M_S,
            |s| s.driver.target_speed_m_s, |s, v| s.driver.target_speed_m_s = Some(v), "speed the driver keeps"),
        num("driver.target_speed_km_h", "km/h", Absent("driver.target_speed_m_s"), SPEED_KM_H,
            |s| s.driver.target_speed_m_s.map(|v| v / KMH), |s, v| s.driver.target_speed_m_s = Some(v * KMH), "speed the driver keeps, in km/h").alias("driver.target_speed_m_s"),
        field!("driver.service_brake_margin_m_s" => driver.margin_m_s, "m/s", V(2.0 * KMH), closed(0.0, 30.0),
            "excess over the target before the driver brakes (2 km/h)"),
        field!(driver.kp_n_s_m, "N s/m", Computed(|s| 0.5 * s.vehicle.equivalent_mass(), "0.5·M"), closed(0.0, 1e7),
            "proportional gain: 0.5 m/s² per m/s of excess (M = m + J_w/r²)"),
        field!(driver.ki_n_m, "N/m", Computed(|s| 0.05 * s.vehicle.equivalent_mass(), "0.05·M"), closed(0.0, 1e7),
            "integral gain (integral time 10 s)"),
        field!(driver.max_force_n, "N", Computed(|s| 0.6 * s.vehicle.mass_kg * G, "0.6·m·g"), POSITIVE,
            "largest service-brake force"),
        field!(driver.sample_time_s, "s", Computed(|s| s.simulation.duration_s.min(0.1), "0.1 (at most the duration)"), SAMPLE_TIME, "the driver's sample time"),

        // ── the retarder's oil as a heat lump (docs/brakes.md); after the control unit and the
        //    driver: the exchanger's default needs the run's top speed ──────────────────────────
        param("retarder_oil.model", "-", Kind::Choice(Choice {
            options: &["none", "lump"], default: "none",
            get: |s| if s.retarder_oil.lumped { "lump" } else { "none" },
            set: |s, v| s.retarder_oil.lumped = v == "lump",
        }), "none: the retarder's heat enters the coolant at once (the paper); lump: it heats the retarder's oil, which an oil-to-coolant heat exchanger cools, and the control unit protects the oil").at_level(full, FULL),
        field!("control.oil_derate_start_c" => control.oil_protection.start_c, "°C", V(149.0), closed(20.0, 300.0),
            "oil temperature at which the control unit starts to lower the retarder's ceiling (149 °C: Allison's retarder-out oil)").at_level(lump, LUMP).refused_where(water, NO_OIL),
        field!("control.oil_derate_band_k" => control.oil_protection.band_k, "K", V(20.0), open_closed(0.0, 200.0),
            "band over which the ceiling falls to control.oil_min_derate_factor").at_level(lump, LUMP).refused_where(water, NO_OIL),
        field!("control.oil_min_derate_factor" => control.oil_protection.min_factor, "-", V(0.27), closed(0.0, 1.0),
            "the oil protection's smallest factor (0.27: Allison's, about 27 % of the maximum)").at_level(lump, LUMP).refused_where(water, NO_OIL),
        field!(retarder_oil.heat_capacity_j_k, "J/K", Computed(|s| s.retarder.oil_density_kg_m3 * s.sump.oil_volume_m3 * 2000.0 + 25e3, "ρ_oil·V_oil·2.0 kJ/(kg K) for the oil (sump.oil_volume_m3) + 25 kJ/K for the brake's housing"), POSITIVE,
            "heat capacity of the retarder's oil with its housing, C_oil").at_level(lump, LUMP).refused_where(water, NO_OIL),
        field!(retarder_oil.exchanger_conductance_w_k, "W/K", Computed(|s| rated_power_w(s) / (s.control.oil_protection.start_c - s.thermal.derate_start_c).max(1.0), "P_r/(oil protection start − coolant derating start): the rated power passes with both at their thresholds; P_r = retarder.max_power_w, or without one the rated torque at the run's top rotor speed"), POSITIVE,
            "conductance of the oil-to-coolant heat exchanger, UA_hx").at_level(lump, LUMP).refused_where(water, NO_OIL),
        field!("initial.retarder_oil_temperature_c" => retarder_oil.initial_temperature_c, "°C", Computed(|s| s.initial.coolant_temperature_c, "initial.coolant_temperature_c"), closed(-40.0, 300.0),
            "the retarder's oil temperature at t = 0").at_level(lump, LUMP).refused_where(water, NO_OIL),

        // ── brake level ─────────────────────────────────────────────────────────────────────
        param("brake.rotor_speed_rad_s", "rad/s", Kind::Signal(SignalParam {
            default: Computed(|s| s.retarder.speed_for_torque(1.0, s.retarder.max_torque_nm).min(2000.0), "the nominal speed (T_max at p = 1; 67.8 for the 0.32 m brake)"),
            range: closed(0.0, 2000.0), get: |s| Some(&s.rotor_speed), set: |s, v| s.rotor_speed = v,
        }), "rotor speed at the brake level"),
    ]
}

/// Keys that may not be given together: (alternatives, message). An alternative `a|b` stands
/// for either key.
pub fn exclusive_groups() -> &'static [(&'static [&'static str], &'static str)] {
    &[
        (&["initial.speed_m_s", "initial.speed_km_h"], "give either initial.speed_m_s or initial.speed_km_h"),
        (
            &["control.set_speed_m_s", "control.set_speed_km_h"],
            "give either control.set_speed_m_s or control.set_speed_km_h",
        ),
        (
            &["driver.target_speed_m_s", "driver.target_speed_km_h"],
            "give either driver.target_speed_m_s or driver.target_speed_km_h",
        ),
        (
            &["retarder.lambda0|retarder.lambda1", "retarder.lambda_table"],
            "give either lambda0/lambda1 or lambda_table, not both",
        ),
        (&["control.stage", "control.stage_schedule"], "give either control.stage or control.stage_schedule"),
        (
            &["route.grade_percent", "route.segments", "route.sine", "route.profile", "route.file"],
            "give one route form",
        ),
    ]
}

/// A rule between parameters: the key it blames, its statement, its test (`Some(message)`
/// when broken).
pub struct Rule {
    /// Key the message names.
    pub key: &'static str,
    /// The rule as the docs state it.
    pub doc: &'static str,
    /// `Some(what is wrong)` when broken.
    pub test: fn(&Scenario) -> Option<String>,
}

/// Rules between parameters, checked on every scenario.
pub fn rules() -> &'static [Rule] {
    &[
        Rule { key: "control.mode", doc: "the valve and brake levels need control.mode = \"current\"; the vehicle level refuses it (the full level takes every mode)", test: |s| {
            let current = matches!(s.control.mode, ControlMode::Current { .. });
            match s.level {
                ModelLevel::Valve | ModelLevel::Brake if !current => Some(format!("model.level = \"{}\" needs control.mode = \"current\" (and control.current_a)", s.level.name())),
                ModelLevel::Vehicle if current => Some("\"current\" drives the valve: set model.level = \"valve\", \"brake\" or \"full\"".into()),
                _ => None,
            }
        }},
        Rule { key: "vehicle.gearbox.downshift_rpm", doc: "below upshift_rpm·G(n+1)/G(n) for every step (after an upshift the engine must stay above the downshift speed)", test: |s| {
            match s.vehicle.gearbox.shift {
                ShiftMode::Automatic { upshift_rpm, downshift_rpm } => {
                    let worst = s.vehicle.gearbox.ratios.windows(2).map(|w| upshift_rpm * w[1] / w[0]).fold(f64::INFINITY, f64::min);
                    (downshift_rpm >= worst).then(|| format!("expected below {worst:.0} rpm (the engine speed just after the largest upshift step, upshift_rpm·G(n+1)/G(n)); otherwise the gearbox hunts"))
                }
                ShiftMode::Fixed { .. } => None,
            }
        }},
        Rule { key: "valve.dither_model", doc: "a resolved dither only at the valve and brake levels", test: |s| {
            (s.valve.dither.on() && s.valve.dither.model == DitherModel::Resolved && matches!(s.level, ModelLevel::Full | ModelLevel::Vehicle)).then(|| "expected \"averaged\" at this level: a resolved dither (hundreds of hertz, thousands of stick-slip events a second) is a check of the averaging at the valve and brake levels".into())
        }},
        Rule { key: "retarder_oil.model", doc: "a water retarder (retarder.fluid = \"coolant\") has no oil to lump", test: |s| {
            (s.retarder_oil.lumped && s.retarder.fluid == Fluid::Coolant).then(|| "expected \"none\": a water retarder's working fluid is the coolant itself, so its heat enters the coolant at once and there is no oil or oil-to-coolant exchanger (retarder.fluid = \"coolant\")".into())
        }},
        Rule { key: "retarder.mounting", doc: "a primary retarder brakes through the gearbox: not in a fixed neutral", test: |s| {
            (matches!(s.retarder.mounting, Mounting::Primary { .. }) && matches!(s.vehicle.gearbox.shift, ShiftMode::Fixed { gear: 0 })).then(|| "a primary retarder sits on the gearbox input and brakes through the gear; with vehicle.gearbox.gear = 0 (neutral) the driveline is open and it never brakes: engage a gear, or use \"secondary\"".into())
        }},
        Rule { key: "engine_brake.torque_nm", doc: "the engine brake's torque table has one torque per speed", test: |s| {
            (eb(s) && s.engine_brake.torque_nm.len() != s.engine_brake.speed_rpm.len()).then(|| format!(
                "expected {} values, one per engine_brake.speed_rpm, got {}", s.engine_brake.speed_rpm.len(), s.engine_brake.torque_nm.len()))
        }},
        Rule { key: "engine_brake.stages", doc: "the engine brake's last stage is its full stage (1)", test: |s| {
            (eb(s) && s.engine_brake.stages.last().is_some_and(|&l| l != 1.0)).then(|| format!(
                "expected the last stage to be 1 (the full stage the torque table gives), got {}", s.engine_brake.stages.last().copied().unwrap_or_default()))
        }},
        Rule { key: "control.set_speed_m_s", doc: "constant speed from a standstill needs a set speed (the default is the initial speed)", test: |s| {
            (set_speed(s).is_some_and(|v| v <= 0.0)).then(|| "the vehicle starts at rest, so the constant-speed function has no speed to memorise: give control.set_speed_km_h (or control.set_speed_m_s)".into())
        }},
        Rule { key: "sump.oil_volume_m3", doc: "the oil fits below sump.top_height_m", test: |s| {
            (s.sump.full_level() > s.sump.top_height_m).then(|| format!("the oil stands {:.3} m high in the sump (V_oil/(l·b)), above sump.top_height_m = {} m", s.sump.full_level(), s.sump.top_height_m))
        }},
        Rule { key: "sump.return_height_m", doc: "below sump.rotor_inlet_height_m", test: |s| {
            (s.sump.return_height_m >= s.sump.rotor_inlet_height_m).then(|| format!("expected below sump.rotor_inlet_height_m = {} m (the oil returns below the rotor), got {}", s.sump.rotor_inlet_height_m, s.sump.return_height_m))
        }},
        Rule { key: "sump.dead_volume_m3", doc: "the sump leaves an air volume above the oil", test: |s| {
            (s.sump.air_volume(s.sump.full_level()) <= 0.0).then(|| "the sump leaves no air volume above the oil".into())
        }},
        Rule { key: "simulation.output_interval_s", doc: "at most 2·10⁷ output rows", test: |s| {
            let rows = s.simulation.duration_s / s.simulation.output_interval_s;
            (rows > 2e7).then(|| format!("{} output rows would be written; expected at most 2e7", rows as u64))
        }},
        Rule { key: "initial.distance_m", doc: "before the route's end", test: |s| {
            let end = s.route.length_m.unwrap_or(f64::INFINITY);
            (s.initial.distance_m >= end).then(|| format!("expected less than the route's length {end} m, got {}", s.initial.distance_m))
        }},
    ]
}

/// Remarks that do not stop a run.
pub fn warning_rules() -> &'static [Rule] {
    &[Rule {
        key: "valve.dither_amplitude_a",
        doc: "a dither keeps the spool sliding (its force at the spool exceeds 4/π of valve.coulomb_friction_n) and its averaged model holds (that force at least three times the friction, its frequency at least 5 times the spool's natural frequency and damping rate, its position ripple under a tenth of the port's overlap)",
        test: dither_warning,
    }, Rule {
        key: crate::params::rating::KEY,
        doc: "at full current the brake reaches its torque limit min(T_max, P_max/ω) (within 3 %) at every speed of the run where a full circuit would: from 0 to 10 km/h above the highest of the initial, set and driver's target speeds (the brake level: the rotor speed signal's highest)",
        test: crate::params::rating::shortfall_warning,
    }, Rule {
        key: "initial.coolant_temperature_c",
        doc: "at most thermal.coolant_boiling_c at the full level",
        test: |s| (s.level == ModelLevel::Full && s.initial.coolant_temperature_c > s.thermal.coolant_boiling_c).then(|| format!(
            "the coolant starts at {} °C, above its boiling point under pressure thermal.coolant_boiling_c = {} °C",
            s.initial.coolant_temperature_c, s.thermal.coolant_boiling_c)),
    }, Rule {
        key: "control.grade_preview_s",
        doc: "at most four times the chain's delay (4 × 0.5 s): a longer preview changes the brake's torque seconds before the grade changes (docs/control.md, Preview)",
        test: |s| long_preview(s, s.control.grade_preview_s),
    }, Rule {
        key: "control.grade_preview_apply_s",
        doc: "at most four times the chain's delay (4 × 0.5 s), as control.grade_preview_s",
        test: |s| s.control.grade_preview_apply_s.and_then(|t| long_preview(s, t)),
    }, Rule {
        key: "simulation.output_interval_s",
        doc: "in constant-speed mode at most the control unit's sample time: the hold's figures (speed_hold) are taken on the rows (docs/control.md, \"The rows matter\")",
        test: |s| {
            let (dt, ts) = (s.simulation.output_interval_s, s.control.sample_time_of_commands());
            (cs(s) && dt > ts * (1.0 + 1e-9)).then(|| format!(
                "rows {dt} s apart are coarser than the control unit's samples ({ts} s): the hold's figures (speed_hold: the error after settling, the current's ripple) are taken on the rows and miss the peaks between them; simulation.output_interval_s = {ts} sees every sample"))
        },
    }, Rule {
        key: "retarder.circuit_volume_m3",
        doc: "a circuit larger than the oil cannot be filled",
        test: |s| {
            (s.level == ModelLevel::Brake && s.circuit.circuit_volume_m3 > s.sump.oil_volume_m3).then(|| format!(
            "the circuit ({} m³) is larger than the oil it can receive (sump.oil_volume_m3 = {} m³): full filling is unreachable, the largest is {:.3}",
            s.circuit.circuit_volume_m3, s.sump.oil_volume_m3, s.circuit.max_filling(&s.sump)))
        },
    }]
}

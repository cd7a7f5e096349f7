//! The resolved parameters of a scenario as `key = value [unit]` lines (`retarder check`).

use retarder_core::control::{ControlMode, Signal};
use retarder_core::pneumatics::PortShape;
use retarder_core::retarder::LambdaLaw;
use retarder_core::route::RouteProfile;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::vehicle::{RollingLoad, ShiftMode};
use std::collections::BTreeSet;

/// The unit a key's suffix names.
pub fn unit_of(key: &str) -> &'static str {
    const SUFFIXES: &[(&str, &str)] = &[
        ("_j_kg_k", "J/(kg K)"),
        ("_n_s_m", "N s/m"),
        ("_n_m", "N/m"),
        ("_n_a", "N/A"),
        ("_kg_m2", "kg m²"),
        ("_kg_m3", "kg/m³"),
        ("_nm_s_rad", "N m s/rad"),
        ("_s2_m2", "s²/m²"),
        ("_m_s", "m/s"),
        ("_km_h", "km/h"),
        ("_rad_s", "rad/s"),
        ("_m2", "m²"),
        ("_m3", "m³"),
        ("_kg", "kg"),
        ("_nm", "N m"),
        ("_rpm", "rpm"),
        ("_pa", "Pa"),
        ("_w", "W"),
        ("_k", "K"),
        ("_n", "N"),
        ("_a", "A"),
        ("_s", "s"),
        ("_m", "m"),
        ("_percent", "%"),
        ("_rad", "rad"),
    ];
    let base = key.split('[').next().unwrap_or(key);
    SUFFIXES.iter().find(|(s, _)| base.ends_with(s)).map_or("-", |(_, u)| u)
}

fn fmt(x: f64) -> String {
    if x.is_infinite() {
        "unlimited".into()
    } else {
        format!("{x}")
    }
}

fn signal_str(s: &Signal) -> String {
    match s {
        Signal::Constant(c) => fmt(*c),
        Signal::Step { time_s, before, after } => format!("step {before} → {after} at {time_s} s"),
        Signal::Ramp { start_s, end_s, from, to } => format!("ramp {from} → {to} from {start_s} s to {end_s} s"),
        Signal::Sine { offset, amplitude, omega_rad_s, phase_rad } => {
            format!("{offset} + {amplitude}·sin({omega_rad_s}·t + {phase_rad})")
        }
        Signal::Table { time_s, hold, .. } => {
            format!("table of {} points{}", time_s.len(), if *hold { " (held)" } else { "" })
        }
    }
}

/// Every resolved parameter as (key, value, unit, set-explicitly).
pub fn resolved(sc: &Scenario, explicit: &BTreeSet<String>) -> Vec<(String, String, &'static str, bool)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let mut push = |k: &str, v: String| out.push((k.to_string(), v));
    let v = &sc.vehicle;
    push("name", sc.name.clone());
    push("model.level", sc.level.name().into());
    push("simulation.duration_s", fmt(sc.simulation.duration_s));
    push("simulation.output_interval_s", fmt(sc.simulation.output_interval_s));
    push("simulation.rtol", fmt(sc.simulation.solver.rtol));
    push("simulation.atol", fmt(sc.simulation.solver.atol));
    push("simulation.max_step_s", fmt(sc.simulation.solver.max_step));
    push("initial.speed_m_s", format!("{} ({:.2} km/h)", sc.initial.speed_m_s, sc.initial.speed_m_s * 3.6));
    push("initial.distance_m", fmt(sc.initial.distance_m));
    push("vehicle.mass_kg", fmt(v.mass_kg));
    push("vehicle.wheel_radius_m", fmt(v.wheel_radius_m));
    push("vehicle.wheel_inertia_kg_m2", fmt(v.wheel_inertia_kg_m2));
    push("vehicle.drag_coefficient", fmt(v.drag_coefficient));
    push("vehicle.frontal_area_m2", fmt(v.frontal_area_m2));
    push("vehicle.rolling_resistance.c0", fmt(v.rolling_c0));
    push("vehicle.rolling_resistance.c2_s2_m2", fmt(v.rolling_c2_s2_m2));
    push(
        "vehicle.rolling_resistance_load",
        match v.rolling_load {
            RollingLoad::AllWheels => "all_wheels",
            RollingLoad::DrivenAxle => "driven_axle",
        }
        .into(),
    );
    push("vehicle.wheelbase_m", fmt(v.wheelbase_m));
    push("vehicle.cog_to_front_axle_m", fmt(v.cog_to_front_axle_m));
    push("vehicle.cog_height_m", fmt(v.cog_height_m));
    push("vehicle.drag_height_m", fmt(v.drag_height_m));
    push("vehicle.final_drive_ratio", fmt(v.final_drive_ratio));
    push("vehicle.final_drive_efficiency", fmt(v.final_drive_efficiency));
    push("vehicle.regularisation_speed_m_s", fmt(v.regularisation_speed_m_s));
    push("vehicle.gearbox.ratios", format!("{:?}", v.gearbox.ratios));
    match v.gearbox.shift {
        ShiftMode::Fixed { gear } => {
            push("vehicle.gearbox.mode", "fixed".into());
            push("vehicle.gearbox.gear", if gear == 0 { "0 (neutral)".into() } else { gear.to_string() });
        }
        ShiftMode::Automatic { upshift_rpm, downshift_rpm } => {
            push("vehicle.gearbox.mode", "automatic".into());
            push("vehicle.gearbox.upshift_rpm", fmt(upshift_rpm));
            push("vehicle.gearbox.downshift_rpm", fmt(downshift_rpm));
        }
    }
    push("vehicle.gearbox.drag_c0_nm", fmt(v.gearbox.drag_c0_nm));
    push("vehicle.gearbox.drag_c1_nm_s_rad", fmt(v.gearbox.drag_c1_nm_s_rad));
    push("ambient.air_density_kg_m3", fmt(sc.ambient.air_density_kg_m3));
    push("ambient.wind_speed_m_s", fmt(sc.ambient.wind_speed_m_s));
    push("ambient.pressure_pa", fmt(sc.ambient.pressure_pa));
    let r = &sc.retarder;
    push("retarder.rotor_diameter_m", fmt(r.rotor_diameter_m));
    push("retarder.oil_density_kg_m3", fmt(r.oil_density_kg_m3));
    match &r.lambda {
        LambdaLaw::Linear { lambda0, lambda1 } => {
            push("retarder.lambda0", fmt(*lambda0));
            push("retarder.lambda1", fmt(*lambda1));
        }
        LambdaLaw::Table { filling, lambda } => {
            push("retarder.lambda_table", format!("filling {filling:?} → λ {lambda:?}"))
        }
    }
    push("retarder.max_torque_nm", fmt(r.max_torque_nm));
    push("retarder.max_power_w", fmt(r.max_power_w));
    push("road.adhesion", fmt(sc.road.adhesion));
    match &sc.route.profile {
        RouteProfile::Segments { segments } if sc.route.source == "constant" => {
            push("route.grade_percent", fmt(segments[0].grade_percent))
        }
        RouteProfile::Segments { segments } => push(
            "route.segments",
            format!("{} pieces from {} (steepest {} %)", segments.len(), sc.route.source, sc.route.steepest_grade()),
        ),
        RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad } => {
            push("route.sine", format!("{mean_percent} + {amplitude_percent}·sin(2π·x/{wavelength_m} + {phase_rad}) %"))
        }
    }
    push("route.length_m", sc.route.length_m.map_or("unbounded".into(), fmt));
    push("route.start_elevation_m", fmt(sc.route.start_elevation_m));
    let c = &sc.control;
    match &c.mode {
        ControlMode::Filling { demand } => {
            push("control.mode", "filling".into());
            push("control.filling", signal_str(demand));
        }
        ControlMode::Stage { stage, demands } => {
            push("control.mode", "stage".into());
            push("control.stage", stage.to_string());
            push("control.stage_demands", format!("{demands:?}"));
        }
        ControlMode::Current { current } => {
            push("control.mode", "current".into());
            push("control.current_a", signal_str(current));
        }
        ControlMode::ConstantSpeed { set_speed_m_s, pid } => {
            push("control.mode", "constant_speed".into());
            push("control.set_speed_m_s", format!("{} ({:.2} km/h)", set_speed_m_s, set_speed_m_s * 3.6));
            push("control.pid.kp", fmt(pid.kp));
            push("control.pid.ki", fmt(pid.ki));
            push("control.pid.kd", fmt(pid.kd));
            push("control.pid.sample_time_s", fmt(pid.sample_time_s));
        }
    }
    push("control.max_current_a", fmt(c.max_current_a));
    if sc.level == ModelLevel::Brake {
        let ci = &sc.circuit;
        push("brake.rotor_speed_rad_s", signal_str(&sc.rotor_speed));
        push("initial.filling", fmt(sc.initial.filling));
        push("retarder.circuit_volume_m3", fmt(ci.circuit_volume_m3));
        push("retarder.entry_area_m2", fmt(ci.entry_area_m2));
        push("retarder.exit_area_m2", fmt(ci.exit_area_m2));
        push("retarder.entry_discharge_coefficient", fmt(ci.entry_discharge_coefficient));
        push("retarder.exit_discharge_coefficient", fmt(ci.exit_discharge_coefficient));
        push("retarder.dynamic_pressure_coefficient", fmt(ci.dynamic_pressure_coefficient));
        push("retarder.oil_laminar_pressure_pa", fmt(ci.laminar_pressure_pa));
        let s = &sc.sump;
        push("sump.length_m", fmt(s.length_m));
        push("sump.width_m", fmt(s.width_m));
        push("sump.oil_volume_m3", fmt(s.oil_volume_m3));
        push("sump.top_height_m", fmt(s.top_height_m));
        push("sump.dead_volume_m3", fmt(s.dead_volume_m3));
        push("sump.rotor_inlet_height_m", fmt(s.rotor_inlet_height_m));
        push("sump.return_height_m", fmt(s.return_height_m));
    }
    if matches!(sc.level, ModelLevel::Valve | ModelLevel::Brake) {
        let v = &sc.valve;
        push("initial.chamber_pressure_gauge_pa", fmt(sc.initial.chamber_pressure_gauge_pa));
        push("valve.spool_mass_kg", fmt(v.spool_mass_kg));
        push("valve.spring_rate_n_m", fmt(v.spring_rate_n_m));
        push("valve.viscous_friction_n_s_m", fmt(v.viscous_friction_n_s_m));
        push("valve.coulomb_friction_n", fmt(v.coulomb_friction_n));
        push("valve.coil_force_n_a", fmt(v.coil_force_n_a));
        push("valve.coil_time_constant_s", fmt(v.coil_time_constant_s));
        push("valve.max_current_a", fmt(v.max_current_a));
        push("valve.spool_diameter_m", fmt(v.spool_diameter_m));
        push("valve.spool_land_width_m", fmt(2.0 * v.ports.land_half_width_m));
        push("valve.hole_radius_m", fmt(v.ports.hole_radius_m));
        push("valve.hole_count", v.ports.hole_count.to_string());
        match &v.ports.shape {
            PortShape::Circular => push("valve.port_shape", "circular".into()),
            PortShape::Rectangular { slot_width_m } => {
                push("valve.port_shape", "rectangular".into());
                push("valve.slot_width_m", fmt(*slot_width_m));
            }
            PortShape::Table { position_m, .. } => {
                push("valve.port_shape", "table".into());
                push("valve.area_table", format!("{} points", position_m.len()));
            }
        }
        push("valve.feedback_area_m2", fmt(v.feedback_area_m2));
        push("valve.max_stroke_m", fmt(v.max_stroke_m));
        push("valve.discharge_coefficient", fmt(v.discharge_coefficient));
        push("valve.supply_pressure_gauge_pa", fmt(v.supply_pressure_gauge_pa));
        push("valve.chamber_volume_m3", fmt(sc.chamber_volume_m3));
        push("pneumatic.gas_constant_j_kg_k", fmt(sc.air.gas_constant_j_kg_k));
        push("pneumatic.heat_capacity_ratio", fmt(sc.air.heat_capacity_ratio));
        push("pneumatic.air_temperature_k", fmt(sc.air.temperature_k));
        push("pneumatic.laminar_ratio", fmt(sc.air.laminar_ratio));
        push("pneumatic.alpha_in", fmt(sc.chamber.alpha_in));
        push("pneumatic.alpha_out", fmt(sc.chamber.alpha_out));
        push("pneumatic.alpha_volume", fmt(sc.chamber.alpha_volume));
    }
    let d = &sc.driver;
    push("driver.service_brakes", d.service_brakes.to_string());
    let target = match (&c.mode, d.target_speed_m_s) {
        (_, Some(t)) => format!("{} ({:.2} km/h)", t, t * 3.6),
        (ControlMode::ConstantSpeed { .. }, None) => "the set speed".into(),
        _ => "none (no service braking)".into(),
    };
    push("driver.target_speed_m_s", target);
    push("driver.service_brake_margin_m_s", fmt(d.margin_m_s));
    push("driver.kp_n_s_m", fmt(d.kp_n_s_m));
    push("driver.ki_n_m", fmt(d.ki_n_m));
    push("driver.max_force_n", fmt(d.max_force_n));
    push("driver.sample_time_s", fmt(d.sample_time_s));
    out.into_iter()
        .map(|(k, v)| {
            let set = explicit.iter().any(|e| {
                e == &k
                    || e.starts_with(&format!("{k}."))
                    || (k == "initial.speed_m_s" && e == "initial.speed_km_h")
                    || (k == "control.set_speed_m_s" && e == "control.set_speed_km_h")
                    || (k == "driver.target_speed_m_s" && e == "driver.target_speed_km_h")
            });
            let unit = unit_of(&k);
            (k, v, unit, set)
        })
        .collect()
}

//! Vehicle and ambient parameters (docs/physics.md §1 table; defaults are the paper's bus).

use super::gearbox::GearboxParams;
use serde::Serialize;

/// Which normal force the rolling resistance acts on (key `vehicle.rolling_resistance_load`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingLoad {
    /// `F_N = m·g·cos θ`: all wheels roll (default; physically right).
    AllWheels,
    /// `F_N = F_ra`, the rear (driven) axle load: the paper's choice (eqs 8 and 13).
    DrivenAxle,
}

/// Parameters of the vehicle (docs/physics.md §1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleParams {
    /// Total mass m [kg] (`vehicle.mass_kg`; paper: 25 650 laden, 18 000 empty).
    pub mass_kg: f64,
    /// Rolling radius r [m] (`vehicle.wheel_radius_m`).
    pub wheel_radius_m: f64,
    /// All rotating inertia referred to the wheels, J_w [kg m²] (`vehicle.wheel_inertia_kg_m2`).
    pub wheel_inertia_kg_m2: f64,
    /// Aerodynamic drag coefficient C_D [-] (`vehicle.drag_coefficient`).
    pub drag_coefficient: f64,
    /// Frontal area A [m²] (`vehicle.frontal_area_m2`).
    pub frontal_area_m2: f64,
    /// Rolling resistance coefficient at rest c_r0 [-] (`vehicle.rolling_resistance.c0`).
    pub rolling_c0: f64,
    /// Speed-squared rolling resistance term c_r2 [s²/m²] (`vehicle.rolling_resistance.c2_s2_m2`).
    pub rolling_c2_s2_m2: f64,
    /// Normal force of the rolling resistance (`vehicle.rolling_resistance_load`).
    pub rolling_load: RollingLoad,
    /// Wheelbase L [m] (`vehicle.wheelbase_m`; the paper's l_fr).
    pub wheelbase_m: f64,
    /// Horizontal distance from the centre of gravity to the front axle l_f [m]
    /// (`vehicle.cog_to_front_axle_m`; the paper's l_fm).
    pub cog_to_front_axle_m: f64,
    /// Height of the centre of gravity h_g [m] (`vehicle.cog_height_m`).
    pub cog_height_m: f64,
    /// Height at which the air drag acts h_a [m] (`vehicle.drag_height_m`).
    pub drag_height_m: f64,
    /// Final drive (axle) ratio i_fd = ω_p/ω_w [-] (`vehicle.final_drive_ratio`; paper: 1).
    pub final_drive_ratio: f64,
    /// Final drive efficiency η_fd ∈ (0, 1] [-] (`vehicle.final_drive_efficiency`).
    pub final_drive_efficiency: f64,
    /// Speed below which sign functions are replaced by `tanh(v/v_reg)` [m/s]
    /// (`vehicle.regularisation_speed_m_s`, docs/physics.md §1: 0.01 m/s).
    pub regularisation_speed_m_s: f64,
    /// The highest speed the vehicle is built for [m/s] (`vehicle.max_speed_km_h`): a run
    /// above it is flagged as a runaway.
    pub max_speed_m_s: f64,
    /// The gearbox and the engine's drag (`vehicle.gearbox.*`).
    pub gearbox: GearboxParams,
}

impl VehicleParams {
    /// Equivalent translating mass `M = m + J_w/r²` [kg].
    pub fn equivalent_mass(&self) -> f64 {
        self.mass_kg + self.wheel_inertia_kg_m2 / (self.wheel_radius_m * self.wheel_radius_m)
    }

    /// Propeller-shaft (retarder rotor) speed `ω_p = i_fd·v/r` [rad/s] at speed `v` [m/s].
    pub fn propshaft_speed(&self, speed_m_s: f64) -> f64 {
        self.final_drive_ratio * speed_m_s / self.wheel_radius_m
    }

    /// The engine's drag at the propeller shaft in `gear` (0: neutral) at steady speed `v`
    /// [m/s] [N m], its sign regularised at `regularisation_speed_m_s` (eq 12).
    pub fn engine_drag_at(&self, gear: usize, speed_m_s: f64) -> f64 {
        let omega_reg = self.propshaft_speed(self.regularisation_speed_m_s);
        self.gearbox.drag_torque(gear, self.propshaft_speed(speed_m_s), omega_reg)
    }

    /// Vehicle speed [m/s] at a propeller-shaft speed `ω_p` [rad/s].
    pub fn speed_from_propshaft(&self, omega_p: f64) -> f64 {
        omega_p * self.wheel_radius_m / self.final_drive_ratio
    }
}

/// Ambient conditions (`ambient.*`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ambient {
    /// Air density ρ_a [kg/m³] (`ambient.air_density_kg_m3`).
    pub air_density_kg_m3: f64,
    /// Wind speed along the direction of travel, tailwind positive [m/s] (`ambient.wind_speed_m_s`).
    pub wind_speed_m_s: f64,
    /// Atmospheric pressure [Pa] (`ambient.pressure_pa`).
    pub pressure_pa: f64,
}

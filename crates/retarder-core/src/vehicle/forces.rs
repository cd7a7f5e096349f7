//! Longitudinal forces, axle loads and acceleration (docs/physics.md §1, eq V1; paper eqs 5–10).
//!
//! ```text
//! M·dv/dt = F_grade − F_roll − F_air − i_fd·(T_drag + T_ret + T_P)/(η_fd·r) − F_service  (V1)
//! M       = m + J_w/r²
//! F_grade = −m·g·sin θ                  (positive on a descent)
//! F_air   = ½·ρ_a·C_D·A·(v − v_wind)·|v − v_wind|                                        (7)
//! F_roll  = (c_r0 + c_r2·v²)·F_N·tanh(v/v_reg)                                            (5)
//! F_ra    = [ l_f·m·g·cos θ − h_g·(F_grade − m·a) + h_a·F_air ] / L                      (10)
//! F_fa    = m·g·cos θ − F_ra                                                              (9)
//! ```
//!
//! Two places where this code departs from the paper's text (docs/physics.md, "Departures"):
//!
//! * **Final-drive efficiency.** On a descent power flows from the wheels into the
//!   propeller shaft, so the wheels must supply `T·ω_p/η_fd`: the braking force is
//!   `i_fd·T/(η_fd·r)`, not `i_fd·η_fd·T/r`. The difference `(1/η_fd − 1)·T·ω_p` is the
//!   final drive's loss and is accounted as its own energy. With the paper's η_fd = 1 the
//!   two agree.
//! * **Sign and inertial part of the load transfer.** In the moment balance about the front
//!   contact point, the forward pull of gravity along the road at the centre of gravity (and
//!   the d'Alembert force `−m·a`) pitches the vehicle nose-down, so the rear load *falls* by
//!   `h_g·(F_grade − m·a)/L`. The paper's eq 10 has `−h_g·m·g·sin α` with α the descent
//!   angle, which is this sign (its eq 16, K_sin and K_4, agrees); the `m·a` term is added.
//!
//! With `F_N = F_ra` the acceleration appears on both sides; the equation is linear in `a`
//! and solved explicitly here.

use super::params::{Ambient, RollingLoad, VehicleParams};
use crate::constants::G;
use crate::real::Real;

/// The inputs to the force balance at one instant (`D`: f64, or a dual number for the
/// Jacobian of the full level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongitudinalInput<D = f64> {
    /// Vehicle speed v [m/s], forward positive.
    pub speed_m_s: D,
    /// `sin θ` of the road angle, negative downhill.
    pub sin_theta: f64,
    /// `cos θ` of the road angle.
    pub cos_theta: f64,
    /// Sum of the braking torques on the propeller shaft [N m], positive braking: the engine
    /// drag, the retarder and any other driveline part, `T_drag + T_ret + T_P`.
    pub propshaft_torque_nm: D,
    /// Friction (service) brake force at the wheels [N], positive braking.
    pub service_force_n: f64,
}

/// Every force of the balance at one instant (outputs and power terms use the same values).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces<D = f64> {
    /// Gravity along the road F_grade [N], positive forward (on a descent).
    pub grade_n: D,
    /// Rolling resistance F_roll [N], positive opposing forward motion.
    pub rolling_n: D,
    /// Air drag F_air [N], positive opposing forward motion.
    pub air_n: D,
    /// Braking force of the propeller-shaft torques at the wheels [N], positive braking.
    pub driveline_n: D,
    /// Service brake force [N], positive braking.
    pub service_n: D,
    /// Rear (driven) axle load F_ra [N].
    pub rear_axle_n: D,
    /// Front axle load F_fa [N].
    pub front_axle_n: D,
    /// Acceleration dv/dt [m/s²].
    pub accel_m_s2: D,
}

/// The constant factors of eq V1 for one vehicle in one ambient, formed once per run: each is
/// a product or quotient of parameters, so that an evaluation of the balance divides by
/// nothing (a run evaluates it a few hundred to a few million times).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Vehicle mass m [kg].
    pub mass_kg: f64,
    /// Weight m·g [N].
    pub weight_n: f64,
    /// Equivalent mass M = m + J_w/r² [kg].
    pub equivalent_mass_kg: f64,
    /// 1/M [1/kg].
    pub inv_equivalent_mass_1_kg: f64,
    /// ½·ρ_a·C_D·A [kg/m]: F_air per (v − v_wind)·|v − v_wind|.
    pub air_kg_m: f64,
    /// Wind speed v_wind [m/s], positive a tail wind.
    pub wind_speed_m_s: f64,
    /// i_fd/(η_fd·r) [1/m]: braking force at the wheels per propeller-shaft torque.
    pub driveline_1_m: f64,
    /// Rolling-resistance coefficient c_r0 [-].
    pub rolling_c0: f64,
    /// Rolling-resistance speed coefficient c_r2 [s²/m²].
    pub rolling_c2_s2_m2: f64,
    /// 1/v_reg [s/m]: the rolling resistance's sign is tanh(v/v_reg).
    pub inv_regularisation_speed_s_m: f64,
    /// Which wheels carry the rolling resistance.
    pub rolling_load: RollingLoad,
    /// 1/L [1/m].
    pub inv_wheelbase_1_m: f64,
    /// Height of the centre of gravity h_g [m].
    pub cog_height_m: f64,
    /// Height of the air-drag resultant h_a [m].
    pub drag_height_m: f64,
    /// Distance from the centre of gravity to the front axle l_f [m].
    pub cog_to_front_axle_m: f64,
    /// h_g·m/L [kg]: the rear load's increase per unit acceleration.
    pub transfer_kg: f64,
    /// i_fd/r [rad/m]: propeller-shaft speed per vehicle speed, ω_p = v·i_fd/r.
    pub propshaft_rad_m: f64,
    /// 1/η_fd − 1 [-]: the final drive's loss per unit of propeller-shaft power.
    pub final_drive_loss: f64,
}

impl Coefficients {
    /// The factors of `veh` in `amb`.
    pub fn new(veh: &VehicleParams, amb: &Ambient) -> Self {
        let m = veh.mass_kg;
        let big_m = veh.equivalent_mass();
        Self {
            mass_kg: m,
            weight_n: m * G,
            equivalent_mass_kg: big_m,
            inv_equivalent_mass_1_kg: 1.0 / big_m,
            air_kg_m: 0.5 * amb.air_density_kg_m3 * veh.drag_coefficient * veh.frontal_area_m2,
            wind_speed_m_s: amb.wind_speed_m_s,
            driveline_1_m: veh.final_drive_ratio / (veh.final_drive_efficiency * veh.wheel_radius_m),
            rolling_c0: veh.rolling_c0,
            rolling_c2_s2_m2: veh.rolling_c2_s2_m2,
            inv_regularisation_speed_s_m: 1.0 / veh.regularisation_speed_m_s,
            rolling_load: veh.rolling_load,
            inv_wheelbase_1_m: 1.0 / veh.wheelbase_m,
            cog_height_m: veh.cog_height_m,
            drag_height_m: veh.drag_height_m,
            cog_to_front_axle_m: veh.cog_to_front_axle_m,
            transfer_kg: veh.cog_height_m * m / veh.wheelbase_m,
            propshaft_rad_m: veh.final_drive_ratio / veh.wheel_radius_m,
            final_drive_loss: 1.0 / veh.final_drive_efficiency - 1.0,
        }
    }

    /// Solves eq V1 and the axle loads for one instant, for any number type.
    pub fn longitudinal<D: Real>(&self, inp: &LongitudinalInput<D>) -> Forces<D> {
        let v = inp.speed_m_s;
        let weight_normal = self.weight_n * inp.cos_theta;
        let grade_n = -self.weight_n * inp.sin_theta;
        let v_rel = v - self.wind_speed_m_s;
        let v_abs = if v_rel.re() < 0.0 { -v_rel } else { v_rel };
        let air_n = v_rel * v_abs * self.air_kg_m;
        let driveline_n = inp.propshaft_torque_nm * self.driveline_1_m;
        // Rolling-resistance coefficient times its regularised sign: F_roll = c·F_N.
        let c = (v * v * self.rolling_c2_s2_m2 + self.rolling_c0)
            * crate::real::tanh(v * self.inv_regularisation_speed_s_m);
        let hg = self.cog_height_m;
        // Rear load without the inertial term, F_ra0 = [l_f·m·g·cosθ − h_g·F_grade + h_a·F_air]/L;
        // the full load is F_ra = F_ra0 + h_g·m·a/L.
        let rear0 = (air_n * self.drag_height_m + (self.cog_to_front_axle_m * weight_normal - hg * grade_n))
            * self.inv_wheelbase_1_m;
        let others = -air_n - driveline_n + (grade_n - inp.service_force_n);
        let (accel, rolling_n, rear_axle_n) = match self.rolling_load {
            RollingLoad::AllWheels => {
                let accel = (others - c * weight_normal) * self.inv_equivalent_mass_1_kg;
                (accel, c * weight_normal, rear0 + accel * self.transfer_kg)
            }
            RollingLoad::DrivenAxle => {
                let accel = (others - c * rear0) / (c * self.transfer_kg + self.equivalent_mass_kg);
                let rear = rear0 + accel * self.transfer_kg;
                (accel, c * rear, rear)
            }
        };
        Forces {
            grade_n: D::from(grade_n),
            rolling_n,
            air_n,
            driveline_n,
            service_n: D::from(inp.service_force_n),
            rear_axle_n,
            front_axle_n: -rear_axle_n + weight_normal,
            accel_m_s2: accel,
        }
    }
}

/// The acceleration [m/s²] of vehicle `veh` at speed `v` on `grade_percent` with `torque`
/// [N m] braking the propeller shaft (drag and brakes) and the service brakes off (eq V1).
pub fn acceleration_on_grade(veh: &VehicleParams, amb: &Ambient, v: f64, grade_percent: f64, torque: f64) -> f64 {
    let th = (grade_percent / 100.0f64).atan();
    let inp = LongitudinalInput {
        speed_m_s: v,
        sin_theta: th.sin(),
        cos_theta: th.cos(),
        propshaft_torque_nm: torque,
        service_force_n: 0.0,
    };
    longitudinal(veh, amb, &inp).accel_m_s2
}

/// Solves eq V1 and the axle loads for one instant, for any number type (forms the
/// [`Coefficients`] each call: for a single evaluation; a run keeps its coefficients).
pub fn longitudinal<D: Real>(veh: &VehicleParams, amb: &Ambient, inp: &LongitudinalInput<D>) -> Forces<D> {
    Coefficients::new(veh, amb).longitudinal(inp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn input(v: f64, grade_percent: f64, t_ret: f64, t_drag: f64) -> LongitudinalInput {
        let th = (grade_percent / 100.0_f64).atan();
        LongitudinalInput {
            speed_m_s: v,
            sin_theta: th.sin(),
            cos_theta: th.cos(),
            propshaft_torque_nm: t_drag + t_ret,
            service_force_n: 0.0,
        }
    }

    /// The paper's eq (13), written out from its eq (16) coefficients (the printed eq 13 is
    /// garbled; eq 16 fixes its signs), with `i_fd = 1`, `F_N = F_ra` and no inertial load
    /// transfer. Multiplying V1 by `r·L`:
    /// `(m r² + J)·L·ω̇ = −L·(T_drag + T_ret) − (L + C_r h_a)·r·F_air
    ///                   + (L + C_r h_g)·r·F_grade − C_r·r·l_f·m·g·cos θ`.
    fn paper_eq13_omega_dot(
        veh: &VehicleParams,
        amb: &Ambient,
        omega: f64,
        theta: f64,
        t_ret: f64,
        t_drag: f64,
    ) -> f64 {
        let r = veh.wheel_radius_m;
        let l = veh.wheelbase_m;
        let m = veh.mass_kg;
        let cr = veh.rolling_c0;
        let f_air = 0.5 * veh.drag_coefficient * amb.air_density_kg_m3 * veh.frontal_area_m2 * (omega * r).powi(2);
        let f_grade = -m * G * theta.sin();
        let rhs = -l * (t_drag + t_ret) - (l + cr * veh.drag_height_m) * r * f_air
            + (l + cr * veh.cog_height_m) * r * f_grade
            - cr * r * veh.cog_to_front_axle_m * m * G * theta.cos();
        rhs / ((m * r * r + veh.wheel_inertia_kg_m2) * l)
    }

    #[test]
    fn driven_axle_model_reduces_to_paper_eq13() {
        let veh =
            VehicleParams { rolling_load: RollingLoad::DrivenAxle, ..crate::scenario::Scenario::default().vehicle };
        let amb = crate::scenario::Scenario::default().ambient;
        let m = veh.mass_kg;
        let cr = veh.rolling_c0;
        for &(v, grade, t_ret) in &[(13.9, -1.2, 300.0), (20.0, -6.0, 900.0), (8.0, -3.0, 0.0), (25.0, 2.0, 1500.0)] {
            let omega = v / veh.wheel_radius_m;
            let t_drag = veh.gearbox.drag_torque(4, omega, 1.0e-9);
            let f = longitudinal(&veh, &amb, &input(v, grade, t_ret, t_drag));
            let paper = paper_eq13_omega_dot(&veh, &amb, omega, (grade / 100.0_f64).atan(), t_ret, t_drag);
            // The general model adds the inertial load transfer h_g·m·a/L to F_ra, so
            // (M + C_r·h_g·m/L)·a = M·a_paper exactly (v ≫ v_reg, tanh = 1).
            let big_m = veh.equivalent_mass();
            let expected = paper * veh.wheel_radius_m * big_m / (big_m + cr * veh.cog_height_m * m / veh.wheelbase_m);
            assert_relative_eq!(f.accel_m_s2, expected, max_relative = 1e-12);
        }
    }

    #[test]
    fn axle_loads_sum_to_the_normal_weight_and_shift_forward_downhill() {
        let veh = crate::scenario::Scenario::default().vehicle;
        let amb = crate::scenario::Scenario::default().ambient;
        let flat = longitudinal(&veh, &amb, &input(0.0, 0.0, 0.0, 0.0));
        // At rest on the flat: F_ra = l_f·m·g/L = m·g/2 with l_f = 3, L = 6.
        assert_relative_eq!(flat.rear_axle_n, 0.5 * veh.mass_kg * G, max_relative = 1e-12);
        let down = longitudinal(&veh, &amb, &input(15.0, -7.0, 2000.0, 50.0));
        let th = (-0.07_f64).atan();
        assert_relative_eq!(down.rear_axle_n + down.front_axle_n, veh.mass_kg * G * th.cos(), max_relative = 1e-12);
        assert!(down.front_axle_n > down.rear_axle_n);
    }

    #[test]
    fn final_drive_loss_increases_the_braking_force() {
        let veh = VehicleParams {
            final_drive_ratio: 4.0,
            final_drive_efficiency: 0.95,
            ..crate::scenario::Scenario::default().vehicle
        };
        let amb = crate::scenario::Scenario::default().ambient;
        let f = longitudinal(&veh, &amb, &input(15.0, -5.0, 1000.0, 0.0));
        assert_relative_eq!(f.driveline_n, 4.0 * 1000.0 / (0.95 * 0.54), max_relative = 1e-12);
    }
}

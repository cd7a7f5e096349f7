//! The one-state vehicle model (eq V1 in ω_p, the filling p as input, the grade as
//! disturbance) and its linearisation (paper eqs 14–16; docs/physics.md §3).
//!
//! ```text
//! dω_p/dt = f(ω_p, p, g) = (i_fd/r)·a(v = ω_p·r/i_fd, p, θ = atan(g/100))
//! A = ∂f/∂ω_p [1/s],   B = ∂f/∂p [rad/s²],   E = ∂f/∂g [rad/s² per %]
//! ```
//! The plant has no torque limit (docs/physics.md §2): the control unit's cap is not part of it.
//! The analytic Jacobian differentiates eq V1 term by term (air drag, rolling resistance with
//! its tanh, engine drag, retarder torque, and for `rolling_resistance_load = "driven_axle"`
//! the acceleration-dependent rear load); the numerical one is a central difference. The
//! paper's printed K-constants (eq 16) have typos; this Jacobian is authoritative (docs/physics.md §3).

use crate::constants::G;
use crate::retarder::RetarderParams;
use crate::vehicle::{longitudinal, Ambient, LongitudinalInput, RollingLoad, VehicleParams};
use serde::Serialize;

/// The one-state plant.
#[derive(Debug, Clone)]
pub struct OneState {
    /// Vehicle.
    pub vehicle: VehicleParams,
    /// Ambient.
    pub ambient: Ambient,
    /// Retarder.
    pub retarder: RetarderParams,
    /// Engaged gear (1-based, 0 = neutral).
    pub gear: usize,
}

/// The coefficients of the linear model at an operating point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coefficients {
    /// ∂(dω_p/dt)/∂ω_p [1/s].
    pub a_per_s: f64,
    /// ∂(dω_p/dt)/∂p [rad/s²].
    pub b_rad_s2: f64,
    /// ∂(dω_p/dt)/∂grade [rad/s² per %].
    pub e_rad_s2_per_percent: f64,
}

impl OneState {
    /// dω_p/dt [rad/s²] at shaft speed `omega`, filling `p`, grade `g` [%].
    pub fn omega_dot(&self, omega: f64, p: f64, g: f64) -> f64 {
        let veh = &self.vehicle;
        let v = veh.speed_from_propshaft(omega);
        let th = (g / 100.0).atan();
        let omega_reg = veh.propshaft_speed(veh.regularisation_speed_m_s);
        let f = longitudinal(
            veh,
            &self.ambient,
            &LongitudinalInput {
                speed_m_s: v,
                sin_theta: th.sin(),
                cos_theta: th.cos(),
                propshaft_torque_nm: veh.gearbox.drag_torque(self.gear, omega, omega_reg)
                    + self.retarder.torque(p, omega),
                service_force_n: 0.0,
            },
        );
        veh.propshaft_speed(f.accel_m_s2)
    }

    /// The analytic Jacobian at `(omega, p, g)`.
    pub fn analytic(&self, omega: f64, p: f64, g: f64) -> Coefficients {
        let veh = &self.vehicle;
        let (i, r, eta) = (veh.final_drive_ratio, veh.wheel_radius_m, veh.final_drive_efficiency);
        let m = veh.mass_kg;
        let big_m = veh.equivalent_mass();
        let v = veh.speed_from_propshaft(omega);
        let th = (g / 100.0).atan();
        let (s, co) = th.sin_cos();
        let dth_dg = 0.01 / (1.0 + (g / 100.0).powi(2));
        let vr = veh.regularisation_speed_m_s;
        let tanh = (v / vr).tanh();
        let cr = veh.rolling_c0 + veh.rolling_c2_s2_m2 * v * v;
        let c = cr * tanh;
        let dc = 2.0 * veh.rolling_c2_s2_m2 * v * tanh + cr * (1.0 - tanh * tanh) / vr;
        let ka = 0.5 * self.ambient.air_density_kg_m3 * veh.drag_coefficient * veh.frontal_area_m2;
        let vrel = v - self.ambient.wind_speed_m_s;
        let f_air = ka * vrel * vrel.abs();
        let df_air = 2.0 * ka * vrel.abs();
        let dw_dv = i / r;
        let lam = self.retarder.lambda.lambda(p);
        let scale = self.retarder.torque_scale();
        let dt_ret_dv = lam * scale * 2.0 * omega.abs() * dw_dv;
        let dt_ret_dp = self.retarder.lambda.dlambda_dp(p) * scale * omega * omega.abs();
        let (dt_drag_dv, _) = match veh.gearbox.ratio(self.gear) {
            None => (0.0, 0.0),
            Some(gr) => {
                let wr = veh.propshaft_speed(vr);
                let t = (omega / wr).tanh();
                (gr * (veh.gearbox.drag_c0_nm * (1.0 - t * t) / wr + veh.gearbox.drag_c1_nm_s_rad) * dw_dv, 0.0)
            }
        };
        let k_drv = i / (eta * r);
        let df_drv = k_drv * (dt_ret_dv + dt_drag_dv);
        let df_drv_dp = k_drv * dt_ret_dp;
        let w_n = m * G * co;
        let f_grade = -m * G * s;
        let (a_v, a_p, a_th) = match veh.rolling_load {
            RollingLoad::AllWheels => {
                let a_v = (-dc * w_n - df_air - df_drv) / big_m;
                let a_th = (-m * G * co + c * m * G * s) / big_m;
                (a_v, -df_drv_dp / big_m, a_th)
            }
            RollingLoad::DrivenAxle => {
                let (l, hg, ha, lf) = (veh.wheelbase_m, veh.cog_height_m, veh.drag_height_m, veh.cog_to_front_axle_m);
                let f_ra0 = (lf * w_n - hg * f_grade + ha * f_air) / l;
                let den = big_m + c * hg * m / l;
                let a = self.omega_dot(omega, p, g) / dw_dv;
                let dn_v = -dc * f_ra0 - c * ha * df_air / l - df_air - df_drv;
                let dden_v = dc * hg * m / l;
                let a_v = (dn_v - a * dden_v) / den;
                let df_ra0_th = (-lf * m * G * s + hg * m * G * co) / l;
                let a_th = (-m * G * co - c * df_ra0_th) / den;
                (a_v, -df_drv_dp / den, a_th)
            }
        };
        Coefficients { a_per_s: a_v, b_rad_s2: dw_dv * a_p, e_rad_s2_per_percent: dw_dv * a_th * dth_dg }
    }

    /// The Jacobian by central differences.
    pub fn numerical(&self, omega: f64, p: f64, g: f64) -> Coefficients {
        let (hw, hp, hg) = (1e-5 * omega.abs().max(1.0), 1e-6, 1e-5);
        Coefficients {
            a_per_s: (self.omega_dot(omega + hw, p, g) - self.omega_dot(omega - hw, p, g)) / (2.0 * hw),
            // One-sided at the ends of [0, 1], where λ(p) is clamped.
            b_rad_s2: {
                let (lo, hi) = ((p - hp).max(0.0), (p + hp).min(1.0));
                (self.omega_dot(omega, hi, g) - self.omega_dot(omega, lo, g)) / (hi - lo)
            },
            e_rad_s2_per_percent: (self.omega_dot(omega, p, g + hg) - self.omega_dot(omega, p, g - hg)) / (2.0 * hg),
        }
    }

    /// The grade [%] at which `omega` is a steady state at filling `p` (None if none in ±50 %).
    pub fn steady_grade(&self, omega: f64, p: f64) -> Option<f64> {
        bisect(|g| self.omega_dot(omega, p, g), -50.0, 50.0)
    }

    /// The steady shaft speed [rad/s] at filling `p` on grade `g` (None if none up to `w_max`).
    pub fn steady_speed(&self, p: f64, g: f64, w_max: f64) -> Option<f64> {
        bisect(|w| self.omega_dot(w, p, g), 1e-3, w_max)
    }
}

/// Root of a function with a sign change on `[lo, hi]` by bisection (to 1e-12 relative).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> Option<f64> {
    let (mut flo, fhi) = (f(lo), f(hi));
    if flo == 0.0 {
        return Some(lo);
    }
    if flo * fhi > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let fm = f(mid);
        if fm == 0.0 || (hi - lo) < 1e-12 * mid.abs().max(1e-9) {
            return Some(mid);
        }
        if (fm > 0.0) == (flo > 0.0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// One of the paper's linear models.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NominalModel {
    /// Rotor diameter [m].
    pub rotor_diameter_m: f64,
    /// Rated torque T_N [N m].
    pub rated_torque_nm: f64,
    /// Nominal filling p_N [-].
    pub nominal_filling: f64,
    /// ω_N: λ(p_N)·ρ·ω_N²·D⁵ = T_N [rad/s].
    pub nominal_speed_rad_s: f64,
    /// The vehicle speed at ω_N [km/h].
    pub nominal_speed_km_h: f64,
    /// θ_N as a grade, negative downhill: ω_N is a steady state there [%].
    pub nominal_grade_percent: f64,
    /// ∂(dω_p/dt)/∂ω_p [1/s].
    pub a_per_s: f64,
    /// ∂(dω_p/dt)/∂p [rad/s²].
    pub b_rad_s2: f64,
    /// ∂(dω_p/dt)/∂grade [rad/s² per %].
    pub e: f64,
    /// Time constant −1/a [s].
    pub time_constant_s: f64,
    /// Steady-state gain from filling to ω_p, −b/a [rad/s].
    pub dc_gain_filling_rad_s: f64,
    /// Steady-state gain from grade to ω_p, −e/a [rad/s per %].
    pub dc_gain_grade_rad_s_per_percent: f64,
    /// The fillings around p_N within which the linear steady state is within the tolerance
    /// of the nonlinear one (at θ_N).
    pub validity_filling: [f64; 2],
    /// The tolerance used [-].
    pub tolerance: f64,
}

/// The paper's model at `(brake, p_N)` for the plant `base` (its retarder replaced).
pub fn nominal_model(base: &OneState, brake: &RetarderParams, p_n: f64, tolerance: f64) -> Option<NominalModel> {
    let plant = OneState { retarder: brake.clone(), ..base.clone() };
    let w_n = brake.speed_for_torque(p_n, brake.max_torque_nm);
    let g_n = plant.steady_grade(w_n, p_n)?;
    let k = plant.analytic(w_n, p_n, g_n);
    let validity = validity_interval(&plant, &k, w_n, p_n, g_n, tolerance);
    Some(NominalModel {
        rotor_diameter_m: brake.rotor_diameter_m,
        rated_torque_nm: brake.max_torque_nm,
        nominal_filling: p_n,
        nominal_speed_rad_s: w_n,
        nominal_speed_km_h: plant.vehicle.speed_from_propshaft(w_n) * 3.6,
        nominal_grade_percent: g_n,
        a_per_s: k.a_per_s,
        b_rad_s2: k.b_rad_s2,
        e: k.e_rad_s2_per_percent,
        time_constant_s: -1.0 / k.a_per_s,
        dc_gain_filling_rad_s: -k.b_rad_s2 / k.a_per_s,
        dc_gain_grade_rad_s_per_percent: -k.e_rad_s2_per_percent / k.a_per_s,
        validity_filling: validity,
        tolerance,
    })
}

/// The largest interval of p around p_N (in [0, 1], steps of 0.001) in which the linear model's
/// steady speed `ω_N − (b/a)·(p − p_N)` is within `tol` (relative) of the nonlinear one.
pub fn validity_interval(plant: &OneState, k: &Coefficients, w_n: f64, p_n: f64, g_n: f64, tol: f64) -> [f64; 2] {
    let ok = |p: f64| {
        let lin = w_n - k.b_rad_s2 / k.a_per_s * (p - p_n);
        match plant.steady_speed(p, g_n, 20.0 * w_n) {
            Some(nl) => (lin - nl).abs() <= tol * nl,
            None => false,
        }
    };
    let step = 0.001;
    let mut lo = p_n;
    while lo - step >= -1e-12 && ok((lo - step).max(0.0)) {
        lo = (lo - step).max(0.0);
        if lo == 0.0 {
            break;
        }
    }
    let mut hi = p_n;
    while hi + step <= 1.0 + 1e-12 && ok((hi + step).min(1.0)) {
        hi = (hi + step).min(1.0);
        if hi == 1.0 {
            break;
        }
    }
    [lo, hi]
}

/// The paper's eight models: both brakes × p_N ∈ {0.25, 0.5, 0.75, 1}.
pub fn paper_set(base: &OneState, tolerance: f64) -> Vec<NominalModel> {
    let brakes =
        [crate::scenario::Scenario::default().retarder, crate::scenario::Scenario::default().retarder.paper_small()];
    brakes
        .iter()
        .flat_map(|b| [0.25, 0.5, 0.75, 1.0].into_iter().filter_map(move |p| nominal_model(base, b, p, tolerance)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant(load: RollingLoad) -> OneState {
        OneState {
            vehicle: VehicleParams {
                rolling_load: load,
                rolling_c2_s2_m2: 3e-6,
                ..crate::scenario::Scenario::default().vehicle
            },
            ambient: Ambient { wind_speed_m_s: 2.0, ..crate::scenario::Scenario::default().ambient },
            retarder: crate::scenario::Scenario::default().retarder,
            gear: 4,
        }
    }

    #[test]
    fn analytic_jacobian_matches_central_differences() {
        for load in [RollingLoad::AllWheels, RollingLoad::DrivenAxle] {
            let pl = plant(load);
            for &(w, p, g) in &[(25.7, 0.53, -1.2), (67.8, 1.0, -6.0), (40.0, 0.25, -3.0), (90.0, 0.75, 2.0)] {
                let (a, n) = (pl.analytic(w, p, g), pl.numerical(w, p, g));
                for (x, y, what) in [
                    (a.a_per_s, n.a_per_s, "a"),
                    (a.b_rad_s2, n.b_rad_s2, "b"),
                    (a.e_rad_s2_per_percent, n.e_rad_s2_per_percent, "e"),
                ] {
                    assert!((x - y).abs() <= 1e-6 * y.abs(), "{load:?} {what} at ({w}, {p}, {g}): {x} vs {y}");
                }
            }
        }
    }

    #[test]
    fn validity_contains_p_n_and_shrinks_with_the_tolerance() {
        let pl = plant(RollingLoad::AllWheels);
        let b = crate::scenario::Scenario::default().retarder;
        for p_n in [0.25, 0.5, 0.75] {
            let wide = nominal_model(&pl, &b, p_n, 0.05).unwrap();
            let narrow = nominal_model(&pl, &b, p_n, 0.01).unwrap();
            let [lo, hi] = wide.validity_filling;
            assert!(lo <= p_n && p_n <= hi);
            let [nlo, nhi] = narrow.validity_filling;
            assert!(
                nlo >= lo && nhi <= hi && (nhi - nlo) < (hi - lo),
                "{:?} vs {:?}",
                narrow.validity_filling,
                wide.validity_filling
            );
        }
    }
}

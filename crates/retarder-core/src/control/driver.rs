//! The driver's service brakes (docs/physics.md §6, beyond the paper).
//!
//! When the speed exceeds the target by more than a margin, the driver applies the friction
//! brakes with a sampled PI on the excess:
//!
//! ```text
//! e_k = v − (v_target + margin)
//! F_k = clamp(K_p·e_k + I_k, 0, F_max),    I_{k+1} = clamp(I_k + K_i·T_s·e_k, 0, F_max)
//! ```
//! The integral is clamped to `[0, F_max]` (it winds down below the threshold, so the driver
//! lets go). The target is `driver.target_speed_m_s`, or in constant-speed mode the set speed;
//! without a target the driver does not brake.

use serde::Serialize;

/// Service-brake driver parameters (`driver.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriverParams {
    /// Whether the driver uses the service brakes at all (`driver.service_brakes`).
    pub service_brakes: bool,
    /// Speed the driver keeps [m/s] (`driver.target_speed_m_s`); `None`: the control unit's
    /// set speed in constant-speed mode, else no service braking.
    pub target_speed_m_s: Option<f64>,
    /// Excess over the target before braking [m/s] (`driver.service_brake_margin_m_s`, 2 km/h).
    pub margin_m_s: f64,
    /// Proportional gain [N/(m/s)] (`driver.kp_n_s_m`).
    pub kp_n_s_m: f64,
    /// Integral gain [N/m] (`driver.ki_n_m`).
    pub ki_n_m: f64,
    /// Largest service-brake force [N] (`driver.max_force_n`).
    pub max_force_n: f64,
    /// Sample time [s] (`driver.sample_time_s`).
    pub sample_time_s: f64,
}

/// The driver's discrete state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driver {
    /// Parameters.
    pub params: DriverParams,
    /// Speed threshold above which the driver brakes [m/s].
    pub threshold_m_s: f64,
    /// Integral term [N].
    pub integral_n: f64,
}

impl Driver {
    /// The driver of a run, if it brakes at all (needs a target speed).
    pub fn new(params: DriverParams, set_speed_m_s: Option<f64>) -> Option<Self> {
        if !params.service_brakes {
            return None;
        }
        let target = params.target_speed_m_s.or(set_speed_m_s)?;
        Some(Self { params, threshold_m_s: target + params.margin_m_s, integral_n: 0.0 })
    }

    /// One sample at speed `v` → service-brake force [N].
    pub fn update(&mut self, v: f64) -> f64 {
        let p = &self.params;
        let e = v - self.threshold_m_s;
        self.integral_n = (self.integral_n + p.ki_n_m * p.sample_time_s * e).clamp(0.0, p.max_force_n);
        (p.kp_n_s_m * e + self.integral_n).clamp(0.0, p.max_force_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::KMH;

    #[test]
    fn brakes_only_above_the_threshold() {
        let veh = crate::scenario::Scenario::default().vehicle;
        let mut d = Driver::new(crate::scenario::Scenario::default().driver, Some(10.0)).unwrap();
        assert_eq!(d.update(10.5), 0.0);
        let f = d.update(10.0 + 2.0 * KMH + 0.1);
        // K_p·0.1 + K_i·T_s·0.1 = 0.05·M + 0.0005·M.
        assert!((f - 0.0505 * veh.equivalent_mass()).abs() < 1e-6, "{f}");
        assert!(Driver::new(crate::scenario::Scenario::default().driver, None).is_none());
    }
}

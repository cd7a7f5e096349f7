//! The constant-speed PID of the control unit (MODEL.md §6; paper §2 Fig 2.8).
//!
//! Sampled every `T_s`, on the speed error `e = v − v_set` (positive when too fast: more
//! braking), output the demand `u ∈ [0, u_max]`, held between samples (zero-order hold):
//!
//! ```text
//! u_k = K_p·e_k + I_k + K_d·(e_k − e_{k−1})/T_s            (derivative on the error)
//! I_{k+1} = I_k + K_i·T_s·e_k     only if u_k is not saturated in the direction of e_k
//! ```
//! Anti-windup is conditional integration (clamping): the integral stops growing while the
//! output is saturated and the error would push it further, so the loop recovers without
//! overshoot when the slope eases. The integral is also kept within `[0, u_max]`.
//!
//! Units: `K_p` [1/(m/s)], `K_i` [1/m], `K_d` [s/m]; the demand is dimensionless.

use serde::Serialize;

/// PID gains and sample time (`control.pid.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PidParams {
    /// Proportional gain K_p [1/(m/s)] (`control.pid.kp`).
    pub kp: f64,
    /// Integral gain K_i [1/m] (`control.pid.ki`).
    pub ki: f64,
    /// Derivative gain K_d [s/m] (`control.pid.kd`).
    pub kd: f64,
    /// Sample time T_s [s] (`control.pid.sample_time_s`).
    pub sample_time_s: f64,
}

impl Default for PidParams {
    /// Gains for the paper bus (see `docs/control.md`): the speed loop is nearly an
    /// integrator, `δv̇ ≈ b·δu` with `b = −∂F/∂p / M ≈ −0.038 m/s²` at 50 km/h with the
    /// 0.32 m brake (i_fd = 1). SIMC for an integrating plant with closed-loop time constant
    /// τ_c = 8 s: `K_p = 1/(|b|·τ_c) ≈ 3.3`, `T_i = 4·τ_c = 32 s`, `K_i = K_p/T_i ≈ 0.1`;
    /// no derivative action (speed measurements are noisy on a real bus).
    fn default() -> Self {
        Self {
            kp: 3.0,
            ki: 0.1,
            kd: 0.0,
            sample_time_s: 0.1,
        }
    }
}

/// The PID's discrete state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// Gains.
    pub params: PidParams,
    /// Integral term I_k [-].
    pub integral: f64,
    /// Previous error e_{k−1} [m/s] (None before the first sample).
    pub last_error: Option<f64>,
}

impl Pid {
    /// A PID with zero integral.
    pub fn new(params: PidParams) -> Self {
        Self {
            params,
            integral: 0.0,
            last_error: None,
        }
    }

    /// One sample: error `e` [m/s], output limit `u_max` → demand in [0, u_max].
    pub fn update(&mut self, error: f64, u_max: f64) -> f64 {
        let p = &self.params;
        let de = self
            .last_error
            .map_or(0.0, |e0| (error - e0) / p.sample_time_s);
        self.last_error = Some(error);
        let raw = p.kp * error + self.integral + p.kd * de;
        let u = raw.clamp(0.0, u_max);
        let saturated_high = raw >= u_max && error > 0.0;
        let saturated_low = raw <= 0.0 && error < 0.0;
        if !(saturated_high || saturated_low) {
            self.integral = (self.integral + p.ki * p.sample_time_s * error).clamp(0.0, u_max);
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_stops_while_saturated() {
        let mut pid = Pid::new(PidParams {
            kp: 1.0,
            ki: 1.0,
            kd: 0.0,
            sample_time_s: 0.1,
        });
        for _ in 0..100 {
            assert_eq!(pid.update(5.0, 1.0), 1.0);
        }
        // Saturated from the first sample (kp·e = 5 > 1): the integral never grew.
        assert_eq!(pid.integral, 0.0);
        // Unsaturated: I grows by ki·Ts·e per sample.
        let mut pid = Pid::new(PidParams {
            kp: 0.1,
            ki: 1.0,
            kd: 0.0,
            sample_time_s: 0.1,
        });
        pid.update(0.5, 1.0);
        assert!((pid.integral - 0.05).abs() < 1e-15);
    }
}

//! The constant-speed PID of the control unit (docs/physics.md §6; paper §2 Fig 2.8).
//!
//! Sampled every `T_s`, on the speed error `e = v − v_set` (positive when too fast: more
//! braking), output the demand `u ∈ [0, u_max]`, held between samples (zero-order hold):
//!
//! ```text
//! u_k = K_p·e_k + I_k + K_d·(e_k − e_{k−1})/T_s            (derivative on the error)
//! I_{k+1} = I_k + K_i·T_s·e_k     only if u_k is not saturated in the direction of e_k
//! ```
//! The output's ceiling `u_max` is the control unit's `f(T)·i_full(ω)/i_max` (the torque limit
//! and the derating, docs/control.md). Anti-windup against it (`control.pid.anti_windup`):
//!
//! - **conditional** (the default; clamping): the integral stops growing while the output is
//!   saturated and the error would push it further, and is kept within `[0, u_max]`, so the
//!   loop recovers without overshoot when the slope eases;
//! - **back-calculation** (Åström and Hägglund's tracking): the integral is pulled towards the
//!   value that puts the output on its limit, with the tracking time T_t
//!   (`control.pid.tracking_time_s`, default T_i = K_p/K_i), discretised exactly so that any
//!   T_t > 0 is stable:
//!   `I_{k+1} = I_k + K_i·T_s·e_k + (1 − exp(−T_s/T_t))·(u_k − ũ_k)`, ũ_k the unsaturated output;
//!   held at a limit, `I → u_max − K_p·e + K_i·T_s·e/(1 − exp(−T_s/T_t))`;
//! - **none**: `I_{k+1} = I_k + K_i·T_s·e_k` always (the integral winds up; for comparison).
//!
//! With a dead band δ (`control.pid.dead_band_m_s`) the error is `e_δ = sign(e)·max(|e| − δ, 0)`
//! in all three terms: within ±δ of the set speed the output holds at the integral.
//!
//! Units: `K_p` [1/(m/s)], `K_i` [1/m], `K_d` [s/m]; the demand is dimensionless.

use crate::retarder::RetarderParams;
use crate::vehicle::VehicleParams;
use serde::Serialize;

/// Default closed-loop time constant of the SIMC rule [s] (`control.pid.closed_loop_time_constant_s`).
pub const DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S: f64 = 3.0;

/// Default sample time of the control unit [s] (`control.pid.sample_time_s`).
pub const DEFAULT_SAMPLE_TIME_S: f64 = 0.1;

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
    /// The closed-loop time constant τ_c the default gains are tuned for [s]
    /// (`control.pid.closed_loop_time_constant_s`; no effect on gains that are given).
    pub closed_loop_time_constant_s: f64,
    /// Dead band δ on the speed error [m/s] (`control.pid.dead_band_m_s`): the PID acts on
    /// `e_δ = sign(e)·max(|e| − δ, 0)`, so within ±δ of the set speed its output holds.
    pub dead_band_m_s: f64,
    /// Anti-windup against the output's ceiling (`control.pid.anti_windup`).
    pub anti_windup: AntiWindup,
}

/// How the integral is kept from winding up against the output's limits (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AntiWindup {
    /// Conditional integration, the integral within `[0, u_max]`.
    Conditional,
    /// Back-calculation with tracking time T_t [s] (`control.pid.tracking_time_s`).
    BackCalculation {
        /// Tracking time T_t [s].
        tracking_time_s: f64,
    },
    /// None: the integral sums every error.
    None,
}

impl PidParams {
    /// Gains with the defaults of the rest: τ_c 3 s, no dead band, conditional anti-windup.
    pub fn with_gains(kp: f64, ki: f64, kd: f64, sample_time_s: f64) -> Self {
        Self {
            kp,
            ki,
            kd,
            sample_time_s,
            closed_loop_time_constant_s: DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S,
            dead_band_m_s: 0.0,
            anti_windup: AntiWindup::Conditional,
        }
    }

    /// Default gains by the SIMC rule (Skogestad 2003) for the speed loop at `v_set`.
    ///
    /// Near a steady descent the speed loop is nearly an integrator: the plant's own time
    /// constant `M/(∂F/∂v)` is minutes, the loop's is seconds. Its gain is the braking force
    /// per unit demand over the equivalent mass:
    ///
    /// ```text
    /// b = i_fd·(∂T_ret/∂p)/(η_fd·r·M),   ∂T_ret/∂p = λ'(p)·ρ·D⁵·ω_set²,   ω_set = i_fd·v_set/r
    /// K_p = 1/(b·τ_c),   T_i = 4·τ_c,   K_i = K_p/T_i,   K_d = 0
    /// ```
    /// (SIMC for an integrating process with no delay; `λ'` taken at p = 0.5.) For the paper
    /// bus at 50 km/h with the 0.32 m brake: b = 0.0379 m/s² and, with the default
    /// τ_c = 3 s (three times the paper's 1 s brake response, which this level does not
    /// model), K_p = 8.79 /(m/s), K_i = 0.732 /m. No derivative action: measured speed is noisy.
    pub fn simc(veh: &VehicleParams, ret: &RetarderParams, v_set: f64, tau_c: f64, sample_time_s: f64) -> Self {
        let omega = veh.propshaft_speed(v_set);
        let dt_dp = ret.lambda.dlambda_dp(0.5) * ret.torque_scale() * omega * omega;
        let b =
            veh.final_drive_ratio * dt_dp / (veh.final_drive_efficiency * veh.wheel_radius_m * veh.equivalent_mass());
        let kp = if b > 0.0 { 1.0 / (b * tau_c) } else { 0.0 };
        Self { closed_loop_time_constant_s: tau_c, ..Self::with_gains(kp, kp / (4.0 * tau_c), 0.0, sample_time_s) }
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
    /// Whether the last sample asked for more than a limit below full demand (`raw > u_max`,
    /// `u_max < 1`): the torque limit or the derating cut the demand.
    pub limited: bool,
}

impl Pid {
    /// A PID with zero integral.
    pub fn new(params: PidParams) -> Self {
        Self { params, integral: 0.0, last_error: None, limited: false }
    }

    /// One sample: error `e` [m/s], output limit `u_max` → demand in [0, u_max].
    pub fn update(&mut self, error: f64, u_max: f64) -> f64 {
        self.update_with_feedforward(error, 0.0, u_max)
    }

    /// One sample with a feedforward `u_ff` added to the output: `u = u_ff + K_p·e + I + K_d·ė`
    /// in [0, u_max]; the conditional anti-windup keeps `u_ff + I` within `[0, u_max]` (the
    /// integral becomes the correction of the feedforward, of either sign). `u_ff = 0` is
    /// [`Self::update`], bit for bit.
    pub fn update_with_feedforward(&mut self, error: f64, u_ff: f64, u_max: f64) -> f64 {
        let p = &self.params;
        // The dead band: the error past ±δ (continuous at the band's edges).
        let error =
            if p.dead_band_m_s > 0.0 { error.signum() * (error.abs() - p.dead_band_m_s).max(0.0) } else { error };
        let de = self.last_error.map_or(0.0, |e0| (error - e0) / p.sample_time_s);
        self.last_error = Some(error);
        let raw = u_ff + (p.kp * error + self.integral + p.kd * de);
        let u = raw.clamp(0.0, u_max);
        self.limited = raw > u_max && u_max < 1.0;
        let step = p.ki * p.sample_time_s * error;
        match p.anti_windup {
            AntiWindup::Conditional => {
                let saturated_high = raw >= u_max && error > 0.0;
                let saturated_low = raw <= 0.0 && error < 0.0;
                if !(saturated_high || saturated_low) {
                    self.integral = (self.integral + step).clamp(-u_ff, u_max - u_ff);
                }
            }
            AntiWindup::BackCalculation { tracking_time_s } => {
                let pull = -(-p.sample_time_s / tracking_time_s).exp_m1();
                self.integral += step + pull * (u - raw);
            }
            AntiWindup::None => self.integral += step,
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simc_gains_of_the_paper_bus() {
        // b = 0.28·850·0.32⁵·(13.889/0.54)²/(0.54·(25650 + 40/0.54²)) = 0.03794 m/s²;
        // τ_c = 3 s: K_p = 1/(0.03794·3) = 8.786, K_i = K_p/12 = 0.7322.
        let p = PidParams::simc(
            &crate::scenario::Scenario::default().vehicle,
            &crate::scenario::Scenario::default().retarder,
            50.0 / 3.6,
            3.0,
            0.1,
        );
        assert!((p.kp - 8.786).abs() < 0.01, "kp {}", p.kp);
        assert!((p.ki - 0.7322).abs() < 0.001, "ki {}", p.ki);
    }

    #[test]
    fn integral_stops_while_saturated() {
        let mut pid = Pid::new(PidParams::with_gains(1.0, 1.0, 0.0, 0.1));
        for _ in 0..100 {
            assert_eq!(pid.update(5.0, 1.0), 1.0);
        }
        // Saturated from the first sample (kp·e = 5 > 1): the integral never grew.
        assert_eq!(pid.integral, 0.0);
        // Unsaturated: I grows by ki·Ts·e per sample.
        let mut pid = Pid::new(PidParams::with_gains(0.1, 1.0, 0.0, 0.1));
        pid.update(0.5, 1.0);
        assert!((pid.integral - 0.05).abs() < 1e-15);
    }

    #[test]
    fn the_dead_band_holds_the_output_inside_and_shifts_the_error_outside() {
        let params = PidParams { dead_band_m_s: 0.1, ..PidParams::with_gains(2.0, 0.5, 0.0, 0.1) };
        let mut pid = Pid::new(params);
        pid.integral = 0.3;
        // Inside ±0.1 m/s: u = I, and I does not move.
        for e in [0.09, -0.05, 0.0, 0.1] {
            assert_eq!(pid.update(e, 1.0), 0.3, "e = {e}");
            assert_eq!(pid.integral, 0.3);
        }
        // Outside: e_δ = 0.15 − 0.1 = 0.05: u = 2·0.05 + 0.3 = 0.4, I += 0.5·0.1·0.05.
        assert!((pid.update(0.15, 1.0) - 0.4).abs() < 1e-12);
        assert!((pid.integral - 0.3025).abs() < 1e-12);
        assert!((pid.update(-0.2, 1.0) - (2.0 * -0.1 + 0.3025)).abs() < 1e-12);
    }

    /// With a feedforward u_ff the output is u_ff + K_p·e + I, and the conditional
    /// anti-windup keeps u_ff + I in [0, u_max]: the integral may go negative, down to −u_ff
    /// (a feedforward that asks too much), and stops at u_max − u_ff.
    #[test]
    fn a_feedforward_adds_to_the_output_and_bounds_the_integral() {
        let mut pid = Pid::new(PidParams::with_gains(0.5, 1.0, 0.0, 0.1));
        // e = 0.2: u = 0.3 + 0.1 + 0 = 0.4; I += 1·0.1·0.2 = 0.02.
        assert!((pid.update_with_feedforward(0.2, 0.3, 1.0) - 0.4).abs() < 1e-15);
        assert!((pid.integral - 0.02).abs() < 1e-15);
        // Integral action alone (K_p = 0), too slow for 100 samples (e = −1): I falls by 0.1 a
        // sample and is clamped at −u_ff = −0.3, where the output u_ff + I is 0.
        let mut pid = Pid::new(PidParams::with_gains(0.0, 1.0, 0.0, 0.1));
        for _ in 0..100 {
            assert!(pid.update_with_feedforward(-1.0, 0.3, 1.0) >= 0.0);
        }
        assert!((pid.integral + 0.3).abs() < 1e-12, "{}", pid.integral);
        assert!(pid.update_with_feedforward(0.0, 0.3, 1.0).abs() < 1e-12);
        // Held on the ceiling u_max = 0.5 with e = 1: I ends at u_max − u_ff = 0.2.
        let mut pid = Pid::new(PidParams::with_gains(0.0, 1.0, 0.0, 0.1));
        for _ in 0..100 {
            pid.update_with_feedforward(1.0, 0.3, 0.5);
        }
        assert!((pid.integral - 0.2).abs() < 1e-12, "{}", pid.integral);
        // No feedforward: update itself.
        let (mut a, mut b) = (Pid::new(pid.params), Pid::new(pid.params));
        for e in [0.3, -0.1, 0.05, 2.0, -3.0] {
            assert_eq!(a.update(e, 0.7), b.update_with_feedforward(e, 0.0, 0.7));
            assert_eq!(a.integral, b.integral);
        }
    }

    #[test]
    fn the_three_anti_windups_against_a_held_limit() {
        // K_p = 0.5, K_i = 1, T_s = 0.1, e = 1 held with u_max = 0.6 for 200 samples, then
        // e = −0.2 (the slope eases).
        let run = |aw: AntiWindup| {
            let mut pid = Pid::new(PidParams { anti_windup: aw, ..PidParams::with_gains(0.5, 1.0, 0.0, 0.1) });
            // The first sample: u = K_p·e + 0 = 0.5, below the limit; then on it.
            for k in 0..200 {
                assert_eq!(pid.update(1.0, 0.6), if k == 0 { 0.5 } else { 0.6 });
            }
            let held = pid.integral;
            (held, pid.update(-0.2, 0.6))
        };
        // Conditional: I grows by 0.1 a sample until u = 0.5 + I reaches 0.6 (I = 0.1 after
        // one sample), then stops: I = 0.1; at e = −0.2, u = −0.1 + 0.1 = 0.
        let (i, u) = run(AntiWindup::Conditional);
        assert!((i - 0.1).abs() < 1e-12 && u.abs() < 1e-12, "{i} {u}");
        // None: I = 200·0.1 = 20; at e = −0.2 the output stays on its limit.
        let (i, u) = run(AntiWindup::None);
        assert!((i - 20.0).abs() < 1e-9 && u == 0.6, "{i} {u}");
        // Back-calculation, T_t = 1 s: a = 1 − e^(−0.1) = 0.095163; the fixed point of
        // I ← I + 0.1 + a·(0.6 − 0.5 − I) is I* = 0.1 + 0.1/a = 1.150833 (reached to 1e-9 after
        // 200 samples: (1 − a)^200 = 2e-9); at e = −0.2: u = min(−0.1 + 1.1508, 0.6) = 0.6 still.
        let (i, u) = run(AntiWindup::BackCalculation { tracking_time_s: 1.0 });
        let a = 1.0 - (-0.1f64).exp();
        assert!((i - (0.1 + 0.1 / a)).abs() < 1e-8 && u == 0.6, "{i} {u}");
    }
}

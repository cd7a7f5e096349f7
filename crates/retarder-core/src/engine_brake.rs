//! The **engine brake**: an exhaust flap, or a compression-release brake with its flap
//! (docs/brakes.md). It brakes the crankshaft, so it acts on the driveline through the
//! engaged gear and stops braking in neutral:
//!
//! ```text
//! n_e   = G·ω_p·60/(2π)                       engine speed [rpm], G the gear's ratio
//! T_c   = r·T_eb(n_e)                          braking torque at the crank [N m]
//! T_P   = G·T_c                                at the propeller shaft (0 in neutral)
//! τ·dr/dt = e − r                              r the response, e the commanded stage's fraction
//! Q_cool = φ·T_P·ω_p                           the share φ of its power that heats the coolant
//! ```
//! `T_eb(n)` is the full-stage torque table, linear between its points and constant beyond
//! its ends; a stage is a fraction of it (`engine_brake.stages`, the flap alone and the flap
//! with the compression release, say). The rest of its power, `(1 − φ)·T_P·ω_p`, leaves with
//! the exhaust. The gearbox's own loss is in the engine drag (eq 12), not here.

use crate::constants::RPM_PER_RAD_S;
use crate::real::{interp_of, Real};
use serde::Serialize;

/// Which engine brake is fitted (`engine_brake.kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EngineBrakeKind {
    /// None: the engine only drags (eq 12).
    #[default]
    None,
    /// An exhaust flap: back pressure on the exhaust strokes.
    ExhaustFlap,
    /// A compression-release brake (with its exhaust flap): the exhaust valves open near top
    /// dead centre, so the compression work is not given back.
    CompressionRelease,
}

/// The engine brake's parameters (`engine_brake.*`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineBrakeParams {
    /// Which brake (`engine_brake.kind`).
    pub kind: EngineBrakeKind,
    /// Engine speeds of the torque table, strictly increasing [rpm] (`engine_brake.speed_rpm`).
    pub speed_rpm: Vec<f64>,
    /// Braking torque at the crank at full stage at each speed, ≥ 0 [N m] (`engine_brake.torque_nm`).
    pub torque_nm: Vec<f64>,
    /// Each stage's fraction of the full-stage torque, strictly increasing, the last 1 [-]
    /// (`engine_brake.stages`).
    pub stages: Vec<f64>,
    /// Time constant of its response τ [s] (`engine_brake.time_constant_s`).
    pub time_constant_s: f64,
    /// Share φ of its braking power that heats the coolant [-] (`engine_brake.coolant_heat_share`).
    pub coolant_heat_share: f64,
}

impl EngineBrakeParams {
    /// Whether an engine brake is fitted.
    pub fn fitted(&self) -> bool {
        self.kind != EngineBrakeKind::None
    }

    /// Full-stage braking torque at the crank `T_eb(n)` at engine speed `rpm` [N m].
    pub fn crank_torque(&self, rpm: f64) -> f64 {
        interp_of(&self.speed_rpm, &self.torque_nm, rpm)
    }

    /// Full-stage braking torque at the propeller shaft `G·T_eb(G·ω_p)` with gear ratio
    /// `ratio` (0: neutral) at propshaft speed `omega_p` [N m]: what it can brake now.
    pub fn capacity(&self, ratio: f64, omega_p: f64) -> f64 {
        if !self.fitted() || ratio <= 0.0 || omega_p <= 0.0 {
            return 0.0;
        }
        ratio * self.crank_torque(ratio * omega_p * RPM_PER_RAD_S)
    }

    /// `(T_c, n_e)` for any number type: the full-stage crank torque [N m] and the engine
    /// speed [rpm] with gear ratio `ratio` at propshaft speed `omega_p` (zero in neutral or
    /// turning backwards).
    pub fn crank_torque_of<D: Real>(&self, ratio: f64, omega_p: D) -> (D, D) {
        if ratio <= 0.0 {
            return (D::from(0.0), D::from(0.0));
        }
        let rpm = omega_p * (ratio * RPM_PER_RAD_S);
        let t = if rpm.re() <= 0.0 { D::from(0.0) } else { interp_of(&self.speed_rpm, &self.torque_nm, rpm) };
        (t, rpm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mx13() -> EngineBrakeParams {
        EngineBrakeParams {
            kind: EngineBrakeKind::CompressionRelease,
            speed_rpm: vec![1000.0, 2000.0],
            torque_nm: vec![1000.0, 1500.0],
            stages: vec![0.5, 1.0],
            time_constant_s: 0.2,
            coolant_heat_share: 0.2,
        }
    }

    #[test]
    fn brakes_through_the_gear_and_not_in_neutral() {
        let p = mx13();
        // G = 2, ω_p = 1500/(2·9.5493) rad/s → n_e = 1500 rpm, T_eb = 1250 N m, T_P = 2500 N m.
        let w = 1500.0 / (2.0 * RPM_PER_RAD_S);
        assert!((p.capacity(2.0, w) - 2500.0).abs() < 1e-9);
        assert_eq!(p.capacity(0.0, w), 0.0);
        // Beyond the table: its end value (2600 rpm → 1500 N m).
        assert!((p.crank_torque(2600.0) - 1500.0).abs() < 1e-12);
    }
}

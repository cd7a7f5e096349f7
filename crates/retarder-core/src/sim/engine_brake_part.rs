//! The engine brake (crate::engine_brake) as a part of the full level's driveline: its
//! response as a named state, its work, coolant heat and exhaust heat as integrals
//! (docs/brakes.md).

use super::part::{Audit, DrivelinePart, Evaluation, Load, Port};
use crate::engine_brake::EngineBrakeParams;
use crate::real::Real;
use std::fmt::Debug;
use std::sync::Arc;

crate::named_state! {
    /// The engine brake's response.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct EngineBrakeState<T> {
        /// Response r: the fraction of the full-stage torque it brakes with now [-].
        pub response: T,
    }
}

crate::named_state! {
    /// The engine brake's energy audit [J].
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    pub struct EngineBrakeIntegrals<T> {
        /// Work taken from the driveline, ∫ T_P·ω_p dt.
        pub energy_j: T,
        /// Heat into the coolant, ∫ φ·T_P·ω_p dt.
        pub coolant_heat_j: T,
        /// Heat out with the exhaust, ∫ (1 − φ)·T_P·ω_p dt.
        pub exhaust_heat_j: T,
    }
}

/// The engine brake composed into the full level (a [`DrivelinePart`]): its command is the
/// control unit's engine-brake fraction, [`Port::engine_brake_command`].
#[derive(Debug, Clone, PartialEq)]
pub struct EngineBrake {
    /// Its parameters.
    pub params: Arc<EngineBrakeParams>,
}

impl EngineBrake {
    /// The engine brake of `params` (`None` when none is fitted).
    pub fn of(params: &EngineBrakeParams) -> Option<Self> {
        params.fitted().then(|| Self { params: Arc::new(params.clone()) })
    }

    /// `(T_c, n_e)`: the crank torque [N m] with response `r` and the engine speed [rpm] at
    /// `port` (zero in neutral).
    fn at<D: Real>(&self, port: &Port<D>, r: D) -> (D, D) {
        let (full, rpm) = self.params.crank_torque_of(port.gear_ratio, port.propshaft_speed_rad_s);
        (full * r, rpm)
    }
}

impl DrivelinePart for EngineBrake {
    type State<T: Copy + Debug + PartialEq> = EngineBrakeState<T>;
    type Integrals<T: Copy + Debug + PartialEq> = EngineBrakeIntegrals<T>;
    const PREFIX: &'static str = "engine_brake_";

    fn initial_state(&self) -> EngineBrakeState<f64> {
        EngineBrakeState { response: 0.0 }
    }
    fn initial_integrals(&self) -> EngineBrakeIntegrals<f64> {
        EngineBrakeIntegrals::default()
    }
    fn atol_scale(&self) -> EngineBrakeState<f64> {
        // The response is a fraction: 1e-3 of it is 1.5 N m at the crank of a 1500 N m brake.
        EngineBrakeState { response: 1e-3 }
    }
    fn evaluate<D: Real>(
        &self,
        port: &Port<D>,
        st: &EngineBrakeState<D>,
    ) -> Evaluation<D, EngineBrakeState<D>, EngineBrakeIntegrals<D>> {
        let p = &self.params;
        let (crank, _) = self.at(port, st.response);
        let torque = crank * port.gear_ratio;
        let power = torque * port.propshaft_speed_rad_s;
        let to_coolant = power * p.coolant_heat_share;
        let tau = p.time_constant_s.max(1e-6);
        Evaluation {
            load: Load { propshaft_torque_nm: torque, coolant_heat_w: to_coolant },
            rate: EngineBrakeState { response: (D::from(port.engine_brake_command) - st.response) * (1.0 / tau) },
            integral_rate: EngineBrakeIntegrals {
                energy_j: power,
                coolant_heat_j: to_coolant,
                exhaust_heat_j: power - to_coolant,
            },
        }
    }
    fn audit(&self, i: &EngineBrakeIntegrals<f64>) -> Audit {
        Audit { shaft_work_j: i.energy_j, coolant_heat_j: i.coolant_heat_j }
    }
    fn capacity(&self, port: &Port<f64>) -> f64 {
        self.params.capacity(port.gear_ratio, port.propshaft_speed_rad_s)
    }
    fn columns() -> Vec<String> {
        ["engine_brake_crank_torque_nm", "engine_brake_command"].map(String::from).to_vec()
    }
    fn row(&self, port: &Port<f64>, st: &EngineBrakeState<f64>, _int: &EngineBrakeIntegrals<f64>, out: &mut Vec<f64>) {
        let (crank, _) = self.at(port, st.response);
        out.extend_from_slice(&[crank, port.engine_brake_command]);
    }
}

//! The retarder's oil (crate::thermal::retarder_oil) as a part of the full level: its
//! temperature as a named state, the retarder's heat into it and the exchanger's out of it as
//! integrals; it takes the retarder's heat from the level (docs/brakes.md).

use super::part::{Audit, DrivelinePart, Evaluation, Load, Port};
use crate::real::Real;
use crate::thermal::{RetarderOilParams, ZERO_C_K};
use std::fmt::Debug;

crate::named_state! {
    /// The retarder's oil.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct OilState<T> {
        /// Oil temperature T_oil [K].
        pub temperature_k: T,
    }
}

crate::named_state! {
    /// The oil's heat audit [J].
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    pub struct OilIntegrals<T> {
        /// The retarder's braking heat into the oil, ∫ P_ret dt.
        pub retarder_heat_j: T,
        /// Heat the exchanger passed to the coolant, ∫ Q_hx dt.
        pub exchanger_heat_j: T,
    }
}

/// The retarder's oil lump composed into the full level (a [`DrivelinePart`] that carries
/// heat and brakes nothing): `C_oil·dT_oil/dt = P_ret − UA_hx·(T_oil − T_cool)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetarderOil {
    /// Its parameters.
    pub params: RetarderOilParams,
}

impl RetarderOil {
    /// The oil lump of `params` (`None` when the oil is no lump of its own).
    pub fn of(params: &RetarderOilParams) -> Option<Self> {
        params.lumped.then_some(Self { params: *params })
    }
}

impl DrivelinePart for RetarderOil {
    type State<T: Copy + Debug + PartialEq> = OilState<T>;
    type Integrals<T: Copy + Debug + PartialEq> = OilIntegrals<T>;
    const PREFIX: &'static str = "retarder_oil_";
    const BRAKES: bool = false;
    const TAKES_RETARDER_HEAT: bool = true;

    fn initial_state(&self) -> OilState<f64> {
        OilState { temperature_k: self.params.initial_temperature_c + ZERO_C_K }
    }
    fn initial_integrals(&self) -> OilIntegrals<f64> {
        OilIntegrals::default()
    }
    fn atol_scale(&self) -> OilState<f64> {
        OilState { temperature_k: 1.0 }
    }
    fn evaluate<D: Real>(&self, port: &Port<D>, st: &OilState<D>) -> Evaluation<D, OilState<D>, OilIntegrals<D>> {
        let p = &self.params;
        let q_hx = p.exchanger_heat(st.temperature_k, port.coolant_temperature_k);
        Evaluation {
            load: Load { propshaft_torque_nm: D::from(0.0), coolant_heat_w: q_hx },
            rate: OilState { temperature_k: (port.retarder_power_w - q_hx) * (1.0 / p.heat_capacity_j_k) },
            integral_rate: OilIntegrals { retarder_heat_j: port.retarder_power_w, exchanger_heat_j: q_hx },
        }
    }
    /// The oil takes no work from the shaft (the retarder's is the vehicle's `retarder_j`); it
    /// gives the coolant what the exchanger passed.
    fn audit(&self, i: &OilIntegrals<f64>) -> Audit {
        Audit { shaft_work_j: 0.0, coolant_heat_j: i.exchanger_heat_j }
    }
    fn oil_temperature_k(&self, st: &OilState<f64>) -> Option<f64> {
        Some(st.temperature_k)
    }
    fn columns() -> Vec<String> {
        ["retarder_oil_temperature_c", "oil_derate_factor"].map(String::from).to_vec()
    }
    fn row(&self, port: &Port<f64>, st: &OilState<f64>, _int: &OilIntegrals<f64>, out: &mut Vec<f64>) {
        out.extend_from_slice(&[st.temperature_k - ZERO_C_K, port.oil_derate_factor]);
    }
}

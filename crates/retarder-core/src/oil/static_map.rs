//! The actuator's static map (docs/physics.md §4–§5, §5a): coil current ↔ sump pressure ↔
//! filling ↔ torque at a rotor speed, with every rate at zero,
//!
//! ```text
//! p_y = K_fc·i/A_fb − Δp_d           the valve's regulation at the end of an apply (§4)
//! p   = static filling at p_y, ω     the circuit's balance dp/dt = 0 (§5)
//! T   = λ(p)·ρ·ω²·D⁵                 the torque law (§2)
//! ```
//! `Δp_d` is the regulator's droop ([`crate::pneumatics::ValveParams::apply_droop_pa`]): an
//! apply ends when the rising pressure has pushed the spool back to the supply port's edge
//! `x_o`, where the centring springs take `2k_s·x_o` of the coil's force and the friction,
//! sliding towards the centre, helps hold it open by `F_c` (none under a dither that keeps the
//! spool sliding): `Δp_d = (2k_s·x_o − F_c)/A_fb`. The static map is the apply's side of the
//! valve's band, where the control unit works when it brakes harder or holds.
//!
//! This is what the control unit knows of the actuator (it commands a current for a filling
//! or a torque) and what the brake's rating check and the retarding chart use. It holds only
//! the parameters these laws read: the valve's coil and feedback, the sump, the circuit and
//! the retarder.

use super::{CircuitParams, SumpParams};
use crate::retarder::RetarderParams;

/// The static map of one actuator and brake.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticMap {
    /// Coil force per current K_fc [N/A].
    pub coil_force_n_a: f64,
    /// Feedback area A_fb [m²] (0: a balanced valve, no pressure regulation).
    pub feedback_area_m2: f64,
    /// Supply gauge pressure P_s [Pa].
    pub supply_pressure_gauge_pa: f64,
    /// The largest current the control unit commands i_max [A].
    pub max_current_a: f64,
    /// The regulator's droop at the end of an apply Δp_d [Pa] (module docs; 0 for a balanced
    /// valve).
    pub droop_pa: f64,
    /// The sump.
    pub sump: SumpParams,
    /// The working circuit.
    pub circuit: CircuitParams,
    /// The retarder.
    pub retarder: RetarderParams,
}

impl StaticMap {
    /// The sump gauge pressure the valve regulates at current `i`, `max(K_fc·i/A_fb − Δp_d, 0)`
    /// [Pa] (a balanced valve: the supply's).
    pub fn sump_pressure_for_current(&self, i: f64) -> f64 {
        if self.feedback_area_m2 > 0.0 {
            (i * self.coil_force_n_a / self.feedback_area_m2 - self.droop_pa).max(0.0)
        } else {
            self.supply_pressure_gauge_pa
        }
    }

    /// The current that sets sump gauge pressure `p_y`, `(p_y + Δp_d)·A_fb/K_fc` [A] (0 for
    /// `p_y ≤ 0`: no current is needed to keep the sump at the atmosphere's); a balanced valve
    /// has no such relation and gets the full current.
    pub fn current_for_pressure(&self, p_y: f64) -> f64 {
        if self.feedback_area_m2 > 0.0 {
            if p_y <= 0.0 {
                return 0.0;
            }
            (p_y + self.droop_pa) * self.feedback_area_m2 / self.coil_force_n_a
        } else {
            self.max_current_a
        }
    }

    /// The filling the circuit holds at sump gauge pressure `p_y` and rotor speed `omega` [-].
    pub fn filling_at_pressure(&self, p_y: f64, omega: f64) -> f64 {
        let r = &self.retarder;
        self.circuit.static_filling(&self.sump, r.oil_density_kg_m3, r.rotor_diameter_m, p_y, omega)
    }

    /// The sump gauge pressure that holds filling `p` at `omega` [Pa].
    pub fn pressure_for_filling(&self, p: f64, omega: f64) -> f64 {
        let r = &self.retarder;
        self.circuit.static_sump_pressure(&self.sump, r.oil_density_kg_m3, r.rotor_diameter_m, p, omega)
    }

    /// The current for filling `p` at rotor speed `omega` [A].
    pub fn current_for_filling(&self, p: f64, omega: f64) -> f64 {
        self.current_for_pressure(self.pressure_for_filling(p, omega).max(0.0))
    }

    /// The current for `torque` at `omega`: λ → p → p_y → i. `None` if the torque needs more
    /// than the largest filling or is below the empty brake's.
    pub fn current_for_torque(&self, torque: f64, omega: f64) -> Option<f64> {
        let r = &self.retarder;
        let lambda = torque / (r.torque_scale() * omega * omega);
        let (l0, l1) = (r.lambda.lambda(0.0), r.lambda.lambda(self.circuit.max_filling(&self.sump)));
        if !(lambda.is_finite() && lambda >= l0 * (1.0 - 1e-9) && lambda <= l1 * (1.0 + 1e-9)) {
            return None;
        }
        Some(self.current_for_filling(r.lambda.filling_for_lambda(lambda), omega))
    }

    /// The current that gives the control unit's torque limit `min(T_max, P_max/ω)` at
    /// `omega`, at most i_max [A]: the ceiling of every command.
    pub fn full_current(&self, omega: f64) -> f64 {
        let i_max = self.max_current_a;
        let r = &self.retarder;
        let t_lim = r.torque_limit(omega);
        let w = omega.abs();
        if w <= 0.0 || !t_lim.is_finite() {
            return i_max;
        }
        let lambda = t_lim / (r.torque_scale() * w * w);
        if lambda <= r.lambda.lambda(0.0) {
            return 0.0; // the empty brake already brakes harder than the limit
        }
        match self.current_for_torque(t_lim, w) {
            Some(i) => i.min(i_max),
            None => i_max, // the limit needs more than the largest filling: no cap
        }
    }

    /// The sump gauge pressure at full current, `min(K_fc·i_max/A_fb − Δp_d, P_s)` [Pa].
    pub fn full_current_sump_pressure(&self) -> f64 {
        let regulated = if self.feedback_area_m2 > 0.0 {
            self.sump_pressure_for_current(self.max_current_a)
        } else {
            f64::INFINITY
        };
        regulated.min(self.supply_pressure_gauge_pa)
    }
}

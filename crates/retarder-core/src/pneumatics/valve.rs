//! The 3/3 proportional spool valve (docs/physics.md §4, paper eq 19).
//!
//! ```text
//! M_s·ẍ_s = F_c − 2·k_s·x_s − c_s·ẋ_s − F_f − A_fb·(P − p_atm),   F_c = K_fc·i_c        (19)
//! ```
//! `x_s > 0` opens supply → chamber, `x_s < 0` chamber → exhaust, both through the same
//! port geometry. `F_f` is Coulomb friction `F_coulomb·sign(ẋ)` with stiction: the spool
//! sticks while the other forces stay within ±F_coulomb (a Karnopp model whose switches are
//! solver events, see `sim::valve_level`). End stops at ±x_max stop the spool dead.
//!
//! **Decision (docs/physics.md §4):** the feedback area `A_fb` makes the valve a pressure regulator,
//! `P − p_atm ≈ K_fc·i/A_fb`; `A_fb = 0` is the paper's balanced flow valve.

use super::ports::PortGeometry;
use crate::real::Real;
use serde::Serialize;

/// Default coil rating [A]: twice the paper's working range of 0–1 A.
pub const DEFAULT_MAX_CURRENT_A: f64 = 2.0;

/// Valve parameters (`valve.*`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValveParams {
    /// Spool and armature mass M_s [kg] (`valve.spool_mass_kg`).
    pub spool_mass_kg: f64,
    /// Rate of each centring spring k_s [N/m]; the pair gives −2·k_s·x (`valve.spring_rate_n_m`).
    pub spring_rate_n_m: f64,
    /// Viscous friction c_s [N s/m] (`valve.viscous_friction_n_s_m`).
    pub viscous_friction_n_s_m: f64,
    /// Coulomb (and static) friction F_coulomb [N] (`valve.coulomb_friction_n`).
    pub coulomb_friction_n: f64,
    /// Coil force per current K_fc [N/A] (`valve.coil_force_n_a`).
    pub coil_force_n_a: f64,
    /// Coil time constant L/R [s]; 0 = ideal current source (`valve.coil_time_constant_s`).
    pub coil_time_constant_s: f64,
    /// The coil's rated current [A] (`valve.max_current_a`): no command may exceed it.
    pub max_current_a: f64,
    /// Spool diameter D_k [m] (`valve.spool_diameter_m`; informative).
    pub spool_diameter_m: f64,
    /// Port geometry and area law.
    pub ports: PortGeometry,
    /// Pressure-feedback area A_fb [m²] (`valve.feedback_area_m2`).
    pub feedback_area_m2: f64,
    /// End-stop position x_max [m] (`valve.max_stroke_m`, default p_w + R_h).
    pub max_stroke_m: f64,
    /// Discharge coefficient C_f [-] (`valve.discharge_coefficient`).
    pub discharge_coefficient: f64,
    /// Supply (reservoir) gauge pressure [Pa] (`valve.supply_pressure_gauge_pa`).
    pub supply_pressure_gauge_pa: f64,
    /// The coil driver's dither (`valve.dither_*`).
    pub dither: super::dither::Dither,
}

impl ValveParams {
    /// The dither's force amplitude at the spool, `F_d = K_fc·i_d/√(1 + (ω_d·τ_c)²)` [N]
    /// (pneumatics::dither).
    pub fn dither_force_n(&self) -> f64 {
        let d = &self.dither;
        self.coil_force_n_a * d.amplitude_a / (1.0 + (d.omega() * self.coil_time_constant_s).powi(2)).sqrt()
    }

    /// The spool's velocity amplitude under the dither [m/s]: the linear response of eq 19
    /// with the friction's first harmonic, an equivalent damping `4F_c/(π·V_d)` (its
    /// describing function), so that `V_d² ·X² + (c_s·V_d + a)² = F_d²` with
    /// `X = M_s·ω_d − 2k_s/ω_d`, `a = 4F_c/π`:
    /// `V_d = (−a·c_s + √(a²c_s² − (X² + c_s²)(a² − F_d²)))/(X² + c_s²)`; 0 when `F_d ≤ a`
    /// (the friction stops the spool within each period).
    pub fn dither_velocity_m_s(&self) -> f64 {
        let w = self.dither.omega();
        let x = self.spool_mass_kg * w - 2.0 * self.spring_rate_n_m / w;
        let (c, f_d) = (self.viscous_friction_n_s_m, self.dither_force_n());
        let a = 4.0 * self.coulomb_friction_n / std::f64::consts::PI;
        if f_d <= a {
            return 0.0;
        }
        let z2 = x * x + c * c;
        (-a * c + (a * a * c * c - z2 * (a * a - f_d * f_d)).sqrt()) / z2
    }

    /// `Some(V_d)` when the averaged dither replaces the spool's stiction: a dither on,
    /// averaged, strong enough to keep the spool sliding through each period
    /// (`F_d > 4F_c/π`); `None` otherwise (no dither, resolved, or too weak: the Karnopp
    /// friction then holds).
    pub fn averaged_dither(&self) -> Option<f64> {
        let d = &self.dither;
        let v_d = self.dither_velocity_m_s();
        (d.on() && d.model == super::dither::DitherModel::Averaged && v_d > 0.0).then_some(v_d)
    }

    /// The regulator's droop at the end of an apply, `Δp_d = (2k_s·x_o − F_s)/A_fb` [Pa]
    /// (docs/physics.md §4, "The regulator's droop"): the rising pressure pushes the spool
    /// back to the supply port's edge `x_o`, where the springs take `2k_s·x_o` of the coil's
    /// force, and the friction of the spool sliding towards the centre helps hold it open by
    /// `F_s = F_c` (0 under a dither that keeps it sliding, `V_d > 0`). 0 for a balanced valve.
    pub fn apply_droop_pa(&self) -> f64 {
        if self.feedback_area_m2 <= 0.0 {
            return 0.0;
        }
        let x_o = self.ports.opening_position().max(0.0);
        let sliding = self.dither.on() && self.dither_velocity_m_s() > 0.0;
        let f_s = if sliding { 0.0 } else { self.coulomb_friction_n };
        (2.0 * self.spring_rate_n_m * x_o - f_s) / self.feedback_area_m2
    }

    /// The forces on the spool other than friction and damping [N]: coil, springs, pressure
    /// feedback, at position `x`, current `i`, chamber gauge pressure `p_gauge`.
    pub fn driving_force<D: Real>(&self, x: D, current: D, p_gauge: D) -> D {
        current * self.coil_force_n_a - x * (2.0 * self.spring_rate_n_m) - p_gauge * self.feedback_area_m2
    }

    /// Supply-port and exhaust-port areas [m²] at spool position `x`.
    pub fn areas<D: Real>(&self, x: D) -> (D, D) {
        (self.ports.area(x), self.ports.area(-x))
    }

    /// Steady gauge pressure the feedback regulates to at current `i` with the spool centred,
    /// `K_fc·i/A_fb` [Pa] (infinite for a balanced valve). Not capped: see
    /// [`Self::reachable_pressure`].
    pub fn regulated_pressure(&self, current: f64) -> f64 {
        if self.feedback_area_m2 > 0.0 {
            self.coil_force_n_a * current / self.feedback_area_m2
        } else {
            f64::INFINITY
        }
    }

    /// The steady chamber gauge pressure the valve can reach at current `i` [Pa]: the
    /// regulated pressure, but never above the supply (a balanced valve, or a current beyond
    /// `A_fb·P_supply/K_fc`, opens the chamber to the supply). The flag is true when the
    /// supply is the limit.
    pub fn reachable_pressure(&self, current: f64) -> (f64, bool) {
        let p = self.regulated_pressure(current);
        if p >= self.supply_pressure_gauge_pa {
            (self.supply_pressure_gauge_pa, true)
        } else {
            (p.max(0.0), false)
        }
    }
}

//! The FHWA Grade Severity Rating System's brake-temperature model (docs/wss.md): a law fitted
//! to measured descents of five-axle trucks, with the constants of the updated Wyoming GSRS
//! program. Published in imperial units (V [mph], P [hp], T [°F], L [mi]):
//!
//! ```text
//! K1 = a·(b + c·V) [1/h],   K2 = 1/(d + e·V) [°F/hp]
//! dT/dt = K1/3600·(T∞ + K2·P_b − T)        (the law's differential form, t in s)
//! T(L) = T0 + (T∞ − T0 + K2·P_b)·(1 − exp(−K1·L/V))   on a stretch of constant grade and speed
//! ```
//! with a = 1.5, b = 1.1852, c = 0.0331, d = 0.1602, e = 0.0078, T∞ = 90 °F. In SI it is a lump
//! of conductance `G(v) = 1/K2` towards T∞ and of heat capacity `C(v) = 1/(K1·K2)`, both
//! growing with the speed: `C(v)·dT/dt = P_b − G(v)·(T − T∞)`. Its published procedure
//! (`retarder wss --method gsrs`) adds its drag, its engine brake and the emergency stop at the
//! bottom ([`GsrsProcedure`]).

use super::ZERO_C_K;
use crate::real::Real;
use serde::Serialize;

/// One mile per hour [m/s].
pub const MPH: f64 = 0.44704;
/// One horsepower (mechanical) [W].
pub const HP: f64 = 745.699_872;
/// One pound-force [N].
pub const LBF: f64 = 4.448_221_615_260_5;
/// One pound (mass) [kg].
pub const LB: f64 = 0.453_592_37;
/// One mile [m].
pub const MILE: f64 = 1609.344;
/// Kelvin per degree Fahrenheit (a temperature difference).
pub const K_PER_F: f64 = 5.0 / 9.0;

/// °F → °C.
pub fn f_to_c(t_f: f64) -> f64 {
    (t_f - 32.0) * K_PER_F
}

/// °C → °F.
pub fn c_to_f(t_c: f64) -> f64 {
    t_c / K_PER_F + 32.0
}

/// The GSRS law's constants (`service_brakes.gsrs.*`), in their published units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GsrsLaw {
    /// a in K1 = a·(b + c·V) [-] (`service_brakes.gsrs.k1_factor`).
    pub k1_factor: f64,
    /// b [1/h] (`service_brakes.gsrs.k1_intercept_per_h`).
    pub k1_intercept_per_h: f64,
    /// c [1/(h mph)] (`service_brakes.gsrs.k1_slope_per_h_mph`).
    pub k1_slope_per_h_mph: f64,
    /// d in K2 = 1/(d + e·V) [hp/°F] (`service_brakes.gsrs.k2_intercept_hp_f`).
    pub k2_intercept_hp_f: f64,
    /// e [hp/(°F mph)] (`service_brakes.gsrs.k2_slope_hp_f_mph`).
    pub k2_slope_hp_f_mph: f64,
    /// T∞, the temperature the brakes tend to without braking [°C]
    /// (`service_brakes.gsrs.ambient_temperature_c`; GSRS: 90 °F).
    pub ambient_temperature_c: f64,
}

impl GsrsLaw {
    /// The updated Wyoming GSRS program's constants.
    pub const PUBLISHED: GsrsLaw = GsrsLaw {
        k1_factor: 1.5,
        k1_intercept_per_h: 1.1852,
        k1_slope_per_h_mph: 0.0331,
        k2_intercept_hp_f: 0.1602,
        k2_slope_hp_f_mph: 0.0078,
        ambient_temperature_c: (90.0 - 32.0) * K_PER_F,
    };

    /// K1 at speed `v` [m/s], in 1/h.
    pub fn k1_per_h<D: Real>(&self, v: D) -> D {
        (v * (self.k1_slope_per_h_mph / MPH) + self.k1_intercept_per_h) * self.k1_factor
    }

    /// K2 at speed `v` [m/s], in °F/hp.
    pub fn k2_f_per_hp<D: Real>(&self, v: D) -> D {
        (v * (self.k2_slope_hp_f_mph / MPH) + self.k2_intercept_hp_f).recip()
    }

    /// The conductance G(v) = 1/K2 towards T∞ [W/K].
    pub fn conductance_w_k<D: Real>(&self, v: D) -> D {
        (v * (self.k2_slope_hp_f_mph / MPH) + self.k2_intercept_hp_f) * (HP / K_PER_F)
    }

    /// The time constant 1/K1 [s].
    pub fn time_constant_s(&self, v: f64) -> f64 {
        3600.0 / self.k1_per_h(v)
    }

    /// The heat capacity the law implies, C(v) = G(v)/K1 [J/K].
    pub fn heat_capacity_j_k(&self, v: f64) -> f64 {
        self.conductance_w_k(v) * self.time_constant_s(v)
    }

    /// dT/dt [K/s] at brake temperature `t_k` [K], speed `v` [m/s] and braking power `p_w` [W]:
    /// `K1/3600·(T∞ + P_b/G − T)`.
    pub fn rate<D: Real>(&self, t_k: D, v: D, p_w: D) -> D {
        let t_inf = self.ambient_temperature_c + ZERO_C_K;
        (p_w / self.conductance_w_k(v) - t_k + t_inf) * self.k1_per_h(v) * (1.0 / 3600.0)
    }

    /// The heat the brakes lose by the law, `G(v)·(T − T∞)` [W] (the lump's cooling term).
    pub fn cooling<D: Real>(&self, t_k: D, v: D) -> D {
        (t_k - (self.ambient_temperature_c + ZERO_C_K)) * self.conductance_w_k(v)
    }

    /// The temperature [°C] after a stretch of `length_m` at constant speed `v` [m/s] and
    /// braking power `p_w` [W] from `t0_c` [°C]: the law's closed form.
    pub fn after_stretch(&self, t0_c: f64, v: f64, p_w: f64, length_m: f64) -> f64 {
        let t_eq = self.ambient_temperature_c + p_w.max(0.0) / self.conductance_w_k(v);
        let decay = -(-(length_m / v) / self.time_constant_s(v)).exp_m1();
        t0_c + (t_eq - t0_c) * decay
    }
}

/// The rest of GSRS's published procedure (`retarder wss --method gsrs`), in its units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GsrsProcedure {
    /// The brake-temperature law.
    pub law: GsrsLaw,
    /// Drag F = f0 + f2·V² [lb], f0 (459.35 lb).
    pub drag_lb: f64,
    /// f2 [lb/mph²] (0.132).
    pub drag_lb_mph2: f64,
    /// The engine brake GSRS assumes [hp] (63.3).
    pub engine_brake_hp: f64,
    /// The brakes' temperature at the top [°F] (150).
    pub initial_temperature_f: f64,
    /// The emergency stop at the bottom, T_e = k·W·V² [°F/(lb mph²)] (3.11e-7).
    pub emergency_stop_f_lb_mph2: f64,
    /// The limit [°F] (500).
    pub limit_temperature_f: f64,
}

impl GsrsProcedure {
    /// The published procedure.
    pub const PUBLISHED: GsrsProcedure = GsrsProcedure {
        law: GsrsLaw::PUBLISHED,
        drag_lb: 459.35,
        drag_lb_mph2: 0.132,
        engine_brake_hp: 63.3,
        initial_temperature_f: 150.0,
        emergency_stop_f_lb_mph2: 3.11e-7,
        limit_temperature_f: 500.0,
    };

    /// The brake power [hp] for weight `w_lb` on grade `theta` (a decimal, positive downhill)
    /// at `v_mph`: `(W·θ − F_drag)·V/375 − HP_eng`, at least 0.
    pub fn brake_hp(&self, w_lb: f64, theta: f64, v_mph: f64) -> f64 {
        let drag = self.drag_lb + self.drag_lb_mph2 * v_mph * v_mph;
        ((w_lb * theta - drag) * v_mph / 375.0 - self.engine_brake_hp).max(0.0)
    }

    /// The emergency stop's temperature rise T_e = k·W·V² [°F].
    pub fn emergency_stop_f(&self, w_lb: f64, v_mph: f64) -> f64 {
        self.emergency_stop_f_lb_mph2 * w_lb * v_mph * v_mph
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_in_si_is_the_published_one() {
        // At 40 mph: K1 = 1.5·(1.1852 + 0.0331·40) = 3.7638 /h (1/K1 = 956.5 s),
        // K2 = 1/(0.1602 + 0.0078·40) = 2.117747 °F/hp, so G = 1/K2 = 0.4722 hp/°F
        // = 0.4722·745.7·1.8 W/K = 633.8 W/K; C = G/K1 = 606.3 kJ/K.
        let l = GsrsLaw::PUBLISHED;
        let v = 40.0 * MPH;
        assert!((l.k1_per_h(v) - 3.7638).abs() < 1e-12);
        assert!((l.k2_f_per_hp(v) - 2.117747).abs() < 1e-6);
        assert!((l.time_constant_s(v) - 956.48).abs() < 0.01, "{}", l.time_constant_s(v));
        assert!((l.conductance_w_k(v) - 633.8).abs() < 0.1, "{}", l.conductance_w_k(v));
        assert!((l.heat_capacity_j_k(v) - 606.2e3).abs() < 0.5e3, "{}", l.heat_capacity_j_k(v));
        assert!((l.ambient_temperature_c - 32.2222).abs() < 1e-4);
        // The closed form is the differential law's solution: one stretch against many small ones.
        let (t0, p) = (f_to_c(150.0), 281e3);
        let whole = l.after_stretch(t0, v, p, 5.0 * MILE);
        let mut t = t0;
        for _ in 0..1000 {
            t = l.after_stretch(t, v, p, 5.0 * MILE / 1000.0);
        }
        assert!((whole - t).abs() < 1e-9, "{whole} {t}");
        // dT/dt at the start, by the rate and by the closed form's slope.
        let h = 1e-3;
        let slope = (l.after_stretch(t0, v, p, v * h) - t0) / h;
        assert!((l.rate(t0 + ZERO_C_K, v, p) - slope).abs() < 1e-6 * slope.abs(), "{slope}");
    }

    #[test]
    fn the_published_example_of_80000_lb_on_6_percent() {
        // 80 000 lb on 6 % for 5 miles at 40 mph: F_drag = 459.35 + 0.132·1600 = 670.55 lb,
        // HP_b = (4800 − 670.55)·40/375 − 63.3 = 377.17 hp; K2·HP_b = 798.75 °F;
        // K1·L/V = 3.7638·5/40 = 0.47048, 1 − e^(−0.47048) = 0.37528;
        // T(L) = 150 + (90 − 150 + 798.75)·0.37528 = 427.25 °F; T_e = 3.11e-7·80 000·1600
        // = 39.81 °F; T(L) + T_e = 467.06 °F (the issue's 467 °F).
        let g = GsrsProcedure::PUBLISHED;
        let hp = g.brake_hp(80_000.0, 0.06, 40.0);
        assert!((hp - 377.1747).abs() < 1e-3, "{hp}");
        let v = 40.0 * MPH;
        let t = g.law.after_stretch(f_to_c(150.0), v, hp * HP, 5.0 * MILE);
        let total = c_to_f(t) + g.emergency_stop_f(80_000.0, 40.0);
        assert!((total - 467.06).abs() < 0.01, "{total} °F");
    }
}

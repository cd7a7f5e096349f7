//! The oil sump under the valve's air pressure (docs/physics.md §5).
//!
//! A box of base `l × b` holding the oil at level `h`; the air space above it is the valve's
//! chamber, `V = V_dead + l·b·(H_top − h)`. With the working circuit empty all the oil is in
//! the sump: `h₀ = V_oil/(l·b)`.

use serde::Serialize;

/// Sump geometry (`sump.*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SumpParams {
    /// Base length l [m] (`sump.length_m`).
    pub length_m: f64,
    /// Base width b [m] (`sump.width_m`).
    pub width_m: f64,
    /// Oil volume V_oil [m³] (`sump.oil_volume_m3`).
    pub oil_volume_m3: f64,
    /// Height of the sump's top H_top [m] (`sump.top_height_m`).
    pub top_height_m: f64,
    /// Air volume above H_top (lines, valve body) V_dead [m³] (`sump.dead_volume_m3`).
    pub dead_volume_m3: f64,
    /// Height of the brake's entry openings H_1 [m] (`sump.rotor_inlet_height_m`).
    pub rotor_inlet_height_m: f64,
    /// Height of the return (non-return valve) H [m] (`sump.return_height_m`).
    pub return_height_m: f64,
}

impl SumpParams {
    /// Base area l·b [m²].
    pub fn base_area(&self) -> f64 {
        self.length_m * self.width_m
    }

    /// Oil level with all the oil in the sump [m].
    pub fn full_level(&self) -> f64 {
        self.oil_volume_m3 / self.base_area()
    }

    /// Air volume above oil level `h` [m³].
    pub fn air_volume(&self, h: f64) -> f64 {
        self.dead_volume_m3 + self.base_area() * (self.top_height_m - h)
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn default_chamber_volume() {
        // h₀ = 2.5e-3/0.03 = 0.0833 m; V = 0.5e-3 + 0.03·(0.15 − 0.0833) = 2.5e-3 m³.
        let s = crate::scenario::Scenario::default().sump;
        assert!((s.air_volume(s.full_level()) - 2.5e-3).abs() < 1e-15);
    }
}

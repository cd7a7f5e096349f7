//! Port area over spool position (docs/physics.md §4, paper eq 22; Fig 3.2).
//!
//! The holes (radius R_h, n_h of them) have their centres `p_w` from the land edge; the spool
//! opens a port when it moves by more than the overlap `p_w − R_h`. One geometry, three
//! replaceable area laws:
//!
//! ```text
//! circular:    A = 0 (x ≤ p_w − R_h),  π·n_h·R_h² (x ≥ p_w + R_h),
//!              A = n_h·[R_h²·acos(d/R_h) − d·√(R_h² − d²)],  d = p_w − x   otherwise
//!              dA/dx = 2·n_h·√(R_h² − d²)
//! rectangular: A = n_h·w·clamp(x − (p_w − R_h), 0, 2R_h)   (slots 2R_h long, w wide)
//! table:       A(x) from a monotone table, linear interpolation
//! ```
//! The circular area is the paper's `2R_h²·arctan` form written with acos. Its slope is zero
//! at the opening edge and grows like √(x − x₀): the circular port opens gently; the
//! rectangular slot opens at its full gradient `n_h·w` at once.

use crate::real::{with_slope, Real};
use serde::Serialize;

/// The area law (`valve.port_shape`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum PortShape {
    /// Round holes (paper's A_vr).
    Circular,
    /// Rectangular slots of axial length 2R_h (paper's A_vb).
    Rectangular {
        /// Slot width w [m] (`valve.slot_width_m`, default 2R_h).
        slot_width_m: f64,
    },
    /// A user table of area over spool opening position.
    Table {
        /// Spool positions [m], strictly increasing (`valve.area_table.position_m`).
        position_m: Vec<f64>,
        /// Areas [m²], non-decreasing, first 0 (`valve.area_table.area_m2`).
        area_m2: Vec<f64>,
    },
}

/// The port geometry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PortGeometry {
    /// Area law.
    pub shape: PortShape,
    /// Hole radius R_h [m] (`valve.hole_radius_m`).
    pub hole_radius_m: f64,
    /// Number of holes n_h (`valve.hole_count`).
    pub hole_count: u32,
    /// Distance of the hole centres from the land edge p_w [m] (half of `valve.spool_land_width_m`).
    pub land_half_width_m: f64,
}

impl PortGeometry {
    /// Spool displacement at which the port starts to open [m] (`p_w − R_h`; the table's
    /// first position).
    pub fn opening_position(&self) -> f64 {
        match &self.shape {
            PortShape::Table { position_m, .. } => position_m.first().copied().unwrap_or(0.0),
            _ => self.land_half_width_m - self.hole_radius_m,
        }
    }

    /// Spool displacement at which the port is fully open [m].
    pub fn full_position(&self) -> f64 {
        match &self.shape {
            PortShape::Table { position_m, .. } => position_m.last().copied().unwrap_or(0.0),
            _ => self.land_half_width_m + self.hole_radius_m,
        }
    }

    /// Positions where the area law has a kink or a jump of its slope (solver events).
    pub fn edges(&self) -> Vec<f64> {
        match &self.shape {
            PortShape::Table { position_m, .. } => position_m.clone(),
            _ => vec![self.opening_position(), self.full_position()],
        }
    }

    /// Full open area [m²].
    pub fn full_area(&self) -> f64 {
        self.area_and_slope(self.full_position()).0
    }

    /// Area [m²] and its slope dA/dx [m] at spool displacement `x` [m] (x > 0 opens).
    pub fn area_and_slope(&self, x: f64) -> (f64, f64) {
        let r = self.hole_radius_m;
        let n = self.hole_count as f64;
        let x0 = self.opening_position();
        match &self.shape {
            PortShape::Circular => {
                if x <= x0 {
                    (0.0, 0.0)
                } else if x >= self.full_position() {
                    (std::f64::consts::PI * n * r * r, 0.0)
                } else {
                    let d = self.land_half_width_m - x;
                    let s = (r * r - d * d).max(0.0).sqrt();
                    (n * (r * r * (d / r).clamp(-1.0, 1.0).acos() - d * s), 2.0 * n * s)
                }
            }
            PortShape::Rectangular { slot_width_m } => {
                let open = x - x0;
                if open <= 0.0 {
                    (0.0, 0.0)
                } else if open >= 2.0 * r {
                    (n * slot_width_m * 2.0 * r, 0.0)
                } else {
                    (n * slot_width_m * open, n * slot_width_m)
                }
            }
            PortShape::Table { position_m, area_m2 } => {
                if x <= position_m[0] {
                    (area_m2[0], 0.0)
                } else if x >= position_m[position_m.len() - 1] {
                    (area_m2[area_m2.len() - 1], 0.0)
                } else {
                    let i = position_m.partition_point(|&p| p <= x) - 1;
                    let slope = (area_m2[i + 1] - area_m2[i]) / (position_m[i + 1] - position_m[i]);
                    (area_m2[i] + slope * (x - position_m[i]), slope)
                }
            }
        }
    }

    /// Area at `x`, carrying its derivative for dual numbers.
    pub fn area<D: Real>(&self, x: D) -> D {
        let (a, s) = self.area_and_slope(x.re());
        with_slope(x, a, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn circular_area_closed_form() {
        let g = crate::scenario::Scenario::default().valve.ports;
        // Below the overlap p_w − R_h = 0.5 mm: closed.
        assert_eq!(g.area_and_slope(0.0004).0, 0.0);
        // Half open (edge at the hole centres): half of each hole, 4·π·R²/2.
        assert!((g.area_and_slope(0.0025).0 - 2.0 * PI * 4e-6).abs() < 1e-15);
        // Fully open: π·n·R².
        assert!((g.full_area() - PI * 4.0 * 4e-6).abs() < 1e-15);
        // A quarter of the way: d = R/2 → segment R²(acos(½) − ½·√¾) = R²(π/3 − √3/4) per hole.
        let a = g.area_and_slope(0.0025 - 0.001).0;
        assert!((a - 4.0 * 4e-6 * (PI / 3.0 - 3f64.sqrt() / 4.0)).abs() < 1e-15, "{a}");
    }

    #[test]
    fn slopes_match_differences_and_areas_are_monotone() {
        let shapes = [PortShape::Circular, PortShape::Rectangular { slot_width_m: 0.004 }];
        for shape in shapes {
            let g = PortGeometry { shape, ..crate::scenario::Scenario::default().valve.ports };
            let mut last = -1.0;
            for i in 0..=1000 {
                let x = -0.001 + i as f64 * 6e-6;
                let (a, s) = g.area_and_slope(x);
                assert!(a >= last, "{g:?} not monotone at {x}");
                last = a;
                let h = 1e-9;
                if (x - g.opening_position()).abs() > 2e-9 && (x - g.full_position()).abs() > 2e-9 {
                    let fd = (g.area_and_slope(x + h).0 - g.area_and_slope(x - h).0) / (2.0 * h);
                    assert!((fd - s).abs() < 1e-5 * (1.0 + s.abs()), "{g:?} slope at {x}: {s} vs {fd}");
                }
            }
        }
    }

    #[test]
    fn rectangular_is_linear() {
        let g = PortGeometry {
            shape: PortShape::Rectangular { slot_width_m: 0.004 },
            ..crate::scenario::Scenario::default().valve.ports
        };
        // n·w·(x − 0.5 mm) = 4·0.004·0.001 at x = 1.5 mm.
        assert!((g.area_and_slope(0.0015).0 - 1.6e-5).abs() < 1e-18);
        assert!((g.full_area() - 4.0 * 0.004 * 0.004).abs() < 1e-18);
    }
}

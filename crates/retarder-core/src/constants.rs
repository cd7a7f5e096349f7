//! Physical constants (docs/physics.md §0).

/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;

/// Standard atmospheric pressure [Pa] (default of `ambient.pressure_pa`).
pub const P_ATM: f64 = 101_325.0;

/// Converts km/h to m/s.
pub const KMH: f64 = 1.0 / 3.6;

/// Revolutions per minute per rad/s.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

//! Profile points and elevation smoothing (MODEL.md §8).
//!
//! Measured elevation (GPS, map data) is noisy at the scale of a few metres; differentiating
//! it gives grades that swing by several percent. Profiles are therefore smoothed with a
//! centred moving average over a window `w` of horizontal distance (`route.smoothing_window_m`):
//!
//! ```text
//! z̄(x_i) = 1/(2a) ∫_{x_i−a}^{x_i+a} z(ξ) dξ,   a = min(w/2, x_i − x_0, x_n − x_i)
//! ```
//! where `z(ξ)` is the piecewise-linear profile. The half-width shrinks towards the ends so
//! that the end points keep their elevation: the route's total drop is unchanged.

/// One point of a profile: horizontal distance and a value (elevation [m] or grade [%]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Horizontal distance from the route's start [m].
    pub distance_m: f64,
    /// Elevation [m] (or grade [%] for grade profiles).
    pub value: f64,
}

/// Integral of the piecewise-linear profile from `points[0]` to `x` (cumulative trapezoids
/// `cum` precomputed for the nodes).
fn integral_to(points: &[ProfilePoint], cum: &[f64], x: f64) -> f64 {
    let i = points.partition_point(|p| p.distance_m <= x).clamp(1, points.len() - 1) - 1;
    let (a, b) = (points[i], points[i + 1]);
    let t = x - a.distance_m;
    let slope = (b.value - a.value) / (b.distance_m - a.distance_m);
    cum[i] + a.value * t + 0.5 * slope * t * t
}

/// Smooths elevation points with the end-preserving centred moving average above.
/// `window_m <= 0` returns the points unchanged. Points must be strictly increasing in x.
pub fn smooth_elevation(points: &[ProfilePoint], window_m: f64) -> Vec<ProfilePoint> {
    if window_m <= 0.0 || points.len() < 3 {
        return points.to_vec();
    }
    let mut cum = vec![0.0; points.len()];
    for i in 1..points.len() {
        let (a, b) = (points[i - 1], points[i]);
        cum[i] = cum[i - 1] + 0.5 * (a.value + b.value) * (b.distance_m - a.distance_m);
    }
    let (x0, xn) = (points[0].distance_m, points[points.len() - 1].distance_m);
    points
        .iter()
        .map(|p| {
            let a = (0.5 * window_m).min(p.distance_m - x0).min(xn - p.distance_m);
            let value = if a <= 0.0 {
                p.value
            } else {
                (integral_to(points, &cum, p.distance_m + a) - integral_to(points, &cum, p.distance_m - a)) / (2.0 * a)
            };
            ProfilePoint { distance_m: p.distance_m, value }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_keeps_ends_and_linear_profiles() {
        // A straight line is its own moving average.
        let pts: Vec<_> = (0..50)
            .map(|i| ProfilePoint { distance_m: i as f64 * 10.0, value: 500.0 - 0.05 * i as f64 * 10.0 })
            .collect();
        let s = smooth_elevation(&pts, 100.0);
        for (a, b) in pts.iter().zip(&s) {
            assert!((a.value - b.value).abs() < 1e-9);
        }
    }

    #[test]
    fn smoothing_removes_alternating_noise_but_not_the_drop() {
        let pts: Vec<_> = (0..201)
            .map(|i| {
                let x = i as f64 * 5.0;
                ProfilePoint { distance_m: x, value: 300.0 - 0.06 * x + if i % 2 == 0 { 0.5 } else { -0.5 } }
            })
            .collect();
        let s = smooth_elevation(&pts, 60.0);
        assert_eq!(s[0].value, pts[0].value);
        assert_eq!(s[200].value, pts[200].value);
        // In the interior the ±0.5 m zig-zag averages out to within a few centimetres.
        for (i, p) in s.iter().enumerate().skip(10).take(180) {
            let line = 300.0 - 0.06 * p.distance_m;
            assert!((p.value - line).abs() < 0.05, "i={i} z={} line={line}", p.value);
        }
    }
}

//! Profile points and elevation smoothing (docs/physics.md §8).
//!
//! Measured elevation (GPS, map data) is noisy at the scale of a few metres; differentiating
//! it gives grades that swing by several percent. Profiles are therefore smoothed over a
//! window `w` of horizontal distance (`route.smoothing_window_m`) by a **local linear
//! least-squares fit** to the piecewise-linear profile `z(ξ)`:
//!
//! ```text
//! [a, b] = [x_i − w/2, x_i + w/2], shifted to lie inside [x_0, x_n] (w ≤ x_n − x_0)
//! z̄(x_i) = c₀ + c₁·(x_i − m),   m = (a + b)/2
//! c₀ = 1/w ∫_a^b z dξ,   c₁ = ∫_a^b (ξ − m)·z dξ / (w³/12)
//! ```
//! Away from the ends the window is centred (`x_i = m`) and this is the centred moving
//! average. Near an end the window keeps its full width and stops at the end, and the fitted
//! line is evaluated off-centre: a straight profile is reproduced exactly everywhere, so the
//! ends get neither a shrunken window (which would hand the raw noise of the last point to
//! the last grade) nor a bias towards flat. The end elevations become fitted values, so the
//! route's drop is that of the fitted line at the ends (within the noise of the data).
/// One point of a profile: horizontal distance and a value (elevation [m] or grade [%]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ProfilePoint {
    /// Horizontal distance from the route's start [m].
    pub distance_m: f64,
    /// Elevation [m] (or grade [%] for grade profiles).
    pub value: f64,
}

/// `∫ z dξ` and `∫ (ξ − m)·z dξ` of the piecewise-linear profile over `[a, b]` (exact: the
/// second integrand is quadratic on each piece, so Simpson's rule is exact).
fn window_moments(points: &[ProfilePoint], a: f64, b: f64, m: f64) -> (f64, f64) {
    let start = points.partition_point(|p| p.distance_m <= a).saturating_sub(1);
    let (mut m0, mut m1) = (0.0, 0.0);
    for w in points[start..].windows(2) {
        let (p0, p1) = (w[0], w[1]);
        if p0.distance_m >= b {
            break;
        }
        let (lo, hi) = (p0.distance_m.max(a), p1.distance_m.min(b));
        if hi <= lo {
            continue;
        }
        let slope = (p1.value - p0.value) / (p1.distance_m - p0.distance_m);
        let z = |x: f64| p0.value + slope * (x - p0.distance_m);
        let c = 0.5 * (lo + hi);
        let (zl, zc, zh) = (z(lo), z(c), z(hi));
        m0 += 0.5 * (hi - lo) * (zl + zh);
        m1 += (hi - lo) / 6.0 * ((lo - m) * zl + 4.0 * (c - m) * zc + (hi - m) * zh);
    }
    (m0, m1)
}

/// Smooths elevation points by the local linear fit above. `window_m <= 0` returns the
/// points unchanged. Points must be strictly increasing in x.
pub fn smooth_elevation(points: &[ProfilePoint], window_m: f64) -> Vec<ProfilePoint> {
    if window_m <= 0.0 || points.len() < 3 {
        return points.to_vec();
    }
    let (x0, xn) = (points[0].distance_m, points[points.len() - 1].distance_m);
    let w = window_m.min(xn - x0);
    points
        .iter()
        .map(|p| {
            let a = (p.distance_m - 0.5 * w).clamp(x0, xn - w);
            let b = a + w;
            let m = 0.5 * (a + b);
            let (m0, m1) = window_moments(points, a, b, m);
            let value = m0 / w + m1 / (w * w * w / 12.0) * (p.distance_m - m);
            ProfilePoint { distance_m: p.distance_m, value }
        })
        .collect()
}

/// The first piece of a profile joined by straight lines whose grade lies outside ±50 %
/// (the range of `route.grade_percent`): `(index of its first point, grade [%])`.
pub fn steep_piece(points: &[ProfilePoint]) -> Option<(usize, f64)> {
    points.windows(2).enumerate().find_map(|(i, w)| {
        let g = 100.0 * (w[1].value - w[0].value) / (w[1].distance_m - w[0].distance_m);
        (g.abs() > MAX_GRADE_PERCENT).then_some((i, g))
    })
}

/// Steepest grade any route may have [%].
pub const MAX_GRADE_PERCENT: f64 = 50.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize, dx: f64, grade: f64, noise: impl Fn(usize) -> f64) -> Vec<ProfilePoint> {
        (0..n)
            .map(|i| {
                let x = i as f64 * dx;
                ProfilePoint { distance_m: x, value: 500.0 + grade / 100.0 * x + noise(i) }
            })
            .collect()
    }

    fn grades(pts: &[ProfilePoint]) -> Vec<f64> {
        pts.windows(2).map(|w| 100.0 * (w[1].value - w[0].value) / (w[1].distance_m - w[0].distance_m)).collect()
    }

    /// A deterministic uniform pseudo-random number in [−1, 1] (SplitMix64).
    fn unit_noise(i: usize) -> f64 {
        let mut z = (i as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * (z >> 11) as f64 / (1u64 << 53) as f64 - 1.0
    }

    #[test]
    fn a_straight_profile_is_its_own_fit_ends_included() {
        let pts = line(50, 10.0, -5.0, |_| 0.0);
        for w in [30.0, 100.0, 1e6] {
            let s = smooth_elevation(&pts, w);
            for (a, b) in pts.iter().zip(&s) {
                assert!((a.value - b.value).abs() < 1e-9, "w {w}: {} vs {}", a.value, b.value);
            }
        }
    }

    #[test]
    fn a_noisy_constant_grade_keeps_its_grade_everywhere_ends_included() {
        // −6 % over 4 km, points every 5 m, ±0.1 m uniform noise, 200 m window. Interior: the
        // average of the grade over a window has a noise of about σ·√2/(n·Δx) with σ = 0.058 m,
        // n = 40 points: 0.02 % rms. At the ends the fit over the last 200 m has a slope
        // noise of σ/√(Σ(x − x̄)²) ≈ 0.058/365 = 0.016 %. Both far inside 0.2 %.
        let pts = line(801, 5.0, -6.0, |i| 0.1 * unit_noise(i));
        let s = smooth_elevation(&pts, 200.0);
        let worst = grades(&s).iter().map(|g| (g + 6.0).abs()).fold(0.0, f64::max);
        assert!(worst < 0.2, "worst grade error {worst} %");
        // The old end handling (the window shrinking to nothing at the ends) hands the last
        // point's raw noise to the last grade: 0.1 m over 5 m is up to 2 %. This test catches it.
        let shrunk = shrinking_window(&pts, 200.0);
        let worst_old = grades(&shrunk).iter().map(|g| (g + 6.0).abs()).fold(0.0, f64::max);
        assert!(worst_old > 0.5, "the seeded end error {worst_old} % would not be caught");
    }

    /// The end handling this module replaced: the centred average's half-width shrinks to
    /// the distance to the nearer end.
    fn shrinking_window(points: &[ProfilePoint], window_m: f64) -> Vec<ProfilePoint> {
        let (x0, xn) = (points[0].distance_m, points[points.len() - 1].distance_m);
        points
            .iter()
            .map(|p| {
                let a = (0.5 * window_m).min(p.distance_m - x0).min(xn - p.distance_m);
                let value = if a <= 0.0 {
                    p.value
                } else {
                    window_moments(points, p.distance_m - a, p.distance_m + a, p.distance_m).0 / (2.0 * a)
                };
                ProfilePoint { distance_m: p.distance_m, value }
            })
            .collect()
    }

    #[test]
    fn alternating_noise_is_removed_and_the_drop_kept() {
        let pts = line(201, 5.0, -6.0, |i| if i % 2 == 0 { 0.5 } else { -0.5 });
        let s = smooth_elevation(&pts, 60.0);
        // The ±0.5 m zig-zag averages out to within a few centimetres, ends included.
        for p in &s {
            let line = 500.0 - 0.06 * p.distance_m;
            assert!((p.value - line).abs() < 0.05, "x={} z={} line={line}", p.distance_m, p.value);
        }
        let drop = s[0].value - s[200].value;
        assert!((drop - 60.0).abs() < 0.1, "drop {drop} m, 60 m without noise");
    }

    #[test]
    fn a_track_shorter_than_the_window_is_one_straight_fit() {
        let pts = line(11, 5.0, 3.0, |i| 0.2 * unit_noise(i));
        let s = smooth_elevation(&pts, 500.0);
        let g = grades(&s);
        assert!(g.iter().all(|x| (x - g[0]).abs() < 1e-9), "{g:?}");
    }
}

//! The taut string through a tube about a route's elevation profile (docs/control.md, "Preview
//! within a speed band"): the path of least slope variation from a start point that stays within
//! `±w` of the profile `z(x)`.
//!
//! A vehicle at speed `v` near its set speed `v_s` carries the energy height
//! `y = z + (v² − v_s²)/(2g)`; a speed band `±δ` about `v_s` is, to first order, the tube
//! `|y − z| ≤ w` with `w = v_s·δ/g`. A brake that holds `y` on a straight line of slope `s`
//! brakes as it would to hold the set speed on a steady grade `s` (its force does not change);
//! the line may bend only where the tube forces it, at one of the tube's corners. The string is
//! the shortest such path, and among all paths in the tube the one whose slope changes least
//! (its total variation is the least, and its slope turns from rising to falling only where the
//! tube itself does; Grasmair 2007, "The equivalence of the taut string algorithm and
//! BV-regularization").
//!
//! The construction is the funnel of a shortest path in a sleeve: from the start, the slopes
//! to each corner ahead, `s_u = (z_j + w − y)/(x_j − x)` and `s_l = (z_j − w − y)/(x_j − x)`,
//! narrow the lines that pass all corners so far to `[max s_l, min s_u]`; when a corner's
//! lower slope rises above the least upper one, the string bends at the upper corner that set
//! it, its slope rising there (the profile turns up, a valley's floor), and in the mirror case
//! at the lower corner, its slope falling; it starts again from the bend.

use super::Route;

/// How far ahead the string is built [m]: on a pass the tube's corners bind every 50–300 m.
pub const HORIZON_M: f64 = 3000.0;

/// The spacing of the corners taken on a sine route [m].
pub const SAMPLE_M: f64 = 25.0;

/// The tube's corners after `x` up to `horizon`, which is the last of them, each taken as the
/// string reaches it (the controller asks at every sample, and the string's first bend, all it
/// usually needs, lies a few corners ahead): the profile's corners `(x_j, z_j)` are the ends of
/// the route's segments (elevation is linear within each, the last one too), or on a sine route
/// points [`SAMPLE_M`] apart; an entry adds its own corner (`slopes_with_entry`).
struct Corners<'r> {
    route: &'r Route,
    x: f64,
    horizon: f64,
    /// The first segment after `x` (segment routes).
    first_piece: usize,
    /// The profile's corners before the horizon.
    inner: usize,
    /// Where the entry's corner is inserted and its distance [m].
    entry: Option<(usize, f64)>,
}

impl<'r> Corners<'r> {
    fn new(route: &'r Route, x: f64, horizon: f64) -> Self {
        let (first_piece, inner) = match &route.profile {
            super::RouteProfile::Segments { segments } => {
                let first = route.piece_at(x);
                (first, segments[first..segments.len() - 1].partition_point(|s| s.end_m() < horizon))
            }
            // The corners x + k·SAMPLE_M before the horizon, k ≥ 1 (the count from the quotient,
            // made exact against the rounding of the sums).
            super::RouteProfile::Sine { .. } => {
                let at = |k: usize| x + k as f64 * SAMPLE_M;
                let mut k = ((horizon - x) / SAMPLE_M) as usize;
                while k > 0 && at(k) >= horizon {
                    k -= 1;
                }
                while at(k + 1) < horizon {
                    k += 1;
                }
                (0, k)
            }
        };
        Self { route, x, horizon, first_piece, inner, entry: None }
    }

    /// The profile's corner `j` (without the entry's).
    fn profile_corner(&self, j: usize) -> (f64, f64) {
        if j == self.inner {
            return (self.horizon, self.route.elevation_at(self.horizon));
        }
        match &self.route.profile {
            super::RouteProfile::Segments { segments } => {
                let s = &segments[self.first_piece + j];
                (s.end_m(), s.start_elevation_m + s.grade_percent / 100.0 * s.length_m)
            }
            super::RouteProfile::Sine { .. } => {
                let xj = self.x + (j + 1) as f64 * SAMPLE_M;
                (xj, self.route.elevation_at(xj))
            }
        }
    }

    /// Adds a corner of the profile at `xe` (within the horizon), unless one is there.
    fn insert(&mut self, xe: f64) {
        let (mut lo, mut hi) = (0, self.inner + 1);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.profile_corner(mid).0 < xe {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        if lo > self.inner || self.profile_corner(lo).0 != xe {
            self.entry = Some((lo, xe));
        }
    }

    fn len(&self) -> usize {
        self.inner + 1 + usize::from(self.entry.is_some())
    }

    /// Corner `j`, `(x_j, z_j)`.
    fn get(&self, j: usize) -> (f64, f64) {
        match self.entry {
            Some((at, xe)) if j == at => (xe, self.route.elevation_at(xe)),
            Some((at, _)) if j > at => self.profile_corner(j - 1),
            _ => self.profile_corner(j),
        }
    }
}

/// The slope `dy/dx` [-] at `x_at ≥ x` of the taut string from `(x, y)` through the tube
/// `z(x') ± w` of `route` (module docs), built to [`HORIZON_M`] ahead; where it does not bend
/// before the horizon, the middle of the lines that pass every corner (the horizon's point
/// the last of them). A start outside the tube is taken at its nearer edge.
pub fn slope_at(route: &Route, x: f64, y: f64, w: f64, x_at: f64) -> f64 {
    slopes_with_entry(route, x, y, w, [x_at], 0.0)[0]
}

/// [`slope_at`] at several points `x_at` (each `≥ x`) of one string, and for a start outside
/// the tube: with `entry_m > 0` the tube's edge on the start's side is widened at `x` to take
/// it in, the excess narrowing linearly to nothing over `entry_m` (a corner there), so that the
/// string plans the return into the band; with `entry_m = 0` the start is taken at the nearer
/// edge.
pub fn slopes_with_entry<const N: usize>(
    route: &Route,
    x: f64,
    y: f64,
    w: f64,
    x_at: [f64; N],
    entry_m: f64,
) -> [f64; N] {
    let mut out = [f64::NAN; N];
    let z0 = route.elevation_at(x);
    let (over, under) = ((y - z0 - w).max(0.0), (z0 - w - y).max(0.0));
    let entry = entry_m > 0.0 && over + under > 0.0;
    let (mut px, mut py) = (x, if entry { y } else { y.clamp(z0 - w, z0 + w) });
    let mut corners = Corners::new(route, x, x + HORIZON_M);
    if entry && x + entry_m < x + HORIZON_M {
        corners.insert(x + entry_m);
    }
    // The tube's edges at corner j.
    let edge = |j: usize| {
        let (xj, zj) = corners.get(j);
        let ramp = if entry { (1.0 - (xj - x) / entry_m).max(0.0) } else { 0.0 };
        (xj, zj + w + over * ramp, zj - w - under * ramp)
    };
    // Each segment of the string starts again from its bend, at the corners after it.
    let mut first = 0;
    'segment: loop {
        let (mut hi, mut lo) = (f64::INFINITY, f64::NEG_INFINITY);
        let start = first;
        let (mut hi_at, mut lo_at) = (((px, py), start), ((px, py), start));
        for j in start..corners.len() {
            let (xj, up, down) = edge(j);
            let (su, sl) = ((up - py) / (xj - px), (down - py) / (xj - px));
            let bend = if sl > hi {
                Some((hi, hi_at))
            } else if su < lo {
                Some((lo, lo_at))
            } else {
                None
            };
            if let Some((slope, (at, corner))) = bend {
                // The piece up to the bend answers the points on it.
                for (o, &xa) in out.iter_mut().zip(&x_at) {
                    if o.is_nan() && xa <= at.0 {
                        *o = slope;
                    }
                }
                if out.iter().all(|o| !o.is_nan()) {
                    return out;
                }
                (px, py) = at;
                first = corner + 1;
                continue 'segment;
            }
            if su < hi {
                (hi, hi_at) = (su, ((xj, up), j));
            }
            if sl > lo {
                (lo, lo_at) = (sl, ((xj, down), j));
            }
        }
        let last = if hi.is_finite() { 0.5 * (hi + lo) } else { route.grade_at(px) / 100.0 };
        for o in out.iter_mut().filter(|o| o.is_nan()) {
            *o = last;
        }
        return out;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The corners ahead of x = 50 m to a horizon at 250 m on pieces of 100 m at −2, −4 and −6 %
    /// from 500 m: the ends at 100 m (498 m) and 200 m (494 m), then the horizon (494 − 3 =
    /// 491 m); an entry's corner at 150 m goes between them with the profile's 496 m, one at
    /// 200 m is there already. On a sine route from 10 m to 110 m: 35, 60 and 85 m, then 110 m.
    #[test]
    fn the_corners_are_the_ends_ahead_then_the_horizon_with_an_entry_in_order() {
        let route = Route::from_segments(&[(100.0, -2.0), (100.0, -4.0), (100.0, -6.0), (1000.0, -1.0)], 500.0);
        let all = |c: &Corners| (0..c.len()).map(|j| c.get(j)).collect::<Vec<_>>();
        let near = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p.0 - q.0).abs() < 1e-9 && (p.1 - q.1).abs() < 1e-9)
        };
        let mut c = Corners::new(&route, 50.0, 250.0);
        assert!(near(&all(&c), &[(100.0, 498.0), (200.0, 494.0), (250.0, 491.0)]), "{:?}", all(&c));
        c.insert(150.0);
        assert!(near(&all(&c), &[(100.0, 498.0), (150.0, 496.0), (200.0, 494.0), (250.0, 491.0)]), "{:?}", all(&c));
        let mut d = Corners::new(&route, 50.0, 250.0);
        d.insert(200.0);
        assert_eq!(d.len(), 3);
        let sine = Route::sine(-5.0, 2.0, 1000.0, 0.0, None);
        let xs: Vec<f64> = {
            let c = Corners::new(&sine, 10.0, 110.0);
            (0..c.len()).map(|j| c.get(j).0).collect()
        };
        assert_eq!(xs, [35.0, 60.0, 85.0, 110.0]);
    }

    /// −8 % for 1 km, then −4 %: the profile turns up (convex, a valley's floor), so the
    /// string cuts across above it and bends at the tube's upper corner `(1000, z(1000) + w)`.
    /// From the profile at x = 0 its first slope is `(z(1000) + w − z(0))/1000 = −0.08 +
    /// w/1000`: the vehicle brakes a little less on the steep part and gains speed, to shed it
    /// on the gentle one. Beyond the bend it runs along the upper edge at −4 %, where no
    /// corner binds it within the horizon (the middle of `[−0.04 − 2w/d, −0.04]`, d the
    /// distance to the horizon's last corner).
    #[test]
    fn the_string_cuts_a_convex_corner_at_the_tubes_upper_edge() {
        let route = Route::from_segments(&[(1000.0, -8.0), (5000.0, -4.0)], 500.0);
        let w = 0.1;
        let first = slope_at(&route, 0.0, 500.0, w, 0.0);
        assert!((first - (-0.08 + w / 1000.0)).abs() < 1e-12, "{first}");
        // The same line from any point on it, up to the bend.
        let y = 500.0 + 400.0 * first;
        assert!((slope_at(&route, 400.0, y, w, 400.0) - first).abs() < 1e-12);
        assert!((slope_at(&route, 0.0, 500.0, w, 999.0) - first).abs() < 1e-12);
        // After the bend: the upper edge's −4 %, within 2w/d (d ≥ 1 km here).
        let after = slope_at(&route, 0.0, 500.0, w, 1500.0);
        assert!(after <= -0.04 && after > -0.04 - 2.0 * w / 1000.0, "{after}");
    }

    /// The mirror case: −4 % then −8 %, a concave corner: the string bends at the lower corner.
    /// A start at the tube's top (a vehicle faster than its set speed, `w` above) must shed the
    /// whole band before the corner, `(z(1000) − w − (z(0) + w))/1000 = −0.04 − 2w/1000` (it
    /// brakes more than the grade asks), one at the bottom runs to it level with the profile,
    /// −0.04. A start above the tube is taken at its top edge.
    #[test]
    fn a_faster_start_brakes_more_before_a_steepening_grade() {
        let route = Route::from_segments(&[(1000.0, -4.0), (5000.0, -8.0)], 500.0);
        let w = 0.1;
        let top = slope_at(&route, 0.0, 500.0 + w, w, 0.0);
        assert!((top - (-0.04 - 2.0 * w / 1000.0)).abs() < 1e-12, "{top}");
        let bottom = slope_at(&route, 0.0, 500.0 - w, w, 0.0);
        assert!((bottom - -0.04).abs() < 1e-12, "{bottom}");
        assert_eq!(slope_at(&route, 0.0, 500.0 + 5.0, w, 0.0), top);
    }

    /// A start below the tube by `E` with an entry over `L`: the lower edge runs from the start
    /// to `(L, z(L) − w)` and then along the grade, a corner the string must pass over (a
    /// straight line to the far end would cut below it), so the string's first piece is that
    /// edge: slope `g + E/L`, braking less than the grade asks until the speed is in the band.
    /// From above, the mirror: `g − E/L`. With no entry the start is the edge's, as before.
    #[test]
    fn an_entry_plans_the_return_into_the_band() {
        let route = Route::from_segments(&[(10_000.0, -8.0)], 1000.0);
        let (w, e, l) = (0.02, 0.8, 25.0);
        let z = route.elevation_at(100.0);
        let below = slopes_with_entry(&route, 100.0, z - w - e, w, [110.0], l)[0];
        assert!((below - (-0.08 + e / l)).abs() < 1e-12, "{below}");
        let above = slopes_with_entry(&route, 100.0, z + w + e, w, [110.0], l)[0];
        assert!((above - (-0.08 - e / l)).abs() < 1e-12, "{above}");
        // Past the entry the string runs on the edge at the grade (to the middle of the lines
        // that pass every corner to the horizon, within 2w/d of it).
        let after = slopes_with_entry(&route, 100.0, z - w - e, w, [200.0], l)[0];
        assert!((after - -0.08).abs() < 2.0 * w / 1000.0, "{after}");
        // Within the band the entry changes nothing; without one a start below is the edge's.
        assert_eq!(slopes_with_entry(&route, 100.0, z, w, [110.0], l)[0], slope_at(&route, 100.0, z, w, 110.0));
        assert_eq!(
            slopes_with_entry(&route, 100.0, z - w - e, w, [110.0], 0.0)[0],
            slope_at(&route, 100.0, z - w, w, 110.0)
        );
    }

    /// On a straight grade nothing binds: the string is the grade itself, from the profile, to
    /// rounding (the middle of `[g − w/d, g + w/d]`, symmetric about g).
    #[test]
    fn on_a_steady_grade_the_string_is_the_grade() {
        let route = Route::from_segments(&[(100.0, -6.0), (10_000.0, -6.0)], 800.0);
        let s = slope_at(&route, 50.0, route.elevation_at(50.0), 0.05, 50.0);
        assert!((s - -0.06).abs() < 1e-12, "{s}");
    }

    /// The string stays in the tube: following its slope from corner to corner (the slope at
    /// each piece, from where the string is) the path is never more than `w` off the profile,
    /// on a profile of random grade steps every 50 m.
    #[test]
    fn the_string_stays_in_the_tube() {
        let mut pieces = vec![];
        let mut g: f64 = -6.0;
        let mut seed = 12345u64;
        for _ in 0..120 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            g = (g + ((seed >> 33) as f64 / 2f64.powi(31) - 0.5) * 0.8).clamp(-9.0, -1.0);
            pieces.push((50.0, g));
        }
        assert_stays_in_tube(&Route::from_segments(&pieces, 1000.0), 0.0944, 0.0);
    }

    /// On a sine route the corners are points 25 m apart: between two of them the profile
    /// bends away from its chord by at most `|z''|·25²/8` (−5 ± 2 % over 1 km: |z''| =
    /// 0.02·2π/1000 = 1.26e-4 /m, 0.0098 m), the string's path stays in the tube within that.
    #[test]
    fn on_a_sine_route_the_string_stays_in_the_tube_within_the_chords_sag() {
        let route = Route::sine(-5.0, 2.0, 1000.0, 0.0, None);
        let sag = 0.02 * std::f64::consts::TAU / 1000.0 * SAMPLE_M * SAMPLE_M / 8.0;
        assert_stays_in_tube(&route, 0.047, sag);
    }

    /// Following the string from `(0, z(0))` metre by metre for 2.5 km (its slope at each
    /// metre), the path is never more than `w + slack` off the profile.
    fn assert_stays_in_tube(route: &Route, w: f64, slack: f64) {
        let z0 = route.elevation_at(0.0);
        let (mut x, mut y) = (0.0, z0);
        while x < 2500.0 {
            let s = slope_at(route, 0.0, z0, w, x + 0.5);
            x += 1.0;
            y += s;
            let off = (y - route.elevation_at(x)).abs();
            assert!(off <= w + slack + 1e-9, "{off} at {x}");
        }
    }
}

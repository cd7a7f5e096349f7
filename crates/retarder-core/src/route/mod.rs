//! Routes: grade and elevation over horizontal distance (docs/physics.md §8).
//!
//! The route's distance `x` is the **horizontal (map) distance**, as in GPX tracks and road
//! profiles, and `grade = 100·dz/dx` (so `θ = atan(grade/100)`, docs/physics.md §0). The vehicle
//! moves along the road at speed `v`, so `dx/dt = v·cos θ` and `dz/dt = v·sin θ`: the work of
//! gravity is exactly `m·g·(z_0 − z)`.
//!
//! Piecewise routes are a list of [`Segment`]s of constant grade (elevation linear in x); a
//! boundary is a discontinuity of the grade and is located as a solver event. A sine route is
//! smooth.

/// `(sin θ, cos θ)` of the slope angle θ = atan(grade/100) at `grade_percent`, without the
/// trigonometry: `sin θ = g/√(1 + g²)`, `cos θ = 1/√(1 + g²)`, g = grade/100.
pub fn slope_sin_cos(grade_percent: f64) -> (f64, f64) {
    let g = grade_percent / 100.0;
    let c = 1.0 / (1.0 + g * g).sqrt();
    (g * c, c)
}

pub mod profile;
pub mod taut_string;

pub use profile::{smooth_elevation, steep_piece, ProfilePoint, MAX_GRADE_PERCENT};
use serde::Serialize;

/// One piece of constant grade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Horizontal distance at the segment's start [m].
    pub start_m: f64,
    /// Horizontal length [m], > 0.
    pub length_m: f64,
    /// Grade 100·dz/dx [%], negative downhill.
    pub grade_percent: f64,
    /// Elevation at the segment's start [m].
    pub start_elevation_m: f64,
}

impl Segment {
    /// Horizontal distance at the segment's end [m].
    pub fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }
}

/// How the grade varies along the route.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RouteProfile {
    /// Piecewise-constant grade (constant grade, segments, CSV or GPX profiles).
    Segments {
        /// The pieces, contiguous and in order.
        segments: Vec<Segment>,
    },
    /// `grade(x) = mean + amplitude·sin(2π·x/wavelength + phase)` [%] (the paper's
    /// "variable slope").
    Sine {
        /// Mean grade [%].
        mean_percent: f64,
        /// Amplitude [%].
        amplitude_percent: f64,
        /// Wavelength in horizontal distance [m].
        wavelength_m: f64,
        /// Phase [rad].
        phase_rad: f64,
    },
}

/// How a route was given (`route.grade_percent`, `.segments`, `.sine`, `.profile` or a file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RouteForm {
    /// A constant grade.
    Constant,
    /// Segments of constant grade (also a CSV grade profile).
    Segments,
    /// A sine grade.
    Sine,
    /// Elevation points joined by straight lines (also a CSV elevation profile or a GPX track,
    /// after smoothing).
    Profile,
}

/// A route: its grade profile, its length and where it starts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Route {
    /// The grade profile.
    pub profile: RouteProfile,
    /// Horizontal length [m]; the run ends there. `None`: unbounded (constant or sine grade
    /// without `route.length_m`; the last segment then extends for ever).
    pub length_m: Option<f64>,
    /// Elevation at distance 0 [m].
    pub start_elevation_m: f64,
    /// Where the route came from (for summaries): "constant", "segments", "sine", a file name.
    pub source: String,
    /// How it was given.
    pub form: RouteForm,
    /// The elevation points of a [`RouteForm::Profile`] route (after smoothing), from which
    /// its segments were made.
    pub points: Option<Vec<ProfilePoint>>,
}

impl Route {
    /// A constant grade, unbounded unless `length_m` is given.
    pub fn constant(grade_percent: f64, length_m: Option<f64>) -> Self {
        let seg = Segment {
            start_m: 0.0,
            length_m: length_m.unwrap_or(f64::INFINITY),
            grade_percent,
            start_elevation_m: 0.0,
        };
        Self {
            profile: RouteProfile::Segments { segments: vec![seg] },
            length_m,
            start_elevation_m: 0.0,
            source: "constant".into(),
            form: RouteForm::Constant,
            points: None,
        }
    }

    /// Segments from `(length_m, grade_percent)` pairs starting at elevation `z0`.
    pub fn from_segments(pieces: &[(f64, f64)], z0: f64) -> Self {
        let mut segments = Vec::with_capacity(pieces.len());
        let (mut x, mut z) = (0.0, z0);
        for &(len, grade) in pieces {
            segments.push(Segment { start_m: x, length_m: len, grade_percent: grade, start_elevation_m: z });
            x += len;
            z += grade / 100.0 * len;
        }
        Self {
            profile: RouteProfile::Segments { segments },
            length_m: Some(x),
            start_elevation_m: z0,
            source: "segments".into(),
            form: RouteForm::Segments,
            points: None,
        }
    }

    /// Segments joining profile points `(x, z)` by straight lines (elevation profiles).
    /// Points must be strictly increasing in x (checked by the caller).
    pub fn from_elevation_points(points: &[ProfilePoint], source: &str) -> Self {
        let segments: Vec<Segment> = points
            .windows(2)
            .map(|w| Segment {
                start_m: w[0].distance_m - points[0].distance_m,
                length_m: w[1].distance_m - w[0].distance_m,
                grade_percent: 100.0 * (w[1].value - w[0].value) / (w[1].distance_m - w[0].distance_m),
                start_elevation_m: w[0].value,
            })
            .collect();
        let length = points[points.len() - 1].distance_m - points[0].distance_m;
        Self {
            profile: RouteProfile::Segments { segments },
            length_m: Some(length),
            start_elevation_m: points[0].value,
            source: source.into(),
            form: RouteForm::Profile,
            points: Some(points.to_vec()),
        }
    }

    /// A sine grade over distance.
    pub fn sine(
        mean_percent: f64,
        amplitude_percent: f64,
        wavelength_m: f64,
        phase_rad: f64,
        length_m: Option<f64>,
    ) -> Self {
        Self {
            profile: RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad },
            length_m,
            start_elevation_m: 0.0,
            source: "sine".into(),
            form: RouteForm::Sine,
            points: None,
        }
    }

    /// Number of pieces the solver treats as separate modes (1 for a sine route).
    pub fn piece_count(&self) -> usize {
        match &self.profile {
            RouteProfile::Segments { segments } => segments.len(),
            RouteProfile::Sine { .. } => 1,
        }
    }

    /// Index of the piece holding distance `x` (the last piece beyond the end).
    pub fn piece_at(&self, x: f64) -> usize {
        match &self.profile {
            RouteProfile::Segments { segments } => segments.partition_point(|s| s.end_m() <= x).min(segments.len() - 1),
            RouteProfile::Sine { .. } => 0,
        }
    }

    /// Distance at which `piece` ends [m] (infinite for the last piece of an unbounded route).
    pub fn piece_end(&self, piece: usize) -> f64 {
        match &self.profile {
            RouteProfile::Segments { segments } => {
                if piece + 1 == segments.len() {
                    f64::INFINITY
                } else {
                    segments[piece].end_m()
                }
            }
            RouteProfile::Sine { .. } => f64::INFINITY,
        }
    }

    /// Grade [%] at distance `x`, evaluated in `piece` (the piece held during a solver step).
    pub fn grade_in(&self, piece: usize, x: f64) -> f64 {
        match &self.profile {
            RouteProfile::Segments { segments } => segments[piece].grade_percent,
            RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad } => {
                mean_percent + amplitude_percent * (std::f64::consts::TAU * x / wavelength_m + phase_rad).sin()
            }
        }
    }

    /// Grade [%] at distance `x`.
    pub fn grade_at(&self, x: f64) -> f64 {
        self.grade_in(self.piece_at(x), x)
    }

    /// Elevation [m] at distance `x`.
    pub fn elevation_at(&self, x: f64) -> f64 {
        match &self.profile {
            RouteProfile::Segments { segments } => {
                let s = &segments[self.piece_at(x)];
                s.start_elevation_m + s.grade_percent / 100.0 * (x - s.start_m)
            }
            RouteProfile::Sine { mean_percent, amplitude_percent, wavelength_m, phase_rad } => {
                let k = std::f64::consts::TAU / wavelength_m;
                self.start_elevation_m + mean_percent / 100.0 * x
                    - amplitude_percent / 100.0 / k * ((k * x + phase_rad).cos() - phase_rad.cos())
            }
        }
    }

    /// The length the profile itself has [m]: the end of its last segment (infinite for an
    /// unbounded constant grade or a sine).
    pub fn own_length(&self) -> f64 {
        match (&self.profile, self.form) {
            (_, RouteForm::Constant | RouteForm::Sine) => f64::INFINITY,
            (RouteProfile::Segments { segments }, _) => segments.last().map_or(0.0, Segment::end_m),
            (RouteProfile::Sine { .. }, _) => f64::INFINITY,
        }
    }

    /// Moves the whole route up by `z0` (a constant grade or segments that start at 0 m).
    pub fn shift_elevation(&mut self, z0: f64) {
        self.start_elevation_m = z0;
        if let RouteProfile::Segments { segments } = &mut self.profile {
            for s in segments {
                s.start_elevation_m += z0;
            }
        }
    }

    /// Elevation at the route's end [m] (`None` when unbounded).
    pub fn end_elevation(&self) -> Option<f64> {
        self.length_m.map(|l| self.elevation_at(l))
    }

    /// Steepest descent on the route [%] (most negative grade; sampled for sine routes).
    pub fn steepest_grade(&self) -> f64 {
        match &self.profile {
            RouteProfile::Segments { segments } => {
                segments.iter().map(|s| s.grade_percent).fold(f64::INFINITY, f64::min)
            }
            RouteProfile::Sine { mean_percent, amplitude_percent, .. } => mean_percent - amplitude_percent.abs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn segments_accumulate_elevation() {
        let r = Route::from_segments(&[(1000.0, -5.0), (500.0, 2.0), (2000.0, -7.0)], 800.0);
        assert_eq!(r.length_m, Some(3500.0));
        // 800 − 50 + 10 − 140 = 620 m.
        assert_relative_eq!(r.end_elevation().unwrap(), 620.0, max_relative = 1e-12);
        assert_eq!(r.piece_at(999.0), 0);
        assert_eq!(r.piece_at(1000.0), 1);
        assert_eq!(r.piece_at(1e9), 2);
        assert_relative_eq!(r.elevation_at(1250.0), 800.0 - 50.0 + 5.0, max_relative = 1e-12);
    }

    #[test]
    fn sine_elevation_is_the_integral_of_the_grade() {
        let r = Route::sine(-3.0, 2.0, 800.0, 0.4, Some(5000.0));
        // Central difference of the closed-form elevation equals grade/100.
        for &x in &[0.0, 123.0, 777.0, 4321.0] {
            let h = 1e-3;
            let dz = (r.elevation_at(x + h) - r.elevation_at(x - h)) / (2.0 * h);
            assert_relative_eq!(dz, r.grade_at(x) / 100.0, epsilon = 1e-8);
        }
        assert_eq!(r.elevation_at(0.0), 0.0);
    }
}

#[cfg(test)]
mod slope_tests {
    /// The algebraic sine and cosine are the trigonometric ones of atan(grade/100).
    #[test]
    fn slope_sin_cos_is_the_trigonometry_of_the_grade() {
        for g in [-50.0, -12.5, -3.0, -0.01, 0.0, 0.7, 8.0, 50.0] {
            let th = (g / 100.0_f64).atan();
            let (s, c) = super::slope_sin_cos(g);
            assert!((s - th.sin()).abs() <= 2e-16 && (c - th.cos()).abs() <= 2e-16, "{g}: {s} {c}");
        }
    }
}

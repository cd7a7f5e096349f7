//! Frequency responses and stability margins.
//!
//! A transfer function is any `Fn(Complex) -> Complex` evaluated on `s = jω`. Gain margin: at
//! the phase crossover (phase −180°, found by bisection on a log grid) `GM = 1/|L|`; phase
//! margin: at the gain crossover (|L| = 1) `PM = 180° + ∠L`.

use nalgebra::Complex;
use serde::Serialize;

/// A complex number.
pub type C64 = Complex<f64>;

/// One frequency point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodePoint {
    /// Angular frequency [rad/s].
    pub omega_rad_s: f64,
    /// Magnitude [dB].
    pub magnitude_db: f64,
    /// Phase [deg], unwrapped along the grid.
    pub phase_deg: f64,
}

/// Logarithmically spaced frequencies.
pub fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64)).collect()
}

/// Bode data of `h` on `omegas`, with the phase unwrapped.
pub fn bode(h: impl Fn(C64) -> C64, omegas: &[f64]) -> Vec<BodePoint> {
    let mut out: Vec<BodePoint> = Vec::with_capacity(omegas.len());
    for &w in omegas {
        let z = h(C64::new(0.0, w));
        let mut ph = z.arg().to_degrees();
        if let Some(prev) = out.last() {
            while ph - prev.phase_deg > 180.0 {
                ph -= 360.0;
            }
            while ph - prev.phase_deg < -180.0 {
                ph += 360.0;
            }
        }
        out.push(BodePoint { omega_rad_s: w, magnitude_db: 20.0 * z.norm().log10(), phase_deg: ph });
    }
    out
}

/// Gain and phase margins of an open loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margins {
    /// Gain margin [-] (None: the phase never reaches −180°, infinite margin).
    pub gain_margin: Option<f64>,
    /// Gain margin [dB].
    pub gain_margin_db: Option<f64>,
    /// Phase crossover frequency [rad/s].
    pub phase_crossover_rad_s: Option<f64>,
    /// Phase margin [deg] (None: |L| never crosses 1).
    pub phase_margin_deg: Option<f64>,
    /// Gain crossover frequency [rad/s].
    pub gain_crossover_rad_s: Option<f64>,
}

/// Margins of `l` searched on `[lo, hi]` rad/s.
pub fn margins(l: impl Fn(C64) -> C64, lo: f64, hi: f64) -> Margins {
    let grid = logspace(lo, hi, 2000);
    let pts = bode(&l, &grid);
    let refine = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| {
        let (mut a, mut b) = (a.ln(), b.ln());
        let fa = f(a.exp());
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if (f(m.exp()) > 0.0) == (fa > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        (0.5 * (a + b)).exp()
    };
    // Phase relative to the grid's unwrapped branch.
    let mut pc = None;
    for w in pts.windows(2) {
        if (w[0].phase_deg + 180.0) * (w[1].phase_deg + 180.0) <= 0.0 && w[0].phase_deg != w[1].phase_deg {
            let (p0, w0) = (w[0].phase_deg, w[0].omega_rad_s);
            let f = |om: f64| {
                let mut ph = l(C64::new(0.0, om)).arg().to_degrees();
                while ph - p0 > 180.0 {
                    ph -= 360.0;
                }
                while ph - p0 < -180.0 {
                    ph += 360.0;
                }
                ph + 180.0
            };
            let _ = w0;
            pc = Some(refine(&f, w[0].omega_rad_s, w[1].omega_rad_s));
            break;
        }
    }
    let mut gc = None;
    for w in pts.windows(2) {
        if w[0].magnitude_db * w[1].magnitude_db <= 0.0 && w[0].magnitude_db != w[1].magnitude_db {
            let f = |om: f64| l(C64::new(0.0, om)).norm().ln();
            gc = Some(refine(&f, w[0].omega_rad_s, w[1].omega_rad_s));
            break;
        }
    }
    let gm = pc.map(|w| 1.0 / l(C64::new(0.0, w)).norm());
    let pm = gc.map(|w| {
        let i = pts.iter().position(|p| p.omega_rad_s >= w).unwrap_or(pts.len() - 1);
        let mut ph = l(C64::new(0.0, w)).arg().to_degrees();
        let reference = pts[i].phase_deg;
        while ph - reference > 180.0 {
            ph -= 360.0;
        }
        while ph - reference < -180.0 {
            ph += 360.0;
        }
        180.0 + ph
    });
    Margins {
        gain_margin: gm,
        gain_margin_db: gm.map(|g| 20.0 * g.log10()),
        phase_crossover_rad_s: pc,
        phase_margin_deg: pm,
        gain_crossover_rad_s: gc,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// L(s) = 1/(s(s+1)(s+2)): phase −180° at ω = √2 where |L| = 1/6, so GM = 6 (15.56 dB);
    /// |L| = 1 at ω = 0.4457, where ∠L = −90° − atan(0.4457) − atan(0.2229) = −126.6°: PM = 53.4°.
    #[test]
    fn textbook_margins() {
        let l = |s: C64| C64::new(1.0, 0.0) / (s * (s + 1.0) * (s + 2.0));
        let m = margins(l, 1e-3, 1e2);
        assert!((m.gain_margin.unwrap() - 6.0).abs() < 1e-6, "{m:?}");
        assert!((m.phase_crossover_rad_s.unwrap() - 2f64.sqrt()).abs() < 1e-6);
        let wc = m.gain_crossover_rad_s.unwrap();
        assert!((wc - 0.4457).abs() < 1e-3, "{wc}");
        let pm = 180.0 - 90.0 - wc.atan().to_degrees() - (wc / 2.0).atan().to_degrees();
        assert!((m.phase_margin_deg.unwrap() - pm).abs() < 1e-6 && (pm - 53.4).abs() < 0.1);
    }

    #[test]
    fn first_order_lag_has_infinite_gain_margin() {
        let m = margins(|s: C64| C64::new(5.0, 0.0) / (s + 1.0), 1e-3, 1e3);
        assert!(m.gain_margin.is_none());
        // |L| = 1 at ω = √24, PM = 180° − atan(√24).
        assert!((m.phase_margin_deg.unwrap() - (180.0 - 24f64.sqrt().atan().to_degrees())).abs() < 1e-6);
    }
}

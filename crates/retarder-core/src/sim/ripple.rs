//! The current's ripple while the constant-speed function holds its speed
//! (`speed_hold.current_ripple_a`, docs/control.md): a limit cycle shows as a current that
//! swings while the speed is held. The current is the one the unit asks for
//! (`current_request_a`), the coil's but for the driver's jump across the valve's overlap
//! (control::overlap): the jump moves the spool across the play and not the pressure, and at
//! one turn of the command per 10 s window it would set half the windows' range.
//!
//! The run is cut into windows of [`WINDOW_S`] on a grid from t = 0; in each window whose rows
//! all hold the speed (within the settling band of the set speed in force) and brake (a
//! current above 0), the ripple is the range (max − min) of the current's residual from its
//! least-squares line over the window: on a pass the grade changes and the current follows
//! it, a trend the line takes out, while a limit cycle's swing stays. The figure is the median
//! over those windows.

/// The ripple above which the verdict calls a held speed a limit cycle [A]: a twentieth of
/// the paper's 0–1 A working range, ten times what a settled dithered valve shows.
pub const LIMIT_CYCLE_A: f64 = 0.02;

/// Window length [s].
pub const WINDOW_S: f64 = 10.0;

/// One window: its index on the grid and its rows `(t, i)`, `None` once a row did not hold
/// the speed or brake.
type Window = (i64, Option<Vec<(f64, f64)>>);

/// The windows' ripples, row by row: the current window's rows only are kept.
#[derive(Debug, Clone, Default)]
pub struct RippleTracker {
    /// The window being filled.
    window: Option<Window>,
    /// Every finished window: its start [s] and its ripple [A].
    done: Vec<(f64, f64)>,
}

impl RippleTracker {
    /// Adds the row at time `t` with coil current `i`; `held`: the speed within the band.
    pub fn push(&mut self, t: f64, i: f64, held: bool) {
        let k = (t / WINDOW_S).floor() as i64;
        if self.window.as_ref().is_some_and(|w| w.0 != k) {
            self.finish();
        }
        let (_, rows) = self.window.get_or_insert((k, Some(Vec::new())));
        if i <= 0.0 || !held {
            *rows = None;
        } else if let Some(rows) = rows {
            rows.push((t, i));
        }
    }

    fn finish(&mut self) {
        if let Some((k, Some(rows))) = self.window.take() {
            if let Some(r) = detrended_range(&rows) {
                self.done.push((k as f64 * WINDOW_S, r));
            }
        }
    }

    /// The median ripple of the windows that held and braked throughout [A]; `None` without
    /// such a window.
    pub fn median(&self) -> Option<f64> {
        let mut me = self.clone();
        me.finish();
        let mut r: Vec<f64> = me.done.iter().map(|w| w.1).collect();
        if r.is_empty() {
            return None;
        }
        r.sort_by(f64::total_cmp);
        let n = r.len();
        Some(if n % 2 == 1 { r[n / 2] } else { 0.5 * (r[n / 2 - 1] + r[n / 2]) })
    }
}

/// The range of `y − (a + b·t)` for the least-squares line through `(t, y)` (at least 3 rows).
pub fn detrended_range(rows: &[(f64, f64)]) -> Option<f64> {
    if rows.len() < 3 {
        return None;
    }
    let n = rows.len() as f64;
    let (mt, my) = rows.iter().fold((0.0, 0.0), |(a, b), r| (a + r.0 / n, b + r.1 / n));
    let (sxx, sxy) = rows.iter().fold((0.0, 0.0), |(a, b), r| (a + (r.0 - mt).powi(2), b + (r.0 - mt) * (r.1 - my)));
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let (lo, hi) = rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
        let e = r.1 - my - slope * (r.0 - mt);
        (lo.min(e), hi.max(e))
    });
    Some(hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trend_is_no_ripple_and_a_swing_is() {
        // A ramp: no ripple; a ramp with a ±0.03 A sine of 2 s period: 0.06 A (five periods a
        // window, so the line hardly tilts with it: by 1.2 mA/s at most, 0.066 A).
        let mut ramp = RippleTracker::default();
        let mut cycle = RippleTracker::default();
        for k in 0..=400 {
            let t = 0.1 * k as f64;
            ramp.push(t, 0.3 + 0.01 * t, true);
            cycle.push(t, 0.5 + 0.01 * t + 0.03 * (std::f64::consts::PI * t).sin(), true);
        }
        assert!(ramp.median().unwrap() < 1e-12);
        let r = cycle.median().unwrap();
        assert!((r - 0.06).abs() < 0.01, "{r}");
        // A window where the brake is off, or the speed not held, at some row does not count.
        let mut off = RippleTracker::default();
        for k in 0..=200 {
            off.push(0.1 * k as f64, if k == 50 { 0.0 } else { 0.4 }, k != 150);
        }
        assert_eq!(off.median(), None);
        off.push(30.0, 0.4, true);
        off.push(30.5, 0.5, true);
        off.push(31.0, 0.4, true);
        assert!((off.median().unwrap() - 0.1).abs() < 1e-12);
    }
}

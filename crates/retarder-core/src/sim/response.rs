//! Figures of step and staircase responses (valve and brake levels).
//!
//! - Step: initial and final value, rise time 10–90 %, t95 (the last time the response is
//!   outside ±5 % of the change around the final value, after the step), overshoot (beyond
//!   the final value, in % of the change).
//! - Staircase: the steady value at the end of each held level; the static gain is the slope
//!   of the least-squares line through (input, output); the linearity is the largest
//!   deviation from that line in % of the output span; the hysteresis is the largest
//!   difference between rising and falling passes at equal inputs, in % of the span.

use serde::Serialize;

/// Figures of one step response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct StepMetrics {
    /// Time of the step [s].
    pub step_time_s: f64,
    /// Value just before the step.
    pub initial_value: f64,
    /// Value at the end of the record.
    pub final_value: f64,
    /// Time from 10 % to 90 % of the change [s] (None if not reached).
    pub rise_time_10_90_s: Option<f64>,
    /// Time after the step until the response stays within ±5 % of the change [s].
    pub t95_s: Option<f64>,
    /// Overshoot beyond the final value, % of the change.
    pub overshoot_percent: f64,
}

/// First time after `i0` at which `y` crosses `level` in the direction of the change
/// (linear interpolation between rows).
fn crossing(t: &[f64], y: &[f64], i0: usize, level: f64, up: bool) -> Option<f64> {
    (i0..t.len() - 1).find_map(|i| {
        let (a, b) = (y[i], y[i + 1]);
        let hit = if up { a < level && b >= level } else { a > level && b <= level };
        hit.then(|| t[i] + (level - a) / (b - a) * (t[i + 1] - t[i]))
    })
}

/// Smallest change, relative to the largest excursion from the initial value, for which the
/// step figures are defined.
pub const MIN_CHANGE_OF_EXCURSION: f64 = 0.01;

/// Step metrics of `y(t)` for a step at `t_step`, measured until `t_end`; `Err(reason)` when
/// they are not defined for this record: no rows on both sides of the step, no change, or a
/// change under 1 % of the largest excursion (a response that goes somewhere and comes back,
/// whose overshoot "in % of the change" would be meaninglessly large).
pub fn step_metrics(t: &[f64], y: &[f64], t_step: f64, t_end: f64) -> Result<StepMetrics, String> {
    let none = || format!("the record has no output rows on both sides of the step at {t_step} s");
    let i0 = t.iter().rposition(|&ti| ti <= t_step).ok_or_else(none)?;
    let i1 = t.iter().rposition(|&ti| ti <= t_end).ok_or_else(none)?;
    if i1 <= i0 + 1 {
        return Err(none());
    }
    let (t, y) = (&t[..=i1], &y[..=i1]);
    let (y0, yf) = (y[i0], y[i1]);
    let change = yf - y0;
    let excursion = y[i0..].iter().map(|v| (v - y0).abs()).fold(0.0, f64::max);
    if change.abs() < 1e-12 * (y0.abs() + yf.abs()).max(1e-300) {
        return Err(format!("the value does not change (it ends at its initial {y0:e})"));
    }
    if change.abs() < MIN_CHANGE_OF_EXCURSION * excursion {
        return Err(format!(
            "the value comes back near its start: its change {change:.3e} is under {} % of its largest excursion {excursion:.3e}",
            100.0 * MIN_CHANGE_OF_EXCURSION
        ));
    }
    let up = change > 0.0;
    let t10 = crossing(t, y, i0, y0 + 0.1 * change, up);
    let t90 = crossing(t, y, i0, y0 + 0.9 * change, up);
    let band = 0.05 * change.abs();
    let last_out = (i0..y.len()).rev().find(|&i| (y[i] - yf).abs() > band);
    let t95 = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < y.len() => Some(t[i + 1] - t_step),
        Some(_) => None,
    };
    let peak = if up {
        y[i0..].iter().copied().fold(f64::NEG_INFINITY, f64::max)
    } else {
        y[i0..].iter().copied().fold(f64::INFINITY, f64::min)
    };
    let overshoot = ((peak - yf) / change * 100.0).max(0.0);
    Ok(StepMetrics {
        step_time_s: t_step,
        initial_value: y0,
        final_value: yf,
        rise_time_10_90_s: t10.zip(t90).map(|(a, b)| b - a),
        t95_s: t95,
        overshoot_percent: overshoot,
    })
}

/// Static characteristic from a staircase.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct StaircaseMetrics {
    /// (input, steady output) at the end of each level, in order.
    pub levels: Vec<(f64, f64)>,
    /// Slope of the least-squares line (output per input).
    pub static_gain: f64,
    /// Output of the line at input 0.
    pub offset: f64,
    /// Largest deviation from the line, % of the output span.
    pub linearity_percent: f64,
    /// Largest rising–falling difference at equal inputs, % of the output span (None if the
    /// staircase does not come back down).
    pub hysteresis_percent: Option<f64>,
}

/// Metrics of a staircase given the (input, steady output) pairs in the order visited.
pub fn staircase_metrics(levels: &[(f64, f64)]) -> Option<StaircaseMetrics> {
    if levels.len() < 2 {
        return None;
    }
    let n = levels.len() as f64;
    let mx = levels.iter().map(|l| l.0).sum::<f64>() / n;
    let my = levels.iter().map(|l| l.1).sum::<f64>() / n;
    let sxx: f64 = levels.iter().map(|l| (l.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let gain = levels.iter().map(|l| (l.0 - mx) * (l.1 - my)).sum::<f64>() / sxx;
    let offset = my - gain * mx;
    let (lo, hi) = levels.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| (a.min(l.1), b.max(l.1)));
    let span = (hi - lo).max(1e-300);
    let dev = levels.iter().map(|l| (l.1 - (offset + gain * l.0)).abs()).fold(0.0, f64::max);
    // Rising and falling passes: pair equal inputs visited on the way up and on the way down.
    let peak = levels.iter().enumerate().max_by(|a, b| a.1 .0.total_cmp(&b.1 .0)).map(|(i, _)| i).unwrap_or(0);
    let (rising, falling) = levels.split_at(peak + 1);
    let hyst = falling
        .iter()
        .filter_map(|f| rising.iter().find(|r| (r.0 - f.0).abs() < 1e-12).map(|r| (r.1 - f.1).abs()))
        .fold(None, |acc: Option<f64>, d| Some(acc.map_or(d, |a| a.max(d))));
    Some(StaircaseMetrics {
        levels: levels.to_vec(),
        static_gain: gain,
        offset,
        linearity_percent: 100.0 * dev / span,
        hysteresis_percent: hyst.map(|h| 100.0 * h / span),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_step_figures() {
        // y = 1 − e^(−t/τ), τ = 2: rise 10–90 % = τ·ln 9 = 4.394 s, t95 = τ·ln 20 = 5.991 s.
        let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|&ti| if ti < 1.0 { 0.0 } else { 1.0 - (-(ti - 1.0) / 2.0).exp() }).collect();
        let m = step_metrics(&t, &y, 1.0, 40.0).unwrap();
        assert!((m.rise_time_10_90_s.unwrap() - 2.0 * 9f64.ln()).abs() < 1e-3);
        assert!((m.t95_s.unwrap() - 2.0 * 20f64.ln()).abs() < 0.02);
        assert!(m.overshoot_percent < 1e-9);
    }

    #[test]
    fn a_response_that_comes_back_has_no_step_figures() {
        // A port that opens to 1e-5 m² and closes again to 1e-12 m²: the "change" is 1e-7 of
        // the excursion; an overshoot of ~1e9 % would be a lie.
        let t: Vec<f64> = (0..=300).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&ti| if ti <= 0.5 { 0.0 } else { 1e-5 * 20.0 * (ti - 0.5) * (-(ti - 0.5) * 20.0).exp() + 1e-12 })
            .collect();
        let e = step_metrics(&t, &y, 0.5, 3.0).unwrap_err();
        assert!(e.contains("comes back"), "{e}");
        let flat = vec![2.0; t.len()];
        assert!(step_metrics(&t, &flat, 0.5, 3.0).unwrap_err().contains("does not change"));
        assert!(step_metrics(&t, &y, 5.0, 3.0).is_err());
    }

    #[test]
    fn staircase_with_hysteresis() {
        let up = [(0.0, 0.0), (0.5, 1.0), (1.0, 2.0)];
        let down = [(0.5, 1.2), (0.0, 0.2)];
        let levels: Vec<_> = up.iter().chain(down.iter()).copied().collect();
        let m = staircase_metrics(&levels).unwrap();
        assert!((m.hysteresis_percent.unwrap() - 10.0).abs() < 1e-9);
        assert!(m.static_gain > 1.9 && m.static_gain < 2.1);
    }
}

//! `retarder identify`: parameters fitted to a measured time series by bounded
//! Levenberg–Marquardt least squares.
//!
//! The residuals are the model's output columns minus the measured ones at the measured times
//! (the model's rows interpolated linearly), each column divided by its measured standard
//! deviation so that columns of different units weigh alike. The Jacobian is by forward
//! differences, one run per parameter (the runs at `rtol` 1e-9 so that the differences are
//! not the solver's noise). At the optimum the covariance is `s²·(JᵀJ)⁻¹` with
//! `s² = SSR/(m − n)`; the standard errors are its diagonal's roots, the correlations its
//! normalised entries. A parameter the data cannot determine is reported: a correlation above
//! 0.99 with another, a condition number of the normalised `JᵀJ` above 1e8, or a standard
//! error above the value itself.

use super::dense::{inverse, solve, symmetric_eigenvalues};
use super::knob::Knob;
use anyhow::{bail, Context, Result};
use retarder_core::scenario::Scenario;
use retarder_core::sim::{run_level, TimeSeries};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A measured time series: `time_s` and named columns.
#[derive(Debug, Clone)]
pub struct Measured {
    /// Times [s], increasing.
    pub time_s: Vec<f64>,
    /// The columns fitted, named as the model's output columns.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Measured {
    /// Reads a CSV with a `time_s` column; `wanted` names the columns to fit (None: every
    /// other column).
    pub fn read(path: &Path, wanted: Option<&[String]>) -> Result<Self> {
        let label = path.display();
        let mut r = csv::Reader::from_path(path).with_context(|| format!("cannot read {label}"))?;
        let header: Vec<String> = r.headers()?.iter().map(|h| h.trim().to_string()).collect();
        let Some(jt) = header.iter().position(|h| h == "time_s") else {
            bail!("{label}: no column time_s (the measured times, in s); its columns: {}", header.join(", "));
        };
        let names: Vec<String> = match wanted {
            Some(w) => w.to_vec(),
            None => header.iter().filter(|h| *h != "time_s").cloned().collect(),
        };
        let mut idx = Vec::new();
        for n in &names {
            match header.iter().position(|h| h == n) {
                Some(j) => idx.push(j),
                None => bail!("{label}: no column {n}; its columns: {}", header.join(", ")),
            }
        }
        if idx.is_empty() {
            bail!("{label}: no measured column besides time_s");
        }
        let mut t = Vec::new();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); idx.len()];
        for (line, rec) in r.records().enumerate() {
            let rec = rec.with_context(|| format!("{label}: a broken row"))?;
            let num = |j: usize, name: &str| -> Result<f64> {
                let s = rec.get(j).unwrap_or("").trim();
                s.parse::<f64>().ok().filter(|v| v.is_finite()).with_context(|| {
                    format!("{label}:{}: column {name}: expected a finite number, got `{s}`", line + 2)
                })
            };
            let ti = num(jt, "time_s")?;
            if t.last().is_some_and(|&p| ti <= p) {
                bail!(
                    "{label}:{}: time_s must increase (got {ti} after {})",
                    line + 2,
                    t.last().copied().unwrap_or(0.0)
                );
            }
            t.push(ti);
            for (k, &j) in idx.iter().enumerate() {
                cols[k].push(num(j, &names[k])?);
            }
        }
        if t.len() < 3 {
            bail!("{label}: fewer than 3 rows");
        }
        Ok(Self { time_s: t, columns: names.into_iter().zip(cols).collect() })
    }
}

/// The value of a column of `s` at time `t`, linearly between rows.
fn interpolate(time: &[f64], y: &[f64], t: f64) -> f64 {
    let k = time.partition_point(|&x| x <= t);
    if k == 0 {
        return y[0];
    }
    if k >= time.len() {
        return y[time.len() - 1];
    }
    let (t0, t1) = (time[k - 1], time[k]);
    y[k - 1] + (y[k] - y[k - 1]) * (t - t0) / (t1 - t0)
}

/// A fitted parameter (`fit.json` → `parameters.KEY`).
#[derive(Debug, Clone, Serialize)]
pub struct Fitted {
    /// The fitted value.
    pub value: f64,
    /// Its standard error (null: not determined by the data).
    pub std_error: Option<f64>,
    /// Where the fit started (the scenario's value).
    pub initial: f64,
    /// Its unit.
    pub unit: &'static str,
    /// The bounds the fit kept to.
    pub bounds: [f64; 2],
}

/// What `fit.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    /// The parameters.
    pub parameters: BTreeMap<String, Fitted>,
    /// RMS of the residuals, each in units of its column's measured standard deviation [-].
    pub residual_rms: f64,
    /// RMS of the residuals of each column, in the column's unit.
    pub residual_rms_by_column: BTreeMap<String, f64>,
    /// Correlations of the parameters (in the order of `keys`).
    pub correlations: Vec<Vec<f64>>,
    /// The parameters' order in `correlations`.
    pub keys: Vec<String>,
    /// Condition number of the normalised JᵀJ [-].
    pub condition_number: f64,
    /// Levenberg–Marquardt iterations and model runs.
    pub iterations: usize,
    /// Model runs.
    pub evaluations: usize,
    /// Whether the steps became negligible (else the iteration limit ended it).
    pub converged: bool,
    /// What the data cannot determine, one line each.
    pub warnings: Vec<String>,
}

/// The model's residuals at `theta`.
struct Problem<'a> {
    base: Scenario,
    knobs: &'a [Knob],
    data: &'a Measured,
    scales: Vec<f64>,
}

impl Problem<'_> {
    fn run(&self, theta: &[f64]) -> Result<TimeSeries> {
        let mut sc = self.base.clone();
        for (k, &v) in self.knobs.iter().zip(theta) {
            k.set(&mut sc, v);
        }
        let r = run_level(&sc, &mut |_| {}).map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(r.series().clone())
    }

    /// Scaled residuals (model − measured)/scale, column after column; None if the run fails.
    fn residuals(&self, theta: &[f64]) -> Option<Vec<f64>> {
        let s = self.run(theta).ok()?;
        let time = s.column("time_s");
        let mut r = Vec::new();
        for ((name, y), scale) in self.data.columns.iter().zip(&self.scales) {
            let model = s.column(name);
            for (t, m) in self.data.time_s.iter().zip(y) {
                r.push((interpolate(&time, &model, *t) - m) / scale);
            }
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }
}

fn ssr(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Fits `knobs` of `base` to `data`.
pub fn identify(base: &Scenario, knobs: &[Knob], data: &Measured) -> Result<(Fit, TimeSeries)> {
    let mut sc = base.clone();
    let t_end = *data.time_s.last().unwrap_or(&1.0);
    if t_end > sc.simulation.duration_s + 1e-9 {
        sc.simulation.duration_s = t_end;
    }
    let dt_data = data.time_s.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    sc.simulation.output_interval_s = sc.simulation.output_interval_s.min(dt_data).max(1e-6);
    sc.simulation.solver.rtol = sc.simulation.solver.rtol.min(1e-9);
    sc.simulation.solver.atol = sc.simulation.solver.atol.min(1e-9);
    // The model must have every measured column.
    let probe = run_level(&sc, &mut |_| {}).map_err(|e| anyhow::anyhow!("the scenario does not run: {e}"))?;
    for (name, _) in &data.columns {
        if probe.series().index(name).is_none() {
            bail!("the model has no output column {name}; its columns: {}", probe.series().columns.join(", "));
        }
    }
    let scales: Vec<f64> = data
        .columns
        .iter()
        .map(|(_, y)| {
            let mean = y.iter().sum::<f64>() / y.len() as f64;
            let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
            sd.max(1e-12 * y.iter().fold(0.0f64, |a, v| a.max(v.abs()))).max(1e-300)
        })
        .collect();
    let problem = Problem { base: sc.clone(), knobs, data, scales: scales.clone() };
    let n = knobs.len();
    let mut theta: Vec<f64> = knobs.iter().map(|k| k.get(&sc).clamp(k.lo, k.hi)).collect();
    let initial = theta.clone();
    let mut evaluations = 1;
    let mut r = problem.residuals(&theta).context("the model does not run at the starting values")?;
    let m = r.len();
    if m <= n {
        bail!("{m} measured values cannot determine {n} parameters");
    }
    let mut lambda = 1e-3;
    let (mut iterations, mut converged) = (0, false);
    let mut jac = vec![vec![0.0; n]; m];
    while iterations < 50 {
        iterations += 1;
        // Forward differences, stepping inwards at an upper bound.
        for (j, k) in knobs.iter().enumerate() {
            let h0 = 1e-5 * theta[j].abs().max(1e-3 * (k.hi - k.lo).abs().clamp(1e-9, 1.0));
            let h = if theta[j] + h0 > k.hi { -h0 } else { h0 };
            let mut tp = theta.clone();
            tp[j] += h;
            evaluations += 1;
            let rp =
                problem.residuals(&tp).with_context(|| format!("the model fails next to {} = {}", k.key, theta[j]))?;
            for i in 0..m {
                jac[i][j] = (rp[i] - r[i]) / h;
            }
        }
        let a: Vec<Vec<f64>> =
            (0..n).map(|p| (0..n).map(|q| (0..m).map(|i| jac[i][p] * jac[i][q]).sum()).collect()).collect();
        let g: Vec<f64> = (0..n).map(|p| (0..m).map(|i| jac[i][p] * r[i]).sum()).collect();
        let s0 = ssr(&r);
        let mut improved = false;
        let mut small_step = false;
        while lambda < 1e12 {
            let mut damped = a.clone();
            for p in 0..n {
                damped[p][p] += lambda * a[p][p].max(1e-30);
            }
            let Some(delta) = solve(&damped, &g.iter().map(|x| -x).collect::<Vec<_>>()) else {
                lambda *= 10.0;
                continue;
            };
            let tn: Vec<f64> =
                theta.iter().zip(&delta).zip(knobs).map(|((t, d), k)| (t + d).clamp(k.lo, k.hi)).collect();
            small_step = tn.iter().zip(&theta).all(|(a, b)| (a - b).abs() <= 1e-10 * b.abs().max(1e-12));
            evaluations += 1;
            match problem.residuals(&tn) {
                Some(rn) if ssr(&rn) < s0 => {
                    let gain = (s0 - ssr(&rn)) / s0.max(1e-300);
                    theta = tn;
                    r = rn;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    small_step |= gain < 1e-12;
                    break;
                }
                _ => lambda *= 4.0,
            }
            if small_step {
                break;
            }
        }
        if !improved || small_step {
            converged = true;
            break;
        }
    }
    // Statistics at the optimum (with the last Jacobian).
    let a: Vec<Vec<f64>> =
        (0..n).map(|p| (0..n).map(|q| (0..m).map(|i| jac[i][p] * jac[i][q]).sum()).collect()).collect();
    let s2 = ssr(&r) / (m - n) as f64;
    let d: Vec<f64> = (0..n).map(|p| a[p][p].max(1e-300).sqrt()).collect();
    let normalised: Vec<Vec<f64>> = (0..n).map(|p| (0..n).map(|q| a[p][q] / (d[p] * d[q])).collect()).collect();
    let ev = symmetric_eigenvalues(&normalised);
    let condition = if ev[0] > 0.0 { ev[n - 1] / ev[0] } else { f64::INFINITY };
    let cov = inverse(&a)
        .map(|inv| inv.iter().map(|row| row.iter().map(|x| x * s2).collect::<Vec<f64>>()).collect::<Vec<_>>());
    let mut warnings = Vec::new();
    let std: Vec<Option<f64>> =
        (0..n).map(|p| cov.as_ref().map(|c| c[p][p]).filter(|v| v.is_finite() && *v >= 0.0).map(f64::sqrt)).collect();
    let correlations: Vec<Vec<f64>> = (0..n)
        .map(|p| {
            (0..n)
                .map(|q| match (&cov, std[p], std[q]) {
                    (Some(c), Some(sp), Some(sq)) if sp > 0.0 && sq > 0.0 => c[p][q] / (sp * sq),
                    _ => f64::NAN,
                })
                .collect()
        })
        .collect();
    if condition > 1e8 || cov.is_none() {
        warnings.push(format!(
            "the data cannot tell the parameters apart (condition number {condition:.1e} of the normalised information matrix): fix some, or measure what moves them differently"
        ));
    }
    for p in 0..n {
        for q in p + 1..n {
            if correlations[p][q].abs() > 0.99 {
                warnings.push(format!(
                    "{} and {} are correlated {:.4}: the data determine a combination of them, not each",
                    knobs[p].key, knobs[q].key, correlations[p][q]
                ));
            }
        }
        match std[p] {
            Some(s) if s >= theta[p].abs() => warnings.push(format!(
                "{} is not identifiable from the data: its standard error {s:.3e} is above its value {:.3e}",
                knobs[p].key, theta[p]
            )),
            None => warnings.push(format!("{} has no standard error (singular information matrix)", knobs[p].key)),
            _ => {}
        }
    }
    let fitted = problem.run(&theta)?;
    let mut by_column = BTreeMap::new();
    let per = data.time_s.len();
    for (k, ((name, _), scale)) in data.columns.iter().zip(&scales).enumerate() {
        let part = &r[k * per..(k + 1) * per];
        by_column.insert(name.clone(), (ssr(part) / per as f64).sqrt() * scale);
    }
    let parameters = knobs
        .iter()
        .enumerate()
        .map(|(p, k)| {
            (
                k.key.clone(),
                Fitted { value: theta[p], std_error: std[p], initial: initial[p], unit: k.unit, bounds: [k.lo, k.hi] },
            )
        })
        .collect();
    let fit = Fit {
        parameters,
        residual_rms: (ssr(&r) / m as f64).sqrt(),
        residual_rms_by_column: by_column,
        correlations,
        keys: knobs.iter().map(|k| k.key.clone()).collect(),
        condition_number: condition,
        iterations,
        evaluations,
        converged,
        warnings,
    };
    Ok((fit, fitted))
}

/// The model's value of every measured column at the measured times.
pub fn model_at(fitted: &TimeSeries, data: &Measured) -> Vec<(String, Vec<f64>)> {
    let time = fitted.column("time_s");
    data.columns
        .iter()
        .map(|(name, _)| {
            let y = fitted.column(name);
            (name.clone(), data.time_s.iter().map(|&t| interpolate(&time, &y, t)).collect())
        })
        .collect()
}

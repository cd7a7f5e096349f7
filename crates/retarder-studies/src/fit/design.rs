//! `retarder design`: the best values of bounded parameters for a goal on a run's summary
//! figures, under constraints on others.
//!
//! The method is Nelder–Mead on the unit cube of the parameters (each mapped from its bounds;
//! a whole-number parameter is rounded when the scenario is built, so the search sees a
//! staircase, which Nelder–Mead, needing no derivatives, copes with). A design that breaks a
//! constraint, or whose run fails, ranks below every design that keeps them (by its total
//! relative violation), so the search walks into the feasible region and then minimises. A
//! simplex stops when it has shrunk below 1e-4 of the ranges; a figure read on the output grid
//! is a staircase on which it can stall, so the search restarts around the best with a smaller
//! simplex while that still helps, up to the evaluation budget.
//! Every design evaluated is remembered (a whole-number parameter makes repeats common).

use super::knob::Knob;
use anyhow::{bail, Result};
use retarder_core::scenario::Scenario;
use retarder_core::sim::{run_level_into, Discard};
use serde::Serialize;
use std::collections::HashMap;

/// What to optimise.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// Make the figure as small as possible.
    Minimize(String),
    /// As large as possible.
    Maximize(String),
    /// As close to the value as possible (|figure − value|).
    Target(String, f64),
}

impl Goal {
    /// The figure it reads.
    pub fn figure(&self) -> &str {
        match self {
            Goal::Minimize(f) | Goal::Maximize(f) | Goal::Target(f, _) => f,
        }
    }

    /// The value minimised.
    fn cost(&self, v: f64) -> f64 {
        match self {
            Goal::Minimize(_) => v,
            Goal::Maximize(_) => -v,
            Goal::Target(_, t) => (v - t).abs(),
        }
    }
}

/// A constraint `figure <= value` or `figure >= value`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Constraint {
    /// The summary figure (dotted).
    pub figure: String,
    /// `<=` (true) or `>=`.
    pub at_most: bool,
    /// The limit.
    pub limit: f64,
}

impl Constraint {
    /// Parses `FIGURE<=VALUE` or `FIGURE>=VALUE`.
    pub fn parse(arg: &str) -> Result<Self> {
        let (figure, at_most, limit) = if let Some((f, v)) = arg.split_once("<=") {
            (f, true, v)
        } else if let Some((f, v)) = arg.split_once(">=") {
            (f, false, v)
        } else {
            bail!("--subject-to {arg}: expected FIGURE<=VALUE or FIGURE>=VALUE, e.g. brake.response_time_90_s<=1");
        };
        let limit: f64 = limit
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--subject-to {arg}: `{}` is not a number", limit.trim()))?;
        Ok(Self { figure: figure.trim().to_string(), at_most, limit })
    }

    /// How far `v` breaks it, relative to the limit (0: kept).
    fn violation(&self, v: f64) -> f64 {
        let scale = self.limit.abs().max(1e-12);
        let over = if self.at_most { v - self.limit } else { self.limit - v };
        (over / scale).max(0.0)
    }
}

/// A summary figure by its dotted key (None: absent or null).
pub fn figure(summary: &serde_json::Value, key: &str) -> Option<f64> {
    let v = key.split('.').try_fold(summary, |v, k| v.get(k))?;
    v.as_f64().or_else(|| v.as_bool().map(|b| f64::from(u8::from(b))))
}

/// One evaluated design.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluated {
    /// The parameters' values.
    pub values: std::collections::BTreeMap<String, f64>,
    /// The goal's figure (null: the run failed or has no such figure).
    pub objective: Option<f64>,
    /// Each constraint's figure.
    pub constraints: std::collections::BTreeMap<String, Option<f64>>,
    /// Whether every constraint holds.
    pub feasible: bool,
    /// Why the run failed, if it did.
    pub error: Option<String>,
}

/// The problem: a base scenario, the parameters, the goal, the constraints.
pub struct Problem<'a> {
    /// The scenario the designs change.
    pub base: &'a Scenario,
    /// Companion scenarios judged with it, by name: each design sets the parameters in them
    /// too, and their figures are read as `NAME.figure` (a staircase for the static curve
    /// beside a step for the response, say).
    pub also: Vec<(String, Scenario)>,
    /// The parameters.
    pub knobs: &'a [Knob],
    /// The goal.
    pub goal: Goal,
    /// The constraints.
    pub constraints: Vec<Constraint>,
}

impl Problem<'_> {
    /// Runs the design `values` (in the knobs' units, already set in `sc`) and reads its
    /// figures, with the companions' under their names.
    pub fn evaluate_scenario(&self, sc: &Scenario, values: &[f64]) -> Evaluated {
        self.evaluate_with(sc, values, &|_| {})
    }

    /// As [`Problem::evaluate_scenario`], with `tweak` applied to each companion as well (a
    /// reference design's port shape).
    pub fn evaluate_with(&self, sc: &Scenario, values: &[f64], tweak: &dyn Fn(&mut Scenario)) -> Evaluated {
        let names = self.knobs.iter().map(|k| k.key.clone());
        let values_map = names.zip(values.iter().copied()).collect();
        let run = |sc: &Scenario| -> Result<serde_json::Value, String> {
            sc.check().map_err(|i| i.iter().map(|x| x.to_string()).collect::<Vec<_>>().join("; "))?;
            run_level_into(sc, &mut |_| {}, &mut Discard).map(|r| r.summary_json()).map_err(|e| e.to_string())
        };
        let outcome = run(sc).and_then(|mut s| {
            for (name, other) in &self.also {
                let mut o = other.clone();
                tweak(&mut o);
                for (k, &v) in self.knobs.iter().zip(values) {
                    k.set(&mut o, v);
                }
                let so = run(&o).map_err(|e| format!("{name}: {e}"))?;
                if let Some(m) = s.as_object_mut() {
                    m.insert(name.clone(), so);
                }
            }
            Ok(s)
        });
        match outcome {
            Ok(s) => {
                let constraints: std::collections::BTreeMap<String, Option<f64>> =
                    self.constraints.iter().map(|c| (c.figure.clone(), figure(&s, &c.figure))).collect();
                let feasible =
                    self.constraints.iter().all(|c| figure(&s, &c.figure).is_some_and(|v| c.violation(v) == 0.0));
                Evaluated {
                    values: values_map,
                    objective: figure(&s, self.goal.figure()),
                    constraints,
                    feasible,
                    error: None,
                }
            }
            Err(e) => Evaluated {
                values: values_map,
                objective: None,
                constraints: Default::default(),
                feasible: false,
                error: Some(e),
            },
        }
    }

    fn scenario(&self, values: &[f64]) -> (Scenario, Vec<f64>) {
        let mut sc = self.base.clone();
        for (k, &v) in self.knobs.iter().zip(values) {
            k.set(&mut sc, v);
        }
        let actual = self.knobs.iter().map(|k| k.get(&sc)).collect();
        (sc, actual)
    }

    /// The rank of an evaluation (lower is better): the goal's cost if feasible, else above
    /// every feasible design by the total violation.
    fn rank(&self, e: &Evaluated) -> f64 {
        const INFEASIBLE: f64 = 1e30;
        let Some(obj) = e.objective else { return INFEASIBLE * 10.0 };
        if e.feasible {
            return self.goal.cost(obj);
        }
        let v: f64 = self
            .constraints
            .iter()
            .map(|c| e.constraints.get(&c.figure).copied().flatten().map_or(1e3, |x| c.violation(x)))
            .sum();
        INFEASIBLE * (1.0 + v.min(1e6))
    }
}

/// The result of a design.
#[derive(Debug, Clone, Serialize)]
pub struct Design {
    /// The best design found (`design.json` → `best`).
    pub best: Evaluated,
    /// Designs evaluated (runs).
    pub evaluations: usize,
    /// Whether the simplex shrank below the tolerance (else the budget ended it).
    pub converged: bool,
    /// The start (the scenario's values).
    pub start: Evaluated,
}

/// Minimises over the unit cube with Nelder–Mead, at most `budget` runs.
pub fn design(problem: &Problem<'_>, budget: usize) -> Result<Design> {
    let n = problem.knobs.len();
    if n == 0 {
        bail!("give at least one --over KEY=LO:HI");
    }
    for k in problem.knobs {
        if !(k.lo.is_finite() && k.hi.is_finite()) || k.lo >= k.hi {
            bail!("--over {}: give finite bounds LO < HI", k.key);
        }
    }
    let to_values = |u: &[f64]| -> Vec<f64> {
        problem.knobs.iter().zip(u).map(|(k, &x)| k.lo + x.clamp(0.0, 1.0) * (k.hi - k.lo)).collect()
    };
    let mut cache: HashMap<Vec<u64>, (f64, Evaluated)> = HashMap::new();
    let runs = std::cell::Cell::new(0usize);
    let mut eval = |u: &[f64]| -> (f64, Evaluated) {
        let (sc, actual) = problem.scenario(&to_values(u));
        let key: Vec<u64> = actual.iter().map(|v| v.to_bits()).collect();
        if let Some(hit) = cache.get(&key) {
            return hit.clone();
        }
        runs.set(runs.get() + 1);
        let e = problem.evaluate_scenario(&sc, &actual);
        let r = (problem.rank(&e), e);
        cache.insert(key, r.clone());
        r
    };
    // The start: the scenario's own values.
    let u0: Vec<f64> =
        problem.knobs.iter().map(|k| ((k.get(problem.base) - k.lo) / (k.hi - k.lo)).clamp(0.0, 1.0)).collect();
    let start = eval(&u0);
    let clamp = |u: Vec<f64>| u.into_iter().map(|x| x.clamp(0.0, 1.0)).collect::<Vec<_>>();
    // Restarts: a figure read on the output grid is a staircase, on which a simplex can stall
    // on a tread; a fresh simplex around the best, while the budget lasts and it still helps.
    let (mut best_u, mut best_rank) = (u0.clone(), start.0);
    let mut best_eval = start.1.clone();
    let mut converged = false;
    for restart in 0..8 {
        let step = 0.25 / (1 + restart) as f64;
        let mut simplex: Vec<(Vec<f64>, f64, Evaluated)> = vec![(best_u.clone(), best_rank, best_eval.clone())];
        for j in 0..n {
            let mut u = best_u.clone();
            u[j] = if u[j] + step <= 1.0 { u[j] + step } else { u[j] - step };
            let (r, e) = eval(&u);
            simplex.push((u, r, e));
        }
        converged = false;
        while runs.get() < budget {
            simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
            let size = (1..=n)
                .map(|i| simplex[i].0.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max);
            if size < 1e-4 {
                converged = true;
                break;
            }
            let centroid: Vec<f64> =
                (0..n).map(|j| simplex[..n].iter().map(|s| s.0[j]).sum::<f64>() / n as f64).collect();
            let worst = simplex[n].clone();
            let along = |t: f64| clamp(centroid.iter().zip(&worst.0).map(|(c, w)| c + t * (c - w)).collect());
            let reflected = along(1.0);
            let (rr, er) = eval(&reflected);
            if rr < simplex[0].1 {
                let expanded = along(2.0);
                let (re, ee) = eval(&expanded);
                simplex[n] = if re < rr { (expanded, re, ee) } else { (reflected, rr, er) };
            } else if rr < simplex[n - 1].1 {
                simplex[n] = (reflected, rr, er);
            } else {
                let contracted = if rr < worst.1 { along(0.5) } else { along(-0.5) };
                let (rc, ec) = eval(&contracted);
                if rc < worst.1.min(rr) {
                    simplex[n] = (contracted, rc, ec);
                } else {
                    // Shrink towards the best.
                    let best = simplex[0].0.clone();
                    for s in simplex.iter_mut().skip(1) {
                        let u: Vec<f64> = best.iter().zip(&s.0).map(|(b, x)| b + 0.5 * (x - b)).collect();
                        let (r, e) = eval(&u);
                        *s = (u, r, e);
                    }
                }
            }
        }
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let improved = simplex[0].1 < best_rank;
        if simplex[0].1 <= best_rank {
            best_u = simplex[0].0.clone();
            best_rank = simplex[0].1;
            best_eval = simplex[0].2.clone();
        }
        if !improved && restart > 0 || runs.get() >= budget {
            break;
        }
    }
    Ok(Design { best: best_eval, evaluations: runs.get(), converged, start: start.1 })
}

//! `retarder linearize`: linear models of the vehicle level, the paper's eight models, Bode
//! data and margins of the constant-speed loop, linear-versus-nonlinear steps, PID tuning.

use anyhow::{bail, Context, Result};
use retarder_core::constants::KMH;
use retarder_core::control::{ControlMode, PidParams};
use retarder_core::linear::freq::{bode, logspace, margins, Margins, C64};
use retarder_core::linear::one_state::{paper_set, Coefficients, NominalModel, OneState};
use retarder_core::linear::state_space::Named;
use retarder_core::linear::StateSpace;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::vehicle::ShiftMode;
use retarder_io::matlab::ss_script;
use retarder_io::output::Staging;
use retarder_io::write::write_json;
use retarder_plot::{save, Figure, Panel, Series};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The one-state plant of a vehicle-level scenario (its fixed gear, or gear 4 in automatic).
pub fn plant(sc: &Scenario) -> OneState {
    let gear = match sc.vehicle.gearbox.shift {
        ShiftMode::Fixed { gear } => gear,
        ShiftMode::Automatic { .. } => 4.min(sc.vehicle.gearbox.ratios.len()),
    };
    OneState { vehicle: sc.vehicle.clone(), ambient: sc.ambient.clone(), retarder: sc.retarder.clone(), gear }
}

/// The one-state model as a named state-space model with outputs ω_p and v.
pub fn state_space(pl: &OneState, k: &Coefficients, omega: f64, p: f64, g: f64) -> StateSpace {
    let rv = pl.vehicle.speed_from_propshaft(1.0);
    StateSpace {
        states: vec![Named::new("propshaft_speed", "rad/s")],
        inputs: vec![Named::new("filling", "-")],
        disturbances: vec![Named::new("grade", "%")],
        outputs: vec![Named::new("propshaft_speed", "rad/s"), Named::new("speed", "m/s")],
        a: vec![vec![k.a_per_s]],
        b: vec![vec![k.b_rad_s2]],
        e: vec![vec![k.e_rad_s2_per_percent]],
        c: vec![vec![1.0], vec![rv]],
        d: vec![vec![0.0], vec![0.0]],
        operating_point: vec![
            ("propshaft_speed_rad_s".into(), omega),
            ("filling".into(), p),
            ("grade_percent".into(), g),
        ],
    }
}

/// What the paper set wrote.
pub struct PaperSetOutput {
    /// Folder.
    pub dir: PathBuf,
    /// The models.
    pub models: Vec<NominalModel>,
    /// Printable table.
    pub table: String,
}

/// The paper's eight models into `out_dir`: `paper_set.json`, `paper_set.m`, a figure.
pub fn paper_set_to(out_dir: &Path, tolerance: f64) -> Result<PaperSetOutput> {
    let base = plant(&Scenario::default());
    let models = paper_set(&base, tolerance);
    if models.len() != 8 {
        bail!("only {} of the paper's eight models have a steady state", models.len());
    }
    let stage = Staging::new(out_dir)?;
    write_json(&stage.file("paper_set.json"), &json!({"tolerance": tolerance, "models": models}))?;
    let mut m =
        String::from("% The paper's eight linear models (Kikovic et al. 2008, §2): dω/dt = a·δω + b·δp + e·δgrade\n");
    let mut table = String::new();
    let _ = writeln!(
        table,
        "{:>6} {:>7} {:>6} {:>9} {:>8} {:>9} {:>9} {:>10} {:>8} {:>9}  validity p",
        "D [m]", "T_N", "p_N", "ω_N", "v [km/h]", "θ_N [%]", "a [1/s]", "b [rad/s²]", "e", "τ [s]"
    );
    for (k, md) in models.iter().enumerate() {
        let brake = retarder_core::retarder::RetarderParams {
            rotor_diameter_m: md.rotor_diameter_m,
            max_torque_nm: md.rated_torque_nm,
            ..retarder_core::scenario::Scenario::default().retarder
        };
        let pl = OneState { retarder: brake, ..base.clone() };
        let coeff = Coefficients { a_per_s: md.a_per_s, b_rad_s2: md.b_rad_s2, e_rad_s2_per_percent: md.e };
        let ss = state_space(&pl, &coeff, md.nominal_speed_rad_s, md.nominal_filling, md.nominal_grade_percent);
        m.push_str(&ss_script(
            &format!(
                "model {}: D = {} m, T_N = {} N m, p_N = {}",
                k + 1,
                md.rotor_diameter_m,
                md.rated_torque_nm,
                md.nominal_filling
            ),
            &format!("_{}", k + 1),
            &ss,
        ));
        let _ = writeln!(
            table,
            "{:>6} {:>7} {:>6} {:>9.2} {:>8.1} {:>9.3} {:>9.5} {:>10.4} {:>8.4} {:>9.1}  [{:.3}, {:.3}]",
            md.rotor_diameter_m,
            md.rated_torque_nm,
            md.nominal_filling,
            md.nominal_speed_rad_s,
            md.nominal_speed_km_h,
            md.nominal_grade_percent,
            md.a_per_s,
            md.b_rad_s2,
            md.e,
            md.time_constant_s,
            md.validity_filling[0],
            md.validity_filling[1]
        );
    }
    std::fs::write(stage.file("paper_set.m"), &m)?;
    // The nonlinear steady-state map ω_ss(p) at each θ_N with the tangent model over it.
    let mut panels = vec![];
    for d in [0.32, 0.25] {
        let mut panel =
            Panel { y_label: format!("ω_p steady [rad/s], D = {d} m"), series: vec![], ..Default::default() };
        for (k, md) in models.iter().filter(|m| m.rotor_diameter_m == d).enumerate() {
            let brake = retarder_core::retarder::RetarderParams {
                rotor_diameter_m: d,
                max_torque_nm: md.rated_torque_nm,
                ..retarder_core::scenario::Scenario::default().retarder
            };
            let pl = OneState { retarder: brake, ..base.clone() };
            let ps: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
            let (mut xs, mut ys) = (vec![], vec![]);
            for &p in &ps {
                if let Some(w) = pl.steady_speed(p, md.nominal_grade_percent, 20.0 * md.nominal_speed_rad_s) {
                    xs.push(p);
                    ys.push(w);
                }
            }
            panel
                .series
                .push(Series::new(format!("nonlinear, θ_N of p_N = {}", md.nominal_filling), xs, ys).coloured(k));
            let [lo, hi] = md.validity_filling;
            let tan = |p: f64| md.nominal_speed_rad_s + md.dc_gain_filling_rad_s * (p - md.nominal_filling);
            let label = format!("linear at p_N = {}, valid for p in [{lo:.2}, {hi:.2}]", md.nominal_filling);
            panel.series.push(Series::dashed(label, vec![lo, hi], vec![tan(lo), tan(hi)]).coloured(k));
        }
        panels.push(panel);
    }
    save(
        &Figure {
            title: format!("The eight linear models over the steady-state map (validity: {} %)", tolerance * 100.0),
            note: "solid: the nonlinear steady speed at each model's grade θ_N; dashed, in the same colour: its linear model over the fillings where it stays within the tolerance".into(),
            x_label: "filling p [-]".into(),
            panels,
            ..Default::default()
        },
        &stage.file("paper_set"),
    )?;
    retarder_io::html::write_folder_report(
        stage.dir(),
        "the paper's eight linear models",
        "retarder linearize --paper-set",
    )?;
    let dir = stage.commit()?;
    Ok(PaperSetOutput { dir, models, table })
}

/// The operating point of a scenario from `--at key=value` pairs: two of `speed_km_h` (or
/// `speed_m_s`), `filling`, `grade_percent`; the third is the steady state.
pub fn operating_point(pl: &OneState, at: &[(String, f64)]) -> Result<(f64, f64, f64)> {
    let get = |k: &str| at.iter().find(|(n, _)| n == k).map(|(_, v)| *v);
    for (k, _) in at {
        if !["speed_km_h", "speed_m_s", "filling", "grade_percent"].contains(&k.as_str()) {
            bail!("--at {k}: expected speed_km_h, speed_m_s, filling, grade_percent (or time_s alone)");
        }
    }
    let v = get("speed_m_s").or(get("speed_km_h").map(|k| k * KMH));
    let w = v.map(|v| pl.vehicle.propshaft_speed(v));
    match (w, get("filling"), get("grade_percent")) {
        (Some(w), Some(p), None) => {
            let g =
                pl.steady_grade(w, p).context("no grade within ±50 % makes that speed and filling a steady state")?;
            Ok((w, p, g))
        }
        (Some(w), None, Some(g)) => {
            let p =
                bisect_p(|p| pl.omega_dot(w, p, g)).context("no filling in [0, 1] holds that speed on that grade")?;
            Ok((w, p, g))
        }
        (None, Some(p), Some(g)) => {
            let w = pl.steady_speed(p, g, 500.0).context("no steady speed for that filling and grade")?;
            Ok((w, p, g))
        }
        _ => bail!("give two of --at speed_km_h=…, --at filling=…, --at grade_percent=… (the third is solved for)"),
    }
}

fn bisect_p(f: impl Fn(f64) -> f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.0, 1.0);
    let flo = f(lo);
    if flo * f(hi) > 0.0 {
        return None;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// What `linearize` at one point wrote.
pub struct PointOutput {
    /// Folder.
    pub dir: PathBuf,
    /// Printable report.
    pub report: String,
    /// Open-loop margins of the speed loop.
    pub margins: Margins,
}

/// The valve or brake level's reduced model at `--at time_s=T` of the scenario's run (default:
/// its end): JSON, `.m` and the eigenvalue table.
fn pneumatic_at(sc: &Scenario, at: &[(String, f64)], out_dir: &Path) -> Result<PointOutput> {
    for (k, _) in at {
        if k != "time_s" {
            bail!(
                "--at {k}: at model.level = \"{}\" the operating point is the state of the run at --at time_s=…",
                sc.level.name()
            );
        }
    }
    let t = at.iter().find(|(k, _)| k == "time_s").map_or(sc.simulation.duration_s, |(_, v)| *v);
    if !(t > 0.0 && t <= sc.simulation.duration_s) {
        bail!("--at time_s={t}: expected a time in (0, simulation.duration_s = {}]", sc.simulation.duration_s);
    }
    let ss = retarder_core::linear::pneumatic::linearize_at_time(sc, t)?;
    let modes = ss.modes();
    let stage = Staging::new(out_dir)?;
    write_json(
        &stage.file("linear_model.json"),
        &json!({"model": ss, "eigenvalues": modes, "dc_gains": ss.dc_gains().map(|(u, d)| json!({"inputs": u, "disturbances": d}))}),
    )?;
    std::fs::write(
        stage.file("linear_model.m"),
        ss_script(&format!("{}: {} level at t = {t} s", sc.name, sc.level.name()), "", &ss),
    )?;
    let mut report = String::new();
    for (k, v) in &ss.operating_point {
        let _ = writeln!(report, "  {k} = {v}");
    }
    let _ = writeln!(
        report,
        "states: {}",
        ss.states.iter().map(|s| format!("{} [{}]", s.name, s.unit)).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(
        report,
        "{:>14} {:>14} {:>12} {:>9} {:>12}",
        "re [1/s]", "im [rad/s]", "τ [s]", "damping", "ω_n [rad/s]"
    );
    for m in &modes {
        let _ = writeln!(
            report,
            "{:>14.6} {:>14.6} {:>12} {:>9.3} {:>12.4}",
            m.re,
            m.im,
            m.time_constant_s.map_or("—".into(), |t| format!("{t:.4}")),
            m.damping,
            m.natural_frequency_rad_s
        );
    }
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: linearised valve and brake at t = {t} s", sc.name),
        "retarder linearize",
    )?;
    let dir = stage.commit()?;
    Ok(PointOutput {
        dir,
        report,
        margins: Margins {
            gain_margin: None,
            gain_margin_db: None,
            phase_crossover_rad_s: None,
            phase_margin_deg: None,
            gain_crossover_rad_s: None,
        },
    })
}

/// Linear model, Bode data, margins, steps and tuning at an operating point.
pub fn linearize_at(sc: &Scenario, at: &[(String, f64)], tau_c: f64, out_dir: &Path) -> Result<PointOutput> {
    if matches!(sc.level, ModelLevel::Valve | ModelLevel::Brake) {
        return pneumatic_at(sc, at, out_dir);
    }
    if sc.level != ModelLevel::Vehicle {
        bail!("linearize works on the vehicle, valve and brake levels");
    }
    if sc.retarder.mounting != retarder_core::retarder::Mounting::Secondary {
        bail!(
            "retarder.mounting: the vehicle's linear model (paper eq 13) is a secondary retarder's; a primary \
             retarder's is not in it yet (simulate the run instead)"
        );
    }
    let pl = plant(sc);
    let (w, p, g) = match at.iter().find(|(k, _)| k == "time_s") {
        // The state a run reaches at that time (not necessarily a steady state).
        Some(&(_, t)) => {
            if at.len() > 1 {
                bail!("--at time_s=… takes the whole operating point from the run; give it alone");
            }
            let mut run_sc = sc.clone();
            run_sc.simulation.duration_s = t;
            let r = retarder_core::sim::run(&run_sc, &mut |_| {})?;
            let last = |c: &str| r.series.last(c).unwrap_or(0.0);
            (last("propshaft_speed_rad_s"), last("filling"), last("grade_percent"))
        }
        None => operating_point(&pl, at)?,
    };
    let k = pl.analytic(w, p, g);
    let ss = state_space(&pl, &k, w, p, g);
    let v = pl.vehicle.speed_from_propshaft(w);
    let rv = pl.vehicle.speed_from_propshaft(1.0);
    let pid = match &sc.control.mode {
        ControlMode::ConstantSpeed { pid, .. } => *pid,
        _ => PidParams::simc(&pl.vehicle, &pl.retarder, v, tau_c, 0.1),
    };
    // Speed loop: u = C(s)·(v − v_set), plant δv = rv·b/(s − a)·δu; the zero-order hold adds
    // a delay of half a sample, e^(−s·T_s/2).
    let (a, b, e) = (k.a_per_s, k.b_rad_s2, k.e_rad_s2_per_percent);
    let plant_u = move |s: C64| C64::new(rv * b, 0.0) / (s - a);
    let plant_d = move |s: C64| C64::new(rv * e, 0.0) / (s - a);
    let ctrl = move |s: C64| C64::new(pid.kp, 0.0) + C64::new(pid.ki, 0.0) / s + s * pid.kd;
    let delay = move |s: C64| (-s * (pid.sample_time_s / 2.0)).exp();
    let loop_l = move |s: C64| -plant_u(s) * ctrl(s) * delay(s);
    let closed_d = move |s: C64| plant_d(s) / (C64::new(1.0, 0.0) + loop_l(s));
    let closed_r = move |s: C64| loop_l(s) / (C64::new(1.0, 0.0) + loop_l(s));
    let mg = margins(loop_l, 1e-5, 1e3);
    let om = logspace(1e-4, 1e2, 300);
    let curves = [
        ("demand_to_speed_open", bode(plant_u, &om)),
        ("grade_to_speed_open", bode(plant_d, &om)),
        ("loop", bode(loop_l, &om)),
        ("set_speed_to_speed_closed", bode(closed_r, &om)),
        ("grade_to_speed_closed", bode(closed_d, &om)),
    ];
    let stage = Staging::new(out_dir)?;
    let mut csv = String::from("omega_rad_s");
    for (n, _) in &curves {
        let _ = write!(csv, ",{n}_magnitude_db,{n}_phase_deg");
    }
    csv.push('\n');
    for i in 0..om.len() {
        let _ = write!(csv, "{}", om[i]);
        for (_, c) in &curves {
            let _ = write!(csv, ",{},{}", c[i].magnitude_db, c[i].phase_deg);
        }
        csv.push('\n');
    }
    std::fs::write(stage.file("bode.csv"), &csv)?;
    // The figure: words for the curves (the CSV keeps the identifiers), a logarithmic axis
    // up to the controller's Nyquist frequency π/T_s (the sampled loop is not continuous
    // beyond it), the crossovers marked with their margins.
    let nyquist = std::f64::consts::PI / pid.sample_time_s;
    let shown: Vec<usize> = (0..om.len()).filter(|&i| om[i] <= nyquist).collect();
    let words = [
        ("filling → speed, open [dB re 1 m/s]", false, 0),
        ("grade → speed, open [dB re 1 m/s per %]", true, 1),
        ("loop L = −C·P·e^(−sT_s/2)", false, 2),
        ("set speed → speed, closed", true, 3),
        ("grade → speed, closed [dB re 1 m/s per %]", true, 4),
    ];
    let curve_series = |f: &dyn Fn(&retarder_core::linear::freq::BodePoint) -> f64| -> Vec<Series> {
        curves
            .iter()
            .zip(words)
            .map(|((_, c), (label, dashed, colour))| {
                let (x, y) = shown.iter().map(|&i| (om[i], f(&c[i]))).unzip();
                let s = if dashed { Series::dashed(label, x, y) } else { Series::new(label, x, y) };
                s.coloured(colour)
            })
            .collect()
    };
    let mut magnitude = curve_series(&|b| b.magnitude_db);
    let mut phase = curve_series(&|b| b.phase_deg);
    let span = |panel: &[Series]| {
        let ys = panel.iter().flat_map(|s| s.y.iter().copied());
        ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)))
    };
    let (m_lo, m_hi) = span(&magnitude);
    let (p_lo, p_hi) = span(&phase);
    let (w_lo, w_hi) = (om[0], om[shown.last().copied().unwrap_or(0)]);
    if let (Some(wc), Some(pm)) = (mg.gain_crossover_rad_s, mg.phase_margin_deg) {
        let label = format!("gain crossover {} rad/s, phase margin {pm:.0}°", retarder_io::html::significant(wc, 3));
        magnitude.push(Series::dashed(label.clone(), vec![wc, wc], vec![m_lo, m_hi]).coloured(7));
        phase.push(Series::dashed(label, vec![wc, wc], vec![p_lo.min(-180.0), p_hi]).coloured(7));
    }
    if let (Some(w180), Some(gm)) = (mg.phase_crossover_rad_s, mg.gain_margin_db) {
        let label =
            format!("phase crossover {} rad/s, gain margin {gm:.1} dB", retarder_io::html::significant(w180, 3));
        magnitude.push(Series::dashed(label.clone(), vec![w180, w180], vec![m_lo, m_hi]).coloured(5));
        phase.push(Series::dashed(label, vec![w180, w180], vec![p_lo.min(-180.0), p_hi]).coloured(5));
    }
    magnitude.push(Series::dashed("0 dB", vec![w_lo, w_hi], vec![0.0, 0.0]).coloured(7));
    phase.push(Series::dashed("−180°", vec![w_lo, w_hi], vec![-180.0, -180.0]).coloured(7));
    save(
        &Figure {
            title: format!("Bode: speed loop at {:.1} km/h, filling {:.3}, grade {:.2} %", v / KMH, p, g),
            note: format!(
                "to the controller's Nyquist frequency π/T_s = {:.1} rad/s ({:.2} Hz); kp = {:.3}, ki = {:.3}, T_s = {} s",
                nyquist,
                nyquist / std::f64::consts::TAU,
                pid.kp,
                pid.ki,
                pid.sample_time_s
            ),
            x_label: "ω [rad/s]".into(),
            x_log: true,
            panels: vec![
                Panel { y_label: "magnitude [dB]".into(), series: magnitude, ..Default::default() },
                Panel { y_label: "phase [°]".into(), series: phase, ..Default::default() },
            ],
            ..Default::default()
        },
        &stage.file("bode"),
    )?;
    // Steps: linear against nonlinear, for small and large filling steps.
    let mut step_panel = Panel { y_label: "v − v_N [km/h]".into(), series: vec![], ..Default::default() };
    let mut steps = vec![];
    let kmh = |dw: &Vec<f64>| dw.iter().map(|w| w * rv / KMH).collect::<Vec<f64>>();
    for (k, dp) in [0.01, 0.2].into_iter().enumerate() {
        let dp = if p + dp > 1.0 { -dp } else { dp };
        let t: Vec<f64> = (0..=600).map(|i| i as f64 * (-8.0 / a) / 600.0).collect();
        let lin: Vec<f64> = t.iter().map(|&ti| -b / a * dp * (1.0 - (a * ti).exp())).collect();
        let nl = nonlinear_step(sc, &pl, w, p + dp, g, &t)?;
        let change = lin[lin.len() - 1];
        let err = lin.iter().zip(&nl).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / change.abs();
        steps.push(json!({"filling_step": dp, "final_change_linear_rad_s": change, "final_change_nonlinear_rad_s": nl[nl.len() - 1], "max_difference_relative_to_change": err}));
        step_panel.series.push(Series::new(format!("nonlinear Δp = {dp}"), t.clone(), kmh(&nl)).coloured(k));
        step_panel.series.push(Series::dashed(format!("linear Δp = {dp}"), t, kmh(&lin)).coloured(k));
    }
    save(
        &Figure {
            title: "Filling steps: linear model against the nonlinear plant".into(),
            x_label: "time [s]".into(),
            panels: vec![step_panel],
            ..Default::default()
        },
        &stage.file("steps"),
    )?;
    // Tuning: SIMC at this speed and a schedule over speeds.
    let tuned = PidParams::simc(&pl.vehicle, &pl.retarder, v, tau_c, pid.sample_time_s);
    let schedule: Vec<_> = [0.5, 0.75, 1.0, 1.25, 1.5]
        .iter()
        .map(|f| {
            let vs = v * f;
            let t = PidParams::simc(&pl.vehicle, &pl.retarder, vs, tau_c, pid.sample_time_s);
            json!({"speed_km_h": vs / KMH, "kp": t.kp, "ki": t.ki})
        })
        .collect();
    let snippet = format!(
        "[control]\nmode = \"constant_speed\"\nset_speed_km_h = {:.1}\n\n[control.pid]   # SIMC, τ_c = {tau_c} s, at {:.1} km/h\nkp = {:.6}\nki = {:.6}\nkd = 0\nsample_time_s = {}\n",
        v / KMH,
        v / KMH,
        tuned.kp,
        tuned.ki,
        tuned.sample_time_s
    );
    std::fs::write(stage.file("pid_snippet.toml"), &snippet)?;
    let modes = ss.modes();
    let dc = ss.dc_gains();
    write_json(
        &stage.file("linear_model.json"),
        &json!({"model": ss, "eigenvalues": modes, "dc_gains": dc.as_ref().map(|(u, d)| json!({"inputs": u, "disturbances": d})), "margins": mg, "pid": pid, "steps": steps, "tuning": {"closed_loop_time_constant_s": tau_c, "pid": tuned, "schedule": schedule}}),
    )?;
    std::fs::write(stage.file("linear_model.m"), ss_script(&format!("{}: one-state vehicle model", sc.name), "", &ss))?;
    let mut report = String::new();
    let _ =
        writeln!(report, "operating point: {:.2} km/h (ω_p = {w:.3} rad/s), filling {p:.4}, grade {g:.3} %", v / KMH);
    let _ = writeln!(report, "a = {a:.6} 1/s (τ = {:.1} s), b = {b:.5} rad/s², e = {e:.5} rad/s² per %", -1.0 / a);
    if let Some((u, d)) = &dc {
        let _ =
            writeln!(report, "DC gains: filling → speed {:.3} m/s, grade → speed {:.3} m/s per %", u[1][0], d[1][0]);
    }
    let f = |x: Option<f64>, unit: &str| x.map_or("∞".to_string(), |v| format!("{v:.2}{unit}"));
    let _ = writeln!(
        report,
        "speed loop with kp = {:.4}, ki = {:.4}, T_s = {} s: gain margin {}, phase margin {} at {} ",
        pid.kp,
        pid.ki,
        pid.sample_time_s,
        f(mg.gain_margin_db, " dB"),
        f(mg.phase_margin_deg, "°"),
        f(mg.gain_crossover_rad_s, " rad/s")
    );
    let _ = writeln!(
        report,
        "SIMC (τ_c = {tau_c} s) at this speed: kp = {:.4}, ki = {:.4} (snippet in pid_snippet.toml)",
        tuned.kp, tuned.ki
    );
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: linearised speed loop", sc.name),
        "retarder linearize",
    )?;
    let dir = stage.commit()?;
    Ok(PointOutput { dir, report, margins: mg })
}

/// The simulator's ω_p(t) − ω_0 after a step to filling `p` at constant grade `g` from the
/// steady state ω_0 (the plant alone: no torque limit, no service brakes, fixed gear).
pub fn nonlinear_step(sc: &Scenario, pl: &OneState, w0: f64, p: f64, g: f64, t: &[f64]) -> Result<Vec<f64>> {
    let mut s = sc.clone();
    s.route = retarder_core::route::Route::constant(g, None);
    s.control.mode = ControlMode::Filling { demand: retarder_core::control::Signal::Constant(p) };
    s.retarder.max_torque_nm = f64::INFINITY;
    s.retarder.max_power_w = f64::INFINITY;
    s.driver.service_brakes = false;
    s.vehicle.gearbox.shift = ShiftMode::Fixed { gear: pl.gear };
    s.initial.speed_m_s = pl.vehicle.speed_from_propshaft(w0);
    s.initial.distance_m = 0.0;
    s.simulation.duration_s = t[t.len() - 1];
    s.simulation.output_interval_s = t[1] - t[0];
    s.simulation.solver.rtol = 1e-9;
    s.simulation.solver.atol = 1e-9;
    let r = retarder_core::sim::run(&s, &mut |_| {})?;
    let w = r.series.column("propshaft_speed_rad_s");
    Ok(t.iter().enumerate().map(|(i, _)| w.get(i).copied().unwrap_or(w[w.len() - 1]) - w0).collect())
}

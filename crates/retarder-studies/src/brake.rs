//! The brake's static characteristics (`retarder static`, the paper's Fig 4.1–4.4), the
//! inverse map the control unit needs, the 1 s response check, and the §5 studies
//! (Fig 5.2–5.13).

use crate::runner::Study;
use anyhow::Result;
use retarder_core::control::{ControlMode, Signal};
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::LevelResult;
use retarder_io::output::Staging;
use retarder_io::write::write_json;
use retarder_plot::{save, Figure, Panel, Series};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const FILLINGS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];
const PRESSURES_BAR: [f64; 5] = [0.5, 1.0, 1.5, 2.0, 2.5];

/// A brake-level copy of `base` driven by `current` at rotor speed `omega` for `duration` s.
pub fn brake_scenario(base: &Scenario, current: Signal, omega: f64, duration: f64) -> Scenario {
    let mut sc = base.clone();
    sc.level = ModelLevel::Brake;
    sc.control.mode = ControlMode::Current { current };
    sc.rotor_speed = Signal::Constant(omega);
    sc.simulation.duration_s = duration;
    sc.simulation.output_interval_s = sc.simulation.output_interval_s.min(0.005);
    sc
}

/// What `retarder static` computed.
pub struct StaticOutput {
    /// Folder written.
    pub dir: PathBuf,
    /// The printable report.
    pub report: String,
    /// The summary.
    pub summary: Value,
}

/// Torque at speed ω for sump gauge pressure `p_y`, from the static balance [N m].
fn torque_at_pressure(sc: &Scenario, p_y: f64, omega: f64) -> f64 {
    sc.retarder.torque(sc.static_map().filling_at_pressure(p_y, omega), omega)
}

/// Writes the static characteristics of `base`'s brake into `out_dir`.
pub fn static_characteristics(base: &Scenario, out_dir: &Path) -> Result<StaticOutput> {
    let r = &base.retarder;
    let rho = r.oil_density_kg_m3;
    let d = r.rotor_diameter_m;
    let w_n = r.speed_for_torque(1.0, r.max_torque_nm);
    let w_max = 2.0 * w_n;
    let speeds: Vec<f64> = (0..=200).map(|k| w_max * k as f64 / 200.0).collect();
    let stage = Staging::new(out_dir)?;
    let mut report = String::new();

    // Fig 4.1: torque over speed, for fillings and for sump pressures, with the limits.
    let mut csv = String::from("rotor_speed_rad_s");
    FILLINGS.iter().for_each(|p| write!(csv, ",torque_filling_{p}_nm").unwrap());
    PRESSURES_BAR.iter().for_each(|p| write!(csv, ",torque_sump_{p}_bar_nm").unwrap());
    csv.push_str(",torque_limit_nm\n");
    let mut by_filling =
        Panel { y_label: "torque at fixed filling [N m]".into(), series: vec![], ..Default::default() };
    let mut by_pressure =
        Panel { y_label: "torque at fixed sump pressure [N m]".into(), series: vec![], ..Default::default() };
    let limit: Vec<f64> = speeds.iter().map(|&w| r.torque_limit(w)).collect();
    for &p in &FILLINGS {
        by_filling.series.push(Series::new(
            format!("p = {p}"),
            speeds.clone(),
            speeds.iter().map(|&w| r.torque(p, w)).collect(),
        ));
    }
    for &pb in &PRESSURES_BAR {
        by_pressure.series.push(Series::new(
            format!("p_y = {pb} bar"),
            speeds.clone(),
            speeds.iter().map(|&w| torque_at_pressure(base, pb * 1e5, w)).collect(),
        ));
    }
    // Label what is drawn: the power limit only when it bites in the range shown.
    let power_bites = r.max_power_w.is_finite() && r.max_power_w / w_max < r.max_torque_nm;
    let limit_label = if power_bites {
        format!("limit min(T_max, P_max/ω): {:.0} N m, {:.0} kW", r.max_torque_nm, r.max_power_w / 1e3)
    } else {
        format!("torque limit T_max = {:.0} N m", r.max_torque_nm)
    };
    for panel in [&mut by_filling, &mut by_pressure] {
        panel.series.push(Series::dashed(limit_label.clone(), speeds.clone(), limit.clone()));
    }
    // The unlimited curves grow with ω²; show up to 1.5× the limit, where the brake works.
    let top = 1.5 * r.max_torque_nm;
    by_filling.y_range = Some((-0.03 * top, top));
    for (k, &w) in speeds.iter().enumerate() {
        write!(csv, "{w}").unwrap();
        FILLINGS.iter().for_each(|&p| write!(csv, ",{}", r.torque(p, w)).unwrap());
        PRESSURES_BAR.iter().for_each(|&pb| write!(csv, ",{}", torque_at_pressure(base, pb * 1e5, w)).unwrap());
        writeln!(csv, ",{}", limit[k]).unwrap();
    }
    std::fs::write(stage.file("torque_over_speed.csv"), &csv)?;
    save(
        &Figure {
            title: format!("Fig 4.1: torque over rotor speed (D = {d} m)"),
            note: format!(
                "upper panel: the unlimited torque at fixed filling, clipped at {top:.0} N m (it reaches {:.0} N m at {w_max:.0} rad/s; the CSV has it all)",
                r.torque(1.0, w_max)
            ),
            x_label: "rotor speed ω_p [rad/s]".into(),
            panels: vec![by_filling, by_pressure],
            ..Default::default()
        },
        &stage.file("torque_over_speed"),
    )?;

    // Fig 4.2–4.4: pressures and velocities over filling at the nominal speed.
    let p_max = base.circuit.max_filling(&base.sump);
    let fills: Vec<f64> = (0..=100).map(|k| p_max * k as f64 / 100.0).collect();
    let mut rows = String::from("filling,sump_pressure_gauge_pa,dynamic_pressure_pa,cooler_pressure_pa,oil_velocity_in_m_s,oil_velocity_out_m_s,oil_level_m\n");
    let (mut py, mut pdin, mut pdk, mut vin, mut vout) = (vec![], vec![], vec![], vec![], vec![]);
    for &p in &fills {
        let y = base.circuit.static_sump_pressure(&base.sump, rho, d, p, w_n);
        let h = base.sump.full_level() - p * base.circuit.circuit_volume_m3 / base.sump.base_area();
        let f = base.circuit.flows(&base.sump, rho, d, p, h, y, w_n);
        let (a, b) = (f.q_in / base.circuit.entry_area_m2, f.q_out / base.circuit.exit_area_m2);
        writeln!(rows, "{p},{y},{},{},{a},{b},{h}", f.p_din, f.p_cooler).unwrap();
        py.push(y / 1e5);
        pdin.push(f.p_din / 1e5);
        pdk.push(f.p_cooler / 1e5);
        vin.push(a);
        vout.push(b);
    }
    std::fs::write(stage.file("over_filling.csv"), &rows)?;
    save(
        &Figure {
            title: format!("Fig 4.2–4.4: static pressures and velocities at ω_N = {w_n:.1} rad/s"),
            x_label: "filling p [-]".into(),
            panels: vec![
                Panel {
                    y_label: "sump p_y [bar gauge]".into(),
                    series: vec![Series::new("", fills.clone(), py)],
                    ..Default::default()
                },
                Panel {
                    y_label: "pressure [bar]".into(),
                    series: vec![
                        Series::new("dynamic p_din", fills.clone(), pdin),
                        Series::new("cooler p_dk", fills.clone(), pdk),
                    ],
                    ..Default::default()
                },
                Panel {
                    y_label: "oil velocity [m/s]".into(),
                    series: vec![
                        Series::new("entry Q/A_ul", fills.clone(), vin),
                        Series::new("exit Q/A_iz", fills.clone(), vout),
                    ],
                    ..Default::default()
                },
            ],
            ..Default::default()
        },
        &stage.file("over_filling"),
    )?;

    // The inverse map: current for a torque at a speed.
    let torques: Vec<f64> = [0.125, 0.25, 0.5, 0.75, 1.0].iter().map(|f| f * r.max_torque_nm).collect();
    let map_speeds = [0.5 * w_n, 0.75 * w_n, w_n, 1.5 * w_n];
    let mut inv = String::from("torque_nm,rotor_speed_rad_s,current_a\n");
    writeln!(report, "Current [A] for a torque at a rotor speed (valve regulation p_y = K_fc·i/A_fb; — = unreachable: below the empty brake, beyond the largest filling, or above control.max_current_a):").unwrap();
    write!(report, "{:>10}", "T [N m]").unwrap();
    map_speeds.iter().for_each(|w| write!(report, "  {:>9}", format!("{w:.1} rad/s")).unwrap());
    report.push('\n');
    let mut inverse = vec![];
    let map = base.static_map();
    for &t in &torques {
        write!(report, "{t:>10.0}").unwrap();
        for &w in &map_speeds {
            let i = map.current_for_torque(t, w).filter(|&i| i <= base.control.max_current_a);
            writeln!(inv, "{t},{w},{}", i.map_or(String::new(), |v| v.to_string())).unwrap();
            write!(report, "  {:>9}", i.map_or("—".to_string(), |v| format!("{v:.3}"))).unwrap();
            inverse.push(json!({"torque_nm": t, "rotor_speed_rad_s": w, "current_a": i}));
        }
        report.push('\n');
    }
    std::fs::write(stage.file("inverse_map.csv"), &inv)?;

    // The paper's requirement: response times of at most 1 s at the brake's nominal speed, for
    // the scenario's own brake (and, for the paper's default brake, the paper's second one too),
    // by the same apply and release steps as the full level's brake_response.
    let mut checks = vec![];
    writeln!(
        report,
        "\nTorque response to a 0 → {} A step and back (90 % of the change; the paper: at most 1 s):",
        base.control.max_current_a
    )
    .unwrap();
    let own = format!(
        "this scenario's brake (D = {} m, {:.0} N m, λ(p_max) = {:.4})",
        r.rotor_diameter_m,
        r.max_torque_nm,
        r.lambda.lambda(p_max)
    );
    let mut brakes = vec![(own, r.clone())];
    if *r == retarder_core::scenario::Scenario::default().retarder {
        brakes[0].0 = "the paper's brake (D = 0.32 m, 4000 N m)".into();
        brakes.push((
            "the paper's second brake (D = 0.25 m, 2000 N m)".into(),
            retarder_core::scenario::Scenario::default().retarder.paper_small(),
        ));
    }
    for (label, brake) in brakes {
        let mut sc = base.clone();
        sc.retarder = brake;
        let resp = retarder_core::sim::chain_summary::brake_response(&sc);
        let ok = resp.meets_1_s_requirement == Some(true);
        let t = |x: Option<f64>| x.map_or("—".to_string(), |t| format!("{t:.3} s"));
        writeln!(
            report,
            "  {label} at ω_N = {:.1} rad/s: apply {}, release {} → {}",
            resp.rotor_speed_rad_s,
            t(resp.apply_time_s),
            t(resp.release_time_s),
            if ok { "meets" } else { "FAILS" }
        )
        .unwrap();
        checks.push(json!({
            "brake": label,
            "nominal_speed_rad_s": resp.rotor_speed_rad_s,
            "apply_time_s": resp.apply_time_s,
            "release_time_s": resp.release_time_s,
            "meets_1_s_requirement": ok,
        }));
    }
    let summary = json!({
        "rotor_diameter_m": d,
        "nominal_speed_rad_s": w_n,
        "max_filling": p_max,
        "sump_pressure_for_full_filling_at_nominal_pa": base.circuit.static_sump_pressure(&base.sump, rho, d, p_max, w_n),
        "inverse_map": inverse,
        "response_checks": checks,
    });
    write_json(&stage.file("summary.json"), &summary)?;
    retarder_io::html::write_folder_report(
        stage.dir(),
        &format!("{}: static characteristics", base.name),
        "retarder static",
    )?;
    let dir = stage.commit()?;
    Ok(StaticOutput { dir, report, summary })
}

// ---------------------------------------------------------------------------------------
// §5 studies: the paper's inputs and designs, 10 s each, the 0.32 m brake at 67.8 rad/s.

/// A study case: (label, current offset, amplitude, ω [rad/s], design change).
type Case = (&'static str, f64, f64, f64, fn(&mut Scenario));

fn default_design(_: &mut Scenario) {}

fn stiff_spring(sc: &mut Scenario) {
    sc.valve.spring_rate_n_m = 500.0;
}

fn soft_spring(sc: &mut Scenario) {
    sc.valve.spring_rate_n_m = 50.0;
}

/// The paper's larger sump: b = 0.2, l = 0.6, H_1 = 0.45, H = 0.1.
fn larger_sump(sc: &mut Scenario) {
    sc.sump.width_m = 0.2;
    sc.sump.length_m = 0.6;
    sc.sump.rotor_inlet_height_m = 0.45;
    sc.sump.return_height_m = 0.1;
}

/// The paper's smaller sump: b = 0.05, l = 0.15, H_1 = 0.21, H = 0.1; the paper's level starts
/// at 0.1 m, so the oil volume is l·b·0.1 = 0.75 l and the top 0.2 m (not given).
fn smaller_sump(sc: &mut Scenario) {
    sc.sump.width_m = 0.05;
    sc.sump.length_m = 0.15;
    sc.sump.rotor_inlet_height_m = 0.21;
    sc.sump.return_height_m = 0.1;
    sc.sump.oil_volume_m3 = 0.15 * 0.05 * 0.1;
    sc.sump.top_height_m = 0.2;
}

fn case_scenario(c: &Case) -> Scenario {
    let (_, offset, amp, w, design) = *c;
    let mut sc = brake_scenario(
        &Scenario::default(),
        Signal::Sine { offset, amplitude: amp, omega_rad_s: w, phase_rad: 0.0 },
        retarder_core::scenario::Scenario::default().retarder.speed_for_torque(1.0, 4000.0),
        10.0,
    );
    design(&mut sc);
    sc
}

macro_rules! paper5 {
    ($( $fname:ident, $name:literal, $desc:literal, [$( ($label:literal, $off:expr, $amp:expr, $w:expr, $design:expr) ),+ ] );+ $(;)?) => {
        $(
            fn $fname() -> Vec<(String, Scenario)> {
                let cases: Vec<Case> = vec![$( ($label, $off, $amp, $w, $design) ),+];
                cases.iter().map(|c| (c.0.to_string(), case_scenario(c))).collect()
            }
        )+
        /// The §5 studies.
        pub fn studies() -> Vec<Study> {
            vec![$( Study { name: $name, description: $desc, scenarios: $fname, figures: |r| vec![("figure", five_panels($desc, r, &$fname()))], findings: level_findings } ),+]
        }
    };
}

paper5! {
    fig5_2, "paper-fig-5.2", "Fig 5.2: brake response to current 0.5 + 0.5·sin(10t)", [("0.5 + 0.5 sin 10t", 0.5, 0.5, 10.0, default_design)];
    fig5_3, "paper-fig-5.3", "Fig 5.3: current 0.05 + 0.05·sin(10t)", [("0.05 + 0.05 sin 10t", 0.05, 0.05, 10.0, default_design)];
    fig5_4, "paper-fig-5.4", "Fig 5.4: current 0.05 + 0.05·sin(t)", [("0.05 + 0.05 sin t", 0.05, 0.05, 1.0, default_design)];
    fig5_5, "paper-fig-5.5", "Fig 5.5: current 0.05 + 0.05·sin(0.1t)", [("0.05 + 0.05 sin 0.1t", 0.05, 0.05, 0.1, default_design)];
    fig5_6, "paper-fig-5.6", "Fig 5.6: spring k_s = 500 N/m, current 0.5 + 0.5·sin(10t)", [("k_s = 500, 0.5 + 0.5 sin 10t", 0.5, 0.5, 10.0, stiff_spring)];
    fig5_7, "paper-fig-5.7", "Fig 5.7: spring k_s = 50 N/m, current 0.05 + 0.05·sin(10t)", [("k_s = 50, 0.05 + 0.05 sin 10t", 0.05, 0.05, 10.0, soft_spring)];
    fig5_8, "paper-fig-5.8", "Fig 5.8: larger sump (0.6 × 0.2 m, H_1 = 0.45 m), current 0.5 + 0.5·sin(10t)", [("larger sump, 0.5 + 0.5 sin 10t", 0.5, 0.5, 10.0, larger_sump)];
    fig5_9, "paper-fig-5.9", "Fig 5.9: larger sump, current 0.05 + 0.05·sin(10t)", [("larger sump, 0.05 + 0.05 sin 10t", 0.05, 0.05, 10.0, larger_sump)];
    fig5_10, "paper-fig-5.10", "Fig 5.10: smaller sump (0.15 × 0.05 m, H_1 = 0.21 m), current 0.5 + 0.5·sin(10t)", [("smaller sump, 0.5 + 0.5 sin 10t", 0.5, 0.5, 10.0, smaller_sump)];
    fig5_11, "paper-fig-5.11", "Fig 5.11: smaller sump, current 0.05 + 0.05·sin(10t)", [("smaller sump, 0.05 + 0.05 sin 10t", 0.05, 0.05, 10.0, smaller_sump)];
    fig5_12, "paper-fig-5.12", "Fig 5.12: smaller sump, current 0.05 + 0.05·sin(t)", [("smaller sump, 0.05 + 0.05 sin t", 0.05, 0.05, 1.0, smaller_sump)];
    fig5_13, "paper-fig-5.13", "Fig 5.13: smaller sump, current 0.05 + 0.05·sin(0.1t)", [("smaller sump, 0.05 + 0.05 sin 0.1t", 0.05, 0.05, 0.1, smaller_sump)];
}

/// The paper's five panels, x_s, A_v, ṁ_v, p_y, h, and the filling with the most the sump
/// can give (`p_max`: where the sump runs dry). `title` is the study's description ("Fig 5.10:
/// …"); one run needs no legend.
fn five_panels(title: &str, results: &[(String, LevelResult)], scenarios: &[(String, Scenario)]) -> Figure {
    let single = results.len() == 1;
    let label = |l: &String| if single { String::new() } else { l.clone() };
    let trace = |col: &str, k: f64| -> Vec<Series> {
        results
            .iter()
            .map(|(l, r)| {
                let y = r.series().column(col).iter().map(|v| v * k).collect();
                Series::new(label(l), r.series().column("time_s"), y)
            })
            .collect()
    };
    // Supply minus exhaust (areas) and in minus out (flows), scaled: one signed trace each.
    let difference = |r: &LevelResult, plus: &str, minus: &str, k: f64| -> Vec<f64> {
        let (a, b) = (r.series().column(plus), r.series().column(minus));
        a.iter().zip(&b).map(|(x, y)| (x - y) * k).collect()
    };
    let signed = |plus: &str, minus: &str, k: f64| -> Vec<Series> {
        results
            .iter()
            .map(|(l, r)| Series::new(label(l), r.series().column("time_s"), difference(r, plus, minus, k)))
            .collect()
    };
    let mut filling = trace("filling", 1.0);
    let mut note = String::new();
    if let (Some((_, sc)), Some((_, r))) = (scenarios.first(), results.first()) {
        let p_max = sc.circuit.max_filling(&sc.sump);
        let t = r.series().column("time_s");
        let ends = vec![t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0)];
        let reached = r.series().column("filling").iter().copied().fold(0.0, f64::max);
        // Only a sump too small to fill the circuit has a limit worth drawing.
        if p_max < 1.0 {
            filling.push(Series::dashed(format!("p_max = {p_max:.2} (the sump runs dry)"), ends, vec![p_max; 2]));
            note = format!(
                "the oil in the sump fills the circuit to p_max = {p_max:.2} at most; the filling reaches {reached:.2}"
            );
        }
    }
    Figure {
        title: title.to_string(),
        note,
        x_label: "time [s]".into(),
        panels: vec![
            Panel { y_label: "x_s [mm]".into(), series: trace("spool_position_m", 1e3), ..Default::default() },
            Panel {
                y_label: "A_v [mm²] (supply +, exhaust −)".into(),
                series: signed("supply_area_m2", "exhaust_area_m2", 1e6),
                ..Default::default()
            },
            Panel {
                y_label: "ṁ_v [g/s] (in +, out −)".into(),
                series: signed("air_mass_flow_in_kg_s", "air_mass_flow_out_kg_s", 1e3),
                ..Default::default()
            },
            Panel {
                y_label: "p_y [bar gauge]".into(),
                series: trace("sump_pressure_gauge_pa", 1e-5),
                ..Default::default()
            },
            Panel { y_label: "oil level h [mm]".into(), series: trace("oil_level_m", 1e3), ..Default::default() },
            Panel { y_label: "filling p [-]".into(), series: filling, ..Default::default() },
        ],
        ..Default::default()
    }
}

fn level_findings(results: &[(String, LevelResult)]) -> Value {
    json!(results
        .iter()
        .map(|(l, r)| {
            let s = r.series();
            let h = s.column("oil_level_m");
            let p = s.column("sump_pressure_gauge_pa");
            let range = |v: &[f64]| {
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)
            };
            json!({
                "run": l,
                "oil_level_start_m": h.first(),
                "oil_level_end_m": h.last(),
                "oil_level_swing_m": range(&h),
                "sump_pressure_swing_pa": range(&p),
                "max_spool_position_m": s.column("spool_position_m").iter().copied().fold(f64::NEG_INFINITY, f64::max),
            })
        })
        .collect::<Vec<_>>())
}

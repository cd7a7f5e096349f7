//! Physics checks of the vehicle level against closed forms and conservation laws.
// Tests start from the paper default and change what each case needs, field by field.
#![allow(clippy::field_reassign_with_default)]

use retarder_core::constants::{G, KMH};
use retarder_core::control::pid::DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S;
use retarder_core::control::{ControlMode, PidParams, Signal};
use retarder_core::retarder::LambdaLaw;
use retarder_core::route::Route;
use retarder_core::scenario::Scenario;
use retarder_core::sim::vehicle_level::EventKind;
use retarder_core::sim::{run, EndReason, RunResult};
use retarder_core::vehicle::{RollingLoad, ShiftMode};

fn quiet(sc: &Scenario) -> RunResult {
    run(sc, &mut |_| {}).expect("run")
}

/// The default (SIMC) gains for the scenario's vehicle at 50 km/h.
fn simc(sc: &Scenario) -> PidParams {
    PidParams::simc(&sc.vehicle, &sc.retarder, 50.0 * KMH, DEFAULT_CLOSED_LOOP_TIME_CONSTANT_S, 0.1)
}

fn filling(p: f64) -> ControlMode {
    ControlMode::Filling { demand: Signal::Constant(p) }
}

/// A vehicle with no retarder, no engine drag (neutral), no air drag: only gravity and the
/// constant rolling force act, so `a = (−m·g·sinθ − c_r0·m·g·cosθ)/M` is constant and
/// `v = v0 + a·t`, `x = cosθ·(v0·t + ½·a·t²)`.
#[test]
fn coasting_under_constant_forces_matches_closed_form() {
    let mut sc = Scenario::default();
    sc.vehicle.drag_coefficient = 0.0;
    sc.vehicle.gearbox.shift = ShiftMode::Fixed { gear: 0 };
    sc.retarder.lambda = LambdaLaw::Linear { lambda0: 0.0, lambda1: 0.0 };
    sc.route = Route::constant(-5.0, None);
    sc.initial.speed_m_s = 10.0;
    sc.simulation.duration_s = 100.0;
    sc.simulation.solver.rtol = 1e-10;
    sc.simulation.solver.atol = 1e-10;
    let r = quiet(&sc);
    let th = (-0.05f64).atan();
    let m = sc.vehicle.mass_kg;
    let a = (-m * G * th.sin() - 0.007 * m * G * th.cos()) / sc.vehicle.equivalent_mass();
    let t = 100.0;
    let v = 10.0 + a * t;
    let x = th.cos() * (10.0 * t + 0.5 * a * t * t);
    let v_sim = r.series.last("speed_m_s").unwrap();
    let x_sim = r.series.last("distance_m").unwrap();
    assert!((v_sim - v).abs() / v < 1e-9, "v {v_sim} vs {v}");
    assert!((x_sim - x).abs() / x < 1e-9, "x {x_sim} vs {x}");
}

/// Gravity against quadratic air drag alone (no rolling, no driveline): with
/// `F = −m·g·sinθ` and `k = ½ρC_DA`, `M·v̇ = F − k·v²` has
/// `v(t) = v_t·tanh(atanh(v0/v_t) + t·k·v_t/M)`, `v_t = √(F/k)` (for v0 < v_t).
#[test]
fn gravity_against_air_drag_matches_tanh_law() {
    let mut sc = Scenario::default();
    sc.vehicle.rolling_c0 = 0.0;
    sc.vehicle.gearbox.shift = ShiftMode::Fixed { gear: 0 };
    sc.retarder.lambda = LambdaLaw::Linear { lambda0: 0.0, lambda1: 0.0 };
    sc.route = Route::constant(-3.0, None);
    sc.initial.speed_m_s = 5.0;
    sc.simulation.duration_s = 300.0;
    sc.simulation.solver.rtol = 1e-10;
    sc.simulation.solver.atol = 1e-10;
    let r = quiet(&sc);
    let th = (-0.03f64).atan();
    let f = -sc.vehicle.mass_kg * G * th.sin();
    let k = 0.5 * 1.25 * 0.7 * 6.4;
    let big_m = sc.vehicle.equivalent_mass();
    let vt = (f / k).sqrt();
    let t = r.series.column("time_s");
    let v = r.series.column("speed_m_s");
    for i in (0..t.len()).step_by(37) {
        let exact = vt * ((5.0 / vt).atanh() + t[i] * k * vt / big_m).tanh();
        assert!((v[i] - exact).abs() / exact < 1e-8, "t={} v={} exact={}", t[i], v[i], exact);
    }
}

/// Steady speed of the force balance on a constant grade at constant filling, solved here by
/// bisection: `m·g·sin|θ| = c_r0·m·g·cosθ + ½ρC_DA·v² + (G·(c0 + c1·ω) + λ(p)ρD⁵ω²)/r`,
/// `ω = v/r` (i_fd = 1, gear 4).
#[test]
fn terminal_speed_is_the_root_of_the_force_balance() {
    for &(grade, p) in &[(-4.0, 0.5), (-7.0, 1.0), (-2.5, 0.2)] {
        let mut sc = Scenario::default();
        sc.route = Route::constant(grade, None);
        sc.control.mode = filling(p);
        // The plant alone: no control-unit torque limit.
        sc.retarder.max_torque_nm = f64::INFINITY;
        sc.initial.speed_m_s = 15.0;
        sc.simulation.duration_s = 4000.0;
        sc.simulation.output_interval_s = 10.0;
        let r = quiet(&sc);
        let th = (grade / 100.0f64).atan();
        let m = sc.vehicle.mass_kg;
        let net = |v: f64| {
            let w = v / 0.54;
            let t_ret = (0.025 + 0.28 * p) * 850.0 * 0.32f64.powi(5) * w * w;
            let t_drag = 1.0 * (20.0 + 1.52 * w);
            -m * G * th.sin() - 0.007 * m * G * th.cos() - 0.5 * 1.25 * 0.7 * 6.4 * v * v - (t_ret + t_drag) / 0.54
        };
        let (mut lo, mut hi) = (0.1, 200.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if net(mid) > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let v_root = 0.5 * (lo + hi);
        let v_end = r.series.last("speed_m_s").unwrap();
        assert!((v_end - v_root).abs() / v_root < 1e-6, "grade {grade} p {p}: {v_end} vs {v_root}");
    }
}

/// A real-looking descent with grade changes, a sine demand and automatic shifting: gravity's
/// work equals ΔE_kin + every dissipation to 1e-6, and equals m·g·Δz.
#[test]
fn energy_closes_on_a_descent() {
    let mut sc = Scenario::default();
    sc.route =
        Route::from_segments(&[(800.0, -3.0), (1500.0, -7.5), (400.0, -1.0), (2500.0, -6.0), (300.0, 1.0)], 1200.0);
    sc.control.mode = ControlMode::Filling {
        demand: Signal::Sine { offset: 0.2, amplitude: 0.15, omega_rad_s: 0.05, phase_rad: 0.0 },
    };
    sc.vehicle.rolling_c2_s2_m2 = 2e-6;
    sc.vehicle.final_drive_ratio = 2.5;
    sc.vehicle.final_drive_efficiency = 0.96;
    sc.vehicle.gearbox.shift = ShiftMode::Automatic { upshift_rpm: 2100.0, downshift_rpm: 1000.0 };
    sc.ambient.wind_speed_m_s = -3.0;
    sc.initial.speed_m_s = 40.0 * KMH;
    sc.simulation.duration_s = 3000.0;
    // The balance is not an invariant the method keeps exactly (E_kin is quadratic in v):
    // it closes to the integration error, so tighten the tolerance to 1e-8.
    sc.simulation.solver.rtol = 1e-8;
    sc.simulation.solver.atol = 1e-8;
    let r = quiet(&sc);
    assert_eq!(r.summary.end_reason, EndReason::RouteEnd);
    let e = &r.summary.energy;
    assert!(e.relative_residual < 1e-6, "residual {:?}", e);
    let dz = r.summary.elevation_drop_m;
    let mg_dz = sc.vehicle.mass_kg * G * dz;
    assert!((e.gravity_j - mg_dz).abs() / mg_dz < 1e-6, "{} vs {}", e.gravity_j, mg_dz);
    assert!(e.final_drive_j > 0.0 && e.retarder_j > 0.0);
    assert!(r.summary.gear_shifts > 0);
}

/// The same run with the paper's rolling-load choice closes as well (F_N = F_ra depends on a).
#[test]
fn energy_closes_with_driven_axle_rolling_load() {
    let mut sc = Scenario::default();
    sc.vehicle.rolling_load = RollingLoad::DrivenAxle;
    sc.route = Route::sine(-4.0, 3.0, 900.0, 0.0, Some(6000.0));
    sc.control.mode = filling(0.7);
    sc.simulation.duration_s = 2000.0;
    let r = quiet(&sc);
    assert!(r.summary.energy.relative_residual < 1e-6, "{:?}", r.summary.energy);
}

/// Error against a tight reference falls with the step count like the method's order (5).
#[test]
fn convergence_follows_the_order_of_the_method() {
    let base = || {
        let mut sc = Scenario::default();
        sc.route = Route::sine(-5.0, 3.0, 700.0, 0.3, None);
        sc.control.mode = ControlMode::Filling {
            demand: Signal::Sine { offset: 0.5, amplitude: 0.4, omega_rad_s: 0.2, phase_rad: 0.0 },
        };
        sc.initial.speed_m_s = 12.0;
        sc.simulation.duration_s = 300.0;
        sc.simulation.output_interval_s = 300.0;
        sc
    };
    let with_tol = |rtol: f64| {
        let mut sc = base();
        sc.simulation.solver.rtol = rtol;
        sc.simulation.solver.atol = rtol;
        let r = quiet(&sc);
        (r.series.last("distance_m").unwrap(), r.series.last("speed_m_s").unwrap(), r.summary.solver.steps as f64)
    };
    let (x_ref, v_ref, _) = with_tol(1e-14);
    // The error of the end state: relative errors of distance and speed (the states that
    // control the steps; the energies ride along).
    let pts: Vec<(f64, f64)> = [1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
        .iter()
        .map(|&tol| {
            let (x, v, n) = with_tol(tol);
            ((x - x_ref).abs() / x_ref + (v - v_ref).abs() / v_ref, n)
        })
        .collect();
    assert!(pts.windows(2).all(|w| w[1].0 < w[0].0), "error must fall with rtol: {pts:?}");
    // Least-squares slope of ln(error) over ln(steps): −order.
    let (lx, ly): (Vec<f64>, Vec<f64>) = pts.iter().map(|(e, n)| (n.ln(), e.ln())).unzip();
    let mx = lx.iter().sum::<f64>() / lx.len() as f64;
    let my = ly.iter().sum::<f64>() / ly.len() as f64;
    let slope = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum::<f64>()
        / lx.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    assert!((4.3..6.0).contains(&-slope), "observed order {}: {pts:?}", -slope);
}

/// The default PID holds the paper bus at 50 km/h on −1.2 % within 0.5 km/h after the
/// initial transient (the foundation issue's acceptance case).
#[test]
fn default_pid_holds_50_kmh_on_minus_1_2_percent() {
    let mut sc = Scenario::default();
    sc.route = Route::constant(-1.2, None);
    sc.initial.speed_m_s = 50.0 * KMH;
    sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 50.0 * KMH, pid: simc(&sc) };
    sc.simulation.duration_s = 600.0;
    let r = quiet(&sc);
    let h = r.summary.speed_hold.expect("speed hold");
    let settle = h.settling_time_s.expect("settles");
    assert!(settle < 120.0, "settling {settle}");
    assert!(h.max_error_after_settling_km_h.unwrap() < 0.5);
    // At steady state the filling is the force balance's (eq V1 with dv/dt = 0, written out
    // here): the retarder takes what gravity gives less the air, the rolling resistance and the
    // engine's drag in gear, T_ret = (F_grade − F_air − F_roll)·η_fd·r/i_fd − T_drag, and
    // p = (T_ret/(ρ·D⁵·ω²) − λ_0)/λ_1.
    let (veh, ret) = (&sc.vehicle, &sc.retarder);
    let v = 50.0 * KMH;
    let theta = (-0.012f64).atan();
    let f_grade = veh.mass_kg * 9.80665 * (-theta.sin());
    let f_air = 0.5 * sc.ambient.air_density_kg_m3 * veh.drag_coefficient * veh.frontal_area_m2 * v * v;
    let f_roll = veh.rolling_c0 * veh.mass_kg * 9.80665 * theta.cos();
    let omega = veh.final_drive_ratio * v / veh.wheel_radius_m;
    let gb = &veh.gearbox;
    let g = match gb.shift {
        retarder_core::vehicle::ShiftMode::Fixed { gear } => gb.ratios[gear - 1],
        _ => unreachable!("the default gearbox is in a fixed gear"),
    };
    let t_drag = g * (gb.drag_c0_nm + gb.drag_c1_nm_s_rad * omega);
    let t_ret =
        (f_grade - f_air - f_roll) * veh.final_drive_efficiency * veh.wheel_radius_m / veh.final_drive_ratio - t_drag;
    let LambdaLaw::Linear { lambda0, lambda1 } = ret.lambda else { unreachable!("the default λ law is linear") };
    let expected = (t_ret / (ret.torque_scale() * omega * omega) - lambda0) / lambda1;
    assert!((0.3..0.8).contains(&expected), "a filling in the brake's working range: {expected}");
    let p = r.series.last("filling").unwrap();
    assert!((p - expected).abs() < 0.01, "filling {p}, the force balance's {expected}");
    let mean = h.mean_error_after_settling_km_h.expect("settles");
    assert!(mean.abs() < 0.05, "{mean}");
    // The summary accumulates row by row as the rows stream past; the same figures from the
    // whole record: the first row after the last one outside the band, and from the row that
    // ends the approach (the first whose error changed sign or no longer shrinks) the
    // trapezoidal mean of v − v_set and the largest |v − v_set|.
    let (t, v) = (r.series.column("time_s"), r.series.column("speed_km_h"));
    let err: Vec<f64> = v.iter().map(|x| x - 50.0).collect();
    let settled = err.iter().rposition(|e| e.abs() > 0.5).map_or(0, |i| i + 1);
    assert_eq!(t[settled], settle);
    let i0 = (settled..err.len())
        .find(|&k| k == 0 || err[k] * err[k - 1] <= 0.0 || err[k].abs() >= err[k - 1].abs())
        .expect("the approach ends");
    let area: f64 = (i0..t.len() - 1).map(|i| 0.5 * (err[i] + err[i + 1]) * (t[i + 1] - t[i])).sum();
    let direct = area / (t[t.len() - 1] - t[i0]);
    assert!((direct - mean).abs() < 1e-9, "{direct} vs {mean}");
    let max_after = err[i0..].iter().fold(0.0f64, |a, e| a.max(e.abs()));
    assert!((max_after - h.max_error_after_settling_km_h.unwrap()).abs() < 1e-9);
}

/// The PID demand is capped by the torque limit and the integral does not wind up: the small
/// brake cannot hold 50 km/h on −1.6 %, so the speed rises and the filling sits at 1.
#[test]
fn small_brake_saturates_without_windup() {
    use retarder_core::control::AntiWindup;
    // The release time: from the speed falling back below the set speed on the climb to the
    // demand dropping below 0.6.
    let release = |aw: AntiWindup| {
        let mut sc = Scenario::default();
        sc.retarder = retarder_core::scenario::Scenario::default().retarder.paper_small();
        sc.route = Route::from_segments(&[(3000.0, -1.6), (3000.0, 0.5)], 0.0);
        let pid = retarder_core::control::PidParams { anti_windup: aw, ..simc(&sc) };
        sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 50.0 * KMH, pid };
        // The retarder alone: the driver keeps off the service brakes.
        sc.driver.service_brakes = false;
        sc.simulation.duration_s = 2000.0;
        let r = quiet(&sc);
        let v = r.series.column("speed_km_h");
        let x = r.series.column("distance_m");
        let p = r.series.column("brake_demand");
        let i_end_descent = x.iter().position(|&d| d >= 3000.0).unwrap();
        assert!(v[i_end_descent] > 51.0, "speed must rise beyond the set speed on the descent");
        assert!((p[i_end_descent - 1] - 1.0).abs() < 1e-12);
        let t = r.series.column("time_s");
        let i_below = (i_end_descent..v.len()).find(|&i| v[i] < 50.0).expect("speed falls back");
        let i_release = (i_below..p.len()).find(|&i| p[i] < 0.6).map_or(f64::INFINITY, |i| t[i]);
        i_release - t[i_below]
    };
    // On the climb the speed falls back; once it is below the set speed the demand must drop
    // within a few seconds, with either anti-windup. Without one, the integral has summed the
    // whole descent's error (minutes at several km/h) and keeps braking far longer.
    let conditional = release(AntiWindup::Conditional);
    assert!(conditional < 5.0, "release took {conditional} s");
    let tracking = release(AntiWindup::BackCalculation { tracking_time_s: 1.0 });
    assert!(tracking < 5.0, "release took {tracking} s with back-calculation");
    let none = release(AntiWindup::None);
    assert!(none > 10.0 * conditional.max(1.0), "without anti-windup the release took only {none} s");
}

/// Upshifts happen when the engine speed reaches the upshift speed (events, not samples).
#[test]
fn automatic_gearbox_shifts_at_the_set_engine_speed() {
    let mut sc = Scenario::default();
    sc.vehicle.final_drive_ratio = 4.5;
    sc.vehicle.gearbox.shift = ShiftMode::Automatic { upshift_rpm: 2000.0, downshift_rpm: 900.0 };
    sc.route = Route::constant(-6.0, None);
    sc.control.mode = filling(0.0);
    sc.initial.speed_m_s = 3.0;
    sc.simulation.duration_s = 200.0;
    sc.simulation.output_interval_s = 0.05;
    let r = quiet(&sc);
    let gear = r.series.column("gear");
    let rpm = r.series.column("engine_speed_rpm");
    assert!(r.summary.gear_shifts >= 2);
    for i in 1..gear.len() {
        if gear[i] > gear[i - 1] {
            // The row before the shift is within one output step of 2000 rpm.
            assert!(rpm[i - 1] <= 2000.0 + 1e-6 && rpm[i - 1] > 1950.0, "rpm before shift {}", rpm[i - 1]);
        }
    }
    assert!(rpm.iter().all(|&n| n <= 2000.0 + 1e-6));
}

/// Output rows take the grade of the segment they lie in (segment boundaries are events).
#[test]
fn grade_column_follows_the_route() {
    let mut sc = Scenario::default();
    sc.route = Route::from_segments(&[(500.0, -2.0), (500.0, -8.0), (500.0, -4.0)], 100.0);
    sc.control.mode = filling(1.0);
    sc.simulation.output_interval_s = 0.5;
    let r = quiet(&sc);
    let x = r.series.column("distance_m");
    let g = r.series.column("grade_percent");
    let z = r.series.column("elevation_m");
    for i in 0..x.len() - 1 {
        if (x[i] - 500.0).abs() > 1e-6 && (x[i] - 1000.0).abs() > 1e-6 {
            assert_eq!(g[i], sc.route.grade_at(x[i]), "x = {}", x[i]);
        }
        assert!((z[i] - sc.route.elevation_at(x[i])).abs() < 1e-9);
    }
    assert_eq!(r.summary.end_reason, EndReason::RouteEnd);
    assert!((x[x.len() - 1] - 1500.0).abs() < 1e-6);
    assert!((r.summary.elevation_drop_m - 70.0).abs() < 1e-6);
}

/// Where the retarder runs out of torque the driver holds the speed at the set speed plus the
/// margin with the service brakes; their energy enters the balance.
#[test]
fn service_brakes_hold_the_margin_when_the_retarder_is_saturated() {
    let mut sc = Scenario::default();
    sc.retarder = retarder_core::scenario::Scenario::default().retarder.paper_small();
    sc.route = Route::constant(-3.0, Some(8000.0));
    sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 50.0 * KMH, pid: simc(&sc) };
    sc.simulation.duration_s = 1200.0;
    sc.simulation.solver.rtol = 1e-8;
    sc.simulation.solver.atol = 1e-8;
    let r = quiet(&sc);
    let v = r.series.column("speed_km_h");
    let f = r.series.column("service_brake_force_n");
    let t = r.series.column("time_s");
    // Threshold 52 km/h: after the driver's PI has settled (the integral takes ~10 s) the
    // speed stays within 0.2 km/h of it.
    for i in 0..v.len() {
        if t[i] > 120.0 {
            assert!((v[i] - 52.0).abs() < 0.2, "t={} v={}", t[i], v[i]);
        }
    }
    // Steady service force = the rest of the balance at 52 km/h on −3 % with full filling.
    let last = *f.last().unwrap();
    assert!(last > 3000.0, "service force {last}");
    let e = &r.summary.energy;
    assert!(e.service_j > 0.3 * e.gravity_j, "{e:?}");
    assert!(e.relative_residual < 1e-6, "{e:?}");
    // 8 km at 52 km/h take 554 s; the service brakes work from the first minute on.
    assert!(r.summary.service_brake_time_s > 450.0, "{}", r.summary.service_brake_time_s);
}

/// On ice the retarder's braking force exceeds what the driven axle can transmit: the run
/// flags it (column and summary intervals).
#[test]
fn adhesion_exceedance_is_flagged() {
    let mut sc = Scenario::default();
    sc.vehicle.final_drive_ratio = 4.1;
    sc.road.adhesion = 0.1;
    sc.route = Route::from_segments(&[(500.0, -2.0), (1500.0, -8.0)], 0.0);
    sc.control.mode = filling(1.0);
    sc.driver.service_brakes = false;
    sc.initial.speed_m_s = 20.0;
    sc.simulation.duration_s = 300.0;
    let r = quiet(&sc);
    let mu = r.series.column("adhesion_used");
    let flag = r.series.column("adhesion_exceeded");
    assert!(!r.summary.adhesion_exceeded.is_empty());
    for (m, f) in mu.iter().zip(&flag) {
        assert_eq!(*f == 1.0, *m > 0.1);
    }
    // 4000 N m behind a 4.1 axle = 30.4 kN on a rear load of about 120 kN: μ ≈ 0.25.
    assert!(r.summary.max_adhesion_used > 0.2 && r.summary.max_adhesion_used < 0.3, "{}", r.summary.max_adhesion_used);
}

/// Work of gravity against m·g·Δz of the route as simulated: holds only if every route piece
/// was entered at its boundary (a lost piece-end event leaves the old grade in the rates while
/// the elevation follows the route).
fn gravity_matches_elevation(sc: &Scenario, r: &RunResult) -> f64 {
    let x_end = r.series.last("distance_m").unwrap();
    let mg_dz = sc.vehicle.mass_kg * G * (sc.route.elevation_at(0.0) - sc.route.elevation_at(x_end));
    (r.summary.energy.gravity_j - mg_dz).abs() / mg_dz.abs()
}

/// A gear shift and a route segment's end at the same instant, and within 1e-10 s and 1e-9 s
/// of each other: both fire, the shift at its engine speed and the new grade from the
/// boundary on.
#[test]
fn a_gear_shift_at_a_segment_end_fires_both() {
    let mut base = Scenario::default();
    base.vehicle.final_drive_ratio = 4.5;
    base.vehicle.gearbox.shift = ShiftMode::Automatic { upshift_rpm: 2000.0, downshift_rpm: 900.0 };
    base.route = Route::constant(-6.0, None);
    base.control.mode = filling(0.0);
    base.initial.speed_m_s = 3.0;
    base.simulation.duration_s = 60.0;
    base.simulation.solver.rtol = 1e-9;
    base.simulation.solver.atol = 1e-9;
    let r0 = quiet(&base);
    let shift = *r0.events.iter().find(|e| matches!(e.kind, EventKind::Shift { .. })).expect("an upshift");
    let v = {
        // Speed at the shift, from the output row just before it (only to turn a time gap into
        // a distance gap).
        let t = r0.series.column("time_s");
        let i = t.iter().rposition(|&ti| ti <= shift.time_s).unwrap();
        r0.series.column("speed_m_s")[i]
    };
    for gap_s in [0.0, 1e-10, -1e-10, 1e-9, -1e-9] {
        let x_b = shift.distance_m + v * gap_s;
        let mut sc = base.clone();
        // Steeper after the boundary, so that the vehicle still accelerates through the shift.
        sc.route = Route::from_segments(&[(x_b, -6.0), (5000.0, -9.0)], 500.0);
        let r = quiet(&sc);
        let shift2 = r.events.iter().find(|e| matches!(e.kind, EventKind::Shift { .. })).expect("shift");
        let piece = r.events.iter().find(|e| matches!(e.kind, EventKind::PieceEnd { .. })).expect("segment end");
        assert!(
            (shift2.time_s - shift.time_s).abs() < 1e-8,
            "gap {gap_s}: shift at {} not {}",
            shift2.time_s,
            shift.time_s
        );
        assert!((piece.distance_m - x_b).abs() < 1e-6, "gap {gap_s}: boundary at {} not {x_b}", piece.distance_m);
        assert!((piece.time_s - shift2.time_s).abs() < 2e-9, "gap {gap_s}");
        let err = gravity_matches_elevation(&sc, &r);
        assert!(err < 1e-7, "gap {gap_s}: gravity work off by {err:e}");
    }
}

/// Segments shorter than one solver step: every boundary still fires, in order, and the grade
/// of each piece acts over exactly its length.
#[test]
fn three_segment_boundaries_inside_one_step() {
    let mut sc = Scenario::default();
    // At ~14 m/s the solver takes steps of seconds on a constant grade; the three middle
    // pieces together are 3 m long.
    sc.route = Route::from_segments(&[(700.0, -3.0), (1.0, -20.0), (1.0, 15.0), (1.0, -30.0), (900.0, -3.0)], 300.0);
    sc.control.mode = filling(0.2);
    sc.simulation.duration_s = 200.0;
    sc.simulation.output_interval_s = 50.0;
    sc.simulation.solver.rtol = 1e-9;
    sc.simulation.solver.atol = 1e-9;
    let r = quiet(&sc);
    let ends: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::PieceEnd { next_piece } => Some((next_piece, e.distance_m)),
            _ => None,
        })
        .collect();
    let expected = [(1, 700.0), (2, 701.0), (3, 702.0), (4, 703.0)];
    assert_eq!(ends.len(), 4, "{ends:?}");
    for ((p, x), (pe, xe)) in ends.iter().zip(expected) {
        assert_eq!(*p, pe);
        assert!((x - xe).abs() < 1e-6, "piece {p} entered at {x}, not {xe}");
    }
    // The steps around the short pieces are long: the events, not the step size, found them.
    assert!(r.summary.solver.steps < 200, "{} steps", r.summary.solver.steps);
    let err = gravity_matches_elevation(&sc, &r);
    assert!(err < 1e-8, "gravity work off by {err:e}");
}

/// A scenario built in code gets the checks of a scenario file: a mass no vehicle has is
/// refused with its key before the run, not discovered as a NaN in it.
#[test]
fn an_impossible_parameter_is_refused_before_the_run() {
    let mut sc = Scenario::default();
    sc.vehicle.mass_kg = 1e308;
    let e = run(&sc, &mut |_| {}).unwrap_err().to_string();
    assert!(e.contains("vehicle.mass_kg: expected a number in [100, 3e5], got 1e308"), "{e}");
}

/// The run's balance (its factors and each segment's sin θ, cos θ formed once) equals the
/// force balance formed from the parameters at every call, on every piece of a segment route,
/// on a sine route between its crests, under a host's grade, and with the rolling resistance
/// on the driven axle (the implicit-in-a case).
#[test]
fn the_balance_of_a_run_equals_the_one_shot_force_balance() {
    use retarder_core::sim::vehicle_level::{Mode, VehicleBalance};
    use retarder_core::vehicle::{longitudinal, LongitudinalInput};
    let segments = Route::from_segments(&[(800.0, -2.0), (500.0, -7.5), (1200.0, 1.0)], 0.0);
    let sine = Route::sine(-4.0, 2.5, 900.0, 0.3, None);
    for (route, load) in [
        (segments.clone(), RollingLoad::AllWheels),
        (segments, RollingLoad::DrivenAxle),
        (sine, RollingLoad::AllWheels),
    ] {
        let mut sc = Scenario { route, ..Scenario::default() };
        sc.vehicle.rolling_load = load;
        sc.vehicle.final_drive_efficiency = 0.93;
        let bal = VehicleBalance::new(&sc);
        let veh = &sc.vehicle;
        for &(x, v, t_ret) in &[(100.0, 12.0, 800.0), (1000.0, 21.0, 2500.0), (1900.0, 0.02, 0.0), (2300.0, 30.0, 4e3)]
        {
            for override_percent in [None, Some(-6.0)] {
                let piece = sc.route.piece_at(x);
                let mode = Mode {
                    piece,
                    gear: 4,
                    held_demand: 0.0,
                    grade_override_percent: override_percent,
                    service_force_n: 1500.0,
                };
                let b = bal.at(&sc, &mode, x, v, t_ret, 0.0);
                let grade = override_percent.unwrap_or_else(|| sc.route.grade_in(piece, x));
                let th = (grade / 100.0_f64).atan();
                let omega = veh.propshaft_speed(v);
                let omega_reg = veh.propshaft_speed(veh.regularisation_speed_m_s);
                let t_drag = veh.gearbox.drag_torque(4, omega, omega_reg);
                let f = longitudinal(
                    veh,
                    &sc.ambient,
                    &LongitudinalInput {
                        speed_m_s: v,
                        sin_theta: th.sin(),
                        cos_theta: th.cos(),
                        propshaft_torque_nm: t_drag + t_ret,
                        service_force_n: 1500.0,
                    },
                );
                let ctx = format!("{load:?} x={x} v={v} override={override_percent:?}");
                assert_eq!(b.grade_percent, grade, "{ctx}");
                assert!((b.omega_p - omega).abs() <= 1e-13 * omega.max(1.0), "{ctx}");
                assert!((b.drag_torque_nm - t_drag).abs() <= 1e-12 * t_drag.abs().max(1.0), "{ctx}");
                for (a, e) in [
                    (b.forces.accel_m_s2, f.accel_m_s2),
                    (b.forces.rear_axle_n, f.rear_axle_n),
                    (b.forces.rolling_n, f.rolling_n),
                    (b.forces.grade_n, f.grade_n),
                ] {
                    assert!((a - e).abs() <= 1e-12 * e.abs().max(1.0), "{ctx}: {a} vs {e}");
                }
            }
        }
    }
}

//! Components defined only here, composed into the full level without editing the driver or
//! the levels (docs/architecture.md, "Adding a component"): a constant-torque drag on the
//! propeller shaft (a bearing or seal, say) whose heat goes partly into the coolant and
//! partly into its own housing, which the air cools; and beside it, as a pair of parts, a
//! drag with a thermal cut-out (a mode and an event: it lets go when its housing reaches
//! 80 °C and engages again at 60 °C). They show in the state names, the columns, the
//! vehicle's energy closure, the coolant's heat balance and their own; the cut-out holds its
//! band.

use retarder_core::params::Value;
use retarder_core::real::{tanh, Real};
use retarder_core::sim::full_level::{simulate_into, simulate_with, states_with, FullSystem, N};
use retarder_core::sim::part::{Audit, DrivelinePart, Evaluation, Load, Port};
use retarder_core::sim::TimeSeries;
use retarder_core::solver::{Direction, OdeSystem};
use retarder_core::thermal::ZERO_C_K;
use std::fmt::Debug;

mod support;
use support::{coach, constant_speed, piece};

retarder_core::named_state! {
    /// The drag's housing.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Housing<T> {
        /// Housing temperature [K].
        pub temperature_k: T,
    }
}

retarder_core::named_state! {
    /// The drag's energy audit [J].
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct DragIntegrals<T> {
        /// Work taken from the shaft, ∫ T·ω dt.
        pub energy_j: T,
        /// Heat into the coolant.
        pub coolant_heat_j: T,
        /// Heat the housing lost to the air.
        pub air_heat_j: T,
    }
}

/// `T = T_d·tanh(ω/1 rad/s)` on the propeller shaft; a share `φ` of its power `P = T·ω`
/// goes into the coolant, the rest into a housing of heat capacity `C` that loses
/// `h·(T_h − T_amb)` to the air: `C·dT_h/dt = (1 − φ)·P − h·(T_h − T_amb)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ShaftDrag {
    torque_nm: f64,
    coolant_share: f64,
    heat_capacity_j_k: f64,
    conductance_w_k: f64,
}

const DRAG: ShaftDrag =
    ShaftDrag { torque_nm: 150.0, coolant_share: 0.4, heat_capacity_j_k: 20e3, conductance_w_k: 200.0 };

impl DrivelinePart for ShaftDrag {
    type State<T: Copy + Debug + PartialEq> = Housing<T>;
    type Integrals<T: Copy + Debug + PartialEq> = DragIntegrals<T>;
    const PREFIX: &'static str = "shaft_drag_";

    fn initial_state(&self) -> Housing<f64> {
        Housing { temperature_k: 20.0 + ZERO_C_K }
    }
    fn initial_integrals(&self) -> DragIntegrals<f64> {
        DragIntegrals { energy_j: 0.0, coolant_heat_j: 0.0, air_heat_j: 0.0 }
    }
    fn atol_scale(&self) -> Housing<f64> {
        Housing { temperature_k: 1.0 }
    }
    fn evaluate<D: Real>(&self, port: &Port<D>, st: &Housing<D>) -> Evaluation<D, Housing<D>, DragIntegrals<D>> {
        let omega = port.propshaft_speed_rad_s;
        let torque = tanh(omega) * self.torque_nm;
        let power = torque * omega;
        let to_coolant = power * self.coolant_share;
        let to_air = (st.temperature_k - (port.ambient_temperature_c + ZERO_C_K)) * self.conductance_w_k;
        Evaluation {
            load: Load { propshaft_torque_nm: torque, coolant_heat_w: to_coolant },
            rate: Housing { temperature_k: (power - to_coolant - to_air) * (1.0 / self.heat_capacity_j_k) },
            integral_rate: DragIntegrals { energy_j: power, coolant_heat_j: to_coolant, air_heat_j: to_air },
        }
    }
    fn audit(&self, i: &DragIntegrals<f64>) -> Audit {
        Audit { shaft_work_j: i.energy_j, coolant_heat_j: i.coolant_heat_j }
    }
    fn columns() -> Vec<String> {
        vec!["shaft_drag_temperature_c".into()]
    }
    fn row(&self, _port: &Port<f64>, st: &Housing<f64>, _int: &DragIntegrals<f64>, out: &mut Vec<f64>) {
        out.push(st.temperature_k - ZERO_C_K);
    }
}

retarder_core::named_state! {
    /// The cut-out's housing and its work [K, J].
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct CutOutIntegrals<T> {
        /// Work taken from the shaft, ∫ T·ω dt (all of it heats the housing).
        pub energy_j: T,
        /// Heat the housing lost to the air.
        pub air_heat_j: T,
    }
}

/// A drag `T_c·tanh(ω/1 rad/s)` while engaged, all its heat into a housing
/// (`C·dT_h/dt = P − h·(T_h − T_amb)`), with a thermal cut-out: engaged, it lets go when
/// `T_h` rises through `off_k`; released, it engages again when `T_h` falls through `on_k`.
/// Its mode is its own value (`engaged`); one event function, rising in either mode.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CutOut {
    torque_nm: f64,
    heat_capacity_j_k: f64,
    conductance_w_k: f64,
    off_k: f64,
    on_k: f64,
    engaged: bool,
}

const CUT_OUT: CutOut = CutOut {
    torque_nm: 100.0,
    heat_capacity_j_k: 10e3,
    conductance_w_k: 100.0,
    off_k: 80.0 + ZERO_C_K,
    on_k: 60.0 + ZERO_C_K,
    engaged: true,
};

impl DrivelinePart for CutOut {
    type State<T: Copy + Debug + PartialEq> = Housing<T>;
    type Integrals<T: Copy + Debug + PartialEq> = CutOutIntegrals<T>;
    const PREFIX: &'static str = "cut_out_";
    const EVENTS: usize = 1;

    fn initial_state(&self) -> Housing<f64> {
        Housing { temperature_k: 20.0 + ZERO_C_K }
    }
    fn initial_integrals(&self) -> CutOutIntegrals<f64> {
        CutOutIntegrals { energy_j: 0.0, air_heat_j: 0.0 }
    }
    fn atol_scale(&self) -> Housing<f64> {
        Housing { temperature_k: 1.0 }
    }
    fn evaluate<D: Real>(&self, port: &Port<D>, st: &Housing<D>) -> Evaluation<D, Housing<D>, CutOutIntegrals<D>> {
        let omega = port.propshaft_speed_rad_s;
        let torque = if self.engaged { tanh(omega) * self.torque_nm } else { D::from(0.0) };
        let power = torque * omega;
        let to_air = (st.temperature_k - (port.ambient_temperature_c + ZERO_C_K)) * self.conductance_w_k;
        Evaluation {
            load: Load { propshaft_torque_nm: torque, coolant_heat_w: D::from(0.0) },
            rate: Housing { temperature_k: (power - to_air) * (1.0 / self.heat_capacity_j_k) },
            integral_rate: CutOutIntegrals { energy_j: power, air_heat_j: to_air },
        }
    }
    fn audit(&self, i: &CutOutIntegrals<f64>) -> Audit {
        Audit { shaft_work_j: i.energy_j, coolant_heat_j: 0.0 }
    }
    fn events(&self, _port: &Port<f64>, st: &Housing<f64>, g: &mut [f64]) {
        g[0] = if self.engaged { st.temperature_k - self.off_k } else { self.on_k - st.temperature_k };
    }
    fn event_direction(_i: usize) -> Direction {
        Direction::Rising
    }
    fn fire(&mut self, _i: usize, _port: &Port<f64>, _st: &mut Housing<f64>) {
        self.engaged = !self.engaged;
    }
    fn columns() -> Vec<String> {
        vec!["cut_out_engaged".into()]
    }
    fn row(&self, _port: &Port<f64>, _st: &Housing<f64>, _int: &CutOutIntegrals<f64>, out: &mut Vec<f64>) {
        out.push(f64::from(u8::from(self.engaged)));
    }
}

/// The two parts as one.
type Parts = (ShaftDrag, CutOut);
const PARTS: Parts = (DRAG, CUT_OUT);

/// The length of the composed state vector: the level's plus the drag's 1 state and 3
/// integrals and the cut-out's 1 state and 2 integrals.
const L: usize = states_with::<Parts>();

/// The coach holding 60 km/h for 600 s on −6 % (six times the housing's C/h = 100 s),
/// tight tolerances for the closures.
fn scenario() -> retarder_core::scenario::Scenario {
    let mut extra = constant_speed(60.0);
    extra.push(("route.segments", Value::Array(vec![piece(20_000.0, -6.0)])));
    extra.push(("simulation.duration_s", Value::Num(600.0)));
    extra.push(("simulation.rtol", Value::Num(1e-8)));
    extra.push(("simulation.atol", Value::Num(1e-8)));
    extra.push(("thermal.ambient_temperature_c", Value::Num(20.0)));
    coach(&extra)
}

fn trapezoid(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2).zip(y.windows(2)).map(|(t, y)| 0.5 * (t[1] - t[0]) * (y[0] + y[1])).sum()
}

#[test]
fn a_part_defined_in_a_test_shows_in_the_names_the_columns_and_every_closure() {
    let sc = scenario();
    // State names: the level's, with the part's state among the step-controlled ones and its
    // integrals at the end of the passive tail.
    assert_eq!(L, N + 4 + 3);
    let (sys, _) = FullSystem::<Parts, L>::compose(&sc, PARTS);
    let names = sys.state_names();
    assert_eq!(names.len(), L);
    let at = |n: &str| names.iter().position(|x| *x == n).unwrap_or_else(|| panic!("no state {n} in {names:?}"));
    for state in ["shaft_drag_temperature_k", "cut_out_temperature_k"] {
        assert!(at(state) < L - sys.passive_tail());
        assert!(sys.atol_scale()[at(state)].is_finite());
    }
    assert_eq!(
        &names[L - 5..],
        &[
            "shaft_drag_energy_j",
            "shaft_drag_coolant_heat_j",
            "shaft_drag_air_heat_j",
            "cut_out_energy_j",
            "cut_out_air_heat_j"
        ]
    );
    assert_eq!(sys.passive_tail(), 10 + 3 + 2);
    // The cut-out's event follows the level's own.
    assert_eq!(sys.event_count(), FullSystem::new(&sc).0.event_count() + 1);

    let mut series = TimeSeries::default();
    let r = simulate_with::<Parts, L>(sc.checked().expect("a valid scenario"), PARTS, &mut |_| {}, &mut series)
        .expect("run");
    let s = &r.summary;
    let col = |n: &str| {
        assert!(series.index(n).is_some(), "no column {n}");
        series.column(n)
    };
    let t = col("time_s");
    let power = col("shaft_drag_power_w");
    let work = *col("shaft_drag_energy_j").last().unwrap();
    let cut_work = *col("cut_out_energy_j").last().unwrap();
    let parts_work = work + cut_work;

    // The vehicle's energy: the parts are two more sinks and the closure still holds.
    let e = &s.vehicle.energy;
    assert_eq!(e.part_j, Some(parts_work));
    assert!(e.relative_residual < 1e-7, "{e:?}");
    // Its work is the integral of its power column (trapezoid over the 1 s rows: the power
    // varies slowly while the speed is held).
    let integral = trapezoid(&t, &power);
    assert!((integral - work).abs() < 2e-3 * work, "{integral} against {work}");
    // T·ω at 60 km/h: ω_p = 16.67·4.1/0.54 = 126.5 rad/s, 150 N m ⇒ 19.0 kW for 600 s ≈ 11 MJ.
    assert!((work / 600.0 - 150.0 * (60.0 / 3.6) * 4.1 / 0.54).abs() < 0.02 * work / 600.0, "{work}");

    // The coolant's heat balance with the part's 40 % as one more source.
    let heat = s.thermal.part_heat_j.expect("the part's heat");
    assert!((heat - 0.4 * work).abs() < 1e-9 * work);
    // From the series: its last integral, and the trapezoid of its coolant-heat column.
    assert_eq!(heat, *col("shaft_drag_coolant_heat_j").last().unwrap());
    let heat_rows = trapezoid(&t, &col("shaft_drag_coolant_heat_w"));
    assert!((heat_rows - heat).abs() < 2e-3 * heat, "{heat_rows} against {heat}");
    assert!(s.thermal.heat_balance_relative_residual < 1e-10, "{:?}", s.thermal);

    // The part's own balance: work = coolant heat + air heat + C·ΔT_h.
    let t_h = *col("shaft_drag_temperature_k").last().unwrap();
    let air = *col("shaft_drag_air_heat_j").last().unwrap();
    let own = heat + air + DRAG.heat_capacity_j_k * (t_h - (20.0 + ZERO_C_K));
    assert!((own - work).abs() < 1e-7 * work, "{own} against {work}");
    // After 6 time constants (e^-6 of the 57 K rise: 0.14 K) the housing sits at its steady state, T_amb + (1 − φ)·P/h.
    let p_end = *power.last().unwrap();
    let steady = 20.0 + 0.6 * p_end / DRAG.conductance_w_k;
    let t_c = *col("shaft_drag_temperature_c").last().unwrap();
    assert!((t_c - steady).abs() < 0.5, "{t_c} °C against {steady} °C");

    // The cut-out's band. Engaged from 20 °C its housing heats towards T_amb + P/h with
    // τ = C/h = 100 s, P = 100 N m·126.5 rad/s = 12.65 kW: the rise of 60 K to 80 °C takes
    // −τ·ln(1 − 60/126.5) = 64.3 s; released it cools 60 → 40 K in τ·ln(1.5) = 40.5 s; engaged
    // again 40 → 60 K in τ·ln(86.5/66.5) = 26.3 s: a period of 66.8 s, 39 % of it engaged.
    // Without its event it would pass 80 °C and head for 146 °C.
    let (cut_t, engaged) = (col("cut_out_temperature_k"), col("cut_out_engaged"));
    let first_off = t.iter().zip(&engaged).find(|(_, &m)| m == 0.0).map(|(&t, _)| t).expect("it cuts out");
    assert!(first_off > 64.3 && first_off <= 64.3 + 1.0 + 0.1, "first cut-out in the row at {first_off} s");
    let hottest = cut_t.iter().copied().fold(f64::MIN, f64::max);
    assert!(hottest <= CUT_OUT.off_k + 1e-3, "{} °C", hottest - ZERO_C_K);
    let coolest_after = t.iter().zip(&cut_t).filter(|(&t, _)| t > first_off).map(|(_, &k)| k).fold(f64::MAX, f64::min);
    assert!(coolest_after >= CUT_OUT.on_k - 1e-3, "{} °C", coolest_after - ZERO_C_K);
    let late: Vec<f64> = t.iter().zip(&engaged).filter(|(&t, _)| t > 200.0).map(|(_, &m)| m).collect();
    let duty = late.iter().sum::<f64>() / late.len() as f64;
    assert!((duty - 26.3 / 66.8).abs() < 0.04, "engaged {duty:.3} of the time");
    // Its own balance: all its work heats the housing, which the air cools.
    let own = *col("cut_out_air_heat_j").last().unwrap()
        + CUT_OUT.heat_capacity_j_k * (cut_t.last().unwrap() - (20.0 + ZERO_C_K));
    assert!((own - cut_work).abs() < 1e-7 * cut_work, "{own} against {cut_work}");

    // The parts' share of the energy, and the retarder's relief: at a held speed the parts
    // take over braking the retarder did, `ΔE_ret ≈ E_P` (gravity's work is the route's
    // either way).
    let alone = {
        let mut series = TimeSeries::default();
        simulate_into(&sc, &mut |_| {}, &mut series).expect("run without the part").summary
    };
    let share = s.energy_shares.part.expect("the part's share");
    assert!((share - parts_work / (e.gravity_j - e.kinetic_change_j)).abs() < 1e-12);
    // The share from the series alone: the parts' work over gravity's less the kinetic change.
    let (grav, kin) = (col("energy_gravity_j"), col("kinetic_energy_j"));
    let share_rows = parts_work / (grav.last().unwrap() - (kin.last().unwrap() - kin[0]));
    assert!((share_rows - share).abs() < 1e-9 * share, "{share_rows} against {share}");
    assert!(alone.energy_shares.part.is_none() && alone.vehicle.energy.part_j.is_none());
    let relief = alone.vehicle.energy.retarder_j - e.retarder_j;
    assert!(
        (relief - parts_work).abs() < 0.03 * parts_work,
        "retarder relieved by {relief} J, the parts took {parts_work} J"
    );
}

//! The route map's preview (`control.grade_preview_s`, docs/control.md "Preview"): what the
//! control unit of a predictive downhill speed control knows of the road ahead.
//!
//! At a sample at distance `x` and speed `v` the unit looks `t_p` ahead, to `x_p = x + v·t_p`,
//! and asks for the brakes' torque at the propeller shaft that holds the set speed there, the
//! root of the force balance (V1, docs/physics.md §1) with the vehicle not accelerating:
//!
//! ```text
//! a(v_set, θ(x_p), T_h + T_drag) = 0      a affine in the propeller-shaft torque:
//! T_h + T_drag = T₁·a(0)/(a(0) − a(T₁))   (T₁ = 1000 N m; exact, two evaluations)
//! ```
//! `T_drag` the engine's drag through the engaged gear. The unit turns `T_h` into a demand
//! ([`super::unit::Sensed::hold_torque_nm`]) and adds it to the PID's, which corrects what
//! the map does not know (the other drags, a wrong mass, the grade between the map's points).
//! With `t_p` about the chain's response (the filling's ~0.5 s and the speed loop's delay) the
//! brake is already changing its torque when the grade changes under the wheels.
//!
//! The chain applies faster than it releases (the supply's pressure drives the sump's air in,
//! the sump's own pushes it out; docs/control.md): with an apply's preview time `t_a`
//! (`control.grade_preview_apply_s`, default `t_p`) the torque rises `t_a` ahead and falls `t_p`
//! ahead. Of the hold torques at the two horizons, `T(x + v·t_a)` and `T(x + v·t_p)`, the rule
//! `min` (for `t_a < t_p`; `max` for `t_a > t_p`) does that: a rise ahead is seen first at
//! the farther horizon and taken when the nearer one sees it, a fall is taken when the farther
//! one sees it; a bump shorter than `t_p − t_a` is not braked for.
//!
//! Within a speed band ±δ (`control.preview_band_km_h`) the grade `θ(x_p)` is replaced by the
//! slope at `x_p` of the taut string through the energy tube `z ± v_set·δ/g`, started from the
//! vehicle's energy height `z(x) + (v² − v_set²)/(2g)` ([`taut_string::slope_at`]): the
//! braking that changes least and keeps the speed in the band (docs/control.md). A vehicle
//! outside the band plans its return over `v_set·t_e` (`control.preview_entry_s`,
//! [`taut_string::slopes_with_entry`]).

use crate::control::unit::set_speed_at;
use crate::route::{taut_string, Route};
use crate::scenario::Scenario;
use crate::vehicle::{acceleration_on_grade, Ambient, VehicleParams};

/// The propeller-shaft torque the probe of the affine force balance uses [N m].
const PROBE_TORQUE_NM: f64 = 1000.0;

/// What the control unit knows for its preview: the preview time, the set speed and its
/// limits, and its model of the vehicle (the vehicle's own, with the mass it estimates,
/// `control.preview_mass_kg`).
#[derive(Debug, Clone)]
pub struct Preview {
    /// The preview time t_p [s] (of a fall of the torque; of both without an apply's).
    pub time_s: f64,
    /// The apply's preview time t_a [s]: of a rise of the torque.
    pub apply_time_s: f64,
    /// The speed band ±δ the feedforward may use [m/s] (0: none).
    pub band_m_s: f64,
    /// The time over which the string plans the return into the band from outside it [s]
    /// (0: a start outside is taken at the band's edge).
    pub entry_s: f64,
    /// The set speed [m/s].
    pub set_speed_m_s: f64,
    /// The route pieces' speed limits (`control.speed_limits`).
    pub speed_limits: Vec<(f64, f64)>,
    /// The unit's model of the vehicle.
    pub vehicle: VehicleParams,
    /// The air and wind it assumes (the scenario's).
    pub ambient: Ambient,
}

impl Preview {
    /// The scenario's preview; `None` without one (`control.grade_preview_s = 0`) or outside
    /// constant-speed mode.
    pub fn of(sc: &Scenario) -> Option<Self> {
        let set_speed_m_s = sc.control.mode.set_speed_m_s()?;
        let (time_s, band_m_s) = (sc.control.grade_preview_s, sc.control.preview_band_m_s);
        let apply_time_s = sc.control.apply_preview_s();
        sc.control.previews_map().then(|| {
            let mut vehicle = sc.vehicle.clone();
            vehicle.mass_kg = sc.control.preview_mass_kg.unwrap_or(vehicle.mass_kg);
            Self {
                time_s,
                apply_time_s,
                band_m_s,
                entry_s: sc.control.preview_entry_s,
                set_speed_m_s,
                speed_limits: sc.control.speed_limits.clone(),
                vehicle,
                ambient: sc.ambient.clone(),
            }
        })
    }

    /// The brakes' torque [N m] at the propeller shaft that holds the set speed ahead of
    /// distance `x` on `route` at speed `v` in `gear` (on the map's grade there, or within a
    /// band on the taut string's slope), net of the engine's drag: `t_p` ahead, or with an
    /// apply's preview time the `min` (`max`) of the two horizons' (module docs);
    /// `None` where the model's torque does not act on it (never for a real vehicle).
    pub fn hold_torque(&self, route: &Route, gear: usize, x: f64, v: f64) -> Option<f64> {
        let v = v.max(0.0);
        let (x_r, x_a) = (x + v * self.time_s, x + v * self.apply_time_s);
        let (set_r, set_a) = (self.set_speed_at(x_r), self.set_speed_at(x_a));
        let (grade_r, grade_a) = if self.band_m_s <= 0.0 {
            (route.grade_at(x_r), route.grade_at(x_a))
        } else if set_r == set_a {
            let [r, a] = self.string_slopes(route, x, v, set_r, [x_r, x_a]);
            (r, a)
        } else {
            (self.string_slopes(route, x, v, set_r, [x_r])[0], self.string_slopes(route, x, v, set_a, [x_a])[0])
        };
        let release = self.hold_on_grade(gear, set_r, grade_r);
        if self.apply_time_s == self.time_s {
            return release;
        }
        let apply = self.hold_on_grade(gear, set_a, grade_a);
        match (release, apply) {
            (Some(r), Some(a)) if self.apply_time_s < self.time_s => Some(r.min(a)),
            (Some(r), Some(a)) => Some(r.max(a)),
            (r, a) => r.or(a),
        }
    }

    /// The set speed at distance `x` (the speed limits in force there) [m/s].
    fn set_speed_at(&self, x: f64) -> f64 {
        set_speed_at(self.set_speed_m_s, &self.speed_limits, x)
    }

    /// The taut string's slopes [%] at `x_at`, from the vehicle's energy height at `x` and `v`
    /// about the set speed `v_set`, `y = z + (v² − v_set²)/(2g)`, in the tube `z ± v_set·δ/g`.
    fn string_slopes<const N: usize>(&self, route: &Route, x: f64, v: f64, v_set: f64, x_at: [f64; N]) -> [f64; N] {
        let g = crate::constants::G;
        let y = route.elevation_at(x) + (v * v - v_set * v_set) / (2.0 * g);
        let (w, entry_m) = (v_set * self.band_m_s / g, v_set * self.entry_s);
        taut_string::slopes_with_entry(route, x, y, w, x_at, entry_m).map(|s| 100.0 * s)
    }

    /// The torque that holds `v_set` on `grade` [%], net of the engine's drag: the root of the
    /// force balance, affine in the torque (module docs).
    fn hold_on_grade(&self, gear: usize, v_set: f64, grade: f64) -> Option<f64> {
        let a = |torque: f64| acceleration_on_grade(&self.vehicle, &self.ambient, v_set, grade, torque);
        let (a0, a1) = (a(0.0), a(PROBE_TORQUE_NM));
        let t_drag = self.vehicle.engine_drag_at(gear, v_set);
        (a0 > a1).then(|| PROBE_TORQUE_NM * a0 / (a0 - a1) - t_drag)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::acceleration;
    use crate::control::ControlMode;

    /// The default scenario holding 15 m/s with a preview of `t_p`.
    fn previewing(t_p: f64) -> Scenario {
        let mut sc = Scenario::default();
        let pid = crate::control::PidParams::with_gains(1.0, 0.1, 0.0, 0.1);
        sc.control.mode = ControlMode::ConstantSpeed { set_speed_m_s: 15.0, pid };
        sc.control.grade_preview_s = t_p;
        sc
    }

    /// The torque it returns holds the set speed: the force balance at v_set with T_h + T_drag
    /// accelerates by nothing (to rounding), on a steep and on a gentle grade, and it follows
    /// the grade `v·t_p` ahead, not the one under the wheels.
    #[test]
    fn the_hold_torque_is_the_force_balances_root_ahead() {
        let mut sc = previewing(2.0);
        sc.route = crate::route::Route::from_segments(&[(100.0, -2.0), (1000.0, -7.0)], 0.0);
        let (gear, p) = (0, Preview::of(&sc).expect("a preview"));
        // At x = 80 m and 15 m/s the preview reaches 110 m: the −7 % piece.
        let t = p.hold_torque(&sc.route, gear, 80.0, 15.0).expect("a torque");
        let a = acceleration(&sc, 15.0, -7.0, t);
        assert!(a.abs() < 1e-12, "{a} m/s² with {t} N m");
        // Braking is needed there: gravity's pull m·g·0.07 is more than the resistances.
        assert!(t > 0.0, "{t}");
        // At x = 50 m the preview reaches 80 m, still −2 %: less torque.
        let t2 = p.hold_torque(&sc.route, gear, 50.0, 15.0).unwrap();
        assert!(acceleration(&sc, 15.0, -2.0, t2).abs() < 1e-12 && t2 < t);
        // A unit that takes the vehicle for 10 % lighter asks for less: on −7 % the grade's
        // pull and the rolling resistance scale with the mass, the air drag does not, so by
        // more than 10 % of the torque.
        sc.control.preview_mass_kg = Some(0.9 * sc.vehicle.mass_kg);
        let light = Preview::of(&sc).unwrap().hold_torque(&sc.route, gear, 80.0, 15.0).unwrap();
        assert!(light < 0.9 * t, "{light} against {t}");
        sc.control.grade_preview_s = 0.0;
        assert!(Preview::of(&sc).is_none());
    }

    /// With an apply's preview time shorter than t_p the torque rises at the nearer horizon
    /// and falls at the farther one: 15 m/s, t_a = 0.3 s (4.5 m) and t_p = 1 s (15 m). Before
    /// a steepening at 110 m, from 100 m the farther horizon sees −7 % and the nearer −2 %: the
    /// −2 %'s torque (the rise waits); from 106 m both see −7 %. Before an easing at 110 m, from
    /// 100 m the farther sees −2 %: the −2 %'s torque (the fall is taken at once). An apply's
    /// time longer than t_p mirrors it (`max`).
    #[test]
    fn the_torque_rises_at_the_apply_horizon_and_falls_at_the_release_one() {
        let mut sc = previewing(1.0);
        sc.control.grade_preview_apply_s = Some(0.3);
        let p = Preview::of(&sc).expect("a preview");
        let hold = |grade: f64| {
            let route = crate::route::Route::constant(grade, None);
            let mut q = p.clone();
            (q.time_s, q.apply_time_s) = (0.0, 0.0);
            q.hold_torque(&route, 0, 0.0, 15.0).expect("a torque")
        };
        let steepening = crate::route::Route::from_segments(&[(110.0, -2.0), (1000.0, -7.0)], 0.0);
        let easing = crate::route::Route::from_segments(&[(110.0, -7.0), (1000.0, -2.0)], 0.0);
        let at = |route: &crate::route::Route, x: f64| p.hold_torque(route, 0, x, 15.0).expect("a torque");
        assert!(hold(-7.0) > hold(-2.0) + 100.0);
        assert_eq!(at(&steepening, 100.0), hold(-2.0));
        assert_eq!(at(&steepening, 106.0), hold(-7.0));
        assert_eq!(at(&easing, 100.0), hold(-2.0));
        assert_eq!(at(&easing, 94.0), hold(-7.0));
        // Mirrored: the apply slower than the release.
        let mut slow = p.clone();
        (slow.time_s, slow.apply_time_s) = (0.3, 1.0);
        assert_eq!(slow.hold_torque(&steepening, 0, 100.0, 15.0), Some(hold(-7.0)));
        assert_eq!(slow.hold_torque(&easing, 0, 100.0, 15.0), Some(hold(-7.0)));
        assert_eq!(slow.hold_torque(&easing, 0, 106.0, 15.0), Some(hold(-2.0)));
    }
}

//! Event location on a step's interpolant, shared by the integrators.
//!
//! After an accepted step the event functions at its end are compared with those at its start;
//! each crossing in its direction is located by the Illinois variant of regula falsi on the
//! interpolant to ~1e-12 s (relative). The earliest wins; the time returned lies just *after*
//! the crossing, where the event function already has its new sign.

use super::{OdeSystem, MAX_EVENTS};

/// Earliest crossing in `[t0, t1]`: (event index, time just after it).
pub fn locate<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    interp: impl Fn(f64) -> [f64; N],
    t0: f64,
    t1: f64,
    g0: &[f64],
    g1: &[f64],
) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    let mut gbuf = [0.0; MAX_EVENTS];
    let ne = g0.len();
    for i in 0..ne {
        let dir = sys.event_direction(i);
        if !dir.crosses(g0[i], g1[i]) {
            continue;
        }
        let (mut a, mut b) = (t0, t1);
        let (mut ga, mut gb) = (g0[i], g1[i]);
        let tol = 1e-12 * b.abs().max(1.0);
        let mut side = 0i32;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            let mut c = (a * gb - b * ga) / (gb - ga);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            sys.events(c, &interp(c), &mut gbuf[..ne]);
            let gc = gbuf[i];
            if dir.crosses(ga, gc) || gc == 0.0 {
                b = c;
                gb = gc;
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                a = c;
                ga = gc;
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        if best.is_none_or(|(_, tb)| b < tb) {
            best = Some((i, b));
        }
    }
    best
}

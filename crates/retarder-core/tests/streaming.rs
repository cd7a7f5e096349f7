//! Rows streamed to a sink: the figures of merit, accumulated row by row as the rows pass,
//! are the figures of the whole record; a run into a sink that keeps nothing reports the
//! same; a sink that fails ends the run with its error.

use retarder_core::params::Value;
use retarder_core::scenario::{ModelLevel, Scenario};
use retarder_core::sim::{run_level, run_level_into, Discard, OutputError, RowSink, SimError};

mod support;

/// The coach at the full level holding 60 km/h down 1.5 km of −4 % and 3 km of −12 % with
/// 150 kW of engine heat in the coolant: the retarder derates and the service brakes help,
/// so every figure has something to say.
fn steep_coach() -> Scenario {
    let mut keys = support::constant_speed(60.0);
    keys.extend([
        ("initial.coolant_temperature_c", Value::Num(94.0)),
        ("thermal.engine_heat_w", Value::Num(150e3)),
        ("route.segments", Value::Array(vec![support::piece(1500.0, -4.0), support::piece(3000.0, -12.0)])),
    ]);
    support::coach(&keys)
}

/// Trapezoidal time mean of a column.
fn time_mean(t: &[f64], y: &[f64]) -> f64 {
    let area: f64 = (0..t.len() - 1).map(|i| 0.5 * (y[i] + y[i + 1]) * (t[i + 1] - t[i])).sum();
    area / (t[t.len() - 1] - t[0])
}

#[test]
fn streamed_figures_are_the_figures_of_the_whole_record() {
    let sc = steep_coach();
    let kept = run_level(&sc, &mut |_| {}).expect("run");
    let s = kept.series();
    let col = |n: &str| s.column(n);
    let (t, x, v) = (col("time_s"), col("distance_m"), col("speed_km_h"));
    let (f_s, derate, cool, vset) =
        (col("service_brake_force_n"), col("derate_factor"), col("coolant_temperature_c"), col("set_speed_km_h"));
    let summary = kept.summary_json();
    let get = |p: &str| summary.pointer(p).unwrap_or_else(|| panic!("{p}")).clone();
    let num = |p: &str| get(p).as_f64().unwrap_or_else(|| panic!("{p} = {}", get(p)));
    // Something to check: the brakes and the derating both act in this run.
    assert!(f_s.iter().any(|&f| f > 0.0) && derate.iter().any(|&d| d < 1.0), "a run that tests nothing");

    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{what}: {a} vs {b}");
    let max_v = v.iter().copied().fold(f64::MIN, f64::max);
    close(num("/max_speed_km_h"), max_v, "max speed");
    let i_max = v.iter().position(|&x| x == max_v).unwrap();
    close(num("/max_speed_distance_m"), x[i_max], "where");
    close(num("/mean_speed_km_h"), time_mean(&t, &v), "mean speed");
    let service_time: f64 = (0..t.len() - 1).filter(|&i| f_s[i] > 0.0).map(|i| t[i + 1] - t[i]).sum();
    close(num("/service_brake_time_s"), service_time, "service-brake time");
    let first_use = (0..t.len()).find(|&i| f_s[i] > 0.0).unwrap();
    close(num("/service_brakes/first_use_distance_m"), x[first_use], "first use");
    let i_der = derate.iter().position(|&d| d < 1.0).unwrap();
    close(num("/thermal/derating_start_time_s"), t[i_der], "derating start");
    close(num("/thermal/min_derate_factor"), derate.iter().copied().fold(1.0, f64::min), "lowest derate");
    close(num("/thermal/peak_coolant_temperature_c"), cool.iter().copied().fold(f64::MIN, f64::max), "peak coolant");
    let margin = sc.driver.margin_m_s / retarder_core::constants::KMH;
    let above: f64 = (0..t.len() - 1).filter(|&i| v[i] > vset[i] + margin).map(|i| t[i + 1] - t[i]).sum();
    close(num("/time_above_limit_s"), above, "time above the limit");
    assert_eq!(num("/output_rows") as usize, s.len());

    // Streamed into a sink that keeps nothing: the same figures, to the bit.
    let streamed = run_level_into(&sc, &mut |_| {}, &mut Discard).expect("run");
    assert!(streamed.series().is_empty());
    assert_eq!(streamed.summary_json(), summary);
}

/// A sink that refuses its 100th row.
struct FailsAt(usize);

impl RowSink for FailsAt {
    fn begin(&mut self, _columns: &[&'static str]) -> Result<(), OutputError> {
        Ok(())
    }

    fn push(&mut self, _row: &[f64]) -> Result<(), OutputError> {
        self.0 -= 1;
        if self.0 == 0 {
            Err(OutputError("No space left on device".into()))
        } else {
            Ok(())
        }
    }
}

#[test]
fn a_sink_that_fails_ends_the_run_with_its_error() {
    for level in [ModelLevel::Vehicle, ModelLevel::Full] {
        let mut sc = steep_coach();
        sc.level = level;
        let err = run_level_into(&sc, &mut |_| {}, &mut FailsAt(100)).unwrap_err();
        assert_eq!(err, SimError::Output(OutputError("No space left on device".into())), "{level:?}");
        assert!(err.to_string().contains("cannot write the output rows: No space left"), "{err}");
    }
}

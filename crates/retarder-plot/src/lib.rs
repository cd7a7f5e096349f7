//! # retarder-plot
//!
//! Figures of stacked panels sharing one x axis, written as PNG and SVG with plotters. The
//! font (DejaVu Sans, Bitstream Vera licence, `assets/`) is embedded in the binary, so no
//! system fonts are needed.

#![forbid(unsafe_code)]

pub mod figure;
pub mod sign;
pub mod timeseries;

pub use figure::{save, Figure, Panel, PlotError, Series};
pub use sign::{save_sign, Sign};
pub use timeseries::{distance_figure, time_figure, valve_figure};

/// The figures of a run, with their file stems: the one place that knows which figures each
/// level draws.
pub fn figures(r: &retarder_core::sim::LevelResult, name: &str) -> Vec<(&'static str, Figure)> {
    use retarder_core::sim::LevelResult;
    match r {
        LevelResult::Vehicle(v) => {
            vec![("over_time", time_figure(&v.series, name)), ("over_distance", distance_figure(&v.series, name))]
        }
        LevelResult::Valve(v) => {
            let (file, zoom) =
                if v.summary.brake.is_some() { ("brake", "brake_step") } else { ("valve", "valve_step") };
            let whole = valve_figure(&v.series, name);
            let mut out = vec![(file, whole.clone())];
            // A current step: the spool and the ports move within tenths of a second of it, a
            // speck on the whole run's axis; a second figure shows that part.
            if let Some(step) = v.summary.pressure_step {
                let (t0, t1) = (step.step_time_s - 0.05, step.step_time_s + 0.4);
                out.push((
                    zoom,
                    Figure {
                        title: format!("{name}: the step at {} s", step.step_time_s),
                        note: format!("{t0:.2}–{t1:.2} s of the run; {file}.png shows all of it"),
                        x_range: Some((t0, t1)),
                        ..whole
                    },
                ));
            }
            out
        }
        LevelResult::Full(f) => vec![
            ("over_time", time_figure(&f.series, name)),
            ("over_distance", distance_figure(&f.series, name)),
            ("chain", timeseries::chain_figure(&f.series, name)),
        ],
    }
}

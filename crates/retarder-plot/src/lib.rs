//! # retarder-plot
//!
//! Figures of stacked panels sharing one x axis, written as PNG and SVG with plotters. The
//! font (DejaVu Sans, Bitstream Vera licence, `assets/`) is embedded in the binary, so no
//! system fonts are needed.

pub mod figure;
pub mod timeseries;

pub use figure::{save, Figure, Panel, PlotError, Series};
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
            let file = if v.summary.brake.is_some() { "brake" } else { "valve" };
            vec![(file, valve_figure(&v.series, name))]
        }
        LevelResult::Full(f) => vec![
            ("over_time", time_figure(&f.series, name)),
            ("over_distance", distance_figure(&f.series, name)),
            ("chain", timeseries::chain_figure(&f.series, name)),
        ],
    }
}

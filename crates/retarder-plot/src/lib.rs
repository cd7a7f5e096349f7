//! # retarder-plot
//!
//! Figures of stacked panels sharing one x axis, written as PNG and SVG with plotters. The
//! font (DejaVu Sans, Bitstream Vera licence, `assets/`) is embedded in the binary, so no
//! system fonts are needed.

pub mod figure;
pub mod timeseries;

pub use figure::{save, Figure, Panel, PlotError, Series};
pub use timeseries::{distance_figure, time_figure, valve_figure};

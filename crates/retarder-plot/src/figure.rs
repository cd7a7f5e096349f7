//! A figure: a title, panels stacked vertically over a shared x axis, each with its series.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::{Path, PathBuf};
use std::sync::Once;
use thiserror::Error;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Line colours, in order (Tableau 10, readable on white).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Most points drawn per series; longer series are thinned evenly (extremes of each bin kept).
const MAX_POINTS: usize = 4000;

/// Why a figure could not be written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The drawing backend failed.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file.
        path: String,
        /// The backend's message.
        message: String,
    },
}

/// One line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Draw dashed (limits, references).
    pub dashed: bool,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, dashed: false }
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, dashed: true }
    }
}

/// One panel: a y axis and its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y-axis label with unit, e.g. "speed [km/h]".
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// A whole figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title on top.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

fn finite_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) =
        vals.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    (lo <= hi).then_some((lo, hi))
}

/// Pads a range by 5 % (and opens a degenerate one).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo <= 1e-12 * hi.abs().max(1.0) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    } else {
        let d = 0.05 * (hi - lo);
        (lo - d, hi + d)
    }
}

/// Indices to draw: all, or min and max of each of MAX_POINTS/2 bins.
fn thin(n: usize, y: &[f64]) -> Vec<usize> {
    if n <= MAX_POINTS {
        return (0..n).collect();
    }
    let bins = MAX_POINTS / 2;
    let mut idx = Vec::with_capacity(MAX_POINTS + 1);
    for b in 0..bins {
        let (s, e) = (b * n / bins, ((b + 1) * n / bins).min(n));
        if s >= e {
            continue;
        }
        let (mut imin, mut imax) = (s, s);
        for i in s..e {
            if y[i] < y[imin] {
                imin = i;
            }
            if y[i] > y[imax] {
                imax = i;
            }
        }
        idx.push(imin.min(imax));
        if imin != imax {
            idx.push(imin.max(imax));
        }
    }
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root.titled(&fig.title, ("sans-serif", 22))?;
    let n = fig.panels.len().max(1);
    let areas = root.split_evenly((n, 1));
    let x_range = finite_range(fig.panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.x.iter().copied())))
        .unwrap_or((0.0, 1.0));
    let (x0, x1) = if x_range.1 > x_range.0 { x_range } else { padded(x_range.0, x_range.1) };
    for (k, (panel, area)) in fig.panels.iter().zip(areas.iter()).enumerate() {
        let last = k + 1 == n;
        let (y0, y1) = padded_opt(finite_range(panel.series.iter().flat_map(|s| s.y.iter().copied())));
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(20)
            .margin_top(6)
            .x_label_area_size(if last { 40 } else { 18 })
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .y_labels(5)
            .x_labels(10)
            .light_line_style(RGBColor(235, 235, 235));
        if last {
            mesh.x_desc(fig.x_label.as_str());
        }
        mesh.draw()?;
        let mut legend = false;
        for (i, s) in panel.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let idx = thin(s.x.len().min(s.y.len()), &s.y);
            let pts: Vec<(f64, f64)> =
                idx.iter().map(|&j| (s.x[j], s.y[j])).filter(|(a, b)| a.is_finite() && b.is_finite()).collect();
            let style = ShapeStyle::from(&color).stroke_width(2);
            let anno = if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            if !s.label.is_empty() {
                legend = true;
                anno.label(s.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
        }
        if legend {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font(("sans-serif", 13))
                .draw()?;
        }
    }
    root.present()
}

fn padded_opt(r: Option<(f64, f64)>) -> (f64, f64) {
    match r {
        Some((lo, hi)) => padded(lo, hi),
        None => (0.0, 1.0),
    }
}

/// Writes `stem.png` and `stem.svg`; returns the paths.
pub fn save(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    REGISTER.call_once(|| {
        // The font is compiled in; it always parses.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let h = 150 + 190 * fig.panels.len() as u32;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| PlotError::Draw { path: p.display().to_string(), message: e };
    draw(BitMapBackend::new(&png, (1100, h)).into_drawing_area(), fig).map_err(|e| err(&png, e.to_string()))?;
    draw(SVGBackend::new(&svg, (1100, h)).into_drawing_area(), fig).map_err(|e| err(&svg, e.to_string()))?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_extremes_and_ends() {
        let y: Vec<f64> = (0..100_000).map(|i| if i == 54_321 { 10.0 } else { (i as f64 * 0.001).sin() }).collect();
        let idx = thin(y.len(), &y);
        assert!(idx.len() <= MAX_POINTS + 1);
        assert!(idx.contains(&54_321));
        assert_eq!(*idx.last().unwrap(), 99_999);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn writes_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let fig = Figure {
            title: "test".into(),
            x_label: "time [s]".into(),
            panels: vec![Panel {
                y_label: "speed [km/h]".into(),
                series: vec![Series::new("v", vec![0.0, 1.0, 2.0], vec![50.0, 51.0, 50.5])],
            }],
        };
        let files = save(&fig, &dir.path().join("f")).unwrap();
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("speed [km/h]"));
    }
}

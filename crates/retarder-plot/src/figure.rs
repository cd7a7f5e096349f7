//! A figure: a title, panels stacked vertically over a shared x axis, each with its series.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};
use std::path::{Path, PathBuf};
use std::sync::Once;
use thiserror::Error;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font once (every drawing calls it first).
pub(crate) fn register() {
    REGISTER.call_once(|| {
        // The font is compiled in; it always parses.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Line colours, in order (Tableau 10, readable on white, then the lighter half of Tableau 20):
/// twenty before a colour repeats.
const PALETTE: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(174, 199, 232),
    RGBColor(255, 152, 150),
    RGBColor(152, 223, 138),
    RGBColor(255, 187, 120),
    RGBColor(197, 176, 213),
    RGBColor(196, 156, 148),
    RGBColor(247, 182, 210),
    RGBColor(199, 199, 199),
    RGBColor(219, 219, 141),
    RGBColor(158, 218, 229),
];

/// A sequential scale for ordered families (gears): dark blue → teal → green → olive (viridis'
/// darker 85 %, every step distinguishable on white).
const SEQUENCE: [RGBColor; 5] =
    [RGBColor(68, 1, 84), RGBColor(59, 82, 139), RGBColor(33, 145, 140), RGBColor(94, 201, 98), RGBColor(170, 200, 40)];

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
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Draw dashed (limits, references, linear models).
    pub dashed: bool,
    /// Palette index of its colour (None: its position in the panel), so that a dashed model
    /// can share the colour of the curve it models.
    pub colour: Option<usize>,
    /// Its place `(k, n)` in an ordered family of n lines (gears 1…n): coloured along a
    /// sequential scale instead of the palette.
    pub family: Option<(usize, usize)>,
}

impl Series {
    /// A solid line.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, dashed: false, colour: None, family: None }
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self { label: label.into(), x, y, dashed: true, colour: None, family: None }
    }

    /// The same line in colour `k` of the palette.
    pub fn coloured(mut self, k: usize) -> Self {
        self.colour = Some(k);
        self
    }

    /// The `k`-th (0-based) of an ordered family of `n` lines, coloured along a sequential scale.
    pub fn in_family(mut self, k: usize, n: usize) -> Self {
        self.family = Some((k, n));
        self
    }
}

/// One panel: a y axis and its lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// y-axis label with unit, e.g. "speed [km/h]".
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// The y range to show (None: from the data, padded). Parts of curves outside are
    /// clipped; say so in the figure's note.
    pub y_range: Option<(f64, f64)>,
}

/// A whole figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title on top.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// The x range to show (None: the data's).
    pub x_range: Option<(f64, f64)>,
    /// A logarithmic x axis with decade ticks (frequencies).
    pub x_log: bool,
    /// A line under the title: what is clipped, what a dashed line is (empty: none).
    pub note: String,
}

fn finite_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) =
        vals.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    (lo <= hi).then_some((lo, hi))
}

/// Pads a range by 5 % (and opens a degenerate one: a curve that stays at zero is drawn at
/// the bottom of [0, 1]).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if lo == 0.0 && hi == 0.0 {
        return (0.0, 1.0);
    }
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

/// The tick step plotters picks for `n` labels over a span: the smallest of 1, 2, 5 × 10^k
/// that is at least span/n.
fn tick_step(span: f64, n: usize) -> f64 {
    let raw = (span / n.max(1) as f64).abs().max(1e-300);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * decade).find(|s| *s >= raw * (1.0 - 1e-9)).unwrap_or(10.0 * decade)
}

/// A tick label with the decimals the value needs and no more: `50`, `0.5`, `1`, `0.02`,
/// never `-0` (`step` is about the ticks' spacing; plotters may choose one a notch finer).
pub fn tick_label(v: f64, step: f64) -> String {
    let step = step.abs().max(1e-300);
    if v.abs() < 1e-9 * step {
        return "0".into();
    }
    let finest = ((-step.log10().floor()).max(0.0) as usize) + 2;
    let d = (0..=finest)
        .find(|&d| {
            let k = 10f64.powi(d as i32);
            ((v * k).round() / k - v).abs() <= 1e-6 * step
        })
        .unwrap_or(finest);
    format!("{v:.d$}")
}

/// A tick label of a logarithmic axis: 0.01, 0.1, 1, 10, 100, 2, 5, …
pub fn log_tick_label(v: f64) -> String {
    let s = format!("{:.4}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Width of the legend column right of the panels [px]: room for the longest label (about
/// 7.2 px a character at 13 px), between 150 and 420.
fn legend_width(fig: &Figure) -> u32 {
    let longest = fig.panels.iter().flat_map(|p| p.series.iter().map(|s| s.label.chars().count())).max().unwrap_or(0);
    (44.0 + 7.2 * longest as f64).clamp(150.0, 420.0) as u32
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root.titled(&fig.title, ("sans-serif", 22))?;
    let root = if fig.note.is_empty() {
        root
    } else {
        let (w, _) = root.dim_in_pixel();
        let style =
            TextStyle::from(("sans-serif", 14)).color(&RGBColor(90, 90, 90)).pos(Pos::new(HPos::Center, VPos::Top));
        root.draw_text(&fig.note, &style, (w as i32 / 2, 0))?;
        root.margin(22, 0, 0, 0)
    };
    let n = fig.panels.len().max(1);
    // Each panel as high as its legend needs (the heights of `save`), shared out in proportion.
    let heights: Vec<u32> = fig.panels.iter().map(panel_height).collect();
    let total: u32 = heights.iter().sum::<u32>().max(1);
    let (_, h_px) = root.dim_in_pixel();
    let mut breaks = vec![];
    let mut acc = 0;
    for h in heights.iter().take(heights.len().saturating_sub(1)) {
        acc += h;
        breaks.push((acc as u64 * h_px as u64 / total as u64) as i32);
    }
    let areas =
        if fig.panels.is_empty() { vec![root.clone()] } else { root.split_by_breakpoints(&[] as &[i32], &breaks) };
    let legend = fig.panels.iter().any(|p| p.series.iter().any(|s| !s.label.is_empty()));
    let legend_w = legend_width(fig);
    let all_x = fig.panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.x.iter().copied()));
    let data_x = if fig.x_log { finite_range(all_x.filter(|x| *x > 0.0)) } else { finite_range(all_x) };
    let (x0, x1) = match fig.x_range.or(data_x) {
        Some((a, b)) if b > a => (a, b),
        Some((a, b)) => padded(a, b),
        None => (0.0, 1.0),
    };
    // Each panel's y range of what is visible in the x range.
    let y_ranges: Vec<(f64, f64)> = fig
        .panels
        .iter()
        .map(|panel| {
            let visible = panel
                .series
                .iter()
                .flat_map(|s| s.x.iter().zip(&s.y).filter(|(x, _)| **x >= x0 && **x <= x1).map(|(_, y)| *y));
            panel.y_range.unwrap_or_else(|| padded_opt(finite_range(visible)))
        })
        .collect();
    let y_area = y_ranges.iter().map(|&r| y_area_width(r)).max().unwrap_or(78);
    for (k, (panel, area)) in fig.panels.iter().zip(areas.iter()).enumerate() {
        let last = k + 1 == n;
        let (w, _) = area.dim_in_pixel();
        let (plot, side) = if legend {
            let (p, s) = area.split_horizontally(w.saturating_sub(legend_w));
            (p, Some(s))
        } else {
            (area.clone(), None)
        };
        let (y0, y1) = y_ranges[k];
        let fmt = PanelStyle { x_label: last.then_some(fig.x_label.as_str()), y_label: &panel.y_label, y_area };
        if fig.x_log {
            draw_panel(&plot, (x0..x1).log_scale(), (y0, y1), (x0, x1), panel, &fmt, true)?;
        } else {
            draw_panel(&plot, x0..x1, (y0, y1), (x0, x1), panel, &fmt, false)?;
        }
        if let Some(side) = side {
            draw_legend(&side, panel)?;
        }
    }
    root.present()
}

/// The labels of a panel.
struct PanelStyle<'a> {
    x_label: Option<&'a str>,
    y_label: &'a str,
    /// Width of the y-axis label area [px], the same for every panel (the x axes line up).
    y_area: u32,
}

/// Width of the y-axis label area [px] for tick labels over `(y0, y1)`: the rotated axis label
/// (about 30 px) and the longest tick label (7.5 px a character at 13 px), so the two never
/// overlap.
fn y_area_width((y0, y1): (f64, f64)) -> u32 {
    let step = tick_step(y1 - y0, 5);
    let longest = if step > 0.0 && step.is_finite() {
        let first = (y0 / step).ceil() as i64;
        (0..=((y1 - y0) / step).floor() as i64 + 1)
            .map(|k| tick_label((first + k) as f64 * step, step).chars().count())
            .max()
            .unwrap_or(1)
    } else {
        1
    };
    (36.0 + 7.5 * longest as f64).max(70.0) as u32
}

/// A series' colour: its own, or by its place in the panel.
fn colour_of(s: &Series, i: usize) -> RGBColor {
    if let Some((k, n)) = s.family {
        let u = if n > 1 { k as f64 / (n - 1) as f64 } else { 0.0 } * (SEQUENCE.len() - 1) as f64;
        let j = (u.floor() as usize).min(SEQUENCE.len() - 2);
        let w = u - j as f64;
        let (a, b) = (SEQUENCE[j], SEQUENCE[j + 1]);
        let mix = |x: u8, y: u8| (x as f64 + w * (y as f64 - x as f64)).round() as u8;
        return RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2));
    }
    PALETTE[s.colour.unwrap_or(i) % PALETTE.len()]
}

/// Height of a panel [px]: 190, or what its legend needs (20 px a line).
fn panel_height(p: &Panel) -> u32 {
    let entries = p.series.iter().filter(|s| !s.label.is_empty()).count() as u32;
    190.max(20 * entries + 40)
}

fn draw_panel<DB: DrawingBackend, X>(
    area: &DrawingArea<DB, Shift>,
    x_spec: X,
    (y0, y1): (f64, f64),
    (x0, x1): (f64, f64),
    panel: &Panel,
    style: &PanelStyle<'_>,
    log: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(16)
        .margin_top(6)
        .x_label_area_size(if style.x_label.is_some() { 40 } else { 18 })
        .y_label_area_size(style.y_area)
        .build_cartesian_2d(x_spec, y0..y1)?;
    let (y_step, x_step) = (tick_step(y1 - y0, 5), tick_step(x1 - x0, 10));
    let y_fmt = move |v: &f64| tick_label(*v, y_step);
    let x_fmt = move |v: &f64| if log { log_tick_label(*v) } else { tick_label(*v, x_step) };
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(style.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .y_labels(5)
        .x_labels(10)
        .y_label_formatter(&y_fmt)
        .x_label_formatter(&x_fmt)
        .light_line_style(RGBColor(235, 235, 235));
    if let Some(x) = style.x_label {
        mesh.x_desc(x);
    }
    mesh.draw()?;
    for (i, s) in panel.series.iter().enumerate() {
        let color = colour_of(s, i);
        let idx = thin(s.x.len().min(s.y.len()), &s.y);
        let pts = idx.iter().map(|&j| (s.x[j], s.y[j]));
        let line = ShapeStyle::from(&color).stroke_width(2);
        for run in visible_runs(pts, (x0, x1), (y0, y1), log) {
            for piece in split_at_turns(run, |p| chart.backend_coord(p)) {
                if s.dashed {
                    chart.draw_series(DashedLineSeries::new(piece, 7, 5, line))?;
                } else {
                    chart.draw_series(LineSeries::new(piece, line))?;
                }
            }
        }
    }
    Ok(())
}

/// The runs of consecutive points inside the shown ranges: a curve that leaves the panel
/// (a clipped range) stops at its edge and starts again where it comes back, instead of
/// being flattened along the edge.
fn visible_runs(
    pts: impl Iterator<Item = (f64, f64)>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    log: bool,
) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (x, y) in pts {
        let inside =
            x.is_finite() && y.is_finite() && (!log || x > 0.0) && (x0..=x1).contains(&x) && (y0..=y1).contains(&y);
        match runs.last_mut() {
            Some(run) if inside => run.push((x, y)),
            Some(run) if !run.is_empty() => runs.push(Vec::new()),
            _ => {}
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// A run cut where, on the canvas, it turns back on itself (by more than about 154°, the cosine
/// of the turn below −0.9). plotters draws a 2 px line as one polygon with mitred joins and caps
/// only the outer side of a sharp turn, so at a near-reversal the outer join overshoots the
/// turn (the coach's 0.378 A current peak at 5.47 km was drawn at 0.445 A) and the inner one
/// lands tens of pixels off the line, leaving a stray pixel (at 4.49 km, 0.58 A). Cut there,
/// each piece ends plainly at the turn, where the next one starts (a dashed line's pattern
/// starts again there). `pixel` maps a point to the canvas.
fn split_at_turns(run: Vec<(f64, f64)>, pixel: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<Vec<(f64, f64)>> {
    let sharp = |a: (i32, i32), b: (i32, i32)| {
        let (a, b) = ((f64::from(a.0), f64::from(a.1)), (f64::from(b.0), f64::from(b.1)));
        a.0 * b.0 + a.1 * b.1 < -0.9 * a.0.hypot(a.1) * b.0.hypot(b.1)
    };
    let mut pieces = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    // The last two distinct canvas points of the run so far.
    let (mut before, mut at) = (None::<(i32, i32)>, None::<(i32, i32)>);
    for p in run {
        let q = pixel(&p);
        if at == Some(q) {
            piece.push(p);
            continue;
        }
        if let (Some(b), Some(a)) = (before, at) {
            if sharp((a.0 - b.0, a.1 - b.1), (q.0 - a.0, q.1 - a.1)) {
                let tip = *piece.last().expect("the turn's point");
                pieces.push(std::mem::replace(&mut piece, vec![tip]));
            }
        }
        (before, at) = (at, Some(q));
        piece.push(p);
    }
    if !piece.is_empty() {
        pieces.push(piece);
    }
    pieces
}

/// The panel's legend, in the column right of it: a line sample and the label per series.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = TextStyle::from(("sans-serif", 13)).color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = 16;
    for (i, s) in panel.series.iter().enumerate().filter(|(_, s)| !s.label.is_empty()) {
        let color = colour_of(s, i);
        let line = ShapeStyle::from(&color).stroke_width(2);
        if s.dashed {
            area.draw(&PathElement::new(vec![(6, y), (14, y)], line))?;
            area.draw(&PathElement::new(vec![(20, y), (28, y)], line))?;
        } else {
            area.draw(&PathElement::new(vec![(6, y), (28, y)], line))?;
        }
        area.draw_text(&s.label, &text, (36, y))?;
        y += 20;
    }
    Ok(())
}

fn padded_opt(r: Option<(f64, f64)>) -> (f64, f64) {
    match r {
        Some((lo, hi)) => padded(lo, hi),
        None => (0.0, 1.0),
    }
}

/// Writes an 8-bit RGB image as a PNG file.
pub(crate) fn write_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), png::EncodingError> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    enc.set_compression(png::Compression::Best);
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()
}

/// Writes `stem.png` and `stem.svg`; returns the paths.
pub fn save(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register();
    let h = 150 + fig.panels.iter().map(panel_height).sum::<u32>().max(190);
    let w = 860 + legend_width(fig);
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| PlotError::Draw { path: p.display().to_string(), message: e };
    // Drawn into an RGB buffer and encoded here (the png crate): plotters' own encoder would
    // bring the whole `image` crate into the build for this one format.
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(), fig)
        .map_err(|e| err(&png, e.to_string()))?;
    write_png(&png, w, h, &rgb).map_err(|e| err(&png, e.to_string()))?;
    draw(SVGBackend::new(&svg, (w, h)).into_drawing_area(), fig).map_err(|e| err(&svg, e.to_string()))?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fourteen lines (a 12-speed chart): every colour differs, the family's in order of
    /// darkness, and the panel is tall enough for its legend (20 px a line).
    #[test]
    fn many_series_get_distinct_colours_and_room_for_their_legend() {
        let mut series = vec![Series::new("a", vec![], vec![]), Series::new("b", vec![], vec![])];
        series.extend((0..12).map(|g| Series::dashed(format!("gear {}", g + 1), vec![], vec![]).in_family(g, 12)));
        let colours: Vec<RGBColor> = series.iter().enumerate().map(|(i, s)| colour_of(s, i)).collect();
        for i in 0..colours.len() {
            for j in 0..i {
                assert_ne!(colours[i], colours[j], "series {i} and {j}");
            }
        }
        let lum = |c: &RGBColor| 0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64;
        assert!(colours[2..].windows(2).all(|w| lum(&w[0]) < lum(&w[1])), "{colours:?}");
        let plain: Vec<RGBColor> = (0..20).map(|i| colour_of(&Series::new("x", vec![], vec![]), i)).collect();
        assert!((0..20).all(|i| (0..i).all(|j| plain[i] != plain[j])), "the palette repeats within 20");
        let panel = Panel { series, ..Default::default() };
        assert!(panel_height(&panel) >= 20 * 14 + 16, "{}", panel_height(&panel));
        // Tick labels as long as "59.9785" get a label area wider than the default.
        assert!(y_area_width((59.9771, 59.9787)) > y_area_width((0.0, 100.0)));
    }

    /// The coil current's path at 4.49 km on the coach's pass, on the canvas: along (322–324,
    /// 378), down to (325, 429), up to (325, 425) and down again, then along. The turns at
    /// (325, 429) and (325, 425) reverse it (cosines −0.9998 and −1): the run is cut at each,
    /// the next piece starting at the same point; the gentle turn at (324, 378) (cosine 0.02)
    /// and a point repeated on the same pixel are not cuts.
    #[test]
    fn a_run_is_cut_where_it_turns_back() {
        let run = vec![
            (322.0, 378.0),
            (324.0, 378.0),
            (324.2, 378.0),
            (325.0, 429.0),
            (325.0, 425.0),
            (325.0, 429.0),
            (327.0, 429.0),
        ];
        let pixel = |p: &(f64, f64)| (p.0 as i32, p.1 as i32);
        let pieces = split_at_turns(run, pixel);
        let want: Vec<Vec<(f64, f64)>> = vec![
            vec![(322.0, 378.0), (324.0, 378.0), (324.2, 378.0), (325.0, 429.0)],
            vec![(325.0, 429.0), (325.0, 425.0)],
            vec![(325.0, 425.0), (325.0, 429.0), (327.0, 429.0)],
        ];
        assert_eq!(pieces, want);
        // A straight or gently bent run stays whole.
        let gentle = vec![(0.0, 0.0), (10.0, 0.0), (20.0, 5.0), (30.0, 0.0)];
        assert_eq!(split_at_turns(gentle.clone(), pixel), vec![gentle]);
    }

    #[test]
    fn thinning_keeps_extremes_and_ends() {
        let y: Vec<f64> = (0..100_000).map(|i| if i == 54_321 { 10.0 } else { (i as f64 * 0.001).sin() }).collect();
        let idx = thin(y.len(), &y);
        assert!(idx.len() <= MAX_POINTS + 1);
        assert!(idx.contains(&54_321));
        assert_eq!(*idx.last().unwrap(), 99_999);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
    }

    /// A curve leaving the shown range is cut there and resumes where it comes back.
    #[test]
    fn curves_are_cut_at_the_edges_not_flattened() {
        let pts = [(0.0, 1.0), (1.0, 5.0), (2.0, 9.0), (3.0, 4.0), (4.0, f64::NAN), (5.0, 2.0)];
        let runs = visible_runs(pts.into_iter(), (0.0, 10.0), (0.0, 6.0), false);
        assert_eq!(runs, vec![vec![(0.0, 1.0), (1.0, 5.0)], vec![(3.0, 4.0)], vec![(5.0, 2.0)]]);
    }

    /// Ticks carry the decimals they need: no `100.0`, no `-0`.
    #[test]
    fn tick_labels_have_no_needless_decimals() {
        assert_eq!(tick_step(100.0, 5), 20.0);
        assert_eq!(tick_label(100.0, 20.0), "100");
        assert_eq!(tick_step(1.0, 5), 0.2);
        assert_eq!(tick_label(0.4, 0.2), "0.4");
        assert_eq!(tick_label(-1e-17, 0.2), "0");
        // Plotters may put ticks at half the step estimated: they keep their digit.
        assert_eq!(tick_label(1.5, 1.0), "1.5");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_step(0.03, 5), 0.01);
        assert_eq!(tick_label(0.02, 0.01), "0.02");
        assert_eq!(tick_step(3.6e5, 10), 5e4);
        assert_eq!(tick_label(150000.0, 5e4), "150000");
        assert_eq!(log_tick_label(0.01), "0.01");
        assert_eq!(log_tick_label(100.0), "100");
        assert_eq!(log_tick_label(2.0), "2");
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
                ..Default::default()
            }],
            ..Default::default()
        };
        let files = save(&fig, &dir.path().join("f")).unwrap();
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.contains("speed [km/h]"));
    }
}

//! A weight-specific speed sign, as posted beside the road on a long grade (docs/wss.md): a
//! white board with a black border, a heading (the grade and its length), one line per mass
//! band with its speed, and a footer that says where the speeds come from.

use crate::figure::{register, write_png, PlotError};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// The sign's text.
#[derive(Debug, Clone, PartialEq)]
pub struct Sign {
    /// The heading lines (e.g. "TRUCKS", "6 % GRADE NEXT 8 km").
    pub heading: Vec<String>,
    /// One line per band: the mass band and the speed (e.g. ("up to 20 t", "80 km/h")).
    pub bands: Vec<(String, String)>,
    /// Small print under the board.
    pub footer: String,
}

const WIDTH: u32 = 640;
const LINE: u32 = 64;

fn height(sign: &Sign) -> u32 {
    60 + LINE * (sign.heading.len() + sign.bands.len()) as u32 + 24 + 70
}

fn draw<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, sign: &Sign) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    area.fill(&WHITE).map_err(e)?;
    let board_bottom = height(sign) as i32 - 60;
    // The board: a black border inside a white margin, rounded by a second inset line.
    area.draw(&Rectangle::new([(20, 20), (WIDTH as i32 - 20, board_bottom)], BLACK.stroke_width(8))).map_err(e)?;
    area.draw(&Rectangle::new([(32, 32), (WIDTH as i32 - 32, board_bottom - 12)], BLACK.stroke_width(2))).map_err(e)?;
    let centre = WIDTH as i32 / 2;
    let mut y = 40 + LINE as i32 / 2;
    let bold = ("sans-serif", 40).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center));
    for h in &sign.heading {
        area.draw(&Text::new(h.clone(), (centre, y), bold.clone())).map_err(e)?;
        y += LINE as i32;
    }
    // A rule between the heading and the bands.
    area.draw(&PathElement::new(
        vec![(60, y - LINE as i32 / 2 + 6), (WIDTH as i32 - 60, y - LINE as i32 / 2 + 6)],
        BLACK.stroke_width(3),
    ))
    .map_err(e)?;
    y += 12;
    let left = ("sans-serif", 38).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let right = ("sans-serif", 38).into_font().color(&BLACK).pos(Pos::new(HPos::Right, VPos::Center));
    for (band, speed) in &sign.bands {
        area.draw(&Text::new(band.clone(), (64, y), left.clone())).map_err(e)?;
        area.draw(&Text::new(speed.clone(), (WIDTH as i32 - 64, y), right.clone())).map_err(e)?;
        y += LINE as i32;
    }
    let small = ("sans-serif", 15).into_font().color(&RGBColor(80, 80, 80)).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw(&Text::new(sign.footer.clone(), (centre, board_bottom + 30), small)).map_err(e)?;
    area.present().map_err(e)
}

/// Writes `stem.png` and `stem.svg`; returns the paths.
pub fn save_sign(sign: &Sign, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register();
    let (w, h) = (WIDTH, height(sign));
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let err = |p: &Path, e: String| PlotError::Draw { path: p.display().to_string(), message: e };
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(), sign).map_err(|e| err(&png, e))?;
    write_png(&png, w, h, &rgb).map_err(|e| err(&png, e.to_string()))?;
    draw(SVGBackend::new(&svg, (w, h)).into_drawing_area(), sign).map_err(|e| err(&svg, e))?;
    Ok(vec![png, svg])
}

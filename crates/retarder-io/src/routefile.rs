//! Route files: CSV profiles and GPX tracks (docs/physics.md §8).
//!
//! **CSV.** A header row names the columns with their units; the distance column is
//! `distance_m` or `distance_km` (horizontal distance), the profile column `elevation_m` or
//! `grade_percent`. Other columns are ignored. An elevation profile is joined by straight
//! lines; a grade profile holds each row's grade until the next row's distance (the last
//! row ends the route). Distances must increase strictly.
//!
//! **GPX.** Track points (`trkpt`, or route points `rtept` if there is no track) with `lat`,
//! `lon` and an `<ele>` child. The horizontal distance between points is the haversine
//! great-circle distance on a sphere of the mean Earth radius R = 6 371 008.8 m:
//!
//! ```text
//! d = 2R·asin(√(sin²(Δφ/2) + cos φ₁·cos φ₂·sin²(Δλ/2)))
//! ```
//! Points closer than 1 cm to the previous one are dropped (GPS loggers repeat points when
//! standing). The elevation is then smoothed (`route.smoothing_window_m`, default 100 m for
//! GPX; see `retarder_core::route::smooth_elevation`).
//!
//! Every point keeps the line of the file it came from, so that a grade outside the limits
//! of `route.grade_percent` (checked on the route as simulated, after smoothing) is reported
//! as `file:line`.

use retarder_core::route::ProfilePoint;
use std::path::Path;

/// Mean Earth radius (IUGG) [m].
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

pub use retarder_core::params::ProfileKind;
use retarder_core::route::MAX_GRADE_PERCENT;

/// Points read from a route file, each with the file line it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct FileProfile {
    /// What the values are.
    pub kind: ProfileKind,
    /// The points, strictly increasing in distance.
    pub points: Vec<ProfilePoint>,
    /// The 1-based file line of each point.
    pub lines: Vec<usize>,
}

/// A problem in a route file, at a line where known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    /// 1-based line.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl FileError {
    fn at(line: usize, message: impl Into<String>) -> Self {
        Self { line: Some(line), message: message.into() }
    }

    fn whole(message: impl Into<String>) -> Self {
        Self { line: None, message: message.into() }
    }

    /// `path:line: message` (or `path: message`).
    pub fn located(&self, path: &str) -> String {
        match self.line {
            Some(l) => format!("{path}:{l}: {}", self.message),
            None => format!("{path}: {}", self.message),
        }
    }
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// Haversine distance between two (lat, lon) points in degrees [m].
pub fn haversine_m(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dp = p2 - p1;
    let dl = (lon2 - lon1).to_radians();
    let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M * a.sqrt().min(1.0).asin()
}

/// The 1-based line of the CSV record that starts at byte `byte` (the csv reader's own line
/// count skips comment lines, and its position may point at the comments before a record).
pub(crate) fn line_of(text: &str, byte: u64) -> usize {
    let mut start = (byte as usize).min(text.len());
    let mut line = text.as_bytes()[..start].iter().filter(|&&b| b == b'\n').count() + 1;
    while let Some(rest) = text.get(start..) {
        let end = rest.find('\n');
        let this = rest[..end.unwrap_or(rest.len())].trim();
        match end {
            Some(e) if this.is_empty() || this.starts_with('#') => {
                start += e + 1;
                line += 1;
            }
            _ => break,
        }
    }
    line
}

fn check_increasing(points: &[ProfilePoint], lines: &[usize], what: &str) -> Result<(), FileError> {
    if points.len() < 2 {
        return Err(FileError::whole(format!("needs at least two {what}, found {}", points.len())));
    }
    for (i, w) in points.windows(2).enumerate() {
        if w[1].distance_m <= w[0].distance_m {
            return Err(FileError::at(
                lines[i + 1],
                format!("distances must increase: {} m after {} m", w[1].distance_m, w[0].distance_m),
            ));
        }
    }
    Ok(())
}

/// Reads a CSV profile; errors read `path:line: …`.
pub fn read_csv(path: &Path) -> Result<FileProfile, String> {
    let label = path.display().to_string();
    let text = crate::text::read_text(path)?;
    parse_csv(&text).map_err(|e| e.located(&label))
}

/// Parses a CSV profile from text.
pub fn parse_csv(text: &str) -> Result<FileProfile, FileError> {
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| FileError::whole(format!("header: {e}")))?.clone();
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    // Both distance columns may be given if they agree (to 1 m, a kilometre column's last digit);
    // a row where they do not is refused.
    let km_too = find("distance_m").and(find("distance_km"));
    let (dist_col, dist_scale) = match (find("distance_m"), find("distance_km")) {
        (Some(i), _) => (i, 1.0),
        (None, Some(i)) => (i, 1000.0),
        _ => {
            return Err(FileError::whole(format!(
                "the header must name a distance column 'distance_m' or 'distance_km' (found: {})",
                header.iter().collect::<Vec<_>>().join(", ")
            )))
        }
    };
    let (val_col, is_grade) = match (find("elevation_m"), find("grade_percent")) {
        (Some(i), None) => (i, false),
        (None, Some(i)) => (i, true),
        (Some(_), Some(_)) => return Err(FileError::whole("give either 'elevation_m' or 'grade_percent', not both")),
        (None, None) => {
            return Err(FileError::whole(format!(
                "the header must name 'elevation_m' or 'grade_percent' (found: {})",
                header.iter().collect::<Vec<_>>().join(", ")
            )))
        }
    };
    let (mut points, mut lines) = (Vec::new(), Vec::new());
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| line_of(text, p.byte()));
            FileError { line, message: e.to_string() }
        })?;
        let line = rec.position().map_or(0, |p| line_of(text, p.byte()));
        let num = |col: usize, name: &str| -> Result<f64, FileError> {
            let s = rec.get(col).unwrap_or("");
            let v: f64 = s.parse().map_err(|_| FileError::at(line, format!("{name} '{s}' is not a number")))?;
            if !v.is_finite() {
                return Err(FileError::at(line, format!("{name} must be finite, got '{s}'")));
            }
            Ok(v)
        };
        let d = num(dist_col, &header[dist_col])? * dist_scale;
        if let Some(k) = km_too {
            let km = num(k, &header[k])?;
            if (km * 1000.0 - d).abs() > 1.0 {
                return Err(FileError::at(
                    line,
                    format!(
                        "distance_m {d} and distance_km {km} disagree ({} m apart); give one distance column",
                        (km * 1000.0 - d).abs()
                    ),
                ));
            }
        }
        let v = num(val_col, &header[val_col])?;
        if is_grade && v.abs() > MAX_GRADE_PERCENT {
            return Err(FileError::at(
                line,
                format!("grade {v} % is outside ±{MAX_GRADE_PERCENT} % (the limit of route.grade_percent)"),
            ));
        }
        if !is_grade && v.abs() > MAX_ELEVATION_M {
            return Err(FileError::at(line, format!("elevation {v} m is outside ±{MAX_ELEVATION_M} m")));
        }
        if d.abs() > MAX_DISTANCE_M {
            return Err(FileError::at(line, format!("distance {d} m is beyond {MAX_DISTANCE_M} m")));
        }
        points.push(ProfilePoint { distance_m: d, value: v });
        lines.push(line);
    }
    check_increasing(&points, &lines, "rows")?;
    let kind = if is_grade { ProfileKind::Grade } else { ProfileKind::Elevation };
    Ok(FileProfile { kind, points, lines })
}

/// Largest elevation magnitude in a route file [m] (beyond any road on Earth).
pub const MAX_ELEVATION_M: f64 = 1e4;
/// Longest route [m].
pub const MAX_DISTANCE_M: f64 = 1e7;

/// Reads a GPX file into distance–elevation points (not yet smoothed); errors read
/// `path:line: …`.
pub fn read_gpx(path: &Path) -> Result<FileProfile, String> {
    let label = path.display().to_string();
    let text = crate::text::read_text(path)?;
    parse_gpx(&text).map_err(|e| e.located(&label))
}

/// Parses GPX text into distance–elevation points.
pub fn parse_gpx(text: &str) -> Result<FileProfile, FileError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        FileError::at(p.row as usize, format!("column {}: not valid XML: {e}", p.col))
    })?;
    let mut pts: Vec<roxmltree::Node> = doc.descendants().filter(|n| n.has_tag_name("trkpt")).collect();
    if pts.is_empty() {
        pts = doc.descendants().filter(|n| n.has_tag_name("rtept")).collect();
    }
    if pts.is_empty() {
        return Err(FileError::whole("no track points (<trkpt>) or route points (<rtept>)"));
    }
    let (mut out, mut lines) = (Vec::with_capacity(pts.len()), Vec::with_capacity(pts.len()));
    let mut last: Option<(f64, f64)> = None;
    let mut dist = 0.0;
    for (i, n) in pts.iter().enumerate() {
        let line = doc.text_pos_at(n.range().start).row as usize;
        let attr = |name: &str| -> Result<f64, FileError> {
            let s = n.attribute(name).ok_or_else(|| FileError::at(line, format!("point {} has no '{name}'", i + 1)))?;
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| FileError::at(line, format!("point {}: '{name}' = '{s}' is not a number", i + 1)))
        };
        let (lat, lon) = (attr("lat")?, attr("lon")?);
        if lat.abs() > 90.0 || lon.abs() > 180.0 {
            return Err(FileError::at(line, format!("point {}: lat/lon out of range", i + 1)));
        }
        let ele = n.children().find(|c| c.has_tag_name("ele")).and_then(|c| c.text()).ok_or_else(|| {
            FileError::at(line, format!("point {} has no elevation (<ele>); a route needs elevation", i + 1))
        })?;
        let z: f64 = ele
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && v.abs() <= MAX_ELEVATION_M)
            .ok_or_else(|| {
                FileError::at(
                    line,
                    format!("point {}: elevation '{}' is not a number within ±{MAX_ELEVATION_M} m", i + 1, ele.trim()),
                )
            })?;
        if let Some((la, lo)) = last {
            let d = haversine_m(la, lo, lat, lon);
            if d < 0.01 {
                continue;
            }
            dist += d;
        }
        last = Some((lat, lon));
        out.push(ProfilePoint { distance_m: dist, value: z });
        lines.push(line);
    }
    check_increasing(&out, &lines, "distinct points")?;
    Ok(FileProfile { kind: ProfileKind::Elevation, points: out, lines })
}

pub use retarder_core::route::steep_piece;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn haversine_along_a_meridian_is_r_dphi() {
        // One degree of latitude: R·π/180 = 111 195.08 m.
        let d = haversine_m(45.0, 7.0, 46.0, 7.0);
        assert!((d - EARTH_RADIUS_M * std::f64::consts::PI / 180.0).abs() < 1e-6);
        // Along the equator likewise.
        assert!((haversine_m(0.0, 0.0, 0.0, 1.0) - d).abs() < 1e-6);
    }

    #[test]
    fn csv_needs_named_columns() {
        assert!(parse_csv("a,b\n0,1\n1,2\n").unwrap_err().message.contains("distance"));
        // Both distance columns: agreeing to 1 m is fine, a row that disagrees is refused.
        assert!(parse_csv("distance_m,distance_km,elevation_m\n0,0,100\n1234.6,1.235,90\n").is_ok());
        let e = parse_csv("distance_m,distance_km,elevation_m\n0,0,100\n1500,1.6,90\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("disagree") && e.message.contains("100 m apart"), "{}", e.message);
        let e = parse_csv("distance_m,elevation_m\n0,100\n0,90\n").unwrap_err();
        assert!(e.message.contains("increase") && e.line == Some(3), "{e}");
        let p = parse_csv("distance_km,grade_percent\n0,-5\n# a comment\n1.5,-7\n3,0\n").unwrap();
        assert_eq!(p.kind, ProfileKind::Grade);
        assert_eq!(
            p.points,
            vec![
                ProfilePoint { distance_m: 0.0, value: -5.0 },
                ProfilePoint { distance_m: 1500.0, value: -7.0 },
                ProfilePoint { distance_m: 3000.0, value: 0.0 },
            ]
        );
        assert_eq!(p.lines, vec![2, 4, 5]);
        let e = parse_csv("distance_m,grade_percent\n0,-5\n100,-60\n").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }

    #[test]
    fn steep_pieces_are_found() {
        let p = parse_csv("distance_m,elevation_m\n0,100\n10,99\n11,89\n20,88\n").unwrap();
        // 10 m down over 1 m between the second and third rows: −1000 %.
        assert_eq!(steep_piece(&p.points), Some((1, -1000.0)));
        assert_eq!(p.lines[1], 3);
    }

    #[test]
    fn gpx_without_elevation_is_an_error() {
        let g =
            r#"<gpx><trk><trkseg><trkpt lat="45" lon="7"></trkpt><trkpt lat="45.01" lon="7"/></trkseg></trk></gpx>"#;
        let e = parse_gpx(g).unwrap_err();
        assert!(e.message.contains("no elevation") && e.line == Some(1), "{e}");
    }
}

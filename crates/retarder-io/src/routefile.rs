//! Route files: CSV profiles and GPX tracks (MODEL.md §8).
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

use retarder_core::route::ProfilePoint;
use std::path::Path;

/// Mean Earth radius (IUGG) [m].
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// What a CSV profile holds.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvProfile {
    /// Distance–elevation points.
    Elevation(Vec<ProfilePoint>),
    /// Distance–grade points (grade holds until the next distance).
    Grade(Vec<ProfilePoint>),
}

/// Haversine distance between two (lat, lon) points in degrees [m].
pub fn haversine_m(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let dp = p2 - p1;
    let dl = (lon2 - lon1).to_radians();
    let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M * a.sqrt().min(1.0).asin()
}

fn check_increasing(points: &[ProfilePoint], what: &str) -> Result<(), String> {
    if points.len() < 2 {
        return Err(format!("needs at least two {what}, found {}", points.len()));
    }
    for (i, w) in points.windows(2).enumerate() {
        if w[1].distance_m <= w[0].distance_m {
            return Err(format!(
                "distances must increase: {what} {} has {} m after {} m",
                i + 2,
                w[1].distance_m,
                w[0].distance_m
            ));
        }
    }
    Ok(())
}

/// Reads a CSV profile.
pub fn read_csv(path: &Path) -> Result<CsvProfile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read '{}': {e}", path.display()))?;
    parse_csv(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parses a CSV profile from text.
pub fn parse_csv(text: &str) -> Result<CsvProfile, String> {
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| format!("header: {e}"))?.clone();
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    let (dist_col, dist_scale) = match (find("distance_m"), find("distance_km")) {
        (Some(i), _) => (i, 1.0),
        (None, Some(i)) => (i, 1000.0),
        _ => {
            return Err(format!(
                "the header must name a distance column 'distance_m' or 'distance_km' (found: {})",
                header.iter().collect::<Vec<_>>().join(", ")
            ))
        }
    };
    let (val_col, is_grade) = match (find("elevation_m"), find("grade_percent")) {
        (Some(i), None) => (i, false),
        (None, Some(i)) => (i, true),
        (Some(_), Some(_)) => return Err("give either 'elevation_m' or 'grade_percent', not both".into()),
        (None, None) => {
            return Err(format!(
                "the header must name 'elevation_m' or 'grade_percent' (found: {})",
                header.iter().collect::<Vec<_>>().join(", ")
            ))
        }
    };
    let mut points = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let line = rec.position().map_or(0, |p| p.line());
        let num = |col: usize, name: &str| -> Result<f64, String> {
            let s = rec.get(col).unwrap_or("");
            let v: f64 = s.parse().map_err(|_| format!("line {line}: {name} '{s}' is not a number"))?;
            if !v.is_finite() {
                return Err(format!("line {line}: {name} must be finite"));
            }
            Ok(v)
        };
        let d = num(dist_col, &header[dist_col])? * dist_scale;
        let v = num(val_col, &header[val_col])?;
        if is_grade && v.abs() > 50.0 {
            return Err(format!("line {line}: grade {v} % is outside ±50 %"));
        }
        points.push(ProfilePoint { distance_m: d, value: v });
    }
    check_increasing(&points, "rows")?;
    Ok(if is_grade { CsvProfile::Grade(points) } else { CsvProfile::Elevation(points) })
}

/// Reads a GPX file into distance–elevation points (not yet smoothed).
pub fn read_gpx(path: &Path) -> Result<Vec<ProfilePoint>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read '{}': {e}", path.display()))?;
    parse_gpx(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parses GPX text into distance–elevation points.
pub fn parse_gpx(text: &str) -> Result<Vec<ProfilePoint>, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not valid XML: {e}"))?;
    let mut pts: Vec<roxmltree::Node> = doc.descendants().filter(|n| n.has_tag_name("trkpt")).collect();
    if pts.is_empty() {
        pts = doc.descendants().filter(|n| n.has_tag_name("rtept")).collect();
    }
    if pts.is_empty() {
        return Err("no track points (<trkpt>) or route points (<rtept>)".into());
    }
    let mut out: Vec<ProfilePoint> = Vec::with_capacity(pts.len());
    let mut last: Option<(f64, f64)> = None;
    let mut dist = 0.0;
    for (i, n) in pts.iter().enumerate() {
        let line = doc.text_pos_at(n.range().start).row;
        let attr = |name: &str| -> Result<f64, String> {
            let s = n.attribute(name).ok_or_else(|| format!("line {line}: point {} has no '{name}'", i + 1))?;
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {line}: point {}: '{name}' = '{s}' is not a number", i + 1))
        };
        let (lat, lon) = (attr("lat")?, attr("lon")?);
        if lat.abs() > 90.0 || lon.abs() > 180.0 {
            return Err(format!("line {line}: point {}: lat/lon out of range", i + 1));
        }
        let ele =
            n.children().find(|c| c.has_tag_name("ele")).and_then(|c| c.text()).ok_or_else(|| {
                format!("line {line}: point {} has no elevation (<ele>); a route needs elevation", i + 1)
            })?;
        let z: f64 = ele
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("line {line}: point {}: elevation '{}' is not a number", i + 1, ele.trim()))?;
        if let Some((la, lo)) = last {
            let d = haversine_m(la, lo, lat, lon);
            if d < 0.01 {
                continue;
            }
            dist += d;
        }
        last = Some((lat, lon));
        out.push(ProfilePoint { distance_m: dist, value: z });
    }
    check_increasing(&out, "distinct points")?;
    Ok(out)
}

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
        assert!(parse_csv("a,b\n0,1\n1,2\n").unwrap_err().contains("distance"));
        assert!(parse_csv("distance_m,elevation_m\n0,100\n0,90\n").unwrap_err().contains("increase"));
        let p = parse_csv("distance_km,grade_percent\n0,-5\n1.5,-7\n3,0\n").unwrap();
        assert_eq!(
            p,
            CsvProfile::Grade(vec![
                ProfilePoint { distance_m: 0.0, value: -5.0 },
                ProfilePoint { distance_m: 1500.0, value: -7.0 },
                ProfilePoint { distance_m: 3000.0, value: 0.0 },
            ])
        );
    }

    #[test]
    fn gpx_without_elevation_is_an_error() {
        let g =
            r#"<gpx><trk><trkseg><trkpt lat="45" lon="7"></trkpt><trkpt lat="45.01" lon="7"/></trkseg></trk></gpx>"#;
        let e = parse_gpx(g).unwrap_err();
        assert!(e.contains("no elevation"), "{e}");
    }
}

//! The standard figures of a vehicle-level run: speed, filling, torque, grade and elevation
//! over time and over distance.

use crate::figure::{Figure, Panel, Series};
use retarder_core::sim::TimeSeries;

fn panels(s: &TimeSeries, x: &[f64]) -> Vec<Panel> {
    let col = |n: &str| s.column(n);
    vec![
        Panel { y_label: "speed [km/h]".into(), series: vec![Series::new("", x.to_vec(), col("speed_km_h"))] },
        Panel {
            y_label: "filling, demand [-]".into(),
            series: vec![
                Series::new("filling", x.to_vec(), col("filling")),
                Series::dashed("demand", x.to_vec(), col("brake_demand")),
            ],
        },
        Panel {
            y_label: "retarder torque [N m]".into(),
            series: vec![Series::new("", x.to_vec(), col("retarder_torque_nm"))],
        },
        Panel { y_label: "grade [%]".into(), series: vec![Series::new("", x.to_vec(), col("grade_percent"))] },
        Panel { y_label: "elevation [m]".into(), series: vec![Series::new("", x.to_vec(), col("elevation_m"))] },
    ]
}

/// Speed, filling, torque, grade and elevation over time.
pub fn time_figure(s: &TimeSeries, title: &str) -> Figure {
    Figure { title: format!("{title}: over time"), x_label: "time [s]".into(), panels: panels(s, &s.column("time_s")) }
}

/// The same over distance [km].
pub fn distance_figure(s: &TimeSeries, title: &str) -> Figure {
    let x: Vec<f64> = s.column("distance_m").iter().map(|d| d / 1000.0).collect();
    Figure { title: format!("{title}: over distance"), x_label: "distance [km]".into(), panels: panels(s, &x) }
}

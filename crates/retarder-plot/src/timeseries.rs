//! The standard figures of a vehicle-level run: speed, filling, torque, grade and elevation
//! over time and over distance.

use crate::figure::{Figure, Panel, Series};
use retarder_core::sim::TimeSeries;

fn panels(s: &TimeSeries, x: &[f64]) -> Vec<Panel> {
    let col = |n: &str| s.column(n);
    let mut speed = vec![Series::new("speed", x.to_vec(), col("speed_km_h"))];
    let set = col("set_speed_km_h");
    if set.iter().any(|v| v.is_finite()) {
        speed.push(Series::dashed("set speed", x.to_vec(), set));
    }
    let kn: Vec<f64> = col("service_brake_force_n").iter().map(|f| f * 1e-3).collect();
    let service_label = if kn.iter().any(|f| *f > 0.0) { "service brakes" } else { "service brakes (not used)" };
    vec![
        Panel { y_label: "speed [km/h]".into(), series: speed, ..Default::default() },
        Panel {
            y_label: "filling, demand [-]".into(),
            series: vec![
                Series::new("filling", x.to_vec(), col("filling")),
                Series::dashed("demand", x.to_vec(), col("brake_demand")),
            ],
            ..Default::default()
        },
        power_or_torque(s, x),
        Panel {
            y_label: "service-brake force [kN]".into(),
            series: vec![Series::new(service_label, x.to_vec(), kn)],
            ..Default::default()
        },
        Panel {
            y_label: "grade [%]".into(),
            series: vec![Series::new("", x.to_vec(), col("grade_percent"))],
            ..Default::default()
        },
        Panel {
            y_label: "elevation [m]".into(),
            series: vec![Series::new("", x.to_vec(), col("elevation_m"))],
            ..Default::default()
        },
    ]
}

/// The retarder's torque; with an engine brake fitted, both brakes' powers instead (what their
/// published figures give).
fn power_or_torque(s: &TimeSeries, x: &[f64]) -> Panel {
    if s.index("engine_brake_power_w").is_none() {
        return Panel {
            y_label: "retarder torque [N m]".into(),
            series: vec![Series::new("", x.to_vec(), s.column("retarder_torque_nm"))],
            ..Default::default()
        };
    }
    let kw = |n: &str| s.column(n).iter().map(|p| p * 1e-3).collect::<Vec<f64>>();
    Panel {
        y_label: "braking power [kW]".into(),
        series: vec![
            Series::new("retarder", x.to_vec(), kw("retarder_power_w")),
            Series::new("engine brake", x.to_vec(), kw("engine_brake_power_w")),
        ],
        ..Default::default()
    }
}

/// Speed (with the set speed), filling and demand, retarder torque (with an engine brake both
/// brakes' powers), service-brake force, grade and elevation over time.
pub fn time_figure(s: &TimeSeries, title: &str) -> Figure {
    Figure {
        title: format!("{title}: over time"),
        x_label: "time [s]".into(),
        panels: panels(s, &s.column("time_s")),
        ..Default::default()
    }
}

/// The same over distance [km].
pub fn distance_figure(s: &TimeSeries, title: &str) -> Figure {
    let x: Vec<f64> = s.column("distance_m").iter().map(|d| d / 1000.0).collect();
    Figure {
        title: format!("{title}: over distance"),
        x_label: "distance [km]".into(),
        panels: panels(s, &x),
        ..Default::default()
    }
}

/// The valve level's figure: current, spool position, port areas, air flows, chamber pressure
/// (the paper's Fig 5.x panels x_s, A_v, ṁ_v, p_y).
pub fn valve_figure(s: &TimeSeries, title: &str) -> Figure {
    let t = s.column("time_s");
    let scaled = |n: &str, k: f64| s.column(n).iter().map(|v| v * k).collect::<Vec<f64>>();
    Figure {
        title: title.into(),
        x_label: "time [s]".into(),
        panels: vec![
            Panel {
                y_label: "coil current [A]".into(),
                series: vec![Series::new("", t.clone(), s.column("coil_current_a"))],
                ..Default::default()
            },
            Panel {
                y_label: "spool x_s [mm]".into(),
                series: vec![Series::new("", t.clone(), scaled("spool_position_m", 1e3))],
                ..Default::default()
            },
            Panel {
                y_label: "port area A_v [mm²]".into(),
                series: vec![
                    Series::new("supply", t.clone(), scaled("supply_area_m2", 1e6)),
                    Series::new("exhaust", t.clone(), scaled("exhaust_area_m2", 1e6)),
                ],
                ..Default::default()
            },
            Panel {
                y_label: "air flow ṁ_v [g/s]".into(),
                series: vec![
                    Series::new("in", t.clone(), scaled("air_mass_flow_in_kg_s", 1e3)),
                    Series::new("out", t.clone(), scaled("air_mass_flow_out_kg_s", 1e3)),
                ],
                ..Default::default()
            },
            Panel {
                y_label: "p_y [bar gauge]".into(),
                series: vec![Series::new("", t.clone(), scaled("sump_pressure_gauge_pa", 1e-5))],
                ..Default::default()
            },
        ]
        .into_iter()
        .chain(brake_panels(s, &t))
        .collect(),
        ..Default::default()
    }
}

/// The brake level's extra panels (oil level, filling, torque); none at the valve level.
fn brake_panels(s: &TimeSeries, t: &[f64]) -> Vec<Panel> {
    if s.index("oil_level_m").is_none() {
        return vec![];
    }
    let mm: Vec<f64> = s.column("oil_level_m").iter().map(|h| h * 1e3).collect();
    vec![
        Panel {
            y_label: "oil level h [mm]".into(),
            series: vec![Series::new("", t.to_vec(), mm)],
            ..Default::default()
        },
        Panel {
            y_label: "filling p [-]".into(),
            series: vec![Series::new("", t.to_vec(), s.column("filling"))],
            ..Default::default()
        },
        Panel {
            y_label: "torque [N m]".into(),
            series: vec![Series::new("", t.to_vec(), s.column("retarder_torque_nm"))],
            ..Default::default()
        },
    ]
}

/// The brakes' torques at the propeller shaft (the retarder's, an engine brake's where one is
/// fitted) and the service brakes' force.
fn brake_series(s: &TimeSeries, x: &[f64]) -> Vec<Series> {
    let scaled = |n: &str| s.column(n).iter().map(|v| v * 1e-3).collect::<Vec<f64>>();
    let mut v = vec![Series::new("retarder torque", x.to_vec(), scaled("retarder_torque_nm"))];
    if s.index("engine_brake_torque_nm").is_some() {
        v.push(Series::new("engine brake torque", x.to_vec(), scaled("engine_brake_torque_nm")));
    }
    v.push(Series::dashed("service brakes", x.to_vec(), scaled("service_brake_force_n")));
    v
}

/// The coolant's and the service brakes' temperatures, and the retarder oil's with a lump.
fn temperature_series(s: &TimeSeries, x: &[f64]) -> Vec<Series> {
    let mut v = vec![Series::new("coolant", x.to_vec(), s.column("coolant_temperature_c"))];
    if s.index("retarder_oil_temperature_c").is_some() {
        v.push(Series::new("retarder oil", x.to_vec(), s.column("retarder_oil_temperature_c")));
    }
    v.push(Series::dashed("service brakes", x.to_vec(), s.column("service_brake_temperature_c")));
    v
}

/// The whole chain over distance: speed with the set speed, coil current with its ceiling,
/// sump pressure and filling, retarder torque and service-brake force, coolant and brake
/// temperatures with the derate factor.
pub fn chain_figure(s: &TimeSeries, title: &str) -> Figure {
    let x: Vec<f64> = s.column("distance_m").iter().map(|d| d / 1000.0).collect();
    let col = |n: &str| s.column(n);
    let scaled = |n: &str, k: f64| s.column(n).iter().map(|v| v * k).collect::<Vec<f64>>();
    // The ceiling: the torque limit's current times the smaller of the coolant's and the
    // oil's derate factors (the oil's only with an oil lump).
    let oil = s.index("oil_derate_factor").map(|_| col("oil_derate_factor"));
    let ceiling: Vec<f64> = col("full_current_a")
        .iter()
        .zip(col("derate_factor"))
        .enumerate()
        .map(|(k, (i, f))| i * oil.as_ref().map_or(f, |o| f.min(o[k])))
        .collect();
    Figure {
        title: format!("{title}: the chain over distance"),
        x_label: "distance [km]".into(),
        panels: vec![
            Panel {
                y_label: "speed [km/h]".into(),
                series: vec![
                    Series::new("speed", x.clone(), col("speed_km_h")),
                    Series::dashed("set speed", x.clone(), col("set_speed_km_h")),
                ],
                ..Default::default()
            },
            Panel {
                y_label: "coil current [A]".into(),
                series: vec![
                    Series::new("current", x.clone(), col("current_command_a")),
                    Series::dashed("ceiling (limit × derating)", x.clone(), ceiling),
                ],
                ..Default::default()
            },
            Panel {
                y_label: "sump pressure [bar], filling [-]".into(),
                series: vec![
                    Series::new("sump pressure", x.clone(), scaled("sump_pressure_gauge_pa", 1e-5)),
                    Series::dashed("filling", x.clone(), col("filling")),
                ],
                ..Default::default()
            },
            Panel { y_label: "torque [kN m], force [kN]".into(), series: brake_series(s, &x), ..Default::default() },
            Panel { y_label: "temperature [°C]".into(), series: temperature_series(s, &x), ..Default::default() },
        ],
        ..Default::default()
    }
}

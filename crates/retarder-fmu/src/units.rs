//! Units of variables, read from the unit suffix every scenario key and output column carries
//! (`mass_kg`, `speed_m_s`, `sump_pressure_gauge_pa`), as FMI unit definitions.

/// An FMI unit: its name and SI base-unit exponents (kg, m, s, A, K, rad), factor and offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// The name, e.g. `m/s`.
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, rad.
    pub base: [i8; 6],
    /// value in base units = factor · value + offset.
    pub factor: f64,
    /// See `factor`.
    pub offset: f64,
}

const fn u(name: &'static str, base: [i8; 6]) -> Unit {
    Unit { name, base, factor: 1.0, offset: 0.0 }
}

/// Suffixes, longest first where one ends another.
const SUFFIXES: &[(&str, Unit)] = &[
    ("_m_s2", u("m/s2", [0, 1, -2, 0, 0, 0])),
    ("_kg_m3", u("kg/m3", [1, -3, 0, 0, 0, 0])),
    ("_kg_m2", u("kg.m2", [1, 2, 0, 0, 0, 0])),
    ("_m3_s", u("m3/s", [0, 3, -1, 0, 0, 0])),
    ("_kg_s", u("kg/s", [1, 0, -1, 0, 0, 0])),
    ("_j_kg_k", u("J/(kg.K)", [0, 2, -2, 0, -1, 0])),
    ("_j_k", u("J/K", [1, 2, -2, 0, -1, 0])),
    ("_w_k", u("W/K", [1, 2, -3, 0, -1, 0])),
    ("_n_a", u("N/A", [1, 1, -2, -1, 0, 0])),
    ("_n_m_s", u("N.s/m", [1, 0, -1, 0, 0, 0])),
    ("_n_m", u("N/m", [1, 0, -2, 0, 0, 0])),
    ("_rad_s", u("rad/s", [0, 0, -1, 0, 0, 1])),
    ("_km_h", Unit { name: "km/h", base: [0, 1, -1, 0, 0, 0], factor: 1.0 / 3.6, offset: 0.0 }),
    ("_rpm", Unit { name: "rpm", base: [0, 0, -1, 0, 0, 1], factor: std::f64::consts::PI / 30.0, offset: 0.0 }),
    ("_m_s", u("m/s", [0, 1, -1, 0, 0, 0])),
    ("_nm", u("N.m", [1, 2, -2, 0, 0, 0])),
    ("_pa", u("Pa", [1, -1, -2, 0, 0, 0])),
    ("_m2", u("m2", [0, 2, 0, 0, 0, 0])),
    ("_m3", u("m3", [0, 3, 0, 0, 0, 0])),
    ("_kg", u("kg", [1, 0, 0, 0, 0, 0])),
    ("_kw", Unit { name: "kW", base: [1, 2, -3, 0, 0, 0], factor: 1e3, offset: 0.0 }),
    ("_w", u("W", [1, 2, -3, 0, 0, 0])),
    ("_j", u("J", [1, 2, -2, 0, 0, 0])),
    ("_n", u("N", [1, 1, -2, 0, 0, 0])),
    ("_a", u("A", [0, 0, 0, 1, 0, 0])),
    ("_k", u("K", [0, 0, 0, 0, 1, 0])),
    ("_c", Unit { name: "degC", base: [0, 0, 0, 0, 1, 0], factor: 1.0, offset: 273.15 }),
    ("_percent", Unit { name: "%", base: [0, 0, 0, 0, 0, 0], factor: 0.01, offset: 0.0 }),
    ("_rad", u("rad", [0, 0, 0, 0, 0, 1])),
    ("_s", u("s", [0, 0, 1, 0, 0, 0])),
    ("_m", u("m", [0, 1, 0, 0, 0, 0])),
];

/// The unit a name's suffix states, if it states one.
pub fn of_name(name: &str) -> Option<Unit> {
    let leaf = name.rsplit('.').next().unwrap_or(name);
    SUFFIXES.iter().find(|(s, _)| leaf.ends_with(s)).map(|(_, u)| *u)
}

/// `<UnitDefinitions>` for the units used, each once, in first-use order.
pub fn definitions(units: &[Unit]) -> String {
    const BASE: [&str; 6] = ["kg", "m", "s", "A", "K", "rad"];
    let mut seen: Vec<&str> = vec![];
    let mut xml = String::from("  <UnitDefinitions>\n");
    for un in units {
        if seen.contains(&un.name) {
            continue;
        }
        seen.push(un.name);
        let mut attrs = String::new();
        for (b, e) in BASE.iter().zip(un.base) {
            if e != 0 {
                attrs.push_str(&format!(" {b}=\"{e}\""));
            }
        }
        if un.factor != 1.0 {
            attrs.push_str(&format!(" factor=\"{:?}\"", un.factor));
        }
        if un.offset != 0.0 {
            attrs.push_str(&format!(" offset=\"{:?}\"", un.offset));
        }
        xml.push_str(&format!(
            "    <Unit name=\"{}\"><BaseUnit{attrs}/></Unit>\n",
            crate::description::escape(un.name)
        ));
    }
    xml.push_str("  </UnitDefinitions>\n");
    xml
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_give_si_units() {
        assert_eq!(of_name("speed_m_s").unwrap().name, "m/s");
        assert_eq!(of_name("speed_km_h").unwrap().factor, 1.0 / 3.6);
        assert_eq!(of_name("sump_pressure_gauge_pa").unwrap().name, "Pa");
        assert_eq!(of_name("retarder_torque_nm").unwrap().base, [1, 2, -2, 0, 0, 0]);
        assert_eq!(of_name("coolant_temperature_c").unwrap().offset, 273.15);
        assert_eq!(of_name("vehicle.mass_kg").unwrap().name, "kg");
        assert_eq!(of_name("filling"), None);
        // kg/s is not kg, s is not m/s.
        assert_eq!(of_name("air_mass_flow_in_kg_s").unwrap().name, "kg/s");
        assert_eq!(of_name("time_s").unwrap().name, "s");
    }
}

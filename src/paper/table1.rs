//! Table 1 of Yu, Wang & Ren as a fact to test, not only a default: the
//! printed values in one table ([`TABLE1`]), the configuration values that
//! leave it ([`departures`], labelled "contradicts Table 1" in a run's
//! provenance and in the configuration files `calibrate` writes), and a
//! solid-disc consistency check of each gear's mass, inertia and size
//! ([`solid_disc`]), which Table 1 itself fails.

use crate::model::Config;

/// One printed value of Table 1 and the configuration value it sets.
pub struct Table1Value {
    /// The configuration key (`gearsweep config`).
    pub key: &'static str,
    /// The value as printed, in the key's unit.
    pub printed: f64,
    pub unit: &'static str,
    /// The value the configuration holds.
    pub value: fn(&Config) -> f64,
}

/// Table 1 ("Main parameters of the gear pair"), gear 1 and gear 2. The
/// paper labels the mass "Moment of inertia (kg)" and the inertia "Rotation
/// inertia (kg m²)" (docs/MODEL.md).
pub const TABLE1: &[Table1Value] = &[
    Table1Value {
        key: "gear.teeth_1",
        printed: 40.0,
        unit: "",
        value: |c| c.gear.teeth_1 as f64,
    },
    Table1Value {
        key: "gear.teeth_2",
        printed: 40.0,
        unit: "",
        value: |c| c.gear.teeth_2 as f64,
    },
    Table1Value {
        key: "gear.module_mm",
        printed: 3.0,
        unit: "mm",
        value: |c| c.gear.module_mm,
    },
    Table1Value {
        key: "gear.pressure_angle_deg",
        printed: 20.0,
        unit: "°",
        value: |c| c.gear.pressure_angle_deg,
    },
    Table1Value {
        key: "mesh.stiffness_mean_n_per_m",
        printed: 3.0e8,
        unit: "N/m",
        value: |c| c.mesh.stiffness_mean_n_per_m,
    },
    Table1Value {
        key: "gear.mass_1_kg",
        printed: 1.0,
        unit: "kg",
        value: |c| c.gear.mass_1_kg,
    },
    Table1Value {
        key: "gear.mass_2_kg",
        printed: 1.0,
        unit: "kg",
        value: |c| c.gear.mass_2_kg,
    },
    Table1Value {
        key: "gear.inertia_1_kg_m2",
        printed: 0.1,
        unit: "kg m²",
        value: |c| c.gear.inertia_1_kg_m2,
    },
    Table1Value {
        key: "gear.inertia_2_kg_m2",
        printed: 0.1,
        unit: "kg m²",
        value: |c| c.gear.inertia_2_kg_m2,
    },
    Table1Value {
        key: "bearing.stiffness_n_per_m",
        printed: 1.0e8,
        unit: "N/m",
        value: |c| c.bearing.stiffness_n_per_m,
    },
    Table1Value {
        key: "bearing.damping_n_s_per_m",
        printed: 512.64,
        unit: "N s/m",
        value: |c| c.bearing.damping_n_s_per_m,
    },
];

/// A configuration value that is not Table 1's.
#[derive(Clone, Debug, PartialEq)]
pub struct Departure {
    pub key: &'static str,
    pub printed: f64,
    pub value: f64,
    pub unit: &'static str,
}

/// The values of `config` that leave the printed Table 1 (relative
/// difference above 1e-12), in table order.
pub fn departures(config: &Config) -> Vec<Departure> {
    TABLE1
        .iter()
        .filter_map(|row| {
            let value = (row.value)(config);
            let differs = (value - row.printed).abs() > 1e-12 * row.printed.abs();
            differs.then_some(Departure {
                key: row.key,
                printed: row.printed,
                value,
                unit: row.unit,
            })
        })
        .collect()
}

/// The provenance label: "as printed", or "contradicts Table 1: KEY = V
/// (printed P UNIT), …".
pub fn provenance_label(config: &Config) -> String {
    let found = departures(config);
    if found.is_empty() {
        return "as printed".to_string();
    }
    let items: Vec<String> = found
        .iter()
        .map(|d| {
            let unit = if d.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", d.unit)
            };
            format!("{} = {} (printed {}{unit})", d.key, d.value, d.printed)
        })
        .collect();
    format!("contradicts Table 1: {}", items.join(", "))
}

/// [`provenance_label`] of a sweep's base `config` whose axes are
/// `swept` (keys): a swept Table 1 value leaves the table too.
pub fn sweep_label(config: &Config, swept: &[&str]) -> String {
    let base = provenance_label(config);
    let off: Vec<&str> = swept
        .iter()
        .copied()
        .filter(|key| TABLE1.iter().any(|row| row.key == *key))
        .collect();
    match (off.is_empty(), base.as_str()) {
        (true, _) => base,
        (false, "as printed") => format!("contradicts Table 1: swept {}", off.join(", ")),
        (false, _) => format!("{base}; swept {}", off.join(", ")),
    }
}

/// The solid-disc consistency of each gear: its inertia J against ½ m r²
/// of a solid disc of its mass m and pitch radius r = m_n z / 2, and against
/// m r_a², the most a body of mass m inside the addendum circle r_a = r +
/// h_a m_n can have (all of it on the rim). One warning per gear whose J is
/// more than twice or less than half the disc's; Table 1 (1 kg, 0.1 kg m²,
/// r = 60 mm: ½ m r² = 0.0018 kg m²) gives two.
pub fn solid_disc(config: &Config) -> Vec<String> {
    let g = &config.gear;
    let gears = [
        (1, g.teeth_1, g.mass_1_kg, g.inertia_1_kg_m2),
        (2, g.teeth_2, g.mass_2_kg, g.inertia_2_kg_m2),
    ];
    let mut warnings = Vec::new();
    for (n, teeth, mass, inertia) in gears {
        let r = g.module_mm * 1e-3 * teeth as f64 / 2.0;
        let r_a = r + g.addendum_coefficient * g.module_mm * 1e-3;
        let disc = 0.5 * mass * r * r;
        let rim = mass * r_a * r_a;
        let ratio = inertia / disc;
        if (0.5..=2.0).contains(&ratio) {
            continue;
        }
        let bound = if inertia > rim {
            format!(
                "; no body of {mass} kg within the addendum circle ({:.1} mm) has more than m r_a² = {rim:.3e} kg m²",
                r_a * 1e3
            )
        } else {
            String::new()
        };
        warnings.push(format!(
            "gear {n}: J = {inertia} kg m² is {ratio:.1} × ½ m r² = {disc:.3e} kg m² of a solid disc of m = {mass} kg and pitch radius {:.1} mm (the disc's J would need m = {:.1} kg, or r = {:.0} mm){bound}",
            r * 1e3,
            2.0 * inertia / (r * r),
            (2.0 * inertia / mass).sqrt() * 1e3,
        ));
    }
    warnings
}

/// Every notice about Table 1 a run of `config` prints: the solid-disc
/// warnings and, when values leave Table 1, the provenance label.
pub fn notices(config: &Config) -> Vec<String> {
    let mut all: Vec<String> = solid_disc(config)
        .into_iter()
        .map(|w| format!("not a solid disc: {w}"))
        .collect();
    if !departures(config).is_empty() {
        all.push(provenance_label(config));
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_table_1_and_fail_the_solid_disc_check() {
        let config = Config::default();
        assert!(departures(&config).is_empty());
        assert_eq!(provenance_label(&config), "as printed");
        let warnings = solid_disc(&config);
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        // ½ · 1 kg · (0.06 m)² = 0.0018 kg m²; 0.1 / 0.0018 = 55.6.
        assert!(warnings[0].contains("55.6 ×"), "{}", warnings[0]);
        assert!(warnings[0].contains("1.800e-3"), "{}", warnings[0]);
        assert!(warnings[0].contains("no body of 1 kg"), "{}", warnings[0]);
    }

    #[test]
    fn a_value_off_table_1_is_labelled_and_a_disc_passes() {
        let mut config = Config::default();
        config.gear.mass_1_kg = 1.75;
        config.gear.mass_2_kg = 1.75;
        let label = provenance_label(&config);
        assert_eq!(
            label,
            "contradicts Table 1: gear.mass_1_kg = 1.75 (printed 1 kg), gear.mass_2_kg = 1.75 (printed 1 kg)"
        );
        // A disc: J = ½ m r² = 0.5 · 1.75 · 0.06² = 0.00315 kg m².
        config.gear.inertia_1_kg_m2 = 0.00315;
        config.gear.inertia_2_kg_m2 = 0.00315;
        assert!(solid_disc(&config).is_empty());
        assert_eq!(departures(&config).len(), 4);
        assert!(notices(&config)
            .last()
            .is_some_and(|n| n.starts_with("contradicts Table 1")));
        assert_eq!(
            notices(&config).len(),
            1,
            "the label alone: the disc check passes"
        );
        let swept = sweep_label(&Config::default(), &["gear.mass_1_kg", "run.speed_rpm"]);
        assert_eq!(swept, "contradicts Table 1: swept gear.mass_1_kg");
        assert_eq!(
            sweep_label(&Config::default(), &["run.speed_rpm"]),
            "as printed"
        );
    }
}

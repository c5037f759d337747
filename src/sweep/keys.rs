//! The configuration values a sweep can vary: each `section.key` as
//! `gearsweep config` prints it, with its unit and how a member's
//! configuration takes a value. Numbers (f64 and whole counts) are swept as
//! ranges or lists, enumerated words and switches as lists.
//!
//! Not sweepable: `run.model` (`--model` makes the model an axis of its own),
//! the cycle and step counts of `[run]` (every member of a sweep is integrated
//! by one plan), `run.poincare_tolerance` and `[analysis]` (the host analyses
//! read them once per sweep).

use serde::de::IntoDeserializer;
use serde::Deserialize;

use crate::model::Config;

/// How a member's configuration takes a value of a key.
#[derive(Clone, Copy)]
pub enum Setter {
    /// A real number in the key's unit.
    Real(fn(&mut Config, f64)),
    /// A whole number (teeth, terms, samples).
    Count(fn(&mut Config, u32)),
    /// One of the words the key accepts (an enumeration or `true`/`false`).
    Word(fn(&mut Config, &str) -> Result<(), String>),
}

/// A sweepable configuration value.
#[derive(Clone, Copy)]
pub struct Key {
    /// `section.key`, as in the TOML file.
    pub name: &'static str,
    /// Axis label with the unit, for plots and tables.
    pub label: &'static str,
    /// The unit alone ("" when dimensionless), for summary lines.
    pub unit: &'static str,
    pub setter: Setter,
}

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl PartialEq for Key {
    fn eq(&self, other: &Key) -> bool {
        self.name == other.name
    }
}

impl Key {
    /// Whether the key takes words (an enumeration or a switch), not numbers.
    pub fn is_word(&self) -> bool {
        matches!(self.setter, Setter::Word(_))
    }
}

/// `text` as the enumeration `T` the way the TOML file spells it.
fn word<'de, T: Deserialize<'de>>(text: &'de str) -> Result<T, String> {
    T::deserialize(text.into_deserializer()).map_err(|e: serde::de::value::Error| e.to_string())
}

/// `true` or `false`.
fn switch(text: &str) -> Result<bool, String> {
    match text {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(format!("expected `true` or `false`, got `{text}`")),
    }
}

macro_rules! keys {
    ($( $kind:ident $section:ident . $field:ident, $unit:literal, $label:literal; )*) => {
        /// Every key a sweep can vary, in the order `gearsweep config` prints them.
        pub const KEYS: &[Key] = &[
            $( Key {
                name: concat!(stringify!($section), ".", stringify!($field)),
                label: $label,
                unit: $unit,
                setter: keys!(@setter $kind $section $field),
            }, )*
        ];
    };
    (@setter real $s:ident $f:ident) => { Setter::Real(|c, v| c.$s.$f = v) };
    (@setter count $s:ident $f:ident) => { Setter::Count(|c, v| c.$s.$f = v) };
    (@setter word $s:ident $f:ident) => {
        Setter::Word(|c, w| { c.$s.$f = word(w)?; Ok(()) })
    };
    (@setter switch $s:ident $f:ident) => {
        Setter::Word(|c, w| { c.$s.$f = switch(w)?; Ok(()) })
    };
}

keys! {
    count gear.teeth_1, "", "teeth of gear 1";
    count gear.teeth_2, "", "teeth of gear 2";
    real gear.module_mm, "mm", "module (mm)";
    real gear.pressure_angle_deg, "°", "nominal pressure angle (°)";
    real gear.addendum_coefficient, "", "addendum coefficient";
    real gear.mass_1_kg, "kg", "mass of gear 1 (kg)";
    real gear.mass_2_kg, "kg", "mass of gear 2 (kg)";
    real gear.inertia_1_kg_m2, "kg m²", "inertia of gear 1 (kg m²)";
    real gear.inertia_2_kg_m2, "kg m²", "inertia of gear 2 (kg m²)";
    real gear.face_width_mm, "mm", "face width (mm)";
    word gear.centre_distance_frame, "", "Eq. 7 frame";
    real mesh.stiffness_mean_n_per_m, "N/m", "mean mesh stiffness (N/m)";
    word mesh.stiffness_wave, "", "mesh stiffness wave";
    real mesh.stiffness_amplitude, "", "mesh stiffness amplitude (of the mean)";
    real mesh.damping_ratio, "", "mesh damping ratio";
    switch mesh.damping_in_contact_only, "", "mesh damping only in contact";
    real mesh.ste_amplitude_um, "µm", "STE amplitude A_e (µm)";
    real mesh.backlash_half_um, "µm", "half backlash b0 (µm)";
    word mesh.dte_rate, "", "Eq. 23 DTE rate";
    real bearing.stiffness_n_per_m, "N/m", "bearing stiffness (N/m)";
    real bearing.damping_n_s_per_m, "N s/m", "bearing damping (N s/m)";
    real bearing.clearance_half_um, "µm", "bearing half clearance b (µm)";
    word bearing.damping_gate, "", "Eq. 22 bearing damping gate";
    real load.input_torque_n_m, "N m", "input torque (N m)";
    real surface.ra_1_um, "µm", "roughness Ra of gear 1 (µm)";
    real surface.ra_2_um, "µm", "roughness Ra of gear 2 (µm)";
    real surface.dim_1, "", "fractal dimension D of gear 1";
    real surface.dim_2, "", "fractal dimension D of gear 2";
    real surface.wm_lambda, "", "WM frequency density λ";
    word surface.wm_argument, "", "WM argument";
    word surface.wm_scaling, "", "Eqs. 3–4 WM height scaling";
    count surface.wm_terms, "", "WM terms (0: auto)";
    count surface.wm_ra_samples, "", "WM Ra samples";
    word friction.law, "", "friction law";
    real friction.coefficient, "", "constant friction coefficient";
    real friction.viscosity_mpa_s, "mPa s", "lubricant viscosity (mPa s)";
    real friction.youngs_modulus_gpa, "GPa", "Young's modulus (GPa)";
    real friction.poisson_ratio, "", "Poisson ratio";
    word friction.load_sharing, "", "load sharing";
    real friction.sign_smoothing, "", "friction sign smoothing";
    real friction.max_coefficient, "", "largest friction coefficient";
    word friction.gate, "", "Eq. 24 friction gate";
    real start.x1_um, "µm", "start offset of x1 (µm)";
    real start.y1_um, "µm", "start offset of y1 (µm)";
    real start.x2_um, "µm", "start offset of x2 (µm)";
    real start.y2_um, "µm", "start offset of y2 (µm)";
    real start.x1_rate, "µm/T", "start offset of x1' (µm per mesh period)";
    real start.y1_rate, "µm/T", "start offset of y1' (µm per mesh period)";
    real start.x2_rate, "µm/T", "start offset of x2' (µm per mesh period)";
    real start.y2_rate, "µm/T", "start offset of y2' (µm per mesh period)";
    real run.speed_rpm, "rpm", "gear 1 speed (rpm)";
}

/// Roughness Ra of both gears (`--ra`).
pub const RA: Key = Key {
    name: "surface.ra_um",
    label: "roughness Ra (µm)",
    unit: "µm Ra",
    setter: Setter::Real(|c, v| {
        c.surface.ra_1_um = v;
        c.surface.ra_2_um = v;
    }),
};

/// Fractal dimension D of both gears (`--dim`).
pub const DIM: Key = Key {
    name: "surface.dim",
    label: "fractal dimension D",
    unit: "(D)",
    setter: Setter::Real(|c, v| {
        c.surface.dim_1 = v;
        c.surface.dim_2 = v;
    }),
};

/// The keys that set both gears, and the per-gear keys each of them sets.
const BOTH_GEARS: &[(&str, [&str; 2])] = &[
    ("surface.ra_um", ["surface.ra_1_um", "surface.ra_2_um"]),
    ("surface.dim", ["surface.dim_1", "surface.dim_2"]),
];

/// Whether `a` and `b` set a configuration value in common (a both-gears
/// key and one of its per-gear keys): two axes of them would leave the
/// record naming one value while the member runs another.
pub fn overlaps(a: &Key, b: &Key) -> bool {
    BOTH_GEARS.iter().any(|(both, each)| {
        (a.name == *both && each.contains(&b.name)) || (b.name == *both && each.contains(&a.name))
    })
}

/// Gear 1 speed (`--speed`).
pub const SPEED: &Key = &KEYS[KEYS.len() - 1];

/// Keys of the configuration that are not sweepable, and why.
pub const FIXED: &[(&str, &str)] = &[
    ("run.model", "the model is an axis of its own: use --model"),
    (
        "run.steps_per_cycle",
        "every member of a sweep is integrated by one plan: set it in [run] or with --steps",
    ),
    (
        "run.transient_cycles",
        "every member of a sweep is integrated by one plan: set it in [run] or with --cycles",
    ),
    (
        "run.recorded_cycles",
        "every member of a sweep is integrated by one plan: set it in [run] or with --cycles",
    ),
    (
        "run.poincare_tolerance",
        "the host analyses read it once per sweep: set it in [run]",
    ),
];

/// The key called `name`: a sweepable key, or a clear reason why not.
pub fn key(name: &str) -> Result<&'static Key, String> {
    if let Some(key) = KEYS.iter().chain([&RA, &DIM]).find(|k| k.name == name) {
        return Ok(key);
    }
    if let Some((_, why)) = FIXED.iter().find(|(k, _)| *k == name) {
        return Err(format!("{name} cannot be swept: {why}"));
    }
    if name.starts_with("analysis.") {
        return Err(format!(
            "{name} cannot be swept: the host analyses read [analysis] once per sweep"
        ));
    }
    Err(format!(
        "unknown key {name}: a sweepable key is section.key as `gearsweep config` prints it (e.g. mesh.ste_amplitude_um), or surface.ra_um / surface.dim for both gears"
    ))
}

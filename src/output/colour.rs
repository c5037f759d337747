//! Colour maps of the figures and the foxglove.RawImage maps: viridis
//! (colorous) for magnitudes, red–blue (colorous, ColorBrewer's RdBu)
//! centred on zero for an LLE that takes both signs, and one fixed colour
//! per class: period-n in viridis by octave of n (1, 2, 3–4, 5–8, 9–16,
//! 17–32, …), the other classes in colours chosen so that any two legend
//! colours differ by ΔE2000 ≥ 10 in normal vision and under simulated
//! protanopia and deuteranopia (tests/colour_vision.rs). The records'
//! class images take the same colours (one palette everywhere); records
//! written before issue 26 hold [`recorded_class_colour`]'s.

use crate::sweep::maps::{MapMetric, MetricMap};

pub type Rgb = [u8; 3];

/// Where no member has a value (NaN), and the class "unknown".
pub const MISSING: Rgb = [200, 200, 200];

fn rgb(colour: colorous::Color) -> Rgb {
    [colour.r, colour.g, colour.b]
}

/// Viridis at t in [0, 1].
pub fn viridis(t: f64) -> Rgb {
    rgb(colorous::VIRIDIS.eval_continuous(t.clamp(0.0, 1.0)))
}

/// Blue (t = 0) – white (½) – red (1).
pub fn diverging(t: f64) -> Rgb {
    rgb(colorous::RED_BLUE.eval_continuous(1.0 - t.clamp(0.0, 1.0)))
}

/// The classes that are not period-n: quasi-periodic in Okabe–Ito's sky
/// blue, chaotic in its vermilion; aperiodic and unresolved in a blue and
/// a dark green searched for the largest least ΔE2000 of the whole class
/// legend in normal, protan and deutan vision (10.4; Okabe–Ito's own
/// colours reach 9.2 at best). Before: quasi-periodic in Okabe–Ito orange,
/// ΔE 5.2 from period-17…32 under deuteranopia.
const QUASI_PERIODIC: Rgb = [86, 180, 233];
const CHAOTIC: Rgb = [213, 94, 0];
const APERIODIC: Rgb = [0, 51, 238];
const DIVERGED: Rgb = [0, 0, 0];
const UNRESOLVED: Rgb = [0, 102, 51];
/// Viridis is used up to here for the periods (its last yellows sit too
/// close to the vermilion).
const PERIOD_T_MAX: f64 = 0.92;

/// The colours the records' class images were written with before issue
/// 26, kept to name the colours of those records (and for the test that
/// shows why they were replaced).
mod recorded {
    use super::Rgb;
    pub const QUASI_PERIODIC: Rgb = [230, 159, 0];
    pub const APERIODIC: Rgb = [204, 121, 167];
    pub const UNRESOLVED: Rgb = [86, 180, 233];
    pub const PERIOD_T_MAX: f64 = 0.85;
}

/// The octave of period n: 0 for 1, 1 for 2, 2 for 3–4, 3 for 5–8, …
fn octave(n: u32) -> u32 {
    n.max(1).next_power_of_two().trailing_zeros()
}

/// The periods of `octave` up to `period_limit`: (first, last).
fn octave_periods(octave: u32, period_limit: u32) -> (u32, u32) {
    match octave {
        0 => (1, 1),
        k => ((1 << (k - 1)) + 1, (1u32 << k).min(period_limit)),
    }
}

fn period_colour(n: u32, period_limit: u32, t_max: f64) -> Rgb {
    let last = octave(period_limit).max(1);
    viridis(t_max * octave(n) as f64 / last as f64)
}

/// The colour of class `code` (ResponseClass::code): period-1 … period-limit,
/// then quasi-periodic, chaotic, aperiodic, diverged, unresolved; 0
/// (unknown) grey.
pub fn class_colour(code: u32, period_limit: u32) -> Rgb {
    match code {
        0 => MISSING,
        n if n <= period_limit => period_colour(n, period_limit, PERIOD_T_MAX),
        n if n == period_limit + 1 => QUASI_PERIODIC,
        n if n == period_limit + 2 => CHAOTIC,
        n if n == period_limit + 3 => APERIODIC,
        n if n == period_limit + 5 => UNRESOLVED,
        _ => DIVERGED,
    }
}

/// The colour a record written before issue 26 gives class `code` in its
/// class image (the figures and new records use [`class_colour`]).
pub fn recorded_class_colour(code: u32, period_limit: u32) -> Rgb {
    match code {
        n if n >= 1 && n <= period_limit => period_colour(n, period_limit, recorded::PERIOD_T_MAX),
        n if n == period_limit + 1 => recorded::QUASI_PERIODIC,
        n if n == period_limit + 3 => recorded::APERIODIC,
        n if n == period_limit + 5 => recorded::UNRESOLVED,
        n => class_colour(n, period_limit),
    }
}

/// The `k`-th attractor of one class at a point (k from 0): the class
/// colour, then lighter, then darker (mixed 45 % with white or black), so
/// two attractors of a class are told apart and each keeps its class's hue.
pub fn attractor_shade(class_rgb: Rgb, k: usize) -> Rgb {
    let mix =
        |target: u8| class_rgb.map(|c| (0.55 * c as f64 + 0.45 * target as f64).round() as u8);
    match k % 3 {
        0 => class_rgb,
        1 => mix(255),
        _ => mix(0),
    }
}

/// The legend of the classes among `codes` (NaN ignored), in code order:
/// one entry per octave of periods present ("period-5…8"), one per other
/// class present.
pub fn class_legend(codes: &[f64], period_limit: u32) -> Vec<(String, Rgb)> {
    let mut present: Vec<u32> = codes
        .iter()
        .filter(|c| c.is_finite())
        .map(|&c| c as u32)
        .collect();
    present.sort_unstable();
    present.dedup();
    let mut legend: Vec<(String, Rgb)> = Vec::new();
    let mut octaves_shown = Vec::new();
    for code in present {
        let label = match code {
            0 => "unknown".to_string(),
            n if n <= period_limit => {
                let k = octave(n);
                if octaves_shown.contains(&k) {
                    continue;
                }
                octaves_shown.push(k);
                match octave_periods(k, period_limit) {
                    (a, b) if a == b => format!("period-{a}"),
                    (a, b) => format!("period-{a}…{b}"),
                }
            }
            n if n == period_limit + 1 => "quasi-periodic".to_string(),
            n if n == period_limit + 2 => "chaotic".to_string(),
            n if n == period_limit + 3 => "aperiodic (no LLE)".to_string(),
            n if n == period_limit + 5 => "unresolved (too few cycles or LLE > 0)".to_string(),
            _ => "diverged".to_string(),
        };
        legend.push((label, class_colour(code, period_limit)));
    }
    legend
}

/// How a map's values become colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Class codes, fixed colours.
    Classes { period_limit: u32 },
    /// Viridis over [lo, hi].
    Linear { lo: f64, hi: f64 },
    /// Diverging over [−m, m].
    Symmetric { max: f64 },
    /// Viridis over log₁₀ of [lo, hi] (lo > 0); values at or below 0 in
    /// [`ZERO`], below `lo` in its lowest colour.
    Log { lo: f64, hi: f64 },
}

/// A value of 0 on a log scale (no back contact at all): white.
pub const ZERO: Rgb = [255, 255, 255];

/// A range whose ends differ by less than this factor in magnitude, across
/// zero, is shown on the symmetric diverging scale; any other on viridis.
const SYMMETRIC_WITHIN: f64 = 3.0;

impl Scale {
    /// The scale of `map`: from its finite values.
    pub fn of(map: &MetricMap, period_limit: u32) -> Scale {
        let finite = map.values.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let both_signs_alike =
            lo < 0.0 && hi > 0.0 && lo.abs().max(hi) <= SYMMETRIC_WITHIN * lo.abs().min(hi);
        match map.metric {
            MapMetric::Class => Scale::Classes { period_limit },
            MapMetric::Lle if both_signs_alike => Scale::Symmetric {
                max: lo.abs().max(hi),
            },
            _ if lo <= hi => Scale::Linear {
                lo,
                hi: if hi > lo { hi } else { lo + 1.0 },
            },
            _ => Scale::Linear { lo: 0.0, hi: 1.0 },
        }
    }

    pub fn colour(&self, value: f64) -> Rgb {
        if !value.is_finite() {
            return MISSING;
        }
        match *self {
            Scale::Classes { period_limit } => class_colour(value as u32, period_limit),
            Scale::Linear { lo, hi } => viridis((value - lo) / (hi - lo)),
            Scale::Symmetric { max } => diverging(0.5 + 0.5 * value / max),
            Scale::Log { .. } if value <= 0.0 => ZERO,
            Scale::Log { lo, hi } => viridis((value.log10() - lo.log10()) / (hi / lo).log10()),
        }
    }

    /// The value range of a colour bar (None for classes).
    pub fn range(&self) -> Option<(f64, f64)> {
        match *self {
            Scale::Classes { .. } => None,
            Scale::Linear { lo, hi } => Some((lo, hi)),
            Scale::Symmetric { max } => Some((-max, max)),
            Scale::Log { lo, hi } => Some((lo, hi)),
        }
    }
}

/// `map` as rgb8 pixels, one per member, row 0 at the top (the largest y):
/// the record's image, in the figures' colours (classes in
/// [`class_colour`]; records written before issue 26 hold
/// [`recorded_class_colour`]'s).
pub fn map_pixels(map: &MetricMap, scale: &Scale) -> Vec<u8> {
    let (nx, ny) = (map.xs.len(), map.ys.len());
    let mut data = Vec::with_capacity(nx * ny * 3);
    for row in 0..ny {
        let iy = ny - 1 - row;
        for ix in 0..nx {
            data.extend_from_slice(&scale.colour(map.at(ix, iy)));
        }
    }
    data
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_octaves_3_to_32_take_distinct_colours_apart_from_the_other_classes() {
        let limit = 32;
        let octaves: Vec<Rgb> = [1, 2, 3, 5, 9, 17]
            .iter()
            .map(|&n| class_colour(n, limit))
            .collect();
        let others: Vec<Rgb> = (1..=5).map(|k| class_colour(limit + k, limit)).collect();
        let all: Vec<Rgb> = octaves.iter().chain(&others).copied().collect();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert_ne!(a, b, "two classes share a colour");
            }
        }
        assert_eq!(class_colour(3, limit), class_colour(4, limit));
        assert_eq!(class_colour(17, limit), class_colour(32, limit));
    }

    #[test]
    fn the_class_legend_lists_only_the_classes_present() {
        let limit = 32;
        let codes = [
            1.0,
            1.0,
            6.0,
            7.0,
            f64::NAN,
            (limit + 2) as f64,
            (limit + 5) as f64,
        ];
        let labels: Vec<String> = class_legend(&codes, limit)
            .into_iter()
            .map(|(label, _)| label)
            .collect();
        assert_eq!(
            labels,
            [
                "period-1",
                "period-5…8",
                "chaotic",
                "unresolved (too few cycles or LLE > 0)"
            ]
        );
    }

    #[test]
    fn the_lle_scale_is_symmetric_only_when_the_data_is() {
        let map = |values: Vec<f64>| MetricMap {
            model: crate::model::Variant::Improved,
            metric: MapMetric::Lle,
            x_axis: crate::sweep::SweepAxis::SPEED,
            y_axis: crate::sweep::SweepAxis::RA,
            xs: vec![0.0; values.len()],
            ys: vec![0.0],
            values,
        };
        assert_eq!(
            Scale::of(&map(vec![-40.0, 60.0]), 32),
            Scale::Symmetric { max: 60.0 }
        );
        assert_eq!(
            Scale::of(&map(vec![-100.0, 600.0]), 32),
            Scale::Linear {
                lo: -100.0,
                hi: 600.0
            }
        );
    }
}

//! Colour maps shared by the PNG maps and the foxglove.RawImage maps, so the
//! two show the same picture: viridis for magnitudes, a blue–white–red map
//! centred on zero for the Lyapunov exponent, fixed colours for the classes.

use crate::sweep::maps::{MapMetric, MetricMap};

pub type Rgb = [u8; 3];

/// Viridis at eleven evenly spaced stops (matplotlib's table, sampled).
const VIRIDIS: [Rgb; 11] = [
    [68, 1, 84],
    [72, 36, 117],
    [65, 68, 135],
    [53, 95, 141],
    [42, 120, 142],
    [33, 145, 140],
    [34, 168, 132],
    [68, 191, 112],
    [122, 209, 81],
    [189, 223, 38],
    [253, 231, 37],
];

/// Where no member has a value (NaN).
pub const MISSING: Rgb = [200, 200, 200];

fn lerp(a: Rgb, b: Rgb, t: f64) -> Rgb {
    [0, 1, 2].map(|i| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * t).round() as u8)
}

/// Viridis at t in [0, 1].
pub fn viridis(t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (t.floor() as usize).min(VIRIDIS.len() - 2);
    lerp(VIRIDIS[i], VIRIDIS[i + 1], t - i as f64)
}

/// Blue (t = 0) – white (½) – red (1).
pub fn diverging(t: f64) -> Rgb {
    let t = t.clamp(0.0, 1.0);
    if t < 0.5 {
        lerp([33, 102, 172], [247, 247, 247], t / 0.5)
    } else {
        lerp([247, 247, 247], [178, 24, 43], (t - 0.5) / 0.5)
    }
}

/// The classes' colours: period-1, period-2, period-3 … period-limit, then
/// quasi-periodic, chaotic, aperiodic, diverged; code 0 (unknown) grey.
pub fn class_colour(code: u32, period_limit: u32) -> Rgb {
    match code {
        0 => MISSING,
        1 => [49, 130, 189],
        2 => [116, 196, 118],
        n if n <= period_limit => [35, 139, 69],
        n if n == period_limit + 1 => [253, 174, 97],
        n if n == period_limit + 2 => [215, 25, 28],
        n if n == period_limit + 3 => [128, 90, 163],
        _ => [0, 0, 0],
    }
}

/// The legend of the class colours: (label, colour).
pub fn class_legend(period_limit: u32) -> Vec<(String, Rgb)> {
    vec![
        ("period-1".to_string(), class_colour(1, period_limit)),
        ("period-2".to_string(), class_colour(2, period_limit)),
        (
            format!("period-3…{period_limit}"),
            class_colour(3, period_limit),
        ),
        (
            "quasi-periodic".to_string(),
            class_colour(period_limit + 1, period_limit),
        ),
        (
            "chaotic".to_string(),
            class_colour(period_limit + 2, period_limit),
        ),
        (
            "aperiodic (no LLE)".to_string(),
            class_colour(period_limit + 3, period_limit),
        ),
        (
            "diverged".to_string(),
            class_colour(period_limit + 4, period_limit),
        ),
    ]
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
}

impl Scale {
    /// The scale of `map`: from its finite values.
    pub fn of(map: &MetricMap, period_limit: u32) -> Scale {
        let finite = map.values.iter().copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        match map.metric {
            MapMetric::Class => Scale::Classes { period_limit },
            MapMetric::Lle => Scale::Symmetric {
                max: lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE),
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
        }
    }

    /// The value range of a colour bar (None for classes).
    pub fn range(&self) -> Option<(f64, f64)> {
        match *self {
            Scale::Classes { .. } => None,
            Scale::Linear { lo, hi } => Some((lo, hi)),
            Scale::Symmetric { max } => Some((-max, max)),
        }
    }
}

/// `map` as rgb8 pixels, one per member, row 0 at the top (the largest y).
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

//! Where an axis puts its ticks. One rule for every linear axis: the major
//! step is the smallest of 1, 2 or 5 × 10ᵏ whose labels stand at least
//! [`MIN_LABEL_GAP_PT`] apart (and majors at least [`MIN_X_SPACING_PT`] or
//! [`MIN_Y_SPACING_PT`] apart), with minor ticks between (a step of 1 or 5:
//! five intervals; of 2: four) where they stand at least
//! [`MIN_MINOR_SPACING_PT`] apart. A speed axis (rpm) spanning at least
//! [`RPM_FIXED_FROM`] takes a major tick every 1000 rpm and a minor tick
//! every 200 rpm whatever its length, labelled at every first, second or
//! fifth major that fits, so that onsets near 3000 rpm can be read off
//! either width. A log axis (its values log₁₀ of the data) takes a major
//! tick at each decade, labelled, and minor ticks at 2…9 of each decade;
//! over less than two decades 2 and 5 are labelled as well.

use super::figure::{tick_text, TICK_PT};

/// Least distance between two tick labels of an axis, points.
pub const MIN_LABEL_GAP_PT: f64 = 5.0;
/// Least distance between major ticks along an x axis, points.
pub const MIN_X_SPACING_PT: f64 = 30.0;
/// Least distance between major ticks along a y axis, points.
pub const MIN_Y_SPACING_PT: f64 = 24.0;
/// Least distance between minor ticks, points.
pub const MIN_MINOR_SPACING_PT: f64 = 2.0;
/// A speed axis spanning this many rpm or more has its majors every 1000 rpm.
pub const RPM_FIXED_FROM: f64 = 3000.0;

/// How an axis maps its data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AxisScale {
    #[default]
    Linear,
    /// The axis holds log₁₀ of the values (> 0).
    Log,
}

/// Which way an axis runs on the page.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Along {
    X,
    Y,
}

/// The ticks of one axis, in the axis's own coordinates (log₁₀ of the
/// values on a log axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    /// Each major tick and its label (None: a major tick left unlabelled so
    /// that the labels do not collide).
    pub major: Vec<(f64, Option<String>)>,
    pub minor: Vec<f64>,
}

/// Points a tick label of `text` takes across (DejaVu Sans digits are
/// 0.64 em wide; a minus sign and a point about as much).
pub fn label_width_pt(text: &str) -> f64 {
    0.64 * TICK_PT * text.chars().count() as f64
}

/// Points one tick label takes along the axis.
fn label_extent_pt(text: &str, along: Along) -> f64 {
    match along {
        Along::X => label_width_pt(text),
        Along::Y => 1.2 * TICK_PT,
    }
}

impl Ticks {
    /// The ticks of `range` on an axis `axis_pt` long. `rpm`: a speed axis
    /// (its majors every 1000 rpm when it spans [`RPM_FIXED_FROM`] or more).
    pub fn of(range: (f64, f64), scale: AxisScale, along: Along, axis_pt: f64, rpm: bool) -> Ticks {
        let (lo, hi) = (range.0.min(range.1), range.0.max(range.1));
        if !(lo.is_finite() && hi.is_finite()) || hi <= lo || axis_pt <= 0.0 {
            return Ticks {
                major: Vec::new(),
                minor: Vec::new(),
            };
        }
        match scale {
            AxisScale::Log => log_ticks((lo, hi), along, axis_pt),
            AxisScale::Linear if rpm && hi - lo >= RPM_FIXED_FROM => {
                fixed_ticks((lo, hi), (1000.0, 200.0), along, axis_pt)
            }
            AxisScale::Linear => linear_ticks((lo, hi), along, axis_pt),
        }
    }

    /// The widest label, points (0 without labels).
    pub fn widest_label_pt(&self) -> f64 {
        self.major
            .iter()
            .filter_map(|(_, label)| label.as_deref())
            .map(label_width_pt)
            .fold(0.0, f64::max)
    }

    /// The labels, in order.
    pub fn labels(&self) -> Vec<&str> {
        self.major
            .iter()
            .filter_map(|(_, label)| label.as_deref())
            .collect()
    }
}

/// The multiples of `step` within [lo, hi] (with a hair of tolerance at the
/// ends), each rounded to the step's precision.
fn multiples(step: f64, (lo, hi): (f64, f64)) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Decimals that write every multiple of `step` exactly.
fn step_digits(step: f64) -> usize {
    for digits in 0..12usize {
        let scaled = step * 10f64.powi(digits as i32);
        if (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0) {
            return digits;
        }
    }
    12
}

/// 1, 2, 5 × 10ᵏ from below `smallest` upwards.
fn nice_steps(smallest: f64) -> impl Iterator<Item = (f64, f64)> {
    let start = smallest.log10().floor() as i32 - 1;
    (start..start + 40).flat_map(|k| {
        let decade = 10f64.powi(k);
        [1.0, 2.0, 5.0].map(|m| (m * decade, m))
    })
}

/// Whether labels `texts` at `positions` (points along the axis) stand at
/// least [`MIN_LABEL_GAP_PT`] apart.
fn labels_fit(positions: &[f64], texts: &[String], along: Along) -> bool {
    positions.windows(2).zip(texts.windows(2)).all(|(p, t)| {
        let half = 0.5 * (label_extent_pt(&t[0], along) + label_extent_pt(&t[1], along));
        (p[1] - p[0]).abs() >= half + MIN_LABEL_GAP_PT
    })
}

fn min_spacing(along: Along) -> f64 {
    match along {
        Along::X => MIN_X_SPACING_PT,
        Along::Y => MIN_Y_SPACING_PT,
    }
}

/// The nice step whose majors stand [`min_spacing`] apart with labels that
/// fit, or where that gives fewer than three, the largest step whose labels
/// fit that gives three or more (else two).
fn linear_ticks((lo, hi): (f64, f64), along: Along, axis_pt: f64) -> Ticks {
    let per_pt = axis_pt / (hi - lo);
    // (step, mantissa, majors, labels), smallest step first, labels fitting.
    let fitting: Vec<(f64, f64, Vec<f64>, Vec<String>)> =
        nice_steps(0.5 * MIN_LABEL_GAP_PT / per_pt)
            .take(24)
            .filter_map(|(step, mantissa)| {
                let values = multiples(step, (lo, hi));
                let digits = step_digits(step);
                let texts: Vec<String> = values.iter().map(|&v| tick_text(v, digits)).collect();
                let positions: Vec<f64> = values.iter().map(|v| (v - lo) * per_pt).collect();
                (values.len() <= 1 || labels_fit(&positions, &texts, along))
                    .then_some((step, mantissa, values, texts))
            })
            .collect();
    let spaced = fitting
        .iter()
        .position(|(step, ..)| step * per_pt >= min_spacing(along));
    let chosen = match spaced {
        Some(i) if fitting[i].2.len() >= 3 => Some(i),
        Some(i) => (0..i)
            .rev()
            .find(|&j| fitting[j].2.len() >= 3)
            .or_else(|| (0..i).rev().find(|&j| fitting[j].2.len() >= 2))
            .or(Some(i)),
        None => None,
    };
    let Some((step, mantissa, values, texts)) = chosen.map(|i| fitting[i].clone()) else {
        return Ticks {
            major: Vec::new(),
            minor: Vec::new(),
        };
    };
    let intervals = if mantissa == 2.0 { 4.0 } else { 5.0 };
    let minor_step = [step / intervals, step / 2.0]
        .into_iter()
        .find(|m| m * per_pt >= MIN_MINOR_SPACING_PT);
    let minor = minor_step.map_or_else(Vec::new, |m| off_major(multiples(m, (lo, hi)), step));
    Ticks {
        major: values
            .into_iter()
            .zip(texts.into_iter().map(Some))
            .collect(),
        minor,
    }
}

/// The values of `minor` that are not multiples of `step`.
fn off_major(minor: Vec<f64>, step: f64) -> Vec<f64> {
    minor
        .into_iter()
        .filter(|v| {
            let k = v / step;
            (k - k.round()).abs() > 1e-6
        })
        .collect()
}

/// Majors every `step` (minors every `minor`), labelled at every first,
/// second or fifth major, the first whose labels fit.
fn fixed_ticks(
    (lo, hi): (f64, f64),
    (step, minor): (f64, f64),
    along: Along,
    axis_pt: f64,
) -> Ticks {
    let per_pt = axis_pt / (hi - lo);
    let values = multiples(step, (lo, hi));
    let digits = step_digits(step);
    let every = [1usize, 2, 5, 10]
        .into_iter()
        .find(|&n| {
            let labelled: Vec<f64> = values
                .iter()
                .copied()
                .filter(|v| ((v / step).round() as i64).rem_euclid(n as i64) == 0)
                .collect();
            let texts: Vec<String> = labelled.iter().map(|&v| tick_text(v, digits)).collect();
            let positions: Vec<f64> = labelled.iter().map(|v| (v - lo) * per_pt).collect();
            labels_fit(&positions, &texts, along)
        })
        .unwrap_or(10);
    let major = values
        .iter()
        .map(|&v| {
            let labelled = ((v / step).round() as i64).rem_euclid(every as i64) == 0;
            (v, labelled.then(|| tick_text(v, digits)))
        })
        .collect();
    let minor = if minor * per_pt >= MIN_MINOR_SPACING_PT {
        off_major(multiples(minor, (lo, hi)), step)
    } else {
        Vec::new()
    };
    Ticks { major, minor }
}

/// 10ᵏ written out: "0.001", "100", or "10⁻⁶" beyond 10⁻⁴ … 10⁵.
pub fn power_of_ten_text(value: f64) -> String {
    let k = value.log10().round() as i32;
    let mantissa = value / 10f64.powi(k);
    if (-4..=5).contains(&k) {
        let digits = step_digits(value);
        return tick_text(value, digits);
    }
    let superscript: String = k
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => "⁰¹²³⁴⁵⁶⁷⁸⁹"
                .chars()
                .nth(d.to_digit(10).unwrap_or(0) as usize)
                .unwrap_or('⁰'),
        })
        .collect();
    if (mantissa - 1.0).abs() < 1e-9 {
        format!("10{superscript}")
    } else {
        format!("{}×10{superscript}", tick_text(mantissa, 0))
    }
}

fn log_ticks((lo, hi): (f64, f64), along: Along, axis_pt: f64) -> Ticks {
    let per_pt = axis_pt / (hi - lo);
    let mut major: Vec<(f64, Option<String>)> = Vec::new();
    let mut minor = Vec::new();
    let few_decades = hi - lo < 2.0;
    for k in (lo.floor() as i32 - 1)..=(hi.ceil() as i32) {
        for m in 1..=9 {
            let value = m as f64 * 10f64.powi(k);
            let at = value.log10();
            if at < lo - 1e-9 || at > hi + 1e-9 {
                continue;
            }
            let labelled = m == 1 || (few_decades && (m == 2 || m == 5));
            match labelled {
                true => major.push((at, Some(power_of_ten_text(value)))),
                false => minor.push(at),
            }
        }
    }
    // Drop the 2s and 5s (then every other decade) until the labels fit.
    let fits = |major: &[(f64, Option<String>)]| {
        let shown: Vec<(f64, String)> = major
            .iter()
            .filter_map(|(at, l)| l.clone().map(|l| ((at - lo) * per_pt, l)))
            .collect();
        let positions: Vec<f64> = shown.iter().map(|s| s.0).collect();
        let texts: Vec<String> = shown.into_iter().map(|s| s.1).collect();
        labels_fit(&positions, &texts, along)
    };
    if !fits(&major) {
        for (at, label) in major.iter_mut() {
            let decade = (*at - at.round()).abs() < 1e-9;
            if !decade {
                *label = None;
            }
        }
    }
    let mut every = 2;
    while !fits(&major) && every < 64 {
        for (at, label) in major.iter_mut() {
            if (at.round() as i64).rem_euclid(every) != 0 {
                *label = None;
            }
        }
        every *= 2;
    }
    if minor.len() > 1 && minor.windows(2).any(|w| (w[1] - w[0]) * per_pt < 0.5) {
        minor.clear();
    }
    Ticks { major, minor }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(ticks: &Ticks) -> Vec<f64> {
        ticks.major.iter().map(|m| m.0).collect()
    }

    #[test]
    fn a_speed_axis_has_a_major_every_1000_rpm_and_a_minor_every_200() {
        for axis_pt in [190.0, 430.0] {
            let ticks = Ticks::of(
                (2000.0, 15000.0),
                AxisScale::Linear,
                Along::X,
                axis_pt,
                true,
            );
            assert_eq!(
                values(&ticks),
                (2..=15).map(|k| 1000.0 * k as f64).collect::<Vec<_>>()
            );
            assert_eq!(ticks.minor.len(), 13 * 4, "{axis_pt} pt");
            assert!(ticks.minor.contains(&3400.0), "{:?}", ticks.minor);
        }
        // At one column every other major is labelled, at two every one.
        let column = Ticks::of((2000.0, 15000.0), AxisScale::Linear, Along::X, 190.0, true);
        assert_eq!(
            column.labels(),
            ["2000", "4000", "6000", "8000", "10000", "12000", "14000"]
        );
        let two = Ticks::of((2000.0, 15000.0), AxisScale::Linear, Along::X, 430.0, true);
        assert_eq!(two.labels().len(), 14);
    }

    #[test]
    fn a_short_speed_axis_takes_the_general_rule() {
        let ticks = Ticks::of((2000.0, 2300.0), AxisScale::Linear, Along::X, 190.0, true);
        assert_eq!(
            values(&ticks),
            [2000.0, 2050.0, 2100.0, 2150.0, 2200.0, 2250.0, 2300.0]
        );
        assert!(!ticks.minor.is_empty());
    }

    #[test]
    fn linear_ticks_are_nice_and_their_labels_never_collide() {
        let ticks = Ticks::of((0.0, 1.0), AxisScale::Linear, Along::Y, 120.0, false);
        assert_eq!(ticks.labels(), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        assert_eq!(ticks.minor.len(), 5 * 3);
        // Three labels at least where they fit (the LDMF at one column).
        let ldmf = Ticks::of((1.2, 3.4), AxisScale::Linear, Along::Y, 60.0, false);
        assert_eq!(ldmf.labels(), ["1.5", "2.0", "2.5", "3.0"]);
        for axis_pt in [40.0, 90.0, 190.0, 430.0] {
            for range in [
                (0.0, 1.0),
                (-3.7, 12.2),
                (31.8, 31.81),
                (0.0, 15000.0),
                (-0.05, 0.11),
            ] {
                let ticks = Ticks::of(range, AxisScale::Linear, Along::X, axis_pt, false);
                let per_pt = axis_pt / (range.1 - range.0);
                let shown: Vec<(f64, &str)> = ticks
                    .major
                    .iter()
                    .filter_map(|(v, l)| l.as_deref().map(|l| ((v - range.0) * per_pt, l)))
                    .collect();
                assert!(shown.len() >= 2, "{range:?} at {axis_pt} pt: {shown:?}");
                for w in shown.windows(2) {
                    let half = 0.5 * (label_width_pt(w[0].1) + label_width_pt(w[1].1));
                    assert!(
                        w[1].0 - w[0].0 >= half + MIN_LABEL_GAP_PT,
                        "{range:?}: {w:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_log_axis_has_its_decades_labelled_and_minors_between() {
        // 0.001 % … 1 %: four decades.
        let ticks = Ticks::of((-3.0, 0.0), AxisScale::Log, Along::Y, 80.0, false);
        assert_eq!(ticks.labels(), ["0.001", "0.01", "0.1", "1"]);
        assert_eq!(ticks.minor.len(), 3 * 8);
        let narrow = Ticks::of((-2.0, -0.5), AxisScale::Log, Along::Y, 120.0, false);
        assert_eq!(narrow.labels(), ["0.01", "0.02", "0.05", "0.1", "0.2"]);
        assert_eq!(power_of_ten_text(1e-6), "10⁻⁶");
    }
}

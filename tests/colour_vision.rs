//! Legend colours stay apart for colour-blind readers: the minimum
//! CIEDE2000 difference between any two colours of a legend, in normal
//! vision and under simulated protanopia and deuteranopia (Machado,
//! Oliveira and Fernandes 2009, severity 1.0, applied to linear sRGB),
//! CIELAB and CIEDE2000 from the `palette` crate.

use gearsweep::output::colour::{class_legend, recorded_class_colour};
use gearsweep::output::sweep_plot::model_colour;
use palette::color_difference::Ciede2000;
use palette::{IntoColor, Lab, LinSrgb, Srgb};

type Matrix = [[f32; 3]; 3];

/// Machado et al. (2009), Table 1, severity 1.0.
const PROTANOPIA: Matrix = [
    [0.152286, 1.052583, -0.204868],
    [0.114503, 0.786281, 0.099216],
    [-0.003882, -0.048116, 1.051998],
];
const DEUTERANOPIA: Matrix = [
    [0.367322, 0.860646, -0.227968],
    [0.280085, 0.672501, 0.047413],
    [-0.011820, 0.042940, 0.968881],
];
const NORMAL: Matrix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

const VISIONS: [(&str, Matrix); 3] = [
    ("normal", NORMAL),
    ("protanopia", PROTANOPIA),
    ("deuteranopia", DEUTERANOPIA),
];

fn seen(rgb: [u8; 3], m: &Matrix) -> Lab {
    let linear: LinSrgb<f32> = Srgb::new(rgb[0], rgb[1], rgb[2]).into_linear();
    let v = [linear.red, linear.green, linear.blue];
    let row = |r: &[f32; 3]| (r[0] * v[0] + r[1] * v[1] + r[2] * v[2]).clamp(0.0, 1.0);
    LinSrgb::new(row(&m[0]), row(&m[1]), row(&m[2])).into_color()
}

/// The closest pair of `legend` under `vision`: (ΔE2000, a, b).
fn closest(legend: &[(String, [u8; 3])], vision: &Matrix) -> (f32, String, String) {
    let mut best = (f32::INFINITY, String::new(), String::new());
    for (i, (a, ca)) in legend.iter().enumerate() {
        for (b, cb) in &legend[i + 1..] {
            let d = seen(*ca, vision).difference(seen(*cb, vision));
            if d < best.0 {
                best = (d, a.clone(), b.clone());
            }
        }
    }
    best
}

/// The least ΔE2000 between two colours of one legend, in every vision.
/// 10: well apart at a glance in a map's cells; the pair the issue named
/// (period-17…32 against quasi-periodic) was 5.2 under deuteranopia.
const MIN_DELTA_E: f32 = 10.0;

fn assert_apart(what: &str, legend: &[(String, [u8; 3])]) {
    for (vision, m) in VISIONS {
        let (d, a, b) = closest(legend, &m);
        eprintln!("{what}, {vision}: least ΔE2000 {d:.1} ({a} / {b})");
        assert!(
            d >= MIN_DELTA_E,
            "{what} under {vision}: {a} and {b} ΔE2000 {d:.1}"
        );
    }
}

/// Every class of a map (period-1 … period-limit by octave, the other
/// classes, unknown), for the default limit and a smaller one.
fn every_class(period_limit: u32) -> Vec<(String, [u8; 3])> {
    let codes: Vec<f64> = (0..=period_limit + 5).map(|c| c as f64).collect();
    class_legend(&codes, period_limit)
}

#[test]
fn class_colours_stay_apart_under_protanopia_and_deuteranopia() {
    assert_apart("classes, period limit 32", &every_class(32));
    assert_apart("classes, period limit 16", &every_class(16));
}

#[test]
fn model_colours_stay_apart_under_protanopia_and_deuteranopia() {
    use gearsweep::model::Variant;
    let models = [Variant::Traditional, Variant::Compared, Variant::Improved]
        .map(|m| (m.name().to_string(), model_colour(m)));
    assert_apart("models", &models);
}

/// What the colours were before issue 26 (the records' class images keep
/// them): the same check finds their weak pair, so it can fail.
#[test]
fn the_recorded_class_colours_fail_the_check() {
    let limit = 32;
    // One code per legend entry: unknown, each octave of periods, the rest.
    let codes = [0, 1, 2, 3, 5, 9, 17]
        .into_iter()
        .chain(limit + 1..=limit + 5);
    let recorded: Vec<(String, [u8; 3])> = codes
        .map(|c| (format!("code {c}"), recorded_class_colour(c, limit)))
        .collect();
    let (d, a, b) = closest(&recorded, &DEUTERANOPIA);
    eprintln!("recorded colours, deuteranopia: least ΔE2000 {d:.1} ({a} / {b})");
    assert!(d < MIN_DELTA_E, "{a} / {b}: {d}");
}

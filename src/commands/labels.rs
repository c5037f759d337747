//! The figures drawn by `orbits` (with its branches) and `modes` carry the
//! shared labels of `gearsweep::output::symbols`, so that a speed axis gets
//! the 1000-rpm majors of src/output/ticks.rs as the sweep's figures do.

use gearsweep::analysis::modes::{ContactState, Mode, Modes, Subspace};
use gearsweep::model::{Config, Variant};
use gearsweep::output::figure::{svg_of, Size};
use gearsweep::output::plot::Plot;
use gearsweep::output::symbols::{FREQUENCY_LABEL, SECTION_Q_LABEL, SPEED_LABEL};
use gearsweep::sweep::orbits::{CloudColumn, Crossing};

/// A brute-force cloud of the improved model over 2000–15000 rpm.
fn cloud() -> Vec<CloudColumn> {
    (0..=130)
        .map(|k| CloudColumn {
            model: Variant::Improved.name(),
            speed_rpm: 2000.0 + 100.0 * k as f64,
            dte_um: vec![1.0 + 0.01 * k as f64, -1.0],
        })
        .collect()
}

/// Changes of stability of the improved model at both ends of 2000–15000 rpm.
fn crossings() -> Vec<Crossing> {
    [2000.0, 8000.0, 15000.0]
        .iter()
        .map(|&speed_rpm| Crossing {
            model: Variant::Improved.name().to_string(),
            period: 1,
            speed_rpm,
            bracket_rpm: (speed_rpm - 1.0, speed_rpm + 1.0),
            stable_below: true,
            loss: None,
            leading: None,
            bisections: 0,
            stopped: None,
        })
        .collect()
}

/// One loaded mode at 3 kHz of the improved model.
fn modes() -> Modes {
    Modes {
        model: Variant::Improved,
        state: ContactState::Loaded,
        modes: vec![Mode {
            frequency_hz: 3000.0,
            damped_frequency_hz: None,
            damping_ratio: None,
            shape: [0.0, 0.0, 0.0, 0.0, 1.0],
            dominant: "r",
            subspace: Subspace::Symmetric,
        }],
        stiffness_asymmetry: 0.0,
    }
}

/// The numbers of four digits or more a figure's SVG draws as text: the
/// speed axis's labels where the y axis stays below 1000 (the branches'
/// µm, the multipliers' |μ|; not the Campbell diagram's Hz).
fn speed_ticks(plot: &Plot, size: Size) -> Vec<u32> {
    let (svg, _) = svg_of(plot, size).expect("draws");
    svg.split("<text")
        .skip(1)
        .filter_map(|element| {
            let body = element.split_once('>')?.1;
            let text = body.split_once("</text>")?.0.trim();
            (text.len() >= 4 && text.chars().all(|c| c.is_ascii_digit()))
                .then(|| text.parse().ok())
                .flatten()
        })
        .collect()
}

/// The numbers drawn on the lowest row of text of `plot` (the x axis's
/// tick labels), left to right: the ticks of the speed axis alone, where
/// the other axis's labels are numbers of the same size (Hz).
fn x_axis_ticks(plot: &Plot, size: Size) -> Vec<u32> {
    let (svg, _) = svg_of(plot, size).expect("draws");
    let attribute = |element: &str, name: &str| -> Option<f64> {
        let at = element.find(&format!(" {name}=\""))? + name.len() + 3;
        element[at..].split('"').next()?.parse().ok()
    };
    let numbers: Vec<(f64, f64, u32)> = svg
        .split("<text")
        .skip(1)
        .filter_map(|element| {
            let (head, body) = element.split_once('>')?;
            let text = body.split_once("</text>")?.0.trim();
            let value = text
                .chars()
                .all(|c| c.is_ascii_digit())
                .then(|| text.parse().ok())
                .flatten()?;
            Some((attribute(head, "y")?, attribute(head, "x")?, value))
        })
        .collect();
    let lowest = numbers
        .iter()
        .map(|n| n.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut row: Vec<(f64, u32)> = numbers
        .iter()
        .filter(|n| (n.0 - lowest).abs() < 0.5)
        .map(|n| (n.1, n.2))
        .collect();
    row.sort_by(|a, b| a.0.total_cmp(&b.0));
    row.into_iter().map(|(_, v)| v).collect()
}

fn every_1000(from: u32, to: u32, step: usize) -> Vec<u32> {
    (from..=to).step_by(1000 * step).collect()
}

#[test]
fn orbit_branch_and_campbell_figures_label_speed_section_and_frequency_alike() {
    let models = [Variant::Improved];
    let branches = super::branches::plot(&[], &cloud(), &[], &models);
    assert_eq!(branches.x_label, SPEED_LABEL);
    assert_eq!(branches.y_label, SECTION_Q_LABEL);
    let multipliers = super::branches::multiplier_plot(&[], &models);
    assert_eq!(multipliers.x_label, SPEED_LABEL);
    let stability = super::orbits::stability_plot(&[], &crossings(), models.to_vec());
    assert_eq!(stability.x_label, SPEED_LABEL);
    let config = Config::default();
    let campbell = super::modes::campbell(&modes(), &config, &[1.0], (2000.0, 15000.0), &[]);
    assert_eq!(campbell.x_label, SPEED_LABEL);
    assert_eq!(campbell.y_label, FREQUENCY_LABEL);
}

/// With the shared label, their speed axes take the sweep figures' majors
/// every 1000 rpm (every other one labelled at column width).
#[test]
fn their_speed_axes_have_a_major_every_1000_rpm() {
    let models = [Variant::Improved];
    let branches = super::branches::plot(&[], &cloud(), &[], &models);
    let stability = super::orbits::stability_plot(&[], &crossings(), models.to_vec());
    for plot in [&branches, &stability] {
        assert_eq!(
            speed_ticks(plot, Size::TwoColumn),
            every_1000(2000, 15000, 1),
            "{}",
            plot.title
        );
        assert_eq!(
            speed_ticks(plot, Size::Column),
            every_1000(2000, 14000, 2),
            "{}",
            plot.title
        );
    }
    // The Campbell diagram's y axis is in Hz (thousands too): its x axis's
    // row of labels alone is every 1000 rpm from 2000 on.
    let config = Config::default();
    let campbell = super::modes::campbell(&modes(), &config, &[1.0], (2000.0, 15000.0), &[]);
    assert_eq!(
        x_axis_ticks(&campbell, Size::TwoColumn),
        every_1000(2000, 15000, 1),
        "{}",
        campbell.title
    );
}

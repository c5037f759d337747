//! What a reader of a figure must be able to see, checked on the rendered
//! pixels (the figure drawn as its PNG is, in memory): every series of an
//! overlay visible when the series coincide, error bands translucent with
//! one legend entry each.

use gearsweep::analysis::{Record, Trajectory};
use gearsweep::model::{MeshState, Variant, STATE_DIM};
use gearsweep::output::figure::{raster, Size};
use gearsweep::output::plot::{Panel, Plot};
use gearsweep::output::run_plot::{overlay_figures, OverlaidRun, RUN_COLOURS};
use gearsweep::output::sweep_plot::{
    ldmf_plot, lyapunov_plot, model_colour, SweepContext, SweepPoint, BAND_OPACITY,
};

/// Pixels of exactly `colour` in `plot` drawn at column width.
fn pixels_of(plot: &Plot, colour: [u8; 3]) -> usize {
    let (_, _, pixels) = raster(plot, Size::Column).expect("draws");
    pixels.chunks_exact(3).filter(|p| *p == colour).count()
}

/// `plot` with only the series (and bands) of `colour` in each panel.
fn alone(plot: &Plot, colour: [u8; 3]) -> Plot {
    Plot {
        panels: plot
            .panels
            .iter()
            .map(|p| Panel {
                series: p
                    .series
                    .iter()
                    .filter(|s| s.colour == colour)
                    .cloned()
                    .collect(),
                ..p.clone()
            })
            .collect(),
        ..plot.clone()
    }
}

/// A series is visible when at least this fraction of the pixels it draws
/// alone are still its colour with every other series drawn: a series
/// drawn under an identical one keeps only its legend swatch (about 1–2 %
/// of a line's pixels), one with its own dash pattern and markers keeps
/// the gaps and markers of the others (over 20 %).
const VISIBLE_FRACTION: f64 = 0.1;

fn assert_every_series_visible(name: &str, plot: &Plot, colours: &[[u8; 3]]) {
    for &colour in colours {
        let together = pixels_of(plot, colour);
        let by_itself = pixels_of(&alone(plot, colour), colour);
        eprintln!("{name}: {colour:?} {together} of {by_itself} pixels");
        assert!(
            together as f64 >= VISIBLE_FRACTION * by_itself as f64,
            "{name}: the series in {colour:?} shows {together} of its {by_itself} pixels"
        );
    }
}

/// A trajectory whose DTE is a sine of the mesh period, sampled 64 times a
/// cycle, the Poincaré points spread over an ellipse (one a cycle).
fn trajectory() -> Trajectory {
    let steps = 64u32;
    let cycles = 60u64;
    let records = (0..cycles)
        .flat_map(|cycle| (0..steps).map(move |step| (cycle, step)))
        .map(|(cycle, step)| {
            let tau = cycle as f64 + step as f64 / steps as f64;
            let drift = 0.37 * cycle as f64;
            Record {
                cycle,
                step,
                time_s: tau * 1e-3,
                state: [0.0; STATE_DIM],
                dte_um: 20.0 + 15.0 * (std::f64::consts::TAU * tau + drift).sin(),
                dte_rate_m_per_s: 0.4 * (std::f64::consts::TAU * tau + drift).cos(),
                alpha_rad: 0.35,
                beta_rad: 0.0,
                centre_distance_um: 0.0,
                backlash_half_um: 50.0,
                mesh_force_n: 0.0,
                friction_force_n: 0.0,
                mesh_state: MeshState::ToothSurface,
            }
        })
        .collect();
    Trajectory {
        records,
        steps_per_cycle: steps,
        static_force_n: 1.0,
        period_s: 1e-3,
    }
}

#[test]
fn every_run_of_an_overlay_shows_when_the_runs_coincide() {
    let trajectory = trajectory();
    let spectrum: Vec<(f64, f64)> = (0..=40)
        .map(|k| (0.125 * k as f64, 1.0 / (1.0 + k as f64)))
        .collect();
    let runs: Vec<OverlaidRun<'_>> = ["traditional", "compared", "improved"]
        .iter()
        .map(|label| OverlaidRun {
            label: label.to_string(),
            trajectory: &trajectory,
            spectrum: &spectrum,
        })
        .collect();
    for (name, plot) in overlay_figures("identical runs", &runs) {
        assert_every_series_visible(name, &plot, &RUN_COLOURS[..3]);
    }
}

fn context() -> SweepContext {
    SweepContext {
        axis_label: "gear 1 speed (rpm)".to_string(),
        conditions: "test".to_string(),
        chaos_lle_per_cycle: 0.01,
        style: Default::default(),
    }
}

const MODELS: [Variant; 3] = [Variant::Traditional, Variant::Compared, Variant::Improved];

/// Members of every model at the same speeds with the same LDMF; the LLE
/// of model i offset by `lle_offset` × i (its error 0.02).
fn members(lle_offset: f64) -> Vec<SweepPoint> {
    MODELS
        .iter()
        .enumerate()
        .flat_map(|(i, &model)| {
            (0..80).map(move |k| {
                let x = 2000.0 + 50.0 * k as f64;
                SweepPoint {
                    model,
                    x,
                    poincare_q: vec![],
                    shares: [1.0, 0.0, 0.0],
                    ldmf: 2.0 + (x / 700.0).sin(),
                    lle_per_cycle: Some(0.05 * (x / 900.0).cos() + lle_offset * i as f64),
                    lle_error_per_cycle: Some(0.02),
                    spectrum: vec![],
                    order_step: 1.0,
                }
            })
        })
        .collect()
}

#[test]
fn every_model_of_the_ldmf_shows_when_the_models_coincide() {
    let colours = MODELS.map(model_colour);
    assert_every_series_visible("ldmf", &ldmf_plot(&members(0.0), &context()), &colours);
}

/// `colour` at `opacity` over `below`, as the bitmap blends it.
fn over(colour: [u8; 3], opacity: f64, below: [u8; 3]) -> [u8; 3] {
    std::array::from_fn(|c| {
        (colour[c] as f64 * opacity + below[c] as f64 * (1.0 - opacity)).round() as u8
    })
}

/// Pixels within 3 levels per channel of `colour` (the bitmap rounds each
/// blend its own way: up to 2 levels off after two blends).
fn pixels_near(plot: &Plot, colour: [u8; 3]) -> usize {
    let (_, _, pixels) = raster(plot, Size::Column).expect("draws");
    pixels
        .chunks_exact(3)
        .filter(|p| (0..3).all(|c| (p[c] as i32 - colour[c] as i32).abs() <= 3))
        .count()
}

#[test]
fn lle_bands_are_translucent_with_a_legend_entry_per_model() {
    // Bands 0.03 apart with errors 0.02: neighbours overlap over a quarter
    // of their width.
    let plot = lyapunov_plot(&members(0.03), &context());
    let white = [255, 255, 255];
    let tints = MODELS.map(|m| over(model_colour(m), BAND_OPACITY, white));
    for (model, tint) in MODELS.iter().zip(tints) {
        // Its band where it overlaps no other, and its legend swatch.
        assert!(
            pixels_near(&plot, tint) > 500,
            "{model:?}'s band in its own tint {tint:?}"
        );
    }
    // Where two bands overlap, the later one lets the earlier show.
    let overlap = over(model_colour(MODELS[1]), BAND_OPACITY, tints[0]);
    assert!(
        pixels_near(&plot, overlap) > 500,
        "the overlap of two bands shows both ({overlap:?})"
    );
}

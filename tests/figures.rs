//! What a reader of a figure must be able to see, checked on the rendered
//! pixels (the figure drawn as its PNG is, in memory): every series of an
//! overlay visible when the series coincide, error bands translucent with
//! one legend entry each.

use gearsweep::analysis::classify::ResponseClass;
use gearsweep::analysis::spectrum::Window;
use gearsweep::analysis::{Record, Trajectory};
use gearsweep::model::{MeshState, Variant, STATE_DIM};
use gearsweep::output::figure::{raster, Size};
use gearsweep::output::plot::cloud_mark;
use gearsweep::output::plot::{Panel, Plot};
use gearsweep::output::run_plot::{
    overlay_figures, overlay_section_mark, OverlaidRun, Section, OVERLAY_MARKERS_UP_TO, RUN_COLOURS,
};
use gearsweep::output::series_style::{label_with_coincidence, overlay_marker};
use gearsweep::output::sweep_plot::{
    bifurcation_plot, ldmf_plot, lyapunov_plot, model_colour, shares_plot, SweepContext,
    SweepPoint, BAND_OPACITY,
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

/// Three identical runs whose section is `section`.
fn identical_runs<'a>(trajectory: &'a Trajectory, section: Section<'a>) -> Vec<OverlaidRun<'a>> {
    ["traditional", "compared", "improved"]
        .iter()
        .map(|label| OverlaidRun {
            label: label.to_string(),
            trajectory,
            section,
        })
        .collect()
}

#[test]
fn every_run_of_an_overlay_shows_when_the_runs_coincide() {
    let trajectory = trajectory();
    // A period-3 section of 300 points: drawn in each run's marker.
    let period3: Vec<(f64, f64)> = trajectory.poincare()[..3].repeat(100);
    let section = Section {
        points: &period3,
        distinct: 3,
        what: "test",
    };
    let runs = identical_runs(&trajectory, section);
    for (name, plot) in overlay_figures("identical runs", &runs) {
        assert_every_series_visible(name, &plot, &RUN_COLOURS[..3]);
    }
}

/// A section of many distinct points is a cloud, its dots sized to the
/// count: all it is given is drawn (not the 300 recorded cycles' points),
/// and runs whose clouds coincide say so in the legend.
#[test]
fn an_overlays_chaotic_sections_are_clouds_of_every_point() {
    let trajectory = trajectory();
    let cloud: Vec<(f64, f64)> = (0..5000)
        .map(|k| {
            let a = 2.399963 * k as f64;
            (20.0 + 10.0 * a.sin(), 0.3 * (1.7 * a).cos())
        })
        .collect();
    let section = Section {
        points: &cloud,
        distinct: 5000,
        what: "test",
    };
    let runs = identical_runs(&trajectory, section);
    let [_, (name, poincare), _] = overlay_figures("identical runs", &runs);
    assert_eq!(name, "overlay_poincare");
    assert!(
        poincare
            .title
            .contains("5000 points each (5000, 5000, 5000 distinct"),
        "{}",
        poincare.title
    );
    let series = &poincare.panels[0].series;
    assert_eq!(series.len(), 3);
    for s in series {
        assert_eq!(s.points.len(), 5000);
        assert_eq!(s.mark, cloud_mark(5000), "{}", s.name);
    }
    let spans = (
        poincare.x_range.map_or(1.0, |r| r.1 - r.0),
        poincare.y_range.map_or(1.0, |r| r.1 - r.0),
    );
    assert!(!label_with_coincidence(series, 0, spans).contains("coincides"));
    for i in 1..3 {
        let label = label_with_coincidence(series, i, spans);
        assert!(label.contains("coincides with traditional"), "{label}");
    }
    // A few distinct points keep the run's marker.
    assert_eq!(
        overlay_section_mark(1, OVERLAY_MARKERS_UP_TO),
        overlay_marker(1)
    );
    assert_ne!(
        overlay_section_mark(1, OVERLAY_MARKERS_UP_TO + 1),
        overlay_marker(1)
    );
}

fn context() -> SweepContext {
    SweepContext {
        axis_label: "gear 1 speed (rpm)".to_string(),
        conditions: "test".to_string(),
        chaos_lle_per_cycle: 0.01,
        style: Default::default(),
        paper: None,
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
                    spectrum_window: Window::Hann,
                    class: ResponseClass::Periodic(1),
                    samples: 38400,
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

/// The text of every `<text>` element of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|element| {
            let body = element.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_string())
        })
        .collect()
}

/// Members of every model from 2000 to 15000 rpm in 100 rpm steps: model i
/// chaotic from 3000 + 200 i rpm to 4000, with back contact (k steps of
/// 38400) from 6000 + 500 i rpm on.
fn speed_members() -> Vec<SweepPoint> {
    MODELS
        .iter()
        .enumerate()
        .flat_map(|(i, &model)| {
            (0..=130).map(move |k| {
                let x = 2000.0 + 100.0 * k as f64;
                let chaotic = x >= 3000.0 + 200.0 * i as f64 && x < 4000.0;
                let back = if x >= 6000.0 + 500.0 * i as f64 {
                    (1 + (k % 40)) as f64 / 38400.0
                } else {
                    0.0
                };
                SweepPoint {
                    model,
                    x,
                    poincare_q: vec![30.0 + (x / 1000.0).sin(); if chaotic { 50 } else { 1 }],
                    shares: [0.6 - back, 0.4, back],
                    ldmf: 2.0,
                    lle_per_cycle: Some(if chaotic { 0.1 } else { -0.02 }),
                    lle_error_per_cycle: Some(0.005),
                    spectrum: vec![],
                    order_step: 1.0 / 300.0,
                    spectrum_window: Window::Hann,
                    class: match chaotic {
                        true => ResponseClass::Chaotic,
                        false => ResponseClass::Periodic(1),
                    },
                    samples: 38400,
                }
            })
        })
        .collect()
}

#[test]
fn a_speed_axis_has_ticks_every_1000_rpm_at_either_width() {
    use gearsweep::output::figure::svg_of;
    let plot = ldmf_plot(&speed_members(), &context());
    let thousands = |step: usize| -> Vec<String> {
        (2..=15)
            .step_by(step)
            .map(|k| format!("{}", 1000 * k))
            .collect()
    };
    for (size, labelled) in [
        (Size::TwoColumn, thousands(1)),
        (Size::Column, thousands(2)),
    ] {
        let (svg, _) = svg_of(&plot, size).expect("draws");
        let texts = svg_texts(&svg);
        let ticks: Vec<&String> = texts
            .iter()
            .filter(|t| t.len() >= 4 && t.chars().all(|c| c.is_ascii_digit()))
            .collect();
        assert_eq!(ticks, labelled.iter().collect::<Vec<_>>(), "{size:?}");
    }
}

#[test]
fn back_contact_has_its_own_log_panel_with_the_resolution_and_every_model_visible() {
    use gearsweep::output::figure::svg_of;
    let points = speed_members();
    let plot = shares_plot(&points, &context());
    assert_eq!(
        plot.panels.len(),
        MODELS.len() + 1,
        "a panel per model and one of back contact"
    );
    let back = plot.panels.last().expect("the back-contact panel");
    assert_eq!(back.y_scale, gearsweep::output::ticks::AxisScale::Log);
    assert!(plot.title.contains("1/38400 = 0.0026 %"), "{}", plot.title);
    let (svg, _) = svg_of(&plot, Size::Column).expect("draws");
    let texts = svg_texts(&svg);
    for decade in ["0.001", "0.01", "0.1"] {
        assert!(
            texts.iter().any(|t| t == decade),
            "{decade} on the log axis: {texts:?}"
        );
    }
    // Each model's markers show on the log panel (its colour is the model's
    // in no other panel of this figure).
    let log_only = Plot {
        panels: vec![back.clone()],
        ..plot.clone()
    };
    assert_every_series_visible("back contact", &log_only, &MODELS.map(model_colour));
}

#[test]
fn the_onsets_are_marked_ours_and_the_papers() {
    use gearsweep::output::figure::svg_of;
    use gearsweep::output::sweep_plot::Landmarks;
    let points = speed_members();
    let ours = Landmarks::of(&points);
    assert_eq!(
        ours.chaos_onset,
        [
            (Variant::Traditional, 3000.0),
            (Variant::Compared, 3200.0),
            (Variant::Improved, 3400.0)
        ]
    );
    assert_eq!(ours.first_back[2], (Variant::Improved, 7000.0));
    let paper = SweepContext {
        paper: Some(Landmarks {
            chaos_onset: vec![(Variant::Improved, 3340.0)],
            ..Landmarks::default()
        }),
        ..context()
    };
    for plot in [
        lyapunov_plot(&points, &paper),
        bifurcation_plot(&points, &paper),
    ] {
        let (svg, _) = svg_of(&plot, Size::TwoColumn).expect("draws");
        let texts = svg_texts(&svg);
        for label in ["3000", "3200", "3400", "3340 (paper)"] {
            assert!(
                texts.iter().any(|t| t == label),
                "{}: {label} in {texts:?}",
                plot.title
            );
        }
    }
}

/// A waterfall of 61 speeds and 1500 bins (5 orders of 300 cycles).
fn waterfall_members() -> Vec<SweepPoint> {
    (0..61)
        .map(|k| SweepPoint {
            model: Variant::Improved,
            x: 2000.0 + 100.0 * k as f64,
            poincare_q: vec![],
            shares: [1.0, 0.0, 0.0],
            ldmf: 2.0,
            lle_per_cycle: None,
            lle_error_per_cycle: None,
            spectrum: (0..1500)
                .map(|b| {
                    if b % 300 == 0 {
                        5.0
                    } else {
                        1e-3 * (1.0 + (b % 7) as f32)
                    }
                })
                .collect(),
            order_step: 1.0 / 300.0,
            spectrum_window: Window::Hann,
            class: ResponseClass::Periodic(1),
            samples: 38400,
        })
        .collect()
}

#[test]
fn a_waterfall_is_one_image_whose_rows_are_two_pixels_high_at_least() {
    use gearsweep::output::figure::{svg_of, PNG_DPI};
    use gearsweep::output::sweep_plot::{waterfall, WATERFALL_ROW_PX};
    let members = waterfall_members();
    let refs: Vec<&SweepPoint> = members.iter().collect();
    for size in [Size::Column, Size::TwoColumn] {
        let context = SweepContext {
            style: gearsweep::output::figure::FigureStyle {
                size,
                ..Default::default()
            },
            ..context()
        };
        let heat = waterfall(Variant::Improved, &context, &refs);
        let (svg, rasters) = svg_of(&heat, size).expect("draws");
        // The map and its colour bar, each one embedded image; no cells as
        // rectangles (24,662 <rect>s and 2.1 MB before, issue 26).
        assert_eq!(svg.matches("<image").count(), 2, "{size:?}");
        assert!(svg.matches("<rect").count() < 10, "{size:?}");
        assert!(svg.len() < 120_000, "{size:?}: {} bytes", svg.len());
        let map = &rasters[0];
        assert_eq!(map.width, 61);
        // SVG units per pt: 4; PNG pixels per pt: 200/72.
        let row_px = (map.rect.3 - map.rect.1) / 4.0 * (PNG_DPI / 72.0) / map.height as f64;
        assert!(row_px >= WATERFALL_ROW_PX, "{size:?}: rows {row_px:.2} px");
        assert!(heat.title.contains("Δf = fₘ/300"), "{}", heat.title);
        assert!(heat.title.contains("Hann window"), "{}", heat.title);
    }
    // Members read from a file written before the window say so.
    let mut old = members.clone();
    old.iter_mut()
        .for_each(|m| m.spectrum_window = Window::None);
    let refs: Vec<&SweepPoint> = old.iter().collect();
    let heat = waterfall(Variant::Improved, &context(), &refs);
    assert!(heat.title.contains("no window"), "{}", heat.title);
    old[0].spectrum_window = Window::Hann;
    let refs: Vec<&SweepPoint> = old.iter().collect();
    let heat = waterfall(Variant::Improved, &context(), &refs);
    assert!(
        heat.title.contains("Hann window for some members"),
        "{}",
        heat.title
    );
}

#[test]
fn without_titles_the_title_goes_to_a_caption_file() {
    use gearsweep::output::figure::{render, FigureStyle, Format};
    let dir = std::env::temp_dir().join(format!("gearsweep-no-title-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let plot = ldmf_plot(&members(0.0), &context());
    let style = FigureStyle {
        formats: vec![Format::Svg],
        titles: false,
        ..FigureStyle::default()
    };
    let written = render(&dir, "ldmf", &style, &plot).expect("renders");
    assert_eq!(written.len(), 2, "{written:?}");
    let caption = std::fs::read_to_string(dir.join("ldmf.caption.txt")).expect("caption file");
    assert_eq!(caption.trim_end(), plot.title);
    let svg = std::fs::read_to_string(dir.join("ldmf.svg")).expect("svg");
    assert!(
        !svg_texts(&svg)
            .iter()
            .any(|t| t.contains("Largest dynamic mesh force")),
        "no title in the figure"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_cloud_of_points_thins_and_fades_with_its_count() {
    use gearsweep::output::plot::{cloud_mark, Mark};
    let Mark::Cloud(few_radius, few_opacity) = cloud_mark(1) else {
        panic!("a cloud")
    };
    let Mark::Cloud(many_radius, many_opacity) = cloud_mark(5000) else {
        panic!("a cloud")
    };
    assert!(few_radius > 2.0 * many_radius && few_opacity == 1.0 && many_opacity < 0.5);
}

#[test]
fn small_multiples_sharing_a_y_axis_share_its_ticks() {
    use gearsweep::output::figure::svg_of;
    // 0–2.6 over three panels at two columns: the bottom panel, shorter by
    // its x labels, took a step of 1 where the others took 0.5.
    let plot = Plot {
        y_range: Some((0.0, 2.6)),
        ..bifurcation_plot(&speed_members(), &context())
    };
    let (svg, _) = svg_of(&plot, Size::TwoColumn).expect("draws");
    let texts = svg_texts(&svg);
    let y_labels: Vec<&String> = texts
        .iter()
        // The y labels (the x labels and the onsets are 4-digit speeds).
        .filter(|t| t.len() < 4 && t.chars().all(|c| c.is_ascii_digit() || c == '.'))
        .collect();
    assert!(!y_labels.is_empty(), "{texts:?}");
    for label in &y_labels {
        let n = y_labels.iter().filter(|l| l == &label).count();
        assert_eq!(n, MODELS.len(), "{label} on every panel: {y_labels:?}");
    }
}

/// Every axis and colour-bar description a figure draws, as drawn
/// ([`typeset`]): the figures' own, every sweep key's (a swept axis), every
/// map's and every start coordinate's (basins).
fn drawn_labels() -> Vec<String> {
    use gearsweep::output::map_plot::drawn_label;
    use gearsweep::output::symbols::*;
    use gearsweep::sweep::keys::{DIM, KEYS, RA};
    use gearsweep::sweep::maps::MapMetric;
    use gearsweep::sweep::starts::Coordinate;
    let own = [
        SPEED_LABEL,
        FREQUENCY_LABEL,
        Q_LABEL,
        SECTION_Q_LABEL,
        RATE_LABEL,
        TAU_LABEL,
        ALPHA_LABEL,
        ORDER_LABEL,
        DB_LABEL,
        LLE_LABEL,
        LDMF_LABEL,
        SHARE_LABEL,
        BACK_SHARE_LABEL,
        BACK_SHARE_MAP_LABEL,
    ];
    let keys = KEYS.iter().chain([&RA, &DIM]).map(|k| k.label.to_string());
    let maps = MapMetric::ALL.iter().map(|&m| drawn_label(m).to_string());
    let starts = Coordinate::ALL.iter().map(|c| c.label());
    own.iter()
        .map(|l| l.to_string())
        .chain(keys)
        .chain(maps)
        .chain(starts)
        .map(|l| typeset(&l))
        .collect()
}

/// The labels are typeset: no ASCII stand-in for a symbol is left (dq/dt,
/// A_e, a letter and a digit as a word, a prime written as an apostrophe),
/// and one quantity has one unit in every figure: q in µm, q̇ in m/s, speed
/// in rpm, angles in °, the LLE per mesh period, shares in %.
#[test]
fn axis_labels_are_typeset_with_one_unit_per_quantity() {
    use gearsweep::output::symbols::{FREQUENCY_LABEL, ORDER_LABEL, SPEED_LABEL};
    let labels = drawn_labels();
    assert!(labels.len() > 50, "{}", labels.len());
    for label in &labels {
        assert!(!label.contains("dq/dt") && !label.contains('_'), "{label}");
        for word in label.split(|c: char| !c.is_alphanumeric()) {
            let b = word.trim_start_matches('Δ').as_bytes();
            let symbol_with_digit =
                b.len() == 2 && b[0].is_ascii_alphabetic() && b[1].is_ascii_digit();
            assert!(!symbol_with_digit, "{label}: {word}");
        }
        if let Some(i) = label.find('\'') {
            // Only in a word (Young's modulus), never after a symbol.
            assert!(label[i + 1..].starts_with('s'), "{label}");
        }
    }
    let unit = |label: &str| {
        let open = label.rfind('(').map_or(label.len(), |i| i + 1);
        label[open..].trim_end_matches(')').to_string()
    };
    let units_of = |what: &dyn Fn(&str) -> bool| {
        let mut units: Vec<String> = labels.iter().filter(|l| what(l)).map(|l| unit(l)).collect();
        units.sort();
        units.dedup();
        units
    };
    assert_eq!(units_of(&|l| l.contains("q\u{307}")), ["m/s"]);
    assert_eq!(units_of(&|l| l.starts_with("DTE q")), ["µm"]);
    assert_eq!(units_of(&|l| l.contains("speed")), ["rpm"]);
    // One speed label: the sweep key's, typeset, is the orbits', branches'
    // and Campbell figures' (src/commands/labels.rs checks they use it).
    for label in labels.iter().filter(|l| l.contains("speed")) {
        assert_eq!(label, SPEED_LABEL);
    }
    // A frequency is in Hz as f, in mesh orders as f / fₘ (the WM frequency
    // density λ is a number).
    assert_eq!(
        units_of(&|l| l.starts_with("frequency")),
        ["Hz", "mesh orders"]
    );
    assert!(FREQUENCY_LABEL.contains("f (Hz)") && ORDER_LABEL.contains("f / fₘ"));
    assert_eq!(units_of(&|l| l.contains("angle")), ["°"]);
    assert_eq!(units_of(&|l| l.contains("LLE")), ["per mesh period"]);
    assert_eq!(
        units_of(&|l| l.contains("share") || l.contains("back contact")),
        ["%", "% of recorded steps"]
    );
    for symbol in ["q\u{307}", "Aₑ", "b₀", "x₁′", "Fₚ / Fₛ", "α", "n (rpm)"] {
        assert!(
            labels.iter().any(|l| l.contains(symbol)),
            "no label draws {symbol}"
        );
    }
}

/// The figures of a run draw the typeset labels as text in their SVG (the
/// text the PNG and PDF are set from): q̇ as q and U+0307, no "dq/dt".
#[test]
fn a_runs_svg_draws_the_typeset_symbols() {
    use gearsweep::output::figure_files::svg_of;
    use gearsweep::output::run_plot::simulation_figures;
    let trajectory = trajectory();
    let points = trajectory.poincare();
    let section = Section {
        points: &points,
        distinct: points.len(),
        what: "test",
    };
    let mut text = String::new();
    for (_, plot) in simulation_figures("test", &trajectory, &section) {
        text.push_str(&svg_of(&plot, Size::Column).expect("draws").0);
    }
    assert!(text.contains("DTE rate q\u{307} (m/s)"));
    assert!(text.contains("dynamic pressure angle α (°)"));
    assert!(text.contains("±b₁"));
    assert!(!text.contains("dq/dt"));
}

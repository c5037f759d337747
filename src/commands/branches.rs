//! What `gearsweep orbits --continue` prints and draws of its branches.

use gearsweep::model::{Config, Variant};
use gearsweep::output::plot::{Mark, Panel, Plot, Series};
use gearsweep::output::series_style::{Dash, Stroke};
use gearsweep::output::sweep_plot::model_colour;
use gearsweep::output::symbols::{SECTION_Q_LABEL, SPEED_LABEL};
use gearsweep::sweep::orbits::{section_dte_um, Branch, CloudColumn, CLOUD_POINTS};

use crate::commands::out::outln;

pub fn print(branches: &[Branch]) {
    outln!("  branches (pseudo-arclength continuation from each orbit found, both ways):");
    for b in branches {
        let speeds = b.points.iter().map(|p| p.speed_rpm);
        let low = speeds.clone().fold(f64::INFINITY, f64::min);
        let high = speeds.fold(f64::NEG_INFINITY, f64::max);
        let stable = b.points.iter().filter(|p| p.stable()).count();
        outln!(
            "    {:<11} period {} {}  {:>4} points over {:.1}–{:.1} rpm ({} stable); stopped: {}",
            b.model,
            b.period,
            if b.direction > 0 { "up  " } else { "down" },
            b.points.len(),
            low,
            high,
            stable,
            b.stopped
        );
        if let Some(origin) = &b.origin {
            outln!("      {origin}");
        }
        for e in &b.events {
            outln!("      {:>11.3} rpm  {}", e.speed_rpm, e.kind);
        }
    }
}

/// Per model, each branch's DTE on the section against the speed: solid
/// where stable, dashed where unstable, with its folds and changes of
/// stability as dots, over the brute-force diagram's Poincaré points
/// (`cloud`, grey) where there is one.
pub fn plot(
    branches: &[Branch],
    cloud: &[CloudColumn],
    configs: &[Config],
    models: &[Variant],
) -> Plot {
    let panels = models
        .iter()
        .map(|&model| {
            let colour = model_colour(model);
            let config = configs.iter().find(|c| c.run.model == model);
            let mut series = Vec::new();
            let points: Vec<(f64, f64)> = cloud
                .iter()
                .filter(|c| c.model == model.name())
                .flat_map(|c| c.dte_um.iter().map(move |&q| (c.speed_rpm, q)))
                .collect();
            if !points.is_empty() {
                series.push(Series {
                    name: format!("brute force: the last {CLOUD_POINTS} Poincaré points"),
                    points,
                    colour: [170, 170, 170],
                    mark: Mark::Dots(0.5),
                });
            }
            let mut events = Vec::new();
            for b in branches.iter().filter(|b| b.model == model.name()) {
                let Some(config) = config else { continue };
                let q: Vec<(f64, f64, bool)> = b
                    .points
                    .iter()
                    .map(|p| {
                        (
                            p.speed_rpm,
                            section_dte_um(config, p.speed_rpm, &p.state),
                            p.stable(),
                        )
                    })
                    .collect();
                // Contiguous runs of one stability, each sharing its end
                // point with the next so the line is unbroken.
                let mut start = 0;
                for i in 1..=q.len() {
                    if i == q.len() || q[i].2 != q[start].2 {
                        let end = i.min(q.len() - 1);
                        series.push(Series {
                            name: String::new(),
                            points: q[start..=end].iter().map(|&(x, y, _)| (x, y)).collect(),
                            colour,
                            mark: Mark::Stroke(Stroke {
                                dash: if q[start].2 {
                                    Dash::Solid
                                } else {
                                    Dash::Dashed
                                },
                                width_pt: 0.9,
                                markers: None,
                                phase: 0.0,
                            }),
                        });
                        start = i;
                    }
                }
                for e in b
                    .events
                    .iter()
                    .filter(|e| !e.kind.starts_with("discontinuity"))
                {
                    let at = q[e.between.0].1 + (q[e.between.1].1 - q[e.between.0].1) * 0.5;
                    events.push((e.speed_rpm, at));
                }
            }
            if let Some(first) = series.iter_mut().find(|s| s.name.is_empty()) {
                first.name = "orbit: stable (solid), unstable (dashed)".to_string();
            }
            if !events.is_empty() {
                series.push(Series {
                    name: "fold, change of stability or grazing".to_string(),
                    points: events,
                    colour: [0, 0, 0],
                    mark: Mark::Dots(2.0),
                });
            }
            Panel {
                caption: format!("{} model", model.name()),
                series,
                ..Panel::default()
            }
        })
        .collect();
    Plot {
        title: "Branches of periodic orbits: the DTE on the Poincaré section".to_string(),
        x_label: SPEED_LABEL.to_string(),
        y_label: SECTION_Q_LABEL.to_string(),
        panels,
        ..Plot::default()
    }
}

/// Where the multipliers figure clamps |μ|: a few points far from stable
/// (or measuring a switch's jump) would flatten the rest.
const MULTIPLIER_CLAMP: f64 = 2.5;

/// Per model, the largest |μ| along each branch against the speed (solid
/// where stable, dashed where unstable; drawn at the clamp where larger),
/// the unit circle's modulus 1, and the located events at |μ| = 1.
pub fn multiplier_plot(branches: &[Branch], models: &[Variant]) -> Plot {
    let panels = models
        .iter()
        .map(|&model| {
            let colour = model_colour(model);
            let mut series = Vec::new();
            let mut located = Vec::new();
            let mut span = (f64::INFINITY, f64::NEG_INFINITY);
            for b in branches.iter().filter(|b| b.model == model.name()) {
                let q: Vec<(f64, f64, bool)> = b
                    .points
                    .iter()
                    .filter(|p| p.smooth)
                    .filter_map(|p| {
                        let f = p.floquet.as_ref()?;
                        Some((p.speed_rpm, f.largest.min(MULTIPLIER_CLAMP), f.stable))
                    })
                    .collect();
                for &(x, _, _) in &q {
                    span = (span.0.min(x), span.1.max(x));
                }
                let mut start = 0;
                for i in 1..=q.len() {
                    if i == q.len() || q[i].2 != q[start].2 {
                        let end = i.min(q.len() - 1);
                        series.push(Series {
                            name: String::new(),
                            points: q[start..=end].iter().map(|&(x, y, _)| (x, y)).collect(),
                            colour,
                            mark: Mark::Stroke(Stroke {
                                dash: if q[start].2 {
                                    Dash::Solid
                                } else {
                                    Dash::Dashed
                                },
                                width_pt: 0.9,
                                markers: None,
                                phase: 0.0,
                            }),
                        });
                        start = i;
                    }
                }
                located.extend(
                    b.events
                        .iter()
                        .filter(|e| e.kind.contains("located") && !e.kind.starts_with("grazing"))
                        .map(|e| (e.speed_rpm, 1.0)),
                );
            }
            if let Some(first) = series.first_mut() {
                first.name = "largest |μ|: stable (solid), unstable (dashed)".to_string();
            }
            if span.0.is_finite() {
                series.insert(
                    0,
                    Series {
                        name: "|μ| = 1".to_string(),
                        points: vec![(span.0, 1.0), (span.1, 1.0)],
                        colour: [110, 110, 110],
                        mark: Mark::Line,
                    },
                );
            }
            if !located.is_empty() {
                series.push(Series {
                    name: "located change of stability".to_string(),
                    points: located,
                    colour: [0, 0, 0],
                    mark: Mark::Dots(2.0),
                });
            }
            Panel {
                caption: format!("{} model", model.name()),
                series,
                ..Panel::default()
            }
        })
        .collect();
    Plot {
        title: format!(
            "Branches of periodic orbits: the largest Floquet multiplier (smooth points; drawn at {MULTIPLIER_CLAMP} where larger)"
        ),
        y_range: Some((0.0, MULTIPLIER_CLAMP * 1.04)),
        x_label: SPEED_LABEL.to_string(),
        y_label: "largest |μ|".to_string(),
        panels,
        ..Plot::default()
    }
}

//! The figures of a sweep over two axes: a map per model and metric
//! (classes with the legend of those present; the LLE per mesh period on a
//! scale centred on 0 with the members classed chaotic outlined; the
//! back-contact share on a log scale from one recorded step up).

use std::path::{Path, PathBuf};

use super::colour::Scale;
use super::figure::{render, FigureStyle, LegendEntry, Swatch};
use super::plot::Heat;
use super::sweep_plot::resolution_text;
use super::OutputError;
use crate::model::Config;
use crate::sweep::maps::{MapMetric, MetricMap};

/// A map of `values` over (xs, ys) as `dir/name.<ext>`.
pub fn heatmap(
    (dir, name, style): (&Path, &str, &FigureStyle),
    title: String,
    labels: (&str, &str),
    axes: (&[f64], &[f64]),
    values: &[f64],
    scale: (Scale, &str),
) -> Result<Vec<PathBuf>, OutputError> {
    let heat = Heat::of_values(title, labels, axes, values, scale);
    render(dir, name, style, &heat)
}

/// Every map as `map_<model>_<metric>`; `conditions` names what the members
/// share, `chaos_lle_per_cycle` the threshold the LLE map's outline shows,
/// `base` the configuration the members start from (the LLE map is drawn
/// per mesh period, each cell's period from its speed and teeth).
pub fn map_plots(
    dir: &Path,
    maps: &[MetricMap],
    (period_limit, chaos_lle_per_cycle): (u32, f64),
    (conditions, style, base): (&str, &FigureStyle, &Config),
) -> Result<Vec<PathBuf>, OutputError> {
    let mut written = Vec::new();
    let resolution = 100.0 / (base.run.steps_per_cycle as f64 * base.run.recorded_cycles as f64);
    for map in maps {
        let (shown, label) = as_drawn(map, base);
        let scale = figure_scale(&shown, period_limit, resolution);
        let label = match scale {
            Scale::Log { .. } => "back-contact share (%, log)".to_string(),
            _ => label.to_string(),
        };
        let mut heat = Heat::of_values(
            format!(
                "{}, {} model, {conditions}",
                capitalised(&label),
                map.model.name()
            ),
            (map.x_axis.label(), map.y_axis.label()),
            (&shown.xs, &shown.ys),
            &shown.values,
            (scale, &label),
        );
        if map.metric == MapMetric::Lle {
            heat.outline = chaotic_outline(maps, map, period_limit, chaos_lle_per_cycle);
        }
        if let Scale::Log { .. } = scale {
            heat.notes.push(LegendEntry {
                label: format!(
                    "0: no back contact (resolution {})",
                    resolution_text(resolution)
                ),
                colour: super::colour::ZERO,
                swatch: Swatch::Fill(1.0),
            });
        }
        let name = format!("map_{}_{}", map.model.name(), map.metric.name());
        written.extend(render(dir, &name, style, &heat)?);
    }
    Ok(written)
}

/// The colour scale of a map as drawn: the LLE diverging about 0 whatever
/// its values (its sign is the point of the map), any other as
/// [`Scale::of`] (which the record's images keep).
fn figure_scale(shown: &MetricMap, period_limit: u32, resolution_percent: f64) -> Scale {
    let finite = || shown.values.iter().copied().filter(|v| v.is_finite());
    match shown.metric {
        MapMetric::Lle => Scale::Symmetric {
            max: finite().fold(0.0, |m: f64, v| m.max(v.abs())).max(1e-12),
        },
        // Shares of 0.01 % beside 0.1 %: a decade per step of colour, from
        // one step of the record (the smallest share but 0) up.
        MapMetric::BackShare => {
            let most = finite().fold(resolution_percent, f64::max);
            Scale::Log {
                lo: 10f64.powf(resolution_percent.log10().floor()),
                hi: 10f64.powf(most.log10().ceil()),
            }
        }
        _ => Scale::of(shown, period_limit),
    }
}

/// The map as drawn: a share in % of the recorded steps (the record keeps
/// 0–1), the LLE per mesh period (the record keeps 1/s: × the cell's mesh
/// period), any other metric as it is; and its label with the unit.
fn as_drawn(map: &MetricMap, base: &Config) -> (MetricMap, &'static str) {
    match map.metric {
        MapMetric::BackShare => (
            MetricMap {
                values: map.values.iter().map(|v| 100.0 * v).collect(),
                ..map.clone()
            },
            drawn_label(map.metric),
        ),
        MapMetric::Lle => {
            let nx = map.xs.len();
            let values = map
                .values
                .iter()
                .enumerate()
                .map(|(i, per_second)| {
                    let at = [(map.x_axis, map.xs[i % nx]), (map.y_axis, map.ys[i / nx])];
                    per_second * mesh_period_at(base, at)
                })
                .collect();
            (
                MetricMap {
                    values,
                    ..map.clone()
                },
                drawn_label(map.metric),
            )
        }
        _ => (map.clone(), drawn_label(map.metric)),
    }
}

/// The colour-bar description of a map of `metric` as drawn (before
/// [`super::symbols::typeset`]): the back-contact share in %, the LLE per
/// mesh period, any other metric the record's label.
pub fn drawn_label(metric: MapMetric) -> &'static str {
    match metric {
        MapMetric::BackShare => super::symbols::BACK_SHARE_MAP_LABEL,
        MapMetric::Lle => super::symbols::LLE_LABEL,
        other => other.label(),
    }
}

/// The mesh period (s) of `base` with the axes' values set.
fn mesh_period_at(base: &Config, at: [(crate::sweep::SweepAxis, f64); 2]) -> f64 {
    use crate::sweep::keys::Setter;
    let mut config = base.clone();
    for (axis, value) in at {
        match axis.key.setter {
            Setter::Real(set) => set(&mut config, value),
            Setter::Count(set) => set(&mut config, value.round() as u32),
            Setter::Word(_) => {}
        }
    }
    crate::model::params::mesh_period_s(&config)
}

/// `text` with its first letter upper case.
fn capitalised(text: &str) -> String {
    let mut chars = text.chars();
    chars
        .next()
        .map(|c| c.to_uppercase().chain(chars).collect())
        .unwrap_or_default()
}

/// The cells of `lle`'s model classed chaotic (LLE above the threshold and
/// not period-n), from its class map.
fn chaotic_outline(
    maps: &[MetricMap],
    lle: &MetricMap,
    period_limit: u32,
    threshold: f64,
) -> Option<(Vec<bool>, String)> {
    let class = maps
        .iter()
        .find(|m| m.model == lle.model && m.metric == MapMetric::Class)?;
    let chaotic = crate::analysis::classify::ResponseClass::Chaotic.code(period_limit) as f64;
    let inside: Vec<bool> = class.values.iter().map(|&c| c == chaotic).collect();
    inside.iter().any(|&c| c).then(|| {
        (
            inside,
            format!("classed chaotic (LLE > {threshold} per mesh period)"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Variant;
    use crate::sweep::SweepAxis;

    /// An LLE map over speed × Ra, in 1/s as the record keeps it.
    fn lle_map(values: Vec<f64>) -> MetricMap {
        MetricMap {
            model: Variant::Improved,
            metric: MapMetric::Lle,
            x_axis: SweepAxis::SPEED,
            y_axis: SweepAxis::RA,
            xs: vec![3000.0, 6000.0],
            ys: vec![0.8],
            values,
        }
    }

    #[test]
    fn the_lle_map_is_drawn_per_mesh_period_on_a_scale_centred_on_zero() {
        let base = Config::default();
        let teeth = base.gear.teeth_1 as f64;
        // 1/s values whose per-mesh-period values are −0.02 and +0.1.
        let period = |rpm: f64| 60.0 / (rpm * teeth);
        let map = lle_map(vec![-0.02 / period(3000.0), 0.1 / period(6000.0)]);
        let (shown, label) = as_drawn(&map, &base);
        assert!((shown.values[0] + 0.02).abs() < 1e-12, "{:?}", shown.values);
        assert!((shown.values[1] - 0.1).abs() < 1e-12, "{:?}", shown.values);
        assert!(label.contains("per mesh period"), "{label}");
        // Lopsided values (−0.02 against 0.1) still centre the scale on 0.
        assert_eq!(
            figure_scale(&shown, 32, 0.01),
            Scale::Symmetric { max: 0.1 }
        );
    }
}

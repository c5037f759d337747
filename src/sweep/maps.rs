//! 2D maps of per-member metrics over the two swept axes of a grid
//! (docs/MODEL.md, "Analyses of a sweep"; the layout in docs/OUTPUT.md): one
//! map per model and metric, values row-major with rows along the second axis
//! (the layout of foxglove.Grid). Holds one small row of numbers per member,
//! not its record.

use super::grid::{Grid, SweepAxis};
use super::records::MemberMetrics;
use super::MemberSpec;
use crate::model::Variant;

/// What a map colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapMetric {
    /// Response class code (ResponseClass::code).
    Class,
    /// Largest Lyapunov exponent, 1/s.
    Lle,
    Ldmf,
    BackShare,
    DtePp,
    AlphaPp,
    /// The common mode max(|x1 + x2|, |y1 + y2|), µm: where the symmetry
    /// broke.
    CommonMode,
}

/// Metrics a map row holds.
pub const METRICS: usize = MapMetric::ALL.len();

impl MapMetric {
    pub const ALL: [MapMetric; 7] = [
        MapMetric::Class,
        MapMetric::Lle,
        MapMetric::Ldmf,
        MapMetric::BackShare,
        MapMetric::DtePp,
        MapMetric::AlphaPp,
        MapMetric::CommonMode,
    ];

    /// Name in topics and file names.
    pub fn name(self) -> &'static str {
        match self {
            MapMetric::Class => "class",
            MapMetric::Lle => "lle",
            MapMetric::Ldmf => "ldmf",
            MapMetric::BackShare => "back_share",
            MapMetric::DtePp => "dte_pp",
            MapMetric::AlphaPp => "alpha_pp",
            MapMetric::CommonMode => "common_mode",
        }
    }

    /// Colour-bar label with the unit.
    pub fn label(self) -> &'static str {
        match self {
            MapMetric::Class => "response class",
            MapMetric::Lle => "largest Lyapunov exponent (1/s)",
            MapMetric::Ldmf => "LDMF = max Fp / Fs",
            MapMetric::BackShare => "back-contact share",
            MapMetric::DtePp => "DTE peak-to-peak (µm)",
            MapMetric::AlphaPp => "pressure angle peak-to-peak (°)",
            MapMetric::CommonMode => "common mode max |x1 + x2|, |y1 + y2| (µm)",
        }
    }

    fn index(self) -> usize {
        MapMetric::ALL
            .iter()
            .position(|m| *m == self)
            .expect("invariant: ALL lists every metric")
    }
}

/// One metric over the two axes for one model.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricMap {
    pub model: Variant,
    pub metric: MapMetric,
    pub x_axis: SweepAxis,
    pub y_axis: SweepAxis,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// values[iy * xs.len() + ix]; NaN where a member has no value.
    pub values: Vec<f64>,
}

impl MetricMap {
    pub fn at(&self, ix: usize, iy: usize) -> f64 {
        self.values[iy * self.xs.len() + ix]
    }
}

/// Collects the metrics of a grid that sweeps exactly two axes.
pub struct MapCollector {
    grid: Grid,
    x_axis: SweepAxis,
    y_axis: SweepAxis,
    period_limit: u32,
    /// Per model: per cell, the metrics in MapMetric::ALL order.
    cells: Vec<Vec<[f64; METRICS]>>,
}

impl MapCollector {
    /// None unless `grid` sweeps exactly two axes.
    pub fn new(grid: &Grid, period_limit: u32) -> Option<MapCollector> {
        let [x_axis, y_axis] = grid.swept_axes()[..] else {
            return None;
        };
        let cells = grid.values(x_axis).len() * grid.values(y_axis).len();
        Some(MapCollector {
            grid: grid.clone(),
            x_axis,
            y_axis,
            period_limit,
            cells: vec![vec![[f64::NAN; METRICS]; cells]; grid.models.len()],
        })
    }

    pub fn add(&mut self, spec: &MemberSpec, metrics: &MemberMetrics) {
        let row = [
            metrics.class.code(self.period_limit) as f64,
            metrics.lle_per_second,
            metrics.ldmf,
            metrics.back_share,
            metrics.dte_pp_um,
            metrics.alpha_pp_deg,
            metrics.common_mode_um,
        ];
        self.add_row(spec.index, row);
    }

    /// Member `index`'s values in MapMetric::ALL order (as read back from a file).
    pub fn add_row(&mut self, index: u64, row: [f64; METRICS]) {
        let nx = self.grid.values(self.x_axis).len();
        let ix = self.grid.position(index, self.x_axis);
        let iy = self.grid.position(index, self.y_axis);
        let model = self.grid.model_position(index);
        self.cells[model][iy * nx + ix] = row;
    }

    /// Every map with at least one value (the LLE only with `--lyapunov`;
    /// the common mode only where some member left the symmetric subspace,
    /// by any amount: a map of zeros says nothing).
    pub fn maps(&self) -> Vec<MetricMap> {
        let mut maps = Vec::new();
        for (m, cells) in self.cells.iter().enumerate() {
            for metric in MapMetric::ALL {
                let values: Vec<f64> = cells.iter().map(|c| c[metric.index()]).collect();
                let empty = match metric {
                    MapMetric::CommonMode => !values.iter().any(|v| *v > 0.0),
                    _ => values.iter().all(|v| v.is_nan()),
                };
                if empty {
                    continue;
                }
                maps.push(MetricMap {
                    model: self.grid.models[m],
                    metric,
                    x_axis: self.x_axis,
                    y_axis: self.y_axis,
                    xs: self.grid.values(self.x_axis).to_vec(),
                    ys: self.grid.values(self.y_axis).to_vec(),
                    values,
                });
            }
        }
        maps
    }
}

impl super::Sink for MapCollector {
    fn accept(&mut self, members: &[super::Analysed]) -> Result<(), super::SweepError> {
        for member in members {
            self.add(&member.record.spec, &member.analysis.metrics);
        }
        Ok(())
    }
}

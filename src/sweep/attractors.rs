//! The attractors of each parameter point of an initial-state ensemble
//! (`--initial`, `--initial-grid`) and of continuation branches: the members
//! of one point (its starts) grouped by response class and Poincaré set, the
//! fraction of starts reaching each group (its basin fraction), and each
//! start's group (the basin image over a regular grid of starts).
//!
//! Two members reach the same attractor when (docs/MODEL.md, "Attractors and
//! basins"):
//! - both diverged; or
//! - both are period-n with the same n and their Poincaré sets lie within
//!   [`PERIODIC_TOLERANCE`] of each other (Hausdorff distance, q and q′ each
//!   divided by the first member's recorded range of q and q′); or
//! - both are of the same non-periodic class (chaotic, quasi-periodic,
//!   aperiodic) and the means and standard deviations of their Poincaré q and
//!   q′ agree within [`CLOUD_TOLERANCE`] of that range.
//!
//! Members are grouped greedily in start order against each group's first
//! member. The sink holds, per parameter point, only its groups (one
//! Poincaré set each) and one group number per start.

use std::collections::BTreeMap;

use super::check::hausdorff;
use super::grid::{Grid, MAX_AXES};
use super::records::class_label;
use super::{Analysed, MemberRecord, Sink, SweepError};
use crate::analysis::classify::ResponseClass;
use crate::model::Variant;

/// Periodic Poincaré sets closer than this fraction of the recorded range are
/// one attractor (10 × the default `run.poincare_tolerance`, which decides
/// distinct points within one member).
pub const PERIODIC_TOLERANCE: f64 = 1e-2;
/// Non-periodic clouds whose means and spreads agree within this fraction of
/// the recorded range are one attractor.
pub const CLOUD_TOLERANCE: f64 = 0.1;

/// Attractors kept per parameter point at most: starts reaching a further one
/// are counted as "unplaced" (so a point's memory and grouping time stay
/// bounded whatever the number of starts).
pub const MAX_ATTRACTORS_PER_POINT: usize = 64;

/// `basin` value of a start that reached no kept attractor.
pub const UNPLACED: u16 = u16::MAX - 1;

/// One attractor of a parameter point.
#[derive(Clone, Debug, PartialEq)]
pub struct Attractor {
    pub class: ResponseClass,
    /// Whether it lies on the symmetric subspace (`MemberMetrics::symmetric`):
    /// a symmetric and an asymmetric orbit of one class are two attractors.
    pub symmetric: bool,
    /// Starts that reached it.
    pub starts: u32,
    /// The grid index of the first member that reached it.
    pub first_member: u64,
    /// That member's Poincaré points (q µm, q′ m/s).
    pub poincare: Vec<(f64, f64)>,
    /// Its distinct points (within `PERIODIC_TOLERANCE` / 10 of the range):
    /// what periodic members are compared by.
    distinct: Vec<(f64, f64)>,
    /// Its recorded range of q (µm) and q′ (m/s): the grouping's scale.
    scale: (f64, f64),
    /// Mean and standard deviation of q and q′ over its Poincaré points.
    moments: [f64; 4],
}

impl Attractor {
    fn of(record: &MemberRecord, (class, symmetric): (ResponseClass, bool)) -> Attractor {
        let scale = (
            record.dte_pp_um().max(1e-12),
            (record.dte_rate_max_m_per_s - record.dte_rate_min_m_per_s).max(1e-12),
        );
        Attractor {
            class,
            symmetric,
            starts: 1,
            first_member: record.spec.index,
            poincare: record.poincare.clone(),
            distinct: representatives(&record.poincare, scale),
            scale,
            moments: moments(&record.poincare),
        }
    }

    /// The attractor a file records as reached by `starts` starts, the first
    /// of them `record` (read back): its points and grouping scale are that
    /// member's, as when the sweep found it.
    pub fn recorded(record: &MemberRecord, class: (ResponseClass, bool), starts: u32) -> Attractor {
        Attractor {
            starts,
            ..Attractor::of(record, class)
        }
    }

    /// Its class as reports name it ([`class_label`]).
    pub fn label(&self) -> String {
        class_label(self.class, self.symmetric)
    }

    /// Whether `record` (of `class`, symmetric or not) reaches this attractor.
    fn holds(&self, record: &MemberRecord, (class, symmetric): (ResponseClass, bool)) -> bool {
        if class != self.class || symmetric != self.symmetric {
            return false;
        }
        let distinct = match class {
            ResponseClass::Periodic(_) => representatives(&record.poincare, self.scale),
            _ => Vec::new(),
        };
        self.same(class, &distinct, &moments(&record.poincare))
    }

    /// Whether `other` (e.g. the same point on the other continuation
    /// branch) is this attractor, by the grouping rule with this one's scale.
    pub fn matches(&self, other: &Attractor) -> bool {
        self.symmetric == other.symmetric && self.same(other.class, &other.distinct, &other.moments)
    }

    /// `distinct`: the other set's distinct points (periodic classes).
    fn same(&self, class: ResponseClass, distinct: &[(f64, f64)], m: &[f64; 4]) -> bool {
        if class != self.class {
            return false;
        }
        match class {
            ResponseClass::Diverged | ResponseClass::Unknown => true,
            ResponseClass::Periodic(_) => {
                hausdorff(&self.distinct, distinct, self.scale) <= PERIODIC_TOLERANCE
            }
            _ => {
                let scales = [self.scale.0, self.scale.1, self.scale.0, self.scale.1];
                (0..4).all(|i| (m[i] - self.moments[i]).abs() <= CLOUD_TOLERANCE * scales[i])
            }
        }
    }
}

/// The points of `points` that differ from every earlier kept one by more
/// than a tenth of `PERIODIC_TOLERANCE` of `scale` (the Hausdorff distance
/// of two sets equals that of their representatives within this margin).
fn representatives(points: &[(f64, f64)], scale: (f64, f64)) -> Vec<(f64, f64)> {
    let margin = PERIODIC_TOLERANCE / 10.0;
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for &(q, v) in points {
        let near = kept.iter().any(|&(kq, kv)| {
            (q - kq).abs() <= margin * scale.0 && (v - kv).abs() <= margin * scale.1
        });
        if !near {
            kept.push((q, v));
        }
    }
    kept
}

/// [mean q, mean q′, std q, std q′].
fn moments(points: &[(f64, f64)]) -> [f64; 4] {
    let n = points.len().max(1) as f64;
    let (mq, mv) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (vq, vv) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mq).powi(2) / n, b + (p.1 - mv).powi(2) / n)
    });
    [mq, mv, vq.sqrt(), vv.sqrt()]
}

/// The attractors of one parameter point (one model, branch and set of axis
/// values) over its starts.
#[derive(Clone, Debug, PartialEq)]
pub struct PointAttractors {
    pub model: Variant,
    /// The point's grid index divided by its starts ([`Grid::point_of`]).
    pub point: u64,
    /// Its values on the grid's axes.
    pub coords: [f64; MAX_AXES],
    pub branch: u32,
    /// Starts that arrived (all of them unless the run was a shard or cut).
    pub starts: u32,
    /// In order of first appearance, at most [`MAX_ATTRACTORS_PER_POINT`].
    pub attractors: Vec<Attractor>,
    /// Starts that reached none of `attractors` once the point held its most.
    pub unplaced: u32,
    /// Per start (in start order), the attractor it reached (its position in
    /// `attractors`); [`UNPLACED`], or u16::MAX for a start that did not
    /// arrive.
    pub basin: Vec<u16>,
}

impl PointAttractors {
    /// Fraction of the arrived starts reaching attractor `a`.
    pub fn fraction(&self, a: usize) -> f64 {
        self.attractors[a].starts as f64 / self.starts.max(1) as f64
    }

    /// Starts whose class satisfies `wanted`.
    pub fn starts_of(&self, wanted: impl Fn(ResponseClass) -> bool) -> u32 {
        self.attractors
            .iter()
            .filter(|a| wanted(a.class))
            .map(|a| a.starts)
            .sum()
    }

    /// "period-1 5/8, chaotic 3/8".
    pub fn summary(&self) -> String {
        // Periodic first by period, then the other classes.
        let order = |c: ResponseClass| match c {
            ResponseClass::Periodic(n) => (0, n),
            ResponseClass::QuasiPeriodic => (1, 0),
            ResponseClass::Chaotic => (2, 0),
            ResponseClass::Aperiodic => (3, 0),
            ResponseClass::Unresolved => (3, 1),
            ResponseClass::Diverged => (4, 0),
            ResponseClass::Unknown => (5, 0),
        };
        // (class order, asymmetric) → (label, starts, groups).
        let mut by_class: BTreeMap<ClassOrder, (String, u32, u32)> = BTreeMap::new();
        for a in &self.attractors {
            let entry = by_class
                .entry((order(a.class), !a.symmetric))
                .or_insert_with(|| (a.label(), 0, 0));
            entry.1 += a.starts;
            entry.2 += 1;
        }
        by_class
            .into_values()
            .map(|(class, starts, groups)| {
                let groups = if groups > 1 {
                    format!(" ({groups} attractors)")
                } else {
                    String::new()
                };
                format!("{class} {starts}/{}{groups}", self.starts)
            })
            .chain((self.unplaced > 0).then(|| {
                format!(
                    "{}/{} in further attractors (beyond {MAX_ATTRACTORS_PER_POINT})",
                    self.unplaced, self.starts
                )
            }))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Groups every arriving member into the attractors of its parameter point,
/// in start order whatever the order of arrival: a start that arrives before
/// an earlier one of its point (the members kept from a resumed file before
/// those run now, shards merged in any order) waits until the earlier ones
/// are placed, or until [`AttractorSink::into_points`]. So a point's groups
/// are the same for a fresh, resumed, sharded or merged sweep.
#[derive(Clone, Debug)]
pub struct AttractorSink {
    starts_per_point: u64,
    points: BTreeMap<u64, PointAttractors>,
    /// Per point, the next start to place and the later starts waiting.
    waiting: BTreeMap<u64, Waiting>,
}

/// A point's next start to place, and the later starts that arrived first
/// (by start, with their class).
/// Where a class sorts in a summary: its order, then symmetric first.
type ClassOrder = ((u8, u32), bool);

type Waiting = (u32, BTreeMap<u32, (MemberRecord, (ResponseClass, bool))>);

impl AttractorSink {
    pub fn new(grid: &Grid) -> AttractorSink {
        AttractorSink {
            starts_per_point: grid.starts_per_point(),
            points: BTreeMap::new(),
            waiting: BTreeMap::new(),
        }
    }

    /// Every point in grid order, each start that still waited placed in
    /// start order.
    pub fn into_points(mut self) -> Vec<PointAttractors> {
        let waiting = std::mem::take(&mut self.waiting);
        for (_, (_, later)) in waiting {
            for (_, (record, class)) in later {
                self.place(&record, class);
            }
        }
        self.points.into_values().collect()
    }

    /// Places `record` now if every earlier start of its point is placed,
    /// then the waiting starts that follow it.
    fn arrive(&mut self, record: &MemberRecord, class: (ResponseClass, bool)) {
        let spec = &record.spec;
        let point = spec.index / self.starts_per_point;
        let (next, later) = self.waiting.entry(point).or_default();
        if spec.start != *next {
            let mut kept = record.clone();
            kept.series = Vec::new();
            kept.final_state = None;
            later.insert(spec.start, (kept, class));
            return;
        }
        *next += 1;
        let mut ready = Vec::new();
        while let Some(entry) = later.remove(next) {
            ready.push(entry);
            *next += 1;
        }
        if later.is_empty() && u64::from(*next) == self.starts_per_point {
            self.waiting.remove(&point);
        }
        self.place(record, class);
        for (record, class) in ready {
            self.place(&record, class);
        }
    }

    /// Groups `record` into its point's attractors (greedily, against each
    /// group's first member).
    fn place(&mut self, record: &MemberRecord, class: (ResponseClass, bool)) {
        let spec = &record.spec;
        let point = spec.index / self.starts_per_point;
        let starts = self.starts_per_point as usize;
        let entry = self.points.entry(point).or_insert_with(|| PointAttractors {
            model: spec.model,
            point,
            coords: spec.coords,
            branch: spec.branch,
            starts: 0,
            attractors: Vec::new(),
            unplaced: 0,
            basin: vec![u16::MAX; starts],
        });
        let found = entry.attractors.iter().position(|a| a.holds(record, class));
        let which = match found {
            Some(a) => {
                entry.attractors[a].starts += 1;
                a as u16
            }
            None if entry.attractors.len() < MAX_ATTRACTORS_PER_POINT => {
                entry.attractors.push(Attractor::of(record, class));
                (entry.attractors.len() - 1) as u16
            }
            None => {
                entry.unplaced += 1;
                UNPLACED
            }
        };
        entry.basin[spec.start as usize] = which;
        entry.starts += 1;
    }
}

impl Sink for AttractorSink {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for Analysed { record, analysis } in members {
            self.arrive(record, (analysis.metrics.class, analysis.metrics.symmetric));
        }
        Ok(())
    }
}

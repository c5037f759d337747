//! A sweep file read back as the inputs of its figures (docs/OUTPUT.md,
//! `gearsweep plot`): the sweep it names (configuration, grid, plan, from
//! the `sweep` metadata and `config.toml`), the points of the plots along
//! one axis (`/sweep/member`, `/sweep/poincare`, `/sweep/spectrum`), the 2D
//! maps (`/map/<model>/<metric>/grid`, the f64 values as drawn) and the
//! attractors of an ensemble or continuation (`/sweep/attractors`, each
//! attractor's first member from its records). Nothing is integrated.

use std::collections::BTreeMap;
use std::path::Path;

use prost::Message;

use super::foxglove::Grid as GridMessage;
use super::reader::read_verified;
use super::schema::{MemberPoincare, MemberSpectrum, MemberSummary, PointAttractorSet};
use super::sweep_file::{member_spec, sweep_parts_of, sweep_records_of};
use super::sweep_plot::SweepPoint;
use super::OutputError;
use crate::model::{ModelError, Variant};
use crate::sweep::attractors::{Attractor, PointAttractors, UNPLACED};
use crate::sweep::grid::MAX_AXES;
use crate::sweep::maps::{MapMetric, MetricMap};
use crate::sweep::records::parse_class_label;
use crate::sweep::{MemberRecord, Sweep, SweepOptions};

/// What the figures of a recorded sweep are drawn from.
pub struct RecordedSweep {
    /// The sweep the file names (its whole grid; the file may hold a part).
    pub sweep: Sweep,
    /// Along one axis without ensembles or continuation: every member the
    /// file holds, in grid order.
    pub points: Vec<SweepPoint>,
    /// Over two axes: every map the file holds.
    pub maps: Vec<MetricMap>,
    /// Ensembles and continuation: the attractors of every parameter point,
    /// in the order of the record.
    pub attractors: Option<Vec<PointAttractors>>,
}

/// The messages of a sweep file the figures need, decoded.
#[derive(Default)]
struct Messages {
    summaries: BTreeMap<u64, MemberSummary>,
    poincare: BTreeMap<u64, Vec<f64>>,
    spectra: BTreeMap<u64, MemberSpectrum>,
    grids: Vec<(String, GridMessage)>,
    attractor_sets: Vec<PointAttractorSet>,
}

/// Reads the sweep file at `path` (verified: [`read_verified`]) into the
/// inputs of its figures; an error names the file where it is not a
/// finished sweep file or its records do not decode.
pub fn read_recorded_sweep(path: &Path) -> Result<RecordedSweep, OutputError> {
    let bytes = read_verified(path)?;
    let parts = sweep_parts_of(&bytes, path)?;
    let (grid, base) = parts.identity.grid()?;
    let options = SweepOptions {
        poincare_k: parts.identity.poincare_k,
        lyapunov: parts.identity.lyapunov,
        ..SweepOptions::default()
    };
    let sweep =
        Sweep::new(grid, base, &options).map_err(|e| OutputError::Grid(ModelError::from(e)))?;
    let messages = decode_messages(&bytes, path)?;
    let per_point = sweep.grid.starts.is_ensemble() || sweep.grid.branches.slot().is_some();
    let points = match sweep.one_axis() {
        Some(axis) if !per_point => sweep_points(&messages, |spec| axis.value(spec)),
        _ => Vec::new(),
    };
    let maps = maps_of(&sweep, &messages.grids);
    let attractors = match per_point {
        true => {
            let (records, _) = sweep_records_of(&bytes, path)?;
            Some(attractors_of(&messages.attractor_sets, &records))
        }
        false => None,
    };
    Ok(RecordedSweep {
        sweep,
        points,
        maps,
        attractors,
    })
}

fn decode<M: Message + Default>(topic: &'static str, data: &[u8]) -> Result<M, OutputError> {
    M::decode(data).map_err(|error| OutputError::Undecodable { topic, error })
}

fn decode_messages(bytes: &[u8], path: &Path) -> Result<Messages, OutputError> {
    let mut found = Messages::default();
    let stream = mcap::MessageStream::new(bytes).map_err(|error| OutputError::NotMcap {
        path: path.to_path_buf(),
        error,
    })?;
    for message in stream {
        let message = message.map_err(|error| OutputError::Damaged {
            path: path.to_path_buf(),
            error,
        })?;
        let data = &message.data[..];
        match message.channel.topic.as_str() {
            "/sweep/member" => {
                let m: MemberSummary = decode("/sweep/member", data)?;
                found.summaries.insert(m.index, m);
            }
            "/sweep/poincare" => {
                let m: MemberPoincare = decode("/sweep/poincare", data)?;
                found.poincare.insert(m.index, m.dte_um);
            }
            "/sweep/spectrum" => {
                let m: MemberSpectrum = decode("/sweep/spectrum", data)?;
                found.spectra.insert(m.index, m);
            }
            "/sweep/attractors" => found
                .attractor_sets
                .push(decode("/sweep/attractors", data)?),
            topic if topic.starts_with("/map/") && topic.ends_with("/grid") => found
                .grids
                .push((topic.to_string(), decode("/map/*/grid", data)?)),
            _ => {}
        }
    }
    Ok(found)
}

/// The members of a one-axis sweep in grid order, at `x` of their spec.
fn sweep_points(
    messages: &Messages,
    x: impl Fn(&crate::sweep::MemberSpec) -> f64,
) -> Vec<SweepPoint> {
    messages
        .summaries
        .values()
        .filter_map(|summary| {
            let spec = member_spec(summary)?;
            let poincare_q = messages.poincare.get(&summary.index).cloned();
            let spectrum = messages.spectra.get(&summary.index);
            SweepPoint::recorded(summary, poincare_q.unwrap_or_default(), spectrum, x(&spec))
        })
        .collect()
}

/// The maps of `/map/<model>/<metric>/grid` over the sweep's two axes (none
/// unless it sweeps exactly two); a grid of an unknown model or metric, or
/// of another size, is left out.
fn maps_of(sweep: &Sweep, grids: &[(String, GridMessage)]) -> Vec<MetricMap> {
    let [x_axis, y_axis] = sweep.grid.swept_axes()[..] else {
        return Vec::new();
    };
    let (xs, ys) = (sweep.grid.values(x_axis), sweep.grid.values(y_axis));
    let mut maps = Vec::new();
    for (topic, message) in grids {
        let mut names = topic.split('/').skip(2);
        let (Some(model), Some(metric)) = (names.next(), names.next()) else {
            continue;
        };
        let model = Variant::from_name(model);
        let metric = MapMetric::ALL.into_iter().find(|m| m.name() == metric);
        let values: Vec<f64> = message
            .data
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("invariant: chunks of 8")))
            .collect();
        if let (Some(model), Some(metric), true) =
            (model, metric, values.len() == xs.len() * ys.len())
        {
            maps.push(MetricMap {
                model,
                metric,
                x_axis,
                y_axis,
                xs: xs.to_vec(),
                ys: ys.to_vec(),
                values,
            });
        }
    }
    maps
}

/// The attractors of every recorded parameter point, each rebuilt from its
/// first member's record; a point of an unknown model or class, or whose
/// first member the file lacks, is left out.
fn attractors_of(sets: &[PointAttractorSet], records: &[MemberRecord]) -> Vec<PointAttractors> {
    let by_index: BTreeMap<u64, &MemberRecord> =
        records.iter().map(|r| (r.spec.index, r)).collect();
    sets.iter()
        .filter_map(|set| point_attractors(set, &by_index))
        .collect()
}

fn point_attractors(
    set: &PointAttractorSet,
    records: &BTreeMap<u64, &MemberRecord>,
) -> Option<PointAttractors> {
    let mut coords = [0.0; MAX_AXES];
    for (c, v) in coords.iter_mut().zip(&set.axis_values) {
        *c = *v;
    }
    let attractors = set
        .classes
        .iter()
        .zip(&set.start_counts)
        .zip(&set.first_members)
        .map(|((class, &starts), first)| {
            let class = parse_class_label(class)?;
            Some(Attractor::recorded(records.get(first)?, class, starts))
        })
        .collect::<Option<Vec<Attractor>>>()?;
    // The record widens each start's u16 to u32; nothing else is written.
    let basin: Vec<u16> = set
        .basin
        .iter()
        .map(|&b| b.min(u16::MAX as u32) as u16)
        .collect();
    Some(PointAttractors {
        model: Variant::from_name(&set.model)?,
        point: set.point,
        coords,
        branch: set.branch,
        starts: set.starts,
        attractors,
        unplaced: basin.iter().filter(|&&b| b == UNPLACED).count() as u32,
        basin,
    })
}

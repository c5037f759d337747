//! Sweep files read back: the member records (`/sweep/member` with its
//! `/sweep/poincare`) in grid order, the configuration, the spec a summary
//! describes and the map values of a summary.

use std::path::Path;

use super::schema::{MemberPoincare, MemberSummary};
use super::sweep_file::{damaged, not_mcap};
use super::OutputError;
use crate::model::Config;
use crate::sweep::{MemberRecord, MemberSpec};

/// A sweep file read back.
pub struct SweepFile {
    /// Member records in grid order; LDMF is kept as max F_p with F_s = 1.
    pub records: Vec<MemberRecord>,
    /// (steps per cycle, recorded cycles) of the run.
    pub plan: (u32, u32),
    /// The resolved configuration (the `config.toml` attachment).
    pub config: Option<Config>,
}

/// Reads `/sweep/member` with its `/sweep/poincare` and the configuration.
pub fn read_sweep_file(path: &Path) -> Result<SweepFile, OutputError> {
    let bytes = super::reader::read_verified(path)?;
    sweep_file_of(&bytes, path)
}

/// [`read_sweep_file`] of `bytes` already read (and verified) from `path`.
pub fn sweep_file_of(bytes: &[u8], path: &Path) -> Result<SweepFile, OutputError> {
    let mut config = None;
    for record in mcap::read::LinearReader::new(bytes).map_err(not_mcap(path))? {
        // The reader repeats its error at a damaged record: stop there.
        if let mcap::records::Record::Attachment { header, data, .. } =
            record.map_err(damaged(path))?
        {
            if header.name == "config.toml" {
                config = std::str::from_utf8(&data)
                    .ok()
                    .and_then(|text| Config::from_toml(text).ok());
            }
        }
    }
    let (records, plan) = sweep_records_of(bytes, path)?;
    Ok(SweepFile {
        records,
        plan,
        config,
    })
}

/// The spec of the member a `/sweep/member` summary describes; None for a
/// model this build does not know.
pub fn member_spec(m: &MemberSummary) -> Option<MemberSpec> {
    let model = crate::model::Variant::from_name(&m.model)?;
    let mut coords = [0.0; crate::sweep::grid::MAX_AXES];
    for (c, v) in coords.iter_mut().zip(&m.axis_values) {
        *c = *v;
    }
    Some(MemberSpec {
        index: m.index,
        model,
        speed_rpm: m.speed_rpm,
        ra_um: m.ra_um,
        dim: m.dim,
        coords,
        start: m.start,
        branch: m.branch,
    })
}

/// Member records read back from a sweep file (`/sweep/member` with its
/// `/sweep/poincare`), in grid order, with the file's (steps per cycle, recorded
/// cycles). LDMF is kept as max F_p with F_s = 1.
pub fn read_sweep_records(path: &Path) -> Result<(Vec<MemberRecord>, (u32, u32)), OutputError> {
    let bytes = super::reader::read_verified(path)?;
    sweep_records_of(&bytes, path)
}

/// [`read_sweep_records`] of `bytes` already read (and verified) from `path`.
#[allow(clippy::type_complexity)]
pub fn sweep_records_of(
    bytes: &[u8],
    path: &Path,
) -> Result<(Vec<MemberRecord>, (u32, u32)), OutputError> {
    use prost::Message;
    use std::collections::BTreeMap;

    let mut summaries: BTreeMap<u64, MemberSummary> = BTreeMap::new();
    let mut points: BTreeMap<u64, MemberPoincare> = BTreeMap::new();
    let stream = mcap::MessageStream::new(bytes).map_err(not_mcap(path))?;
    for message in stream {
        let message = message.map_err(damaged(path))?;
        match message.channel.topic.as_str() {
            "/sweep/member" => {
                let m = MemberSummary::decode(&message.data[..]).map_err(|error| {
                    OutputError::Undecodable {
                        topic: "/sweep/member",
                        error,
                    }
                })?;
                summaries.insert(m.index, m);
            }
            "/sweep/poincare" => {
                let m = MemberPoincare::decode(&message.data[..]).map_err(|error| {
                    OutputError::Undecodable {
                        topic: "/sweep/poincare",
                        error,
                    }
                })?;
                points.insert(m.index, m);
            }
            _ => {}
        }
    }
    let plan = summaries
        .values()
        .next()
        .map(|m| (m.steps_per_cycle, m.recorded_cycles))
        .unwrap_or((128, 300));
    let records: Result<Vec<MemberRecord>, OutputError> = summaries
        .into_values()
        .map(|m| {
            super::kept::recorded_record(&m, points.get(&m.index), false).ok_or_else(|| {
                OutputError::UnknownMemberModel {
                    model: m.model.clone(),
                }
            })
        })
        .collect();
    Ok((records?, plan))
}

/// The per-member map values of a `/sweep/member` summary, in MapMetric::ALL order.
pub fn summary_map_row(m: &MemberSummary) -> [f64; crate::sweep::maps::METRICS] {
    [
        m.class_code as f64,
        if m.lyapunov_computed {
            m.lyapunov_per_second
        } else {
            f64::NAN
        },
        m.ldmf,
        m.back_share,
        m.dte_pp_um,
        m.alpha_pp_deg,
        m.common_x_max_um.max(m.common_y_max_um),
    ]
}

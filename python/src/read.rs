//! `read(path)`: a gearsweep MCAP file through the verified reader
//! (`output::reader::read_verified`: CRCs, bounds, the summary section),
//! decoded with the library's own message types into the dicts a live
//! `simulate()` or `sweep()` returns. A sweep file's grid comes from its
//! `sweep` metadata (`sweep_parts_of`), its members from `/sweep/member`,
//! `/sweep/poincare` and `/sweep/spectrum`.

use std::collections::BTreeMap;
use std::path::Path;

use prost::Message;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use gearsweep::output::reader::read_verified;
use gearsweep::output::schema::{
    CheckResult, DteSpectrum, GearState, MemberPoincare, MemberSpectrum, MemberSummary,
    PointAttractorSet, RunSummary,
};
use gearsweep::output::sweep_file::{sweep_parts_of, Status};

use crate::columns::MemberRow;
use crate::{raise, setup::Failure, GearsweepError};

fn undecodable(topic: &str, error: prost::DecodeError) -> PyErr {
    GearsweepError::new_err(format!("cannot decode a {topic} message: {error}"))
}

fn decode<M: Message + Default>(topic: &str, data: &[u8]) -> PyResult<M> {
    M::decode(data).map_err(|e| undecodable(topic, e))
}

/// One simulate run of a file (a file of `gearsweep paper` holds several,
/// each under `/<label>/`).
#[derive(Default)]
struct Run {
    states: Vec<GearState>,
    summary: Option<RunSummary>,
    spectrum: Option<DteSpectrum>,
}

pub fn read<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
    let file = Path::new(path);
    let bytes = py
        .detach(|| read_verified(file))
        .map_err(|e| raise(Failure::Input(e.to_string())))?;
    let damaged = |e: mcap::McapError| raise(Failure::Input(format!("{path} is damaged: {e}")));
    let (attachments, provenance) = attachments_and_provenance(&bytes, path)?;
    let mut summaries: BTreeMap<u64, MemberSummary> = BTreeMap::new();
    let mut points: BTreeMap<u64, MemberPoincare> = BTreeMap::new();
    let mut spectra: BTreeMap<u64, MemberSpectrum> = BTreeMap::new();
    let mut checks: Vec<CheckResult> = Vec::new();
    let mut attractors: Vec<PointAttractorSet> = Vec::new();
    let mut notices: Vec<String> = Vec::new();
    let mut runs: BTreeMap<String, Run> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).map_err(damaged)? {
        let message = message.map_err(damaged)?;
        let topic = message.channel.topic.as_str();
        let data = &message.data[..];
        match topic {
            "/sweep/member" => {
                let m: MemberSummary = decode(topic, data)?;
                summaries.insert(m.index, m);
            }
            "/sweep/poincare" => {
                let m: MemberPoincare = decode(topic, data)?;
                points.insert(m.index, m);
            }
            "/sweep/spectrum" => {
                let m: MemberSpectrum = decode(topic, data)?;
                spectra.insert(m.index, m);
            }
            "/sweep/check" => checks.push(decode(topic, data)?),
            "/sweep/attractors" => attractors.push(decode(topic, data)?),
            "/log" => {
                let log: gearsweep::output::foxglove::Log = decode(topic, data)?;
                notices.push(log.message);
            }
            _ => {
                for (suffix, kind) in [("gear/state", 0), ("run/summary", 1), ("run/spectrum", 2)] {
                    if let Some(prefix) = topic.strip_suffix(suffix) {
                        let run = runs
                            .entry(prefix.trim_matches('/').to_string())
                            .or_default();
                        match kind {
                            0 => run.states.push(decode(topic, data)?),
                            1 => run.summary = Some(decode(topic, data)?),
                            _ => run.spectrum = Some(decode(topic, data)?),
                        }
                    }
                }
            }
        }
    }
    if !runs.is_empty() && summaries.is_empty() {
        return simulate_runs(py, path, runs, &attachments, provenance);
    }
    let parts = sweep_parts_of(&bytes, file).map_err(|e| raise(Failure::Input(e.to_string())))?;
    let (grid, _) = parts
        .identity
        .grid()
        .map_err(|e| raise(Failure::Input(e.to_string())))?;
    let rows = member_rows(summaries, points, &spectra);
    let order_step = spectra
        .values()
        .next()
        .map(|s| s.order_step)
        .or_else(|| {
            rows.first()
                .map(|r| 1.0 / r.summary.recorded_cycles.max(1) as f64)
        })
        .unwrap_or(f64::NAN);
    checks.sort_by_key(|c| c.index);
    let status = match parts.status {
        Status::Complete => "complete",
        Status::Interrupted => "interrupted",
    };
    let d = crate::sweep_dict(
        py,
        &grid,
        &rows,
        &attractors,
        &checks,
        order_step,
        Some(parts.identity.config_toml.clone()),
        parts.provenance,
        notices,
        status,
    )?;
    d.set_item("out", path)?;
    Ok(d.into_any())
}

/// The file's attachments (by name, as text) and its provenance metadata.
#[allow(clippy::type_complexity)]
fn attachments_and_provenance(
    bytes: &[u8],
    path: &str,
) -> PyResult<(BTreeMap<String, String>, BTreeMap<String, String>)> {
    let damaged = |e: mcap::McapError| raise(Failure::Input(format!("{path} is damaged: {e}")));
    let mut attachments: BTreeMap<String, String> = BTreeMap::new();
    let mut provenance = BTreeMap::new();
    for record in mcap::read::LinearReader::new(bytes).map_err(damaged)? {
        match record.map_err(damaged)? {
            mcap::records::Record::Attachment { header, data, .. } => {
                attachments.insert(
                    header.name.clone(),
                    String::from_utf8_lossy(&data).to_string(),
                );
            }
            mcap::records::Record::Metadata(m) if m.name == "provenance" => provenance = m.metadata,
            _ => {}
        }
    }
    Ok((attachments, provenance))
}

/// Each member's row: its summary with its Poincaré points and spectrum.
fn member_rows(
    summaries: BTreeMap<u64, MemberSummary>,
    mut points: BTreeMap<u64, MemberPoincare>,
    spectra: &BTreeMap<u64, MemberSpectrum>,
) -> Vec<MemberRow> {
    summaries
        .into_values()
        .map(|summary| {
            let (q, rate) = points
                .remove(&summary.index)
                .map(|p| (p.dte_um, p.dte_rate_m_per_s))
                .unwrap_or_default();
            let spectrum_um = spectra
                .get(&summary.index)
                .map(|s| s.amplitude_um.clone())
                .unwrap_or_default();
            MemberRow {
                summary,
                poincare_q_um: q,
                poincare_rate_m_per_s: rate,
                spectrum_um,
            }
        })
        .collect()
}

fn simulate_runs<'py>(
    py: Python<'py>,
    path: &str,
    runs: BTreeMap<String, Run>,
    attachments: &BTreeMap<String, String>,
    provenance: BTreeMap<String, String>,
) -> PyResult<Bound<'py, PyAny>> {
    let one = |label: &str, run: Run| -> PyResult<Bound<'py, PyDict>> {
        let summary = run.summary.ok_or_else(|| {
            raise(Failure::Input(format!(
                "{path} has no /run/summary for its run {label:?}"
            )))
        })?;
        let spectrum = run
            .spectrum
            .map(|s| (s.frequency_order, s.amplitude_um))
            .unwrap_or_default();
        let name = if label.is_empty() {
            "config.toml".to_string()
        } else {
            format!("config_{label}.toml")
        };
        crate::simulation_dict(
            py,
            &run.states,
            &summary,
            spectrum,
            attachments.get(&name).cloned(),
            Some(provenance.clone()),
        )
    };
    if runs.len() == 1 && runs.contains_key("") {
        let (label, run) = runs.into_iter().next().expect("invariant: one run");
        return Ok(one(&label, run)?.into_any());
    }
    let d = PyDict::new(py);
    d.set_item("kind", "simulations")?;
    let each = PyDict::new(py);
    for (label, run) in runs {
        let dict = one(&label, run)?;
        each.set_item(label, dict)?;
    }
    d.set_item("runs", each)?;
    Ok(d.into_any())
}

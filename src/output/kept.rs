//! Members read back from a sweep file as the pipeline's [`Analysed`]: the
//! `/sweep/member` summary, its `/sweep/poincare` points and its
//! `/sweep/spectrum` (docs/OUTPUT.md) turned back into a [`MemberRecord`] and
//! its [`MemberAnalysis`]. Every record derived from members (the maps, the
//! attractors and basins, the plots along one axis, the run's counts) is
//! computed by the same sinks from members just integrated and from members
//! kept from a file (`--resume`, `merge`), so a resumed or merged file derives
//! them from its complete member set, as an uninterrupted run does.
//!
//! What comes back is what the file stores: the statistics in f64 as
//! written, the shares as counts of the recorded samples, the spectrum's
//! amplitudes in f32 at orders k / recorded cycles, LDMF as max F_p with
//! F_s = 1, no DTE series and no final state.

use std::collections::BTreeMap;

use prost::Message;

use super::schema::{MemberPoincare, MemberSpectrum, MemberSummary};
use super::sweep_file::member_spec;
use super::OutputError;
use crate::analysis::classify::ResponseClass;
use crate::analysis::lyapunov::Lyapunov;
use crate::analysis::spectrum::Window;
use crate::sweep::records::MemberMetrics;
use crate::sweep::{Analysed, MemberAnalysis, MemberRecord, Start};

/// The record of the member `summary` describes, with its Poincaré points
/// (none when the file lacks them); `lyapunov_requested` is the plan's. None
/// for a model this build does not know.
pub fn recorded_record(
    summary: &MemberSummary,
    poincare: Option<&MemberPoincare>,
    lyapunov_requested: bool,
) -> Option<MemberRecord> {
    let m = summary;
    let spec = member_spec(m)?;
    let start = if m.start_r_offset_um.is_nan() {
        Start::State([f64::NAN; crate::model::rhs::STATE_DIM])
    } else if let Ok(offsets) =
        <[f64; crate::model::rhs::STATE_DIM]>::try_from(&m.start_offsets[..])
    {
        Start::Offset(offsets)
    } else {
        let mut offsets = [0.0; crate::model::rhs::STATE_DIM];
        offsets[crate::sweep::starts::R] = m.start_r_offset_um;
        offsets[crate::sweep::starts::R_RATE] = m.start_r_rate_offset;
        Start::Offset(offsets)
    };
    let poincare = poincare
        .map(|p| {
            p.dte_um
                .iter()
                .copied()
                .zip(p.dte_rate_m_per_s.iter().copied())
                .collect()
        })
        .unwrap_or_default();
    let count = |share: f64| (share * m.samples as f64).round() as u64;
    let lyapunov = m.lyapunov_computed.then_some(Lyapunov {
        per_cycle: m.lyapunov_per_cycle,
        per_second: m.lyapunov_per_second,
        cycles: m.lyapunov_cycles,
        error_per_cycle: m.lyapunov_error_per_cycle,
        error_per_second: m.lyapunov_error_per_second,
        blocks: m.lyapunov_blocks,
    });
    Some(MemberRecord {
        spec,
        poincare,
        counts: [
            count(m.surface_share),
            count(m.separation_share),
            count(m.back_share),
        ],
        max_force_n: m.ldmf,
        static_force_n: 1.0,
        dte_min_um: m.dte_min_um,
        dte_max_um: m.dte_max_um,
        dte_rate_min_m_per_s: m.dte_rate_min_m_per_s,
        dte_rate_max_m_per_s: m.dte_rate_max_m_per_s,
        alpha_min_rad: m.alpha_min_deg.to_radians(),
        alpha_max_rad: m.alpha_max_deg.to_radians(),
        common_max_um: [m.common_x_max_um, m.common_y_max_um],
        diverged_cycle: m.diverged.then_some(m.diverged_cycle),
        lyapunov,
        lyapunov_requested,
        series: Vec::new(),
        series_per_cycle: 0,
        start,
        final_state: None,
    })
}

/// The member as the sinks receive it: its record and the analyses the file
/// stores (class, distinct points, the map metrics, the spectrum and its
/// window). None for an unknown model, class or window.
pub fn recorded_analysed(
    summary: &MemberSummary,
    poincare: Option<&MemberPoincare>,
    spectrum: Option<&MemberSpectrum>,
    lyapunov_requested: bool,
) -> Option<Analysed> {
    let record = recorded_record(summary, poincare, lyapunov_requested)?;
    let class = ResponseClass::from_name(&summary.class)?;
    let metrics = MemberMetrics {
        class,
        lle_per_second: if summary.lyapunov_computed {
            summary.lyapunov_per_second
        } else {
            f64::NAN
        },
        ldmf: summary.ldmf,
        back_share: summary.back_share,
        dte_pp_um: summary.dte_pp_um,
        alpha_pp_deg: summary.alpha_pp_deg,
        common_mode_um: summary.common_x_max_um.max(summary.common_y_max_um),
        symmetric: !summary.asymmetric,
    };
    let spectrum_window = match spectrum {
        Some(s) => Window::from_name(&s.window)?,
        None => Window::default(),
    };
    let spectrum = spectrum
        .map(|s| {
            s.amplitude_um
                .iter()
                .enumerate()
                .map(|(k, &a)| (k as f64 * s.order_step, a as f64))
                .collect()
        })
        .unwrap_or_default();
    Some(Analysed {
        record,
        analysis: MemberAnalysis {
            distinct: summary.poincare_distinct as usize,
            metrics,
            spectrum,
            spectrum_window,
        },
    })
}

/// One member's messages as they are read.
#[derive(Default)]
struct Pieces {
    summary: Option<MemberSummary>,
    poincare: Option<MemberPoincare>,
    spectrum: Option<MemberSpectrum>,
}

/// Reassembles members from a sweep file's messages in file order. A
/// member's messages are written together (summary first), so a member is
/// complete when the next summary arrives or at [`MemberAssembler::finish`];
/// a Poincaré set or spectrum met before its summary waits for it.
pub struct MemberAssembler {
    lyapunov_requested: bool,
    current: Pieces,
    early_poincare: BTreeMap<u64, MemberPoincare>,
    early_spectrum: BTreeMap<u64, MemberSpectrum>,
    ready: Vec<Analysed>,
    /// Summaries of an unknown model or class, left out.
    pub unknown: u64,
}

impl MemberAssembler {
    pub fn new(lyapunov_requested: bool) -> MemberAssembler {
        MemberAssembler {
            lyapunov_requested,
            current: Pieces::default(),
            early_poincare: BTreeMap::new(),
            early_spectrum: BTreeMap::new(),
            ready: Vec::new(),
            unknown: 0,
        }
    }

    /// One message of `topic`; topics other than a member's are ignored.
    pub fn message(&mut self, topic: &str, data: &[u8]) -> Result<(), OutputError> {
        let undecodable = |topic: &'static str| {
            move |error: prost::DecodeError| OutputError::Undecodable { topic, error }
        };
        match topic {
            "/sweep/member" => {
                let summary = MemberSummary::decode(data).map_err(undecodable("/sweep/member"))?;
                self.complete();
                self.current.poincare = self.early_poincare.remove(&summary.index);
                self.current.spectrum = self.early_spectrum.remove(&summary.index);
                self.current.summary = Some(summary);
            }
            "/sweep/poincare" => {
                let points =
                    MemberPoincare::decode(data).map_err(undecodable("/sweep/poincare"))?;
                match &self.current.summary {
                    Some(s) if s.index == points.index => self.current.poincare = Some(points),
                    _ => {
                        self.early_poincare.insert(points.index, points);
                    }
                }
            }
            "/sweep/spectrum" => {
                let spectrum =
                    MemberSpectrum::decode(data).map_err(undecodable("/sweep/spectrum"))?;
                match &self.current.summary {
                    Some(s) if s.index == spectrum.index => self.current.spectrum = Some(spectrum),
                    _ => {
                        self.early_spectrum.insert(spectrum.index, spectrum);
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The member being read is complete.
    fn complete(&mut self) {
        let pieces = std::mem::take(&mut self.current);
        let Some(summary) = pieces.summary else {
            return;
        };
        match recorded_analysed(
            &summary,
            pieces.poincare.as_ref(),
            pieces.spectrum.as_ref(),
            self.lyapunov_requested,
        ) {
            Some(member) => self.ready.push(member),
            None => self.unknown += 1,
        }
    }

    /// The members completed so far, in file order.
    pub fn take_ready(&mut self) -> Vec<Analysed> {
        std::mem::take(&mut self.ready)
    }

    /// Every member not yet taken, the last one included.
    pub fn finish(mut self) -> Vec<Analysed> {
        self.complete();
        self.ready
    }
}

//! Per-member records of a sweep, accumulated after the transient on every
//! backend in the same way: the last K Poincaré points, counts of steps in each
//! meshing state, max F_p, min and max of q and α, and a divergence flag.
//! The GPU mirror of [`Accumulator::record`] is `accumulate` in shaders/sweep.wgsl.

use super::grid::MemberSpec;
use super::starts::Start;
use super::{MemberJob, RunPlan};
use crate::analysis::classify::{classify, LleEstimate, ResponseClass};
use crate::analysis::lyapunov::{Lyapunov, LyapunovSums};
use crate::analysis::spectrum::{hann_amplitude_spectrum, Window};
use crate::analysis::trajectory::attractor_distinct_points;
use crate::model::params::AnalysisConfig;
use crate::model::rhs::STATE_DIM;
use crate::model::{MeshSnapshot, MeshState, Real};

/// Running statistics of one member, in the units of the right-hand side
/// (µm, µm per mesh period, N, rad), widened to f64.
#[derive(Clone, Debug, PartialEq)]
pub struct RawAccumulator {
    /// Steps in tooth-surface contact, separation, back contact.
    pub counts: [u64; 3],
    pub max_force_n: f64,
    pub dte_min_um: f64,
    pub dte_max_um: f64,
    /// dq/dτ extremes, µm per mesh period.
    pub rate_min: f64,
    pub rate_max: f64,
    pub alpha_min_rad: f64,
    pub alpha_max_rad: f64,
    /// Largest |x1 + x2| and |y1 + y2| over the recorded steps, µm: the
    /// common mode, zero on the symmetric subspace (`integrate::common_mode`).
    pub common_max_um: [f64; 2],
    /// Ring of the last K Poincaré points (q µm, q' µm per mesh period).
    pub poincare_ring: Vec<(f64, f64)>,
    /// Poincaré points seen so far (one per recorded cycle).
    pub poincare_seen: u64,
    /// Cycle in which the member left the physical bound, if it did.
    pub diverged_cycle: Option<u64>,
    /// Steps averaged into one sample of the decimated DTE series (0: none).
    pub series_decimation: u32,
    /// Running sum of the current series block, µm.
    pub block_sum: f64,
    /// Block means of q over the recorded cycles, µm.
    pub series: Vec<f64>,
    /// Lyapunov shadow: Σ ln(d/d0), the averaged cycles and the block
    /// spread; None without a shadow or when it failed.
    pub lyapunov_sum: Option<LyapunovSums>,
    /// The state after the last recorded cycle (a continuation neighbour's
    /// start); None when the member diverged or the backend did not say.
    pub final_state: Option<[f64; STATE_DIM]>,
}

impl RawAccumulator {
    /// An empty accumulator for `plan`.
    pub fn for_plan(plan: &RunPlan) -> RawAccumulator {
        let mut acc = RawAccumulator::new(plan.poincare_k as usize);
        acc.series_decimation = plan.series_decimation();
        acc.series.reserve(plan.series_len());
        acc
    }

    pub fn new(poincare_k: usize) -> RawAccumulator {
        RawAccumulator {
            counts: [0; 3],
            max_force_n: f64::NEG_INFINITY,
            dte_min_um: f64::INFINITY,
            dte_max_um: f64::NEG_INFINITY,
            rate_min: f64::INFINITY,
            rate_max: f64::NEG_INFINITY,
            alpha_min_rad: f64::INFINITY,
            alpha_max_rad: f64::NEG_INFINITY,
            common_max_um: [0.0; 2],
            poincare_ring: vec![(0.0, 0.0); poincare_k],
            poincare_seen: 0,
            diverged_cycle: None,
            series_decimation: 0,
            block_sum: 0.0,
            series: Vec::new(),
            lyapunov_sum: None,
            final_state: None,
        }
    }

    /// Accumulates one recorded step (`step` 0 is the Poincaré section):
    /// its snapshot and the common mode (x1 + x2, y1 + y2) of the state the
    /// step starts from.
    /// Mirror: `accumulate` in shaders/sweep.wgsl.
    pub fn record<T: Real>(&mut self, step: u32, common: (T, T), snapshot: &MeshSnapshot<T>) {
        let slot = match snapshot.state() {
            MeshState::ToothSurface => 0,
            MeshState::Separation => 1,
            MeshState::BackSide => 2,
        };
        self.counts[slot] += 1;
        let q = snapshot.dte_um.to_f64();
        let alpha = snapshot.geometry.alpha.to_f64();
        let rate = snapshot.dte_rate.to_f64();
        self.max_force_n = self.max_force_n.max(snapshot.mesh_force_n.to_f64());
        self.dte_min_um = self.dte_min_um.min(q);
        self.dte_max_um = self.dte_max_um.max(q);
        self.rate_min = self.rate_min.min(rate);
        self.rate_max = self.rate_max.max(rate);
        self.alpha_min_rad = self.alpha_min_rad.min(alpha);
        self.alpha_max_rad = self.alpha_max_rad.max(alpha);
        self.common_max_um[0] = self.common_max_um[0].max(common.0.to_f64().abs());
        self.common_max_um[1] = self.common_max_um[1].max(common.1.to_f64().abs());
        if step == 0 && !self.poincare_ring.is_empty() {
            let k = self.poincare_ring.len() as u64;
            self.poincare_ring[(self.poincare_seen % k) as usize] = (q, rate);
            self.poincare_seen += 1;
        }
        let d = self.series_decimation;
        if d > 0 {
            self.block_sum += q;
            if (step + 1).is_multiple_of(d) {
                self.series.push(self.block_sum / d as f64);
                self.block_sum = 0.0;
            }
        }
    }

    /// The stored Poincaré points in cycle order.
    pub fn poincare_in_order(&self) -> Vec<(f64, f64)> {
        let k = self.poincare_ring.len() as u64;
        if k == 0 {
            return Vec::new();
        }
        let kept = self.poincare_seen.min(k);
        let first = self.poincare_seen - kept;
        (first..self.poincare_seen)
            .map(|i| self.poincare_ring[(i % k) as usize])
            .collect()
    }
}

/// What a sweep keeps of one member, in output units.
#[derive(Clone, Debug, PartialEq)]
pub struct MemberRecord {
    pub spec: MemberSpec,
    /// Last K Poincaré points (q µm, q' m/s) in cycle order.
    pub poincare: Vec<(f64, f64)>,
    pub counts: [u64; 3],
    pub max_force_n: f64,
    /// F_s = T_M / r_b1, N.
    pub static_force_n: f64,
    pub dte_min_um: f64,
    pub dte_max_um: f64,
    /// dq/dt extremes, m/s.
    pub dte_rate_min_m_per_s: f64,
    pub dte_rate_max_m_per_s: f64,
    pub alpha_min_rad: f64,
    pub alpha_max_rad: f64,
    /// Largest |x1 + x2| and |y1 + y2| over the recorded steps, µm (the
    /// common mode; NaN read back from a file that did not record it).
    pub common_max_um: [f64; 2],
    pub diverged_cycle: Option<u64>,
    /// Largest Lyapunov exponent, when the plan ran the shadow and it held.
    pub lyapunov: Option<Lyapunov>,
    /// Whether the plan ran the shadow (so a None above means it failed).
    pub lyapunov_requested: bool,
    /// Decimated DTE (block means, µm), `series_per_cycle` per recorded cycle.
    pub series: Vec<f64>,
    pub series_per_cycle: u32,
    /// Where the member started.
    pub start: Start,
    /// Its state after the last recorded cycle, µm and µm per mesh period
    /// (None when it diverged, or read back from a file).
    pub final_state: Option<[f64; STATE_DIM]>,
}

/// A member's host-side analyses (MemberRecord::analyse).
#[derive(Clone, Debug, PartialEq)]
pub struct MemberAnalysis {
    /// Distinct Poincaré points (within `run.poincare_tolerance`).
    pub distinct: usize,
    pub metrics: MemberMetrics,
    /// DTE amplitude spectrum up to `analysis.spectrum_max_order` (f/f_m, µm).
    pub spectrum: Vec<(f64, f64)>,
    /// The window it was taken through: Hann for a member analysed here,
    /// what the file says for one read back (none in older files).
    pub spectrum_window: Window,
}

/// The per-member numbers a map can colour, in output units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberMetrics {
    pub class: ResponseClass,
    /// 1/s; NaN when not estimated.
    pub lle_per_second: f64,
    pub ldmf: f64,
    pub back_share: f64,
    pub dte_pp_um: f64,
    pub alpha_pp_deg: f64,
    /// The common mode: the larger of max |x1 + x2| and max |y1 + y2| over
    /// the recorded steps, µm (NaN when diverged or not recorded).
    pub common_mode_um: f64,
    /// Whether the member stayed on the symmetric subspace: its common mode
    /// at most `analysis.symmetry_tolerance_um` (true when not recorded).
    pub symmetric: bool,
}

impl MemberMetrics {
    /// The class as reports name it: "period-1", or "period-1 (asymmetric)"
    /// for a member whose common mode grew beyond the tolerance (an orbit
    /// off the symmetric subspace is another attractor than the symmetric
    /// one of the same period).
    pub fn class_label(&self) -> String {
        class_label(self.class, self.symmetric)
    }
}

/// A [`class_label`] text: the class and whether it is symmetric.
pub fn parse_class_label(text: &str) -> Option<(ResponseClass, bool)> {
    match text.strip_suffix(" (asymmetric)") {
        Some(class) => Some((ResponseClass::from_name(class)?, false)),
        None => Some((ResponseClass::from_name(text)?, true)),
    }
}

/// [`MemberMetrics::class_label`] of `class` and `symmetric`.
pub fn class_label(class: ResponseClass, symmetric: bool) -> String {
    if symmetric || class == ResponseClass::Diverged {
        class.name()
    } else {
        format!("{} (asymmetric)", class.name())
    }
}

impl MemberRecord {
    /// Converts a backend's accumulator; `to_m_per_s` converts µm per mesh period.
    /// `period_s` is the mesh period, for the LLE per second.
    pub fn new(
        job: &MemberJob,
        raw: &RawAccumulator,
        plan: &RunPlan,
        static_force_n: f64,
        to_m_per_s: f64,
        period_s: f64,
    ) -> MemberRecord {
        let diverged = raw.diverged_cycle.is_some();
        MemberRecord {
            spec: job.spec,
            poincare: raw
                .poincare_in_order()
                .into_iter()
                .map(|(q, v)| (q, v * to_m_per_s))
                .collect(),
            counts: raw.counts,
            max_force_n: raw.max_force_n,
            static_force_n,
            dte_min_um: raw.dte_min_um,
            dte_max_um: raw.dte_max_um,
            dte_rate_min_m_per_s: raw.rate_min * to_m_per_s,
            dte_rate_max_m_per_s: raw.rate_max * to_m_per_s,
            alpha_min_rad: raw.alpha_min_rad,
            alpha_max_rad: raw.alpha_max_rad,
            common_max_um: raw.common_max_um,
            diverged_cycle: raw.diverged_cycle,
            lyapunov: raw
                .lyapunov_sum
                .filter(|_| !diverged)
                .and_then(|sums| Lyapunov::from_sums(&sums, period_s)),
            lyapunov_requested: plan.lyapunov.is_some(),
            series: if diverged {
                Vec::new()
            } else {
                raw.series.clone()
            },
            series_per_cycle: plan.series_per_cycle,
            start: job.start,
            final_state: raw.final_state.filter(|_| !diverged),
        }
    }

    /// Every host-side analysis of the member, each done once: what the
    /// record, the maps and the plots share.
    pub fn analyse(&self, poincare_tolerance: f64, limits: &AnalysisConfig) -> MemberAnalysis {
        let distinct = self.poincare_distinct(poincare_tolerance);
        MemberAnalysis {
            distinct,
            metrics: self.metrics_from(distinct, limits),
            spectrum: self.spectrum(limits.spectrum_max_order),
            spectrum_window: Window::Hann,
        }
    }

    pub fn metrics(&self, poincare_tolerance: f64, limits: &AnalysisConfig) -> MemberMetrics {
        self.metrics_from(self.poincare_distinct(poincare_tolerance), limits)
    }

    /// The metrics for `distinct` Poincaré points; the class by
    /// crate::analysis::classify.
    fn metrics_from(&self, distinct: usize, limits: &AnalysisConfig) -> MemberMetrics {
        let class = if self.diverged() {
            ResponseClass::Diverged
        } else {
            classify(
                (distinct, self.poincare.len()),
                self.lyapunov.as_ref().map(LleEstimate::from),
                limits,
            )
        };
        // A member that diverged has no statistics of its recorded window
        // (the extremes would be ±∞, or ±3.4e38 from the GPU's f32): NaN.
        let unless_diverged = |value: f64| if self.diverged() { f64::NAN } else { value };
        MemberMetrics {
            class,
            lle_per_second: self.lyapunov.map(|l| l.per_second).unwrap_or(f64::NAN),
            ldmf: unless_diverged(self.ldmf()),
            back_share: unless_diverged(self.shares()[2]),
            dte_pp_um: unless_diverged(self.dte_pp_um()),
            alpha_pp_deg: unless_diverged(self.alpha_pp_deg()),
            common_mode_um: unless_diverged(self.common_mode_um()),
            symmetric: self.diverged() || self.stayed_symmetric(limits.symmetry_tolerance_um),
        }
    }

    /// The DTE amplitude spectrum of the decimated series up to `orders` × f_m
    /// (at most its Nyquist limit) through a Hann window, amplitude-corrected
    /// (a line on a bin keeps its amplitude; one between bins loses at most
    /// 1.42 dB and leaks as 1/k³): (f/f_m, µm). Empty without a series.
    /// Computed on the host from the series for either backend.
    pub fn spectrum(&self, orders: f64) -> Vec<(f64, f64)> {
        if self.series.is_empty() {
            return Vec::new();
        }
        let nyquist = self.series_per_cycle as f64 / 2.0;
        hann_amplitude_spectrum(&self.series, self.series_per_cycle, orders.min(nyquist))
    }

    pub fn diverged(&self) -> bool {
        self.diverged_cycle.is_some()
    }

    pub fn samples(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Shares of tooth-surface contact, separation, back contact.
    pub fn shares(&self) -> [f64; 3] {
        let n = self.samples().max(1) as f64;
        self.counts.map(|c| c as f64 / n)
    }

    /// LDMF = max F_p / F_s (Eq. 30).
    pub fn ldmf(&self) -> f64 {
        self.max_force_n / self.static_force_n
    }

    pub fn dte_pp_um(&self) -> f64 {
        self.dte_max_um - self.dte_min_um
    }

    /// Whether the common mode stayed within `tolerance_um` (or was not
    /// recorded).
    fn stayed_symmetric(&self, tolerance_um: f64) -> bool {
        let common = self.common_mode_um();
        common.is_nan() || common <= tolerance_um
    }

    /// The larger of max |x1 + x2| and max |y1 + y2|, µm.
    pub fn common_mode_um(&self) -> f64 {
        let [x, y] = self.common_max_um;
        if x.is_nan() || y.is_nan() {
            f64::NAN
        } else {
            x.max(y)
        }
    }

    pub fn alpha_pp_deg(&self) -> f64 {
        (self.alpha_max_rad - self.alpha_min_rad).to_degrees()
    }

    /// Distinct Poincaré points at the kept set's own extent, with the
    /// recorded ranges of q and q' as the resolution (the definition of
    /// `simulate`'s summary, [`attractor_distinct_points`]).
    pub fn poincare_distinct(&self, tolerance: f64) -> usize {
        let rate_range = self.dte_rate_max_m_per_s - self.dte_rate_min_m_per_s;
        attractor_distinct_points(&self.poincare, (self.dte_pp_um(), rate_range), tolerance)
    }
}

//! The response class of a trajectory (docs/MODEL.md, "Analyses of a sweep")
//! from its Poincaré set and, when it was estimated, its largest Lyapunov
//! exponent:
//!
//! - period-n: n ≤ `analysis.period_limit` distinct Poincaré points (within
//!   `run.poincare_tolerance` of the recorded ranges) among at least 2n kept
//!   points, so that the points can have been seen twice each;
//!   The points are counted at the Poincaré set's own extent
//!   ([`attractor_distinct_points`](crate::analysis::trajectory::attractor_distinct_points)),
//!   not at the whole trajectory's range;
//! - unresolved, for one of two reasons, both numbers kept in the record
//!   (the distinct points and the LLE with its error):
//!   (a) n ≤ `analysis.period_limit` distinct points but fewer than 2n
//!   kept (too few recorded cycles to tell a long period from a cloud), unless
//!   an LLE above the threshold says chaotic. With at least 2 ×
//!   `analysis.period_limit` points kept (64; a sweep keeps 100 by default)
//!   every period up to the limit can be resolved;
//!   (b) the period rule says period-n but the LLE exceeds
//!   `analysis.chaos_lle_per_cycle` by more than its standard error: the two
//!   verdicts disagree (a stable period-n orbit has a negative exponent), and
//!   neither is taken;
//! - otherwise, with an LLE: chaotic when it exceeds
//!   `analysis.chaos_lle_per_cycle` per mesh period, quasi-periodic when not;
//! - without an LLE: aperiodic. A few hundred Poincaré points do not tell a
//!   torus from a strange attractor reliably: the 0–1 test for chaos
//!   (Gottwald & Melbourne 2009) gives K ≈ 0.9 — "chaotic" — on the section
//!   of a quasi-periodic torus with harmonics at 100 and 200 points and only
//!   settles near 0 from about 600 (docs/MODEL.md). `--lyapunov` decides.

use crate::analysis::lyapunov::Lyapunov;
use crate::model::params::AnalysisConfig;

/// The largest Lyapunov exponent as the classifier reads it: per mesh
/// period, and its standard error (NaN when not estimated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LleEstimate {
    pub per_cycle: f64,
    pub error_per_cycle: f64,
}

impl LleEstimate {
    /// An estimate without an error.
    pub fn exact(per_cycle: f64) -> LleEstimate {
        LleEstimate {
            per_cycle,
            error_per_cycle: f64::NAN,
        }
    }

    /// Whether it is above `threshold` (per mesh period).
    fn above(&self, threshold: f64) -> bool {
        self.per_cycle > threshold
    }

    /// Whether it is above `threshold` by more than its standard error (an
    /// error not estimated counts as 0).
    fn beyond_error(&self, threshold: f64) -> bool {
        let error = if self.error_per_cycle.is_finite() {
            self.error_per_cycle
        } else {
            0.0
        };
        self.per_cycle - error > threshold
    }
}

impl From<&Lyapunov> for LleEstimate {
    fn from(l: &Lyapunov) -> LleEstimate {
        LleEstimate {
            per_cycle: l.per_cycle,
            error_per_cycle: l.error_per_cycle,
        }
    }
}

/// What kind of motion a member settles into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResponseClass {
    /// n distinct Poincaré points.
    Periodic(u32),
    QuasiPeriodic,
    Chaotic,
    /// Not periodic, and no LLE to tell quasi-periodic from chaotic.
    Aperiodic,
    /// Left the physical bound: no class.
    Diverged,
    /// No Poincaré points kept and no LLE: nothing to classify from.
    Unknown,
    /// n ≤ period_limit distinct points, but fewer than 2n kept (the
    /// recording is too short to call it period-n), or an LLE above the
    /// chaos threshold beyond its error (the period rule and the LLE
    /// disagree).
    Unresolved,
}

impl ResponseClass {
    /// "period-3", "quasi-periodic", "chaotic", "diverged".
    pub fn name(&self) -> String {
        match self {
            ResponseClass::Periodic(n) => format!("period-{n}"),
            ResponseClass::QuasiPeriodic => "quasi-periodic".to_string(),
            ResponseClass::Chaotic => "chaotic".to_string(),
            ResponseClass::Aperiodic => "aperiodic".to_string(),
            ResponseClass::Diverged => "diverged".to_string(),
            ResponseClass::Unknown => "unknown".to_string(),
            ResponseClass::Unresolved => "unresolved".to_string(),
        }
    }

    /// The class [`ResponseClass::name`] names.
    pub fn from_name(text: &str) -> Option<ResponseClass> {
        Some(match text {
            "quasi-periodic" => ResponseClass::QuasiPeriodic,
            "chaotic" => ResponseClass::Chaotic,
            "aperiodic" => ResponseClass::Aperiodic,
            "diverged" => ResponseClass::Diverged,
            "unknown" => ResponseClass::Unknown,
            "unresolved" => ResponseClass::Unresolved,
            other => ResponseClass::Periodic(other.strip_prefix("period-")?.parse().ok()?),
        })
    }

    /// One number per class, for maps: n for period-n, then
    /// period_limit + 1 quasi-periodic, + 2 chaotic, + 3 aperiodic,
    /// + 4 diverged, + 5 unresolved; 0 unknown.
    pub fn code(&self, period_limit: u32) -> u32 {
        match self {
            ResponseClass::Periodic(n) => *n,
            ResponseClass::QuasiPeriodic => period_limit + 1,
            ResponseClass::Chaotic => period_limit + 2,
            ResponseClass::Aperiodic => period_limit + 3,
            ResponseClass::Diverged => period_limit + 4,
            ResponseClass::Unknown => 0,
            ResponseClass::Unresolved => period_limit + 5,
        }
    }

    /// The period n, 0 for a non-periodic class.
    pub fn period(&self) -> u32 {
        match self {
            ResponseClass::Periodic(n) => *n,
            _ => 0,
        }
    }
}

/// Classifies a trajectory from its Poincaré points — `distinct` of the
/// `kept` (both 0 when none were kept) — and, if estimated, its LLE.
pub fn classify(
    (distinct, kept): (usize, usize),
    lle: Option<LleEstimate>,
    limits: &AnalysisConfig,
) -> ResponseClass {
    let threshold = limits.chaos_lle_per_cycle;
    let chaotic = lle.is_some_and(|l| l.above(threshold));
    let disagrees = lle.is_some_and(|l| l.beyond_error(threshold));
    if distinct >= 1 && distinct <= limits.period_limit as usize {
        return match (kept >= 2 * distinct, chaotic) {
            (true, _) if disagrees => ResponseClass::Unresolved,
            (true, _) => ResponseClass::Periodic(distinct as u32),
            (false, true) => ResponseClass::Chaotic,
            (false, false) => ResponseClass::Unresolved,
        };
    }
    match lle {
        Some(_) if chaotic => ResponseClass::Chaotic,
        Some(_) => ResponseClass::QuasiPeriodic,
        None if distinct == 0 => ResponseClass::Unknown,
        None => ResponseClass::Aperiodic,
    }
}

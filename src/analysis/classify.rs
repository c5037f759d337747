//! The response class of a trajectory (docs/MODEL.md, "Analyses of a sweep")
//! from its Poincaré set and, when it was estimated, its largest Lyapunov
//! exponent:
//!
//! - period-n: n ≤ `analysis.period_limit` distinct Poincaré points (within
//!   `run.poincare_tolerance` of the recorded ranges) among at least 2n kept
//!   points, so that the points can have been seen twice each;
//! - unresolved: n ≤ `analysis.period_limit` distinct points but fewer than 2n
//!   kept (too few recorded cycles to tell a long period from a cloud), unless
//!   an LLE above the threshold says chaotic. With at least 2 ×
//!   `analysis.period_limit` points kept (64; a sweep keeps 100 by default)
//!   every period up to the limit can be resolved;
//! - otherwise, with an LLE: chaotic when it exceeds
//!   `analysis.chaos_lle_per_cycle` per mesh period, quasi-periodic when not;
//! - without an LLE: aperiodic. A few hundred Poincaré points do not tell a
//!   torus from a strange attractor reliably: the 0–1 test for chaos
//!   (Gottwald & Melbourne 2009) gives K ≈ 0.9 — "chaotic" — on the section
//!   of a quasi-periodic torus with harmonics at 100 and 200 points and only
//!   settles near 0 from about 600 (docs/MODEL.md). `--lyapunov` decides.

use crate::model::params::AnalysisConfig;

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
    /// n ≤ period_limit distinct points, but fewer than 2n kept: the
    /// recording is too short to call it period-n.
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
/// `kept` (both 0 when none were kept) — and, if estimated, its LLE per mesh
/// period.
pub fn classify(
    (distinct, kept): (usize, usize),
    lle_per_cycle: Option<f64>,
    limits: &AnalysisConfig,
) -> ResponseClass {
    let chaotic = lle_per_cycle.is_some_and(|lle| lle > limits.chaos_lle_per_cycle);
    if distinct >= 1 && distinct <= limits.period_limit as usize {
        return match (kept >= 2 * distinct, chaotic) {
            (true, _) => ResponseClass::Periodic(distinct as u32),
            (false, true) => ResponseClass::Chaotic,
            (false, false) => ResponseClass::Unresolved,
        };
    }
    match lle_per_cycle {
        Some(_) if chaotic => ResponseClass::Chaotic,
        Some(_) => ResponseClass::QuasiPeriodic,
        None if distinct == 0 => ResponseClass::Unknown,
        None => ResponseClass::Aperiodic,
    }
}

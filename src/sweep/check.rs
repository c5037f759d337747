//! "The CPU reference checks their output": members chosen deterministically
//! across the grid are re-run on the CPU f64 reference and compared with the
//! sweep's records, with tolerances derived below and printed with the report.

use super::records::MemberRecord;
use crate::analysis::trajectory::poincare_spread;

/// Tolerances of the check and where they come from.
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances {
    /// A member is periodic when the reference has at most this many distinct
    /// Poincaré points (under `distinct_tolerance`).
    pub periodic_limit: usize,
    pub distinct_tolerance: f64,
    /// A member is periodic when, besides, its f64 twins ([`perturbations_um`])
    /// return to the reference's Poincaré set within this fraction of the
    /// range (the same in either precision: it says the orbit attracts).
    ///
    /// [`perturbations_um`]: Tolerances::perturbations_um
    pub reproducible: f64,
    /// Periodic members also pass within [`reproducibility_factor`] times the
    /// twins' own distance from the reference (f64 candidates: an orbit that
    /// attracts slowly after a chaotic transient is still ~1e-7 from its
    /// limit after the run, in the reference and its twins as much as in
    /// the candidate; f32's 1e-3 covers that already).
    ///
    /// [`reproducibility_factor`]: Tolerances::reproducibility_factor
    pub periodic_within_twins: bool,
    /// Periodic: symmetric Hausdorff distance between the Poincaré sets, as a
    /// fraction of the recorded range of q and of q'. An attracting orbit damps
    /// f32 rounding (ε32 |q| ≈ 5e-6 µm per step) over its ~1/(ζ ω h) ≈ 10³-step
    /// contraction time: ≈ 5e-3 µm, below 1e-3 of a range of ≥ 5 µm.
    pub poincare_periodic: f64,
    /// Periodic: meshing-state shares. Each contact switch can move by one step
    /// between f32 and f64; two switches per cycle bound the share error by 2/N.
    pub share_periodic: f64,
    /// Chaotic: the shares are ergodic averages over M recorded cycles; two
    /// independent estimates differ by at most 3 √2 · 0.5/√M (three standard
    /// errors of a proportion, p(1−p) ≤ 1/4).
    pub share_chaotic: f64,
    /// Periodic: LDMF, relative (the orbit's maximum, sampled at the same phases).
    pub ldmf_periodic: f64,
    /// Chaotic: LDMF (an extreme value of a finite sample of the attractor) and
    /// the Poincaré spread (standard deviation of the K points' q, whose
    /// relative standard error is 1/√(2(K−1)); two estimates differ by three
    /// of those in 3 √2/√(2(K−1)) = 3/√(K−1)), relative.
    pub extreme_chaotic: f64,
    /// Perturbations of the reference's initial r, µm: the f64 twins that, with
    /// the CPU f32 run, measure how reproducible the member is at all.
    pub perturbations_um: Vec<f64>,
    /// Where the reference is not robustly periodic, a statistic also passes
    /// within this multiple of the twins' largest difference from the reference.
    pub reproducibility_factor: f64,
}

/// "1e-6, 1e-4 or 1e-2": perturbations as text.
pub fn list_um(values: &[f64]) -> String {
    let texts: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    match texts.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => "nothing".to_string(),
    }
}

/// The tolerances as a sentence: what counts as periodic and what each
/// regime's members must agree within.
impl std::fmt::Display for Tolerances {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "periodic members (at most {} distinct Poincaré points within {:e}, reproduced within {:e} of the range by f64 runs from r + {} µm): Poincaré sets within {:e} of the range, shares within {:.4}, LDMF within {}{}; other members: shares within {:.4}, LDMF and Poincaré spread (std of q) within {:.0}%, or {}× the perturbed runs' largest difference",
            self.periodic_limit,
            self.distinct_tolerance,
            self.reproducible,
            list_um(&self.perturbations_um),
            self.poincare_periodic,
            self.share_periodic,
            if self.ldmf_periodic >= 1e-3 {
                format!("{}%", 100.0 * self.ldmf_periodic)
            } else {
                format!("{:e}", self.ldmf_periodic)
            },
            if self.periodic_within_twins {
                format!(
                    " (or {}× the perturbed runs' own distance)",
                    self.reproducibility_factor
                )
            } else {
                String::new()
            },
            self.share_chaotic,
            100.0 * self.extreme_chaotic,
            self.reproducibility_factor
        )
    }
}

/// One member's check as text: its regime and each error.
impl std::fmt::Display for MemberCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let optional =
            |v: Option<f64>| v.map_or("not compared".to_string(), |x| format!("{x:.2e}"));
        let regime = match (self.diverged, self.periodic) {
            ((true, true), _) => "diverged in both",
            ((true, false), _) => "diverged in the candidate only",
            ((false, true), _) => "diverged in the reference only",
            (_, true) => "periodic",
            _ if self.sensitive => "sensitive",
            // Compared by its statistics, whatever its class (a slowly
            // attracting orbit, a torus or chaos).
            _ => "not periodic",
        };
        write!(
            f,
            "{regime} ({} distinct Poincaré points on the reference): Poincaré error {}, shares {:.2e}, LDMF {:.2e}, spread {}; {}",
            self.reference_distinct,
            optional(self.poincare_error),
            self.share_error,
            self.ldmf_error,
            optional(self.spread_error),
            if self.passed { "within the tolerances" } else { "outside" }
        )
    }
}

impl Tolerances {
    pub fn new(
        steps_per_cycle: u32,
        recorded_cycles: u32,
        poincare_k: u32,
        distinct_tolerance: f64,
    ) -> Tolerances {
        let points = poincare_k.min(recorded_cycles).max(2) as f64;
        Tolerances {
            periodic_limit: 32,
            distinct_tolerance,
            reproducible: 1e-3,
            periodic_within_twins: false,
            poincare_periodic: 1e-3,
            share_periodic: 2.0 / steps_per_cycle as f64,
            share_chaotic: 3.0 * std::f64::consts::SQRT_2 * 0.5
                / (recorded_cycles.max(1) as f64).sqrt(),
            ldmf_periodic: 0.01,
            extreme_chaotic: 3.0 / (points - 1.0).sqrt(),
            perturbations_um: vec![1e-6, 1e-4, 1e-2],
            reproducibility_factor: 2.0,
        }
    }
}

impl Tolerances {
    /// The tolerances of an f64 candidate (the f64 GPU kernel against the f64
    /// reference): the same rounding argument as f32's with ε64 = 1.1e-16 for
    /// ε32 = 6.0e-8, about 1e-11 µm after the orbit's contraction time, 2e-12
    /// of a 5 µm range; the scalar functions' ≤ 2 ulp are of that order.
    /// Periodic members: Poincaré sets and LDMF within 1e-10 relative. The
    /// statistics of the other members are sampling bounds, the same in any
    /// precision.
    pub fn for_f64(self) -> Tolerances {
        Tolerances {
            poincare_periodic: 1e-10,
            ldmf_periodic: 1e-10,
            periodic_within_twins: true,
            ..self
        }
    }
}

/// `n` member indices spread evenly over `members` (first and last included).
pub fn check_indices(members: u64, n: usize) -> Vec<u64> {
    if members == 0 || n == 0 {
        return Vec::new();
    }
    let n = (n as u64).min(members);
    if n == 1 {
        return vec![0];
    }
    let mut out: Vec<u64> = (0..n)
        .map(|j| (j * (members - 1) + (n - 1) / 2) / (n - 1))
        .collect();
    out.dedup();
    out
}

/// The comparison of one member.
#[derive(Clone, Debug, PartialEq)]
pub struct MemberCheck {
    pub index: u64,
    /// The reference is periodic and its perturbed twins land on the same orbit.
    pub periodic: bool,
    /// A perturbed twin of the reference differs beyond the periodic tolerances:
    /// the member sits where the dynamics amplify a 1e-6 µm change (chaos,
    /// coexisting attractors, a bifurcation), and only statistics can agree.
    pub sensitive: bool,
    pub reference_distinct: usize,
    /// Periodic members: Hausdorff distance of the Poincaré sets / range.
    pub poincare_error: Option<f64>,
    /// Largest |Δ share| over the three meshing states.
    pub share_error: f64,
    /// |Δ LDMF| / LDMF.
    pub ldmf_error: f64,
    /// Chaotic members: |Δ spread of Poincaré q| / spread.
    pub spread_error: Option<f64>,
    pub diverged: (bool, bool),
    pub passed: bool,
}

/// The Hausdorff distance of two point sets, each coordinate divided by its
/// `scale` (the larger of the two differences per pair).
pub fn hausdorff(a: &[(f64, f64)], b: &[(f64, f64)], scale: (f64, f64)) -> f64 {
    let d = |p: &(f64, f64), q: &(f64, f64)| {
        ((p.0 - q.0).abs() / scale.0).max((p.1 - q.1).abs() / scale.1)
    };
    let one_way = |x: &[(f64, f64)], y: &[(f64, f64)]| {
        x.iter()
            .map(|p| y.iter().map(|q| d(p, q)).fold(f64::INFINITY, f64::min))
            .fold(0.0, f64::max)
    };
    one_way(a, b).max(one_way(b, a))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn share_difference(a: &MemberRecord, b: &MemberRecord) -> f64 {
    let (sa, sb) = (a.shares(), b.shares());
    (0..3).map(|i| (sa[i] - sb[i]).abs()).fold(0.0, f64::max)
}

fn poincare_scale(reference: &MemberRecord) -> (f64, f64) {
    (
        reference.dte_pp_um().max(1e-12),
        (reference.dte_rate_max_m_per_s - reference.dte_rate_min_m_per_s).max(1e-12),
    )
}

/// Compares `candidate` (the sweep's record) with `reference` (CPU f64), using
/// `twins` (CPU f64 runs from the initial r moved by `tol.perturbations_um`,
/// and the CPU f32 run: `backend::cpu::reference_twins`) to tell members whose
/// orbit is reproducible from sensitive ones.
pub fn compare(
    candidate: &MemberRecord,
    reference: &MemberRecord,
    twins: &[MemberRecord],
    tol: &Tolerances,
) -> MemberCheck {
    let diverged = (candidate.diverged(), reference.diverged());
    let reference_distinct = reference.poincare_distinct(tol.distinct_tolerance);
    let scale = poincare_scale(reference);
    let worst = |f: &dyn Fn(&MemberRecord) -> f64| twins.iter().map(f).fold(0.0, f64::max);
    let twin_error = worst(&|t| hausdorff(&t.poincare, &reference.poincare, scale));
    let looks_periodic = reference_distinct <= tol.periodic_limit;
    let periodic = looks_periodic && twin_error <= tol.reproducible;
    let share_error = share_difference(candidate, reference);
    let ldmf_error = relative(candidate.ldmf(), reference.ldmf());
    let mut check = MemberCheck {
        index: reference.spec.index,
        periodic,
        sensitive: twin_error > tol.reproducible,
        reference_distinct,
        poincare_error: None,
        share_error,
        ldmf_error,
        spread_error: None,
        diverged,
        passed: false,
    };
    if diverged.0 || diverged.1 {
        check.passed = diverged.0 == diverged.1;
        return check;
    }
    if periodic {
        let error = hausdorff(&candidate.poincare, &reference.poincare, scale);
        check.poincare_error = Some(error);
        let (poincare_bound, ldmf_bound) = if tol.periodic_within_twins {
            let k = tol.reproducibility_factor;
            let twin_ldmf = worst(&|t| relative(t.ldmf(), reference.ldmf()));
            (
                tol.poincare_periodic.max(k * twin_error),
                tol.ldmf_periodic.max(k * twin_ldmf),
            )
        } else {
            (tol.poincare_periodic, tol.ldmf_periodic)
        };
        check.passed = error <= poincare_bound
            && share_error <= tol.share_periodic
            && ldmf_error <= ldmf_bound;
    } else {
        // Statistics, each within its stated tolerance or within the factor of
        // the twins' largest difference from the reference.
        let k = tol.reproducibility_factor;
        let spread_of = |r: &MemberRecord| poincare_spread(&r.poincare);
        let spread = relative(spread_of(candidate), spread_of(reference));
        let twin_spread = worst(&|t| relative(spread_of(t), spread_of(reference)));
        let twin_share = worst(&|t| share_difference(t, reference));
        let twin_ldmf = worst(&|t| relative(t.ldmf(), reference.ldmf()));
        check.spread_error = Some(spread);
        check.passed = share_error <= tol.share_chaotic.max(k * twin_share)
            && ldmf_error <= tol.extreme_chaotic.max(k * twin_ldmf)
            && spread <= tol.extreme_chaotic.max(k * twin_spread);
    }
    check
}

/// All comparisons of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    pub tolerances: Tolerances,
    pub checks: Vec<MemberCheck>,
}

impl CheckReport {
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
    pub fn failures(&self) -> usize {
        self.checks.iter().filter(|c| !c.passed).count()
    }
}

/// The sweep's records of the members to check (a sink): every member of
/// `wanted` that the run integrates is kept until the check.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kept {
    pub wanted: std::collections::BTreeSet<u64>,
    pub records: std::collections::BTreeMap<u64, MemberRecord>,
}

impl Kept {
    /// Keeps the members of `wanted`.
    pub fn new(wanted: std::collections::BTreeSet<u64>) -> Kept {
        Kept {
            wanted,
            records: Default::default(),
        }
    }
}

impl super::Sink for Kept {
    fn accept(&mut self, members: &[super::Analysed]) -> Result<(), super::SweepError> {
        for member in members {
            let index = member.record.spec.index;
            if self.wanted.contains(&index) {
                self.records.insert(index, member.record.clone());
            }
        }
        Ok(())
    }
}

//! "The CPU reference checks their output": the members a sweep kept
//! ([`Kept`]) re-run on the CPU f64 reference, with their perturbed twins, and
//! compared with [`crate::sweep::check::compare`].

use rayon::prelude::*;

use super::cpu::{reference_twins, sweep_member};
use crate::sweep::check::{check_indices, compare, Kept, MemberCheck, Tolerances};
use crate::sweep::{jobs_for, MemberRecord, Selection, Sweep};

/// One checked member: the reference record and the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    pub reference: MemberRecord,
    /// The sweep's record of the member.
    pub candidate: MemberRecord,
    pub check: MemberCheck,
}

/// The tolerances of the check of `sweep` run in `precision` (the backend's
/// [`BackendInfo::precision`](crate::sweep::BackendInfo)): f64 tolerances only
/// where every member ran in f64, f32's otherwise.
pub fn tolerances(sweep: &Sweep, precision: &str) -> Tolerances {
    let tolerances = Tolerances::new(
        sweep.plan.steps_per_cycle,
        sweep.plan.recorded_cycles,
        sweep.plan.poincare_k,
        sweep.base.run.poincare_tolerance,
    );
    if precision == "f64" {
        tolerances.for_f64()
    } else {
        tolerances
    }
}

/// `n` members spread evenly over the members this run of `sweep` integrates
/// (first and last included): the whole grid, a shard, or what a resumed file
/// lacks, so every run checks `n` of its own members.
pub fn members_to_check(sweep: &Sweep, n: usize) -> std::collections::BTreeSet<u64> {
    let selected = sweep.selection.len();
    check_indices(selected, n)
        .into_iter()
        .map(|position| match &sweep.selection {
            Selection::Range(range) => range.start + position,
            Selection::Indices(indices) => indices[position as usize],
        })
        .collect()
}

/// Re-runs every kept member on the CPU f64 reference (members in parallel),
/// from the same initial state as the sweep's run of it (its ensemble start,
/// or the continuation neighbour's final state it was given), and compares;
/// in member order.
pub fn check_kept(sweep: &Sweep, kept: &Kept, tol: &Tolerances) -> Vec<Checked> {
    let mut jobs = jobs_for(&sweep.grid, &sweep.base, kept.records.keys().copied());
    for job in &mut jobs {
        job.start = kept.records[&job.spec.index].start;
    }
    let references: Vec<(MemberRecord, Vec<MemberRecord>)> = jobs
        .par_iter()
        .map(|job| {
            let twins = reference_twins(job, &sweep.plan, &tol.perturbations_um);
            (sweep_member::<f64>(job, &sweep.plan), twins)
        })
        .collect();
    references
        .into_iter()
        .map(|(reference, twins)| {
            let candidate = kept.records[&reference.spec.index].clone();
            let check = compare(&candidate, &reference, &twins, tol);
            Checked {
                reference,
                candidate,
                check,
            }
        })
        .collect()
}

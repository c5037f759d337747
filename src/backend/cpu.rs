//! The CPU reference: one trajectory, generic over f32/f64, and the sweep
//! backend that runs members in parallel (rayon) in f64: [`LANES`] members of
//! one model setting at a time in SIMD lanes (`backend::lanes`), the others
//! one by one, both with the excitation read from stage tables. The reference
//! itself ([`sweep_member`]) evaluates the excitation at every stage, as the
//! model states it, and is what the check compares with.

use rayon::prelude::*;

use super::lanes::{lanes_apply, sweep_lanes_until, LaneKey, LANES};
use crate::analysis::lyapunov::Shadow;
use crate::analysis::{Record, Trajectory};
use crate::integrate::{member_start, run, run_until, Diverged, StageTable, Stages, Start};
use crate::model::{Config, Params, Real};
use crate::sweep::{
    Backend, BackendError, BackendInfo, MemberJob, MemberRecord, RawAccumulator, RunPlan, StopToken,
};

/// Integrates the configured transient and records the configured cycles.
/// `config` must have passed [`Config::validate`].
pub fn simulate<T: Real>(config: &Config) -> Result<Trajectory, Diverged> {
    simulate_from::<T>(config, &Start::Equilibrium)
}

/// [`simulate`] from `start` (a sweep member's start, or a whole state):
/// the state [`member_start`] makes of it, as the member integrates from.
pub fn simulate_from<T: Real>(config: &Config, start: &Start) -> Result<Trajectory, Diverged> {
    let params = Params::<T>::new(config);
    let recorded = config.run.recorded_cycles as u64;
    let mut records = Vec::with_capacity(recorded as usize * params.steps_per_cycle as usize);
    run(
        &params,
        member_start(&params, start),
        config.run.transient_cycles as u64,
        recorded,
        None,
        |sample| {
            records.push(Record::new(
                sample.cycle,
                sample.step,
                sample.state,
                sample.snapshot,
                &params,
            ))
        },
    )?;
    Ok(Trajectory {
        records,
        steps_per_cycle: params.steps_per_cycle,
        static_force_n: params.static_force_n.to_f64(),
        period_s: params.period_s,
    })
}

/// One member of a sweep on the CPU, in precision `T`: the same accumulation as
/// the GPU kernel, through [`RawAccumulator::record`].
pub fn sweep_member<T: Real>(job: &MemberJob, plan: &RunPlan) -> MemberRecord {
    sweep_member_from::<T>(job, plan, 0.0)
}

/// As [`sweep_member`], with the initial r moved by `perturbation_um`: the twin
/// run that tells how reproducible a member is.
pub fn sweep_member_from<T: Real>(
    job: &MemberJob,
    plan: &RunPlan,
    perturbation_um: f64,
) -> MemberRecord {
    member_run::<T>(job, plan, perturbation_um, false)
}

/// As [`sweep_member`] in f64 with the excitation read from the member's
/// stage table: the same bits (the table holds what the model evaluates at
/// each stage phase), without the sines of every step. The CPU backend's path
/// for members that do not run in lanes.
pub fn sweep_member_tabled(job: &MemberJob, plan: &RunPlan) -> MemberRecord {
    sweep_member_tabled_until(job, plan, &StopToken::new())
        .expect("invariant: a fresh token is never requested")
}

/// [`sweep_member_tabled`], looking at `stop` before each mesh cycle: None
/// once it is requested.
pub fn sweep_member_tabled_until(
    job: &MemberJob,
    plan: &RunPlan,
    stop: &StopToken,
) -> Option<MemberRecord> {
    member_run_until::<f64>(job, plan, 0.0, true, stop)
}

fn member_run<T: Real>(
    job: &MemberJob,
    plan: &RunPlan,
    perturbation_um: f64,
    tabled: bool,
) -> MemberRecord {
    member_run_until::<T>(job, plan, perturbation_um, tabled, &StopToken::new())
        .expect("invariant: a fresh token is never requested")
}

fn member_run_until<T: Real>(
    job: &MemberJob,
    plan: &RunPlan,
    perturbation_um: f64,
    tabled: bool,
    stop: &StopToken,
) -> Option<MemberRecord> {
    let params = Params::<T>::new(&job.config);
    let table = tabled.then(|| StageTable::new(&params));
    let stages = table.as_ref().map_or(Stages::Evaluated, Stages::Table);
    let mut acc = RawAccumulator::for_plan(plan);
    let mut start = member_start(&params, &job.start);
    start[crate::sweep::starts::R] += T::c(perturbation_um);
    let (transient, recorded) = (plan.transient_cycles as u64, plan.recorded_cycles as u64);
    let mut shadow = plan
        .lyapunov
        .map(|shadow_plan| Shadow::new(shadow_plan, (transient, recorded)));
    let outcome = run_until(
        &params,
        stages,
        start,
        (transient, recorded),
        shadow
            .as_mut()
            .map(|shadow| shadow as &mut dyn crate::integrate::Companion<T>),
        |sample| {
            let common = crate::integrate::common_mode(sample.state);
            acc.record(sample.step, common, sample.snapshot)
        },
        &|| !stop.is_requested(),
    );
    match outcome {
        Ok(None) => return None,
        Ok(Some(end)) => {
            acc.final_state = Some(std::array::from_fn(|i| end[i].to_f64()));
            acc.lyapunov_sum = shadow.and_then(|shadow| shadow.sums())
        }
        Err(diverged) => acc.diverged_cycle = Some(diverged.cycle),
    }
    Some(MemberRecord::new(
        job,
        &acc,
        plan,
        params.static_force_n.to_f64(),
        params.velocity_to_m_per_s(),
        params.period_s,
    ))
}

/// The twins of a member's f64 reference that measure how reproducible it is:
/// f64 runs from the initial r moved by each of `perturbations_um`, and the
/// unperturbed run in f32 (what the GPU's precision alone does to it).
pub fn reference_twins(
    job: &MemberJob,
    plan: &RunPlan,
    perturbations_um: &[f64],
) -> Vec<MemberRecord> {
    let mut twins: Vec<MemberRecord> = perturbations_um
        .iter()
        .map(|&d| sweep_member_from::<f64>(job, plan, d))
        .collect();
    twins.push(sweep_member::<f32>(job, plan));
    twins
}

/// Members per rayon thread in one CPU chunk. A chunk is the unit the
/// pipeline streams to the file; a Ctrl-C keeps its finished units and drops
/// the units in flight (at most one lane group per thread). It must
/// hold several lane groups per thread: members differ in cost (a diverged
/// one stops early, a shadowed one costs twice), and at the end of each chunk
/// the threads wait for their slowest group, so with k groups per thread the
/// cores idle for about 1/(2k) of a chunk's time. Two groups of [`LANES`]
/// keep chunks small (docs/RELIABILITY.md); 8 groups, when a stop dropped
/// the whole chunk in flight, lost a 64-member chunk of a 71-member sweep
/// to a Ctrl-C halfway (`reliability_runs`). The records do not depend on it.
pub const CPU_MEMBERS_PER_THREAD: usize = 2 * LANES;

/// The units of work of a CPU chunk: groups of at most [`LANES`] members that
/// share a [`LaneKey`] and may run in lanes, and single members (the time WM
/// argument, a Lyapunov shadow) that take the scalar tabled path.
fn work_units(jobs: &[MemberJob], plan: &RunPlan) -> Vec<(bool, Vec<usize>)> {
    let mut lanes: Vec<(LaneKey, Vec<usize>)> = Vec::new();
    let mut units = Vec::new();
    for (i, job) in jobs.iter().enumerate() {
        let p = Params::<f64>::new(&job.config);
        if !lanes_apply(&p, plan) {
            units.push((false, vec![i]));
            continue;
        }
        let key = LaneKey::of(&p);
        match lanes.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => lanes.push((key, vec![i])),
        }
    }
    for (_, members) in lanes {
        units.extend(members.chunks(LANES).map(|group| (true, group.to_vec())));
    }
    units
}

/// The CPU sweep backend: f64, members in parallel on every core, in chunks
/// of [`CPU_MEMBERS_PER_THREAD`] members per thread.
#[derive(Clone, Debug, Default)]
pub struct CpuBackend;

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "cpu".to_string(),
            adapter: format!(
                "CPU, {} threads, {LANES} members per thread in f64 SIMD lanes",
                rayon::current_num_threads()
            ),
            precision: "f64".to_string(),
        }
    }

    fn max_chunk_members(&self, _plan: &RunPlan) -> usize {
        rayon::current_num_threads() * CPU_MEMBERS_PER_THREAD
    }

    /// Each thread's unit holds its tables at once: in lanes, the four
    /// members' `StageTable<f64>` (48 bytes a stage phase each) and their
    /// interleaved copy (224), 416 bytes a stage phase (measured: 54.5 MB
    /// of peak RSS for one unit at 65,536 steps per cycle, 54.5 counted);
    /// one table on the scalar path (the Lyapunov shadow).
    fn stage_table_bytes(&self, plan: &RunPlan, members: u64, _tables: u64) -> u64 {
        let per_phase: u64 = if plan.lyapunov.is_some() { 48 } else { 416 };
        let units = (rayon::current_num_threads() as u64).min(members);
        (2 * plan.steps_per_cycle as u64 + 1) * per_phase * units
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        self.integrate_until(jobs, plan, progress, &StopToken::new())
    }

    fn integrate_until(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        stop: &StopToken,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        // A stop request skips the units not yet started and drops the units
        // in flight; the units finished before it are kept.
        let done: Vec<Option<(Vec<usize>, Vec<MemberRecord>)>> = work_units(jobs, plan)
            .into_par_iter()
            .map(|(in_lanes, members)| {
                if stop.is_requested() {
                    return None;
                }
                // A unit looks at the stop before each mesh cycle too, so a
                // long transient stops within a cycle.
                let records = if in_lanes {
                    let group: Vec<&MemberJob> = members.iter().map(|&i| &jobs[i]).collect();
                    sweep_lanes_until(&group, plan, stop)?
                } else {
                    vec![sweep_member_tabled_until(&jobs[members[0]], plan, stop)?]
                };
                progress(plan.member_steps() * records.len() as u64);
                Some((members, records))
            })
            .collect();
        let mut records: Vec<Option<MemberRecord>> = vec![None; jobs.len()];
        for (members, group) in done.into_iter().flatten() {
            for (i, record) in members.into_iter().zip(group) {
                records[i] = Some(record);
            }
        }
        if stop.is_requested() || records.iter().any(Option::is_none) {
            return Err(BackendError::StoppedAfter(
                records.into_iter().flatten().collect(),
            ));
        }
        Ok(records
            .into_iter()
            .map(|r| r.expect("invariant: every member belongs to one unit"))
            .collect())
    }
}

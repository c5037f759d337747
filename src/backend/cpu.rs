//! The CPU reference: one trajectory, generic over f32/f64, and the sweep
//! backend that runs members in parallel (rayon) in f64.

use rayon::prelude::*;

use crate::analysis::lyapunov::Shadow;
use crate::analysis::{Record, Trajectory};
use crate::integrate::{initial_state, member_start, run, Diverged};
use crate::model::{Config, Params, Real};
use crate::sweep::{
    stop_requested, Backend, BackendError, BackendInfo, MemberJob, MemberRecord, RawAccumulator,
    RunPlan,
};

/// Integrates the configured transient and records the configured cycles.
/// `config` must have passed [`Config::validate`].
pub fn simulate<T: Real>(config: &Config) -> Result<Trajectory, Diverged> {
    let params = Params::<T>::new(config);
    let recorded = config.run.recorded_cycles as u64;
    let mut records = Vec::with_capacity(recorded as usize * params.steps_per_cycle as usize);
    run(
        &params,
        initial_state(&params),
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
    let params = Params::<T>::new(&job.config);
    let mut acc = RawAccumulator::for_plan(plan);
    let mut start = member_start(&params, &job.start);
    start[crate::sweep::starts::R] += T::c(perturbation_um);
    let (transient, recorded) = (plan.transient_cycles as u64, plan.recorded_cycles as u64);
    let mut shadow = plan
        .lyapunov
        .map(|shadow_plan| Shadow::new(shadow_plan, transient));
    let outcome = run(
        &params,
        start,
        transient,
        recorded,
        shadow.as_mut(),
        |sample| acc.record(sample.step, sample.snapshot),
    );
    match outcome {
        Ok(end) => {
            acc.final_state = Some(std::array::from_fn(|i| end[i].to_f64()));
            acc.lyapunov_sum = shadow
                .filter(|shadow| !shadow.failed)
                .map(|shadow| (shadow.log_sum, shadow.cycles))
        }
        Err(diverged) => acc.diverged_cycle = Some(diverged.cycle),
    }
    MemberRecord::new(
        job,
        &acc,
        plan,
        params.static_force_n.to_f64(),
        params.velocity_to_m_per_s(),
        params.period_s,
    )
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

/// Members per rayon thread in one CPU chunk. A chunk is the unit that an
/// interruption drops and the pipeline streams to the file, so it should be
/// small: at most this many members per thread are lost to a Ctrl-C. It must
/// not be 1: members differ in cost (a diverged one stops early, a shadowed
/// one costs twice), and at the end of each chunk the threads wait for its
/// slowest member, so with k members per thread the cores idle for about
/// 1/(2k) of a chunk's time; 8 keeps that near 6 % while an interrupt loses
/// at most 8 members' time on each core. The records do not depend on it.
pub const CPU_MEMBERS_PER_THREAD: usize = 8;

/// The CPU sweep backend: f64, members in parallel on every core, in chunks
/// of [`CPU_MEMBERS_PER_THREAD`] members per thread.
#[derive(Clone, Debug, Default)]
pub struct CpuBackend;

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "cpu".to_string(),
            adapter: format!("CPU reference, {} threads", rayon::current_num_threads()),
            precision: "f64".to_string(),
        }
    }

    fn max_chunk_members(&self, _plan: &RunPlan) -> usize {
        rayon::current_num_threads() * CPU_MEMBERS_PER_THREAD
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        // A stop request skips the members not yet started and drops the chunk.
        let records: Option<Vec<MemberRecord>> = jobs
            .par_iter()
            .map(|job| {
                if stop_requested() {
                    return None;
                }
                let record = sweep_member::<f64>(job, plan);
                progress(plan.member_steps());
                Some(record)
            })
            .collect();
        match records {
            Some(records) if !stop_requested() => Ok(records),
            _ => Err(BackendError::Stopped),
        }
    }
}

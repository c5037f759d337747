//! The GPU as a sweep [`Backend`]: chunks on the device of a
//! [`GpuContext`], stopping between dispatches when asked.

use super::{GpuContext, Grouping};
use crate::sweep::{Backend, BackendError, BackendInfo, MemberJob, MemberRecord, RunPlan};

/// The sweep backend over a [`GpuContext`].
pub struct GpuBackend {
    pub context: GpuContext,
}

impl GpuBackend {
    pub fn new(context: GpuContext) -> GpuBackend {
        GpuBackend { context }
    }
}

impl Backend for GpuBackend {
    fn info(&self) -> BackendInfo {
        let s = &self.context.summary;
        BackendInfo {
            backend: "gpu".to_string(),
            adapter: format!(
                "{} ({:?}, {:?}, {})",
                s.name, s.device_type, s.backend, s.driver
            ),
            precision: self.context.precision.name().to_string(),
        }
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        self.context.max_chunk_members(plan)
    }

    fn stage_table_bytes(&self, plan: &RunPlan, _members: u64, tables: u64) -> u64 {
        self.context.stage_table_bytes(plan, tables)
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        self.integrate_until(jobs, plan, progress, &crate::sweep::StopToken::new())
    }

    fn integrate_until(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        stop: &crate::sweep::StopToken,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        self.context
            .integrate_grouped(jobs, plan, progress, Grouping::PerModel, stop)
    }
}

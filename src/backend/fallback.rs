//! Choosing a backend (docs/ARCHITECTURE.md, "The data path of one sweep")
//! and surviving a device fault: [`open`] takes a GPU adapter when wgpu finds
//! one and the CPU otherwise, with a notice; [`FallbackBackend`] re-runs a
//! chunk whose device failed on the CPU reference and keeps the CPU for the
//! rest of the sweep. One process opens one backend (one GPU context) and
//! passes it down.

use super::cpu::CpuBackend;
use super::gpu::{DeviceOptions, GpuBackend, GpuContext};
use crate::sweep::{
    Backend, BackendError, BackendInfo, MemberJob, MemberRecord, RunPlan, StopToken,
};

/// Which backend a caller asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendKind {
    /// A GPU adapter (a real one before a software one), else the CPU with a notice.
    Auto,
    /// A GPU adapter or an error.
    Gpu,
    /// The CPU f64 reference on every core.
    Cpu,
}

/// No backend of the kind asked for.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// `BackendKind::Gpu` where wgpu finds no adapter.
    #[error("wgpu finds no GPU adapter (see `gearsweep devices`; for lavapipe install mesa-vulkan-drivers libvulkan1)")]
    NoAdapter,
    /// `BackendKind::Cpu` with the f32 kernel asked for: the CPU backend is
    /// the f64 reference.
    #[error("the CPU backend integrates in f64; f32 is the GPU kernel's precision (ask for f64 or auto)")]
    F32OnCpu,
    #[error(transparent)]
    Backend(#[from] BackendError),
}

/// Opens the backend `kind` asks for, wrapped in a [`FallbackBackend`]. With
/// `Auto` and no usable adapter, the CPU backend, and the notice that says so.
pub fn open(kind: BackendKind) -> Result<(FallbackBackend, Option<String>), OpenError> {
    open_with(kind, &OpenOptions::default())
}

/// What opening a backend may be told; the edges (the binary, the Python
/// package) fill it from the environment ([`OpenOptions::from_vars`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpenOptions {
    pub device: DeviceOptions,
    /// For the tests of the fall-back only: the GPU fails every chunk after
    /// this many have succeeded, as a lost device would ([`FaultAfter`]).
    pub inject_device_fault_after: Option<u32>,
}

impl OpenOptions {
    /// The device options ([`DeviceOptions::from_vars`]) and
    /// `GEARSWEEP_INJECT_DEVICE_FAULT=N` from the variables `lookup` finds.
    pub fn from_vars(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<OpenOptions, crate::model::InvalidParameter> {
        let fault = match lookup("GEARSWEEP_INJECT_DEVICE_FAULT") {
            None => None,
            Some(text) => Some(text.parse().map_err(|_| {
                crate::model::InvalidParameter::new(
                    "GEARSWEEP_INJECT_DEVICE_FAULT",
                    &text,
                    "a number of chunks (0 to 4294967295)",
                )
            })?),
        };
        Ok(OpenOptions {
            device: DeviceOptions::from_vars(lookup)?,
            inject_device_fault_after: fault,
        })
    }
}

/// [`open`] as `options` say.
pub fn open_with(
    kind: BackendKind,
    options: &OpenOptions,
) -> Result<(FallbackBackend, Option<String>), OpenError> {
    let gpu = |context: GpuContext| -> Box<dyn Backend> {
        let backend = GpuBackend::new(context);
        match options.inject_device_fault_after {
            Some(after) => Box::new(FaultAfter::new(backend, after)),
            None => Box::new(backend),
        }
    };
    if kind == BackendKind::Cpu && options.device.precision == Some(super::gpu::Precision::F32) {
        return Err(OpenError::F32OnCpu);
    }
    let (primary, notice): (Box<dyn Backend>, Option<String>) = match kind {
        BackendKind::Cpu => (Box::new(CpuBackend), None),
        BackendKind::Gpu => match GpuContext::with_options(&options.device)? {
            Some(context) => (gpu(context), None),
            None => return Err(OpenError::NoAdapter),
        },
        BackendKind::Auto => match GpuContext::with_options(&options.device) {
            Ok(Some(context)) => (gpu(context), None),
            Ok(None) => (
                Box::new(CpuBackend),
                Some("no GPU adapter found; running on the CPU backend (f64)".to_string()),
            ),
            Err(error) => (
                Box::new(CpuBackend),
                Some(format!(
                    "the GPU adapter cannot run the kernel ({error}); running on the CPU backend (f64)"
                )),
            ),
        },
    };
    Ok((FallbackBackend::new(primary), notice))
}

/// The chosen backend, falling back to the CPU reference for the rest of the
/// sweep when the device fails (lost, out of memory, a kernel that does not
/// build): the failed chunk is re-run on the CPU, completed chunks are kept,
/// and a notice says so ([`Backend::take_notices`]).
pub struct FallbackBackend {
    primary: Box<dyn Backend>,
    cpu: Option<CpuBackend>,
    notices: Vec<String>,
}

impl FallbackBackend {
    pub fn new(primary: Box<dyn Backend>) -> FallbackBackend {
        FallbackBackend {
            primary,
            cpu: None,
            notices: Vec::new(),
        }
    }

    /// Back on the primary backend: a later job (another call of a Python
    /// session that keeps its backend) tries the device again rather than
    /// staying on the CPU after an earlier job's device fault.
    pub fn retry_primary(&mut self) {
        self.cpu = None;
        self.notices.clear();
    }

    /// Whether a device fault moved the sweep to the CPU.
    pub fn fell_back(&self) -> bool {
        self.cpu.is_some()
    }
}

impl Backend for FallbackBackend {
    fn info(&self) -> BackendInfo {
        let mut info = self.primary.info();
        if self.cpu.is_some() {
            info.backend = format!("{}, then cpu after a device fault", info.backend);
            info.precision = format!("{}, then f64", info.precision);
        }
        info
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        match &self.cpu {
            Some(cpu) => cpu.max_chunk_members(plan),
            None => self.primary.max_chunk_members(plan),
        }
    }

    fn stage_table_bytes(&self, plan: &RunPlan, members: u64, tables: u64) -> u64 {
        match &self.cpu {
            Some(cpu) => cpu.stage_table_bytes(plan, members, tables),
            None => self.primary.stage_table_bytes(plan, members, tables),
        }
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
        if let Some(cpu) = self.cpu.as_mut() {
            return cpu.integrate_until(jobs, plan, progress, stop);
        }
        match self.primary.integrate_until(jobs, plan, progress, stop) {
            Err(BackendError::Device(error)) => {
                self.notices.push(format!(
                    "device fault ({error}); members from {} on run on the CPU backend (f64)",
                    jobs.first().map(|j| j.spec.index).unwrap_or(0)
                ));
                let cpu = self.cpu.insert(CpuBackend);
                cpu.integrate_until(jobs, plan, progress, stop)
            }
            other => other,
        }
    }

    fn take_notices(&mut self) -> Vec<String> {
        let mut notices = std::mem::take(&mut self.notices);
        notices.extend(self.primary.take_notices());
        notices
    }
}

/// A backend that fails every chunk after `after` have succeeded, as a lost
/// device would: the tests of the fall-back to the CPU inject it through
/// [`OpenOptions::inject_device_fault_after`]. No production backend has
/// such a branch.
pub struct FaultAfter<B> {
    inner: B,
    left: u32,
}

impl<B: Backend> FaultAfter<B> {
    pub fn new(inner: B, after: u32) -> FaultAfter<B> {
        FaultAfter { inner, left: after }
    }
}

impl<B: Backend> Backend for FaultAfter<B> {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        self.inner.max_chunk_members(plan)
    }

    fn stage_table_bytes(&self, plan: &RunPlan, members: u64, tables: u64) -> u64 {
        self.inner.stage_table_bytes(plan, members, tables)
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
        if self.left == 0 {
            return Err(BackendError::Device(
                "injected device fault (GEARSWEEP_INJECT_DEVICE_FAULT)".to_string(),
            ));
        }
        self.left -= 1;
        self.inner.integrate_until(jobs, plan, progress, stop)
    }

    fn take_notices(&mut self) -> Vec<String> {
        self.inner.take_notices()
    }
}

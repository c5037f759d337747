//! The WGSL ensemble backend (wgpu 30): one member per invocation, the state and
//! the accumulators kept on the device between dispatches of a bounded number of
//! mesh cycles, read back once per chunk.
//!
//! The seam takes `&Device, &Queue` through [`GpuContext`], so tests, benches and
//! sweeps reuse one context and one compiled pipeline.

pub mod adapter;
pub mod backend;
pub mod kernel;
pub mod layout;
mod probe;
pub mod real64;
pub mod shader;

use std::sync::{Arc, Mutex};

use wgpu::util::DeviceExt;

use crate::model::geometry::GearGeometry;
use crate::model::params::{mesh_period_s, UM_PER_M};
use crate::model::Params;
use crate::sweep::{BackendError, MemberJob, MemberRecord, RunPlan};
use layout::{DispatchValues, Layout, TooManyWmTerms};
use shader::WORKGROUP_SIZE;

use adapter::{adapters, instance};
pub use adapter::{auto_precision, list_adapters, AdapterSummary, DeviceOptions};
pub use backend::GpuBackend;
pub use kernel::{kernel_constants, Grouping, ModelKernel, WmTerms};
use kernel::{storage_entry, sweep_pipeline, Specialisation};
pub use layout::Precision;

/// A member the kernel cannot hold is unsupported, not a device fault (the
/// sweep falls back to the CPU only for the latter).
impl From<TooManyWmTerms> for BackendError {
    fn from(error: TooManyWmTerms) -> Self {
        BackendError::Unsupported(error.to_string())
    }
}

/// A device, its queue and the compiled sweep pipeline.
pub struct GpuContext {
    pub summary: AdapterSummary,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    limits: wgpu::Limits,
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    /// The sweep pipeline per specialisation, built on first use.
    pipelines: Mutex<std::collections::HashMap<Specialisation, wgpu::ComputePipeline>>,
    layout: wgpu::BindGroupLayout,
    /// The first uncaptured device error, if any (validation, out of memory, loss).
    fault: Arc<Mutex<Option<String>>>,
    /// Where the sweep kernels read the WM terms ([`WmTerms::for_adapter`];
    /// the tests set both).
    pub wm_terms: WmTerms,
    /// The kernel's scalar: every buffer and the module are of this precision.
    pub precision: Precision,
}

impl GpuContext {
    /// The best adapter, or `None` when wgpu finds none.
    pub fn new() -> Result<Option<GpuContext>, BackendError> {
        GpuContext::with_options(&DeviceOptions::default())
    }

    /// The best adapter `options` allow, opened as they say.
    pub fn with_options(options: &DeviceOptions) -> Result<Option<GpuContext>, BackendError> {
        let instance = instance();
        match adapters(&instance, options).into_iter().next() {
            Some(adapter) => {
                GpuContext::open(adapter, options.wm_terms, options.precision).map(Some)
            }
            None => Ok(None),
        }
    }

    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<GpuContext, BackendError> {
        GpuContext::open(adapter, None, Some(Precision::F32))
    }

    fn open(
        adapter: wgpu::Adapter,
        wm_terms: Option<WmTerms>,
        precision: Option<Precision>,
    ) -> Result<GpuContext, BackendError> {
        let summary = AdapterSummary::new(&adapter);
        let precision = precision.unwrap_or_else(|| adapter::auto_precision(&summary));
        if precision == Precision::F64 && !summary.shader_f64 {
            return Err(BackendError::Unsupported(format!(
                "--precision f64 needs an adapter with SHADER_F64, and {} has none (use --precision f32 or --backend cpu)",
                summary.name
            )));
        }
        let limits = adapter.limits();
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("gearsweep"),
            required_features: match precision {
                Precision::F32 => wgpu::Features::empty(),
                Precision::F64 => wgpu::Features::SHADER_F64,
            },
            required_limits: limits.clone(),
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| BackendError::Device(format!("cannot open {}: {e}", summary.name)))?;
        let fault = Arc::new(Mutex::new(None::<String>));
        let sink = fault.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| error.to_string());
            }
        }));

        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let descriptor = wgpu::ShaderModuleDescriptor {
            label: Some("gearsweep sweep kernel"),
            source: wgpu::ShaderSource::Wgsl(shader::kernel_source_for(precision).into()),
        };
        // SAFETY: every index in the kernel is in bounds by construction — WM
        // groups ≤ WM_GROUPS (checked by MemberParamsGpu::new), member < member_count
        // ≤ the buffers' length, Poincaré slots < K, meshing-state slots < 3 — and
        // every loop is bounded by a count the host sets. Dropping wgpu's runtime
        // bounds checks and loop bounding made no measurable difference on
        // lavapipe (docs/PERFORMANCE.md); it stays because the indices are safe.
        let module = unsafe {
            device.create_shader_module_trusted(descriptor, wgpu::ShaderRuntimeChecks::unchecked())
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gearsweep sweep bindings"),
            entries: &[
                storage_entry(0, true),
                storage_entry(1, false),
                storage_entry(2, false),
                storage_entry(4, true),
                storage_entry(5, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gearsweep sweep layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let wm_terms = WmTerms::for_adapter(&summary, wm_terms);
        let first = Specialisation {
            shadow: false,
            series: false,
            model: ModelKernel::GENERIC,
            wm_terms,
        };
        let pipeline = sweep_pipeline(&device, &pipeline_layout, &module, first);
        // (The other specialisations compile on first use.)
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(BackendError::Device(format!(
                "the kernel does not build on {}: {error}",
                summary.name
            )));
        }
        Ok(GpuContext {
            summary,
            device,
            queue,
            limits,
            module,
            pipeline_layout,
            pipelines: Mutex::new([(first, pipeline)].into_iter().collect()),
            layout,
            fault,
            wm_terms,
            precision,
        })
    }

    /// The kernel's bind group: params, states, Poincaré rings, dispatch info,
    /// stage tables, series (bindings 0–5 of shaders/sweep.wgsl).
    pub(super) fn bind_group(&self, label: &str, buffers: [&wgpu::Buffer; 6]) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(binding, buffer)| wgpu::BindGroupEntry {
                binding: binding as u32,
                resource: buffer.as_entire_binding(),
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// The pipeline of one specialisation.
    fn pipeline(&self, key: Specialisation) -> Result<wgpu::ComputePipeline, BackendError> {
        let mut pipelines = self
            .pipelines
            .lock()
            .map_err(|_| BackendError::Device("pipeline cache poisoned".to_string()))?;
        if let Some(pipeline) = pipelines.get(&key) {
            return Ok(pipeline.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = sweep_pipeline(&self.device, &self.pipeline_layout, &self.module, key);
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(BackendError::Device(format!(
                "the kernel does not build on {}: {error}",
                self.summary.name
            )));
        }
        pipelines.insert(key, pipeline.clone());
        Ok(pipeline)
    }

    fn check_fault(&self) -> Result<(), BackendError> {
        match self.fault.lock().ok().and_then(|slot| slot.clone()) {
            Some(error) => Err(BackendError::Device(error)),
            None => Ok(()),
        }
    }

    pub(super) fn wait(&self) -> Result<(), BackendError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| BackendError::Device(format!("device poll failed: {e}")))?;
        self.check_fault()
    }

    /// Members per chunk: the storage-binding and buffer limits, the workgroup
    /// count limit and a 1 GiB budget for the chunk's buffers.
    pub fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        let (params, state) = self.member_bytes();
        let real = self.real_bytes();
        let per_member = [
            params,
            state,
            2 * real * plan.poincare_k.max(1) as u64,
            (real * plan.series_len() as u64).max(real),
        ];
        let binding = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        let by_binding = per_member.iter().map(|b| binding / b).min().unwrap_or(1);
        let by_workgroups =
            self.limits.max_compute_workgroups_per_dimension as u64 * WORKGROUP_SIZE as u64;
        // Host and device bytes a member of the chunk holds: params, state,
        // Poincaré ring and DTE series with their read-back copies, and its
        // record (K points of 16 bytes, the series widened to f64). A software
        // adapter shares the host's memory and cores and gains nothing from
        // huge chunks: 16 MiB (3,500 members with 100 Poincaré points, 7,500
        // with 20: enough work for every thread, and reached by a
        // 10,000-member sweep already, so host memory does not grow with the
        // sweep); a real GPU needs ~1e5 members in flight: 1 GiB.
        let total_per_member = per_member[0]
            + 2 * (per_member[1] + per_member[2] + per_member[3])
            + 16 * plan.poincare_k as u64
            + 8 * plan.series_len() as u64
            + 256;
        let budget: u64 = if self.summary.is_software() {
            16 << 20
        } else {
            1 << 30
        };
        let by_budget = budget / total_per_member;
        by_binding.min(by_workgroups).min(by_budget).max(1) as usize
    }

    /// Host bytes of a chunk's stage tables, `tables` distinct ones (members
    /// that share a table key share one, `Upload::new`), 32 bytes a stage
    /// phase each in the upload and as many in the staging copy of the
    /// buffer's initial contents, and on a software adapter, whose device
    /// memory is the host's, in the buffer too: 96 bytes. Measured on
    /// lavapipe (peak RSS above the same sweep at 128 steps, `--cycles 2
    /// --transient 0 --steps-per-cycle 65536`, MB of 10^6 bytes): one table
    /// (a speed axis) 12.6 MB (12.6 counted), 8 (`--ra 0.1:0.8:0.1`) 105 MB
    /// (101), 24 306 MB (302), 60 607 MB (755). Not measured on a GPU with
    /// memory of its own.
    pub fn stage_table_bytes(&self, plan: &RunPlan, tables: u64) -> u64 {
        let phases = 2 * plan.steps_per_cycle as u64 + 1;
        let per_phase: u64 = if self.summary.is_software() { 96 } else { 64 };
        phases.saturating_mul(per_phase).saturating_mul(tables)
    }

    /// Cycles per dispatch: the plan's, within llvmpipe's loop cap on software adapters.
    fn dispatch_cycles(&self, plan: &RunPlan, wm_groups: u32) -> u32 {
        if self.summary.is_software() {
            shader::software_dispatch_cycles(plan.dispatch_cycles, plan.steps_per_cycle, wm_groups)
        } else {
            plan.dispatch_cycles
        }
    }

    /// Bytes of one member's parameters and of its state, in this context's precision.
    fn member_bytes(&self) -> (u64, u64) {
        let sizes = match self.precision {
            Precision::F32 => (
                std::mem::size_of::<layout::single::MemberParamsGpu>(),
                std::mem::size_of::<layout::single::MemberStateGpu>(),
            ),
            Precision::F64 => (
                std::mem::size_of::<layout::double::MemberParamsGpu>(),
                std::mem::size_of::<layout::double::MemberStateGpu>(),
            ),
        };
        (sizes.0 as u64, sizes.1 as u64)
    }

    /// Bytes of the kernel's scalar.
    fn real_bytes(&self) -> u64 {
        match self.precision {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }

    /// Device bytes per member, excluding the Poincaré storage: parameters and
    /// state (the read-back copy of the state counted too).
    pub fn device_bytes_per_member(&self) -> usize {
        let (params, state) = self.member_bytes();
        (params + 2 * state) as usize
    }

    pub(super) fn read_back<T: bytemuck::Pod>(
        &self,
        source: &wgpu::Buffer,
        bytes: u64,
    ) -> Result<Vec<T>, BackendError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gearsweep read-back"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        encoder.copy_buffer_to_buffer(source, 0, &staging, 0, bytes);
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = sender.send(result);
        });
        self.wait()?;
        receiver
            .recv()
            .map_err(|_| BackendError::Device("read-back callback never ran".to_string()))?
            .map_err(|e| BackendError::Device(format!("cannot map the read-back buffer: {e}")))?;
        let data = {
            let view = staging
                .get_mapped_range(..)
                .map_err(|e| BackendError::Device(format!("cannot read the mapped buffer: {e}")))?;
            bytemuck::cast_slice::<u8, T>(&view).to_vec()
        };
        staging.unmap();
        Ok(data)
    }

    /// Integrates `jobs` for `plan`: uploads parameters and initial states, runs
    /// dispatches of `plan.dispatch_cycles` cycles, reads the accumulators back.
    /// The members of each model run on the kernel specialised for it.
    pub fn integrate(
        &self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        let stop = crate::sweep::StopToken::new();
        self.integrate_grouped(jobs, plan, progress, Grouping::PerModel, &stop)
    }

    /// As [`GpuContext::integrate`], with the members grouped as `grouping`
    /// says. The groups of a chunk have buffers of their own and are
    /// dispatched together, one pass per group, so they may overlap on the
    /// device; the records come back in the order of `jobs`. `stop` is looked
    /// at before each dispatch.
    pub fn integrate_grouped(
        &self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        grouping: Grouping,
        stop: &crate::sweep::StopToken,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        match self.precision {
            Precision::F32 => self.integrate_in::<f32>(jobs, plan, progress, grouping, stop),
            Precision::F64 => self.integrate_in::<f64>(jobs, plan, progress, grouping, stop),
        }
    }

    /// [`GpuContext::integrate_grouped`] with the buffers of scalar `F`.
    fn integrate_in<F: Layout>(
        &self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        grouping: Grouping,
        stop: &crate::sweep::StopToken,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        if jobs.is_empty() {
            return Ok(Vec::new());
        }
        let mut groups: Vec<(ModelKernel, Vec<usize>)> = Vec::new();
        for (i, job) in jobs.iter().enumerate() {
            let kernel = match grouping {
                Grouping::PerModel => {
                    ModelKernel::of(job.config.run.model, job.config.surface.wm_argument)
                }
                Grouping::Generic => ModelKernel::GENERIC,
            };
            match groups.iter_mut().find(|(k, _)| *k == kernel) {
                Some((_, members)) => members.push(i),
                None => groups.push((kernel, vec![i])),
            }
        }
        let mut chunk = Vec::with_capacity(groups.len());
        for (kernel, members) in &groups {
            let group_jobs: Vec<&MemberJob> = members.iter().map(|&i| &jobs[i]).collect();
            let upload = Upload::new::<F>(&group_jobs)?;
            let buffers = self.allocate(&upload, plan)?;
            chunk.push((*kernel, upload, buffers));
        }
        self.dispatch_all::<F>(&chunk, plan, progress, stop)?;
        let mut records: Vec<Option<MemberRecord>> = vec![None; jobs.len()];
        for ((_, members), (_, _, buffers)) in groups.iter().zip(&chunk) {
            let group_jobs: Vec<&MemberJob> = members.iter().map(|&i| &jobs[i]).collect();
            for (&i, record) in
                members
                    .iter()
                    .zip(self.read_records::<F>(buffers, &group_jobs, plan)?)
            {
                records[i] = Some(record);
            }
        }
        Ok(records
            .into_iter()
            .map(|r| r.expect("invariant: every member belongs to one group"))
            .collect())
    }

    /// The chunk's buffers, inside an out-of-memory error scope.
    fn allocate(&self, upload: &Upload, plan: &RunPlan) -> Result<ChunkBuffers, BackendError> {
        let n = upload.members as u64;
        let real = self.real_bytes();
        let poincare_bytes = (n * plan.poincare_k as u64 * 2 * real).max(2 * real);
        let series_bytes = (n * plan.series_len() as u64 * real).max(real);
        // A buffer over the device's limits is a validation error (which wgpu
        // would report as uncaptured), not an out-of-memory one: refuse it here.
        let limit = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        for (what, bytes) in [("Poincaré", poincare_bytes), ("DTE series", series_bytes)] {
            if bytes > limit {
                return Err(BackendError::OutOfMemory(format!(
                    "the {what} buffer of {n} member(s) needs {bytes} bytes, and the device allows {limit} per buffer"
                )));
            }
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let init = |label, contents: &[u8], usage| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage,
                })
        };
        let empty = |label, size, usage| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let read_back = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let params = init(
            "gearsweep params",
            &upload.params,
            wgpu::BufferUsages::STORAGE,
        );
        let states = init("gearsweep states", &upload.states, read_back);
        let poincare = empty("gearsweep poincare", poincare_bytes, read_back);
        let series = empty("gearsweep series", series_bytes, read_back);
        let tables = init(
            "gearsweep stage tables",
            &upload.tables,
            wgpu::BufferUsages::STORAGE,
        );
        let dispatch = empty(
            "gearsweep dispatch",
            upload.dispatch_bytes,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(BackendError::OutOfMemory(format!(
                "cannot allocate the chunk's buffers: {error}"
            )));
        }
        let bind_group = self.bind_group(
            "gearsweep sweep bind group",
            [&params, &states, &poincare, &dispatch, &tables, &series],
        );
        Ok(ChunkBuffers {
            members: upload.members,
            states,
            poincare,
            poincare_bytes,
            series,
            series_bytes,
            dispatch,
            bind_group,
        })
    }

    /// Every dispatch of the chunk. Dispatches end where the shadow starts and
    /// where the recording starts, so each runs the specialisation it needs:
    /// the transient pays for neither the shadow nor the series. Each window
    /// of cycles is one submission with a pass per model group.
    fn dispatch_all<F: Layout>(
        &self,
        chunk: &[(ModelKernel, Upload, ChunkBuffers)],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
        stop: &crate::sweep::StopToken,
    ) -> Result<(), BackendError> {
        let members: usize = chunk.iter().map(|(_, _, b)| b.members).sum();
        let total = plan.total_cycles() as u32;
        let dispatch_cycles = chunk
            .iter()
            .map(|(_, upload, _)| self.dispatch_cycles(plan, upload.wm_groups))
            .min()
            .unwrap_or(plan.dispatch_cycles);
        let shadow_from = lyapunov_from(plan);
        let series_from = if plan.series_per_cycle > 0 {
            plan.transient_cycles
        } else {
            u32::MAX
        };
        let mut first = 0u32;
        while first < total {
            if stop.is_requested() {
                return Err(BackendError::Stopped);
            }
            let mut cycles = dispatch_cycles.min(total - first);
            for boundary in [shadow_from, series_from] {
                if first < boundary && first + cycles > boundary {
                    cycles = boundary - first;
                }
            }
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            for (model, _, buffers) in chunk {
                let pipeline = self.pipeline(Specialisation {
                    shadow: first >= shadow_from,
                    series: first >= series_from,
                    model: *model,
                    wm_terms: self.wm_terms,
                })?;
                let info = F::dispatch(&DispatchValues {
                    first_cycle: first,
                    cycles,
                    transient: plan.transient_cycles,
                    member_count: buffers.members as u32,
                    poincare_k: plan.poincare_k,
                    lyapunov_from: shadow_from,
                    lyapunov_separation: plan.lyapunov.map_or(0.0, |l| l.separation_um),
                    series_decimation: plan.series_decimation(),
                    series_len: plan.series_len() as u32,
                    lyapunov_block_cycles: plan
                        .lyapunov
                        .map_or(1, |l| l.block_cycles(plan.recorded_cycles as u64) as u32),
                    lyapunov_r_offset: plan.lyapunov.map_or(0.0, |l| l.start_offsets().0),
                    lyapunov_common_offset: plan.lyapunov.map_or(0.0, |l| l.start_offsets().1),
                });
                self.queue
                    .write_buffer(&buffers.dispatch, 0, bytemuck::bytes_of(&info));
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("gearsweep sweep"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &buffers.bind_group, &[]);
                pass.dispatch_workgroups((buffers.members as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
            }
            self.queue.submit([encoder.finish()]);
            self.wait()?;
            progress(members as u64 * cycles as u64 * plan.steps_per_cycle as u64);
            first += cycles;
        }
        Ok(())
    }

    /// The accumulators read back as records; a member that stopped short of
    /// the plan's cycles without diverging is a device error.
    fn read_records<F: Layout>(
        &self,
        buffers: &ChunkBuffers,
        jobs: &[&MemberJob],
        plan: &RunPlan,
    ) -> Result<Vec<MemberRecord>, BackendError> {
        let n = buffers.members;
        let total = plan.total_cycles() as u32;
        let states: Vec<F::State> = self.read_back(
            &buffers.states,
            (n * std::mem::size_of::<F::State>()) as u64,
        )?;
        if let Some((i, (_, done))) = states
            .iter()
            .map(F::progress)
            .enumerate()
            .find(|(_, (diverged, done))| !diverged && *done != total)
        {
            return Err(BackendError::Device(format!(
                "member {} integrated {done} of {total} cycles: a dispatch was cut short by the device",
                jobs[i].spec.index
            )));
        }
        let rings: Vec<[F; 2]> = self.read_back(&buffers.poincare, buffers.poincare_bytes)?;
        let len = plan.series_len();
        let series: Vec<F> = if len > 0 {
            self.read_back(&buffers.series, buffers.series_bytes)?
        } else {
            Vec::new()
        };
        let k = plan.poincare_k as usize;
        Ok(jobs
            .iter()
            .zip(&states)
            .enumerate()
            .map(|(i, (job, state))| {
                let ring = &rings[i * k..(i + 1) * k];
                let samples = series.get(i * len..(i + 1) * len).unwrap_or(&[]);
                let raw = F::raw(state, ring, samples, plan);
                let geometry = GearGeometry::new(&job.config.gear);
                let static_force_n = job.config.load.input_torque_n_m / geometry.rb1_m;
                let period_s = mesh_period_s(&job.config);
                let to_m_per_s = 1.0 / (UM_PER_M * period_s);
                MemberRecord::new(job, &raw, plan, static_force_n, to_m_per_s, period_s)
            })
            .collect())
    }
}

/// What a chunk uploads, as the device's bytes: each member's derived
/// constants and initial state, and the stage tables, one per distinct surface
/// and step count.
struct Upload {
    members: usize,
    params: Vec<u8>,
    states: Vec<u8>,
    tables: Vec<u8>,
    dispatch_bytes: u64,
    /// The most WM groups of any member (the software dispatch bound).
    wm_groups: u32,
}

impl Upload {
    fn new<F: Layout>(jobs: &[&MemberJob]) -> Result<Upload, BackendError> {
        let mut params = Vec::with_capacity(jobs.len());
        let mut states = Vec::with_capacity(jobs.len());
        // Members with the same surface and step count share one stage table.
        let mut table_rows: std::collections::HashMap<Vec<u64>, u32> =
            std::collections::HashMap::new();
        let mut tables: Vec<F::Stage> = Vec::new();
        for job in jobs {
            let p = Params::<F>::new(&job.config);
            let mut member = F::member_params(&p)?;
            let next = table_rows.len() as u32;
            let row = *table_rows.entry(F::table_key(&member)).or_insert_with(|| {
                tables.extend(F::stage_entries(&job.config));
                next
            });
            F::set_stage_row(&mut member, row);
            params.push(member);
            let start = crate::integrate::member_start(&p, &job.start);
            states.push(F::initial_state(start.as_slice()));
        }
        Ok(Upload {
            members: jobs.len(),
            wm_groups: params.iter().map(F::wm_groups).max().unwrap_or(0),
            params: bytemuck::cast_slice(&params).to_vec(),
            states: bytemuck::cast_slice(&states).to_vec(),
            tables: bytemuck::cast_slice(&tables).to_vec(),
            dispatch_bytes: std::mem::size_of::<F::Dispatch>() as u64,
        })
    }
}

/// The device buffers of one chunk and their bind group.
struct ChunkBuffers {
    members: usize,
    states: wgpu::Buffer,
    poincare: wgpu::Buffer,
    poincare_bytes: u64,
    series: wgpu::Buffer,
    series_bytes: u64,
    dispatch: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// The cycle the shadow starts in, u32::MAX without one.
fn lyapunov_from(plan: &RunPlan) -> u32 {
    plan.lyapunov.map_or(u32::MAX, |l| {
        l.start_cycle(plan.transient_cycles as u64) as u32
    })
}

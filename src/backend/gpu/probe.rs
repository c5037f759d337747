//! Test hooks of the kernel (entry points `probe_surface` and `probe_real` of
//! shaders/sweep.wgsl): the device's own values of the surface heights and of
//! the scalar functions, for tests/gpu.rs and tests/gpu_f64.rs to compare with
//! the host's.

use bytemuck::Zeroable;
use wgpu::util::DeviceExt;

use super::layout::{DispatchValues, Layout, Precision};
use super::GpuContext;
use crate::model::Params;
use crate::sweep::{BackendError, MemberJob};

/// What one probe dispatch binds: parameters, stage table, the input in
/// `series`, the bytes of its output in `poincare`, the dispatch info and the
/// workgroups.
struct Probe<'a> {
    entry: &'a str,
    params: Vec<u8>,
    state: Vec<u8>,
    table: Vec<u8>,
    series: Vec<u8>,
    out_bytes: usize,
    info: Vec<u8>,
    workgroups: u32,
}

impl GpuContext {
    /// Test hook: the GPU's corrected surface heights (z1, z2) of `job` at
    /// τ_c = k/N, k < N, in mesh cycle `cycle` (entry point `probe_surface`).
    pub fn probe_surface_heights(
        &self,
        job: &MemberJob,
        cycle: u32,
    ) -> Result<Vec<(f64, f64)>, BackendError> {
        match self.precision {
            Precision::F32 => self.probe_surface::<f32>(job, cycle),
            Precision::F64 => self.probe_surface::<f64>(job, cycle),
        }
    }

    fn probe_surface<F: Layout>(
        &self,
        job: &MemberJob,
        cycle: u32,
    ) -> Result<Vec<(f64, f64)>, BackendError> {
        let p = Params::<F>::new(&job.config);
        let params = [F::member_params(&p)?];
        let steps = p.steps_per_cycle;
        let info = F::dispatch(&DispatchValues {
            first_cycle: cycle,
            cycles: steps,
            lyapunov_from: u32::MAX,
            ..DispatchValues::default()
        });
        let out: Vec<[F; 2]> = self.run_probe(Probe {
            entry: "probe_surface",
            params: bytemuck::cast_slice(&params).to_vec(),
            state: bytemuck::bytes_of(&<F::State as Zeroable>::zeroed()).to_vec(),
            table: bytemuck::cast_slice(&F::stage_entries(&job.config)).to_vec(),
            series: vec![0u8; 8],
            out_bytes: steps as usize * 2 * std::mem::size_of::<F>(),
            info: bytemuck::bytes_of(&info).to_vec(),
            workgroups: 1,
        })?;
        Ok(out.iter().map(|h| (h[0].wide(), h[1].wide())).collect())
    }

    /// Test hook: the kernel's exp_real, log_real, tanh_real and sin_real of
    /// each of `xs`, rounded to the kernel's scalar first (entry point
    /// `probe_real`): in f32 the device's own functions, in f64 those of
    /// shaders/real_f64.wgsl.
    pub fn probe_real_functions(&self, xs: &[f64]) -> Result<Vec<[f64; 4]>, BackendError> {
        match self.precision {
            Precision::F32 => self.probe_real::<f32>(xs),
            Precision::F64 => self.probe_real::<f64>(xs),
        }
    }

    fn probe_real<F: Layout>(&self, xs: &[f64]) -> Result<Vec<[f64; 4]>, BackendError> {
        let config = crate::model::Config::default();
        let params = [F::member_params(&Params::<F>::new(&config))?];
        let inputs: Vec<F> = xs.iter().map(|&x| F::of(x)).collect();
        let info = F::dispatch(&DispatchValues {
            member_count: xs.len() as u32,
            lyapunov_from: u32::MAX,
            ..DispatchValues::default()
        });
        let out: Vec<[F; 4]> = self.run_probe(Probe {
            entry: "probe_real",
            params: bytemuck::cast_slice(&params).to_vec(),
            state: bytemuck::bytes_of(&<F::State as Zeroable>::zeroed()).to_vec(),
            table: bytemuck::cast_slice(&F::stage_entries(&config)).to_vec(),
            series: bytemuck::cast_slice(&inputs).to_vec(),
            out_bytes: xs.len().max(1) * 4 * std::mem::size_of::<F>(),
            info: bytemuck::bytes_of(&info).to_vec(),
            workgroups: (xs.len() as u32).div_ceil(super::shader::WORKGROUP_SIZE),
        })?;
        Ok(out.iter().map(|v| v.map(|x| x.wide())).collect())
    }

    /// One dispatch of a probe entry point; its `poincare` output as `T`s.
    fn run_probe<T: bytemuck::Pod>(&self, probe: Probe) -> Result<Vec<T>, BackendError> {
        let pipeline = self
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("gearsweep probe"),
                layout: Some(&self.pipeline_layout),
                module: &self.module,
                entry_point: Some(probe.entry),
                compilation_options: Default::default(),
                cache: None,
            });
        let storage = |label, contents: &[u8], extra| {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents,
                    usage: wgpu::BufferUsages::STORAGE | extra,
                })
        };
        let none = wgpu::BufferUsages::empty();
        let params = storage("probe params", &probe.params, none);
        let state = storage("probe state", &probe.state, none);
        let out = storage(
            "probe out",
            &vec![0u8; probe.out_bytes],
            wgpu::BufferUsages::COPY_SRC,
        );
        let table = storage("probe table", &probe.table, none);
        let series = storage("probe input", &probe.series, none);
        let dispatch = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("probe dispatch"),
                contents: &probe.info,
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let bind_group = self.bind_group(
            "probe bind group",
            [&params, &state, &out, &dispatch, &table, &series],
        );
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: None,
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(probe.workgroups.max(1), 1, 1);
        }
        self.queue.submit([encoder.finish()]);
        self.wait()?;
        self.read_back(&out, probe.out_bytes as u64)
    }
}

//! Which kernel a member runs on: the model's code compiled in
//! ([`ModelKernel`]), the grouping of a chunk's members, where the kernel
//! reads the WM terms ([`WmTerms`]), and the override constants and compute
//! pipeline of each specialisation.

use crate::model::backlash::WmArgument;
use crate::model::Variant;

use super::adapter::AdapterSummary;

/// What a member compiles into the kernel (override constants FRICTION,
/// DYNAMIC_GEOMETRY and WM_IN_KERNEL of shaders/model.wgsl): the traditional
/// model neither friction nor the dynamic geometry, compared the geometry,
/// improved both; the in-kernel WM sum only under the time WM argument (the
/// roll argument's heights are in the stage table). The members of one
/// dispatch share it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ModelKernel {
    pub friction: bool,
    pub dynamic_geometry: bool,
    pub wm_in_kernel: bool,
}

impl ModelKernel {
    /// Every model's code: what any member may run on.
    pub const GENERIC: ModelKernel = ModelKernel {
        friction: true,
        dynamic_geometry: true,
        wm_in_kernel: true,
    };

    /// The code `variant` under `wm_argument` uses, and no more.
    pub fn of(variant: Variant, wm_argument: WmArgument) -> ModelKernel {
        ModelKernel {
            friction: variant.friction_enabled(),
            dynamic_geometry: variant.dynamic_geometry_enabled(),
            wm_in_kernel: wm_argument == WmArgument::Time,
        }
    }
}

/// How the members of a chunk are given to the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grouping {
    /// One group per model and WM argument, each on the kernel specialised for
    /// it ([`ModelKernel::of`]; the default).
    PerModel,
    /// Every member on the generic kernel, in one group (tests: the
    /// specialisation must not change a bit).
    Generic,
}

/// One specialisation of the sweep kernel: its override constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) struct Specialisation {
    pub(super) shadow: bool,
    pub(super) series: bool,
    pub(super) model: ModelKernel,
    pub(super) wm_terms: WmTerms,
}

/// Where the kernel reads the WM terms (override WM_FROM_BUFFER,
/// shaders/model.wgsl); the records are the same either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WmTerms {
    /// From the invocation's private parameter copy and phase array: about
    /// 2× faster on llvmpipe (time argument; the roll argument's kernels read
    /// no WM term).
    Private,
    /// From the parameter buffer: a GPU compiler keeps the private arrays in
    /// registers and spills (AMD's ACO: 950 values in the improved kernel,
    /// none this way; docs/PERFORMANCE.md, "Register pressure").
    Buffer,
}

impl WmTerms {
    /// Private on a CPU adapter, the buffer on a GPU, unless `chosen` (to time
    /// both on a new device: [`DeviceOptions::wm_terms`]).
    pub fn for_adapter(summary: &AdapterSummary, chosen: Option<WmTerms>) -> WmTerms {
        match chosen {
            Some(terms) => terms,
            None if summary.is_software() => WmTerms::Private,
            None => WmTerms::Buffer,
        }
    }
}

/// The override constants of one specialisation of the sweep kernel: SHADOW
/// and SERIES (shaders/sweep.wgsl), FRICTION, DYNAMIC_GEOMETRY, WM_IN_KERNEL
/// and WM_FROM_BUFFER (shaders/model.wgsl). `sweep_pipeline` passes them to wgpu;
/// examples/kernel_registers.rs to naga and a Vulkan driver directly.
pub fn kernel_constants(
    model: ModelKernel,
    (shadow, series): (bool, bool),
    wm_terms: WmTerms,
) -> [(&'static str, f64); 6] {
    let flag = |on: bool| if on { 1.0 } else { 0.0 };
    [
        ("SHADOW", flag(shadow)),
        ("SERIES", flag(series)),
        ("FRICTION", flag(model.friction)),
        ("DYNAMIC_GEOMETRY", flag(model.dynamic_geometry)),
        ("WM_IN_KERNEL", flag(model.wm_in_kernel)),
        ("WM_FROM_BUFFER", flag(wm_terms == WmTerms::Buffer)),
    ]
}

/// The sweep kernel specialised by its override constants
/// ([`kernel_constants`]): the driver compiles the unused paths out, which
/// matters on llvmpipe, where a branch not taken still costs its body.
pub(super) fn sweep_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    key: Specialisation,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("gearsweep sweep pipeline"),
        layout: Some(layout),
        module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &kernel_constants(key.model, (key.shadow, key.series), key.wm_terms),
            ..Default::default()
        },
        cache: None,
    })
}

pub(super) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

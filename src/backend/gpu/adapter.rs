//! Which adapter: the adapters wgpu finds, best first (discrete, integrated,
//! virtual, other, CPU), those whose name a [`DeviceOptions`] allows, and
//! what `gearsweep devices` lists of each.

use super::layout::Precision;
use super::WmTerms;

/// An adapter as `gearsweep devices` lists it.
#[derive(Clone, Debug)]
pub struct AdapterSummary {
    pub name: String,
    pub driver: String,
    pub device_type: wgpu::DeviceType,
    pub backend: wgpu::Backend,
    pub shader_f64: bool,
    pub max_storage_binding_bytes: u64,
    pub max_buffer_bytes: u64,
    pub max_workgroups_per_dimension: u32,
    pub max_invocations_per_workgroup: u32,
}

impl AdapterSummary {
    pub(super) fn new(adapter: &wgpu::Adapter) -> AdapterSummary {
        let info = adapter.get_info();
        let limits = adapter.limits();
        AdapterSummary {
            name: info.name,
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            device_type: info.device_type,
            backend: info.backend,
            shader_f64: adapter.features().contains(wgpu::Features::SHADER_F64),
            max_storage_binding_bytes: limits.max_storage_buffer_binding_size,
            max_buffer_bytes: limits.max_buffer_size,
            max_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
        }
    }

    /// A software rasteriser (lavapipe, SwiftShader, WARP).
    pub fn is_software(&self) -> bool {
        self.device_type == wgpu::DeviceType::Cpu
    }
}

/// Adapters whose f64 rate is half (or all) of their f32 rate: NVIDIA's
/// data-centre parts (P100, V100, A100, A800, H100, H800, H200, B200, GB200)
/// and AMD's Instinct MI100…MI300. Every other GPU runs f64 at 1/16 to 1/64
/// of f32 (consumer NVIDIA and AMD cards) or not at all, and a software
/// adapter at about half (measured on lavapipe: docs/PERFORMANCE.md). Names
/// as the drivers report them, matched as substrings.
pub const FAST_F64_ADAPTERS: &[&str] = &[
    "P100", "V100", "A100", "A800", "H100", "H800", "H200", "B200", "MI100", "MI210", "MI250",
    "MI300",
];

/// The kernel's precision when none is asked for: f64 only where the adapter
/// has `SHADER_F64` and is one of [`FAST_F64_ADAPTERS`], where it costs at most
/// 2× (wgpu reports no f64 rate, so the rule goes by name); f32 elsewhere,
/// software adapters included, so a default run stays comparable across
/// machines and the f32 kernel's records stay what they were.
pub fn auto_precision(summary: &AdapterSummary) -> Precision {
    let fast = FAST_F64_ADAPTERS
        .iter()
        .any(|name| summary.name.to_uppercase().contains(name));
    if summary.shader_f64 && fast && !summary.is_software() {
        Precision::F64
    } else {
        Precision::F32
    }
}

pub(super) fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Real GPUs before software ones; `WGPU_ADAPTER_NAME` (a substring, any case)
/// restricts the choice.
fn rank(device_type: wgpu::DeviceType) -> u32 {
    match device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// What opening a device may be told (the binary and the Python package fill
/// it from `WGPU_ADAPTER_NAME` and `GEARSWEEP_WM_TERMS`: the library reads
/// no environment variable).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DeviceOptions {
    /// Only adapters whose name contains this (any case).
    pub adapter_name: Option<String>,
    /// Where the kernels read the WM terms (default: [`WmTerms::for_adapter`]).
    pub wm_terms: Option<WmTerms>,
    /// The kernel's scalar (f64 needs an adapter with `SHADER_F64`); `None`
    /// picks [`auto_precision`].
    pub precision: Option<Precision>,
}

impl DeviceOptions {
    /// The options the variables `lookup` finds say: `WGPU_ADAPTER_NAME`,
    /// `GEARSWEEP_WM_TERMS=private|buffer`; an unknown value is refused,
    /// naming the variable.
    pub fn from_vars(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<DeviceOptions, crate::model::InvalidParameter> {
        let wm_terms = match lookup("GEARSWEEP_WM_TERMS").as_deref() {
            None => None,
            Some("private") => Some(WmTerms::Private),
            Some("buffer") => Some(WmTerms::Buffer),
            Some(other) => {
                return Err(crate::model::InvalidParameter::new(
                    "GEARSWEEP_WM_TERMS",
                    other,
                    "private or buffer",
                ))
            }
        };
        Ok(DeviceOptions {
            adapter_name: lookup("WGPU_ADAPTER_NAME"),
            wm_terms,
            precision: None,
        })
    }
}

pub(super) fn adapters(instance: &wgpu::Instance, options: &DeviceOptions) -> Vec<wgpu::Adapter> {
    let mut all = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    if let Some(wanted) = &options.adapter_name {
        let wanted = wanted.to_lowercase();
        all.retain(|a| a.get_info().name.to_lowercase().contains(&wanted));
    }
    all.sort_by_key(|a| rank(a.get_info().device_type));
    all
}

/// Every adapter wgpu sees (of `options.adapter_name`), best first.
pub fn list_adapters(options: &DeviceOptions) -> Vec<AdapterSummary> {
    adapters(&instance(), options)
        .iter()
        .map(AdapterSummary::new)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(name: &str, device_type: wgpu::DeviceType, shader_f64: bool) -> AdapterSummary {
        AdapterSummary {
            name: name.to_string(),
            driver: String::new(),
            device_type,
            backend: wgpu::Backend::Vulkan,
            shader_f64,
            max_storage_binding_bytes: 0,
            max_buffer_bytes: 0,
            max_workgroups_per_dimension: 0,
            max_invocations_per_workgroup: 0,
        }
    }

    #[test]
    fn auto_takes_f64_only_on_fast_f64_adapters_that_have_it() {
        use wgpu::DeviceType::{Cpu, DiscreteGpu};
        let cases = [
            ("NVIDIA H100 80GB HBM3", DiscreteGpu, true, Precision::F64),
            ("NVIDIA A100-SXM4-40GB", DiscreteGpu, true, Precision::F64),
            ("AMD Instinct MI250X", DiscreteGpu, true, Precision::F64),
            ("NVIDIA GeForce RTX 4090", DiscreteGpu, true, Precision::F32),
            ("NVIDIA H100 80GB HBM3", DiscreteGpu, false, Precision::F32),
            (
                "llvmpipe (LLVM 15.0.6, 256 bits)",
                Cpu,
                true,
                Precision::F32,
            ),
        ];
        for (name, kind, f64_feature, expected) in cases {
            assert_eq!(
                auto_precision(&summary(name, kind, f64_feature)),
                expected,
                "{name}, SHADER_F64 {f64_feature}"
            );
        }
    }
}

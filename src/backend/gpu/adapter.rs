//! Which adapter: the adapters wgpu finds, best first (discrete, integrated,
//! virtual, other, CPU), those whose name a [`DeviceOptions`] allows, and
//! what `gearsweep devices` lists of each.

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

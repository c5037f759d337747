//! A Vulkan driver's own statistics for every specialisation of the sweep
//! kernel (registers, spills, occupancy, code size), read through
//! `VK_KHR_pipeline_executable_properties` without dispatching anything.
//!
//! It builds the SPIR-V the way wgpu 30's Vulkan backend does for
//! `GpuContext` (naga parses and validates the kernel, substitutes the
//! override constants of `kernel_constants`, and writes SPIR-V with the
//! runtime checks off, as `create_shader_module_trusted` with
//! `ShaderRuntimeChecks::unchecked()` asks), then creates one compute
//! pipeline per specialisation on the first Vulkan device with the
//! statistics flag and prints a Markdown table. It goes around wgpu because
//! wgpu 30 does not expose pipeline statistics and cannot open Mesa 22.3's
//! RADV null device (no hardware: creating a fence fails there, which wgpu
//! needs for its queue; creating pipelines does not).
//!
//! `scripts/register-count.sh` runs it on RADV's null device for an AMD
//! family (its compiler, ACO); on a machine with a real GPU and a Vulkan
//! driver that exposes the extension it reads that driver's figures
//! (docs/PERFORMANCE.md, "Roofline", "Register pressure").
//!
//! ```text
//! cargo run --release --example kernel_registers [KERNEL.wgsl]
//! ```

use std::ffi::CStr;

use anyhow::{anyhow, Context};
use ash::vk;
use gearsweep::backend::gpu::{kernel_constants, shader, ModelKernel, Precision, WmTerms};
use gearsweep::model::backlash::WmArgument;
use gearsweep::model::Variant;

/// One specialisation: its name in the table and its override constants.
struct Kernel {
    name: String,
    constants: naga::back::PipelineConstants,
}

fn kernels() -> Vec<Kernel> {
    let mut all = Vec::new();
    // Under the roll argument the kernel has no WM sum, so where it would read
    // the terms does not matter: one row per model.
    let forms = [
        (WmArgument::Roll, WmTerms::Private),
        (WmArgument::Time, WmTerms::Private),
        (WmArgument::Time, WmTerms::Buffer),
    ];
    for (wm_argument, wm_terms) in forms {
        for variant in [Variant::Improved, Variant::Compared, Variant::Traditional] {
            for shadow in [false, true] {
                let mut constants = naga::back::PipelineConstants::default();
                let model = ModelKernel::of(variant, wm_argument);
                let specialisation = kernel_constants(model, (shadow, false), wm_terms);
                for (name, value) in specialisation {
                    constants.insert(name.to_string(), value);
                }
                let name = format!(
                    "{}{}, {}",
                    variant.name(),
                    if shadow { " + shadow" } else { "" },
                    match (wm_argument, wm_terms) {
                        (WmArgument::Roll, _) => "roll argument",
                        (WmArgument::Time, WmTerms::Private) => "time argument, WM terms private",
                        (WmArgument::Time, WmTerms::Buffer) => {
                            "time argument, WM terms from the buffer"
                        }
                    }
                );
                all.push(Kernel { name, constants });
            }
        }
    }
    all
}

/// The SPIR-V of one specialisation, as wgpu-hal's Vulkan backend writes it
/// for a trusted module (`compile_stage` in wgpu-hal 30, src/vulkan/device.rs).
fn spirv(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    kernel: &Kernel,
    lang_version: (u8, u8),
) -> anyhow::Result<Vec<u32>> {
    let stage = naga::ShaderStage::Compute;
    let (module, info) = naga::back::pipeline_constants::process_overrides(
        module,
        info,
        Some((stage, "main")),
        &kernel.constants,
    )
    .with_context(|| format!("override constants of {}", kernel.name))?;
    let unchecked = naga::proc::BoundsCheckPolicy::Unchecked;
    let options = naga::back::spv::Options {
        lang_version,
        flags: naga::back::spv::WriterFlags::LABEL_VARYINGS
            | naga::back::spv::WriterFlags::FORCE_POINT_SIZE,
        // wgpu-hal maps each binding to a descriptor set binding of its own;
        // naga's identity mapping is the same up to numbering.
        fake_missing_bindings: true,
        bounds_check_policies: naga::proc::BoundsCheckPolicies {
            index: unchecked,
            buffer: unchecked,
            image_load: unchecked,
            binding_array: unchecked,
        },
        zero_initialize_workgroup_memory:
            naga::back::spv::ZeroInitializeWorkgroupMemoryMode::Native,
        force_loop_bounding: false,
        ray_query_initialization_tracking: false,
        emit_int_div_checks: false,
        ..Default::default()
    };
    let pipeline_options = naga::back::spv::PipelineOptions {
        entry_point: "main".to_string(),
        shader_stage: stage,
    };
    naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline_options))
        .with_context(|| format!("SPIR-V of {}", kernel.name))
}

/// The SPIR-V version wgpu-hal writes for a device's Vulkan version.
fn lang_version(api_version: u32) -> (u8, u8) {
    match (
        vk::api_version_major(api_version),
        vk::api_version_minor(api_version),
    ) {
        (1, 0) => (1, 0),
        (1, 1) => (1, 3),
        (1, 2) => (1, 5),
        _ => (1, 6),
    }
}

/// The bind group layout of shaders/sweep.wgsl: bindings 0–2, 4, 5 storage,
/// 3 the dispatch uniform (`GpuContext::from_adapter`).
fn descriptor_bindings() -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    (0..6)
        .map(|binding| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(binding)
                .descriptor_type(if binding == 3 {
                    vk::DescriptorType::UNIFORM_BUFFER
                } else {
                    vk::DescriptorType::STORAGE_BUFFER
                })
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::COMPUTE)
        })
        .collect()
}

fn statistic_value(statistic: &vk::PipelineExecutableStatisticKHR) -> String {
    // SAFETY: the format field says which member of the union the driver wrote.
    unsafe {
        match statistic.format {
            vk::PipelineExecutableStatisticFormatKHR::BOOL32 => {
                (statistic.value.b32 != 0).to_string()
            }
            vk::PipelineExecutableStatisticFormatKHR::INT64 => statistic.value.i64.to_string(),
            vk::PipelineExecutableStatisticFormatKHR::UINT64 => statistic.value.u64.to_string(),
            vk::PipelineExecutableStatisticFormatKHR::FLOAT64 => {
                format!("{:.3}", statistic.value.f64)
            }
            _ => "?".to_string(),
        }
    }
}

fn c_text(text: Result<&CStr, std::ffi::FromBytesUntilNulError>) -> String {
    text.map(|t| t.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn main() -> anyhow::Result<()> {
    // PRECISION=f64 (scripts/register-count.sh passes it on) builds the f64
    // kernel, on a device opened with shaderFloat64.
    let precision = match std::env::var("PRECISION").as_deref() {
        Ok("f64") => Precision::F64,
        Ok("f32") | Err(_) => Precision::F32,
        Ok(other) => return Err(anyhow!("PRECISION={other}: f32 or f64")),
    };
    // A WGSL file as the one argument replaces the kernel (an edited copy of
    // `cargo run --example kernel_source`'s output, for ablations).
    let source = match std::env::args_os().nth(1) {
        Some(path) => std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.to_string_lossy()))?,
        None => shader::kernel_source_for(precision),
    };
    let module = naga::front::wgsl::parse_str(&source)
        .map_err(|e| anyhow!("kernel: {}", e.emit_to_string(&source)))?;
    let capabilities = match precision {
        Precision::F32 => naga::valid::Capabilities::empty(),
        Precision::F64 => naga::valid::Capabilities::FLOAT64,
    };
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
        .validate(&module)
        .map_err(|e| anyhow!("kernel: {}", e.emit_to_string(&source)))?;

    // SAFETY: the Vulkan calls below follow the specification's valid usage:
    // every handle is created from the one before it and destroyed in reverse
    // order; the structures passed live until the call returns.
    unsafe {
        let entry = ash::Entry::load().context("no Vulkan loader")?;
        let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_3);
        let instance = entry
            .create_instance(
                &vk::InstanceCreateInfo::default().application_info(&app),
                None,
            )
            .context("vkCreateInstance")?;
        let physical = *instance
            .enumerate_physical_devices()
            .context("vkEnumeratePhysicalDevices")?
            .first()
            .ok_or_else(|| anyhow!("no Vulkan device"))?;
        let properties = instance.get_physical_device_properties(physical);
        let device_name = c_text(properties.device_name_as_c_str());
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut properties2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        instance.get_physical_device_properties2(physical, &mut properties2);
        let driver_info = c_text(driver.driver_info_as_c_str());

        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(0)
            .queue_priorities(&priorities)];
        let extensions = [ash::khr::pipeline_executable_properties::NAME.as_ptr()];
        let mut executable_info =
            vk::PhysicalDevicePipelineExecutablePropertiesFeaturesKHR::default()
                .pipeline_executable_info(true);
        let features =
            vk::PhysicalDeviceFeatures::default().shader_float64(precision == Precision::F64);
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .enabled_extension_names(&extensions)
            .enabled_features(&features)
            .push_next(&mut executable_info);
        let device = instance
            .create_device(physical, &device_info, None)
            .with_context(|| {
                format!(
                    "vkCreateDevice on {device_name} with VK_KHR_pipeline_executable_properties"
                )
            })?;
        let executables = ash::khr::pipeline_executable_properties::Device::new(&instance, &device);

        let bindings = descriptor_bindings();
        let set_layout = device.create_descriptor_set_layout(
            &vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings),
            None,
        )?;
        let set_layouts = [set_layout];
        let pipeline_layout = device.create_pipeline_layout(
            &vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts),
            None,
        )?;

        println!(
            "Vulkan device: {device_name} ({driver_info}), the {} kernel",
            precision.name()
        );
        let mut header: Option<Vec<String>> = None;
        for kernel in kernels() {
            let words = spirv(
                &module,
                &info,
                &kernel,
                lang_version(properties.api_version),
            )?;
            let shader = device
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
                .with_context(|| format!("vkCreateShaderModule, {}", kernel.name))?;
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(shader)
                .name(c"main");
            let create_info = vk::ComputePipelineCreateInfo::default()
                .flags(vk::PipelineCreateFlags::CAPTURE_STATISTICS_KHR)
                .stage(stage)
                .layout(pipeline_layout);
            let pipeline = device
                .create_compute_pipelines(vk::PipelineCache::null(), &[create_info], None)
                .map_err(|(_, e)| anyhow!("vkCreateComputePipelines, {}: {e}", kernel.name))?[0];
            let pipeline_info = vk::PipelineInfoKHR::default().pipeline(pipeline);
            for (index, executable) in executables
                .get_pipeline_executable_properties(&pipeline_info)?
                .iter()
                .enumerate()
            {
                let statistics = executables.get_pipeline_executable_statistics(
                    &vk::PipelineExecutableInfoKHR::default()
                        .pipeline(pipeline)
                        .executable_index(index as u32),
                )?;
                let names: Vec<String> = statistics
                    .iter()
                    .map(|s| c_text(s.name_as_c_str()))
                    .collect();
                if header.as_ref() != Some(&names) {
                    println!();
                    println!(
                        "| kernel | SPIR-V words | subgroup size | {} |",
                        names.join(" | ")
                    );
                    println!("|---|---|---|{}", "---|".repeat(names.len()));
                    header = Some(names);
                }
                let values: Vec<String> = statistics.iter().map(statistic_value).collect();
                println!(
                    "| {} | {} | {} | {} |",
                    kernel.name,
                    words.len(),
                    executable.subgroup_size,
                    values.join(" | ")
                );
            }
            device.destroy_pipeline(pipeline, None);
            device.destroy_shader_module(shader, None);
        }
        device.destroy_pipeline_layout(pipeline_layout, None);
        device.destroy_descriptor_set_layout(set_layout, None);
        device.destroy_device(None);
        instance.destroy_instance(None);
    }
    Ok(())
}

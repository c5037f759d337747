//! `gearsweep devices`: the adapters wgpu finds, best first.

use crate::commands::out::outln;
use gearsweep::backend::gpu::list_adapters;

pub fn run() -> anyhow::Result<()> {
    let adapters = list_adapters(&super::open_options()?.device);
    if adapters.is_empty() {
        outln!("no GPU adapter found: sweeps run on the CPU backend (for lavapipe install mesa-vulkan-drivers libvulkan1)");
        return Ok(());
    }
    outln!("GPU adapters, best first (--backend auto takes the first):");
    for (i, a) in adapters.iter().enumerate() {
        let kind = if a.is_software() {
            "software"
        } else {
            "hardware"
        };
        outln!("  [{i}] {}", a.name);
        outln!(
            "      type {:?} ({kind}), backend {:?}, driver {}",
            a.device_type,
            a.backend,
            a.driver
        );
        outln!(
            "      shader f64: {} (unused: gearsweep's kernel is f32; lavapipe's f64 transcendentals are wrong)",
            if a.shader_f64 { "advertised" } else { "no" }
        );
        outln!(
            "      max storage binding {} MiB, max buffer {} MiB, workgroups per dimension {}, invocations per workgroup {}",
            a.max_storage_binding_bytes >> 20,
            a.max_buffer_bytes >> 20,
            a.max_workgroups_per_dimension,
            a.max_invocations_per_workgroup
        );
    }
    Ok(())
}

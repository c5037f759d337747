//! Prints the sweep kernel's full WGSL source (the generated header, then
//! shaders/model.wgsl, integrate.wgsl and sweep.wgsl), for offline tools:
//! `cargo run --release --example kernel_source > kernel.wgsl`, then e.g.
//! `naga --entry-point main --compact --override FRICTION=0
//! --override DYNAMIC_GEOMETRY=0 --override WM_IN_KERNEL=0 --override SHADOW=0
//! --override SERIES=0 kernel.wgsl kernel.spv` (the traditional model's roll
//! argument kernel; docs/PERFORMANCE.md, "Roofline").

fn main() {
    print!("{}", gearsweep::backend::gpu::shader::kernel_source());
}

// The f32 kernel's scalar functions: the device's own (GLSL.std.450 defines
// them for 16- and 32-bit floats). The f64 kernel's are in real_f64.wgsl.

fn exp_real(x: Real) -> Real {
    return exp(x);
}

fn log_real(x: Real) -> Real {
    return log(x);
}

fn tanh_real(x: Real) -> Real {
    return tanh(x);
}

fn sin_real4(x: vec4<Real>) -> vec4<Real> {
    return sin(x);
}

// The WM phases of four terms at the start of mesh cycle `cycle`: (cycle ×
// advance) mod 2^32 turns, exact in integer arithmetic (f32 cannot reduce
// λ^i T n itself); the wavenumbers are not needed.
fn cycle_phase4(cycle: u32, advance: vec4<u32>, wavenumber: vec4<Real>) -> vec4<Real> {
    return vec4<Real>(cycle * advance) * RADIANS_PER_TURN_FRACTION;
}

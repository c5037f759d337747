// The f64 kernel's scalar functions, written here: SPIR-V's GLSL.std.450
// defines exp, log, sin and tanh for 16- and 32-bit floats only, and Mesa's
// lavapipe returns wrong f64 values for them (DESIGN §3). Only IEEE
// arithmetic, sqrt, round, ldexp and an f32 log2 (for an exponent that is then
// fixed up exactly) are used, all exact or correctly
// rounded in f64. The algorithms are fdlibm's (exp, log, sin: argument
// reduction and its minimax polynomials) and Cephes' (tanh); each has a Rust
// twin in src/backend/gpu/real64.rs, tested against the host's libm there and
// on the device in tests/gpu_f64.rs, with the largest error in ulp stated.

// Mirror: backend::gpu::real64::exp_real. x = k ln2 + r, |r| ≤ ln2/2, k
// rounded, r in two parts (ln2's high part has 32 bits, so k ln2_hi is exact);
// exp r = 1 + r + r c/(2 − c) with c = r − r² P(r²); then 2^k by ldexp.
fn exp_real(x: Real) -> Real {
    let k = round(x * 1.44269504088896338700e+00);
    let hi = x - k * 6.93147180369123816490e-01;
    let lo = k * 1.90821492927058770002e-10;
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (1.66666666666666019037e-01 + t * (-2.77777777770155933842e-03 + t * (6.61375632143793436117e-05 + t * (-1.65339022054652515390e-06 + t * 4.13813679705723846039e-08))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // Beyond the finite range ldexp itself overflows to ∞ or underflows to 0
    // (k clamped so it stays an i32); ±∞ and NaN take their own branch.
    let finite = ldexp(y, i32(clamp(k, -1100.0, 1100.0)));
    let huge = select(select(0.0, x * 1.0e300 * 1.0e300, x > 0.0), x, x != x);
    return select(finite, huge, abs(x) > 1.0e300 || x != x);
}

// Mirror: backend::gpu::real64::log_scale: (y, k) → (y 2^∓300, k ± 300)
// where y is above 1e30 or below 1e-30, else unchanged.
fn log_scale(v: vec2<Real>) -> vec2<Real> {
    let big = v.x > 1.0e30;
    let tiny = v.x < 1.0e-30;
    let y = select(select(v.x, ldexp(v.x, 300), tiny), ldexp(v.x, -300), big);
    return vec2<Real>(y, v.y + select(select(Real(0.0), -300.0, tiny), 300.0, big));
}

// Mirror: backend::gpu::real64::log_real. x = 2^k m, √2/2 ≤ m < √2 (k
// from f32's log2 of x brought into f32's range, m then fixed up exactly:
// naga's frexp on f64 needs 64-bit integers), f = m − 1, s = f/(2 + f):
// log(1 + f) = f − (f²/2 − s (f²/2 + R(s²))), R fdlibm's Lg1…Lg7
// polynomial; plus k ln2 in two parts. Exact scalings by 2^±300 cover every
// normal f64.
fn log_real(x: Real) -> Real {
    // Unrolled, not a loop: llvmpipe caps an invocation's loop iterations.
    let scaled = log_scale(log_scale(log_scale(log_scale(vec2<Real>(x, 0.0)))));
    let y = scaled.x;
    let e = round(log2(max(f32(y), 1.0e-30)));
    var m = ldexp(y, -i32(e));
    var k = scaled.y + Real(e);
    let high = m >= 1.41421356237309504880e+00;
    let low = m < 7.07106781186547524401e-01;
    m = select(select(m, 2.0 * m, low), 0.5 * m, high);
    k += select(select(Real(0.0), -1.0, low), 1.0, high);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (3.999999999940941908e-01 + w * (2.222219843214978396e-01 + w * 1.531383769920937332e-01));
    let t2 = z * (6.666666666666735130e-01 + w * (2.857142874366239149e-01 + w * (1.818357216161805012e-01 + w * 1.479819860511658591e-01)));
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let finite = k * 6.93147180369123816490e-01 - ((hfsq - (s * (hfsq + r) + k * 1.90821492927058770002e-10)) - f);
    // Computed at run time: log(±0) = −∞, log(x < 0) = NaN, log(∞) = ∞.
    let zero = select(finite, -1.0 / abs(x), x == 0.0);
    let negative = select(zero, (x - x) / (x - x), x < 0.0);
    return select(negative, x, x != x || x > 1.79769313486231570815e+308);
}

// Mirror: backend::gpu::real64::tanh_real. |x| ≤ 0.625: Cephes' rational
// x + x³ P(x²)/Q(x²); beyond, 1 − 2/(e^{2|x|} + 1) with the sign of x.
fn tanh_real(x: Real) -> Real {
    let z = abs(x);
    let s = x * x;
    let p = (-9.64399179425052238628e-01 * s - 9.92877231001918586564e+01) * s - 1.61468768441708447952e+03;
    let q = ((s + 1.12811678491632931402e+02) * s + 2.23548839060100448583e+03) * s + 4.84406305325125486048e+03;
    let small = x + x * s * (p / q);
    let e = exp_real(2.0 * min(z, 20.0));
    let large = 1.0 - 2.0 / (e + 1.0);
    return select(small, select(large, -large, x < 0.0), z > 0.625);
}

// Mirror: backend::gpu::real64::sin_real. x = n π/2 + (y0 + y1), n rounded,
// π/2 in 33-bit parts (n · part exact for |n| < 2^20, so |x| < 1.6e6 rad;
// beyond, the error grows with |x|), then fdlibm's kernels by quadrant.
fn sin_real(x: Real) -> Real {
    let n = round(x * 6.36619772367581382433e-01);
    let t = x - n * 1.57079632673412561417e+00;
    let w0 = n * 6.07710050630396597660e-11;
    let r = t - w0;
    let w = n * 2.02226624879595063154e-21 - ((t - r) - w0);
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let z = y0 * y0;
    let v = z * y0;
    let rs = 8.33333333332248946124e-03 + z * (-1.98412698298579493134e-04 + z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
    let sine = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * -1.66666666666666324348e-01);
    let rc = z * (4.16666666666666019037e-02 + z * (-1.38888888888741095749e-03 + z * (2.48015872894767294178e-05 + z * (-2.75573143513906633035e-07 + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
    let hz = 0.5 * z;
    let c = 1.0 - hz;
    let cosine = c + (((1.0 - c) - hz) + (z * rc - y0 * y1));
    let quadrant = i32(n - 4.0 * floor(n * 0.25));
    let odd = select(sine, cosine, (quadrant & 1) == 1);
    return select(odd, -odd, quadrant >= 2);
}

// Mirror: backend::gpu::real64::sin_real4: sin_real of each component.
fn sin_real4(x: vec4<Real>) -> vec4<Real> {
    return vec4<Real>(sin_real(x.x), sin_real(x.y), sin_real(x.z), sin_real(x.w));
}

// Mirror: model::backlash::wm_cycle_phase (time argument): (k n) mod 2π of
// four terms, k n rounded once as on the host and reduced by the host's 2π in
// two parts (the high one of 26 bits, so n·2π_hi is exact for quotients below
// 2^27): the host's exact rem_euclid within an ulp of 2π. The 32-bit turn
// fractions of the f32 kernel would be off by up to 2π 2^-33 per cycle.
fn cycle_phase4(cycle: u32, advance: vec4<u32>, wavenumber: vec4<Real>) -> vec4<Real> {
    let x = wavenumber * Real(cycle);
    let n = floor(x / TWO_PI);
    let r = (x - n * 6.283185243606567e+00) - n * 6.357301884918343e-08;
    let wrapped = select(r, r - TWO_PI, r >= vec4<Real>(TWO_PI));
    return select(wrapped, wrapped + TWO_PI, wrapped < vec4<Real>(0.0));
}

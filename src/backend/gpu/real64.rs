//! The f64 kernel's scalar functions (shaders/real_f64.wgsl), line for line in
//! Rust: exp, log and sin after fdlibm (argument reduction, then its minimax
//! polynomials), tanh after Cephes. SPIR-V's GLSL.std.450 defines these only
//! for 16- and 32-bit floats and lavapipe's f64 versions are wrong (DESIGN §3),
//! so the f64 kernel carries its own. Only IEEE arithmetic, round, ldexp and
//! f32's log2 (an exponent estimate, then fixed up exactly) are used. The
//! tests below measure each against the host's libm in
//! ulp over the ranges the model uses; tests/gpu_f64.rs measures the device's.

// The constants are fdlibm's and Cephes' (ln 2, 1/ln 2, √2, 2/π and the
// polynomials), written as literals so that a test can check them against the
// shader's, double for double: not std's named constants.
#![allow(clippy::approx_constant, clippy::excessive_precision)]

/// The distance between `a` and `b` in units in the last place of `b` (the
/// reference): |a − b| / ulp(b), with ulp(b) the spacing of f64 at |b|.
pub fn ulp_error(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        return 0.0;
    }
    let spacing = if b == 0.0 {
        f64::from_bits(1)
    } else {
        let m = b.abs();
        f64::from_bits(m.to_bits() + 1) - m
    };
    (a - b).abs() / spacing
}

/// ldexp: x 2^e, exact unless it overflows or underflows.
fn ldexp(x: f64, e: i32) -> f64 {
    // Three factors keep each power of two representable.
    let third = e / 3;
    let rest = e - 2 * third;
    x * 2f64.powi(third) * 2f64.powi(third) * 2f64.powi(rest)
}

/// WGSL `select(f, t, c)`.
fn select(f: f64, t: f64, c: bool) -> f64 {
    if c {
        t
    } else {
        f
    }
}

/// e^x. x = k ln2 + r, |r| ≤ ln2/2 (k rounded; ln2's high part has 32 bits,
/// so k ln2_hi is exact), exp r = 1 + r + r c/(2 − c) with c = r − r² P(r²).
/// Mirror: `exp_real` in shaders/real_f64.wgsl.
pub fn exp_real(x: f64) -> f64 {
    let k = (x * 1.442_695_040_888_963_4).round_ties_even();
    let hi = x - k * 6.931_471_803_691_238_2e-1;
    let lo = k * 1.908_214_929_270_587_7e-10;
    let r = hi - lo;
    let t = r * r;
    let c = r - t
        * (1.666_666_666_666_660_2e-1
            + t * (-2.777_777_777_701_559_3e-3
                + t * (6.613_756_321_437_934_4e-5
                    + t * (-1.653_390_220_546_525_2e-6 + t * 4.138_136_797_057_238_5e-8))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    let finite = ldexp(y, k.clamp(-1100.0, 1100.0) as i32);
    let huge = select(select(0.0, x * 1.0e300 * 1.0e300, x > 0.0), x, x.is_nan());
    select(finite, huge, x.abs() > 1.0e300 || x.is_nan())
}

/// (y, k) → (y 2^∓300, k ± 300) where y is above 1e30 or below 1e-30, else
/// unchanged: four of them bring any positive normal f64 into f32's range.
/// Mirror: `log_scale` in shaders/real_f64.wgsl.
pub fn log_scale((y, k): (f64, f64)) -> (f64, f64) {
    let big = y > 1.0e30;
    let tiny = y < 1.0e-30;
    let scaled = select(select(y, ldexp(y, 300), tiny), ldexp(y, -300), big);
    (scaled, k + select(select(0.0, -300.0, tiny), 300.0, big))
}

/// ln x. x = 2^k m, √2/2 ≤ m < √2 (k from f32's log2 of x brought into f32's
/// range, m then fixed up exactly: naga's frexp on f64 needs 64-bit
/// integers), f = m − 1, s = f/(2 + f): log(1 + f) = f − (f²/2 − s (f²/2 +
/// R(s²))), plus k ln2 in two parts.
/// Mirror: `log_real` in shaders/real_f64.wgsl.
pub fn log_real(x: f64) -> f64 {
    let (y, k0) = log_scale(log_scale(log_scale(log_scale((x, 0.0)))));
    let e = (y as f32).max(1.0e-30).log2().round_ties_even();
    let mut m = ldexp(y, -(e as i32));
    let mut k = k0 + e as f64;
    let high = m >= 1.414_213_562_373_095_1;
    let low = m < 7.071_067_811_865_476e-1;
    m = select(select(m, 2.0 * m, low), 0.5 * m, high);
    k += select(select(0.0, -1.0, low), 1.0, high);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w
        * (3.999_999_999_940_942e-1
            + w * (2.222_219_843_214_978_4e-1 + w * 1.531_383_769_920_937_3e-1));
    let t2 = z
        * (6.666_666_666_666_735e-1
            + w * (2.857_142_874_366_239e-1
                + w * (1.818_357_216_161_805e-1 + w * 1.479_819_860_511_658_6e-1)));
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    let finite = k * 6.931_471_803_691_238_2e-1
        - ((hfsq - (s * (hfsq + r) + k * 1.908_214_929_270_587_7e-10)) - f);
    let zero = select(finite, -1.0 / x.abs(), x == 0.0);
    // The shader computes (x − x)/(x − x) at run time: a NaN.
    let negative = select(zero, f64::NAN, x < 0.0);
    select(negative, x, x.is_nan() || x > 1.797_693_134_862_315_7e308)
}

/// tanh x. |x| ≤ 0.625: Cephes' rational x + x³ P(x²)/Q(x²); beyond,
/// 1 − 2/(e^{2|x|} + 1) with the sign of x.
/// Mirror: `tanh_real` in shaders/real_f64.wgsl.
pub fn tanh_real(x: f64) -> f64 {
    let z = x.abs();
    let s = x * x;
    let p =
        (-9.643_991_794_250_523e-1 * s - 9.928_772_310_019_186e1) * s - 1.614_687_684_417_084_5e3;
    let q = ((s + 1.128_116_784_916_329_3e2) * s + 2.235_488_390_601_004_6e3) * s
        + 4.844_063_053_251_255e3;
    let small = x + x * s * (p / q);
    let e = exp_real(2.0 * z.min(20.0));
    let large = 1.0 - 2.0 / (e + 1.0);
    select(small, select(large, -large, x < 0.0), z > 0.625)
}

/// sin x. x = n π/2 + (y0 + y1), n rounded, π/2 in 33-bit parts (n · part
/// exact for |n| < 2^20: |x| < 1.6e6 rad), then fdlibm's kernels by quadrant.
/// Mirror: `sin_real` in shaders/real_f64.wgsl.
pub fn sin_real(x: f64) -> f64 {
    let n = (x * 6.366_197_723_675_814e-1).round_ties_even();
    let t = x - n * 1.570_796_326_734_125_6;
    let w0 = n * 6.077_100_506_303_966e-11;
    let r = t - w0;
    let w = n * 2.022_266_248_795_950_6e-21 - ((t - r) - w0);
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let z = y0 * y0;
    let v = z * y0;
    let rs = 8.333_333_333_322_49e-3
        + z * (-1.984_126_982_985_795e-4
            + z * (2.755_731_370_707_006_8e-6
                + z * (-2.505_076_025_340_686_3e-8 + z * 1.589_690_995_211_55e-10)));
    let sine = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * -1.666_666_666_666_663_2e-1);
    let rc = z
        * (4.166_666_666_666_66e-2
            + z * (-1.388_888_888_887_411e-3
                + z * (2.480_158_728_947_673e-5
                    + z * (-2.755_731_435_139_066_3e-7
                        + z * (2.087_572_321_298_175e-9 + z * -1.135_964_755_778_819_5e-11)))));
    let hz = 0.5 * z;
    let c = 1.0 - hz;
    let cosine = c + (((1.0 - c) - hz) + (z * rc - y0 * y1));
    let quadrant = (n - 4.0 * (n * 0.25).floor()) as i32;
    let odd = select(sine, cosine, (quadrant & 1) == 1);
    select(odd, -odd, quadrant >= 2)
}

/// sin of each of four values.
/// Mirror: `sin_real4` in shaders/real_f64.wgsl.
pub fn sin_real4(x: [f64; 4]) -> [f64; 4] {
    x.map(sin_real)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` points spread over [low, high], ends included, and a
    /// deterministic scramble of the mantissas between them.
    fn samples(low: f64, high: f64, count: usize) -> Vec<f64> {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        (0..count)
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let jitter = (state >> 11) as f64 / (1u64 << 53) as f64;
                low + (high - low) * ((i as f64 + jitter) / count as f64).min(1.0)
            })
            .chain([low, high])
            .collect()
    }

    fn worst(f: fn(f64) -> f64, reference: fn(f64) -> f64, xs: &[f64]) -> (f64, f64) {
        xs.iter()
            .map(|&x| (ulp_error(f(x), reference(x)), x))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
    }

    // The ranges the model calls them on (docs/MODEL.md): exp on the Xu law's
    // exponents and −x, log on the Hertz pressure (GPa), slide-to-roll ratio,
    // entraining velocity and radius, tanh on the sign smoothing's argument,
    // sin on the WM phases (start phase < 2π plus k τ, k up to ~10⁴ rad).
    // The largest error found is asserted at most 2 ulp: the aim.

    #[test]
    fn exp_is_within_2_ulp_of_libm() {
        for (low, high) in [(-745.0, 709.0), (-30.0, 30.0), (-1.0, 1.0), (-1e-8, 1e-8)] {
            let (error, at) = worst(exp_real, f64::exp, &samples(low, high, 200_000));
            eprintln!("exp on [{low}, {high}]: at most {error} ulp (at {at:e})");
            assert!(
                error <= 2.0,
                "exp: {error} ulp at {at:e} on [{low}, {high}]"
            );
        }
        assert_eq!(exp_real(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp_real(f64::NEG_INFINITY), 0.0);
        assert!(exp_real(f64::NAN).is_nan());
        assert_eq!(exp_real(710.0), f64::INFINITY);
        assert_eq!(exp_real(-800.0), 0.0);
    }

    #[test]
    fn log_is_within_2_ulp_of_libm() {
        for (low, high) in [
            (1e-300, 1e-290),
            (1e-12, 1e-3),
            (0.5, 2.0),
            (1.0, 1e6),
            (1e290, 1e300),
        ] {
            let (error, at) = worst(log_real, f64::ln, &samples(low, high, 200_000));
            eprintln!("log on [{low:e}, {high:e}]: at most {error} ulp (at {at:e})");
            assert!(
                error <= 2.0,
                "log: {error} ulp at {at:e} on [{low:e}, {high:e}]"
            );
        }
        assert_eq!(log_real(0.0), f64::NEG_INFINITY);
        assert!(log_real(-1.0).is_nan());
        assert_eq!(log_real(f64::INFINITY), f64::INFINITY);
        assert_eq!(log_real(1.0), 0.0);
    }

    #[test]
    fn tanh_is_within_2_ulp_of_libm() {
        for (low, high) in [(-40.0, 40.0), (-1.0, 1.0), (0.6, 0.65), (-1e-6, 1e-6)] {
            let (error, at) = worst(tanh_real, f64::tanh, &samples(low, high, 200_000));
            eprintln!("tanh on [{low}, {high}]: at most {error} ulp (at {at:e})");
            assert!(
                error <= 2.0,
                "tanh: {error} ulp at {at:e} on [{low}, {high}]"
            );
        }
    }

    #[test]
    fn sin_is_within_2_ulp_of_libm() {
        for (low, high) in [(-7.0, 7.0), (0.0, 1e4), (-1e6, 1e6), (-1e-6, 1e-6)] {
            let (error, at) = worst(sin_real, f64::sin, &samples(low, high, 200_000));
            eprintln!("sin on [{low}, {high}]: at most {error} ulp (at {at:e})");
            assert!(
                error <= 2.0,
                "sin: {error} ulp at {at:e} on [{low}, {high}]"
            );
        }
    }

    /// Every decimal literal with a fraction or exponent in `text` (comments
    /// dropped), parsed as f64, in order.
    fn float_literals(text: &str, comment: &str) -> Vec<f64> {
        let code: String = text
            .lines()
            .map(|l| l.split(comment).next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join(" ");
        let chars: Vec<char> = code.chars().collect();
        let mut out = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            let starts = chars[i].is_ascii_digit()
                && (i == 0 || !(chars[i - 1].is_ascii_alphanumeric() || chars[i - 1] == '_'));
            if !starts {
                i += 1;
                continue;
            }
            let mut token = String::new();
            while i < chars.len() {
                let c = chars[i];
                let exponent_sign = (c == '+' || c == '-') && token.ends_with(['e', 'E']);
                if c.is_ascii_digit()
                    || c == '.'
                    || c == 'e'
                    || c == 'E'
                    || c == '_'
                    || exponent_sign
                {
                    token.push(c);
                    i += 1;
                } else {
                    break;
                }
            }
            if token.contains(['.', 'e']) {
                if let Ok(v) = token.replace('_', "").parse::<f64>() {
                    out.push(v);
                }
            }
        }
        out
    }

    #[test]
    fn the_twin_has_the_shaders_constants() {
        // The same constants as doubles, in the same order (WGSL writes
        // fdlibm's 21-digit text, Rust the shortest that round-trips).
        let wgsl = include_str!("../../../shaders/real_f64.wgsl");
        // cycle_phase4 mirrors model::backlash::wm_cycle_phase, not this file.
        let wgsl = &wgsl[..wgsl
            .find("// Mirror: model::backlash::wm_cycle_phase")
            .expect("cycle_phase4")];
        let rust = include_str!("real64.rs");
        let rust = &rust[rust.find("pub fn exp_real").expect("exp_real")
            ..rust.find("#[cfg(test)]").expect("tests")];
        let a = float_literals(wgsl, "//");
        let b = float_literals(rust, "//");
        assert!(a.len() > 40, "{} literals in the shader", a.len());
        assert_eq!(a, b);
    }

    #[test]
    fn ldexp_is_exact() {
        for (x, e) in [
            (1.0, 300),
            (0.75, -1074),
            (1.5, 1023),
            (-2.5, -300),
            (1e-5, 10),
        ] {
            assert_eq!(ldexp(x, e), x * 2f64.powi(e), "{x} 2^{e}");
        }
    }
}

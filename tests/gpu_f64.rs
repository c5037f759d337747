//! The f64 kernel on a real Vulkan device (lavapipe in CI): its own scalar
//! functions (shaders/real_f64.wgsl) against the host's libm, in ulp, and its
//! records against the CPU f64 reference member for member. Without an adapter
//! that has SHADER_F64 these tests print a notice and pass, unless
//! GEARSWEEP_REQUIRE_GPU=1, under which they fail.

mod common;

use gearsweep::backend::cpu::{reference_twins, sweep_member};
use gearsweep::backend::gpu::real64::ulp_error;
use gearsweep::model::backlash::WmArgument;
use gearsweep::model::Variant;
use gearsweep::sweep::check::{compare, Tolerances};
use gearsweep::sweep::{jobs, keys, Axis, Grid, MemberRecord, RunPlan};

/// `count` points spread over [low, high], ends included.
fn spread(low: f64, high: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| low + (high - low) * i as f64 / (count - 1) as f64)
        .collect()
}

/// The device's largest error in ulp of function `column` (0 exp, 1 log,
/// 2 tanh, 3 sin) against `reference` over `xs`, and where.
fn device_error(column: usize, reference: fn(f64) -> f64, xs: &[f64]) -> (f64, f64) {
    let gpu = common::gpu_context_f64().expect("checked by the caller");
    let values = gpu.probe_real_functions(xs).expect("the probe runs");
    xs.iter()
        .zip(&values)
        .map(|(&x, v)| (ulp_error(v[column], reference(x)), x))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

/// (name, probe column, libm's function, low, high).
type Case = (&'static str, usize, fn(f64) -> f64, f64, f64);

#[test]
fn the_device_scalar_functions_are_within_2_ulp_of_libm() {
    if common::gpu_context_f64().is_none() {
        return;
    }
    // The ranges of docs/PERFORMANCE.md's table: the Xu law's exponents, its
    // logarithms' arguments, the sign smoothing's argument and the WM phases.
    let cases: [Case; 8] = [
        ("exp", 0, f64::exp, -745.0, 709.0),
        ("exp", 0, f64::exp, -2.0, 2.0),
        ("log", 1, f64::ln, 1e-300, 1e-290),
        ("log", 1, f64::ln, 1e-6, 50.0),
        ("tanh", 2, f64::tanh, -40.0, 40.0),
        ("tanh", 2, f64::tanh, -1.0, 1.0),
        ("sin", 3, f64::sin, -7.0, 7.0),
        ("sin", 3, f64::sin, 0.0, 1e6),
    ];
    for (name, column, reference, low, high) in cases {
        let (error, at) = device_error(column, reference, &spread(low, high, 100_003));
        eprintln!("device {name} on [{low:e}, {high:e}]: at most {error} ulp (at {at:e})");
        assert!(
            error <= 2.0,
            "device {name}: {error} ulp at {at:e} on [{low:e}, {high:e}]"
        );
    }
    let special = [0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
    let gpu = common::gpu_context_f64().expect("checked above");
    let values = gpu.probe_real_functions(&special).expect("the probe runs");
    assert_eq!(values[0][0], 1.0, "exp 0");
    assert_eq!(values[0][1], f64::NEG_INFINITY, "log 0");
    assert!(values[1][1].is_nan(), "log −1");
    assert_eq!(values[2][0], f64::INFINITY, "exp ∞");
    assert_eq!(values[3][0], 0.0, "exp −∞");
    assert!(values[4].iter().all(|v| v.is_nan()), "NaN in, NaN out");
}

/// Bound on the f64 rounding error of a quantity of size `scale` after
/// `steps` RK4 steps: common::f32_rounding_bound's random walk with ε64.
fn f64_rounding_bound(steps: u64, scale: f64) -> f64 {
    16.0 * (steps as f64).sqrt() * f64::EPSILON * scale
}

/// Every GPU f64 record equals the CPU f64 run of its job within the f64
/// rounding bound; returns the worst difference as a share of the bound.
fn assert_matches_the_reference(
    records: &[MemberRecord],
    plan: &RunPlan,
    grid: &Grid,
    base: &gearsweep::model::Config,
) -> f64 {
    let steps = plan.member_steps();
    let mut worst = 0.0f64;
    for (job, g) in jobs(grid, base, 0..grid.len()).iter().zip(records) {
        let c = sweep_member::<f64>(job, plan);
        let what = format!(
            "{:?} {} rpm Ra {} D {} {:?}",
            job.spec.model,
            job.spec.speed_rpm,
            job.spec.ra_um,
            job.spec.dim,
            job.config.surface.wm_argument
        );
        let q = f64_rounding_bound(steps, c.dte_min_um.abs().max(c.dte_max_um.abs()));
        let v = f64_rounding_bound(
            steps,
            c.dte_rate_min_m_per_s
                .abs()
                .max(c.dte_rate_max_m_per_s.abs()),
        );
        let f = f64_rounding_bound(steps, c.max_force_n.abs());
        let mut pairs = vec![
            (g.dte_min_um, c.dte_min_um, q, "q min"),
            (g.dte_max_um, c.dte_max_um, q, "q max"),
            (g.dte_rate_min_m_per_s, c.dte_rate_min_m_per_s, v, "q' min"),
            (g.dte_rate_max_m_per_s, c.dte_rate_max_m_per_s, v, "q' max"),
            (g.max_force_n, c.max_force_n, f, "max F_p"),
        ];
        for (a, b) in g.poincare.iter().zip(&c.poincare) {
            pairs.push((a.0, b.0, q, "Poincaré q"));
            pairs.push((a.1, b.1, v, "Poincaré q'"));
        }
        assert_eq!(g.poincare.len(), c.poincare.len(), "{what}");
        for (a, b, tol, name) in pairs {
            assert!(
                (a - b).abs() <= tol,
                "{what}: {name} gpu {a} cpu {b}: {:e} > {tol:e}",
                (a - b).abs()
            );
            worst = worst.max((a - b).abs() / tol);
        }
        assert_eq!(g.counts, c.counts, "{what}: meshing-state counts");
    }
    worst
}

#[test]
fn gpu_f64_matches_cpu_f64_over_a_short_horizon() {
    let Some(gpu) = common::gpu_context_f64() else {
        return;
    };
    for argument in [WmArgument::Roll, WmArgument::Time] {
        let mut base = common::config(Variant::Improved, 8000.0);
        base.surface.wm_argument = argument;
        base.run.transient_cycles = 3;
        base.run.recorded_cycles = 3;
        let grid = Grid::new(
            vec![Variant::Traditional, Variant::Compared, Variant::Improved],
            vec![
                Axis::numbers(keys::SPEED, vec![2000.0, 5000.0, 8000.0, 13000.0]),
                Axis::numbers(&keys::RA, vec![0.8, 3.2]),
                Axis::numbers(&keys::DIM, vec![1.1, 1.9]),
            ],
            &base,
        )
        .expect("grid");
        let plan = RunPlan::new(&base, 4, 2);
        let js = jobs(&grid, &base, 0..grid.len());
        let records = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
        let worst = assert_matches_the_reference(&records, &plan, &grid, &base);
        eprintln!(
            "{argument:?}: worst GPU–CPU f64 difference {worst:.3} of the f64 bound over {} members",
            js.len()
        );
    }
}

#[test]
fn periodic_members_agree_with_the_f64_reference_to_1e_10() {
    let Some(gpu) = common::gpu_context_f64() else {
        return;
    };
    let base = common::config(Variant::Improved, 8000.0);
    let js = common::regime_members(&base);
    let plan = RunPlan::new(&base, 100, 100);
    let records = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
    let tol = Tolerances::new(
        plan.steps_per_cycle,
        plan.recorded_cycles,
        plan.poincare_k,
        base.run.poincare_tolerance,
    )
    .for_f64();
    let mut periodic = 0;
    for (job, record) in js.iter().zip(&records) {
        let reference = sweep_member::<f64>(job, &plan);
        let twins = reference_twins(job, &plan, &tol.perturbations_um);
        let check = compare(record, &reference, &twins, &tol);
        eprintln!("{:?} {} rpm: {check}", job.spec.model, job.spec.speed_rpm);
        assert!(
            check.passed,
            "{:?} {} rpm: {check}",
            job.spec.model, job.spec.speed_rpm
        );
        if let Some(error) = check.poincare_error {
            assert!(error <= 1e-10, "{error:e}");
            periodic += 1;
        }
    }
    assert!(
        periodic >= 2,
        "the regime members include periodic ones: {periodic}"
    );
}

#[test]
fn an_f64_sweep_says_so_and_is_checked_with_f64_tolerances() {
    if common::gpu_context_f64().is_none() {
        return;
    }
    let out = common::gearsweep(&[
        "sweep",
        "--backend",
        "gpu",
        "--precision",
        "f64",
        "--speed",
        "3000,6000",
        "--transient",
        "300",
        "--cycles",
        "50",
        "--check",
        "2",
    ]);
    let text = common::text(&out);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("(f64)"), "the backend line names f64: {text}");
    assert!(
        text.contains("Poincaré sets within 1e-10 of the range"),
        "f64 tolerances: {text}"
    );
    assert!(text.contains("check passed: 2 of 2"), "{text}");
}

#[test]
fn f32_on_the_cpu_backend_is_refused_naming_the_flag() {
    let out = common::gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--precision",
        "f32",
        "--speed",
        "3000",
        "--cycles",
        "2",
        "--transient",
        "2",
    ]);
    let text = common::text(&out);
    assert_eq!(out.status.code(), Some(2), "{text}");
    assert!(text.contains("--precision"), "{text}");
    assert!(text.contains("f64"), "says what is allowed: {text}");
}

//! The WGSL kernel on a real Vulkan device (lavapipe in CI) against the CPU
//! reference. Without an adapter these tests print a notice and pass, unless
//! GEARSWEEP_REQUIRE_GPU=1, under which a missing adapter fails them.

mod common;

use gearsweep::backend::cpu::sweep_member;
use gearsweep::backend::gpu::{GpuContext, Grouping, WmTerms};
use gearsweep::model::backlash::{surface_heights, wm_cycle_phase, WmArgument};
use gearsweep::model::params::ShadowDirection;
use gearsweep::model::{Config, Params, Variant};
use gearsweep::sweep::{
    jobs, keys, run_sweep, Axis, BackendError, Grid, MemberJob, MemberRecord, RunPlan, StopToken,
};

fn plan(
    config: &Config,
    transient: u32,
    recorded: u32,
    poincare_k: u32,
    dispatch_cycles: u32,
) -> RunPlan {
    let mut c = config.clone();
    c.run.transient_cycles = transient;
    c.run.recorded_cycles = recorded;
    RunPlan::new(&c, poincare_k, dispatch_cycles)
}

fn all_jobs(grid: &Grid, base: &Config) -> Vec<MemberJob> {
    jobs(grid, base, 0..grid.len())
}

/// Asserts that every GPU record equals the CPU f32 run of its job within the
/// f32 rounding bound; returns the worst difference as a share of the bound.
fn assert_gpu_matches_cpu_f32(
    js: &[MemberJob],
    gpu_records: &[MemberRecord],
    plan: &RunPlan,
    label: &str,
) -> f64 {
    let steps = plan.member_steps();
    let mut worst = 0.0f64;
    for (job, g) in js.iter().zip(gpu_records) {
        let c = sweep_member::<f32>(job, plan);
        let q_scale = c.dte_min_um.abs().max(c.dte_max_um.abs());
        let v_scale = c
            .dte_rate_min_m_per_s
            .abs()
            .max(c.dte_rate_max_m_per_s.abs());
        // Two f32 implementations whose transcendentals differ by a few ulp.
        let tol_q = common::f32_rounding_bound(steps, q_scale);
        let tol_v = common::f32_rounding_bound(steps, v_scale);
        let tol_f = common::f32_rounding_bound(steps, c.max_force_n.abs());
        let what = format!(
            "{label} {:?} {} rpm Ra {} D {} member {}",
            job.spec.model, job.spec.speed_rpm, job.spec.ra_um, job.spec.dim, job.spec.index
        );
        assert!(
            g.diverged_cycle.is_none() && c.diverged_cycle.is_none(),
            "{what}: diverged"
        );
        for (a, b, tol, name) in [
            (g.dte_min_um, c.dte_min_um, tol_q, "q min"),
            (g.dte_max_um, c.dte_max_um, tol_q, "q max"),
            (
                g.dte_rate_min_m_per_s,
                c.dte_rate_min_m_per_s,
                tol_v,
                "q' min",
            ),
            (
                g.dte_rate_max_m_per_s,
                c.dte_rate_max_m_per_s,
                tol_v,
                "q' max",
            ),
            (g.max_force_n, c.max_force_n, tol_f, "max F_p"),
        ] {
            assert!(
                (a - b).abs() <= tol,
                "{what}: {name} gpu {a} cpu {b} > {tol:e}"
            );
            worst = worst.max((a - b).abs() / tol);
        }
        assert!(
            (g.alpha_min_rad - c.alpha_min_rad).abs() < 1e-6
                && (g.alpha_max_rad - c.alpha_max_rad).abs() < 1e-6,
            "{what}: α"
        );
        assert_eq!(g.poincare.len(), c.poincare.len(), "{what}");
        for (pg, pc) in g.poincare.iter().zip(&c.poincare) {
            assert!(
                (pg.0 - pc.0).abs() <= tol_q && (pg.1 - pc.1).abs() <= tol_v,
                "{what}: Poincaré {pg:?} vs {pc:?}"
            );
        }
        // A sample within the rounding of b1 may change state: at most a couple.
        let moved: u64 = g
            .counts
            .iter()
            .zip(&c.counts)
            .map(|(a, b)| a.abs_diff(*b))
            .sum();
        assert!(
            moved <= 4,
            "{what}: meshing-state counts {:?} vs {:?}",
            g.counts,
            c.counts
        );
    }
    worst
}

#[test]
fn gpu_f32_matches_cpu_f32_over_a_short_horizon() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    for argument in [WmArgument::Roll, WmArgument::Time] {
        let mut base = common::config(Variant::Improved, 8000.0);
        base.surface.wm_argument = argument;
        let models = vec![Variant::Traditional, Variant::Compared, Variant::Improved];
        let grid = Grid::new(
            models,
            vec![
                Axis::numbers(keys::SPEED, vec![2000.0, 5000.0, 8000.0, 13000.0]),
                Axis::numbers(&keys::RA, vec![0.8, 3.2]),
                Axis::numbers(&keys::DIM, vec![1.1, 1.9]),
            ],
            &base,
        )
        .expect("grid");
        let plan = plan(&base, 3, 3, 4, 2);
        let js = all_jobs(&grid, &base);
        let gpu_records = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
        let worst = assert_gpu_matches_cpu_f32(&js, &gpu_records, &plan, &format!("{argument:?}"));
        eprintln!(
            "{argument:?}: worst GPU–CPU f32 difference {worst:.3} of the bound over {} members",
            js.len()
        );
    }
}

/// The kernel follows the CPU f32 reference under every reading, in every
/// specialisation.
#[test]
fn gpu_f32_matches_cpu_f32_under_every_reading() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let base = common::config(Variant::Improved, 8000.0);
    let plan = plan(&base, 3, 3, 4, 2);
    let js = common::every_reading_jobs(&base, &[2000.0, 9000.0]);
    let gpu_records = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
    let worst = assert_gpu_matches_cpu_f32(&js, &gpu_records, &plan, "readings");
    eprintln!(
        "readings: worst GPU–CPU f32 difference {worst:.3} of the bound over {} members",
        js.len()
    );
}

/// The per-model kernels compile out only what their members do not use:
/// under every reading, and under both WM arguments, their records are bit for
/// bit those of the generic kernel (friction, dynamic geometry and the
/// in-kernel WM sum compiled in, taken per member).
#[test]
fn specialised_kernels_give_the_generic_kernels_bits() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let base = common::config(Variant::Improved, 8000.0);
    let plan = plan(&base, 3, 3, 4, 2);
    let mut time_argument = base.clone();
    time_argument.surface.wm_argument = WmArgument::Time;
    let mut js = common::every_reading_jobs(&base, &[2000.0, 9000.0]);
    js.extend(common::every_reading_jobs(
        &time_argument,
        &[2000.0, 9000.0],
    ));
    let specialised = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
    let generic = gpu
        .integrate_grouped(&js, &plan, &|_| {}, Grouping::Generic, &StopToken::new())
        .expect("the kernel runs");
    assert_eq!(specialised.len(), js.len());
    for ((job, a), b) in js.iter().zip(&specialised).zip(&generic) {
        assert_eq!(a, b, "{:?} member {}", job.spec.model, job.spec.index);
    }
}

/// The WM terms read from the parameter buffer (a GPU's default) or from the
/// private copies (a CPU adapter's) give the same records bit for bit, under
/// both WM arguments (the time argument's terms change every step), on every
/// model.
#[test]
fn wm_terms_from_the_buffer_or_private_give_the_same_bits() {
    let Some(shared) = common::gpu_context() else {
        return;
    };
    let mut other = GpuContext::new()
        .expect("the adapter opens twice")
        .expect("an adapter");
    other.wm_terms = match shared.wm_terms {
        WmTerms::Private => WmTerms::Buffer,
        WmTerms::Buffer => WmTerms::Private,
    };
    let base = common::config(Variant::Improved, 8000.0);
    let plan = plan(&base, 3, 3, 4, 2);
    let grid = Grid::new(
        vec![Variant::Traditional, Variant::Compared, Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![2000.0, 9000.0]),
            Axis::parse_assignment("surface.wm_argument=roll,time").expect("axis"),
            Axis::numbers(&keys::DIM, vec![1.1, 1.7]),
        ],
        &base,
    )
    .expect("grid");
    let js = all_jobs(&grid, &base);
    let a = shared
        .integrate(&js, &plan, &|_| {})
        .expect("the kernel runs");
    let b = other
        .integrate(&js, &plan, &|_| {})
        .expect("the kernel runs");
    assert_eq!(a.len(), js.len());
    for ((job, a), b) in js.iter().zip(&a).zip(&b) {
        assert_eq!(a, b, "{:?} member {}", job.spec.model, job.spec.index);
    }
}

#[test]
fn gpu_matches_cpu_f64_in_periodic_and_chaotic_regimes() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let base = common::config(Variant::Improved, 8000.0);
    let js = common::regime_members(&base);
    let plan = RunPlan::new(&base, 100, 100);
    let gpu_records = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
    common::assert_passes_the_check(&js, &gpu_records, &plan, &base);
}

#[test]
fn fractal_term_late_in_a_run_matches_f64() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let cycle = 2300u32;
    for argument in [WmArgument::Time, WmArgument::Roll] {
        for dim in [1.1, 1.5, 1.9] {
            let mut base = common::config(Variant::Improved, 15000.0);
            base.surface.wm_argument = argument;
            let grid = Grid::new(
                vec![Variant::Improved],
                vec![
                    Axis::numbers(keys::SPEED, vec![15000.0]),
                    Axis::numbers(&keys::RA, vec![0.8]),
                    Axis::numbers(&keys::DIM, vec![dim]),
                ],
                &base,
            )
            .expect("grid");
            let job = all_jobs(&grid, &base).remove(0);
            let gpu_heights = gpu.probe_surface_heights(&job, cycle).expect("probe runs");
            let p = Params::<f64>::new(&job.config);
            let mut phases = Vec::new();
            wm_cycle_phase(cycle as u64, &p, &mut phases);
            let n = p.steps_per_cycle;
            let reference: Vec<(f64, f64)> = (0..n)
                .map(|k| surface_heights(k as f64 / n as f64, &phases, &p))
                .collect();
            let amplitude = reference.iter().map(|z| z.0.abs()).fold(0.0, f64::max);
            let error = gpu_heights
                .iter()
                .zip(&reference)
                .map(|(g, r)| (g.0 - r.0).abs().max((g.1 - r.1).abs()))
                .fold(0.0, f64::max);
            eprintln!("{argument:?} D {dim}: |z_gpu − z_f64| ≤ {error:.2e} µm, amplitude {amplitude:.3} µm");
            assert!(amplitude > 0.1, "the probe must see a profile");
            assert!(
                error < 1e-3 * amplitude,
                "{argument:?} D {dim}: error {error} µm ≥ 1e-3 of {amplitude} µm"
            );
        }
    }
}

#[test]
fn records_do_not_depend_on_chunk_size_dispatch_length_or_order() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let base = common::config(Variant::Improved, 8000.0);
    let models = vec![Variant::Traditional, Variant::Compared, Variant::Improved];
    let grid = Grid::new(
        models,
        vec![
            Axis::numbers(keys::SPEED, vec![2500.0, 6000.0, 9000.0, 14000.0]),
            Axis::numbers(&keys::RA, vec![0.8]),
            Axis::numbers(&keys::DIM, vec![1.1]),
        ],
        &base,
    )
    .expect("grid");
    let js = all_jobs(&grid, &base);
    let whole = gpu
        .integrate(&js, &plan(&base, 30, 10, 8, 7), &|_| {})
        .expect("runs");

    let mut chunked = Vec::new();
    let mut backend = common::SharedGpu(gpu);
    run_sweep(
        &grid,
        &base,
        &plan(&base, 30, 10, 8, 3),
        &mut backend,
        Some(5),
        &|_| {},
        |r| -> Result<(), BackendError> {
            chunked.push(r);
            Ok(())
        },
    )
    .expect("runs");

    let reversed_jobs: Vec<MemberJob> = js.iter().rev().cloned().collect();
    let mut reversed = gpu
        .integrate(&reversed_jobs, &plan(&base, 30, 10, 8, 11), &|_| {})
        .expect("runs");
    reversed.reverse();

    assert_eq!(
        whole, chunked,
        "chunks of 5 and 3-cycle dispatches changed the records"
    );
    assert_eq!(
        whole, reversed,
        "reversing the members and 11-cycle dispatches changed the records"
    );
}

/// The kernel's Lyapunov shadow against the CPU f64 one (same d0, alignment
/// and averaging), in both start directions. With the symmetric shadow (r
/// only, the subspace's exponent) the signs agree on clearly periodic members
/// (2000 and 3000 rpm, about −100 and −34 /s; 10450 rpm at Ra 1.6 µm, about
/// −51 /s, the member where a 1e-3 µm separation made the kernel's estimate
/// +2409 /s, docs/MODEL.md) and a clearly chaotic one (4000 rpm, about +400
/// /s), and on the periodic ones the values agree within 10 % (measured:
/// 0.2 %, 0.03 %, 4 %); the chaotic value is only a statistic (f32 and f64
/// part ways within a few hundred cycles). The error estimates (spread of ten
/// block means) agree within 10 % on the periodic ones too. With the full
/// shadow (r and the common mode) the periodic references keep their
/// agreement within 10 % whatever the sign: at 2000 rpm the period-1 orbit is
/// unstable in the common mode and both give about +903 /s.
#[test]
fn gpu_lyapunov_shadow_matches_the_cpu_reference() {
    let Some(ctx) = common::gpu_context() else {
        return;
    };
    let members = [(2000.0, 0.8), (3000.0, 0.8), (10450.0, 1.6), (4000.0, 0.8)];
    for direction in [ShadowDirection::Symmetric, ShadowDirection::Full] {
        // On the symmetric start, whose orbits these values describe.
        let mut base = common::on_subspace(common::config(Variant::Improved, 2000.0));
        base.analysis.lyapunov_shadow = direction;
        for (speed, ra) in members {
            let grid = Grid::new(
                vec![Variant::Improved],
                vec![
                    Axis::numbers(keys::SPEED, vec![speed]),
                    Axis::numbers(&keys::RA, vec![ra]),
                    Axis::numbers(&keys::DIM, vec![base.surface.dim_1]),
                ],
                &base,
            )
            .expect("grid");
            let plan = RunPlan::new(&base, 100, 100).with_lyapunov(&base, true);
            let jobs = all_jobs(&grid, &base);
            let candidate = &ctx.integrate(&jobs, &plan, &|_| {}).expect("integrates")[0];
            let reference = sweep_member::<f64>(&jobs[0], &plan);
            let (g, c) = (
                candidate.lyapunov.expect("GPU estimate"),
                reference.lyapunov.expect("CPU estimate"),
            );
            eprintln!(
                "{direction:?} shadow, {speed} rpm, Ra {ra}: GPU {:.2} ± {:.3} /s, CPU {:.2} ± {:.3} /s over {} cycles",
                g.per_second, g.error_per_second, c.per_second, c.error_per_second, g.cycles
            );
            assert_eq!(g.cycles, c.cycles);
            // The error estimate: the same ten blocks of ten cycles on both.
            assert_eq!((g.blocks, c.blocks), (10, 10));
            if speed == 4000.0 {
                let threshold = base.analysis.chaos_lle_per_cycle;
                assert!(c.per_cycle > threshold && g.per_cycle > threshold);
                continue;
            }
            assert!((g.per_second - c.per_second).abs() < 0.10 * c.per_second.abs());
            if direction == ShadowDirection::Symmetric {
                assert!(c.per_second < 0.0 && g.per_second < 0.0);
                assert!(g.error_per_second > 0.0 && c.error_per_second > 0.0);
                // Measured: 0.07 %, 0.05 %, 6 %.
                let spread = (g.error_per_second - c.error_per_second).abs();
                assert!(spread < 0.10 * c.error_per_second);
            }
        }
    }
}

/// A chunk the device cannot hold is an error (exit 1, "GPU: …"), never a
/// "device fault" that moves the run to the CPU: the DTE series of one member
/// over 3·10⁶ cycles (192 MB of f32) exceeds a 128 MiB storage binding. Only on
/// a software adapter (lavapipe), whose binding is that small and whose memory
/// is the host's; a real GPU may hold the buffer and would then run for hours.
#[test]
fn a_chunk_the_device_cannot_hold_is_an_error_not_a_fallback() {
    if !common::gpu_available() {
        return;
    }
    let devices = common::text(&common::gearsweep(&["devices"]));
    if !devices.contains("max storage binding 128 MiB") {
        eprintln!("skipped: not a 128 MiB-binding software adapter\n{devices}");
        return;
    }
    let dir = common::scratch("gpu-oom");
    let out = dir.join("oom.mcap");
    let run = common::gearsweep(&[
        "sweep",
        "--backend",
        "gpu",
        "--speed",
        "2000:2400:200",
        "--transient",
        "10",
        "--cycles",
        "3000000",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let printed = common::text(&run);
    assert_eq!(run.status.code(), Some(1), "{printed}");
    assert!(
        printed.contains("GPU:") && printed.contains("per buffer"),
        "{printed}"
    );
    assert!(!printed.contains("device fault"), "{printed}");
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(left.is_empty(), "left {left:?}");
}

/// A file begun on the GPU (killed) and finished with `--backend cpu` says so
/// member by member (backend, precision), in its `sweep` metadata
/// (`members_by_backend`) and in its provenance ("gpu | cpu").
#[test]
fn a_sweep_begun_on_the_gpu_and_finished_on_the_cpu_records_both() {
    if !common::gpu_available() {
        return;
    }
    let dir = common::scratch("gpu-then-cpu");
    let out = dir.join("mixed.mcap");
    let out_arg = out.to_str().expect("utf-8");
    let sweep = [
        "sweep",
        "--speed",
        "2000:9000:250",
        "--transient",
        "100",
        "--cycles",
        "20",
        "--poincare",
        "10",
        "--check",
        "0",
        "--chunk",
        "2",
    ];
    let mut first: Vec<&str> = sweep.to_vec();
    first.extend_from_slice(&["--backend", "gpu", "--out", out_arg]);
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    common::kill_once_a_member_is_written(&first, std::path::Path::new(&partial));
    let mut rest: Vec<&str> = sweep.to_vec();
    rest.extend_from_slice(&["--backend", "cpu", "--resume", out_arg]);
    let resumed = common::gearsweep(&rest);
    assert!(resumed.status.success(), "{}", common::text(&resumed));

    let members = common::member_summaries(&out);
    assert_eq!(members.len(), 29);
    let on = |backend: &str, precision: &str| {
        members
            .iter()
            .filter(|m| m.backend == backend && m.precision == precision)
            .count()
    };
    let (gpu, cpu) = (on("gpu", "f32"), on("cpu", "f64"));
    assert!(
        gpu > 0 && cpu > 0 && gpu + cpu == 29,
        "gpu {gpu}, cpu {cpu}"
    );
    let sweep_meta = common::metadata(&out, "sweep");
    assert_eq!(
        sweep_meta.get("members_by_backend").map(String::as_str),
        Some(format!("cpu f64: {cpu}, gpu f32: {gpu}").as_str())
    );
    let provenance = common::metadata(&out, "provenance");
    assert_eq!(provenance["backend"], "cpu | gpu", "{provenance:?}");
    assert_eq!(provenance["precision"], "f64 | f32", "{provenance:?}");
}

/// scripts/gpu-bench.sh, the measurement prepared for the first real GPU, in
/// its reduced size on this adapter (lavapipe in CI): every step runs and
/// leaves its output, its figures and its row of timings under $OUT.
#[test]
fn gpu_bench_script_runs_end_to_end_in_its_reduced_size() {
    if common::gpu_context().is_none() {
        return;
    }
    let out = common::scratch("gpu-bench");
    let run = std::process::Command::new("bash")
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/gpu-bench.sh"))
        .env("OUT", &out)
        .env("GPU_BENCH_SIZE", "reduced")
        .env("GEARSWEEP_BIN", env!("CARGO_BIN_EXE_gearsweep"))
        .output()
        .expect("bash runs the script");
    assert!(
        run.status.success(),
        "the script failed: {}",
        common::text(&run)
    );
    for file in [
        "machine.txt",
        "nvidia-smi.txt",
        "devices.txt",
        "bench.log",
        "bench_f64.log",
        "map.log",
        "map_f64.log",
        "ensemble.log",
        "map/map_improved_class.png",
        "ensemble/starts_improved.png",
    ] {
        assert!(
            out.join(file).is_file(),
            "no {file} under {}",
            out.display()
        );
    }
    let timings = std::fs::read_to_string(out.join("timings.txt")).expect("timings.txt");
    for name in ["bench", "bench_f64", "map", "map_f64", "ensemble"] {
        assert!(
            timings.lines().any(|l| l.starts_with(name)),
            "no {name} row in timings.txt:\n{timings}"
        );
    }
    let bench = std::fs::read_to_string(out.join("bench.log")).expect("bench.log");
    assert!(bench.contains("member-steps/s"), "{bench}");
    let f64_bench = std::fs::read_to_string(out.join("bench_f64.log")).expect("bench_f64.log");
    assert!(f64_bench.contains("gpu f64"), "{f64_bench}");
    for log in ["map.log", "map_f64.log"] {
        let map = std::fs::read_to_string(out.join(log)).expect("map log");
        assert!(map.contains("check passed"), "{log}: {map}");
    }
    let f64_map = std::fs::read_to_string(out.join("map_f64.log")).expect("map_f64.log");
    assert!(
        f64_map.contains("(f64)"),
        "the f64 map ran in f64: {f64_map}"
    );
}

/// The `--check` table names each member by its class as the classifier
/// names it (issue 26): a member that is not robustly periodic is compared
/// by its statistics, but one with a negative LLE on the reference is not
/// listed as "chaotic" (quasi-periodic at 3000 and 8000 rpm on this short
/// run), and a row called chaotic has a positive reference LLE.
#[test]
fn the_check_table_names_members_by_their_class() {
    use gearsweep::sweep::records::parse_class_label;
    if !common::gpu_available() {
        return;
    }
    let run = common::gearsweep(&[
        "sweep",
        "--backend",
        "gpu",
        "--model",
        "improved",
        "--speed",
        "2100,3000,4000,8000",
        "--transient",
        "200",
        "--cycles",
        "60",
        "--lyapunov",
        "--check",
        "4",
    ]);
    let printed = common::text(&run);
    assert!(run.status.success(), "{printed}");
    let header = printed
        .lines()
        .find(|l| l.trim_start().starts_with("member"))
        .expect("the check's table");
    let class_at = header.find("class").expect("a class column");
    let compared_at = header.find("compared").expect("a compared column");
    let rows: Vec<&str> = printed
        .lines()
        .filter(|l| l.contains("on the reference)"))
        .collect();
    assert_eq!(rows.len(), 4, "{printed}");
    let mut negative_not_periodic = 0;
    for row in rows {
        // The reference's class; "(here: X)" follows where the GPU
        // member's differs.
        let class = row[class_at..compared_at].trim();
        let class = class.split(" (here:").next().unwrap_or(class);
        let (class, _) = parse_class_label(class).unwrap_or_else(|| panic!("{class}: {row}"));
        let lle: f64 = row
            .split("here, ")
            .nth(1)
            .and_then(|r| r.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .expect("the reference's LLE");
        let compared = row[compared_at..].split("  ").next().unwrap_or("");
        if class == gearsweep::analysis::classify::ResponseClass::Chaotic {
            assert!(lle > 0.0, "{row}");
        }
        if lle < 0.0 && compared.starts_with("statistics") {
            negative_not_periodic += 1;
            assert_ne!(
                class,
                gearsweep::analysis::classify::ResponseClass::Chaotic,
                "{row}"
            );
        }
    }
    assert!(negative_not_periodic >= 1, "{printed}");
}

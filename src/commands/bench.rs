//! `gearsweep bench`: one fixed, documented sweep on each available backend:
//! the improved model at the defaults (Ra 0.8 µm, D 1.1, 128 steps per mesh
//! cycle, Xu friction, roll WM argument), `--members` speeds spread evenly over
//! 2000–15000 rpm, `--cycles` mesh cycles each (half transient, half recorded).
//! Figure of merit: member-steps per second; with the FLOP count of one RK4 step
//! (docs/PERFORMANCE.md) it gives the kernel's share of the device's peak rate.

use std::time::Instant;

use anyhow::Result;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::backend::gpu::{GpuBackend, GpuContext};
use gearsweep::model::{Config, InvalidParameter, Requirement, Variant};
use gearsweep::sweep::{jobs, run_sweep, Backend, Grid, RunPlan};

use crate::cli::{BackendChoice, BenchArgs, UsageError};
use serde_json::json;

use crate::commands::out::{json, outln};

/// Arithmetic operations (add, mul, div, sqrt, min/max; an FMA counts 2) of one
/// RK4 step of the improved model, 1.71 tooth pairs on average, as the kernel
/// does it (counted in docs/PERFORMANCE.md): 4 right-hand sides of 265 and the
/// RK4 combinations 132; the excitation comes from the stage table.
pub const FLOPS_PER_STEP: f64 = 1192.0;
/// Transcendental calls (exp, ln, tanh) of one such step, not in the above.
pub const TRANSCENDENTALS_PER_STEP: f64 = 55.0;

/// Peak f32 rate of known adapters, GFLOP/s (vendor datasheets, non-tensor FP32).
fn known_peak_gflops(name: &str) -> Option<f64> {
    let name = name.to_lowercase();
    let table: &[(&str, f64)] = &[
        ("h100 pcie", 51_200.0),
        ("h100", 66_900.0),
        ("h200", 66_900.0),
        ("a100", 19_500.0),
        ("v100", 15_700.0),
        ("l40s", 91_600.0),
        ("rtx 4090", 82_600.0),
    ];
    table
        .iter()
        .find(|(key, _)| name.contains(key))
        .map(|(_, peak)| *peak)
}

/// The value of the first `name : value` line of /proc/cpuinfo's text (the
/// first processor's).
fn cpuinfo_field<'a>(cpuinfo: &'a str, name: &str) -> Option<&'a str> {
    cpuinfo
        .lines()
        .filter_map(|l| l.split_once(':'))
        .find(|(key, _)| key.trim() == name)
        .map(|(_, value)| value.trim())
}

/// CPU clock from /proc/cpuinfo's text, MHz.
fn cpu_mhz(cpuinfo: &str) -> Option<f64> {
    cpuinfo_field(cpuinfo, "cpu MHz")?.parse().ok()
}

/// FMA pipes per core in the CPU peak model (their width is [`fma_pipe_bits`]).
const FMA_PIPES_PER_CORE: u32 = 2;

/// The width of a core's FMA pipes, from /proc/cpuinfo's first processor:
/// 128 bits on AMD Zen and Zen+ (family 23 below model 0x30, and Hygon's
/// family 24), where AVX2's 256-bit operations issue as two halves, and on any
/// core without AVX2; 256 bits on Zen 2 and later and on Intel's AVX2 cores
/// (Haswell and later). Cores with 512-bit pipes (Intel's AVX-512 server
/// parts, Zen 5) are counted at 256, so their peak is understated.
fn fma_pipe_bits(cpuinfo: &str) -> u32 {
    let field = |name: &str| cpuinfo_field(cpuinfo, name);
    let number = |name: &str| field(name).and_then(|v| v.parse::<u32>().ok());
    let avx2 = field("flags").is_some_and(|f| f.split_whitespace().any(|w| w == "avx2"));
    let zen1 = match (field("vendor_id"), number("cpu family"), number("model")) {
        (Some("AuthenticAMD"), Some(23), Some(model)) => model < 0x30,
        (Some("HygonGenuine"), Some(24), _) => true,
        _ => false,
    };
    if avx2 && !zen1 {
        256
    } else {
        128
    }
}

/// The peak FMA rate of a CPU running `vector_bits`-wide vectors of
/// `element_bits`-wide numbers, one model for the CPU backend (f64x4 lanes)
/// and for lavapipe (llvmpipe's f32 vectors):
///
/// ```text
/// peak = cores × lanes per pipe × pipes × 2 flops × clock,
/// lanes per pipe = min(vector_bits, pipe_bits) / element_bits
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
struct CpuPeak {
    cores: u32,
    mhz: f64,
    pipe_bits: u32,
    vector_bits: u32,
    element_bits: u32,
}

impl CpuPeak {
    /// This machine's cores and clock.
    fn here(vector_bits: u32, element_bits: u32) -> Option<CpuPeak> {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").ok()?;
        Some(CpuPeak {
            cores: std::thread::available_parallelism().ok()?.get() as u32,
            mhz: cpu_mhz(&cpuinfo)?,
            pipe_bits: fma_pipe_bits(&cpuinfo),
            vector_bits,
            element_bits,
        })
    }

    fn lanes_per_pipe(&self) -> u32 {
        self.vector_bits.min(self.pipe_bits) / self.element_bits
    }

    fn gflops(&self) -> f64 {
        let lanes = f64::from(self.cores * self.lanes_per_pipe() * FMA_PIPES_PER_CORE);
        lanes * 2.0 * self.mhz / 1000.0
    }

    /// The derivation, for the report.
    fn describe(&self) -> String {
        format!(
            "peak {:.0} GFLOP/s = {} cores × {} f{} lanes ({}-bit vectors on {}-bit FMA pipes) × {} pipes × 2 flops × {:.2} GHz",
            self.gflops(),
            self.cores,
            self.lanes_per_pipe(),
            self.element_bits,
            self.vector_bits,
            self.pipe_bits,
            FMA_PIPES_PER_CORE,
            self.mhz / 1000.0
        )
    }
}

/// lavapipe's adapter name carries its vector width: "llvmpipe (LLVM 15.0.6, 256 bits)".
fn software_vector_bits(name: &str) -> Option<u32> {
    name.split(", ")
        .nth(1)?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

fn bench_config(cycles: u32) -> Config {
    let mut config = Config::default();
    config.run.model = Variant::Improved;
    config.run.transient_cycles = cycles / 2;
    config.run.recorded_cycles = cycles - cycles / 2;
    config
}

struct Measurement {
    seconds: f64,
    member_steps: f64,
}

/// Times a sweep of `grid`; with `analyse`, the sink also does the host-side
/// analyses of `gearsweep sweep` (`MemberRecord::analyse`) for every record.
fn time_backend(
    backend: &mut dyn Backend,
    grid: &Grid,
    base: &Config,
    plan: &RunPlan,
    analyse: bool,
) -> Result<Measurement> {
    let clock = Instant::now();
    let mut count = 0u64;
    let mut checksum = 0.0;
    run_sweep(
        grid,
        base,
        plan,
        backend,
        None,
        &|_| {},
        |record| -> Result<()> {
            count += 1;
            if analyse {
                let analysed = record.analyse(base.run.poincare_tolerance, &base.analysis);
                checksum += analysed.metrics.ldmf + analysed.spectrum.len() as f64;
            }
            Ok(())
        },
    )?;
    std::hint::black_box(checksum);
    let seconds = clock.elapsed().as_secs_f64();
    Ok(Measurement {
        seconds,
        member_steps: (count * plan.member_steps()) as f64,
    })
}

fn report(label: &str, adapter: &str, m: &Measurement, peak_gflops: Option<f64>) -> f64 {
    let rate = m.member_steps / m.seconds;
    let gflops = rate * FLOPS_PER_STEP / 1e9;
    let share = peak_gflops
        .map(|peak| format!("{:.1} % of {peak:.0} GFLOP/s peak", 100.0 * gflops / peak))
        .unwrap_or_else(|| "peak unknown (--peak-gflops)".to_string());
    outln!("  {label:<4} {adapter}");
    outln!(
        "       {:.3e} member-steps/s ({:.3e} steps in {:.2} s); {gflops:.1} GFLOP/s + {:.2} G transcendentals/s; {share}",
        rate,
        m.member_steps,
        m.seconds,
        rate * TRANSCENDENTALS_PER_STEP / 1e9
    );
    rate
}

/// The cost of the analyses on `backend`, against its bare integration
/// (`plain`, timed with the plan's 16 Poincaré points): times the bare kernel
/// (K = 0, no series, no shadow), the sweep's analyses (K = 100, the DTE
/// series, host-side class and spectrum) and those with the Lyapunov shadow.
fn analyses_overhead(
    backend: &mut dyn Backend,
    grid: &Grid,
    base: &Config,
    plan: &RunPlan,
    plain: &Measurement,
) -> Result<()> {
    let bare_plan = RunPlan {
        poincare_k: 0,
        ..*plan
    };
    let analyses_plan = RunPlan {
        poincare_k: 100,
        ..*plan
    }
    .with_series(base, true);
    let shadow_plan = analyses_plan.with_lyapunov(base, true);
    // Warm-up outside the timing: each specialisation of the kernel compiles on first use.
    let warm = jobs(grid, base, 0..grid.len().min(64));
    for p in [&bare_plan, &analyses_plan, &shadow_plan] {
        backend.integrate(
            &warm,
            &RunPlan {
                transient_cycles: 1,
                recorded_cycles: 1,
                ..*p
            },
            &|_| {},
        )?;
    }
    let bare = time_backend(backend, grid, base, &bare_plan, false)?;
    let analyses = time_backend(backend, grid, base, &analyses_plan, true)?;
    let shadow = time_backend(backend, grid, base, &shadow_plan, true)?;
    let first = shadow_plan
        .lyapunov
        .map(|l| l.start_cycle(plan.transient_cycles as u64))
        .unwrap_or(0);
    outln!(
        "       analyses: bare {:.2} s (16 Poincaré points: {:.2} s); with the analyses {:.2} s = bare + {:.1} %; with the Lyapunov shadow too {:.2} s = {:.2}× the analyses without it (shadow from cycle {first} of {})",
        bare.seconds,
        plain.seconds,
        analyses.seconds,
        100.0 * (analyses.seconds / bare.seconds - 1.0),
        shadow.seconds,
        shadow.seconds / analyses.seconds,
        plan.total_cycles()
    );
    Ok(())
}

pub fn run(args: &BenchArgs) -> Result<()> {
    if args.members == 0 || args.cycles < 2 {
        return Err(UsageError::from(InvalidParameter::of_several(
            "--members/--cycles",
            Requirement::Allowed("members >= 1, cycles >= 2".to_string()),
        ))
        .into());
    }
    let base = bench_config(args.cycles);
    let n = args.members;
    let speeds: Vec<f64> = (0..n)
        .map(|i| 2000.0 + 13000.0 * i as f64 / (n.max(2) - 1) as f64)
        .collect();
    let grid =
        Grid::along_speed(vec![Variant::Improved], speeds, &base).map_err(UsageError::from)?;
    let plan = RunPlan::new(&base, 16, 100);
    outln!(
        "gearsweep bench: improved model, {n} members over 2000–15000 rpm, {} + {} cycles × {} steps each ({:.3e} member-steps)",
        plan.transient_cycles,
        plan.recorded_cycles,
        plan.steps_per_cycle,
        (grid.len() * plan.member_steps()) as f64
    );
    outln!("  FLOPs per RK4 step: {FLOPS_PER_STEP} arithmetic + {TRANSCENDENTALS_PER_STEP} transcendental (docs/PERFORMANCE.md)");

    let mut results = Vec::new();
    let mut cpu_rate = None;
    if matches!(args.backend, BackendChoice::Auto | BackendChoice::Cpu) {
        let mut cpu = CpuBackend;
        let m = time_backend(&mut cpu, &grid, &base, &plan, false)?;
        // The backend runs f64x4 lanes (256 bits with AVX2, two 128-bit halves
        // with SSE2): two f64 lanes per 128-bit pipe.
        let peak = CpuPeak::here(256, 64);
        cpu_rate = Some(report(
            "cpu",
            &cpu.info().adapter,
            &m,
            peak.map(|p| p.gflops()),
        ));
        if let Some(peak) = peak {
            outln!("       {}", peak.describe());
        }
        results.push(measured("cpu", &cpu.info().adapter, &m));
        if args.analyses {
            analyses_overhead(&mut cpu, &grid, &base, &plan, &m)?;
        }
    }
    if matches!(args.backend, BackendChoice::Auto | BackendChoice::Gpu) {
        let mut device = super::open_options()?.device;
        device.precision = args.precision.asked();
        match GpuContext::with_options(&device)? {
            Some(context) => {
                let (entry, rate) = time_gpu(context, args, (&grid, &base, &plan))?;
                results.push(entry);
                if let Some(cpu) = cpu_rate {
                    outln!("  gpu / cpu: {:.2}×", rate / cpu);
                }
            }
            None if args.backend == BackendChoice::Gpu => {
                return Err(UsageError::from(InvalidParameter::refused(
                    "--backend",
                    "gpu",
                    "wgpu finds no GPU adapter",
                ))
                .into());
            }
            None => outln!("  gpu  no adapter found (see `gearsweep devices`)"),
        }
    }
    json(&json!({
        "command": "bench",
        "members": n,
        "transient_cycles": plan.transient_cycles,
        "recorded_cycles": plan.recorded_cycles,
        "steps_per_cycle": plan.steps_per_cycle,
        "results": results,
    }));
    Ok(())
}

/// Times the GPU of `context` on the bench sweep (after a warm-up that
/// compiles the kernel) and reports it; its `--json` entry and its rate.
fn time_gpu(
    context: GpuContext,
    args: &BenchArgs,
    (grid, base, plan): (&Grid, &Config, &RunPlan),
) -> Result<(serde_json::Value, f64)> {
    let plan = *plan;
    let mut gpu = GpuBackend::new(context);
    let label = format!("gpu {}", gpu.context.precision.name());
    let scalar_bits = match gpu.context.precision {
        gearsweep::backend::gpu::Precision::F32 => 32,
        gearsweep::backend::gpu::Precision::F64 => 64,
    };
    // Warm-up outside the timing: the driver compiles the kernel on first use.
    let warm = jobs(grid, base, 0..grid.len().min(64));
    gpu.integrate(
        &warm,
        &RunPlan {
            transient_cycles: 1,
            recorded_cycles: 1,
            ..plan
        },
        &|_| {},
    )?;
    let m = time_backend(&mut gpu, grid, base, &plan, false)?;
    let name = gpu.context.summary.name.clone();
    // lavapipe: llvmpipe's f32 vectors on the CPU's FMA pipes, the
    // same model as the CPU backend's peak.
    let software_peak = gpu
        .context
        .summary
        .is_software()
        .then(|| software_vector_bits(&name).and_then(|bits| CpuPeak::here(bits, scalar_bits)))
        .flatten();
    let peak = args
        .peak_gflops
        .or_else(|| known_peak_gflops(&name))
        .or_else(|| software_peak.map(|p| p.gflops()));
    let rate = report(&label, &gpu.info().adapter, &m, peak);
    if let (None, Some(software_peak)) = (args.peak_gflops, software_peak) {
        outln!("       {}", software_peak.describe());
    }
    let mut entry = measured("gpu", &gpu.info().adapter, &m);
    entry["precision"] = json!(gpu.context.precision.name());

    outln!(
            "       device bytes per member, Poincaré storage excluded: {} (parameters, state and its read-back copy; stage tables shared per surface)",
            gpu.context.device_bytes_per_member()
        );
    if args.analyses {
        analyses_overhead(&mut gpu, grid, base, &plan, &m)?;
    }
    Ok((entry, rate))
}

/// A backend's timing in the `--json` document.
fn measured(backend: &str, adapter: &str, m: &Measurement) -> serde_json::Value {
    json!({
        "backend": backend,
        "adapter": adapter,
        "seconds": m.seconds,
        "member_steps": m.member_steps,
        "member_steps_per_s": m.member_steps / m.seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zen1(vector_bits: u32, element_bits: u32) -> CpuPeak {
        CpuPeak {
            cores: 2,
            mhz: 2000.0,
            pipe_bits: 128,
            vector_bits,
            element_bits,
        }
    }

    #[test]
    fn cpu_peak_counts_lanes_per_128_bit_pipe() {
        // Two Zen 1 cores at 2.0 GHz: 2 × 2 f64 lanes × 2 pipes × 2 × 2 GHz.
        assert_eq!(zen1(256, 64).gflops(), 32.0);
        // llvmpipe's 256-bit f32 vectors issue as two 128-bit halves: 4 lanes
        // per pipe, 64 GFLOP/s, not the 8 lanes (128 GFLOP/s) of its width.
        assert_eq!(zen1(256, 32).lanes_per_pipe(), 4);
        assert_eq!(zen1(256, 32).gflops(), 64.0);
        // A vector narrower than the pipe fills only its own width: two f32
        // lanes of 64 bits issue as two lanes, as many as f64 at 128.
        assert_eq!(zen1(64, 32).gflops(), 32.0);
    }

    #[test]
    fn fma_pipe_width_follows_the_core() {
        let cpu = |vendor: &str, family: u32, model: u32, flags: &str| {
            format!(
                "processor\t: 0\nvendor_id\t: {vendor}\ncpu family\t: {family}\nmodel\t\t: {model}\nmodel name\t: x\nflags\t\t: fpu sse2 {flags}\n"
            )
        };
        // Zen 1 (EPYC 7001: family 23 model 1), Zen+ (model 8): 128-bit pipes.
        assert_eq!(fma_pipe_bits(&cpu("AuthenticAMD", 23, 1, "avx2 fma")), 128);
        assert_eq!(fma_pipe_bits(&cpu("AuthenticAMD", 23, 8, "avx2 fma")), 128);
        assert_eq!(fma_pipe_bits(&cpu("HygonGenuine", 24, 1, "avx2 fma")), 128);
        // Zen 2 (model 0x31), Zen 4 (family 25 model 17), Intel AVX2: 256.
        assert_eq!(fma_pipe_bits(&cpu("AuthenticAMD", 23, 49, "avx2 fma")), 256);
        assert_eq!(
            fma_pipe_bits(&cpu("AuthenticAMD", 25, 17, "avx2 fma avx512f")),
            256
        );
        assert_eq!(
            fma_pipe_bits(&cpu("GenuineIntel", 6, 85, "avx2 fma avx512f")),
            256
        );
        // No AVX2, or nothing to read: 128.
        assert_eq!(
            fma_pipe_bits(&cpu("GenuineIntel", 6, 44, "sse4_2 avx")),
            128
        );
        assert_eq!(fma_pipe_bits(""), 128);
        // "model name" is not "model"; the clock is the first processor's.
        let text = cpu("AuthenticAMD", 25, 17, "avx2") + "cpu MHz\t\t: 2600.000\n";
        assert_eq!(cpuinfo_field(&text, "model"), Some("17"));
        assert_eq!(cpu_mhz(&text), Some(2600.0));
        // A Zen 4 core's 256-bit pipes hold all 8 lanes of llvmpipe's f32.
        let zen4 = CpuPeak {
            pipe_bits: 256,
            mhz: 2600.0,
            ..zen1(256, 32)
        };
        assert_eq!(zen4.lanes_per_pipe(), 8);
        assert_eq!(zen4.gflops(), 166.4);
    }

    #[test]
    fn llvmpipe_names_its_vector_width() {
        assert_eq!(
            software_vector_bits("llvmpipe (LLVM 15.0.6, 256 bits)"),
            Some(256)
        );
        assert_eq!(software_vector_bits("NVIDIA H100"), None);
    }
}

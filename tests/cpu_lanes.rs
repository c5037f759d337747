//! The CPU backend's fast path (members in f64 SIMD lanes, the excitation
//! from stage tables: `backend::lanes`, `backend::cpu::sweep_member_tabled`)
//! against the scalar f64 reference it must not replace (`sweep_member`).

mod common;

use gearsweep::backend::cpu::{sweep_member, sweep_member_tabled, CpuBackend};
use gearsweep::model::backlash::WmArgument;
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::{Backend, MemberJob, MemberRecord, RunPlan};

fn plan(config: &Config, transient: u32, recorded: u32, poincare_k: u32) -> RunPlan {
    let mut c = config.clone();
    c.run.transient_cycles = transient;
    c.run.recorded_cycles = recorded;
    RunPlan::new(&c, poincare_k, 8)
}

/// Every reading switch over all three models and five speeds (a lane group
/// of four and one of a single member per setting).
fn every_reading(base: &Config) -> Vec<MemberJob> {
    common::every_reading_jobs(base, &[2000.0, 5000.0, 9000.0, 13000.0, 15000.0])
}

/// Bound on the difference of two f64 runs of `steps` RK4 steps whose only
/// difference is the rounding of exp, ln and tanh (a few ulp): as
/// `common::f32_rounding_bound`, with f64's epsilon.
fn f64_rounding_bound(steps: u64, scale: f64) -> f64 {
    16.0 * (steps as f64).sqrt() * f64::EPSILON * scale
}

fn fields(r: &MemberRecord) -> [f64; 7] {
    [
        r.dte_min_um,
        r.dte_max_um,
        r.dte_rate_min_m_per_s,
        r.dte_rate_max_m_per_s,
        r.max_force_n,
        r.alpha_min_rad,
        r.alpha_max_rad,
    ]
}

/// Without friction nothing the lanes compute differs from the reference's
/// operations: traditional and compared members are bit for bit the
/// reference's. With friction the lanes' exp, ln and tanh are wide's, and
/// the records agree within the rounding bound.
#[test]
fn cpu_lanes_match_the_reference_under_every_reading() {
    let base = common::config(Variant::Improved, 8000.0);
    let js = every_reading(&base);
    let plan = plan(&base, 3, 3, 4);
    let records = CpuBackend
        .integrate(&js, &plan, &|_| {})
        .expect("integrates");
    let steps = plan.member_steps();
    let mut worst = 0.0f64;
    for (job, fast) in js.iter().zip(&records) {
        let reference = sweep_member::<f64>(job, &plan);
        let what = format!(
            "{:?} {} rpm member {}",
            job.spec.model, job.spec.speed_rpm, job.spec.index
        );
        assert!(
            fast.diverged_cycle.is_none() && reference.diverged_cycle.is_none(),
            "{what}: diverged"
        );
        if job.spec.model != Variant::Improved {
            assert_eq!(fast, &reference, "{what}: not bit-identical");
            continue;
        }
        for (a, b) in fields(fast).iter().zip(fields(&reference)) {
            let tol = f64_rounding_bound(steps, b.abs().max(1.0));
            assert!((a - b).abs() <= tol, "{what}: {a} vs {b} > {tol:e}");
            worst = worst.max((a - b).abs() / tol);
        }
        assert_eq!(
            fast.counts, reference.counts,
            "{what}: meshing-state counts"
        );
        assert_eq!(fast.poincare.len(), reference.poincare.len(), "{what}");
    }
    eprintln!("improved members: worst lanes–reference difference {worst:.3} of the bound");
}

/// The members that do not run in lanes (the time WM argument) take the
/// scalar path with the excitation from the stage table: the reference's bits.
#[test]
fn tabled_excitation_gives_the_reference_bits() {
    let mut base = common::config(Variant::Improved, 8000.0);
    let plan = plan(&base, 2, 2, 4);
    for argument in [WmArgument::Roll, WmArgument::Time] {
        base.surface.wm_argument = argument;
        let js = every_reading(&base);
        for job in js.iter().step_by(7) {
            assert_eq!(
                sweep_member_tabled(job, &plan),
                sweep_member::<f64>(job, &plan),
                "{argument:?} {:?} member {}",
                job.spec.model,
                job.spec.index
            );
        }
        if argument == WmArgument::Time {
            // Under the time argument the backend itself takes that path.
            let records = CpuBackend
                .integrate(&js[..8], &plan, &|_| {})
                .expect("integrates");
            for (job, record) in js.iter().zip(&records) {
                let reference = sweep_member::<f64>(job, &plan);
                assert_eq!(
                    record, &reference,
                    "time argument: member {}",
                    job.spec.index
                );
            }
        }
    }
}

/// Periodic and chaotic members of every model over the default plan (2000 +
/// 300 cycles): the fast path passes the sweep's own check against the
/// reference and its twins.
#[test]
fn cpu_lanes_pass_the_check_in_periodic_and_chaotic_regimes() {
    let base = common::config(Variant::Improved, 8000.0);
    let js = common::regime_members(&base);
    let plan = RunPlan::new(&base, 100, 100);
    let records = CpuBackend
        .integrate(&js, &plan, &|_| {})
        .expect("integrates");
    common::assert_passes_the_check(&js, &records, &plan, &base);
}

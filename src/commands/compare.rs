//! `gearsweep compare REFERENCE CANDIDATE`: two sweep files of the same grid,
//! member by member, with the tolerances of the CPU reference check.

use std::path::Path;

use anyhow::{bail, Result};

use rayon::prelude::*;

use gearsweep::backend::cpu::{reference_twins, sweep_member};
use gearsweep::model::{Config, InvalidParameter};
use gearsweep::output::sweep_file::read_sweep_file;
use gearsweep::output::OutputError;
use gearsweep::sweep::check::{compare, MemberCheck, Tolerances};
use gearsweep::sweep::{MemberJob, MemberRecord, MemberSpec, RunPlan, Start};

use crate::cli::UsageError;
use crate::commands::out::outln;

/// The error of flag `name` when `path` is not a verified sweep file.
fn refuse<'a>(name: &'static str, path: &'a Path) -> impl Fn(OutputError) -> anyhow::Error + 'a {
    move |e| UsageError::from(InvalidParameter::refused(name, path.display(), e)).into()
}

pub fn run(reference_path: &Path, candidate_path: &Path) -> Result<()> {
    // A file that is not a verified sweep file is bad input (exit 2), refused
    // before anything of it is compared.
    let file = read_sweep_file(reference_path).map_err(refuse("REFERENCE", reference_path))?;
    let (reference, (steps, recorded)) = (file.records, file.plan);
    let candidate = read_sweep_file(candidate_path)
        .map_err(refuse("CANDIDATE", candidate_path))?
        .records;
    if reference.len() != candidate.len()
        || reference
            .iter()
            .zip(&candidate)
            .any(|(a, b)| a.spec != b.spec)
    {
        let allowed = format!(
            "a sweep of the same grid as {} ({} vs {} members)",
            reference_path.display(),
            candidate.len(),
            reference.len()
        );
        return Err(UsageError::from(InvalidParameter::new(
            "CANDIDATE",
            candidate_path.display(),
            allowed,
        ))
        .into());
    }
    let points = reference.first().map(|r| r.poincare.len()).unwrap_or(0);
    let distinct = file
        .config
        .as_ref()
        .map(|c| c.run.poincare_tolerance)
        .unwrap_or(1e-3);
    let tol = Tolerances::new(steps, recorded, points as u32, distinct);
    let mut periodic = 0;
    let mut failures = Vec::new();
    let mut worst_periodic = 0.0f64;
    // Without twins in the files every member is first judged robust; the ones
    // outside are then re-run on the CPU f64 reference with perturbed twins.
    for (r, c) in reference.iter().zip(&candidate) {
        let check = compare(c, r, std::slice::from_ref(r), &tol);
        if check.periodic {
            periodic += 1;
            worst_periodic = worst_periodic.max(check.poincare_error.unwrap_or(0.0));
        }
        if !check.passed {
            failures.push((r.spec, check));
        }
    }
    outln!(
        "compared {} members ({periodic} periodic, {} chaotic; {points} Poincaré points each), tolerances {tol:?}",
        reference.len(),
        reference.len() - periodic
    );
    outln!("  worst periodic Poincaré error: {worst_periodic:.2e} of the range");
    let mismatches = match (&file.config, failures.is_empty()) {
        (Some(config), false) => {
            let plan_of = (steps, recorded, points as u32);
            recheck(config, plan_of, &failures, &candidate, &tol)
        }
        _ => failures.len(),
    };
    if mismatches == 0 {
        outln!(
            "  all {} members agree within the tolerances",
            reference.len()
        );
        Ok(())
    } else {
        bail!(
            "{mismatches} of {} members outside the tolerances",
            reference.len()
        )
    }
}

/// The configuration of a member read from a file: `base` with its model,
/// speed, Ra and D (both gears).
fn spec_config(base: &Config, spec: &MemberSpec) -> Config {
    let mut config = base.clone();
    config.run.model = spec.model;
    config.run.speed_rpm = spec.speed_rpm;
    config.surface.ra_1_um = spec.ra_um;
    config.surface.ra_2_um = spec.ra_um;
    config.surface.dim_1 = spec.dim;
    config.surface.dim_2 = spec.dim;
    config
}

/// Where member `index` of `records` started.
fn c_start(records: &[MemberRecord], index: u64) -> Start {
    records
        .iter()
        .find(|r| r.spec.index == index)
        .map_or(Start::Equilibrium, |r| r.start)
}

/// Re-runs the members outside the first pass on the CPU f64 reference with
/// perturbed twins and prints those still outside; returns how many are.
fn recheck(
    config: &Config,
    (steps, recorded, points): (u32, u32, u32),
    failures: &[(MemberSpec, MemberCheck)],
    candidate: &[MemberRecord],
    tol: &Tolerances,
) -> usize {
    outln!(
        "  re-running the {} members outside on the CPU f64 reference with perturbed twins:",
        failures.len()
    );
    let mut base = config.clone();
    base.run.steps_per_cycle = steps;
    base.run.recorded_cycles = recorded;
    let plan = RunPlan::new(&base, points, 100);
    let rechecks: Vec<_> = failures
        .par_iter()
        .map(|(spec, _)| {
            let job = MemberJob {
                spec: *spec,
                config: spec_config(&base, spec),
                start: c_start(candidate, spec.index),
            };
            let r = sweep_member::<f64>(&job, &plan);
            let twins: Vec<_> = reference_twins(&job, &plan, &tol.perturbations_um);
            let c = candidate
                .iter()
                .find(|c| c.spec.index == spec.index)
                .expect("invariant: same grid");
            (spec, compare(c, &r, &twins, tol))
        })
        .collect();
    let mut mismatches = 0;
    let mut sensitive = 0;
    for (spec, check) in &rechecks {
        if check.sensitive {
            sensitive += 1;
        }
        if !check.passed {
            mismatches += 1;
            outln!(
                "    outside: member {} {} {} rpm Ra {} D {} ({}): {check:?}",
                spec.index,
                spec.model.name(),
                spec.speed_rpm,
                spec.ra_um,
                spec.dim,
                if check.sensitive {
                    "sensitive"
                } else {
                    "robust"
                }
            );
        }
    }
    outln!(
        "  of those, {sensitive} are sensitive (an f64 run from r + {:?} µm leaves the reference's orbit); {} agree within the tolerances or the twins' own differences",
        tol.perturbations_um,
        rechecks.len() - mismatches
    );
    mismatches
}

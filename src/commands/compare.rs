//! `gearsweep compare REFERENCE CANDIDATE`: two sweep files of the same grid,
//! member by member, with the tolerances of the CPU reference check.

use std::path::Path;

use anyhow::{bail, Result};

use rayon::prelude::*;

use gearsweep::backend::cpu::{reference_twins, sweep_member};
use gearsweep::model::{Config, InvalidParameter};
use gearsweep::output::sweep_file::{read_sweep_file, read_sweep_parts, SweepFile};
use gearsweep::output::OutputError;
use gearsweep::sweep::check::{compare, list_um, MemberCheck, Tolerances};
use gearsweep::sweep::{MemberJob, MemberRecord, MemberSpec, RunPlan, Start};

use crate::cli::UsageError;
use serde_json::json;

use crate::commands::out::{json, outln};

/// The error of flag `name` when `path` is not a verified sweep file.
fn refuse<'a>(name: &'static str, path: &'a Path) -> impl Fn(OutputError) -> anyhow::Error + 'a {
    move |e| UsageError::from(InvalidParameter::refused(name, path.display(), e)).into()
}

pub fn run(reference_path: &Path, candidate_path: &Path) -> Result<()> {
    // A file that is not a verified sweep file is bad input (exit 2), refused
    // before anything of it is compared.
    let file = read_sweep_file(reference_path).map_err(refuse("REFERENCE", reference_path))?;
    let candidate_file =
        read_sweep_file(candidate_path).map_err(refuse("CANDIDATE", candidate_path))?;
    comparable(reference_path, &file, candidate_path, &candidate_file)?;
    let (reference, (steps, recorded)) = (file.records, file.plan);
    let candidate = candidate_file.records;
    let points = reference
        .iter()
        .map(|r| r.poincare.len())
        .max()
        .unwrap_or(0);
    let distinct = file
        .config
        .as_ref()
        .map(|c| c.run.poincare_tolerance)
        .unwrap_or(1e-3);
    let tol = Tolerances::new(steps, recorded, points as u32, distinct);
    let mut periodic = 0;
    let mut diverged = Diverged::default();
    let mut failures = Vec::new();
    let mut worst_periodic = 0.0f64;
    // Without twins in the files every member is first judged robust; the ones
    // outside are then re-run on the CPU f64 reference with perturbed twins.
    // A member that diverged in either file is counted as diverged, neither
    // agreeing nor outside the tolerances.
    for (r, c) in reference.iter().zip(&candidate) {
        if diverged.count(r, c) {
            continue;
        }
        let check = compare(c, r, std::slice::from_ref(r), &tol);
        if check.periodic {
            periodic += 1;
            worst_periodic = worst_periodic.max(check.poincare_error.unwrap_or(0.0));
        }
        if !check.passed {
            failures.push((r.spec, check));
        }
    }
    let compared = reference.len() - diverged.total();
    outln!(
        "compared {compared} members ({periodic} periodic, compared on the orbit; {} not periodic, compared by their statistics; {points} Poincaré points each); {}",
        compared - periodic,
        diverged.describe()
    );
    outln!("  tolerances: {tol}");
    outln!("  worst periodic Poincaré error: {worst_periodic:.2e} of the range");
    let mismatches = match (&file.config, failures.is_empty()) {
        (Some(config), false) => {
            let plan_of = (steps, recorded, points as u32);
            recheck(config, plan_of, &failures, &candidate, &tol)
        }
        _ => failures.len(),
    };
    let one_sided = diverged.reference_only + diverged.candidate_only;
    json(&json!({
        "command": "compare",
        "reference": reference_path.display().to_string(),
        "candidate": candidate_path.display().to_string(),
        "compared": compared,
        "periodic": periodic,
        "not_periodic": compared - periodic,
        // The same count under its earlier, misleading name (kept for
        // readers of earlier output).
        "chaotic": compared - periodic,
        "poincare_points": points,
        "diverged": {
            "both": diverged.both,
            "reference_only": diverged.reference_only,
            "candidate_only": diverged.candidate_only,
        },
        "tolerances": tol.to_string(),
        "worst_periodic_poincare_error": worst_periodic,
        "outside_tolerances": mismatches,
        "agree": mismatches == 0 && one_sided == 0,
    }));
    if mismatches == 0 && one_sided == 0 {
        outln!("  all {compared} members compared agree within the tolerances");
        return Ok(());
    }
    if mismatches == 0 {
        outln!("  all {compared} members compared agree within the tolerances");
    }
    let mut why = Vec::new();
    if mismatches > 0 {
        why.push(format!(
            "{mismatches} of the {compared} members compared outside the tolerances"
        ));
    }
    if one_sided > 0 {
        why.push(format!("{one_sided} member(s) diverged in one file only"));
    }
    bail!("{}", why.join("; "))
}

/// Members that diverged, by the file they diverged in.
#[derive(Default)]
struct Diverged {
    both: usize,
    reference_only: usize,
    candidate_only: usize,
}

impl Diverged {
    /// Counts the pair if either member diverged; whether it did.
    fn count(&mut self, reference: &MemberRecord, candidate: &MemberRecord) -> bool {
        match (reference.diverged(), candidate.diverged()) {
            (true, true) => self.both += 1,
            (true, false) => self.reference_only += 1,
            (false, true) => self.candidate_only += 1,
            (false, false) => return false,
        }
        true
    }

    fn total(&self) -> usize {
        self.both + self.reference_only + self.candidate_only
    }

    fn describe(&self) -> String {
        format!(
            "{} diverged ({} in both files, {} in the reference only, {} in the candidate only)",
            self.total(),
            self.both,
            self.reference_only,
            self.candidate_only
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

/// Refuses (exit 2, naming the reason) files that cannot be compared member by
/// member: one without sweep members (a `simulate` record), sweeps of another
/// plan (steps per cycle, recorded cycles), configuration, grid or kept
/// points, or of other members.
fn comparable(
    reference_path: &Path,
    reference: &SweepFile,
    candidate_path: &Path,
    candidate: &SweepFile,
) -> Result<()> {
    let refused = |name: &'static str, path: &Path, why: String| -> anyhow::Error {
        UsageError::from(InvalidParameter::refused(name, path.display(), why)).into()
    };
    for (name, path, file) in [
        ("REFERENCE", reference_path, reference),
        ("CANDIDATE", candidate_path, candidate),
    ] {
        if file.records.is_empty() {
            return Err(refused(
                name,
                path,
                "it holds no sweep members (/sweep/member): compare takes two sweep files, not `simulate` records".to_string(),
            ));
        }
    }
    let against = |what: String| format!("{what} than {}", reference_path.display());
    if candidate.plan != reference.plan {
        return Err(refused(
            "CANDIDATE",
            candidate_path,
            against(format!(
                "it was run with {} steps per cycle and {} recorded cycles, not {} and {}: another plan",
                candidate.plan.0, candidate.plan.1, reference.plan.0, reference.plan.1
            )),
        ));
    }
    if let (Ok(a), Ok(b)) = (
        read_sweep_parts(reference_path),
        read_sweep_parts(candidate_path),
    ) {
        let differences = b
            .identity
            .differences(&a.identity, ["in CANDIDATE", "in REFERENCE"]);
        if !differences.is_empty() {
            return Err(refused(
                "CANDIDATE",
                candidate_path,
                against(format!(
                    "it holds another sweep ({})",
                    differences.join("; ")
                )),
            ));
        }
    }
    let (a, b) = (&reference.records, &candidate.records);
    if a.len() != b.len() || a.iter().zip(b).any(|(a, b)| a.spec != b.spec) {
        return Err(refused(
            "CANDIDATE",
            candidate_path,
            against(format!(
                "it holds other members ({} against {}): another grid or part",
                b.len(),
                a.len()
            )),
        ));
    }
    Ok(())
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
                "    outside: member {} {} {} rpm Ra {} D {} ({}): {check}",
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
        "  of those, {sensitive} are sensitive (an f64 run from r + {} µm leaves the reference's orbit); {} agree within the tolerances or the twins' own differences",
        list_um(&tol.perturbations_um),
        rechecks.len() - mismatches
    );
    mismatches
}

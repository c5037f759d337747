//! `gearsweep simulate`: one trajectory on the CPU reference. Ctrl-C during
//! the integration ends the run at once (nothing is on disk yet); during the
//! writing of `--out` it lets the file finish and then stops (exit 130).

use anyhow::Result;

use gearsweep::analysis::lyapunov::Lyapunov;
use gearsweep::analysis::spectrum::strongest_lines;
use gearsweep::analysis::Summary;
use gearsweep::job::simulation::{
    SectionPoints, SimulationJob, SimulationPrecision, SimulationSpec,
};
use gearsweep::model::Config;
use gearsweep::output::run_plot::{conditions, simulation_plots, Section};
use serde_json::json;

use super::stop::{check, Saving};

use crate::cli::{self, Precision, SimulateArgs};
use crate::commands::out::{errln, json, outln};

pub fn run(args: &SimulateArgs) -> Result<()> {
    let config = cli::resolve_simulate(args)?;
    let style = args.figures.style()?;
    let job = SimulationJob::prepare(SimulationSpec {
        config,
        precision: match args.precision {
            Precision::F64 => SimulationPrecision::F64,
            Precision::F32 => SimulationPrecision::F32,
        },
        start: gearsweep::integrate::Start::Equilibrium,
        lyapunov: args.lyapunov,
        out: args.out.clone(),
        command_line: super::command_line(),
        compression: super::compression()?,
        limits: args.limits.limits(args.out.as_deref()),
    })
    .map_err(super::sweep::job_error)?;
    let mut run = job.integrate()?;
    run.table1 = gearsweep::paper::table1::provenance_label(&run.config);
    for notice in gearsweep::paper::table1::notices(&run.config) {
        errln!("notice: {notice}");
    }
    let (config, summary) = (&run.config, &run.summary);
    print_summary(config, args.precision, summary, run.seconds);
    if args.lyapunov {
        match run.lyapunov {
            Some(l) => outln!(
                "  largest Lyapunov exponent {:>+10.4} ± {:.4} per mesh period, {:+.2} ± {:.2} /s (over {} cycles; error from {} block means)",
                l.per_cycle, l.error_per_cycle, l.per_second, l.error_per_second, l.cycles, l.blocks
            ),
            None => outln!(
                "  largest Lyapunov exponent: not estimated (the shadow trajectory left the bound)"
            ),
        }
    }
    let mut files: Vec<String> = Vec::new();
    // A stop while the file is written lets it finish (write_simulation has
    // no safe point; it removes its `.partial` on an error): a whole file is
    // kept, no part of one.
    let saving = Saving::begin("finishing the file being written, then stopping");
    let written = run.write()?;
    drop(saving);
    if let Some((written, _)) = written {
        check(|| format!("{} was written whole; no plots drawn", written.display()))?;
        outln!(
            "  wrote {} ({} /gear/state, {} /gear/poincare, 1 /run/summary, 1 /run/spectrum)",
            written.display(),
            run.trajectory.records.len(),
            summary.poincare.len()
        );
        files.push(written.display().to_string());
    }
    if let Some(dir) = &args.plot {
        let label = conditions(config);
        let precision = match args.precision {
            Precision::F64 => SimulationPrecision::F64,
            Precision::F32 => SimulationPrecision::F32,
        };
        let section = SectionPoints::of(config, precision, &run.trajectory, args.section_points)?;
        let section = Section {
            points: &section.points,
            distinct: section.distinct,
            what: &section.what,
        };
        for path in simulation_plots(dir, &label, &run.trajectory, &section, &style)? {
            outln!("  wrote {}", path.display());
            files.push(path.display().to_string());
        }
    }
    json(&document(
        config,
        (args.precision, run.seconds),
        summary,
        (args.lyapunov, run.lyapunov),
        &files,
    ));
    Ok(())
}

/// The `--json` document of a run (docs/OUTPUT.md, "--json").
fn document(
    config: &Config,
    (precision, seconds): (Precision, f64),
    s: &Summary,
    (asked, lyapunov): (bool, Option<Lyapunov>),
    files: &[String],
) -> serde_json::Value {
    let (run, surface) = (&config.run, &config.surface);
    let lines: Vec<serde_json::Value> = strongest_lines(&s.spectrum, 4)
        .iter()
        .map(|(f, a)| json!({"order": f, "amplitude_um": a}))
        .collect();
    let lyapunov = match (asked, lyapunov) {
        (false, _) => json!("not assessed"),
        (true, None) => json!("not estimated"),
        (true, Some(l)) => {
            json!({
                "per_cycle": l.per_cycle,
                "per_second": l.per_second,
                "cycles": l.cycles,
                "error_per_cycle": l.error_per_cycle,
                "error_per_second": l.error_per_second,
                "blocks": l.blocks,
            })
        }
    };
    json!({
        "command": "simulate",
        "model": run.model.name(),
        "speed_rpm": run.speed_rpm,
        "ra_um": [surface.ra_1_um, surface.ra_2_um],
        "dim": [surface.dim_1, surface.dim_2],
        "steps_per_cycle": run.steps_per_cycle,
        "transient_cycles": run.transient_cycles,
        "recorded_cycles": run.recorded_cycles,
        "precision": precision.name(),
        "seconds": seconds,
        "dte_pp_um": s.dte_pp_um,
        "dte_min_um": s.dte_min_um,
        "dte_max_um": s.dte_max_um,
        "alpha_pp_deg": s.alpha_pp_deg,
        "surface_share": s.surface_share,
        "separation_share": s.separation_share,
        "back_share": s.back_share,
        "ldmf": s.ldmf,
        "poincare_distinct": s.poincare_distinct,
        "poincare_points": s.poincare.len(),
        "common_max_um": s.common_max_um,
        "spectrum_lines": lines,
        "lyapunov": lyapunov,
        "files": files,
    })
}

fn print_summary(config: &Config, precision: Precision, s: &Summary, seconds: f64) {
    let run = &config.run;
    let surface = &config.surface;
    outln!(
        "gearsweep simulate: {} model, {} rpm, Ra {}/{} µm, D {}/{}, {} steps/cycle, {} transient + {} recorded cycles ({}, {:.2} s)",
        run.model.name(),
        run.speed_rpm,
        surface.ra_1_um,
        surface.ra_2_um,
        surface.dim_1,
        surface.dim_2,
        run.steps_per_cycle,
        run.transient_cycles,
        run.recorded_cycles,
        precision.name(),
        seconds
    );
    outln!(
        "  DTE peak-to-peak          {:>10.4} µm  (min {:.4}, max {:.4})",
        s.dte_pp_um,
        s.dte_min_um,
        s.dte_max_um
    );
    outln!("  pressure angle p-p        {:>10.5} °", s.alpha_pp_deg);
    outln!(
        "  tooth-surface contact     {:>10.4} %",
        100.0 * s.surface_share
    );
    outln!(
        "  separation                {:>10.4} %",
        100.0 * s.separation_share
    );
    outln!(
        "  back contact              {:>10.4} %",
        100.0 * s.back_share
    );
    outln!("  LDMF (max F_p / F_s)      {:>10.4}", s.ldmf);
    outln!(
        "  distinct Poincaré points  {:>10} of {} (tolerance {} of the set's own range)",
        s.poincare_distinct,
        s.poincare.len(),
        config.run.poincare_tolerance
    );
    outln!(
        "  common mode max           {:>10.3e} µm |x1 + x2|, {:.3e} µm |y1 + y2|{}",
        s.common_max_um[0],
        s.common_max_um[1],
        if s.common_max_um[0].max(s.common_max_um[1]) > config.analysis.symmetry_tolerance_um {
            " (off the symmetric subspace)"
        } else {
            ""
        }
    );
    let lines: Vec<String> = strongest_lines(&s.spectrum, 4)
        .iter()
        .map(|(f, a)| format!("{f:.3} ({a:.3} µm)"))
        .collect();
    outln!("  DTE spectrum, strongest   f/f_m = {}", lines.join(", "));
}

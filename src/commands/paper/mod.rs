//! `gearsweep paper`: regenerates the paper's Figs. 4–7 from the defaults of
//! docs/MODEL.md or a `--config` over them (nothing tuned per figure), sets
//! them beside a `--baseline` run and a calibration's tables when asked, and
//! sets every quantitative
//! statement of the paper beside ours with a verdict: `numbers.json` (every
//! number), `REPRODUCTION.md` (the table, the conclusions, the runtimes), the
//! PNGs and one MCAP per figure. The statements, their measures and their
//! scoring are the library's (gearsweep::paper); this module runs the figures
//! and writes the files, on one backend selected once.

mod causes;
mod fig4;
mod fingerprints;
mod orbits;
mod report;
mod sensitivity;
pub(crate) mod singles;

use gearsweep::output::plot::write_text;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

use gearsweep::model::{InvalidParameter, Variant};
use gearsweep::paper::calibrate::{statements_table, Evaluation};
use gearsweep::paper::{Claim, SingleRun};

use super::calibrate::read_log;
use super::select_backend;
use crate::cli::{PaperArgs, UsageError};
use crate::commands::out::outln;

/// Initial states per speed of the causes (`--starts`).
const DEFAULT_STARTS: u32 = 8;

const MODELS: [Variant; 3] = [Variant::Traditional, Variant::Compared, Variant::Improved];

/// The figures `--fig` asks for, after checking `--speed-max` and `--speed-step`.
fn figures(args: &PaperArgs) -> Result<Vec<u32>> {
    if !(args.speed_max > 2000.0 && args.speed_max <= 1.0e5) {
        return Err(UsageError::from(InvalidParameter::new(
            "--speed-max",
            args.speed_max,
            "2000 < max <= 100000 rpm",
        ))
        .into());
    }
    if !(args.speed_step > 0.0 && args.speed_step.is_finite() && args.speed_step <= 1000.0) {
        return Err(UsageError::from(InvalidParameter::new(
            "--speed-step",
            args.speed_step,
            "0 < step <= 1000 rpm",
        ))
        .into());
    }
    if let Some(n) = args.starts.filter(|&n| n > 64) {
        return Err(UsageError::from(InvalidParameter::new(
            "--starts",
            n,
            "0 to 64 initial states per speed",
        ))
        .into());
    }
    // The causes are the defaults' edition's: elsewhere these flags would
    // be ignored, so they are refused.
    let edition = args.fig == "all" && args.config.is_none() && args.baseline.is_none();
    for (flag, given) in [
        ("--starts", args.starts.is_some()),
        ("--fitted", args.fitted.is_some()),
    ] {
        if given && !edition {
            return Err(UsageError::from(InvalidParameter::new(
                flag,
                "given",
                "only with --fig all and without --config and --baseline (the defaults' report, whose causes it feeds)",
            ))
            .into());
        }
    }
    match args.fig.as_str() {
        "all" => Ok(vec![4, 5, 6, 7]),
        f => match f.parse::<u32>() {
            Ok(n @ 4..=7) => Ok(vec![n]),
            _ => {
                Err(UsageError::from(InvalidParameter::new("--fig", f, "4, 5, 6, 7 or all")).into())
            }
        },
    }
}

/// The calibration's tables: the screening (DIR/screen) as readings ×
/// statements, the search (DIR/search: its base beside its best by fit
/// loss), and every DIR/robustness-NAME run as a column of statements over
/// initial states; at least one of them must be there.
fn calibration_tables(dir: &Path) -> Result<String> {
    let refuse = |why: String| -> anyhow::Error {
        UsageError::from(InvalidParameter::refused(
            "--calibration",
            dir.display(),
            why,
        ))
        .into()
    };
    let log_of = |name: &str| -> Result<Vec<Evaluation>> {
        let path = dir.join(name).join("evaluations.jsonl");
        if !path.exists() {
            return Ok(Vec::new());
        }
        Ok(read_log(&path)?.0)
    };
    let mut s = String::new();
    let screen = log_of("screen")?;
    if let Some(first) = screen.first() {
        s.push_str(&format!(
            "## Readings × statements\n\nFrom `{}/screen` (`gearsweep calibrate --screen`): each column the defaults with one reading or value changed, scored from its own Fig. 4 sweep ({}). ✓ reproduced, ~ same trend, ✗ not reproduced.\n\n",
            dir.display(),
            first.plan
        ));
        let columns: Vec<(String, &Evaluation)> =
            screen.iter().map(|e| (e.candidate.label(), e)).collect();
        s.push_str(&statements_table(&columns));
    }
    let search = log_of("search")?;
    if let (Some(base), Some(best)) = (
        search.first(),
        search
            .iter()
            .reduce(|best, e| if e.fit_loss < best.fit_loss { e } else { best }),
    ) {
        s.push_str(&format!(
            "\n## The search\n\nFrom `{}/search` (`gearsweep calibrate`, {} candidates, {}): its base beside its best by fit loss (the FITTED one). ✓ reproduced, ~ same trend, ✗ not reproduced.\n\n",
            dir.display(),
            search.len(),
            base.plan
        ));
        let columns = [
            ("base".to_string(), base),
            (format!("best: {}", best.candidate.label()), best),
        ];
        s.push_str(&statements_table(&columns));
    }
    let mut robust: Vec<(String, Evaluation)> = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let Some(label) = name.strip_prefix("robustness-") else {
            continue;
        };
        let (log, _) = read_log(&path.join("evaluations.jsonl"))?;
        if let Some(first) = log.into_iter().next() {
            robust.push((label.to_string(), first));
        }
    }
    if !robust.is_empty() {
        s.push_str(&format!(
            "\n## Robustness over initial states\n\nFrom `{}/robustness-*` (`gearsweep calibrate --base-only --initial N`): every statement scored on the sweep of each initial state (an Owen-scrambled Sobol set over Δr ∈ ±b0, Δr′ ∈ ±2π b0 per mesh period around the static equilibrium, the same starts at every speed; {}). A cell is the number of starts that reproduce the statement and the verdict most starts reach; a landmark in a multistable window is a fraction, not one number.\n\n",
            dir.display(),
            robust[0].1.plan
        ));
        let columns: Vec<(String, &Evaluation)> =
            robust.iter().map(|(l, e)| (l.clone(), e)).collect();
        s.push_str(&statements_table(&columns));
    }
    if s.is_empty() {
        return Err(refuse(
            "needs DIR/screen, DIR/search or DIR/robustness-*, each with the evaluations.jsonl of a `gearsweep calibrate` run".into(),
        ));
    }
    s.push('\n');
    Ok(s)
}

/// What REPRODUCTION.md sets beside this run: `--config`'s name and label,
/// the `--baseline` claims, the `--calibration` tables.
fn edition(args: &PaperArgs) -> Result<report::Edition> {
    let config = match &args.config {
        Some(path) => {
            let text = gearsweep::output::reader::read_text(path).map_err(|e| {
                UsageError::from(InvalidParameter::refused("--config", path.display(), e))
            })?;
            let fitted = text
                .starts_with("# FITTED")
                .then(|| gearsweep::paper::calibrate::figures_of_header(&text));
            Some((path.display().to_string(), fitted))
        }
        None => None,
    };
    let baseline = match &args.baseline {
        Some(dir) => {
            let path = dir.join("numbers.json");
            let text = gearsweep::output::reader::read_text(&path).map_err(|e| {
                UsageError::from(InvalidParameter::refused(
                    "--baseline",
                    dir.display(),
                    format!("needs the numbers.json of a `gearsweep paper` run ({e})"),
                ))
            })?;
            let claims: Vec<Claim> = serde_json::from_str(&text).map_err(|e| {
                UsageError::from(InvalidParameter::refused(
                    "--baseline",
                    path.display(),
                    format!("not the numbers.json of a `gearsweep paper` run: {e}"),
                ))
            })?;
            Some(claims)
        }
        None => None,
    };
    let calibration = match &args.calibration {
        Some(dir) => calibration_tables(dir)?,
        None => String::new(),
    };
    Ok(report::Edition {
        config,
        baseline,
        calibration,
        subspace: String::new(),
        table1: String::new(),
        causes: false,
    })
}

/// Figs. `figures` into `out`, their claims (and conclusion 3's, with Figs.
/// 6 and 7) into `claims` and their times into `seconds`; returns the Fig.
/// 4 rows (empty without Fig. 4), which the causes read.
fn run_figures(
    (args, figures, out): (&PaperArgs, &[u32], &Path),
    (base, style): (
        &gearsweep::model::Config,
        &gearsweep::output::figure::FigureStyle,
    ),
    backend: &mut dyn gearsweep::sweep::Backend,
    (claims, seconds): (&mut Vec<Claim>, &mut BTreeMap<String, f64>),
) -> Result<Vec<gearsweep::paper::SweepRow>> {
    let (mut dims, mut ras): (Vec<SingleRun>, Vec<SingleRun>) = (Vec::new(), Vec::new());
    let mut fig4_rows = Vec::new();
    for fig in figures {
        let clock = Instant::now();
        match fig {
            4 => {
                let (fig4, rows) = fig4::fig4(
                    &fig4::Fig4Settings {
                        out,
                        speed_step: args.speed_step,
                        speed_max: args.speed_max,
                        base,
                        style,
                    },
                    backend,
                )?;
                claims.extend(fig4);
                fig4_rows = rows;
            }
            5 => claims.extend(singles::fig5(out, base, style)?),
            6 => {
                let (runs, fig6) = singles::fig6(out, base, style)?;
                dims = runs;
                claims.extend(fig6);
            }
            _ => {
                let (runs, fig7) = singles::fig7(out, base, style)?;
                ras = runs;
                claims.extend(fig7);
            }
        }
        let s = clock.elapsed().as_secs_f64();
        outln!("    done in {s:.1} s");
        seconds.insert(format!("fig{fig}"), s);
    }
    if !dims.is_empty() && !ras.is_empty() {
        claims.extend(singles::conclusion3(&dims, &ras)?);
    }
    Ok(fig4_rows)
}

/// The causes' runs (the defaults' edition), `causes.json`, and their
/// section of REPRODUCTION.md.
fn causes_report(
    (args, base, out): (&PaperArgs, &gearsweep::model::Config, &Path),
    (claims, fig4_rows): (&[Claim], &[gearsweep::paper::SweepRow]),
    backend: &mut dyn gearsweep::sweep::Backend,
    seconds: &mut BTreeMap<String, f64>,
) -> Result<String> {
    let clock = Instant::now();
    let runs = causes::gather(
        &causes::CauseSettings {
            base,
            speed_step: args.speed_step,
            speed_max: args.speed_max,
            starts: args.starts.unwrap_or(DEFAULT_STARTS),
            fitted: args.fitted.as_deref(),
        },
        fig4_rows,
        backend,
    )?;
    seconds.insert("causes".to_string(), clock.elapsed().as_secs_f64());
    let (text, json) = causes::section(claims, &runs);
    write_text(
        &out.join("causes.json"),
        &serde_json::to_string_pretty(&json)?,
    )?;
    Ok(text)
}

pub fn run(args: &PaperArgs) -> Result<()> {
    let figures = figures(args)?;
    // Read before the work: a bad --baseline or --calibration costs nothing.
    let mut edition = edition(args)?;
    let style = args.figures.style()?;
    let base = crate::cli::load_config(args.config.as_deref())?;
    base.validate().map_err(UsageError::from)?;
    for notice in gearsweep::paper::table1::notices(&base) {
        crate::commands::out::errln!("notice: {notice}");
    }
    if let Some(path) = &args.fitted {
        causes::read_fitted(path, &base)?; // refused before any run
    }
    edition.subspace = report::subspace(&base);
    edition.table1 = report::table1(&base);
    let out: PathBuf = args.out.clone();
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    outln!(
        "gearsweep paper: Figs. {figures:?} into {}{}",
        out.display(),
        args.config
            .as_ref()
            .map(|c| format!(" from --config {}", c.display()))
            .unwrap_or_default()
    );
    let (mut backend, _) = select_backend(args.backend)?;
    let backend_name = backend.info().backend;
    let mut claims: Vec<Claim> = Vec::new();
    let mut seconds = BTreeMap::new();
    let total = Instant::now();
    let fig4_rows = run_figures(
        (args, &figures, &out),
        (&base, &style),
        backend.as_mut(),
        (&mut claims, &mut seconds),
    )?;
    let all = figures.len() == 4;
    let sensitivity_text = if all {
        let clock = Instant::now();
        let text = sensitivity::sensitivity(&out, backend.as_mut(), args.speed_step, &style)?;
        seconds.insert("sensitivity".to_string(), clock.elapsed().as_secs_f64());
        text
    } else {
        String::new()
    };
    // The fingerprints: their own single runs at Figs. 5 and 6's
    // conditions, with either figure (REPRODUCTION.md with all).
    let fingerprints_text = if figures.iter().any(|f| *f == 5 || *f == 6) {
        let clock = Instant::now();
        let text = fingerprints::fingerprints(&base)?;
        seconds.insert("fingerprints".to_string(), clock.elapsed().as_secs_f64());
        text
    } else {
        String::new()
    };
    // The period-1 orbits' column (REPRODUCTION.md with all, the defaults'
    // edition): a continuation of each model over Fig. 4's range, CPU.
    let orbit_column = if all && edition.baseline.is_none() {
        let clock = Instant::now();
        let column = orbits::orbit_column(&base, (2000.0, 15000.0))?;
        seconds.insert("orbits".to_string(), clock.elapsed().as_secs_f64());
        column
    } else {
        Default::default()
    };
    // A cause for every statement (REPRODUCTION.md with all, the
    // defaults' edition): the statements over initial states, under
    // --fitted, and friction's leverage over Fig. 4.
    edition.causes = all && edition.baseline.is_none() && args.config.is_none();
    let causes_text = if edition.causes {
        causes_report(
            (args, &base, &out),
            (&claims, &fig4_rows),
            backend.as_mut(),
            &mut seconds,
        )?
    } else {
        String::new()
    };
    seconds.insert("total".to_string(), total.elapsed().as_secs_f64());
    write_text(
        &out.join("numbers.json"),
        &serde_json::to_string_pretty(&claims)?,
    )?;
    let runtimes = report::update_runtimes(&out, &backend_name, &seconds)?;
    if all {
        let text = report::report(
            &claims,
            &runtimes,
            &backend_name,
            args.speed_step,
            &edition,
            &orbit_column,
        ) + &causes_text
            + &fingerprints_text
            + &sensitivity_text;
        write_text(&out.join("REPRODUCTION.md"), &text)?;
    }
    for c in &claims {
        outln!(
            "  [{}] {}: paper {}, ours {}",
            c.verdict.text(),
            c.statement,
            c.paper,
            c.ours
        );
    }
    let written = match (all, edition.causes) {
        (true, true) => ", causes.json, REPRODUCTION.md",
        (true, false) => ", REPRODUCTION.md",
        _ => "",
    };
    outln!("  wrote {} (numbers.json{written})", out.display());
    Ok(())
}

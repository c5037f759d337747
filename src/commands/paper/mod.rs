//! `gearsweep paper`: regenerates the paper's Figs. 4–7 from the defaults of
//! docs/MODEL.md (nothing tuned per figure), and sets every quantitative
//! statement of the paper beside ours with a verdict: `numbers.json` (every
//! number), `REPRODUCTION.md` (the table, the conclusions, the runtimes), the
//! PNGs and one MCAP per figure. The statements, their measures and their
//! scoring are the library's (gearsweep::paper); this module runs the figures
//! and writes the files, on one backend selected once.

mod fig4;
mod report;
mod sensitivity;
mod singles;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use gearsweep::model::{InvalidParameter, Variant};
use gearsweep::paper::{Claim, SingleRun};

use super::select_backend;
use crate::cli::{PaperArgs, UsageError};
use crate::commands::out::outln;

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

pub fn run(args: &PaperArgs) -> Result<()> {
    let figures = figures(args)?;
    let style = args.figures.style()?;
    let base = crate::cli::load_config(args.config.as_deref())?;
    base.validate().map_err(UsageError::from)?;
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
    let (mut dims, mut ras): (Vec<SingleRun>, Vec<SingleRun>) = (Vec::new(), Vec::new());
    for fig in &figures {
        let clock = Instant::now();
        match fig {
            4 => claims.extend(fig4::fig4(
                &fig4::Fig4Settings {
                    out: &out,
                    speed_step: args.speed_step,
                    speed_max: args.speed_max,
                    base: &base,
                    style: &style,
                },
                backend.as_mut(),
            )?),
            5 => claims.extend(singles::fig5(&out, &base, &style)?),
            6 => {
                let (runs, fig6) = singles::fig6(&out, &base, &style)?;
                dims = runs;
                claims.extend(fig6);
            }
            _ => {
                let (runs, fig7) = singles::fig7(&out, &base, &style)?;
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
    let all = figures.len() == 4;
    let sensitivity_text = if all {
        let clock = Instant::now();
        let text = sensitivity::sensitivity(&out, backend.as_mut(), args.speed_step, &style)?;
        seconds.insert("sensitivity".to_string(), clock.elapsed().as_secs_f64());
        text
    } else {
        String::new()
    };
    seconds.insert("total".to_string(), total.elapsed().as_secs_f64());
    std::fs::write(
        out.join("numbers.json"),
        serde_json::to_string_pretty(&claims)?,
    )
    .context("cannot write numbers.json")?;
    let runtimes = report::update_runtimes(&out, &backend_name, &seconds)?;
    if all {
        let text =
            report::report(&claims, &runtimes, &backend_name, args.speed_step) + &sensitivity_text;
        std::fs::write(out.join("REPRODUCTION.md"), text)
            .context("cannot write REPRODUCTION.md")?;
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
    let written = if all { ", REPRODUCTION.md" } else { "" };
    outln!("  wrote {} (numbers.json{written})", out.display());
    Ok(())
}

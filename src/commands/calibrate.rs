//! `gearsweep calibrate`: for every combination of the searched readings,
//! Nelder–Mead over the searched values, each candidate scored from its own
//! Fig. 4 sweep by the library's statements table
//! (`gearsweep::paper::calibrate`); fit on the declared subset, the rest
//! held out and only reported. Each evaluation is appended to
//! `DIR/evaluations.jsonl` as it completes, so an interrupted search resumes
//! (`--resume`) without repeating one.

use gearsweep::output::plot::write_text;
use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use gearsweep::sweep::Backend;

use gearsweep::backend::FallbackBackend;
use gearsweep::model::{Config, InvalidParameter};
use gearsweep::output::lock::OutputLock;
use gearsweep::output::OutputError;
use gearsweep::paper::calibrate::{
    fig4_claims_per_start, fig4_sweep, split_sizes, statements_table, Candidate, Evaluation,
    Fig4Plan, RowsByStart, Space, SplitLine,
};
use gearsweep::sweep::{Outcome, Sink};

use super::{open_backend, progress_bar};
use crate::cli::{self, CalibrateArgs, Interrupted, UsageError};
use crate::commands::out::outln;

/// What the search has scored, by configuration (candidates that make the
/// same configuration are one: the defaults and a start at the defaults'
/// values), and its log file.
struct Search<'a> {
    space: &'a Space,
    base: Config,
    plan: Fig4Plan,
    backend: FallbackBackend,
    log: EvaluationLog,
    done: HashMap<String, Evaluation>,
    /// In the order they were first scored in this run or the resumed one.
    order: Vec<String>,
    interrupted: bool,
    swept: usize,
    /// The backend's adapter, as `announce` names it.
    adapter: String,
    /// "defaults", or "base (FILE)" under --config: what the empty
    /// candidate is.
    base_name: String,
}

impl Search<'_> {
    /// The candidate's label, the base's name for the base itself.
    fn name(&self, candidate: &Candidate) -> String {
        if candidate.readings.is_empty() && candidate.values.is_empty() {
            self.base_name.clone()
        } else {
            candidate.label()
        }
    }

    /// The evaluations of an earlier run, refused when scored with another
    /// plan; a configuration scored twice is kept once.
    fn take_earlier(&mut self, earlier: Vec<Evaluation>, out: &Path) -> Result<()> {
        // Only evaluations of Figs. 4–7 count: one scored on Fig. 4 alone
        // (before issue 25) is scored again.
        for evaluation in earlier.into_iter().filter(|e| e.figures == "4-7") {
            if !evaluation.plan.is_empty() && evaluation.plan != self.plan.label() {
                return Err(UsageError::from(InvalidParameter::refused(
                    "--resume",
                    out.display(),
                    format!(
                        "its evaluations were scored with {}, this run with {}: give the same --speed-step, --speed-max and --initial, or another --out",
                        evaluation.plan,
                        self.plan.label()
                    ),
                ))
                .into());
            }
            let key = evaluation
                .candidate
                .config(&self.base)
                .map_err(UsageError::from)?
                .to_toml();
            if !self.done.contains_key(&key) {
                self.order.push(key.clone());
                self.done.insert(key, evaluation);
            }
        }
        Ok(())
    }

    /// The evaluation of `candidate`: from the log if scored before, else
    /// from its Fig. 4 sweep (appended to the log).
    fn evaluate(&mut self, candidate: Candidate) -> Result<Evaluation> {
        let label = self.name(&candidate);
        let config = candidate.config(&self.base).map_err(UsageError::from)?;
        let key = config.to_toml();
        if let Some(done) = self.done.get(&key) {
            return Ok(done.clone());
        }
        let sweep = fig4_sweep(&config, self.plan)
            .map_err(UsageError::from)?
            .with_stop(super::stop::token());
        let clock = Instant::now();
        let member_steps = sweep.total_steps();
        let mut rows = RowsByStart::default();
        let bar = progress_bar(member_steps);
        let outcome = sweep.run(&mut self.backend, &mut [&mut rows as &mut dyn Sink], &|n| {
            bar.inc(n)
        });
        bar.finish_and_clear();
        if outcome? == Outcome::Interrupted {
            self.interrupted = true;
            return Err(
                Interrupted("interrupted: the candidate in flight was dropped".into()).into(),
            );
        }
        let per_start = fig4_claims_per_start(&rows, self.plan, &config)?;
        // Figs. 5–7: the single trajectories at 8000 and 7500 rpm (CPU f64).
        let singles = super::paper::singles::claims_5_to_7(&config)?;
        let evaluation = Evaluation::new(
            candidate,
            self.plan,
            (&per_start, &singles),
            (clock.elapsed().as_secs_f64(), member_steps),
        );
        self.swept += 1;
        outln!(
            "  [{}] fit {:.1}, held out {:.1} ({:.0} s): {}",
            self.order.len() + 1,
            evaluation.fit_loss,
            evaluation.held_loss,
            evaluation.seconds,
            label
        );
        self.log.append(&evaluation)?;
        self.order.push(key.clone());
        self.done.insert(key, evaluation.clone());
        Ok(evaluation)
    }
}

/// DIR/evaluations.jsonl, open for appending for the whole search and
/// locked against a second `calibrate` on the same `--out`
/// (docs/RELIABILITY.md).
struct EvaluationLog {
    path: PathBuf,
    file: std::fs::File,
    _lock: OutputLock,
}

impl EvaluationLog {
    /// Takes the lock, then opens `path` for appending: never through a link
    /// (`O_NOFOLLOW`), refused unless it is a regular file (a FIFO would
    /// block), so that an unwritable `--out` is refused before the first
    /// candidate; a last line cut by a kill is ended first, so the next
    /// evaluation is a line of its own.
    fn open(path: PathBuf, command_line: &str) -> Result<EvaluationLog> {
        let lock = OutputLock::acquire(&path, command_line)?;
        if let Ok(metadata) = std::fs::symlink_metadata(&path) {
            if !metadata.file_type().is_file() {
                return Err(OutputError::NotRegularFile { path }.into());
            }
        }
        let mut options = std::fs::OpenOptions::new();
        options.create(true).read(true).append(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            options.custom_flags(libc::O_NOFOLLOW);
        }
        let mut file = options
            .open(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        let metadata = file
            .metadata()
            .with_context(|| format!("cannot write {}", path.display()))?;
        if !metadata.is_file() {
            return Err(OutputError::NotRegularFile { path }.into());
        }
        if metadata.len() > 0 {
            use std::io::{Read, Seek, SeekFrom};
            let mut last = [0u8; 1];
            file.seek(SeekFrom::End(-1))
                .and_then(|_| file.read_exact(&mut last))
                .with_context(|| format!("cannot read {}", path.display()))?;
            if last[0] != b'\n' {
                file.write_all(b"\n")
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
        }
        let mut log = EvaluationLog {
            path,
            file,
            _lock: lock,
        };
        log.declare_split(metadata.len() == 0)?;
        Ok(log)
    }

    /// The fit / held-out split, declared before the first candidate as the
    /// log's first line (`fresh`: the log is empty); a log that declares
    /// another split, or none (a search of Fig. 4 alone), is refused.
    fn declare_split(&mut self, fresh: bool) -> Result<()> {
        let split = SplitLine {
            split: gearsweep::paper::calibrate::split(),
        };
        let path = self.path.clone();
        if fresh {
            let line = serde_json::to_string(&split).context("split as JSON")?;
            writeln!(self.file, "{line}")
                .and_then(|_| self.file.sync_data())
                .with_context(|| format!("cannot write {}", path.display()))?;
            return Ok(());
        }
        let text = gearsweep::output::reader::read_text(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let declared = text
            .lines()
            .next()
            .and_then(|line| serde_json::from_str::<SplitLine>(line).ok());
        if declared.as_ref() != Some(&split) {
            return Err(UsageError::from(InvalidParameter::refused(
                "--resume",
                path.display(),
                "its search declared another fit / held-out split (or none: a search of Fig. 4 alone) on its first line; choose another --out",
            ))
            .into());
        }
        Ok(())
    }

    /// Appends `evaluation` as one JSON line, synced.
    fn append(&mut self, evaluation: &Evaluation) -> Result<()> {
        let line = serde_json::to_string(evaluation).context("evaluation as JSON")?;
        let path = &self.path;
        writeln!(self.file, "{line}")
            .with_context(|| format!("cannot write {}", path.display()))?;
        self.file
            .sync_data()
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(())
    }
}

/// The evaluations of an earlier run of the search in `path` (lines that do
/// not parse — a line cut by a kill — are left out and counted).
pub(super) fn read_log(path: &Path) -> Result<(Vec<Evaluation>, usize)> {
    if std::fs::symlink_metadata(path).is_err_and(|e| e.kind() == std::io::ErrorKind::NotFound) {
        return Ok((Vec::new(), 0));
    }
    let text = gearsweep::output::reader::read_text(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = Vec::new();
    let mut bad = 0;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        match serde_json::from_str::<Evaluation>(line) {
            Ok(evaluation) => out.push(evaluation),
            Err(_) if serde_json::from_str::<SplitLine>(line).is_ok() => {}
            Err(_) => bad += 1,
        }
    }
    Ok((out, bad))
}

/// The fit loss of the unit point `p` for one combination of readings.
struct Objective<'s, 'a> {
    search: &'s RefCell<Search<'a>>,
    readings: Vec<(String, String)>,
}

impl CostFunction for Objective<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, unit: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let mut search = self.search.borrow_mut();
        let candidate = search.space.candidate(&self.readings, unit);
        let evaluation = search
            .evaluate(candidate)
            .map_err(|e| argmin::core::Error::msg(format!("{e:#}")))?;
        Ok(evaluation.fit_loss)
    }
}

/// The starting simplex: the base's values and a step of a quarter of each
/// range from them (inward at the box's edge).
fn simplex(start: &[f64]) -> Vec<Vec<f64>> {
    let mut vertices = vec![start.to_vec()];
    for i in 0..start.len() {
        let mut v = start.to_vec();
        v[i] = if v[i] + 0.25 <= 1.0 {
            v[i] + 0.25
        } else {
            v[i] - 0.25
        };
        vertices.push(v);
    }
    vertices
}

fn check_args(args: &CalibrateArgs) -> Result<()> {
    let bad = |name: &str, value: f64, allowed: &str| -> anyhow::Error {
        UsageError::from(InvalidParameter::new(name, value, allowed)).into()
    };
    if !(args.speed_step >= 10.0 && args.speed_step <= 1000.0) {
        return Err(bad("--speed-step", args.speed_step, "10 to 1000 rpm"));
    }
    if !(args.speed_max > 2000.0 && args.speed_max <= 1.0e5) {
        return Err(bad(
            "--speed-max",
            args.speed_max,
            "2000 < max <= 100000 rpm",
        ));
    }
    if args.iterations == 0 || args.iterations > 1000 {
        return Err(bad("--iterations", args.iterations as f64, "1 to 1000"));
    }
    if args.initial == 0 || args.initial > 1024 {
        return Err(bad(
            "--initial",
            args.initial as f64,
            "1 to 1024 starts per speed",
        ));
    }
    if args.screen && args.base_only {
        return Err(UsageError::from(InvalidParameter::refused(
            "--base-only",
            "with --screen",
            "choose one: --screen scores each reading and value alone, --base-only the base alone",
        ))
        .into());
    }
    Ok(())
}

/// DIR/evaluations.jsonl, refused if it exists without --resume, and the
/// evaluations of an earlier run (with the number of cut lines) under it.
fn open_log(args: &CalibrateArgs) -> Result<(EvaluationLog, Vec<Evaluation>, usize)> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let path = args.out.join("evaluations.jsonl");
    let existed = std::fs::symlink_metadata(&path).is_ok();
    if existed && !args.resume {
        return Err(UsageError::from(InvalidParameter::refused(
            "--out",
            args.out.display(),
            "it holds the evaluations.jsonl of an earlier search: continue it with --resume, or choose another --out",
        ))
        .into());
    }
    let log = EvaluationLog::open(path.clone(), &super::command_line())?;
    let (earlier, cut) = if args.resume {
        read_log(&path)?
    } else {
        (Vec::new(), 0)
    };
    Ok((log, earlier, cut))
}

/// The opening line: what is scored, how, on which adapter.
fn announce(args: &CalibrateArgs, space: &Space, screened: usize, adapter: &str) {
    let (fit, held) = split_sizes();
    let what = if args.base_only {
        "the base configuration alone".to_string()
    } else if args.screen {
        format!("a screening: the base, then each of {screened} readings and values alone")
    } else {
        format!(
            "{} combinations of readings × Nelder–Mead over {} values ({} iterations each)",
            space.reading_combinations().len(),
            space.ranges.len(),
            args.iterations
        )
    };
    outln!(
        "gearsweep calibrate: {what}; each candidate a Fig. 4 sweep at {} rpm steps{} on {adapter} and the single trajectories of Figs. 5–7 (CPU f64); fit on {fit} statements, {held} held out (the split is the first line of evaluations.jsonl)",
        args.speed_step,
        if args.initial > 1 {
            format!(" from {} initial states per speed", args.initial)
        } else {
            String::new()
        },
    );
}

pub fn run(args: &CalibrateArgs) -> Result<()> {
    check_args(args)?;
    let base = cli::load_config(args.config.as_deref())?;
    base.validate().map_err(UsageError::from)?;
    let space = if args.readings.is_empty() && args.values.is_empty() {
        Space::defaults()
    } else {
        Space::new(&args.readings, &args.values).map_err(UsageError::from)?
    };
    let (log, earlier, cut) = open_log(args)?;
    let (backend, _) = open_backend(args.backend)?;
    let plan = Fig4Plan {
        speed_step_rpm: args.speed_step,
        speed_max_rpm: args.speed_max,
        starts: args.initial,
        over: &gearsweep::sweep::starts::DEFAULT_OVER,
    };
    let combinations = space.reading_combinations();
    let screened = if args.screen {
        space.screen(&base).map_err(UsageError::from)?
    } else {
        Vec::new()
    };
    let adapter = backend.info().adapter;
    announce(args, &space, screened.len(), &adapter);
    if args.resume {
        outln!(
            "  resumed: {} evaluations from {}{}",
            earlier.len(),
            log.path.display(),
            if cut > 0 {
                format!(" ({cut} cut lines left out)")
            } else {
                String::new()
            }
        );
    }
    let _stop = super::stop::Saving::begin(
        "dropping the candidate in flight; the evaluations done are kept",
    );
    let clock = Instant::now();
    let search = RefCell::new(Search {
        space: &space,
        base: base.clone(),
        plan,
        backend,
        log,
        order: Vec::new(),
        done: HashMap::new(),
        interrupted: false,
        swept: 0,
        adapter,
        base_name: match &args.config {
            Some(path) => format!("base ({})", path.display()),
            None => "defaults".to_string(),
        },
    });
    search.borrow_mut().take_earlier(earlier, &args.out)?;
    // The documented defaults first: the baseline every candidate is read against.
    let defaults = Candidate {
        readings: Vec::new(),
        values: Vec::new(),
    };
    let baseline = search.borrow_mut().evaluate(defaults);
    let baseline = match baseline {
        Ok(b) => b,
        Err(e) => return finish_interrupted(&search, e),
    };
    let searched = if args.base_only {
        Ok(())
    } else if args.screen {
        screened
            .iter()
            .try_for_each(|c| search.borrow_mut().evaluate(c.clone()).map(drop))
    } else {
        search_combinations(&search, &space, &base, &combinations, args.iterations)
    };
    if let Err(e) = searched {
        return finish_interrupted(&search, e);
    }
    let search = search.into_inner();
    let seconds = clock.elapsed().as_secs_f64();
    if args.screen || args.base_only {
        screening_report(&search, &baseline, &args.out, seconds)
    } else {
        report(&search, &baseline, &args.out, seconds)
    }
}

/// Every candidate in the order scored, each statement's verdict and value
/// under each (with several starts, the share of starts reproducing it),
/// written to DIR/SCREENING.md.
fn screening_report(
    search: &Search<'_>,
    baseline: &Evaluation,
    out: &Path,
    seconds: f64,
) -> Result<()> {
    let columns: Vec<(String, &Evaluation)> = search
        .order
        .iter()
        .map(|key| {
            let e = &search.done[key];
            (search.name(&e.candidate), e)
        })
        .collect();
    let (cost, steps) = search_cost(search);
    outln!(
        "  {} candidates scored ({} swept in this run, {seconds:.0} s); {cost:.0} s and {steps:.3e} Fig. 4 member-steps in all",
        search.done.len(),
        search.swept
    );
    for (label, e) in &columns {
        outln!(
            "  {label}: fit loss {:.2}, held-out loss {:.2}",
            e.fit_loss,
            e.held_loss
        );
    }
    let mut md = String::from("# Screening\n\n");
    md.push_str(&format!(
        "Each candidate is the base configuration with one reading or value changed, scored by the statements table from its own Fig. 4 sweep (3 models, 2000–{} rpm in {} rpm steps, with the LLE{}) and its single trajectories of Figs. 5–7 (8000 and 7500 rpm, CPU f64). {} candidates, {cost:.0} s of sweeps and single trajectories, {steps:.3e} member-steps of Fig. 4 sweeps. The losses sum each statement's penalty (0 reproduced, 0.5 same trend, 1 not) over the fit set ({} statements, declared on the first line of evaluations.jsonl) and over the held-out rest. Cells: ✓ reproduced, ~ same trend, ✗ not reproduced, with our value where it is short{}.\n\nBase: {}.\n\n",
        search.plan.speed_max_rpm,
        search.plan.speed_step_rpm,
        if search.plan.starts > 1 {
            format!(", from {} initial states per speed", search.plan.starts)
        } else {
            String::new()
        },
        columns.len(),
        split_sizes().0,
        if search.plan.starts > 1 {
            "; with several initial states, the number of starts that reproduce it and the verdict most reach"
        } else {
            ""
        },
        search.name(&baseline.candidate)
    ));
    md.push_str(&statements_table(&columns));
    let path = out.join("SCREENING.md");
    write_text(&path, &md)?;
    outln!("  wrote {}", path.display());
    Ok(())
}

/// Wall seconds and Fig. 4 member-steps of every candidate scored (the
/// resumed run's included).
fn search_cost(search: &Search<'_>) -> (f64, f64) {
    search.done.values().fold((0.0, 0.0), |(s, n), e| {
        (s + e.seconds, n + e.member_steps as f64)
    })
}

/// Nelder–Mead over the ranges for every combination of readings (one
/// evaluation per combination without ranges).
fn search_combinations(
    search: &RefCell<Search<'_>>,
    space: &Space,
    base: &Config,
    combinations: &[Vec<(String, String)>],
    iterations: u64,
) -> Result<()> {
    let start = space.start(base);
    for readings in combinations {
        if space.ranges.is_empty() {
            search
                .borrow_mut()
                .evaluate(space.candidate(readings, &[]))?;
            continue;
        }
        let solver = NelderMead::new(simplex(&start))
            .with_sd_tolerance(1e-3)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let problem = Objective {
            search,
            readings: readings.clone(),
        };
        Executor::new(problem, solver)
            .configure(|state| state.max_iters(iterations))
            .run()
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(())
}

fn finish_interrupted(search: &RefCell<Search<'_>>, error: anyhow::Error) -> Result<()> {
    let search = search.borrow();
    if !search.interrupted {
        return Err(error);
    }
    Err(Interrupted(format!(
        "interrupted: {} evaluations kept in {} (continue with --resume)",
        search.done.len(),
        search.log.path.display()
    ))
    .into())
}

/// The best candidate by fit loss (ties: the first scored), its verdicts
/// beside the defaults', written to DIR/CALIBRATION.md and DIR/best.toml.
fn report(search: &Search<'_>, baseline: &Evaluation, out: &Path, seconds: f64) -> Result<()> {
    let mut ranked: Vec<&Evaluation> = search.order.iter().map(|l| &search.done[l]).collect();
    ranked.sort_by(|a, b| a.fit_loss.total_cmp(&b.fit_loss));
    let best = ranked[0];
    let (cost, steps) = search_cost(search);
    outln!(
        "  {} candidates scored ({} swept in this run, {seconds:.0} s); {cost:.0} s and {steps:.3e} Fig. 4 member-steps in all",
        search.done.len(),
        search.swept
    );
    outln!(
        "  {}: fit loss {:.1}, held-out loss {:.1}",
        search.base_name,
        baseline.fit_loss,
        baseline.held_loss
    );
    outln!(
        "  best by fit loss (FITTED): {} — fit loss {:.1}, held-out loss {:.1}",
        search.name(&best.candidate),
        best.fit_loss,
        best.held_loss
    );
    let toml = best
        .candidate
        .toml(&search.base)
        .map_err(UsageError::from)?;
    let header = format!(
        "# FITTED by `gearsweep calibrate` to the paper's Figs. 4-7 statements of the fit set\n# (gearsweep::paper::calibrate::FIT_SET, SINGLES_FIT_SET): {}\n# fit loss {:.1} ({} {:.1}), held-out loss {:.1} ({} {:.1}); Fig. 4 sweeps at {} rpm steps.\n",
        search.name(&best.candidate),
        best.fit_loss,
        search.base_name,
        baseline.fit_loss,
        best.held_loss,
        search.base_name,
        baseline.held_loss,
        search.plan.speed_step_rpm
    );
    // Whether the fitted file keeps the printed Table 1, in its header.
    let table1 = match gearsweep::model::Config::from_toml(&toml) {
        Ok(config) => gearsweep::paper::table1::provenance_label(&config),
        Err(_) => "not checked (the file does not parse)".to_string(),
    };
    let header = format!("{header}# Table 1: {table1}.\n");
    let best_path = out.join("best.toml");
    write_text(&best_path, &format!("{header}{toml}"))?;
    let md = markdown(&ranked, baseline, search, search_cost(search));
    let md_path = out.join("CALIBRATION.md");
    write_text(&md_path, &md)?;
    outln!("  wrote {} and {}", best_path.display(), md_path.display());
    Ok(())
}

fn markdown(
    ranked: &[&Evaluation],
    baseline: &Evaluation,
    search: &Search<'_>,
    (cost, steps): (f64, f64),
) -> String {
    let best = ranked[0];
    let mut s = String::new();
    s.push_str("# Calibration\n\n");
    s.push_str(&format!(
        "Readings × values searched, each candidate a Fig. 4 sweep (3 models, 2000–{} rpm in {} rpm steps, with the LLE) and the single trajectories of Figs. 5–7 (8000 and 7500 rpm, CPU f64), scored by the statements table. Fit set ({} statements, `gearsweep::paper::calibrate::FIT_SET` and `SINGLES_FIT_SET`, declared on the first line of evaluations.jsonl before the first candidate): the traditional and compared models' landmarks and the relations between them, the traditional and compared models at 8000 rpm and the fractal-dimension study of Fig. 6; held out: the improved model and friction, Fig. 7's roughness study and conclusion 3. Loss per statement: 0 reproduced, 0.5 same trend, 1 not reproduced. {} candidates, {:.0} s of sweeps and single trajectories on {}, {:.3e} member-steps of Fig. 4 sweeps.\n\n",
        search.plan.speed_max_rpm,
        search.plan.speed_step_rpm,
        split_sizes().0,
        ranked.len(),
        cost,
        search.adapter,
        steps
    ));
    s.push_str("| rank | candidate | fit loss | held-out loss |\n|---|---|---|---|\n");
    s.push_str(&format!(
        "| base | {} | {:.1} | {:.1} |\n",
        search.base_name, baseline.fit_loss, baseline.held_loss
    ));
    for (i, e) in ranked.iter().take(10).enumerate() {
        s.push_str(&format!(
            "| {} | {} | {:.1} | {:.1} |\n",
            i + 1,
            search.name(&e.candidate),
            e.fit_loss,
            e.held_loss
        ));
    }
    s.push_str(&format!(
        "\nThe best candidate is FITTED (chosen by its fit loss); its held-out loss is the prediction.\n\n| statement | set | {} | best ({}) |\n|---|---|---|---|\n",
        search.base_name,
        search.name(&best.candidate)
    ));
    for (id, verdict, fit) in &best.verdicts {
        let default = baseline
            .verdicts
            .iter()
            .find(|(i, _, _)| i == id)
            .map_or("-", |(_, v, _)| v.text());
        s.push_str(&format!(
            "| {id} | {} | {default} | {} |\n",
            if *fit { "fit" } else { "held out" },
            verdict.text()
        ));
    }
    s
}

//! The typed arguments resolved: configuration files and studies read over
//! the defaults, the run flags applied and validated, and the output paths
//! checked before any work.

use std::path::{Path, PathBuf};

use gearsweep::model::{Config, InvalidParameter};
use gearsweep::sweep::study::{read_study, StudyTable};

use super::{RunFlags, SimulateArgs, SweepArgs, UsageError};

/// Reads `path` (if any) over the defaults.
pub fn load_config(path: Option<&Path>) -> Result<Config, UsageError> {
    let (config, study) = load_study(path)?;
    if study != StudyTable::default() {
        if let Some(path) = path {
            crate::commands::out::errln!(
                "note: the [sweep] table of --config {} is for `gearsweep sweep`; this command runs the configuration alone and ignores it",
                path.display()
            );
        }
    }
    Ok(config)
}

/// A configuration file and its `[sweep]` table (empty without a file or a
/// table); `simulate` reads the configuration only.
pub fn load_study(path: Option<&Path>) -> Result<(Config, StudyTable), UsageError> {
    let Some(path) = path else {
        return Ok((Config::default(), StudyTable::default()));
    };
    let text = gearsweep::output::reader::read_text(path)
        .map_err(|e| UsageError(format!("cannot read --config: {e}")))?;
    read_study(&text).map_err(|e| {
        let message = gearsweep::model::shortened(&e.message().replace('\n', " "));
        let location = e
            .span()
            .map(|span| {
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                format!(" (line {line})")
            })
            .unwrap_or_default();
        UsageError(format!(
            "invalid --config {}{location}: {message}",
            path.display()
        ))
    })
}

/// The base configuration of a sweep: file, then cycle flags, then validation.
pub fn resolve_sweep_base(args: &SweepArgs) -> Result<(Config, StudyTable), UsageError> {
    let (mut config, study) = load_study(args.config.as_deref())?;
    finish_run_flags(&mut config, &args.run, [&args.out, &args.plot])?;
    args.figures.style()?;
    if args.poincare > 100_000 {
        return Err(InvalidParameter::new("--poincare", args.poincare, "0 to 100000").into());
    }
    if args.dispatch_cycles == 0 {
        return Err(InvalidParameter::new("--dispatch-cycles", 0, ">= 1").into());
    }
    if args.chunk == Some(0) {
        return Err(InvalidParameter::new("--chunk", 0, ">= 1").into());
    }
    Ok((config, study))
}

/// The configuration of a `simulate` run: file, then flags, then validation.
pub fn resolve_simulate(args: &SimulateArgs) -> Result<Config, UsageError> {
    let mut config = load_config(args.config.as_deref())?;
    if let Some(model) = args.model {
        config.run.model = model.into();
    }
    if let Some(speed) = args.speed {
        config.run.speed_rpm = speed;
    }
    if let Some(ra) = args.ra {
        config.surface.ra_1_um = ra;
        config.surface.ra_2_um = ra;
    }
    if let Some(dim) = args.dim {
        config.surface.dim_1 = dim;
        config.surface.dim_2 = dim;
    }
    finish_run_flags(&mut config, &args.run, [&args.out, &args.plot])?;
    args.figures.style()?;
    Ok(config)
}

/// The cycle flags shared by `simulate` and `sweep` over `config`, validation,
/// and the output paths' directories.
fn finish_run_flags(
    config: &mut Config,
    flags: &RunFlags,
    [out, plot]: [&Option<PathBuf>; 2],
) -> Result<(), UsageError> {
    if let Some(cycles) = flags.cycles {
        config.run.recorded_cycles = cycles;
    }
    if let Some(transient) = flags.transient {
        config.run.transient_cycles = transient;
    }
    if let Some(steps) = flags.steps_per_cycle {
        config.run.steps_per_cycle = steps;
    }
    config.validate()?;
    if let Some(path) = out {
        check_writable_parent("--out", path)?;
        check_record_path("--out", path)?;
    }
    if let Some(dir) = plot {
        check_writable_parent("--plot", dir)?;
        check_plot_directory(dir)?;
    }
    Ok(())
}

/// A `--plot` directory whose parent exists and that is (or can be made) a
/// directory this process can write into: checked before any work.
pub fn check_plot_target(dir: &Path) -> Result<(), UsageError> {
    check_writable_parent("--plot", dir)?;
    check_plot_directory(dir)
}

/// An output record that can be written safely (not a directory, a special
/// file, or a `.partial` that is a link), in a directory this process can
/// write: checked before any work.
pub fn check_record_path(flag: &str, path: &Path) -> Result<(), UsageError> {
    gearsweep::output::recorder::check_target(path)
        .map_err(|error| UsageError(format!("{flag}: {error}")))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    check_can_create_in(flag, path, parent)
}

/// A `--plot` directory that is a directory (or can be made one) this
/// process can write into: checked before any work.
fn check_plot_directory(dir: &Path) -> Result<(), UsageError> {
    match std::fs::metadata(dir) {
        Ok(metadata) if metadata.is_dir() => check_can_create_in("--plot", dir, dir),
        Ok(_) => Err(InvalidParameter::new(
            "--plot",
            dir.display(),
            "a directory (it exists and is not one)",
        )
        .into()),
        Err(_) => {
            let parent = match dir.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            check_can_create_in("--plot", dir, parent)
        }
    }
}

/// Whether a file can be created in `dir`, by creating and removing one
/// (permission bits do not tell: root, ACLs, read-only mounts).
fn check_can_create_in(flag: &str, path: &Path, dir: &Path) -> Result<(), UsageError> {
    let probe = dir.join(format!(".gearsweep-write-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(file) => {
            drop(file);
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(error) => Err(UsageError(format!(
            "{flag} {}: cannot create files in {}: {error}",
            path.display(),
            dir.display()
        ))),
    }
}

fn check_writable_parent(flag: &str, path: &Path) -> Result<(), UsageError> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if parent.is_dir() {
        Ok(())
    } else {
        Err(InvalidParameter::new(
            flag,
            path.display(),
            format_args!("a path whose directory {} exists", parent.display()),
        )
        .into())
    }
}

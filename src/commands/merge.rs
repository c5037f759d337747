//! `gearsweep merge OUT IN…`: joins the shards of one sweep (`sweep --shard
//! K/N`) into one file. It refuses shards of different sweeps, overlapping or
//! incomplete shards, and says what is missing; the merged members are the
//! shards' messages copied verbatim, so they equal the unsharded sweep's.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use anyhow::Result;

use gearsweep::job::machine::{Limited, ThisMachine};
use gearsweep::model::{Config, InvalidParameter, Requirement};
use gearsweep::output::foxglove::LogLevel;
use gearsweep::output::kept::MemberAssembler;
use gearsweep::output::run_file::{now_utc, Provenance};
use gearsweep::output::sweep_file::{read_sweep_parts, Part, Status, SweepParts, SweepRecorder};
use gearsweep::sweep::attractors::AttractorSink;
use gearsweep::sweep::maps::MapCollector;
use gearsweep::sweep::resources::check_merge_resources;
use gearsweep::sweep::{shard_range, Analysed, Grid, Sink, SweepAxis, SweepError};

use super::command_line;
use super::limits::LimitFlags;
use super::stop::{check, Saving};
use crate::cli::UsageError;
use crate::commands::out::outln;

/// Index ranges of `missing`, at most `limit`, as "a–b" text.
fn ranges(missing: &[u64], limit: usize) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < missing.len() && out.len() < limit {
        let start = missing[i];
        while i + 1 < missing.len() && missing[i + 1] == missing[i] + 1 {
            i += 1;
        }
        out.push(if missing[i] == start {
            start.to_string()
        } else {
            format!("{start}–{}", missing[i])
        });
        i += 1;
    }
    if i < missing.len() {
        out.push("…".to_string());
    }
    out.join(", ")
}

/// A shard refused, naming its file.
fn bad(path: &Path, why: String) -> anyhow::Error {
    UsageError::from(InvalidParameter::refused("IN", path.display(), why)).into()
}

pub fn run(out: &Path, inputs: &[PathBuf], limits: &LimitFlags) -> Result<()> {
    let mut shards: Vec<(PathBuf, SweepParts)> = Vec::new();
    for path in inputs {
        let parts = read_sweep_parts(path).map_err(|e| bad(path, format!("{e:#}")))?;
        shards.push((path.clone(), parts));
    }
    let (grid, config, n) = one_complete_sweep(&shards)?;
    let sizes: Vec<u64> = inputs
        .iter()
        .map(|path| std::fs::metadata(path).map_or(0, |m| m.len()))
        .collect();
    let machine = Limited::new(ThisMachine, limits.limits(Some(out)));
    check_merge_resources(out, &sizes, &machine).map_err(UsageError::from)?;
    shards.sort_by_key(|(_, p)| match p.part {
        Part::Shard(k, _) => k,
        Part::All => 0,
    });
    write_merged(out, &shards, &grid, &config, n)
}

/// The grid, configuration and shard count of `shards`, after checking that
/// they are the shards of one sweep, each complete, disjoint and together the
/// whole grid.
fn one_complete_sweep(shards: &[(PathBuf, SweepParts)]) -> Result<(Grid, Config, u64)> {
    let (first_path, first) = shards[0].clone();
    let first_path = &first_path;
    let first = &first;
    for (path, parts) in &shards[1..] {
        let there = format!("in {}", first_path.display());
        let differences = parts
            .identity
            .differences(&first.identity, ["here", &there]);
        if !differences.is_empty() {
            return Err(bad(
                path,
                format!(
                    "it belongs to another sweep than {} ({})",
                    first_path.display(),
                    differences.join("; ")
                ),
            ));
        }
    }
    let (grid, config) = first
        .identity
        .grid()
        .map_err(|e| bad(first_path, format!("{e:#}")))?;
    let n = match first.part {
        Part::Shard(_, n) => n,
        Part::All => {
            return Err(bad(
                first_path,
                "it is a whole sweep, not a shard (--shard K/N)".to_string(),
            ))
        }
    };
    let mut seen_shards = BTreeSet::new();
    for (path, parts) in shards {
        let Part::Shard(k, m) = parts.part else {
            return Err(bad(path, "it is a whole sweep, not a shard".to_string()));
        };
        if m != n {
            return Err(bad(
                path,
                format!("it is shard {k}/{m}, the others are of {n}"),
            ));
        }
        if !seen_shards.insert(k) {
            return Err(bad(path, format!("shard {k}/{n} is given twice")));
        }
        let range = shard_range(grid.len(), k, n);
        if let Some(outside) = parts.members.iter().find(|i| !range.contains(i)) {
            return Err(bad(
                path,
                format!("member {outside} is outside shard {k}/{n} ({range:?})"),
            ));
        }
        let lacking: Vec<u64> = range.filter(|i| !parts.members.contains(i)).collect();
        if !lacking.is_empty() || parts.status != Status::Complete {
            return Err(bad(
                path,
                format!(
                    "shard {k}/{n} is {} and lacks {} members ({}); finish it with `gearsweep sweep … --shard {k}/{n} --resume {}`",
                    if parts.status == Status::Interrupted { "interrupted" } else { "incomplete" },
                    lacking.len(),
                    ranges(&lacking, 5),
                    path.display()
                ),
            ));
        }
    }
    let absent: Vec<u64> = (0..n).filter(|k| !seen_shards.contains(k)).collect();
    if !absent.is_empty() {
        let members: Vec<u64> = absent
            .iter()
            .flat_map(|&k| shard_range(grid.len(), k, n))
            .collect();
        let why = format!(
            "the shards are incomplete: {} of {n} missing (shard {}), members {} of {}",
            absent.len(),
            absent
                .iter()
                .map(|k| format!("{k}/{n}"))
                .collect::<Vec<_>>()
                .join(", "),
            ranges(&members, 5),
            grid.len()
        );
        return Err(UsageError::from(InvalidParameter::of_several(
            "IN",
            Requirement::Refused(why),
        ))
        .into());
    }
    Ok((grid, config, n))
}

/// The shards' messages and the maps over the whole grid into `recorder`; an
/// [`Interrupted`](crate::cli::Interrupted) error when a stop was requested
/// before a shard or the maps.
fn copy_shards(
    recorder: &mut SweepRecorder,
    shards: &[(PathBuf, SweepParts)],
    grid: &Grid,
    config: &Config,
    n: u64,
) -> Result<()> {
    let unfinished = || "the unfinished merged file was removed".to_string();
    // The records derived from members, from every shard's members
    // (docs/ARCHITECTURE.md, "One job"): the maps, and the attractors and
    // basins of points whose starts the shards split.
    let mut maps = MapCollector::new(grid, config.analysis.period_limit);
    let per_point = grid.starts.is_ensemble() || grid.branches.slot().is_some();
    let mut attractors = per_point.then(|| AttractorSink::new(grid));
    let lyapunov = shards.first().is_some_and(|(_, p)| p.identity.lyapunov);
    let mut derive = |members: &[Analysed]| -> Result<(), SweepError> {
        if let Some(maps) = maps.as_mut() {
            maps.accept(members)?;
        }
        if let Some(attractors) = attractors.as_mut() {
            attractors.accept(members)?;
        }
        Ok(())
    };
    for (path, _) in shards {
        check(unfinished)?;
        let mut assembler = MemberAssembler::new(lyapunov);
        recorder.copy_from(path, |topic, data| assembler.message(topic, data))?;
        derive(&assembler.finish())?;
    }
    check(unfinished)?;
    recorder.log(
        LogLevel::Info,
        0,
        format!("merged {n} shards of {} members", grid.len()),
    )?;
    if let Some(attractors) = attractors {
        recorder.write_attractors(grid, &attractors.into_points())?;
    }
    for map in maps.map(|m| m.maps()).unwrap_or_default() {
        recorder.write_map(&map)?;
    }
    check(unfinished)?;
    Ok(())
}

/// The shards' messages copied into `out` in shard order, the maps over the
/// whole grid, and the provenance of every shard.
fn write_merged(
    out: &Path,
    shards: &[(PathBuf, SweepParts)],
    grid: &Grid,
    config: &Config,
    n: u64,
) -> Result<()> {
    let first = &shards[0].1;
    let time_axis = match grid.swept_axes().as_slice() {
        [axis] => Some(*axis),
        _ => None::<SweepAxis>,
    };
    let start_time = now_utc();
    let _saving = Saving::begin("removing the unfinished merged file");
    let compression = super::compression()?;
    let mut recorder = SweepRecorder::create(out, config, time_axis, grid.axes.len(), compression)?;
    recorder.split_by_model(grid.models.len());
    // An error drops the recorder, which removes the unfinished file.
    copy_shards(&mut recorder, shards, grid, config, n)?;
    let field = |name: &str| -> String {
        let mut values: Vec<String> = shards
            .iter()
            .filter_map(|(_, p)| p.provenance.get(name).cloned())
            .collect();
        values.dedup();
        values.join(" | ")
    };
    let provenance = Provenance {
        command_line: command_line(),
        backend: field("backend"),
        adapter: field("adapter"),
        precision: field("precision"),
        start_time,
        end_time: now_utc(),
        table1: field("table1"),
    };
    let members = recorder.members_written;
    recorder.finish(&provenance, &first.identity, Part::All, Status::Complete)?;
    outln!(
        "gearsweep merge: {n} shards, {members} members, into {}",
        out.display()
    );
    Ok(())
}

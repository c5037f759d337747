//! Changes of stability located by bisection, and the whole run of
//! `gearsweep orbits` as a report (`sweep::orbits`).

use serde::Serialize;

use super::contacts::{branch_contacts, locate_grazings};
use super::continuation::{continue_branches, doubled_orbit, Branch, ContinuationOptions};
use super::evidence::branch_sensitivity;
use super::{
    attractor_seeds, check_periodic, cloud, shoot, CloudColumn, Loss, Multiplier, Orbit,
    OrbitError, Seed, ShootingOptions, Stopping,
};
use crate::model::{Config, InvalidParameter};
use crate::sweep::{Backend, StopToken};

/// A change of stability of one period's orbit between two speeds, located
/// by bisection.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    pub model: String,
    pub period: u32,
    /// The middle of the final bracket, rpm.
    pub speed_rpm: f64,
    /// The final bracket, rpm: its ends' orbits differ in stability.
    pub bracket_rpm: (f64, f64),
    /// Whether the orbit is stable at the bracket's lower end.
    pub stable_below: bool,
    /// How the largest multiplier leaves the circle at the unstable end.
    pub loss: Option<Loss>,
    /// That multiplier.
    pub leading: Option<Multiplier>,
    pub bisections: u32,
    /// Why the bisection stopped before the width, where it did (the orbit
    /// not found at a middle speed: it may end there, in a fold).
    pub stopped: Option<String>,
}

impl Crossing {
    pub fn describe(&self) -> String {
        let kind = Loss::describe(self.loss);
        let side = if self.stable_below {
            "stable below, unstable above"
        } else {
            "unstable below, stable above"
        };
        match &self.stopped {
            Some(why) => format!("{kind}, {side}; {why}"),
            None => format!("{kind}, {side}"),
        }
    }
}

/// One bracket under bisection: its ends (speed, orbit) and its model's
/// configuration.
struct Bracket {
    config: Config,
    low: (f64, Orbit),
    high: (f64, Orbit),
    bisections: u32,
    stopped: Option<String>,
}

fn stable(o: &Orbit) -> bool {
    o.floquet.as_ref().is_some_and(|f| f.stable)
}

/// Locates, to `width` rpm, every change of stability between neighbours of
/// `orbits` (in their order: one model's speeds after another's) that
/// converged with one period: each round shoots the middle speed of every
/// open bracket, seeded with the orbit at the bracket's lower end, in one
/// batch, and keeps the half whose ends still differ.
pub fn locate(
    backend: &mut dyn Backend,
    orbits: &[(Config, Orbit)],
    options: &ShootingOptions,
    width: f64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Crossing>, OrbitError> {
    let mut brackets: Vec<Bracket> = orbits
        .windows(2)
        .filter(|w| {
            let ((a, oa), (b, ob)) = (&w[0], &w[1]);
            a.run.model == b.run.model
                && oa.converged
                && ob.converged
                && oa.period == ob.period
                && stable(oa) != stable(ob)
        })
        .map(|w| {
            let (low, high) = if w[0].0.run.speed_rpm <= w[1].0.run.speed_rpm {
                (&w[0], &w[1])
            } else {
                (&w[1], &w[0])
            };
            Bracket {
                config: low.0.clone(),
                low: (low.0.run.speed_rpm, low.1.clone()),
                high: (high.0.run.speed_rpm, high.1.clone()),
                bisections: 0,
                stopped: None,
            }
        })
        .collect();
    loop {
        let open: Vec<usize> = (0..brackets.len())
            .filter(|&i| {
                brackets[i].stopped.is_none() && brackets[i].high.0 - brackets[i].low.0 > width
            })
            .collect();
        if open.is_empty() {
            break;
        }
        // Each middle speed is shot from both ends' orbits; the lower end's
        // result is kept where it converged, the upper end's otherwise.
        let seeds: Vec<Seed> = open
            .iter()
            .flat_map(|&i| {
                let b = &brackets[i];
                let mut config = b.config.clone();
                config.run.speed_rpm = 0.5 * (b.low.0 + b.high.0);
                [b.low.1.state, b.high.1.state].map(|state| Seed {
                    config: config.clone(),
                    state,
                })
            })
            .collect();
        let periods: std::collections::BTreeSet<u32> =
            open.iter().map(|&i| brackets[i].low.1.period).collect();
        for period in periods {
            let members: Vec<usize> = (0..open.len())
                .filter(|&k| brackets[open[k]].low.1.period == period)
                .collect();
            let batch: Vec<Seed> = members
                .iter()
                .flat_map(|&k| [seeds[2 * k].clone(), seeds[2 * k + 1].clone()])
                .collect();
            let options = ShootingOptions {
                periods: vec![period],
                ..options.clone()
            };
            let found = shoot(backend, &batch, &options, progress)?;
            for (n, &k) in members.iter().enumerate() {
                let b = &mut brackets[open[k]];
                let middle = seeds[2 * k].config.run.speed_rpm;
                b.bisections += 1;
                let (from_low, from_high) = (&found[2 * n], &found[2 * n + 1]);
                let orbit = if from_low.converged {
                    from_low
                } else {
                    from_high
                };
                if !orbit.converged {
                    b.stopped = Some(format!(
                        "no period-{period} orbit found at {middle:.3} rpm from either end's"
                    ));
                } else if stable(orbit) == stable(&b.low.1) {
                    b.low = (middle, orbit.clone());
                } else {
                    b.high = (middle, orbit.clone());
                }
            }
        }
    }
    Ok(brackets
        .into_iter()
        .map(|b| {
            let stable_below = stable(&b.low.1);
            let unstable = if stable_below { &b.high.1 } else { &b.low.1 };
            let leading = unstable
                .floquet
                .as_ref()
                .and_then(|f| f.multipliers.first().copied());
            Crossing {
                model: b.config.run.model.name().to_string(),
                period: b.low.1.period,
                speed_rpm: 0.5 * (b.low.0 + b.high.0),
                bracket_rpm: (b.low.0, b.high.0),
                stable_below,
                loss: unstable.floquet.as_ref().and_then(|f| f.loss),
                leading,
                bisections: b.bisections,
                stopped: b.stopped,
            }
        })
        .collect())
}

/// The width grazings on a branch are located to without `--locate`, rpm.
pub const GRAZING_WIDTH_RPM: f64 = 0.01;

/// One configuration's row of an orbits run: the orbit shot from its
/// attractor, or None where the transient diverged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrbitRow {
    pub model: &'static str,
    pub speed_rpm: f64,
    pub orbit: Option<Orbit>,
}

/// What `gearsweep orbits` prints and the Python package returns.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrbitReport {
    pub options: ShootingOptions,
    pub rows: Vec<OrbitRow>,
    /// With a width to locate to: the changes of stability.
    pub crossings: Vec<Crossing>,
    /// With continuation: every converged orbit's branch, both ways.
    pub branches: Vec<Branch>,
    /// With `cloud_step_rpm`: the brute-force diagram.
    pub cloud: Vec<CloudColumn>,
    /// The member-steps each part of the run integrated.
    pub work: Work,
    /// The run's stop was requested: the phase in flight was dropped, and
    /// what is here is what the phases before it found.
    pub interrupted: bool,
}

/// Member-steps (trajectories × RK4 steps) spent by each part of a run, as
/// the backend reported them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Work {
    /// The transients to the seeds, Newton and the monodromies' checks of
    /// the orbits at the given speeds.
    pub shooting: u64,
    /// `--locate`'s bisections between neighbouring speeds.
    pub location: u64,
    /// The branches: predictor–corrector steps, the bisections of their
    /// changes of stability and the switching at period doublings.
    pub continuation: u64,
    /// The bisections of the grazings on the branches.
    pub grazings: u64,
    /// The branch points' monodromies at 10 h and their orbits at 2N.
    pub evidence: u64,
    /// The brute-force diagram.
    pub cloud: u64,
}

impl Work {
    pub fn total(&self) -> u64 {
        self.shooting
            + self.location
            + self.continuation
            + self.grazings
            + self.evidence
            + self.cloud
    }
}

/// What an orbits run does after shooting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Afterwards {
    /// Locate the changes of stability between neighbours to this width, rpm.
    pub locate_to: Option<f64>,
    /// Continue every converged orbit along the speed.
    pub continuation: Option<ContinuationOptions>,
    /// At each located period doubling of a continued branch, switch to
    /// the doubled orbit and continue it too (one level).
    pub switch_at_doubling: bool,
    /// Asked before every chunk of every batch (Ctrl-C).
    pub stop: StopToken,
    /// With continuation: the brute-force diagram over its range at this
    /// speed step, rpm, to draw the branches over.
    pub cloud_step_rpm: Option<f64>,
}

/// Member-steps counted from a run's progress, and how many since last asked.
struct Counter {
    counted: std::sync::atomic::AtomicU64,
    last: std::sync::atomic::AtomicU64,
}

impl Counter {
    fn add(&self, n: u64) {
        self.counted
            .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }

    fn spent(&self) -> u64 {
        let now = self.counted.load(std::sync::atomic::Ordering::Relaxed);
        now - self.last.swap(now, std::sync::atomic::Ordering::Relaxed)
    }
}

/// A phase's result, or None where the run's stop was requested in it (what
/// it had found is dropped; what the phases before found is kept).
fn unless_stopped<T>(result: Result<T, OrbitError>) -> Result<Option<T>, OrbitError> {
    match result {
        Ok(v) => Ok(Some(v)),
        Err(e) if e.is_stop() => Ok(None),
        Err(e) => Err(e),
    }
}

/// Seeds every configuration on its attractor, shoots them all, and as
/// `then` says locates the changes of stability between neighbours
/// (`configs` in their order: one model's speeds after another's) and
/// continues each converged orbit. With `then.stop` requested the run ends
/// after the batch in flight, with what it found before
/// (`OrbitReport::interrupted`).
pub fn run(
    backend: &mut dyn Backend,
    configs: &[Config],
    options: &ShootingOptions,
    then: &Afterwards,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<OrbitReport, OrbitError> {
    validate(options, then)?;
    for c in configs {
        check_periodic(c)?;
    }
    let counter = Counter {
        counted: 0.into(),
        last: 0.into(),
    };
    let counting = |n: u64| {
        counter.add(n);
        progress(n);
    };
    let progress = &counting;
    let mut stopping = Stopping {
        inner: backend,
        stop: then.stop.clone(),
    };
    let backend: &mut dyn Backend = &mut stopping;
    let mut report = OrbitReport {
        options: options.clone(),
        rows: Vec::new(),
        crossings: Vec::new(),
        branches: Vec::new(),
        cloud: Vec::new(),
        work: Work::default(),
        interrupted: true,
    };
    let Some(rows) = unless_stopped(shoot_rows(backend, configs, options, progress))? else {
        return Ok(report);
    };
    report.rows = rows;
    report.work.shooting = counter.spent();
    if let Some(width) = then.locate_to {
        let pairs: Vec<(Config, Orbit)> = configs
            .iter()
            .zip(&report.rows)
            .filter_map(|(c, r)| r.orbit.clone().map(|o| (c.clone(), o)))
            .collect();
        let found = unless_stopped(locate(backend, &pairs, options, width, progress))?;
        report.work.location = counter.spent();
        let Some(found) = found else {
            return Ok(report);
        };
        report.crossings = found;
    }
    if let Some(c) = &then.continuation {
        let starts: Vec<(Config, Orbit)> = configs
            .iter()
            .zip(&report.rows)
            .filter_map(|(k, r)| {
                r.orbit
                    .clone()
                    .filter(|o| o.converged)
                    .map(|o| (k.clone(), o))
            })
            .collect();
        let branches = unless_stopped(continued(backend, configs, &starts, c, then, progress))?;
        report.work.continuation = counter.spent();
        let Some(mut branches) = branches else {
            return Ok(report);
        };
        branch_contacts(&mut branches, configs);
        if then.stop.is_requested() {
            // The branches as far as they got (continue_branches keeps them).
            report.branches = branches;
            return Ok(report);
        }
        let width = then.locate_to.unwrap_or(GRAZING_WIDTH_RPM);
        let grazed = locate_grazings(backend, &mut branches, configs, options, width, progress);
        report.work.grazings = counter.spent();
        report.branches = branches;
        if unless_stopped(grazed)?.is_none() {
            return Ok(report);
        }
        let checked = branch_sensitivity(backend, &mut report.branches, configs, options, progress);
        report.work.evidence = counter.spent();
        if unless_stopped(checked)?.is_none() {
            return Ok(report);
        }
        if let Some(step) = then.cloud_step_rpm {
            let mut models: Vec<Config> = Vec::new();
            for k in configs {
                if !models.iter().any(|m| m.run.model == k.run.model) {
                    models.push(k.clone());
                }
            }
            let drawn = unless_stopped(cloud(backend, &models, c.range_rpm, step, progress))?;
            report.work.cloud = counter.spent();
            let Some(drawn) = drawn else {
                return Ok(report);
            };
            report.cloud = drawn;
        }
    }
    report.interrupted = false;
    Ok(report)
}

/// Refuses options that are out of range before anything runs.
fn validate(options: &ShootingOptions, then: &Afterwards) -> Result<(), OrbitError> {
    options.validate()?;
    if let Some(c) = &then.continuation {
        c.validate()?;
    }
    if let Some(width) = then.locate_to {
        if !(width.is_finite() && width > 0.0) {
            return Err(InvalidParameter::new("--locate", width, "a width in rpm > 0").into());
        }
    }
    if let Some(step) = then.cloud_step_rpm {
        if !(step.is_finite() && step > 0.0) || then.continuation.is_none() {
            return Err(InvalidParameter::new(
                "--cloud",
                step,
                "a speed step in rpm > 0, with --continue",
            )
            .into());
        }
    }
    Ok(())
}

/// Seeds every configuration on its attractor and shoots them all: one row
/// per configuration.
fn shoot_rows(
    backend: &mut dyn Backend,
    configs: &[Config],
    options: &ShootingOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<OrbitRow>, OrbitError> {
    let seeds = attractor_seeds(backend, configs, progress)?;
    let shootable: Vec<Seed> = seeds.iter().flatten().cloned().collect();
    let mut found = shoot(backend, &shootable, options, progress)?.into_iter();
    Ok(configs
        .iter()
        .zip(&seeds)
        .map(|(c, s)| OrbitRow {
            model: c.run.model.name(),
            speed_rpm: c.run.speed_rpm,
            orbit: s.as_ref().and_then(|_| found.next()),
        })
        .collect())
}

/// The branches of `starts`, and with `then.switch_at_doubling` those of
/// the doubled orbits at each located period doubling.
fn continued(
    backend: &mut dyn Backend,
    configs: &[Config],
    starts: &[(Config, Orbit)],
    c: &ContinuationOptions,
    then: &Afterwards,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Branch>, OrbitError> {
    let mut branches = continue_branches(backend, starts, c, progress)?;
    if !then.switch_at_doubling || then.stop.is_requested() {
        return Ok(branches);
    }
    let mut doubled = Vec::new();
    let mut origins = Vec::new();
    for b in &branches {
        let Some(config) = configs.iter().find(|k| k.run.model.name() == b.model) else {
            continue;
        };
        for e in b
            .events
            .iter()
            .filter(|e| e.kind.starts_with("period doubling"))
        {
            match doubled_orbit(backend, config, b, e, c, progress) {
                Ok(Some((k, o, origin))) => {
                    doubled.push((k, o));
                    origins.push(origin);
                }
                Ok(None) => {}
                Err(e) if e.is_stop() => return Ok(branches),
                Err(e) => return Err(e),
            }
        }
    }
    // Both directions of each start, in the order of the starts.
    let mut switched = match continue_branches(backend, &doubled, c, progress) {
        Err(e) if e.is_stop() => return Ok(branches),
        other => other?,
    };
    for (k, b) in switched.iter_mut().enumerate() {
        b.origin = origins.get(k / 2).cloned();
    }
    branches.extend(switched);
    Ok(branches)
}

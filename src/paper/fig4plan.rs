//! How `calibrate` and `paper` run a Fig. 4 sweep of a candidate: the plan
//! (speed step, highest speed, starts and what they move), the sweep, and
//! its rows by start.

use std::collections::BTreeMap;

use super::observe::SweepRow;
use super::statements::FIG4_FIRST_SPEED_RPM;
use crate::model::{Config, ModelError, Variant};
use crate::sweep::keys;
use crate::sweep::starts::{Coordinate, DEFAULT_OVER};
use crate::sweep::{Analysed, Axis, Branches, Grid, Sink, Starts, SweepError, SweepOptions};

/// How the Fig. 4 sweep of a candidate is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig4Plan {
    pub speed_step_rpm: f64,
    pub speed_max_rpm: f64,
    /// Initial states per speed: 1 is the static equilibrium alone; more are
    /// an Owen-scrambled Sobol set (seed 1) over the box of `--initial`, and
    /// every statement is then scored on each start's sweep.
    pub starts: u32,
    /// The coordinates the starts move: `DEFAULT_OVER` (r, r′: `calibrate
    /// --initial`) or `OFF_SUBSPACE_OVER` (`paper --starts`).
    pub over: &'static [Coordinate],
}

impl Fig4Plan {
    /// "2000–15000 rpm in 100 rpm steps, 1 start per speed": what a log's
    /// evaluations were scored with.
    pub fn label(&self) -> String {
        format!(
            "{FIG4_FIRST_SPEED_RPM}–{} rpm in {} rpm steps, {} start{} per speed{}",
            self.speed_max_rpm,
            self.speed_step_rpm,
            self.starts,
            if self.starts == 1 { "" } else { "s" },
            if self.starts > 1 && self.over != DEFAULT_OVER {
                format!(
                    " over {}",
                    self.over
                        .iter()
                        .map(|c| c.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                String::new()
            }
        )
    }
}

/// The Fig. 4 sweep of `config`: the three models along speed, with the
/// Lyapunov shadow (chaos is decided by the LLE), 100 Poincaré points.
pub fn fig4_sweep(config: &Config, plan: Fig4Plan) -> Result<crate::sweep::Sweep, ModelError> {
    fig4_sweep_of(
        config,
        plan,
        vec![Variant::Traditional, Variant::Compared, Variant::Improved],
    )
}

/// [`fig4_sweep`] of `models` alone.
pub fn fig4_sweep_of(
    config: &Config,
    plan: Fig4Plan,
    models: Vec<Variant>,
) -> Result<crate::sweep::Sweep, ModelError> {
    let speeds = crate::sweep::grid::parse_numbers(
        "--speed-step",
        &format!(
            "{FIG4_FIRST_SPEED_RPM}:{}:{}",
            plan.speed_max_rpm, plan.speed_step_rpm
        ),
    )?;
    // One start is the equilibrium (with the configuration's [start]),
    // unless the plan moves more than r and r′: then it is sampled too.
    let starts = if plan.starts > 1 || plan.over != DEFAULT_OVER {
        Starts::sampled_over(plan.starts as u64, 1, plan.over)?
    } else {
        Starts::Equilibrium
    };
    let grid = Grid::with_starts(
        models,
        vec![Axis::numbers(keys::SPEED, speeds)],
        Branches::One,
        starts,
        config,
    )?;
    let options = SweepOptions {
        lyapunov: true,
        ..SweepOptions::default()
    };
    Ok(crate::sweep::Sweep::new(grid, config.clone(), &options)?)
}

/// The rows of a Fig. 4 sweep, one list per initial state (by start index):
/// start k at every speed is one sweep along speed.
#[derive(Clone, Debug, Default)]
pub struct RowsByStart(pub BTreeMap<u32, Vec<SweepRow>>);

impl Sink for RowsByStart {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        for member in members {
            self.0
                .entry(member.record.spec.start)
                .or_default()
                .push(SweepRow::of(member));
        }
        Ok(())
    }
}

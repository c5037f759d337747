//! A study as one file: the configuration with a `[sweep]` table that holds
//! what `gearsweep sweep`'s grid flags hold (axes, initial states,
//! continuation), and the assembly of a grid from either.
//!
//! ```toml
//! [mesh]
//! damping_ratio = 0.08
//!
//! [sweep]
//! axes = ["run.speed_rpm=2000:2400:20", "mesh.ste_amplitude_um=10:30:5"]
//! initial = 16          # or initial_grid = "-25:25:41,-150:150:41"
//! initial_seed = 1
//! initial_over = "r,r_rate,y1,y2"   # the coordinates they move (default r, r_rate)
//! continuation = "up"   # up, down or both; along continuation_axis or the first swept axis
//! ```

use serde::{Deserialize, Serialize};

use super::grid::{Axis, Grid};
use super::starts::{Branches, Coordinate, Starts, DEFAULT_OVER};
use crate::model::{Config, InvalidParameter, ModelError, Variant};

/// The `[sweep]` table of a study file; the flags of the same names add to
/// or override it.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudyTable {
    /// `KEY=VALUES` each, as `--axis` takes them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_seed: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_grid: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_over: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuation: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub continuation_axis: Option<String>,
}

impl StudyTable {
    /// The table as a `[sweep]` section of TOML; None when it is empty.
    pub fn to_toml(&self) -> Option<String> {
        if *self == StudyTable::default() {
            return None;
        }
        let mut wrapped = toml::Table::new();
        wrapped.insert(
            "sweep".to_string(),
            toml::Value::try_from(self).expect("invariant: the table is serialisable"),
        );
        Some(toml::to_string(&wrapped).expect("invariant: the table is serialisable"))
    }
}

/// A configuration file's text as the configuration and its `[sweep]` table
/// (empty when there is none). Without a `[sweep]` table errors carry the
/// line; with one, they name the key.
pub fn read_study(text: &str) -> Result<(Config, StudyTable), toml::de::Error> {
    let mut table: toml::Table = match text.parse() {
        Ok(table) => table,
        Err(_) => return Config::from_toml(text).map(|c| (c, StudyTable::default())),
    };
    let Some(sweep) = table.remove("sweep") else {
        return Config::from_toml(text).map(|c| (c, StudyTable::default()));
    };
    let study = StudyTable::deserialize(sweep)?;
    let config = Config::deserialize(toml::Value::Table(table))?;
    Ok((config, study))
}

/// What a grid is made of, from flags or a `[sweep]` table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GridRequest {
    pub models: Vec<Variant>,
    /// In grid order (the first outermost).
    pub axes: Vec<Axis>,
    /// `--initial N`.
    pub initial: Option<u64>,
    pub initial_seed: Option<u32>,
    /// `--initial-grid R0:R1:N,V0:V1:M`.
    pub initial_grid: Option<String>,
    /// `--initial-over r,r_rate,x1,…`: the coordinates the ensemble moves.
    pub initial_over: Option<String>,
    /// `--continuation up|down|both`.
    pub continuation: Option<String>,
    /// `--continuation-axis KEY` (default: the first swept axis).
    pub continuation_axis: Option<String>,
}

/// Seed of `--initial` when none is given.
pub const DEFAULT_SEED: u32 = 1;

impl GridRequest {
    /// The request of a `[sweep]` table, for `models`.
    pub fn of_table(models: Vec<Variant>, table: &StudyTable) -> Result<GridRequest, ModelError> {
        let axes: Vec<Axis> = table
            .axes
            .iter()
            .map(|a| Axis::parse_assignment(a))
            .collect::<Result<_, _>>()?;
        // Named as the table has it (the grid's own check names a flag).
        for (i, axis) in axes.iter().enumerate() {
            if axes[..i].iter().any(|a| a.key == axis.key) {
                return Err(InvalidParameter::refused(
                    "[sweep] axes",
                    axis.key.name,
                    "the table sweeps this key twice: give each key one entry",
                )
                .into());
            }
        }
        Ok(GridRequest {
            models,
            axes,
            initial: table.initial,
            initial_seed: table.initial_seed,
            initial_grid: table.initial_grid.clone(),
            initial_over: table.initial_over.clone(),
            continuation: table.continuation.clone(),
            continuation_axis: table.continuation_axis.clone(),
        })
    }

    /// `axis` replaces the axis of the same key, or is appended.
    pub fn set_axis(&mut self, axis: Axis) {
        match self.axes.iter_mut().find(|a| a.key == axis.key) {
            Some(slot) => *slot = axis,
            None => self.axes.push(axis),
        }
    }

    /// This request (a `[sweep]` table's) with what a caller gives over it:
    /// its axes replace the table's of the same key or are appended, in
    /// order (a key given twice by the caller is refused), and each option
    /// it sets replaces the table's.
    pub fn overlaid(mut self, over: GridRequest) -> Result<GridRequest, InvalidParameter> {
        for (i, axis) in over.axes.iter().enumerate() {
            if over.axes[..i].iter().any(|a| a.key == axis.key) {
                return Err(InvalidParameter::refused(
                    "--axis",
                    axis.key.name,
                    "this key is given twice on the command line (a shorthand such as --speed names run.speed_rpm)",
                ));
            }
        }
        for axis in over.axes {
            self.set_axis(axis);
        }
        self.initial = over.initial.or(self.initial);
        self.initial_seed = over.initial_seed.or(self.initial_seed);
        self.initial_grid = over.initial_grid.or(self.initial_grid);
        self.initial_over = over.initial_over.or(self.initial_over);
        self.continuation = over.continuation.or(self.continuation);
        self.continuation_axis = over.continuation_axis.or(self.continuation_axis);
        Ok(self)
    }

    /// The coordinates of `--initial-over`, if given.
    fn over(&self) -> Result<Option<Vec<Coordinate>>, InvalidParameter> {
        self.initial_over
            .as_deref()
            .map(Coordinate::parse_list)
            .transpose()
    }

    /// The grid, every value validated against `base`.
    pub fn build(&self, base: &Config) -> Result<Grid, ModelError> {
        self.build_with(base, None)
    }

    /// The grid of the parameter points `points` (each its position on
    /// every axis, [`Grid::with_points`]) with the request's models and
    /// starts; continuation, which follows one axis, is refused.
    pub fn build_points(&self, base: &Config, points: Vec<Vec<usize>>) -> Result<Grid, ModelError> {
        if let Some(direction) = &self.continuation {
            return Err(InvalidParameter::refused(
                "--continuation",
                direction,
                "continuation follows one axis: a list of points has none",
            )
            .into());
        }
        self.build_with(base, Some(points))
    }

    fn build_with(
        &self,
        base: &Config,
        points: Option<Vec<Vec<usize>>>,
    ) -> Result<Grid, ModelError> {
        if let (Some(seed), None) = (self.initial_seed, self.initial) {
            return Err(InvalidParameter::refused(
                "--initial-seed",
                seed,
                "it seeds the --initial set: give --initial N too",
            )
            .into());
        }
        if let (Some(axis), None) = (&self.continuation_axis, &self.continuation) {
            return Err(InvalidParameter::refused(
                "--continuation-axis",
                axis,
                "it names the axis of --continuation: give --continuation up, down or both too",
            )
            .into());
        }
        let starts = match (&self.initial, &self.initial_grid) {
            (Some(_), Some(_)) => {
                return Err(InvalidParameter::refused(
                    "--initial",
                    self.initial.unwrap_or(0),
                    "give --initial N or --initial-grid, not both",
                )
                .into())
            }
            (Some(n), None) => {
                let over = self.over()?.unwrap_or(DEFAULT_OVER.to_vec());
                Starts::sampled_over(*n, self.initial_seed.unwrap_or(DEFAULT_SEED), &over)?
            }
            (None, Some(text)) => {
                let over = match self.over()?.as_deref() {
                    None => DEFAULT_OVER,
                    Some(&[a, b]) => [a, b],
                    Some(_) => {
                        return Err(InvalidParameter::new(
                            "--initial-over",
                            self.initial_over.as_deref().unwrap_or(""),
                            "two coordinates with --initial-grid (its two sides)",
                        )
                        .into())
                    }
                };
                Starts::regular_over(text, over)?
            }
            (None, None) => {
                if let Some(over) = &self.initial_over {
                    return Err(InvalidParameter::refused(
                        "--initial-over",
                        over,
                        "it names what the ensemble moves: give --initial N or --initial-grid too",
                    )
                    .into());
                }
                Starts::Equilibrium
            }
        };
        let branches = match &self.continuation {
            None => Branches::One,
            Some(direction) => {
                let slot = self.continuation_slot()?;
                let values = &self.axes[slot].values;
                if values.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(InvalidParameter::refused(
                        "--continuation",
                        direction,
                        format!(
                            "a branch follows its axis in ascending order (up) or descending (down): give the values of {} in ascending order",
                            self.axes[slot].key.name
                        ),
                    )
                    .into());
                }
                Branches::along(slot, direction)?
            }
        };
        match points {
            Some(points) => {
                Grid::with_points(self.models.clone(), self.axes.clone(), points, starts, base)
            }
            None => Grid::with_starts(
                self.models.clone(),
                self.axes.clone(),
                branches,
                starts,
                base,
            ),
        }
    }

    /// The slot of the continuation axis.
    fn continuation_slot(&self) -> Result<usize, InvalidParameter> {
        match &self.continuation_axis {
            Some(name) => self
                .axes
                .iter()
                .position(|a| a.key.name == name.as_str())
                .ok_or_else(|| {
                    InvalidParameter::refused(
                        "--continuation-axis",
                        name,
                        "not an axis of this sweep: name one of its axes' keys",
                    )
                }),
            None => self.axes.iter().position(|a| a.len() > 1).ok_or_else(|| {
                InvalidParameter::refused(
                    "--continuation",
                    self.continuation.as_deref().unwrap_or(""),
                    "continuation needs an axis with more than one value",
                )
            }),
        }
    }
}

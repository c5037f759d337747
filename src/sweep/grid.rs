//! Sweep grids: any sweepable configuration value ([`super::keys`]) as an
//! axis, given as an inclusive range `A:B:STEP` or a comma-separated list
//! (words for enumerated keys); the models; the initial states of each
//! parameter point ([`super::starts`]); their product as members in a fixed
//! order (model outermost, then the axes in the order given, then the
//! continuation branch, then the start, which varies fastest), and each
//! member's configuration.

use super::keys::{self, Key, Setter};
use super::starts::{Branches, Starts};
use crate::model::{Config, InvalidParameter, ModelError, Requirement, Variant};

/// At most this many axes (each of at least two values makes a grid of at
/// least 256 members).
pub const MAX_AXES: usize = 8;

/// Beyond this many combinations of axis values a grid checks each value
/// alone rather than every combination.
pub const MAX_VALIDATED_COMBINATIONS: u64 = 100_000;

/// The slot of an axis handle that names a key outside any grid.
const NO_SLOT: usize = usize::MAX;

/// A swept parameter: its key, and where it sits among the grid's axes.
/// Two handles are equal when they name the same key.
#[derive(Clone, Copy, Debug)]
pub struct SweepAxis {
    pub key: &'static Key,
    /// Position among the grid's axes (the member's coordinate slot).
    pub slot: usize,
}

impl PartialEq for SweepAxis {
    fn eq(&self, other: &SweepAxis) -> bool {
        self.key == other.key
    }
}

impl SweepAxis {
    /// Gear 1 speed (`--speed`), as a key to compare with.
    /// Outside a grid its value is the member's own speed.
    pub const SPEED: SweepAxis = SweepAxis {
        key: keys::SPEED,
        slot: NO_SLOT,
    };
    /// Ra of both gears (`--ra`); outside a grid, the member's Ra of gear 1.
    pub const RA: SweepAxis = SweepAxis {
        key: &keys::RA,
        slot: NO_SLOT,
    };
    /// D of both gears (`--dim`); outside a grid, the member's D of gear 1.
    pub const DIM: SweepAxis = SweepAxis {
        key: &keys::DIM,
        slot: NO_SLOT,
    };

    /// An axis label with its unit.
    pub fn label(self) -> &'static str {
        self.key.label
    }

    /// The unit alone, for summary lines ("" when dimensionless).
    pub fn unit(self) -> &'static str {
        self.key.unit
    }

    /// The member's value on this axis (for a word key, the word's position).
    pub fn value(self, spec: &MemberSpec) -> f64 {
        match (self.slot, self.key.name) {
            (NO_SLOT, "surface.ra_um") => spec.ra_um,
            (NO_SLOT, "surface.dim") => spec.dim,
            (NO_SLOT, _) => spec.speed_rpm,
            (slot, _) => spec.coords[slot],
        }
    }

    /// How the axis is typed: the shorthand flag or `--axis KEY`.
    pub fn flag(self) -> String {
        flag_of(self.key)
    }
}

fn flag_of(key: &Key) -> String {
    match key.name {
        "run.speed_rpm" => "--speed".to_string(),
        "surface.ra_um" => "--ra".to_string(),
        "surface.dim" => "--dim".to_string(),
        name => format!("--axis {name}"),
    }
}

const AXIS_SYNTAX: &str =
    "A:B:STEP (inclusive, A <= B, STEP > 0) or a comma-separated list of numbers";
/// More values than this on one axis is a typing error, not a sweep.
pub const MAX_AXIS_VALUES: usize = 10_000_000;

/// `v` rounded to 12 significant digits: 0.4 + 28 × 0.1 is 3.2, not
/// 3.1999999999999997 (no typed range asks for more digits).
fn twelve_digits(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(11 - v.abs().log10().floor() as i32);
    let rounded = (v * scale).round() / scale;
    if rounded.is_finite() {
        rounded
    } else {
        v
    }
}

/// Parses numbers of one axis: `A:B:STEP`, `A,B,C` or a single number;
/// errors name `axis`'s flag.
pub fn parse_axis(axis: SweepAxis, text: &str) -> Result<Vec<f64>, ModelError> {
    parse_numbers(&axis.flag(), text)
}

/// Parses `A:B:STEP`, `A,B,C` or a single number; errors name `flag`.
pub fn parse_numbers(flag: &str, text: &str) -> Result<Vec<f64>, ModelError> {
    let bad = || ModelError::from(InvalidParameter::new(flag, text, AXIS_SYNTAX));
    let number = |s: &str| -> Result<f64, ModelError> {
        let v: f64 = s.trim().parse().map_err(|_| bad())?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad())
        }
    };
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad());
        }
        let (start, end, step) = (number(parts[0])?, number(parts[1])?, number(parts[2])?);
        if step <= 0.0 || end < start {
            return Err(bad());
        }
        // Inclusive: tolerate rounding in (end − start)/step.
        let count_f = ((end - start) / step + 1e-9).floor() + 1.0;
        if count_f > MAX_AXIS_VALUES as f64 {
            return Err(
                InvalidParameter::new(flag, text, "at most 10,000,000 values per axis").into(),
            );
        }
        Ok((0..count_f as usize)
            .map(|i| twelve_digits(start + i as f64 * step))
            .collect())
    } else {
        let values: Result<Vec<f64>, _> = text.split(',').map(number).collect();
        let values = values?;
        if values.is_empty() {
            return Err(bad());
        }
        Ok(values)
    }
}

/// `p` with `context` (the axis values that made it) after its requirement.
pub(super) fn with_context(p: InvalidParameter, context: &str) -> ModelError {
    InvalidParameter {
        requirement: Requirement::Refused(format!("{} (with {context})", p.requirement)),
        ..p
    }
    .into()
}

/// One swept key and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: &'static Key,
    /// The numbers; for a key that takes words, the words' positions 0, 1, …
    pub values: Vec<f64>,
    /// The words of a word key, in order; empty for a number key.
    pub words: Vec<String>,
}

impl Axis {
    /// The axis `KEY=VALUES` (`--axis`, the `[sweep]` table) or, for a
    /// shorthand, `key` with `VALUES`: numbers as `A:B:STEP` or a list, words
    /// as a list. Whole-number keys take whole numbers only.
    pub fn parse(key: &'static Key, text: &str) -> Result<Axis, ModelError> {
        let flag = flag_of(key);
        if key.is_word() {
            let words: Vec<String> = text.split(',').map(|w| w.trim().to_string()).collect();
            if words.iter().any(String::is_empty) {
                return Err(InvalidParameter::new(
                    &flag,
                    text,
                    "a comma-separated list of the words the key takes",
                )
                .into());
            }
            return Ok(Axis {
                key,
                values: (0..words.len()).map(|i| i as f64).collect(),
                words,
            });
        }
        let values = parse_numbers(&flag, text)?;
        if let Setter::Count(_) = key.setter {
            if let Some(v) = values
                .iter()
                .find(|v| v.fract() != 0.0 || **v < 0.0 || **v > u32::MAX as f64)
            {
                return Err(InvalidParameter::new(
                    &flag,
                    v,
                    "whole numbers 0 to 4294967295 (this key counts)",
                )
                .into());
            }
        }
        Ok(Axis {
            key,
            values,
            words: Vec::new(),
        })
    }

    /// An axis of numbers already parsed.
    pub fn numbers(key: &'static Key, values: Vec<f64>) -> Axis {
        Axis {
            key,
            values,
            words: Vec::new(),
        }
    }

    /// `--axis KEY=VALUES`.
    pub fn parse_assignment(text: &str) -> Result<Axis, ModelError> {
        let Some((name, values)) = text.split_once('=') else {
            return Err(InvalidParameter::new(
                "--axis",
                text,
                "KEY=A:B:STEP or KEY=v1,v2,… with KEY as `gearsweep config` prints it (section.key)",
            )
            .into());
        };
        let key = keys::key(name.trim())
            .map_err(|why| InvalidParameter::refused("--axis", name.trim(), why))?;
        Axis::parse(key, values.trim())
    }

    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Sets value `position` of this axis in `config`.
    pub fn apply(&self, config: &mut Config, position: usize) -> Result<(), InvalidParameter> {
        match self.key.setter {
            Setter::Real(set) => set(config, self.values[position]),
            Setter::Count(set) => set(config, self.values[position] as u32),
            Setter::Word(set) => {
                let word = &self.words[position];
                set(config, word)
                    .map_err(|why| InvalidParameter::refused(flag_of(self.key), word, why))?
            }
        }
        Ok(())
    }

    /// Value `position` as typed: the number, or the word.
    /// The first value given a second time, as typed back.
    fn repeated(&self) -> Option<String> {
        if !self.words.is_empty() {
            let mut seen = std::collections::HashSet::with_capacity(self.words.len());
            return self.words.iter().find(|w| !seen.insert(*w)).cloned();
        }
        let mut seen = std::collections::HashSet::with_capacity(self.values.len());
        (0..self.len())
            .find(|&i| !seen.insert(self.values[i].to_bits()))
            .map(|i| self.text(i))
    }

    pub fn text(&self, position: usize) -> String {
        match self.words.get(position) {
            Some(word) => word.clone(),
            None => format!("{}", self.values[position]),
        }
    }

    /// The axis as `KEY=VALUES` that [`Axis::parse_assignment`] reads back to
    /// the same values (numbers in full precision).
    pub fn describe(&self) -> String {
        let values: Vec<String> = if self.key.is_word() {
            self.words.clone()
        } else {
            self.values.iter().map(|v| format!("{v:?}")).collect()
        };
        format!("{}={}", self.key.name, values.join(","))
    }
}

/// One member of a sweep: where it sits in the grid and what it runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberSpec {
    /// Position in the grid's order.
    pub index: u64,
    pub model: Variant,
    /// Its configuration's speed (rpm), Ra and D of gear 1, swept or not.
    pub speed_rpm: f64,
    pub ra_um: f64,
    pub dim: f64,
    /// Its value on each axis of the grid, in the grid's order (unused slots 0).
    pub coords: [f64; MAX_AXES],
    /// Which initial state of its parameter point (0 with one start).
    pub start: u32,
    /// Which continuation branch (0: up or none, 1: down).
    pub branch: u32,
}

/// The product of the swept axes, the models, the continuation branches and
/// the starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub models: Vec<Variant>,
    pub axes: Vec<Axis>,
    pub branches: Branches,
    pub starts: Starts,
    /// The parameter points when they are listed rather than the product of
    /// the axes: each its position on every axis ([`super::points`]).
    pub listed: Option<Vec<Vec<usize>>>,
}

impl Grid {
    /// Builds a grid; every value is validated against `base` (the ranges of
    /// `Config::validate`), and every combination of values as long as there
    /// are at most [`MAX_VALIDATED_COMBINATIONS`], so a bad axis is refused
    /// before any work.
    pub fn new(models: Vec<Variant>, axes: Vec<Axis>, base: &Config) -> Result<Grid, ModelError> {
        Grid::with_starts(models, axes, Branches::One, Starts::Equilibrium, base)
    }

    /// `models` along `speeds_rpm` (the common case: Fig. 4, the bench).
    pub fn along_speed(
        models: Vec<Variant>,
        speeds_rpm: Vec<f64>,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        Grid::new(models, vec![Axis::numbers(keys::SPEED, speeds_rpm)], base)
    }

    /// [`Grid::new`] with continuation branches and initial states.
    pub fn with_starts(
        models: Vec<Variant>,
        axes: Vec<Axis>,
        branches: Branches,
        starts: Starts,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        Grid::assemble(models, axes, branches, starts, None, base)
    }

    /// A grid of the product of `axes`, or of the points `listed`.
    pub(super) fn assemble(
        models: Vec<Variant>,
        axes: Vec<Axis>,
        branches: Branches,
        starts: Starts,
        listed: Option<Vec<Vec<usize>>>,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        if axes.len() > MAX_AXES {
            return Err(InvalidParameter::new(
                "--axis",
                format!("{} axes", axes.len()),
                format!("at most {MAX_AXES} axes"),
            )
            .into());
        }
        for (i, axis) in axes.iter().enumerate() {
            if let Some(other) = axes[..i].iter().find(|a| keys::overlaps(a.key, axis.key)) {
                return Err(InvalidParameter::refused(
                    flag_of(axis.key),
                    axis.key.name,
                    format!(
                        "{} sets it too (it sets both gears): sweep one of the two",
                        other.key.name
                    ),
                )
                .into());
            }
            if axes[..i].iter().any(|a| a.key == axis.key) {
                return Err(InvalidParameter::refused(
                    flag_of(axis.key),
                    axis.key.name,
                    "this key is swept twice: give each key one axis",
                )
                .into());
            }
            if axis.is_empty() {
                return Err(
                    InvalidParameter::new(flag_of(axis.key), "", "at least one value").into(),
                );
            }
            if let Some(twice) = axis.repeated() {
                return Err(InvalidParameter::refused(
                    flag_of(axis.key),
                    twice,
                    format!(
                        "this value of {} is given twice: give each value once",
                        axis.key.name
                    ),
                )
                .into());
            }
        }
        let grid = Grid {
            models,
            axes,
            branches,
            starts,
            listed,
        };
        grid.checked_len()?;
        match grid.listed.is_some() {
            true => grid.validate_listed(base)?,
            false => grid.validate(base)?,
        }
        Ok(grid)
    }

    /// The member count, refused past [`super::pipeline::MAX_MEMBERS`] (and
    /// where the product of the factors would not fit in 64 bits): so `len`,
    /// `points` and every index below them are exact for a built grid.
    fn checked_len(&self) -> Result<u64, InvalidParameter> {
        let mut factors = vec![
            self.models.len() as u64,
            self.branches.len() as u64,
            self.starts_per_point(),
        ];
        match &self.listed {
            Some(points) => factors.push(points.len() as u64),
            None => factors.extend(self.axes.iter().map(|a| a.len() as u64)),
        }
        let product = factors.iter().try_fold(1u64, |acc, &n| acc.checked_mul(n));
        match product {
            Some(n) if n <= super::pipeline::MAX_MEMBERS => Ok(n),
            _ => {
                let about: f64 = factors.iter().map(|&n| n as f64).product();
                let shape: Vec<String> = factors
                    .iter()
                    .filter(|&&n| n != 1)
                    .map(u64::to_string)
                    .collect();
                Err(InvalidParameter::new(
                    "grid size",
                    format!("{about:.4e} members ({})", shape.join(" × ")),
                    format!(
                        "at most {} members: fewer values per axis, or split it with --shard",
                        super::pipeline::MAX_MEMBERS
                    ),
                ))
            }
        }
    }

    /// Each value alone on `base`, then every combination when there are few.
    fn validate(&self, base: &Config) -> Result<(), ModelError> {
        for axis in &self.axes {
            for position in 0..axis.len() {
                let mut c = base.clone();
                axis.apply(&mut c, position)?;
                c.validate()
                    .map_err(|e| self.name_value(e, axis, position))?;
            }
        }
        let combinations = self.points();
        if self.axes.len() > 1 && combinations <= MAX_VALIDATED_COMBINATIONS {
            for point in 0..combinations {
                let mut c = base.clone();
                let positions = self.point_positions(point);
                for (axis, &position) in self.axes.iter().zip(&positions) {
                    axis.apply(&mut c, position)?;
                }
                c.validate().map_err(|ModelError::InvalidParameter(p)| {
                    with_context(p, &self.point_text(&positions))
                })?;
            }
        }
        Ok(())
    }

    /// An error from validating value `position` of `axis`, naming the axis
    /// when the configuration names another key (e.g. the contact ratio).
    fn name_value(&self, error: ModelError, axis: &Axis, position: usize) -> ModelError {
        let ModelError::InvalidParameter(p) = error;
        if p.name.contains(axis.key.name) {
            return p.into();
        }
        with_context(p, &format!("{} = {}", axis.key.name, axis.text(position)))
    }

    /// `key = value` for each axis at `positions`.
    pub fn point_text(&self, positions: &[usize]) -> String {
        self.axes
            .iter()
            .zip(positions)
            .map(|(axis, &p)| format!("{} = {}", axis.key.name, axis.text(p)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Combinations of axis values (parameter points of one model and branch).
    pub fn points(&self) -> u64 {
        if let Some(points) = &self.listed {
            return points.len() as u64;
        }
        self.axes.iter().map(|a| a.len() as u64).product()
    }

    /// Starts per parameter point.
    pub fn starts_per_point(&self) -> u64 {
        self.starts.len() as u64
    }

    pub fn len(&self) -> u64 {
        self.models.len() as u64
            * self.points()
            * self.branches.len() as u64
            * self.starts_per_point()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The position on each axis of parameter point `point` (the last axis
    /// varies fastest).
    pub(super) fn point_positions(&self, mut point: u64) -> Vec<usize> {
        if let Some(points) = &self.listed {
            return points[point as usize].clone();
        }
        let mut positions = vec![0; self.axes.len()];
        for (slot, axis) in self.axes.iter().enumerate().rev() {
            let n = axis.len() as u64;
            positions[slot] = (point % n) as usize;
            point /= n;
        }
        positions
    }

    /// (model position, point, branch, start) of member `index`.
    fn split(&self, index: u64) -> (usize, u64, u32, u32) {
        let starts = self.starts_per_point();
        let branches = self.branches.len() as u64;
        let start = index % starts;
        let rest = index / starts;
        let branch = rest % branches;
        let rest = rest / branches;
        let point = rest % self.points();
        let model = rest / self.points();
        (model as usize, point, branch as u32, start as u32)
    }

    /// The member at `index`.
    pub fn member(&self, index: u64) -> MemberSpec {
        self.member_and_config(index, None).0
    }

    /// The member at `index` and, given `base`, its configuration.
    fn member_and_config(&self, index: u64, base: Option<&Config>) -> (MemberSpec, Option<Config>) {
        let (model, point, branch, start) = self.split(index);
        let positions = self.point_positions(point);
        let mut coords = [0.0; MAX_AXES];
        for (slot, (axis, &p)) in self.axes.iter().zip(&positions).enumerate() {
            coords[slot] = axis.values[p];
        }
        let mut config = base.cloned().unwrap_or_default();
        config.run.model = self.models[model];
        for (axis, &p) in self.axes.iter().zip(&positions) {
            // Validated when the grid was built.
            let _ = axis.apply(&mut config, p);
        }
        let spec = MemberSpec {
            index,
            model: self.models[model],
            speed_rpm: config.run.speed_rpm,
            ra_um: config.surface.ra_1_um,
            dim: config.surface.dim_1,
            coords,
            start,
            branch,
        };
        (spec, base.map(|_| config))
    }

    /// Member `index` with its configuration (`base` with the member's model
    /// and axis values) and its initial state.
    pub fn job(&self, base: &Config, index: u64) -> super::MemberJob {
        let (spec, config) = self.member_and_config(index, Some(base));
        let config = config.expect("invariant: a base was given");
        let start = self.starts.start(spec.start, &config);
        super::MemberJob {
            spec,
            config,
            start,
        }
    }

    /// The handle of the axis in `slot`.
    pub fn axis(&self, slot: usize) -> SweepAxis {
        SweepAxis {
            key: self.axes[slot].key,
            slot,
        }
    }

    /// The handle of the axis sweeping `key`, if any.
    pub fn find(&self, key: &Key) -> Option<SweepAxis> {
        self.axes
            .iter()
            .position(|a| a.key == key)
            .map(|slot| self.axis(slot))
    }

    /// The values of `axis`.
    pub fn values(&self, axis: SweepAxis) -> &[f64] {
        &self.axes[axis.slot].values
    }

    /// Value `position` of `axis` as typed (the number, or the word).
    pub fn value_text(&self, axis: SweepAxis, position: usize) -> String {
        self.axes[axis.slot].text(position)
    }

    /// The text of `value` on `axis`: the word for a word axis.
    pub fn text_of(&self, axis: SweepAxis, value: f64) -> String {
        let a = &self.axes[axis.slot];
        match a.words.get(value as usize) {
            Some(word) if a.key.is_word() => word.clone(),
            _ => format!("{value}"),
        }
    }

    /// Where member `index` sits along `axis` (0-based).
    pub fn position(&self, index: u64, axis: SweepAxis) -> usize {
        let (_, point, _, _) = self.split(index);
        self.point_positions(point)[axis.slot]
    }

    /// Which model of `models` member `index` runs.
    pub fn model_position(&self, index: u64) -> usize {
        self.split(index).0
    }

    /// How far apart in index two members are whose positions on the axis in
    /// `slot` differ by one (all else equal).
    pub fn stride(&self, slot: usize) -> u64 {
        self.starts_per_point()
            * self.branches.len() as u64
            * self.axes[slot + 1..]
                .iter()
                .map(|a| a.len() as u64)
                .product::<u64>()
    }

    /// The members of continuation step `step` (0-based) along the axis in
    /// `slot`: for the up branch those at position `step`, for the down
    /// branch those at the mirrored position, in index order.
    pub fn continuation_step(&self, slot: usize, step: usize) -> Vec<u64> {
        let n = self.axes[slot].len() as u64;
        let stride = self.stride(slot);
        let starts = self.starts_per_point();
        let outer = self.len() / (n * stride);
        let mut out = Vec::with_capacity((outer * stride) as usize);
        for o in 0..outer {
            for inner in 0..stride {
                let branch = ((inner / starts) % self.branches.len() as u64) as u32;
                let position = match self.branches.direction(branch) {
                    Some(super::starts::Direction::Down) => n - 1 - step as u64,
                    _ => step as u64,
                };
                out.push((o * n + position) * stride + inner);
            }
        }
        out.sort_unstable();
        out
    }

    /// The neighbour member `index` continues from (the one before it in its
    /// branch's direction), None at its branch's first step.
    pub fn continued_from(&self, slot: usize, index: u64) -> Option<u64> {
        let position = self.position(index, self.axis(slot));
        let stride = self.stride(slot);
        match self.branches.direction(self.split(index).2)? {
            super::starts::Direction::Up => (position > 0).then(|| index - stride),
            super::starts::Direction::Down => {
                (position + 1 < self.axes[slot].len()).then(|| index + stride)
            }
        }
    }

    /// The parameter point of member `index` across models and branches
    /// (members with the same value equal in all but their start).
    pub fn point_of(&self, index: u64) -> u64 {
        index / self.starts_per_point()
    }

    /// The axes with more than one value, in grid order.
    pub fn swept_axes(&self) -> Vec<SweepAxis> {
        (0..self.axes.len())
            .filter(|&slot| self.axes[slot].len() > 1)
            .map(|slot| self.axis(slot))
            .collect()
    }

    /// Each axis as `KEY=VALUES`, one per line, then the branches and starts:
    /// the grid as a file records it ([`Grid::from_description`] reads it).
    pub fn describe(&self) -> String {
        let mut lines: Vec<String> = self.axes.iter().map(Axis::describe).collect();
        lines.push(format!("continuation={}", self.branches.describe()));
        lines.push(format!("starts={}", self.starts.describe()));
        if let Some(points) = &self.listed {
            lines.push(format!("points={}", super::points::describe(points)));
        }
        lines.join("\n")
    }

    /// The grid of `models` and a [`Grid::describe`] text.
    pub fn from_description(
        models: Vec<Variant>,
        text: &str,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        let mut axes = Vec::new();
        let mut branches = Branches::One;
        let mut starts = Starts::Equilibrium;
        let mut listed = None;
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            if let Some(rest) = line.strip_prefix("points=") {
                listed = Some(super::points::parse(rest)?);
            } else if let Some(rest) = line.strip_prefix("continuation=") {
                branches = Branches::parse_description(rest)?;
            } else if let Some(rest) = line.strip_prefix("starts=") {
                starts = Starts::parse_description(rest)?;
            } else {
                axes.push(Axis::parse_assignment(line)?);
            }
        }
        match listed {
            Some(points) => Grid::with_points(models, axes, points, starts, base),
            None => Grid::with_starts(models, axes, branches, starts, base),
        }
    }
}

/// The configuration of one member: `base` with the member's model and axis
/// values.
pub fn member_config(grid: &Grid, base: &Config, index: u64) -> Config {
    grid.job(base, index).config
}

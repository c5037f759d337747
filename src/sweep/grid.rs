//! Sweep grids: axes given as inclusive ranges `A:B:STEP` or comma-separated
//! lists, their product as members in a fixed order (model, speed, Ra, D; the
//! last varies fastest), and each member's configuration.

use crate::model::{Config, InvalidParameter, ModelError, Variant};

/// A swept parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepAxis {
    /// Gear 1 speed, rpm (`--speed`).
    Speed,
    /// Roughness Ra of both gears, µm (`--ra`).
    Ra,
    /// Fractal dimension D of both gears (`--dim`).
    Dim,
}

impl SweepAxis {
    /// An axis label with its unit.
    pub fn label(self) -> &'static str {
        match self {
            SweepAxis::Speed => "gear 1 speed (rpm)",
            SweepAxis::Ra => "roughness Ra (µm)",
            SweepAxis::Dim => "fractal dimension D",
        }
    }

    /// The member's value on this axis.
    pub fn value(self, spec: &MemberSpec) -> f64 {
        match self {
            SweepAxis::Speed => spec.speed_rpm,
            SweepAxis::Ra => spec.ra_um,
            SweepAxis::Dim => spec.dim,
        }
    }

    pub fn flag(self) -> &'static str {
        match self {
            SweepAxis::Speed => "--speed",
            SweepAxis::Ra => "--ra",
            SweepAxis::Dim => "--dim",
        }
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

/// Parses one axis: `A:B:STEP`, `A,B,C` or a single number.
pub fn parse_axis(axis: SweepAxis, text: &str) -> Result<Vec<f64>, ModelError> {
    let bad = || ModelError::from(InvalidParameter::new(axis.flag(), text, AXIS_SYNTAX));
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
            return Err(InvalidParameter::new(
                axis.flag(),
                text,
                "at most 10,000,000 values per axis",
            )
            .into());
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

/// One parameter combination of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberSpec {
    /// Position in the grid's order.
    pub index: u64,
    pub model: Variant,
    pub speed_rpm: f64,
    pub ra_um: f64,
    pub dim: f64,
}

/// The product of the swept axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub models: Vec<Variant>,
    pub speeds_rpm: Vec<f64>,
    pub ras_um: Vec<f64>,
    pub dims: Vec<f64>,
}

impl Grid {
    /// Builds a grid; every value is validated against `base` (the ranges of
    /// `Config::validate`), so a bad axis is refused before any work.
    pub fn new(
        models: Vec<Variant>,
        speeds_rpm: Vec<f64>,
        ras_um: Vec<f64>,
        dims: Vec<f64>,
        base: &Config,
    ) -> Result<Grid, ModelError> {
        let grid = Grid {
            models,
            speeds_rpm,
            ras_um,
            dims,
        };
        for &speed in &grid.speeds_rpm {
            let mut c = base.clone();
            c.run.speed_rpm = speed;
            c.validate()?;
        }
        for &ra in &grid.ras_um {
            let mut c = base.clone();
            c.surface.ra_1_um = ra;
            c.surface.ra_2_um = ra;
            c.validate()?;
        }
        for &dim in &grid.dims {
            let mut c = base.clone();
            c.surface.dim_1 = dim;
            c.surface.dim_2 = dim;
            c.validate()?;
        }
        Ok(grid)
    }

    pub fn len(&self) -> u64 {
        (self.models.len() * self.speeds_rpm.len() * self.ras_um.len() * self.dims.len()) as u64
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The member at `index` (model outermost, D innermost).
    pub fn member(&self, index: u64) -> MemberSpec {
        let nd = self.dims.len() as u64;
        let nr = self.ras_um.len() as u64;
        let ns = self.speeds_rpm.len() as u64;
        let d = index % nd;
        let r = (index / nd) % nr;
        let s = (index / (nd * nr)) % ns;
        let m = index / (nd * nr * ns);
        MemberSpec {
            index,
            model: self.models[m as usize],
            speed_rpm: self.speeds_rpm[s as usize],
            ra_um: self.ras_um[r as usize],
            dim: self.dims[d as usize],
        }
    }

    /// The axes with more than one value, in grid order.
    /// The values of `axis`.
    pub fn values(&self, axis: SweepAxis) -> &[f64] {
        match axis {
            SweepAxis::Speed => &self.speeds_rpm,
            SweepAxis::Ra => &self.ras_um,
            SweepAxis::Dim => &self.dims,
        }
    }

    /// Where member `index` sits along `axis` (0-based).
    pub fn position(&self, index: u64, axis: SweepAxis) -> usize {
        let nd = self.dims.len() as u64;
        let nr = self.ras_um.len() as u64;
        let ns = self.speeds_rpm.len() as u64;
        (match axis {
            SweepAxis::Dim => index % nd,
            SweepAxis::Ra => (index / nd) % nr,
            SweepAxis::Speed => (index / (nd * nr)) % ns,
        }) as usize
    }

    /// Which model of `models` member `index` runs.
    pub fn model_position(&self, index: u64) -> usize {
        let per_model = (self.dims.len() * self.ras_um.len() * self.speeds_rpm.len()) as u64;
        (index / per_model) as usize
    }

    pub fn swept_axes(&self) -> Vec<SweepAxis> {
        let mut axes = Vec::new();
        if self.speeds_rpm.len() > 1 {
            axes.push(SweepAxis::Speed);
        }
        if self.ras_um.len() > 1 {
            axes.push(SweepAxis::Ra);
        }
        if self.dims.len() > 1 {
            axes.push(SweepAxis::Dim);
        }
        axes
    }
}

/// The configuration of one member: `base` with the member's model, speed, Ra
/// and D (both gears).
pub fn member_config(base: &Config, member: &MemberSpec) -> Config {
    let mut config = base.clone();
    config.run.model = member.model;
    config.run.speed_rpm = member.speed_rpm;
    config.surface.ra_1_um = member.ra_um;
    config.surface.ra_2_um = member.ra_um;
    config.surface.dim_1 = member.dim;
    config.surface.dim_2 = member.dim;
    config
}

//! Where each member starts: the static equilibrium, an initial-state
//! ensemble per parameter point (`--initial N`, `--initial-grid`), or, along a
//! continuation axis (`--continuation`), the final state of its neighbour.
//! docs/MODEL.md, "Initial states and continuation", gives the box and its
//! reasons.

use crate::model::params::mesh_period_s;
use crate::model::{Config, InvalidParameter, ModelError};

pub use crate::integrate::{Start, R, R_RATE};
use crate::model::rhs::STATE_DIM;

/// Most starts of a sampled ensemble per parameter point (the scrambled Sobol
/// sequence's length).
pub const MAX_SAMPLED_STARTS: u32 = 1 << 16;

/// A coordinate of the state that an initial-state ensemble moves
/// (`--initial-over`), with the half-width of its box (docs/MODEL.md,
/// "Axes, initial states and continuation").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coordinate {
    R,
    RRate,
    X1,
    Y1,
    X2,
    Y2,
    X1Rate,
    Y1Rate,
    X2Rate,
    Y2Rate,
}

/// What an ensemble moves without `--initial-over`: r and r′.
pub const DEFAULT_OVER: [Coordinate; 2] = [Coordinate::R, Coordinate::RRate];

/// An ensemble off the symmetric subspace x2 = −x1, y2 = −y1: r, r′ and
/// gear 1's centre (x1, y1), gear 2's left where the start puts it
/// (docs/MODEL.md, "Off the symmetric subspace").
pub const OFF_SUBSPACE_OVER: [Coordinate; 4] = [
    Coordinate::R,
    Coordinate::RRate,
    Coordinate::X1,
    Coordinate::Y1,
];

impl Coordinate {
    pub const ALL: [Coordinate; 10] = [
        Coordinate::R,
        Coordinate::RRate,
        Coordinate::X1,
        Coordinate::Y1,
        Coordinate::X2,
        Coordinate::Y2,
        Coordinate::X1Rate,
        Coordinate::Y1Rate,
        Coordinate::X2Rate,
        Coordinate::Y2Rate,
    ];

    /// Its name in `--initial-over` and in the record.
    pub fn name(self) -> &'static str {
        match self {
            Coordinate::R => "r",
            Coordinate::RRate => "r_rate",
            Coordinate::X1 => "x1",
            Coordinate::Y1 => "y1",
            Coordinate::X2 => "x2",
            Coordinate::Y2 => "y2",
            Coordinate::X1Rate => "x1_rate",
            Coordinate::Y1Rate => "y1_rate",
            Coordinate::X2Rate => "x2_rate",
            Coordinate::Y2Rate => "y2_rate",
        }
    }

    /// Its index in the state (`model::rhs` order).
    pub fn index(self) -> usize {
        match self {
            Coordinate::R => R,
            Coordinate::RRate => R_RATE,
            Coordinate::X1 => 0,
            Coordinate::Y1 => 1,
            Coordinate::X2 => 2,
            Coordinate::Y2 => 3,
            Coordinate::X1Rate => 6,
            Coordinate::Y1Rate => 7,
            Coordinate::X2Rate => 8,
            Coordinate::Y2Rate => 9,
        }
    }

    /// A rate (µm per mesh period), not a displacement (µm).
    pub fn is_rate(self) -> bool {
        self.index() >= STATE_DIM / 2
    }

    /// The axis label of a basin image.
    pub fn label(self) -> String {
        let what = match self {
            Coordinate::R | Coordinate::RRate => "r".to_string(),
            other => other.name().trim_end_matches("_rate").to_string(),
        };
        if self.is_rate() {
            format!("initial Δ{what}′ (µm per mesh period)")
        } else {
            format!("initial Δ{what} from the static equilibrium (µm)")
        }
    }

    /// Half-width of its box: b0 for r (the whole backlash), the bearing
    /// half-clearance b for a bearing displacement (the centre anywhere in
    /// its clearance), and 2π times that for a rate (an oscillation of that
    /// amplitude at the mesh frequency).
    pub fn half_width(self, config: &Config) -> f64 {
        self.offset(1.0, config)
    }

    /// The offset at `u` ∈ [−1, 1] of the box: u × 2π × length for a rate
    /// (in that order: the r′ of `--initial` is the same bits as before the
    /// other coordinates were added), u × length for a displacement.
    fn offset(self, u: f64, config: &Config) -> f64 {
        let length = match self {
            Coordinate::R | Coordinate::RRate => config.mesh.backlash_half_um,
            _ => config.bearing.clearance_half_um,
        };
        if self.is_rate() {
            u * std::f64::consts::TAU * length
        } else {
            u * length
        }
    }

    /// A comma-separated list of distinct coordinates (`--initial-over`).
    pub fn parse_list(text: &str) -> Result<Vec<Coordinate>, InvalidParameter> {
        let names: Vec<&str> = Coordinate::ALL.iter().map(|c| c.name()).collect();
        let allowed = format!(
            "a comma-separated list of distinct coordinates among {}",
            names.join(", ")
        );
        let mut over = Vec::new();
        for name in text.split(',').map(str::trim) {
            let found = Coordinate::ALL.iter().find(|c| c.name() == name);
            match found {
                Some(c) if !over.contains(c) => over.push(*c),
                _ => return Err(InvalidParameter::new("--initial-over", text, &allowed)),
            }
        }
        Ok(over)
    }

    fn list(over: &[Coordinate]) -> String {
        over.iter().map(|c| c.name()).collect::<Vec<_>>().join(",")
    }
}

/// The initial states of every parameter point.
#[derive(Clone, Debug, PartialEq)]
pub enum Starts {
    /// One start: the static equilibrium.
    Equilibrium,
    /// `count` starts from an Owen-scrambled Sobol set (`seed`) over the box
    /// of the coordinates `over` around the static equilibrium, each within
    /// ±[`Coordinate::half_width`] (r and r′ by default).
    Sampled {
        count: u32,
        seed: u32,
        over: Vec<Coordinate>,
    },
    /// A regular grid of offsets of two coordinates (r and r′ by default):
    /// every `first` (of `over[0]`) with every `second` (of `over[1]`),
    /// `second` fastest.
    Regular {
        first: Vec<f64>,
        second: Vec<f64>,
        over: [Coordinate; 2],
    },
}

impl Starts {
    pub fn len(&self) -> usize {
        match self {
            Starts::Equilibrium => 1,
            Starts::Sampled { count, .. } => *count as usize,
            Starts::Regular { first, second, .. } => first.len() * second.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether a parameter point has more than one start.
    pub fn is_ensemble(&self) -> bool {
        !matches!(self, Starts::Equilibrium)
    }

    /// `--initial N` with `seed`, over r and r′.
    pub fn sampled(count: u64, seed: u32) -> Result<Starts, InvalidParameter> {
        Starts::sampled_over(count, seed, &DEFAULT_OVER)
    }

    /// `--initial N` with `seed` over the coordinates `over`.
    pub fn sampled_over(
        count: u64,
        seed: u32,
        over: &[Coordinate],
    ) -> Result<Starts, InvalidParameter> {
        if count == 0 || count > MAX_SAMPLED_STARTS as u64 {
            return Err(InvalidParameter::new(
                "--initial",
                count,
                format!("1 to {MAX_SAMPLED_STARTS} starts per parameter point"),
            ));
        }
        if over.is_empty() {
            return Err(InvalidParameter::new(
                "--initial-over",
                "",
                "at least one coordinate",
            ));
        }
        Ok(Starts::Sampled {
            count: count as u32,
            seed,
            over: over.to_vec(),
        })
    }

    /// `--initial-grid R0:R1:N,V0:V1:M`: N offsets of r from R0 to R1 (µm)
    /// and M of r′ from V0 to V1 (µm per mesh period), ends included.
    pub fn regular(text: &str) -> Result<Starts, ModelError> {
        Starts::regular_over(text, DEFAULT_OVER)
    }

    /// `--initial-grid A0:A1:N,B0:B1:M` over the coordinates `over`: N
    /// offsets of the first, M of the second, ends included.
    pub fn regular_over(text: &str, over: [Coordinate; 2]) -> Result<Starts, ModelError> {
        let syntax = format!(
            "A0:A1:N,B0:B1:M (offsets of {} and of {} from the static equilibrium, µm or µm per mesh period; N, M >= 1 points, ends included)",
            over[0].name(),
            over[1].name()
        );
        let bad = || ModelError::from(InvalidParameter::new("--initial-grid", text, &syntax));
        let (a, b) = text.split_once(',').ok_or_else(bad)?;
        let side = |part: &str| -> Result<Vec<f64>, ModelError> {
            let fields: Vec<&str> = part.split(':').map(str::trim).collect();
            let [a, b, n] = fields[..] else {
                return Err(bad());
            };
            let (a, b): (f64, f64) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
            let n: usize = n.parse().map_err(|_| bad())?;
            if !a.is_finite()
                || !b.is_finite()
                || b < a
                || n == 0
                || n > 65_536
                || (n == 1 && a != b)
            {
                return Err(bad());
            }
            Ok((0..n)
                .map(|i| {
                    if n == 1 {
                        a
                    } else {
                        a + (b - a) * i as f64 / (n - 1) as f64
                    }
                })
                .collect())
        };
        Ok(Starts::Regular {
            first: side(a)?,
            second: side(b)?,
            over,
        })
    }

    /// The coordinates the starts move.
    pub fn over(&self) -> &[Coordinate] {
        match self {
            Starts::Equilibrium => &[],
            Starts::Sampled { over, .. } => over,
            Starts::Regular { over, .. } => over,
        }
    }

    /// Start `i` of a parameter point whose configuration is `config`.
    pub fn start(&self, i: u32, config: &Config) -> Start {
        let mut offset = [0.0; STATE_DIM];
        match self {
            Starts::Equilibrium => return Start::Equilibrium,
            Starts::Sampled { seed, over, .. } => {
                for (dimension, c) in over.iter().enumerate() {
                    let u = sobol_burley::sample(i, dimension as u32, *seed) as f64;
                    offset[c.index()] = c.offset(2.0 * u - 1.0, config);
                }
            }
            Starts::Regular {
                first,
                second,
                over,
            } => {
                offset[over[0].index()] = first[i as usize / second.len()];
                offset[over[1].index()] = second[i as usize % second.len()];
            }
        }
        Start::Offset(offset)
    }

    /// The starts as the file records them: `equilibrium`, `sobol:N:SEED`,
    /// `grid:A…;B…`, with `@c1,c2,…` after the last two when they move other
    /// coordinates than r and r′.
    pub fn describe(&self) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let over = if self.over() == DEFAULT_OVER {
            String::new()
        } else {
            format!("@{}", Coordinate::list(self.over()))
        };
        match self {
            Starts::Equilibrium => "equilibrium".to_string(),
            Starts::Sampled { count, seed, .. } => format!("sobol:{count}:{seed}{over}"),
            Starts::Regular { first, second, .. } => {
                format!("grid:{};{}{over}", list(first), list(second))
            }
        }
    }

    /// A [`Starts::describe`] text.
    pub fn parse_description(text: &str) -> Result<Starts, ModelError> {
        let bad = || {
            ModelError::from(InvalidParameter::new(
                "starts",
                text,
                "a recorded start set",
            ))
        };
        let numbers = |s: &str| -> Result<Vec<f64>, ModelError> {
            s.split(',').map(|x| x.parse().map_err(|_| bad())).collect()
        };
        if text == "equilibrium" {
            return Ok(Starts::Equilibrium);
        }
        let (body, over) = match text.split_once('@') {
            Some((body, over)) => (body, Coordinate::parse_list(over).map_err(|_| bad())?),
            None => (text, DEFAULT_OVER.to_vec()),
        };
        if let Some(rest) = body.strip_prefix("sobol:") {
            let (count, seed) = rest.split_once(':').ok_or_else(bad)?;
            return Ok(Starts::Sampled {
                count: count.parse().map_err(|_| bad())?,
                seed: seed.parse().map_err(|_| bad())?,
                over,
            });
        }
        if let Some(rest) = body.strip_prefix("grid:") {
            let (a, b) = rest.split_once(';').ok_or_else(bad)?;
            let [c0, c1] = over[..] else {
                return Err(bad());
            };
            return Ok(Starts::Regular {
                first: numbers(a)?,
                second: numbers(b)?,
                over: [c0, c1],
            });
        }
        Err(bad())
    }
}

/// Which way a continuation branch walks its axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// In ascending position along the axis.
    Up,
    /// In descending position.
    Down,
}

impl Direction {
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// The continuation branches of a grid: none, or up, down or both along the
/// axis in `slot`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branches {
    /// Every member starts from its own start.
    One,
    /// Along the axis in `slot`, each member starts from the final state of
    /// its neighbour before it in each direction.
    Along { slot: usize, up: bool, down: bool },
}

impl Branches {
    /// `up`, `down` or `both` along the axis in `slot`.
    pub fn along(slot: usize, text: &str) -> Result<Branches, InvalidParameter> {
        let (up, down) = match text {
            "up" => (true, false),
            "down" => (false, true),
            "both" => (true, true),
            _ => {
                return Err(InvalidParameter::new(
                    "--continuation",
                    text,
                    "up, down or both",
                ))
            }
        };
        Ok(Branches::Along { slot, up, down })
    }

    /// Branches per parameter point.
    pub fn len(&self) -> usize {
        match *self {
            Branches::One => 1,
            Branches::Along { up, down, .. } => up as usize + down as usize,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The direction of branch `b` (None without continuation).
    pub fn direction(&self, b: u32) -> Option<Direction> {
        match *self {
            Branches::One => None,
            Branches::Along { up, .. } => Some(if up && b == 0 {
                Direction::Up
            } else {
                Direction::Down
            }),
        }
    }

    /// The continuation axis' slot.
    pub fn slot(&self) -> Option<usize> {
        match *self {
            Branches::One => None,
            Branches::Along { slot, .. } => Some(slot),
        }
    }

    pub fn describe(&self) -> String {
        match *self {
            Branches::One => "none".to_string(),
            Branches::Along { slot, up, down } => {
                let which = match (up, down) {
                    (true, true) => "both",
                    (true, false) => "up",
                    _ => "down",
                };
                format!("{which}:{slot}")
            }
        }
    }

    pub fn parse_description(text: &str) -> Result<Branches, ModelError> {
        if text == "none" {
            return Ok(Branches::One);
        }
        let bad = || {
            ModelError::from(InvalidParameter::new(
                "continuation",
                text,
                "a recorded continuation",
            ))
        };
        let (which, slot) = text.split_once(':').ok_or_else(bad)?;
        let slot: usize = slot.parse().map_err(|_| bad())?;
        Ok(Branches::along(slot, which)?)
    }
}

/// A neighbour's final state carried to the next value of a continuation
/// axis: the displacements as they are, the rates (µm per mesh period)
/// rescaled by the ratio of mesh periods so the physical velocities (µm/s)
/// carry over when the axis changes the speed; then moved by `to`'s
/// `[start]` offsets, as every start is. The asymmetry is renewed at each
/// step: a neighbour whose common mode decayed to exactly zero would
/// otherwise put the rest of the branch back on the symmetric subspace for
/// good (docs/MODEL.md, "Off the symmetric subspace").
pub fn carried(final_state: [f64; STATE_DIM], from: &Config, to: &Config) -> Start {
    let ratio = mesh_period_s(to) / mesh_period_s(from);
    let mut s = final_state;
    for v in &mut s[STATE_DIM / 2..] {
        *v *= ratio;
    }
    crate::integrate::moved_by(&mut s, &to.start.offsets());
    Start::State(s)
}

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

/// The initial states of every parameter point.
#[derive(Clone, Debug, PartialEq)]
pub enum Starts {
    /// One start: the static equilibrium.
    Equilibrium,
    /// `count` starts from an Owen-scrambled Sobol set (`seed`) over the box
    /// Δr ∈ [−b0, b0], Δr′ ∈ [−2π b0, 2π b0] per mesh period around the
    /// static equilibrium.
    Sampled { count: u32, seed: u32 },
    /// A regular grid of offsets: every Δr (µm) with every Δr′ (µm per mesh
    /// period), Δr′ fastest.
    Regular { r_um: Vec<f64>, rate: Vec<f64> },
}

impl Starts {
    pub fn len(&self) -> usize {
        match self {
            Starts::Equilibrium => 1,
            Starts::Sampled { count, .. } => *count as usize,
            Starts::Regular { r_um, rate } => r_um.len() * rate.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether a parameter point has more than one start.
    pub fn is_ensemble(&self) -> bool {
        !matches!(self, Starts::Equilibrium)
    }

    /// `--initial N` with `seed`.
    pub fn sampled(count: u64, seed: u32) -> Result<Starts, InvalidParameter> {
        if count == 0 || count > MAX_SAMPLED_STARTS as u64 {
            return Err(InvalidParameter::new(
                "--initial",
                count,
                format!("1 to {MAX_SAMPLED_STARTS} starts per parameter point"),
            ));
        }
        Ok(Starts::Sampled {
            count: count as u32,
            seed,
        })
    }

    /// `--initial-grid R0:R1:N,V0:V1:M`: N offsets of r from R0 to R1 (µm)
    /// and M of r′ from V0 to V1 (µm per mesh period), ends included.
    pub fn regular(text: &str) -> Result<Starts, ModelError> {
        let syntax = "R0:R1:N,V0:V1:M (offsets of r in µm and of r′ in µm per mesh period from the static equilibrium; N, M >= 1 points, ends included)";
        let bad = || ModelError::from(InvalidParameter::new("--initial-grid", text, syntax));
        let (r, v) = text.split_once(',').ok_or_else(bad)?;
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
            r_um: side(r)?,
            rate: side(v)?,
        })
    }

    /// Start `i` of a parameter point whose configuration is `config`.
    pub fn start(&self, i: u32, config: &Config) -> Start {
        match self {
            Starts::Equilibrium => Start::Equilibrium,
            Starts::Sampled { seed, .. } => {
                let b0 = config.mesh.backlash_half_um;
                let u = sobol_burley::sample(i, 0, *seed) as f64;
                let v = sobol_burley::sample(i, 1, *seed) as f64;
                Start::Offset {
                    r_um: (2.0 * u - 1.0) * b0,
                    rate: (2.0 * v - 1.0) * std::f64::consts::TAU * b0,
                }
            }
            Starts::Regular { r_um, rate } => Start::Offset {
                r_um: r_um[i as usize / rate.len()],
                rate: rate[i as usize % rate.len()],
            },
        }
    }

    /// The starts as the file records them.
    pub fn describe(&self) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        match self {
            Starts::Equilibrium => "equilibrium".to_string(),
            Starts::Sampled { count, seed } => format!("sobol:{count}:{seed}"),
            Starts::Regular { r_um, rate } => format!("grid:{};{}", list(r_um), list(rate)),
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
        if let Some(rest) = text.strip_prefix("sobol:") {
            let (count, seed) = rest.split_once(':').ok_or_else(bad)?;
            return Ok(Starts::Sampled {
                count: count.parse().map_err(|_| bad())?,
                seed: seed.parse().map_err(|_| bad())?,
            });
        }
        if let Some(rest) = text.strip_prefix("grid:") {
            let (r, v) = rest.split_once(';').ok_or_else(bad)?;
            return Ok(Starts::Regular {
                r_um: numbers(r)?,
                rate: numbers(v)?,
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
/// carry over when the axis changes the speed.
pub fn carried(final_state: [f64; STATE_DIM], from: &Config, to: &Config) -> Start {
    let ratio = mesh_period_s(to) / mesh_period_s(from);
    let mut s = final_state;
    for v in &mut s[STATE_DIM / 2..] {
        *v *= ratio;
    }
    Start::State(s)
}

//! Which reading of the paper and which of the values it leaves out reproduce
//! its Fig. 4 statements: a search over the readings (discrete: word keys,
//! docs/MODEL.md "Readings") × values (continuous, each within a stated,
//! physically defensible range), each candidate scored by the statements
//! table from a whole Fig. 4 sweep of the three models.
//!
//! **Fit and held out.** The statements are split before any run
//! ([`FIT_SET`]): the fit set holds the traditional and compared models'
//! landmarks and the relations between those two; everything else the
//! Fig. 4 sweep measures (the improved model's landmarks, the effects of
//! friction, conclusion 2) is held out: it never enters the loss the search
//! minimises and is reported beside it, so a good held-out score is a
//! prediction and a good fit-set score is only a fit.
//!
//! **Loss.** Per statement: 0 reproduced, ½ the same trend, 1 not reproduced
//! ([`penalty`]); a candidate's loss is the sum over a set.
//!
//! **Search.** For every combination of readings, Nelder–Mead
//! (`argmin::solver::neldermead`) over the continuous values scaled to
//! [0, 1], from a simplex around the documented defaults, a fixed number of
//! iterations; points outside the box are clamped onto it.

use serde::{Deserialize, Serialize};

use super::observe::{claims, Evidence, Fig4Sweep, SweepRow};
use super::score::{Claim, PaperError, Verdict};
use super::statements::{statements_of, Source, FIG4_FIRST_SPEED_RPM};
use crate::model::{Config, InvalidParameter, ModelError, Variant};
use crate::sweep::keys::{self, Setter};
use crate::sweep::{Axis, Grid, SweepOptions};

/// The statements the search fits; every other Fig. 4 statement is held out.
pub const FIT_SET: &[&str] = &[
    "fig4.onset.traditional",
    "fig4.onset.compared",
    "fig4.onset.compared_before_traditional",
    "fig4.full_surface.compared",
    "fig4.surface_share.traditional.2000",
    "fig4.surface_share.traditional.2520",
    "fig4.full_surface.traditional_never",
    "fig4.first_back.traditional",
    "fig4.first_back.compared",
    "fig4.first_back.earlier_with_dynamic_geometry",
    "fig4.high_window.traditional",
    "fig4.high_window.compared",
    "fig4.dte.dynamic_geometry_raises",
];

/// Whether statement `id` is in the fit set.
pub fn is_fit(id: &str) -> bool {
    FIT_SET.contains(&id)
}

/// A statement's share of the loss.
pub fn penalty(verdict: Verdict) -> f64 {
    match verdict {
        Verdict::Reproduced => 0.0,
        Verdict::SameTrend => 0.5,
        Verdict::NotReproduced => 1.0,
    }
}

/// (fit loss, held-out loss) of `claims`.
pub fn losses(claims: &[Claim]) -> (f64, f64) {
    claims.iter().fold((0.0, 0.0), |(fit, held), c| {
        if is_fit(&c.id) {
            (fit + penalty(c.verdict), held)
        } else {
            (fit, held + penalty(c.verdict))
        }
    })
}

/// A continuous value the search moves, within `lo..=hi`.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub key: &'static keys::Key,
    pub lo: f64,
    pub hi: f64,
}

/// The default continuous ranges, with their sources (docs/MODEL.md
/// "Calibration"): A_e 5–40 µm (the paper gives none; gear STE amplitudes
/// of this size class are 5–30 µm, ROSS's test uses 20) and the stiffness
/// wave's amplitude 0.1–0.4 of k_m (single/double contact of a contact ratio
/// of 1.7: 0.2–0.3 is usual; ROSS uses 0.275).
pub const DEFAULT_RANGES: &[(&str, f64, f64)] = &[
    ("mesh.ste_amplitude_um", 5.0, 40.0),
    ("mesh.stiffness_amplitude", 0.1, 0.4),
];

/// The default readings searched: Eq. 22's bearing-damping gate.
pub const DEFAULT_READINGS: &[&str] = &["bearing.damping_gate=displacement,velocity,always"];

impl Range {
    /// `KEY=LO:HI`.
    pub fn parse(text: &str) -> Result<Range, ModelError> {
        let bad = |why: &str| ModelError::from(InvalidParameter::refused("--values", text, why));
        let (name, range) = text
            .split_once('=')
            .ok_or_else(|| bad("KEY=LO:HI, KEY a real-valued key of `gearsweep config`"))?;
        let key = keys::key(name.trim()).map_err(|why| bad(&why))?;
        if !matches!(key.setter, Setter::Real(_)) {
            return Err(bad("the key must take real numbers"));
        }
        let (lo, hi) = range.split_once(':').ok_or_else(|| bad("LO:HI"))?;
        let (lo, hi): (f64, f64) = (
            lo.trim().parse().map_err(|_| bad("LO:HI, numbers"))?,
            hi.trim().parse().map_err(|_| bad("LO:HI, numbers"))?,
        );
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(bad("LO < HI, finite"));
        }
        Ok(Range { key, lo, hi })
    }

    fn at(&self, unit: f64) -> f64 {
        self.lo + (self.hi - self.lo) * unit.clamp(0.0, 1.0)
    }

    fn unit_of(&self, value: f64) -> f64 {
        ((value - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
    }
}

/// One configuration the search scores: readings and values over a base.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// (key, word) per searched reading.
    pub readings: Vec<(String, String)>,
    /// (key, value) per searched range.
    pub values: Vec<(String, f64)>,
}

impl Candidate {
    /// `base` with this candidate's readings and values, validated.
    pub fn config(&self, base: &Config) -> Result<Config, ModelError> {
        let mut config = base.clone();
        for (key, word) in &self.readings {
            Axis::parse_assignment(&format!("{key}={word}"))?.apply(&mut config, 0)?;
        }
        for (key, value) in &self.values {
            Axis::parse_assignment(&format!("{key}={value:?}"))?.apply(&mut config, 0)?;
        }
        config.validate()?;
        Ok(config)
    }

    /// "bearing.damping_gate=always, mesh.ste_amplitude_um=12.5"; "defaults"
    /// for the base itself.
    pub fn label(&self) -> String {
        if self.readings.is_empty() && self.values.is_empty() {
            return "defaults".to_string();
        }
        self.readings
            .iter()
            .map(|(k, w)| format!("{k}={w}"))
            .chain(self.values.iter().map(|(k, v)| format!("{k}={v:.4}")))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The candidate as a `[section]` TOML fragment over `base`.
    pub fn toml(&self, base: &Config) -> Result<String, ModelError> {
        Ok(self.config(base)?.to_toml())
    }
}

/// The search space: every combination of `readings` (word axes) with the
/// `ranges`.
#[derive(Clone, Debug, PartialEq)]
pub struct Space {
    pub readings: Vec<Axis>,
    pub ranges: Vec<Range>,
}

impl Space {
    pub fn new(readings: &[String], ranges: &[String]) -> Result<Space, ModelError> {
        let readings = readings
            .iter()
            .map(|r| {
                let axis = Axis::parse_assignment(r)?;
                if axis.key.is_word() {
                    Ok(axis)
                } else {
                    Err(InvalidParameter::refused(
                        "--readings",
                        r,
                        "a reading is a word key (docs/MODEL.md, Readings); numbers go to --values",
                    )
                    .into())
                }
            })
            .collect::<Result<_, ModelError>>()?;
        let ranges = ranges
            .iter()
            .map(|r| Range::parse(r))
            .collect::<Result<_, _>>()?;
        Ok(Space { readings, ranges })
    }

    /// The defaults: [`DEFAULT_READINGS`] × [`DEFAULT_RANGES`].
    pub fn defaults() -> Space {
        let ranges: Vec<String> = DEFAULT_RANGES
            .iter()
            .map(|(k, lo, hi)| format!("{k}={lo}:{hi}"))
            .collect();
        let readings: Vec<String> = DEFAULT_READINGS.iter().map(|r| r.to_string()).collect();
        Space::new(&readings, &ranges).expect("invariant: the default space is valid")
    }

    /// Every combination of readings, as (key, word) lists.
    pub fn reading_combinations(&self) -> Vec<Vec<(String, String)>> {
        let mut out = vec![Vec::new()];
        for axis in &self.readings {
            out = out
                .into_iter()
                .flat_map(|prefix| {
                    axis.words.iter().map(move |w| {
                        let mut next = prefix.clone();
                        next.push((axis.key.name.to_string(), w.clone()));
                        next
                    })
                })
                .collect();
        }
        out
    }

    /// The candidate at `unit` (one coordinate in [0, 1] per range).
    pub fn candidate(&self, readings: &[(String, String)], unit: &[f64]) -> Candidate {
        Candidate {
            readings: readings.to_vec(),
            values: self
                .ranges
                .iter()
                .zip(unit)
                .map(|(r, &u)| (r.key.name.to_string(), round6(r.at(u))))
                .collect(),
        }
    }

    /// The unit coordinates of `base`'s own values (the search's start).
    pub fn start(&self, base: &Config) -> Vec<f64> {
        let table: toml::Table = base.to_toml().parse().expect("invariant: valid TOML");
        self.ranges
            .iter()
            .map(|r| {
                let (section, field) = r.key.name.split_once('.').unwrap_or(("", ""));
                let value = table
                    .get(section)
                    .and_then(|s| s.get(field))
                    .and_then(toml::Value::as_float)
                    .unwrap_or(0.5 * (r.lo + r.hi));
                r.unit_of(value)
            })
            .collect()
    }
}

/// Six significant digits: candidates that differ below them are one.
fn round6(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let scale = 10f64.powi(5 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// How the Fig. 4 sweep of a candidate is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig4Plan {
    pub speed_step_rpm: f64,
    pub speed_max_rpm: f64,
}

/// The Fig. 4 sweep of `config`: the three models along speed, with the
/// Lyapunov shadow (chaos is decided by the LLE), 100 Poincaré points.
pub fn fig4_sweep(config: &Config, plan: Fig4Plan) -> Result<crate::sweep::Sweep, ModelError> {
    let speeds = crate::sweep::grid::parse_numbers(
        "--speed-step",
        &format!(
            "{FIG4_FIRST_SPEED_RPM}:{}:{}",
            plan.speed_max_rpm, plan.speed_step_rpm
        ),
    )?;
    let grid = Grid::along_speed(
        vec![Variant::Traditional, Variant::Compared, Variant::Improved],
        speeds,
        config,
    )?;
    let options = SweepOptions {
        lyapunov: true,
        ..SweepOptions::default()
    };
    Ok(crate::sweep::Sweep::new(grid, config.clone(), &options)?)
}

/// A scored candidate (a line of the search's evaluations.jsonl).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub candidate: Candidate,
    pub fit_loss: f64,
    pub held_loss: f64,
    /// Per statement of the Fig. 4 sweep: (id, verdict, in the fit set).
    pub verdicts: Vec<(String, Verdict, bool)>,
    /// Wall time of its sweep, s.
    pub seconds: f64,
}

/// The claims of a Fig. 4 sweep's rows.
pub fn fig4_claims(
    rows: &[SweepRow],
    plan: Fig4Plan,
    config: &Config,
) -> Result<Vec<Claim>, PaperError> {
    claims(&Evidence::Fig4(Fig4Sweep {
        rows,
        speed_step_rpm: plan.speed_step_rpm,
        chaos_lle_per_cycle: config.analysis.chaos_lle_per_cycle,
    }))
}

impl Evaluation {
    pub fn new(candidate: Candidate, claims: &[Claim], seconds: f64) -> Evaluation {
        let (fit_loss, held_loss) = losses(claims);
        Evaluation {
            candidate,
            fit_loss,
            held_loss,
            verdicts: claims
                .iter()
                .map(|c| (c.id.clone(), c.verdict, is_fit(&c.id)))
                .collect(),
            seconds,
        }
    }
}

/// Statements of the Fig. 4 sweep: how many are fitted and held out.
pub fn split_sizes() -> (usize, usize) {
    let all: Vec<&str> = statements_of(Source::Fig4).map(|s| s.id).collect();
    let fit = all.iter().filter(|id| is_fit(id)).count();
    (fit, all.len() - fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_set_is_part_of_the_fig4_statements_and_leaves_some_out() {
        let fig4: Vec<&str> = statements_of(Source::Fig4).map(|s| s.id).collect();
        for id in FIT_SET {
            assert!(fig4.contains(id), "{id} is not a Fig. 4 statement");
        }
        let (fit, held) = split_sizes();
        assert_eq!(fit, FIT_SET.len());
        assert!(held >= 5, "{held} held out");
    }

    #[test]
    fn candidates_apply_their_readings_and_values_and_combinations_multiply() {
        let space = Space::new(
            &[
                "bearing.damping_gate=displacement,always".to_string(),
                "friction.gate=literal,contact".to_string(),
            ],
            &["mesh.ste_amplitude_um=10:30".to_string()],
        )
        .expect("space");
        let combinations = space.reading_combinations();
        assert_eq!(combinations.len(), 4);
        let candidate = space.candidate(&combinations[3], &[0.25]);
        let config = candidate.config(&Config::default()).expect("config");
        assert_eq!(config.mesh.ste_amplitude_um, 15.0);
        assert_eq!(
            config.bearing.damping_gate,
            crate::model::backlash::BearingDampingGate::Always
        );
        assert_eq!(
            config.friction.gate,
            crate::model::friction::FrictionGate::Contact
        );
        assert_eq!(space.start(&Config::default()), vec![0.5]);
        assert!(Space::new(&["mesh.ste_amplitude_um=1,2".to_string()], &[]).is_err());
        assert!(Range::parse("mesh.stiffness_wave=0:1").is_err());
        assert!(Range::parse("mesh.ste_amplitude_um=30:10").is_err());
    }
}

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

pub use super::fig4plan::{fig4_sweep, fig4_sweep_of, Fig4Plan, RowsByStart};
use super::observe::{claims, Evidence, Fig4Sweep, SweepRow};
use super::score::{Claim, PaperError, Verdict};
use super::statements::Source;
use crate::model::{Config, InvalidParameter, ModelError};
use crate::sweep::keys::{self, Setter};
use crate::sweep::Axis;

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

/// The Figs. 5–7 statements a search fits now that every candidate also
/// runs the single trajectories (issue 25): the traditional and compared
/// models at 8000 rpm and the fractal-dimension study of Fig. 6, as the
/// Fig. 4 fit set holds the traditional and compared landmarks. Held out:
/// friction at 8000 rpm (Fig. 5's improved model), the roughness study of
/// Fig. 7 and conclusion 3.
pub const SINGLES_FIT_SET: &[&str] = &[
    "fig5.traditional_quasi_periodic",
    "fig5.compared_more_dispersed",
    "fig5.traditional_alpha_constant",
    "fig6.dte_amplitude",
    "fig6.alpha_amplitude",
    "fig6.poincare_disperse",
];

/// Whether statement `id` is in the search's fit set, Figs. 4–7.
pub fn is_fit_any(id: &str) -> bool {
    is_fit(id) || SINGLES_FIT_SET.contains(&id)
}

/// The fit / held-out split of a search over Figs. 4–7, declared before its
/// first candidate as the first line of its evaluations.jsonl.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Split {
    /// Which figures every candidate runs: "4-7".
    pub figures: String,
    pub fit: Vec<String>,
    pub held_out: Vec<String>,
}

/// The first line of a search's evaluations.jsonl.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplitLine {
    pub split: Split,
}

/// The split of every statement of the table into fit and held out.
pub fn split() -> Split {
    let (fit, held_out): (Vec<&str>, Vec<&str>) = super::statements::STATEMENTS
        .iter()
        .map(|s| s.id)
        .partition(|id| is_fit_any(id));
    Split {
        figures: "4-7".to_string(),
        fit: fit.into_iter().map(String::from).collect(),
        held_out: held_out.into_iter().map(String::from).collect(),
    }
}

/// Where statement `id` stands in a search that scored `figures` ("4-7":
/// [`split`]; "4": a search of Fig. 4 alone, before issue 25): "fit",
/// "held out", or "not scored" (Figs. 5–7 and what rests on them, in a
/// search of Fig. 4 alone).
pub fn set_of(id: &str, figures: &str) -> &'static str {
    if figures == "4-7" {
        return if is_fit_any(id) { "fit" } else { "held out" };
    }
    let scored =
        super::statements::statement(id).is_some_and(|s| s.measure.source() == Source::Fig4);
    match (is_fit(id), scored) {
        (true, _) => "fit",
        (false, true) => "held out",
        (false, false) => "not scored",
    }
}

/// Which figures the search that wrote a FITTED configuration scored, from
/// its header (`calibrate`'s best.toml): "4-7", or "4" for a header of
/// Fig. 4 alone.
pub fn figures_of_header(header: &str) -> &'static str {
    let first = header.lines().next().unwrap_or("");
    if first.contains("Figs. 4-7 statements") {
        "4-7"
    } else {
        "4"
    }
}

/// A statement's share of the loss.
pub fn penalty(verdict: Verdict) -> f64 {
    match verdict {
        Verdict::Reproduced => 0.0,
        Verdict::SameTrend => 0.5,
        Verdict::NotReproduced => 1.0,
    }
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

    /// The one-at-a-time screening of the space around `base`: each word of
    /// each reading that differs from `base`'s alone, then each range's two
    /// ends alone (the defaults themselves are scored apart).
    pub fn screen(&self, base: &Config) -> Result<Vec<Candidate>, ModelError> {
        let base_toml = base.to_toml();
        let mut out = Vec::new();
        for axis in &self.readings {
            for word in &axis.words {
                let candidate = Candidate {
                    readings: vec![(axis.key.name.to_string(), word.clone())],
                    values: Vec::new(),
                };
                if candidate.config(base)?.to_toml() != base_toml {
                    out.push(candidate);
                }
            }
        }
        for range in &self.ranges {
            for value in [range.lo, range.hi] {
                out.push(Candidate {
                    readings: Vec::new(),
                    values: vec![(range.key.name.to_string(), value)],
                });
            }
        }
        Ok(out)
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

/// One statement over the starts of a candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatementScore {
    pub id: String,
    pub fit: bool,
    /// Our value, per start.
    pub ours: Vec<String>,
    /// Starts whose verdict is reproduced, the same trend, not reproduced.
    pub counts: [u32; 3],
}

impl StatementScore {
    fn starts(&self) -> u32 {
        self.counts.iter().sum()
    }

    /// The statement's share of the loss: the mean penalty over the starts.
    pub fn penalty(&self) -> f64 {
        let [_, same, not] = self.counts;
        (same as f64 * penalty(Verdict::SameTrend) + not as f64 * penalty(Verdict::NotReproduced))
            / self.starts().max(1) as f64
    }

    /// The verdict most starts reach (ties: the better one).
    pub fn modal(&self) -> Verdict {
        let verdicts = [
            Verdict::Reproduced,
            Verdict::SameTrend,
            Verdict::NotReproduced,
        ];
        let best = (0..3).max_by_key(|&i| (self.counts[i], 2 - i)).unwrap_or(2);
        verdicts[best]
    }

    /// Share of the starts that reproduce it.
    pub fn reproduced_share(&self) -> f64 {
        self.counts[0] as f64 / self.starts().max(1) as f64
    }
}

/// A scored candidate (a line of the search's evaluations.jsonl).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub candidate: Candidate,
    /// Sums over the fit set and over the held-out statements of each
    /// statement's mean penalty over the starts.
    pub fit_loss: f64,
    pub held_loss: f64,
    /// Per statement of the Fig. 4 sweep: (id, verdict — the modal one over
    /// the starts —, in the fit set).
    pub verdicts: Vec<(String, Verdict, bool)>,
    /// Per statement, over the starts (absent in logs written before they
    /// were kept).
    #[serde(default)]
    pub statements: Vec<StatementScore>,
    /// Initial states per speed.
    #[serde(default = "one")]
    pub starts: u32,
    /// The plan it was scored with ([`Fig4Plan::label`]; empty in logs
    /// written before it was kept).
    #[serde(default)]
    pub plan: String,
    /// The plan's speed step and highest speed, rpm (0 in logs written
    /// before they were kept).
    #[serde(default)]
    pub speed_step_rpm: f64,
    #[serde(default)]
    pub speed_max_rpm: f64,
    /// Wall time of its sweep and single trajectories, s.
    pub seconds: f64,
    /// Member-steps of its Fig. 4 sweep (`Sweep::total_steps`: RK4 steps
    /// of every member's trajectory; the Lyapunov shadow's steps, on the
    /// recorded cycles, not counted); 0 in logs written
    /// before it was kept. The single trajectories of Figs. 5–7 add 9 CPU
    /// runs, not counted here.
    #[serde(default)]
    pub member_steps: u64,
    /// The figures it was scored on: "4-7" (Fig. 4's sweep and the single
    /// trajectories of Figs. 5–7), "4" in logs written before (empty).
    #[serde(default)]
    pub figures: String,
}

fn one() -> u32 {
    1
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

/// The claims of each start's sweep, in start order.
pub fn fig4_claims_per_start(
    rows: &RowsByStart,
    plan: Fig4Plan,
    config: &Config,
) -> Result<Vec<Vec<Claim>>, PaperError> {
    rows.0
        .values()
        .map(|rows| fig4_claims(rows, plan, config))
        .collect()
}

impl Evaluation {
    /// The evaluation of `candidate` from the claims of each of its starts
    /// and those of its single trajectories (`singles`, Figs. 5–7: one run
    /// each; empty: Fig. 4 only).
    pub fn new(
        candidate: Candidate,
        plan: Fig4Plan,
        (per_start, singles): (&[Vec<Claim>], &[Claim]),
        (seconds, member_steps): (f64, u64),
    ) -> Evaluation {
        // Each Fig. 4 statement over the starts (one counting rule with
        // `paper --starts`), marked by the set it is in.
        let mut statements = super::causes::over_starts(per_start);
        for s in &mut statements {
            s.fit = is_fit(&s.id);
        }
        for claim in singles {
            let mut counts = [0; 3];
            counts[verdict_slot(claim.verdict)] = 1;
            statements.push(StatementScore {
                id: claim.id.clone(),
                fit: is_fit_any(&claim.id),
                ours: vec![claim.ours.clone()],
                counts,
            });
        }
        let loss = |fit: bool| -> f64 {
            statements
                .iter()
                .filter(|s| s.fit == fit)
                .map(StatementScore::penalty)
                .sum()
        };
        Evaluation {
            candidate,
            fit_loss: loss(true),
            held_loss: loss(false),
            verdicts: statements
                .iter()
                .map(|s| (s.id.clone(), s.modal(), s.fit))
                .collect(),
            starts: per_start.len() as u32,
            plan: plan.label(),
            speed_step_rpm: plan.speed_step_rpm,
            speed_max_rpm: plan.speed_max_rpm,
            statements,
            seconds,
            member_steps,
            figures: if singles.is_empty() { "4" } else { "4-7" }.to_string(),
        }
    }

    /// The score of statement `id`.
    pub fn statement(&self, id: &str) -> Option<&StatementScore> {
        self.statements.iter().find(|s| s.id == id)
    }
}

/// The index of `verdict` in [`StatementScore::counts`].
pub fn verdict_slot(verdict: Verdict) -> usize {
    match verdict {
        Verdict::Reproduced => 0,
        Verdict::SameTrend => 1,
        Verdict::NotReproduced => 2,
    }
}

/// Statements a search scores (Figs. 4–7, [`split`]): how many are fitted
/// and held out.
pub fn split_sizes() -> (usize, usize) {
    let s = split();
    (s.fit.len(), s.held_out.len())
}

/// "✓", "~" or "✗" for reproduced, the same trend, not reproduced.
pub fn verdict_mark(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Reproduced => "✓",
        Verdict::SameTrend => "~",
        Verdict::NotReproduced => "✗",
    }
}

/// One cell of a statement under a candidate: with one start the verdict
/// mark and our value (when short enough for a table), with several the
/// share of starts that reproduce it and the modal verdict.
fn cell(score: Option<&StatementScore>) -> String {
    let Some(score) = score else {
        return "–".to_string();
    };
    if score.starts() > 1 {
        return format!(
            "{}/{} {}",
            score.counts[0],
            score.starts(),
            verdict_mark(score.modal())
        );
    }
    let ours = score.ours.first().map(String::as_str).unwrap_or("");
    if ours.chars().count() <= 24 {
        format!("{} {}", verdict_mark(score.modal()), ours.replace('|', "/"))
    } else {
        verdict_mark(score.modal()).to_string()
    }
}

/// A Markdown table of the statements (rows; "–" where an evaluation did
/// not score one: logs of Fig. 4 alone) under each of
/// `columns` (a heading and its evaluation): the losses first, then per
/// statement its set and each candidate's cell ([`cell`]).
pub fn statements_table(columns: &[(String, &Evaluation)]) -> String {
    let mut s = String::from("| statement | set |");
    for (heading, _) in columns {
        s.push_str(&format!(" {} |", heading.replace('|', "/")));
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(columns.len()));
    s.push_str("\n| **fit loss / held-out loss** | |");
    for (_, e) in columns {
        s.push_str(&format!(" {:.2} / {:.2} |", e.fit_loss, e.held_loss));
    }
    for statement in super::statements::STATEMENTS {
        let figures = columns.first().map_or("4-7", |(_, e)| e.figures.as_str());
        s.push_str(&format!(
            "\n| {} | {} |",
            statement.id,
            set_of(statement.id, if figures == "4-7" { "4-7" } else { "4" })
        ));
        for (_, e) in columns {
            s.push_str(&format!(" {} |", cell(e.statement(statement.id))));
        }
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::super::statements::statements_of;
    use super::*;

    #[test]
    fn the_fit_set_is_part_of_the_fig4_statements_and_leaves_some_out() {
        let fig4: Vec<&str> = statements_of(Source::Fig4).map(|s| s.id).collect();
        for id in FIT_SET {
            assert!(fig4.contains(id), "{id} is not a Fig. 4 statement");
        }
        let (fit, held) = split_sizes();
        assert_eq!(fit, FIT_SET.len() + SINGLES_FIT_SET.len());
        assert!(held >= 5, "{held} held out");
    }

    #[test]
    fn the_split_covers_every_statement_once_and_holds_out_friction_and_fig7() {
        let split = split();
        let all: Vec<&str> = super::super::statements::STATEMENTS
            .iter()
            .map(|s| s.id)
            .collect();
        assert_eq!(split.fit.len() + split.held_out.len(), all.len());
        for id in SINGLES_FIT_SET {
            assert!(split.fit.iter().any(|f| f == id), "{id}");
        }
        for id in [
            "fig5.improved_multi_period",
            "fig7.lle",
            "conclusion3.roughness_matters_more",
            "fig4.onset.improved",
        ] {
            assert!(split.held_out.iter().any(|h| h == id), "{id}");
        }
        // Each Figs. 5–7 statement the search fits is a statement of those figures.
        for id in SINGLES_FIT_SET {
            let source = super::super::statements::statement(id).map(|s| s.measure.source());
            assert!(matches!(source, Some(Source::Fig5 | Source::Fig6)), "{id}");
        }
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

    #[test]
    fn a_statement_over_starts_scores_its_mean_penalty_and_modal_verdict() {
        let score = StatementScore {
            id: "fig4.onset.traditional".into(),
            fit: true,
            ours: vec!["2080 rpm".into(); 4],
            counts: [1, 1, 2],
        };
        assert_eq!(score.penalty(), (0.5 + 2.0) / 4.0);
        assert_eq!(score.modal(), Verdict::NotReproduced);
        assert_eq!(score.reproduced_share(), 0.25);
        let tie = StatementScore {
            counts: [2, 0, 2],
            ..score.clone()
        };
        assert_eq!(
            tie.modal(),
            Verdict::Reproduced,
            "ties go to the better verdict"
        );
    }

    #[test]
    fn screening_changes_one_thing_at_a_time_and_skips_the_base_itself() {
        let space = Space::new(
            &["bearing.damping_gate=displacement,velocity,always".to_string()],
            &["mesh.ste_amplitude_um=5:40".to_string()],
        )
        .expect("space");
        let screened = space.screen(&Config::default()).expect("screen");
        let labels: Vec<String> = screened.iter().map(Candidate::label).collect();
        assert_eq!(
            labels,
            [
                "bearing.damping_gate=velocity",
                "bearing.damping_gate=always",
                "mesh.ste_amplitude_um=5.0000",
                "mesh.ste_amplitude_um=40.0000",
            ]
        );
    }
}

//! REPRODUCTION.md's causes (issue 25, item 4): the runs that give every
//! statement a cause (`gearsweep::paper::causes`) and their section.
//!
//! - **Over initial states** (`--starts N`): Fig. 4 at the run's speed step
//!   and the single runs of Figs. 5–7, from N starts off the symmetric
//!   subspace (Δr, Δr′, Δx1, Δy1 from an Owen-scrambled Sobol set over the
//!   box of `sweep --initial`), each start scored on its own.
//! - **Under a labelled fit** (`--fitted FILE`): the FITTED configuration's
//!   Fig. 4 at the run's step and its Figs. 5–7.
//! - **Friction's leverage over Fig. 4**: the improved model with a constant
//!   μ = 1 (friction is all that tells it from the compared model) beside the
//!   run's compared and traditional rows: the friction statements scored
//!   again; one still not reproduced there is structural.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;

use gearsweep::model::friction::FrictionLaw;
use gearsweep::model::{Config, InvalidParameter, Variant};
use gearsweep::paper::calibrate::{
    fig4_claims_per_start, fig4_sweep_of, figures_of_header, Fig4Plan, RowsByStart,
};
use gearsweep::paper::causes::{cause, changed_values, over_starts, Evidence, FitLabel};
use gearsweep::paper::statements::FIG4_FIRST_SPEED_RPM;
use gearsweep::paper::{claims, Claim, Fig4Sweep, SweepRow, Verdict};
use gearsweep::sweep::starts::{Starts, DEFAULT_OVER, OFF_SUBSPACE_OVER};
use gearsweep::sweep::{Backend, Outcome, Sink};

use super::report::is_conclusion;
use super::singles::claims_5_to_7_from;
use crate::cli::{Interrupted, UsageError};
use crate::commands::out::outln;
use crate::commands::progress_bar;

/// The constant μ of the friction experiment: far above the Xu law's
/// (capped at `friction.max_coefficient`, 0.15 by default).
const FRICTION_MU: f64 = 1.0;

/// The statements whose measure is a difference between the improved and
/// the compared model, i.e. friction's effect.
const FRICTION_STATEMENTS: &[&str] = &[
    "fig4.onset.friction_delays",
    "fig4.ldmf.friction_raises",
    "conclusion2.dte_velocity_drops",
    "conclusion2.alpha_rises",
    "conclusion2.friction_suppresses_chaos",
];

/// Friction's effect on the chaos onset: cut off when both models are
/// chaotic from the first speed.
const ONSET_STATEMENT: &str = "fig4.onset.friction_delays";

/// What `gather` asks for.
pub(super) struct CauseSettings<'a> {
    pub base: &'a Config,
    pub speed_step: f64,
    pub speed_max: f64,
    pub starts: u32,
    pub fitted: Option<&'a Path>,
}

/// The evidence beyond the run's own claims.
#[derive(Default)]
pub(super) struct CauseRuns {
    /// Each statement over the starts.
    starts: Vec<gearsweep::paper::causes::StartsEvidence>,
    n_starts: u32,
    fitted: Option<(Vec<Claim>, FitLabel)>,
    /// Statement → the friction experiment's sentence, where even μ = 1
    /// does not reproduce it.
    structural: BTreeMap<String, String>,
    /// Statement → what the friction experiment found where μ = 1 does
    /// reproduce it (the law's friction too weak, not the model).
    notes: BTreeMap<String, String>,
    /// The friction experiment's claims, for the section's text.
    friction: Vec<Claim>,
}

/// The order of the causes in the section's count.
const CLASS_ORDER: [&str; 7] = [
    "reproduced (defaults)",
    "multistable",
    "reproduced under a labelled fit",
    "same trend",
    "not reproduced — definition missing",
    "not reproduced — structural",
    "not reproduced — unexplained",
];

/// Reads `--fitted FILE` before any run: its configuration and its label.
pub(super) fn read_fitted(path: &Path, base: &Config) -> Result<(Config, FitLabel)> {
    let text = gearsweep::output::reader::read_text(path)
        .map_err(|e| UsageError::from(InvalidParameter::refused("--fitted", path.display(), e)))?;
    if !text.starts_with("# FITTED") {
        return Err(UsageError::from(InvalidParameter::refused(
            "--fitted",
            path.display(),
            "not a FITTED configuration: its first line must be `# FITTED …`, as `gearsweep calibrate` writes best.toml",
        ))
        .into());
    }
    let config = crate::cli::load_config(Some(path))?;
    config
        .validate()
        .map_err(|e| UsageError::from(InvalidParameter::refused("--fitted", path.display(), e)))?;
    let mut values = changed_values(&base.to_toml(), &config.to_toml());
    if !gearsweep::paper::table1::departures(&config).is_empty() {
        // Issue 25, item 2: a value off Table 1 is named so wherever the
        // fit is.
        values.push_str(&format!(
            " ({})",
            gearsweep::paper::table1::provenance_label(&config)
        ));
    }
    let label = FitLabel {
        file: path.display().to_string(),
        values,
        figures: figures_of_header(&text),
    };
    Ok((config, label))
}

/// The three models of Fig. 4.
fn all_models() -> Vec<Variant> {
    vec![Variant::Traditional, Variant::Compared, Variant::Improved]
}

/// Rows of a Fig. 4 sweep of `models` of `config` under `plan`, by start.
fn sweep_rows(
    (config, models): (&Config, Vec<Variant>),
    plan: Fig4Plan,
    backend: &mut dyn Backend,
    what: &str,
) -> Result<RowsByStart> {
    let sweep = fig4_sweep_of(config, plan, models)
        .map_err(UsageError::from)?
        .with_stop(crate::commands::stop::token());
    outln!("  {what}: {} members ({})", sweep.grid.len(), plan.label());
    let mut rows = RowsByStart::default();
    let bar = progress_bar(sweep.total_steps());
    let outcome = sweep.run(backend, &mut [&mut rows as &mut dyn Sink], &|n| bar.inc(n));
    bar.finish_and_clear();
    if outcome? == Outcome::Interrupted {
        return Err(Interrupted(format!("interrupted: {what} stopped")).into());
    }
    Ok(rows)
}

/// Every statement from `n` starts off the symmetric subspace.
fn over_initial_states(
    settings: &CauseSettings<'_>,
    backend: &mut dyn Backend,
) -> Result<Vec<gearsweep::paper::causes::StartsEvidence>> {
    let n = settings.starts;
    let plan = Fig4Plan {
        speed_step_rpm: settings.speed_step,
        speed_max_rpm: settings.speed_max,
        starts: n,
        over: &OFF_SUBSPACE_OVER,
    };
    let rows = sweep_rows(
        (settings.base, all_models()),
        plan,
        backend,
        "Fig. 4 over initial states",
    )?;
    let mut per_start = fig4_claims_per_start(&rows, plan, settings.base)?;
    let starts = Starts::sampled_over(n as u64, 1, &OFF_SUBSPACE_OVER).map_err(UsageError::from)?;
    outln!("  Figs. 5–7 from {n} initial states (CPU reference)");
    for (i, claims) in per_start.iter_mut().enumerate() {
        let start_of = |c: &Config| starts.start(i as u32, c);
        claims.extend(claims_5_to_7_from(settings.base, &start_of)?);
    }
    Ok(over_starts(&per_start))
}

/// The friction statements with the improved model at μ = 1 beside the
/// run's other models (`rows`: the run's Fig. 4 rows).
fn friction_experiment(
    settings: &CauseSettings<'_>,
    rows: &[SweepRow],
    backend: &mut dyn Backend,
) -> Result<(Vec<Claim>, bool)> {
    let mut config = settings.base.clone();
    config.friction.law = FrictionLaw::Constant;
    config.friction.coefficient = FRICTION_MU;
    let plan = Fig4Plan {
        speed_step_rpm: settings.speed_step,
        speed_max_rpm: settings.speed_max,
        starts: 1,
        over: &DEFAULT_OVER,
    };
    let improved = sweep_rows(
        (&config, vec![Variant::Improved]),
        plan,
        backend,
        "friction at μ = 1 over Fig. 4 (improved model)",
    )?;
    let mut merged: Vec<SweepRow> = rows
        .iter()
        .filter(|r| r.point.model != Variant::Improved)
        .copied()
        .collect();
    merged.extend(improved.0.into_values().flatten());
    let all = claims(&gearsweep::paper::Evidence::Fig4(Fig4Sweep {
        rows: &merged,
        speed_step_rpm: settings.speed_step,
        chaos_lle_per_cycle: settings.base.analysis.chaos_lle_per_cycle,
    }))?;
    // Both models chaotic from the sweep's first speed: whether friction
    // delays the onset cannot be seen (the onset is cut off by the range).
    let points: Vec<_> = merged.iter().map(|r| r.point).collect();
    let at_first =
        |m| gearsweep::sweep::along::chaos_onset(&points, m) == Some(FIG4_FIRST_SPEED_RPM);
    let censored = at_first(Variant::Improved) && at_first(Variant::Compared);
    Ok((
        all.into_iter()
            .filter(|c| FRICTION_STATEMENTS.contains(&c.id.as_str()))
            .collect(),
        censored,
    ))
}

/// Runs the evidence `settings` asks for; `rows` are the run's Fig. 4 rows.
pub(super) fn gather(
    settings: &CauseSettings<'_>,
    rows: &[SweepRow],
    backend: &mut dyn Backend,
) -> Result<CauseRuns> {
    let mut runs = CauseRuns::default();
    if settings.starts > 0 {
        runs.starts = over_initial_states(settings, backend)?;
        runs.n_starts = settings.starts;
    }
    if let Some(path) = settings.fitted {
        let (config, label) = read_fitted(path, settings.base)?;
        for notice in gearsweep::paper::table1::notices(&config) {
            crate::commands::out::errln!("notice: --fitted {}: {notice}", path.display());
        }
        let plan = Fig4Plan {
            speed_step_rpm: settings.speed_step,
            speed_max_rpm: settings.speed_max,
            starts: 1,
            over: &DEFAULT_OVER,
        };
        let what = format!("Fig. 4 of the FITTED {}", path.display());
        let rows = sweep_rows((&config, all_models()), plan, backend, &what)?;
        let mut fitted: Vec<Claim> = fig4_claims_per_start(&rows, plan, &config)?
            .into_iter()
            .flatten()
            .collect();
        outln!(
            "  Figs. 5–7 of the FITTED {} (CPU reference)",
            path.display()
        );
        fitted.extend(super::singles::claims_5_to_7(&config)?);
        runs.fitted = Some((fitted, label));
    }
    let (friction, censored) = friction_experiment(settings, rows, backend)?;
    runs.friction = friction;
    let times = FRICTION_MU / settings.base.friction.max_coefficient;
    for c in &runs.friction {
        let note = if c.id == ONSET_STATEMENT && censored {
            Some(format!(
                "a constant μ = {FRICTION_MU} gives {}: both models are chaotic from the sweep's first speed, so whether friction delays the onset cannot be seen",
                c.ours
            ))
        } else if c.verdict == Verdict::NotReproduced {
            runs.structural.insert(
                c.id.clone(),
                format!(
                    "friction is all that tells the improved model from the compared one, and with every other value as in this run even a constant μ = {FRICTION_MU} ({times:.1}× the Xu law's cap) gives {}",
                    c.ours
                ),
            );
            None
        } else {
            let so = if c.verdict == Verdict::Reproduced {
                "so the law's friction is too weak for it, not the model"
            } else {
                "more friction moves it the paper's way, but not to the paper's size"
            };
            Some(format!(
                "a constant μ = {FRICTION_MU}, {times:.1}× the Xu law's cap, gives {}: {}; {so}",
                c.ours,
                c.verdict.text()
            ))
        };
        if let Some(note) = note {
            runs.notes.insert(c.id.clone(), note);
        }
    }
    Ok(runs)
}

/// The statement's row label: its number in the report's tables (S1…,
/// conclusions C1…).
fn row_label(claims: &[Claim], i: usize) -> String {
    let n = claims[..=i]
        .iter()
        .filter(|c| is_conclusion(c) == is_conclusion(&claims[i]))
        .count();
    if is_conclusion(&claims[i]) {
        format!("C{n}")
    } else {
        format!("S{n}")
    }
}

/// The section "A cause for every statement", and the causes as JSON.
pub(super) fn section(claims: &[Claim], runs: &CauseRuns) -> (String, serde_json::Value) {
    let mut s = String::from("## A cause for every statement\n\n");
    s.push_str(&format!(
        "Each statement gets one cause, the most economical first (gearsweep::paper::causes): *reproduced (defaults)* by this run; *multistable* when some of the {} initial states off the symmetric subspace (Δr ∈ ±b0, Δr′ ∈ ±2π b0 per mesh period, Δx1, Δy1 ∈ ±b, an Owen-scrambled Sobol set; Fig. 4 at this run's speed step and Figs. 5–7, each start scored on its own) reproduce it; *reproduced under a labelled fit* when the FITTED configuration does{}; *same trend*; and, not reproduced, *definition missing* (the paper does not define the measure), *structural* (an experiment shows no value of the parameter that decides it produces it) or *unexplained*. S1… are the statements of the first table, C1… the conclusions.\n\n",
        if runs.n_starts == 0 {
            "(none run: `--starts 0`)".to_string()
        } else {
            runs.n_starts.to_string()
        },
        match &runs.fitted {
            Some((_, label)) => format!(" (`{}`: {})", label.file, label.values),
            None => " (none given: `--fitted`)".to_string(),
        }
    ));
    s.push_str("| # | statement | this run | over the starts (✓ / ~ / ✗) | under the fit | cause |\n|---|---|---|---|---|---|\n");
    let mut tally: BTreeMap<&'static str, usize> = BTreeMap::new();
    let mut json = Vec::new();
    // The report's order: the statements, then the conclusions.
    let claims: Vec<Claim> = claims
        .iter()
        .filter(|c| !is_conclusion(c))
        .chain(claims.iter().filter(|c| is_conclusion(c)))
        .cloned()
        .collect();
    for (i, c) in claims.iter().enumerate() {
        let starts = runs.starts.iter().find(|s| s.id == c.id);
        let fitted = runs
            .fitted
            .as_ref()
            .and_then(|(f, label)| f.iter().find(|f| f.id == c.id).map(|f| (f, label)));
        let e = Evidence {
            run: c,
            starts,
            fitted,
            structural: runs.structural.get(&c.id).map(String::as_str),
            note: runs.notes.get(&c.id).map(String::as_str),
        };
        let why = cause(&e);
        *tally.entry(why.class()).or_default() += 1;
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            row_label(&claims, i),
            c.statement,
            c.verdict.text(),
            starts.map_or("–".to_string(), |s| format!(
                "{} / {} / {}",
                s.counts[0], s.counts[1], s.counts[2]
            )),
            fitted.map_or("–", |(f, _)| f.verdict.text()),
            why.text()
        ));
        json.push(
            serde_json::json!({ "id": c.id, "cause": why, "starts": starts.map(|s| s.counts) }),
        );
    }
    s.push_str("\nIn all: ");
    let parts: Vec<String> = CLASS_ORDER
        .iter()
        .filter_map(|k| tally.get(k).map(|n| format!("{n} {k}")))
        .collect();
    s.push_str(&parts.join(", "));
    s.push_str(&format!(", of {} statements.\n\n", claims.len()));
    s.push_str(&format!(
        "Friction's leverage over Fig. 4 (the improved model at a constant μ = {FRICTION_MU}, the other models as in this run): {}.\n\n",
        runs.friction
            .iter()
            .map(|c| format!("{} — {} ({})", c.statement, c.ours, c.verdict.text()))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    (s, serde_json::Value::Array(json))
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearsweep::paper::statements::Kind;

    fn claim(id: &str, figure: &str, verdict: Verdict) -> Claim {
        Claim {
            id: id.into(),
            figure: figure.into(),
            kind: Kind::Value,
            statement: format!("statement {id}"),
            paper: String::new(),
            ours: "ours".into(),
            verdict,
            reason: String::new(),
        }
    }

    #[test]
    fn every_statement_gets_one_cause_and_the_count_adds_up() {
        let claims = vec![
            claim("fig4.onset.traditional", "4", Verdict::NotReproduced),
            claim(
                "conclusion2.dte_velocity_drops",
                "conclusion 2",
                Verdict::NotReproduced,
            ),
            claim("fig4.onset.compared", "4", Verdict::Reproduced),
            claim("fig7.lle", "7", Verdict::NotReproduced),
            claim("fig6.dte_amplitude", "6", Verdict::SameTrend),
        ];
        let mut runs = CauseRuns {
            n_starts: 4,
            starts: over_starts(&[vec![claim(
                "fig4.onset.traditional",
                "4",
                Verdict::Reproduced,
            )]]),
            ..CauseRuns::default()
        };
        runs.structural.insert(
            "conclusion2.dte_velocity_drops".into(),
            "μ = 1 raises it".into(),
        );
        let (text, json) = section(&claims, &runs);
        // The statements first, then the conclusions, each numbered.
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("| S") || l.starts_with("| C"))
            .collect();
        assert_eq!(rows.len(), claims.len(), "{text}");
        assert!(
            rows[0].starts_with("| S1 | statement fig4.onset.traditional"),
            "{text}"
        );
        assert!(
            rows[0].ends_with("| multistable: 1 of 1 starts reproduce it |"),
            "{text}"
        );
        assert!(rows[1].ends_with("| reproduced (defaults) |"), "{text}");
        assert!(rows[2].contains("definition missing"), "{text}");
        assert!(rows[3].ends_with("| same trend |"), "{text}");
        assert!(
            rows[4].starts_with("| C1 |") && rows[4].contains("structural: μ = 1 raises it"),
            "{text}"
        );
        assert!(
            text.contains("In all: 1 reproduced (defaults), 1 multistable, 1 same trend, 1 not reproduced — definition missing, 1 not reproduced — structural, of 5 statements."),
            "{text}"
        );
        assert_eq!(json.as_array().map(Vec::len), Some(5));
    }
}

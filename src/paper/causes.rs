//! A cause for every statement (issue 25, item 4): why each of the paper's
//! statements fares as it does, decided by one rule from the evidence a
//! `gearsweep paper` run gathers:
//!
//! - the verdict of the run itself (the defaults, from their start);
//! - the verdicts over an ensemble of initial states off the symmetric
//!   subspace ([`StartsEvidence`]: k of N starts reproduce it);
//! - the verdict under a labelled fit (a FITTED configuration, its values
//!   and the set the statement was in when it was fitted);
//! - an experiment that bounds what any value of a parameter can do
//!   (friction's leverage: [`Structural`]);
//! - the paper's own text, where it does not define what it measures
//!   ([`DEFINITION_MISSING`]).
//!
//! The rule ([`cause`]) takes the most economical explanation first: a
//! statement the defaults reproduce needs none; one that some starts
//! reproduce is multistable before it is a matter of parameters; one a fit
//! reproduces is a matter of the values the fit moved; then the same trend;
//! then what cannot be tested (a missing definition), what no value can do
//! (structural), and what is left (unexplained).

use serde::Serialize;

use super::calibrate::StatementScore;
use super::score::{Claim, Verdict};

/// Statements whose measure the paper does not define, with what is missing.
pub const DEFINITION_MISSING: &[(&str, &str)] = &[(
    "fig7.lle",
    "the LLE's unit and time base are not given (per second and per mesh period both scored)",
)];

/// What a FITTED configuration is, as its report names it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitLabel {
    /// The configuration file.
    pub file: String,
    /// The values it changes against the defaults ("key = value, …").
    pub values: String,
    /// The figures its search scored: "4-7" or "4" (`calibrate::set_of`).
    pub figures: &'static str,
}

/// A statement over the initial states of a `paper --starts N` run.
pub type StartsEvidence = StatementScore;

/// An experiment showing that no value of the model's parameters produces
/// a statement: its sentence.
pub type Structural = String;

/// Why a statement fares as it does.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "cause")]
pub enum Cause {
    /// The defaults reproduce it from their start.
    Reproduced,
    /// k of N starts reproduce it; the defaults' own start does not.
    Multistable { reproduced: u32, starts: u32 },
    /// Reproduced under a labelled fit: the values it moved and the set the
    /// statement was in ("fit", "held out", "not scored").
    UnderFit {
        file: String,
        values: String,
        set: &'static str,
    },
    /// The direction agrees, the value does not.
    SameTrend,
    /// The paper does not define what it measures.
    DefinitionMissing { what: String },
    /// No value of the model's parameters produces it: the experiment.
    Structural { experiment: String },
    /// None of the above, with what an experiment found, if one did.
    Unexplained { note: Option<String> },
}

impl Cause {
    /// The class, as the report's column names it.
    pub fn class(&self) -> &'static str {
        match self {
            Cause::Reproduced => "reproduced (defaults)",
            Cause::Multistable { .. } => "multistable",
            Cause::UnderFit { .. } => "reproduced under a labelled fit",
            Cause::SameTrend => "same trend",
            Cause::DefinitionMissing { .. } => "not reproduced — definition missing",
            Cause::Structural { .. } => "not reproduced — structural",
            Cause::Unexplained { .. } => "not reproduced — unexplained",
        }
    }

    /// The class with its evidence, one sentence.
    pub fn text(&self) -> String {
        match self {
            Cause::Multistable { reproduced, starts } => {
                format!("multistable: {reproduced} of {starts} starts reproduce it")
            }
            Cause::UnderFit { file, values, set } => format!(
                "reproduced under a labelled fit (`{file}`: {values}; {})",
                match *set {
                    "fit" => "in the set it was fitted on",
                    "held out" => "held out of its fit: a prediction",
                    _ => "not scored by its search",
                }
            ),
            Cause::DefinitionMissing { what } => format!("{}: {what}", self.class()),
            Cause::Structural { experiment } => format!("{}: {experiment}", self.class()),
            Cause::Unexplained { note: Some(note) } => format!("{} ({note})", self.class()),
            other => other.class().to_string(),
        }
    }
}

/// The evidence on one statement.
#[derive(Clone, Copy, Debug)]
pub struct Evidence<'a> {
    /// The run's own claim (the defaults, from their start).
    pub run: &'a Claim,
    /// Over the initial states, when the run had them.
    pub starts: Option<&'a StartsEvidence>,
    /// The claim under a FITTED configuration, with its label.
    pub fitted: Option<(&'a Claim, &'a FitLabel)>,
    /// An experiment that shows no value produces it.
    pub structural: Option<&'a str>,
    /// What an experiment found that did not settle it (kept with an
    /// unexplained cause).
    pub note: Option<&'a str>,
}

/// The cause of one statement (the module's rule).
pub fn cause(e: &Evidence<'_>) -> Cause {
    let id = e.run.id.as_str();
    if e.run.verdict == Verdict::Reproduced {
        return Cause::Reproduced;
    }
    if let Some(s) = e.starts {
        if s.counts[0] > 0 {
            return Cause::Multistable {
                reproduced: s.counts[0],
                starts: s.counts.iter().sum(),
            };
        }
    }
    if let Some((claim, label)) = e.fitted {
        if claim.verdict == Verdict::Reproduced {
            return Cause::UnderFit {
                file: label.file.clone(),
                values: label.values.clone(),
                set: super::calibrate::set_of(id, label.figures),
            };
        }
    }
    if e.run.verdict == Verdict::SameTrend {
        return Cause::SameTrend;
    }
    if let Some((_, what)) = DEFINITION_MISSING.iter().find(|(i, _)| *i == id) {
        return Cause::DefinitionMissing {
            what: what.to_string(),
        };
    }
    if let Some(experiment) = e.structural {
        return Cause::Structural {
            experiment: experiment.to_string(),
        };
    }
    Cause::Unexplained {
        note: e.note.map(str::to_string),
    }
}

/// Each statement over the starts: `per_start` holds every start's claims
/// (its Fig. 4 sweep's and its single runs'), in any order; a statement
/// counts in the starts that scored it.
pub fn over_starts(per_start: &[Vec<Claim>]) -> Vec<StartsEvidence> {
    let mut out: Vec<StartsEvidence> = Vec::new();
    for claims in per_start {
        for claim in claims {
            let index = match out.iter().position(|s| s.id == claim.id) {
                Some(i) => i,
                None => {
                    out.push(StatementScore {
                        id: claim.id.clone(),
                        fit: false,
                        ours: Vec::new(),
                        counts: [0; 3],
                    });
                    out.len() - 1
                }
            };
            out[index].ours.push(claim.ours.clone());
            out[index].counts[super::calibrate::verdict_slot(claim.verdict)] += 1;
        }
    }
    out
}

/// The configuration keys whose values differ between two TOML texts of
/// `Config::to_toml` (`base`, then `fitted`): "section.key = value", in
/// the fitted file's order.
pub fn changed_values(base: &str, fitted: &str) -> String {
    let flatten = |text: &str| -> Vec<(String, String)> {
        let mut section = String::new();
        let mut out = Vec::new();
        for line in text.lines().map(str::trim) {
            if line.starts_with('#') || line.is_empty() {
                continue;
            }
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = name.to_string();
            } else if let Some((key, value)) = line.split_once('=') {
                out.push((
                    format!("{section}.{}", key.trim()),
                    value.trim().to_string(),
                ));
            }
        }
        out
    };
    let base = flatten(base);
    flatten(fitted)
        .into_iter()
        .filter(|(k, v)| !base.iter().any(|(bk, bv)| bk == k && bv == v))
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::statements::Kind;

    fn claim(id: &str, verdict: Verdict) -> Claim {
        Claim {
            id: id.into(),
            figure: "4".into(),
            kind: Kind::Value,
            statement: String::new(),
            paper: String::new(),
            ours: String::new(),
            verdict,
            reason: String::new(),
        }
    }

    fn starts(id: &str, counts: [u32; 3]) -> StartsEvidence {
        StatementScore {
            id: id.into(),
            fit: false,
            ours: Vec::new(),
            counts,
        }
    }

    #[test]
    fn the_most_economical_explanation_comes_first() {
        let label = FitLabel {
            file: "f.toml".into(),
            values: "mesh.backlash_half_um = 50.0".into(),
            figures: "4-7",
        };
        let id = "fig4.onset.traditional";
        let not = claim(id, Verdict::NotReproduced);
        let yes = claim(id, Verdict::Reproduced);
        let some = starts(id, [2, 1, 5]);
        let none = starts(id, [0, 1, 7]);
        fn e(run: &Claim) -> Evidence<'_> {
            Evidence {
                run,
                starts: None,
                fitted: None,
                structural: None,
                note: None,
            }
        }
        let (not, yes) = (&not, &yes);
        // Reproduced by the run itself, whatever else says.
        let mut all = e(yes);
        all.starts = Some(&none);
        all.structural = Some("x");
        assert_eq!(cause(&all), Cause::Reproduced);
        // Some starts reproduce it: multistable, before any fit.
        let mut m = e(not);
        m.starts = Some(&some);
        m.fitted = Some((yes, &label));
        assert_eq!(
            cause(&m),
            Cause::Multistable {
                reproduced: 2,
                starts: 8
            }
        );
        // No start does, the fit does: under the fit, in its fit set.
        m.starts = Some(&none);
        let under = cause(&m);
        assert_eq!(
            under,
            Cause::UnderFit {
                file: "f.toml".into(),
                values: "mesh.backlash_half_um = 50.0".into(),
                set: "fit"
            }
        );
        assert!(
            under.text().contains("in the set it was fitted on"),
            "{}",
            under.text()
        );
        // Neither, with an experiment: structural; without: unexplained.
        m.fitted = Some((not, &label));
        assert_eq!(cause(&m), Cause::Unexplained { note: None });
        m.note = Some("μ = 1 does it");
        assert_eq!(
            cause(&m).text(),
            "not reproduced — unexplained (μ = 1 does it)"
        );
        m.structural = Some("μ = 1 changes it by 0.4 %");
        assert_eq!(
            cause(&m).text(),
            "not reproduced — structural: μ = 1 changes it by 0.4 %"
        );
    }

    #[test]
    fn a_missing_definition_and_the_same_trend_are_their_own_classes() {
        let lle = claim("fig7.lle", Verdict::NotReproduced);
        let e = Evidence {
            run: &lle,
            starts: None,
            fitted: None,
            structural: Some("an experiment"),
            note: None,
        };
        assert_eq!(cause(&e).class(), "not reproduced — definition missing");
        let trend = claim("fig6.dte_amplitude", Verdict::SameTrend);
        let e = Evidence { run: &trend, ..e };
        assert_eq!(cause(&e), Cause::SameTrend);
        // Every statement the table names missing a definition is a statement.
        for (id, _) in DEFINITION_MISSING {
            assert!(crate::paper::statement(id).is_some(), "{id}");
        }
    }

    #[test]
    fn over_starts_counts_each_statement_in_the_starts_that_scored_it() {
        let a = "fig4.onset.traditional";
        let b = "fig5.traditional_quasi_periodic";
        let per_start = vec![
            vec![
                claim(a, Verdict::Reproduced),
                claim(b, Verdict::NotReproduced),
            ],
            vec![
                claim(a, Verdict::NotReproduced),
                claim(b, Verdict::SameTrend),
            ],
            vec![claim(a, Verdict::Reproduced)],
        ];
        let over = over_starts(&per_start);
        assert_eq!(over.len(), 2);
        assert_eq!((over[0].id.as_str(), over[0].counts), (a, [2, 0, 1]));
        assert_eq!((over[1].id.as_str(), over[1].counts), (b, [0, 1, 1]));
        assert_eq!(over[0].ours.len(), 3);
    }

    #[test]
    fn changed_values_names_only_what_the_fit_moved() {
        let base =
            "[mesh]\nbacklash_half_um = 25.0\nste_amplitude_um = 20.0\n[gear]\nmass_1_kg = 1.0\n";
        let fitted = "# FITTED\n[mesh]\nbacklash_half_um = 50.0\nste_amplitude_um = 20.0\n[gear]\nmass_1_kg = 1.75\n";
        assert_eq!(
            changed_values(base, fitted),
            "mesh.backlash_half_um = 50.0, gear.mass_1_kg = 1.75"
        );
        assert_eq!(changed_values(base, base), "");
    }
}

//! The one scoring rule: a statement's [`Verdict`] from the paper's value,
//! its tolerance and our measurement, and the [`Claim`] that sets them side
//! by side in the report.

use serde::Serialize;

use super::statements::{ClassPattern, Kind, PaperValue, SameTrend, Statement, Tolerance};
use crate::analysis::classify::ResponseClass;

/// How a statement of the paper fares against ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    SameTrend,
    NotReproduced,
}

impl Verdict {
    /// "reproduced", "same trend", "not reproduced".
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::SameTrend => "same trend",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// One statement of the paper beside ours (a row of the report, an entry of
/// numbers.json).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Claim {
    pub id: String,
    /// "4" … "7", or "conclusion 2".
    pub figure: String,
    /// "value" (a number to match) or "trend" (an ordering or a direction).
    pub kind: Kind,
    pub statement: String,
    pub paper: String,
    pub ours: String,
    pub verdict: Verdict,
    /// Why ours differs ("" when there is nothing to say).
    pub reason: String,
}

/// Our side of a statement, as its measure gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Measured {
    /// One number per number of the paper; `None` where ours has none (no
    /// chaotic member, no back contact).
    Values(Vec<Option<f64>>),
    /// Several readings of the same numbers (the LLE per second and per mesh
    /// period, the paper giving no unit): reproduced when any reading is
    /// within the tolerance; the same trend judged on the first.
    Readings(Vec<Vec<Option<f64>>>),
    Class(ResponseClass),
    /// Whether a relation holds, and whether part of it does (the same trend).
    Relation {
        holds: bool,
        partly: bool,
    },
    /// A relation measured by a gain (> 0 when it holds) on a scale.
    Margin {
        gain: f64,
        scale: f64,
    },
    /// Counts of members: `fewer` is expected below `more`.
    Counts {
        fewer: usize,
        more: usize,
    },
}

impl Measured {
    /// A relation with no partial form.
    pub fn holds(holds: bool) -> Measured {
        Measured::Relation {
            holds,
            partly: false,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Measured::Values(_) => "values",
            Measured::Readings(_) => "readings",
            Measured::Class(_) => "a class",
            Measured::Relation { .. } => "a relation",
            Measured::Margin { .. } => "a margin",
            Measured::Counts { .. } => "counts",
        }
    }
}

/// A measurement that the statement's entry does not score (a table entry and
/// its measure disagree).
#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "statement {id}: measured {measured}, which its {paper:?} with {tolerance:?} does not score"
)]
pub struct ScoreError {
    pub id: &'static str,
    pub measured: &'static str,
    pub paper: PaperValue,
    pub tolerance: Tolerance,
}

/// A statement that cannot be scored from the runs at hand.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PaperError {
    #[error(transparent)]
    Score(#[from] ScoreError),
    /// The runs lack what the statement's measure reads (a model missing).
    #[error("statement {id}: the runs given lack what its measure reads")]
    Unmeasured { id: &'static str },
}

/// The difference two counts must exceed under [`Tolerance::CountingSpreads`].
pub fn counting_threshold(spreads: f64, fewer: usize, more: usize) -> f64 {
    spreads * ((more + fewer) as f64).sqrt()
}

/// The verdict on `statement` for our `measured`. `speed_step_rpm` is the
/// step of the Fig. 4 sweep, the unit of [`Tolerance::SpeedSteps`] (unused by
/// the other tolerances).
pub fn score(
    statement: &Statement,
    measured: &Measured,
    speed_step_rpm: f64,
) -> Result<Verdict, ScoreError> {
    let verdict = match (statement.paper, statement.tolerance, measured) {
        (PaperValue::Numbers(paper), _, Measured::Values(ours)) => {
            numbers_verdict(statement, paper, std::slice::from_ref(ours), speed_step_rpm)
        }
        (PaperValue::Numbers(paper), _, Measured::Readings(readings)) => {
            numbers_verdict(statement, paper, readings, speed_step_rpm)
        }
        (PaperValue::Class(pattern), Tolerance::Holds, Measured::Class(class)) => {
            Some(class_verdict(pattern, *class))
        }
        (PaperValue::Relation, Tolerance::Holds, &Measured::Relation { holds, partly }) => {
            Some(three_way(holds, partly))
        }
        (
            PaperValue::Relation,
            Tolerance::Margin {
                reproduced,
                same_trend,
            },
            &Measured::Margin { gain, scale },
        ) => {
            let relative = gain / scale.abs().max(f64::MIN_POSITIVE);
            Some(three_way(relative > reproduced, relative > same_trend))
        }
        (
            PaperValue::Relation,
            Tolerance::CountingSpreads(k),
            &Measured::Counts { fewer, more },
        ) => {
            let holds = more as f64 - fewer as f64 > counting_threshold(k, fewer, more);
            Some(three_way(holds, false))
        }
        _ => None,
    };
    verdict.ok_or(ScoreError {
        id: statement.id,
        measured: measured.name(),
        paper: statement.paper,
        tolerance: statement.tolerance,
    })
}

fn three_way(holds: bool, partly: bool) -> Verdict {
    if holds {
        Verdict::Reproduced
    } else if partly {
        Verdict::SameTrend
    } else {
        Verdict::NotReproduced
    }
}

fn class_verdict(pattern: ClassPattern, class: ResponseClass) -> Verdict {
    match pattern {
        ClassPattern::QuasiPeriodic => three_way(class == ResponseClass::QuasiPeriodic, false),
        ClassPattern::MultiPeriodic => three_way(
            matches!(class, ResponseClass::Periodic(n) if n > 1),
            matches!(class, ResponseClass::Periodic(_)),
        ),
    }
}

/// Reproduced when every number of some reading is within the tolerance;
/// otherwise the statement's [`SameTrend`] rule on the first reading. `None`
/// for a tolerance that is not numeric or readings of the wrong length.
fn numbers_verdict(
    statement: &Statement,
    paper: &[f64],
    readings: &[Vec<Option<f64>>],
    speed_step_rpm: f64,
) -> Option<Verdict> {
    let within = |p: f64, o: f64| match statement.tolerance {
        Tolerance::SpeedSteps(steps) => Some((o - p).abs() <= steps * speed_step_rpm),
        Tolerance::Absolute(tolerance) => Some((o - p).abs() <= tolerance),
        Tolerance::Relative(fraction) => Some((o - p).abs() <= fraction * p.abs()),
        _ => None,
    };
    within(0.0, 0.0)?;
    let first = readings.first()?;
    if readings.iter().any(|r| r.len() != paper.len()) {
        return None;
    }
    let close = readings.iter().any(|reading| {
        paper
            .iter()
            .zip(reading)
            .all(|(&p, o)| o.is_some_and(|o| within(p, o) == Some(true)))
    });
    let ours: Vec<f64> = first.iter().map(|o| o.unwrap_or(f64::NAN)).collect();
    let trend = match statement.same_trend {
        SameTrend::Never => false,
        SameTrend::AtLeast => paper
            .iter()
            .zip(first)
            .all(|(&p, o)| o.is_some_and(|o| o >= p)),
        SameTrend::Exists => first.iter().all(Option::is_some),
        SameTrend::SameDirection => increasing(&ours) == increasing(paper),
        SameTrend::SignsAndIncreasing => {
            ours.iter()
                .zip(paper)
                .all(|(o, p)| o.signum() == p.signum() && o.is_finite())
                && increasing(&ours)
        }
    };
    Some(three_way(close, trend))
}

/// Strictly increasing (false where a NaN enters).
pub fn increasing(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] > w[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::statements::statement;

    fn by_id(id: &str) -> &'static Statement {
        statement(id).expect("the table has it")
    }

    fn values(v: &[f64]) -> Measured {
        Measured::Values(v.iter().copied().map(Some).collect())
    }

    #[test]
    fn a_speed_counts_as_reproduced_within_two_steps() {
        let onset = by_id("fig4.onset.improved"); // 3340 rpm
        assert_eq!(
            score(onset, &values(&[3380.0]), 20.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(onset, &values(&[3381.0]), 20.0),
            Ok(Verdict::NotReproduced)
        );
        assert_eq!(
            score(onset, &values(&[3381.0]), 100.0),
            Ok(Verdict::Reproduced)
        );
        let none = Measured::Values(vec![None]);
        assert_eq!(score(onset, &none, 20.0), Ok(Verdict::NotReproduced));
    }

    #[test]
    fn a_longer_full_contact_range_is_the_same_trend() {
        let full = by_id("fig4.full_surface.improved"); // 2000–2520 rpm
        assert_eq!(
            score(full, &values(&[2540.0]), 20.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(full, &values(&[3000.0]), 20.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(full, &values(&[2400.0]), 20.0),
            Ok(Verdict::NotReproduced)
        );
    }

    #[test]
    fn a_window_elsewhere_is_the_same_trend() {
        let window = by_id("fig4.high_window.improved"); // 14160 and 14480 rpm
        let ours = |a, b| Measured::Values(vec![a, b]);
        let at = |v| Some(v);
        assert_eq!(
            score(window, &ours(at(14160.0), at(14500.0)), 20.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(window, &ours(at(13100.0), at(13500.0)), 20.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(window, &ours(None, None), 20.0),
            Ok(Verdict::NotReproduced)
        );
    }

    #[test]
    fn amplitudes_within_five_percent_or_in_the_same_direction() {
        let dte = by_id("fig6.dte_amplitude"); // 41.3107 / 42.3190 / 45.4078 µm
        assert_eq!(
            score(dte, &values(&[42.0, 43.0, 46.0]), 0.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(dte, &values(&[10.0, 11.0, 12.0]), 0.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(dte, &values(&[12.0, 11.0, 10.0]), 0.0),
            Ok(Verdict::NotReproduced)
        );
    }

    #[test]
    fn any_reading_of_the_lle_may_match_and_signs_decide_the_trend() {
        let lle = by_id("fig7.lle"); // -2.2143 / 4.2156 / 5.4352
        let readings = |a: &[f64], b: &[f64]| {
            Measured::Readings(vec![
                a.iter().copied().map(Some).collect(),
                b.iter().copied().map(Some).collect(),
            ])
        };
        let per_cycle = [-2.2, 4.2, 5.4];
        assert_eq!(
            score(lle, &readings(&[-200.0, 400.0, 500.0], &per_cycle), 0.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(lle, &readings(&[-200.0, 400.0, 500.0], &[0.0; 3]), 0.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(lle, &readings(&[200.0, 400.0, 500.0], &[0.0; 3]), 0.0),
            Ok(Verdict::NotReproduced)
        );
    }

    #[test]
    fn classes_relations_margins_and_counts() {
        let multi = by_id("fig5.improved_multi_period");
        let class = |c| Measured::Class(c);
        assert_eq!(
            score(multi, &class(ResponseClass::Periodic(3)), 0.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(multi, &class(ResponseClass::Periodic(1)), 0.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(multi, &class(ResponseClass::Chaotic), 0.0),
            Ok(Verdict::NotReproduced)
        );
        let falls = by_id("conclusion3.stability_falls");
        let relation = |holds, partly| Measured::Relation { holds, partly };
        assert_eq!(
            score(falls, &relation(true, true), 0.0),
            Ok(Verdict::Reproduced)
        );
        assert_eq!(
            score(falls, &relation(false, true), 0.0),
            Ok(Verdict::SameTrend)
        );
        assert_eq!(
            score(falls, &Measured::holds(false), 0.0),
            Ok(Verdict::NotReproduced)
        );
        let ldmf = by_id("fig4.ldmf.friction_raises");
        let margin = |gain| Measured::Margin { gain, scale: 2.0 };
        assert_eq!(score(ldmf, &margin(0.3), 0.0), Ok(Verdict::Reproduced));
        assert_eq!(score(ldmf, &margin(0.1), 0.0), Ok(Verdict::SameTrend));
        assert_eq!(score(ldmf, &margin(-0.1), 0.0), Ok(Verdict::NotReproduced));
        let fewer = by_id("conclusion2.friction_suppresses_chaos");
        // 2 √(40 + 60) = 20: a difference of 20 is not enough, 22 is.
        let counts = |fewer, more| Measured::Counts { fewer, more };
        assert_eq!(
            score(fewer, &counts(40, 60), 0.0),
            Ok(Verdict::NotReproduced)
        );
        assert_eq!(score(fewer, &counts(39, 61), 0.0), Ok(Verdict::Reproduced));
    }

    #[test]
    fn a_measurement_the_entry_does_not_score_is_an_error() {
        let onset = by_id("fig4.onset.improved");
        assert!(score(onset, &Measured::holds(true), 20.0).is_err());
        assert!(score(onset, &values(&[1.0, 2.0]), 20.0).is_err());
        let relation = by_id("fig4.onset.friction_delays");
        assert!(score(relation, &values(&[1.0]), 20.0).is_err());
    }
}

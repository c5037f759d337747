//! How ours is measured: each [`Measure`] of the table read off the runs of
//! its figure ([`Evidence`]), as the number or relation the table scores and
//! as the text the report prints, with the reason it gives for each verdict.

use super::score::{counting_threshold, increasing, score, Claim, Measured, PaperError, Verdict};
use super::statements::{
    statements_of, Figure, Measure, Source, Statement, Tolerance, FIG4_FIRST_SPEED_RPM, FIG67,
};
use crate::analysis::classify::ResponseClass;
use crate::analysis::lyapunov::Lyapunov;
use crate::analysis::trajectory::poincare_spread;
use crate::analysis::Summary;
use crate::model::Variant;
use crate::sweep::along::{self, AxisPoint};

/// One member of the Fig. 4 sweep, as its statements read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepRow {
    /// Model, speed (rpm), meshing-state shares and class.
    pub point: AxisPoint,
    pub ldmf: f64,
    pub dte_pp_um: f64,
    /// Peak-to-peak dq/dt, m/s.
    pub dte_rate_pp_m_per_s: f64,
    pub alpha_pp_deg: f64,
}

impl SweepRow {
    /// The row of a member of a sweep along speed.
    /// A member that diverged has no statistics of its recorded window: they
    /// are NaN, and the means over a sweep leave them out.
    pub fn of(member: &crate::sweep::Analysed) -> SweepRow {
        let record = &member.record;
        let unless_diverged = |v: f64| {
            if record.diverged_cycle.is_some() {
                f64::NAN
            } else {
                v
            }
        };
        SweepRow {
            point: AxisPoint::of(member, crate::sweep::SweepAxis::SPEED),
            ldmf: unless_diverged(record.ldmf()),
            dte_pp_um: unless_diverged(record.dte_pp_um()),
            dte_rate_pp_m_per_s: unless_diverged(
                record.dte_rate_max_m_per_s - record.dte_rate_min_m_per_s,
            ),
            alpha_pp_deg: unless_diverged(record.alpha_pp_deg()),
        }
    }
}

/// The rows of a sweep along speed, collected as a pipeline sink.
#[derive(Clone, Debug, Default)]
pub struct SweepRows(pub Vec<SweepRow>);

impl crate::sweep::Sink for SweepRows {
    fn accept(
        &mut self,
        members: &[crate::sweep::Analysed],
    ) -> Result<(), crate::sweep::SweepError> {
        self.0.extend(members.iter().map(SweepRow::of));
        Ok(())
    }
}

/// The Fig. 4 sweep.
#[derive(Clone, Copy, Debug)]
pub struct Fig4Sweep<'a> {
    pub rows: &'a [SweepRow],
    pub speed_step_rpm: f64,
    /// The LLE per mesh period above which a member is chaotic (for the text).
    pub chaos_lle_per_cycle: f64,
}

/// One single run of Figs. 5–7, as its statements read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleRun {
    pub model: Variant,
    pub class: ResponseClass,
    pub poincare_distinct: usize,
    /// Standard deviation of the Poincaré q, µm.
    pub poincare_spread_um: f64,
    /// Whether the spread is above what the distinct-point tolerance resolves
    /// (a period-1 orbit's residual transient is not dispersion).
    pub spread_resolvable: bool,
    pub dte_pp_um: f64,
    pub alpha_pp_deg: f64,
    pub lyapunov: Option<Lyapunov>,
}

impl SingleRun {
    /// `poincare_tolerance` is the run's `run.poincare_tolerance`.
    pub fn new(
        model: Variant,
        summary: &Summary,
        lyapunov: Option<Lyapunov>,
        class: ResponseClass,
        poincare_tolerance: f64,
    ) -> SingleRun {
        let spread = poincare_spread(&summary.poincare);
        SingleRun {
            model,
            class,
            poincare_distinct: summary.poincare_distinct,
            poincare_spread_um: spread,
            spread_resolvable: spread > poincare_tolerance * summary.dte_pp_um,
            dte_pp_um: summary.dte_pp_um,
            alpha_pp_deg: summary.alpha_pp_deg,
            lyapunov,
        }
    }

    fn lle_per_second(&self) -> f64 {
        self.lyapunov.map_or(f64::NAN, |l| l.per_second)
    }

    fn lle_per_cycle(&self) -> f64 {
        self.lyapunov.map_or(f64::NAN, |l| l.per_cycle)
    }
}

/// The runs one figure's statements read.
#[derive(Clone, Copy, Debug)]
pub enum Evidence<'a> {
    Fig4(Fig4Sweep<'a>),
    /// The three models at 8000 rpm.
    Fig5(&'a [SingleRun]),
    /// D = 1.1, 1.5, 1.9 in order.
    Fig6(&'a [SingleRun]),
    /// Ra = 0.8, 1.6, 3.2 µm in order.
    Fig7(&'a [SingleRun]),
    Figs6And7 {
        dims: &'a [SingleRun],
        ras: &'a [SingleRun],
    },
}

impl Evidence<'_> {
    pub fn source(&self) -> Source {
        match self {
            Evidence::Fig4(_) => Source::Fig4,
            Evidence::Fig5(_) => Source::Fig5,
            Evidence::Fig6(_) => Source::Fig6,
            Evidence::Fig7(_) => Source::Fig7,
            Evidence::Figs6And7 { .. } => Source::Figs6And7,
        }
    }

    fn speed_step_rpm(&self) -> f64 {
        match self {
            Evidence::Fig4(sweep) => sweep.speed_step_rpm,
            _ => 0.0,
        }
    }
}

/// What the report says of ours where it differs, per verdict.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reasons {
    pub reproduced: String,
    pub same_trend: String,
    pub not_reproduced: String,
}

impl Reasons {
    /// The same text whatever the verdict.
    pub fn always(text: String) -> Reasons {
        Reasons {
            reproduced: text.clone(),
            same_trend: text.clone(),
            not_reproduced: text,
        }
    }

    /// Nothing when reproduced, `text` otherwise.
    pub fn unless_reproduced(text: String) -> Reasons {
        Reasons {
            reproduced: String::new(),
            ..Reasons::always(text)
        }
    }

    pub fn of(&self, verdict: Verdict) -> &str {
        match verdict {
            Verdict::Reproduced => &self.reproduced,
            Verdict::SameTrend => &self.same_trend,
            Verdict::NotReproduced => &self.not_reproduced,
        }
    }
}

/// Ours for one statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// What the table scores.
    pub measured: Measured,
    /// Ours as the report prints it.
    pub ours: String,
    pub reasons: Reasons,
}

impl Observation {
    fn new(measured: Measured, ours: String, reasons: Reasons) -> Observation {
        Observation {
            measured,
            ours,
            reasons,
        }
    }
}

/// Ours for `statement`, or `None` when `evidence` lacks the runs its measure
/// reads (other runs, or a model missing from them).
pub fn observe(statement: &Statement, evidence: &Evidence<'_>) -> Option<Observation> {
    if statement.measure.source() != evidence.source() {
        return None;
    }
    match *evidence {
        Evidence::Fig4(sweep) => observe_sweep(statement, &sweep),
        Evidence::Fig5(runs) => observe_fig5(statement, runs),
        Evidence::Fig6(runs) | Evidence::Fig7(runs) => observe_series(statement, runs),
        Evidence::Figs6And7 { dims, ras } => observe_conclusion3(statement, dims, ras),
    }
}

/// Every statement `evidence` measures, in the table's order, scored.
pub fn claims(evidence: &Evidence<'_>) -> Result<Vec<Claim>, PaperError> {
    statements_of(evidence.source())
        .map(|statement| {
            let observation =
                observe(statement, evidence).ok_or(PaperError::Unmeasured { id: statement.id })?;
            let verdict = score(statement, &observation.measured, evidence.speed_step_rpm())?;
            Ok(Claim {
                id: statement.id.to_string(),
                figure: statement.figure.label(),
                kind: statement.kind,
                statement: statement.text.to_string(),
                paper: statement.paper_text.to_string(),
                ours: observation.ours,
                verdict,
                reason: observation.reasons.of(verdict).to_string(),
            })
        })
        .collect()
}

/// The paper's `n`-th number of `statement` (NaN for a relation).
fn paper_number(statement: &Statement, n: usize) -> f64 {
    statement.numbers().get(n).copied().unwrap_or(f64::NAN)
}

/// "3340 rpm", or "none".
pub fn rpm(v: Option<f64>) -> String {
    v.map(|s| format!("{s} rpm"))
        .unwrap_or_else(|| "none".to_string())
}

/// 13000 → "13,000".
fn thousands(v: f64) -> String {
    let digits = format!("{v}");
    let (int, rest) = digits.split_at(digits.find('.').unwrap_or(digits.len()));
    let mut out = String::new();
    for (i, c) in int.chars().enumerate() {
        if i > 0 && (int.len() - i) % 3 == 0 && c.is_ascii_digit() {
            out.push(',');
        }
        out.push(c);
    }
    out + rest
}

fn list(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The mean of the finite values (a diverged member's NaN left out).
fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values
        .filter(|v| v.is_finite())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

impl Fig4Sweep<'_> {
    fn points(&self) -> Vec<AxisPoint> {
        self.rows.iter().map(|r| r.point).collect()
    }

    /// The rows of `model` in ascending speed.
    fn of(&self, model: Variant) -> Vec<&SweepRow> {
        let mut out: Vec<&SweepRow> = self
            .rows
            .iter()
            .filter(|r| r.point.model == model)
            .collect();
        out.sort_by(|a, b| a.point.value.total_cmp(&b.point.value));
        out
    }

    fn mean(&self, model: Variant, value: impl Fn(&SweepRow) -> f64) -> f64 {
        mean(self.of(model).into_iter().map(value))
    }

    fn onset(&self, model: Variant) -> Option<f64> {
        along::chaos_onset(&self.points(), model)
    }

    fn back(&self, model: Variant) -> Option<f64> {
        along::first_back_contact(&self.points(), model).map(|b| b.value)
    }
}

fn observe_sweep(statement: &Statement, sweep: &Fig4Sweep<'_>) -> Option<Observation> {
    let tolerance = match statement.tolerance {
        Tolerance::SpeedSteps(steps) => steps * sweep.speed_step_rpm,
        _ => 0.0,
    };
    let paper = paper_number(statement, 0);
    let conclusion = matches!(statement.figure, Figure::Conclusion(_));
    Some(match statement.measure {
        Measure::ChaosOnset(model) => {
            let ours = sweep.onset(model);
            let not_reproduced = match ours {
                Some(v) => format!(
                    "first member classed chaotic (LLE > {} per mesh period) is {:+} rpm from the paper's",
                    sweep.chaos_lle_per_cycle,
                    v - paper
                ),
                None => "no member classed chaotic".to_string(),
            };
            let reasons = Reasons {
                reproduced: format!("within {tolerance} rpm (two speed steps)"),
                ..Reasons::always(not_reproduced)
            };
            Observation::new(Measured::Values(vec![ours]), rpm(ours), reasons)
        }
        Measure::ChaosEarlier { model, than } | Measure::ChaosLater { model, than } => {
            let later = matches!(statement.measure, Measure::ChaosLater { .. });
            let (a, b) = (sweep.onset(model), sweep.onset(than));
            let holds = match (a, b) {
                (Some(a), Some(b)) => (later && a > b) || (!later && a < b),
                _ => false,
            };
            // A conclusion that restates the onsets leaves the why to their rows.
            let reasons = if conclusion {
                Reasons::default()
            } else {
                Reasons::unless_reproduced(format!(
                    "the {} model's first chaotic member is not {} the {} one's",
                    model.name(),
                    if later { "above" } else { "below" },
                    than.name()
                ))
            };
            let ours = format!("{} against {}", rpm(a), rpm(b));
            Observation::new(Measured::holds(holds), ours, reasons)
        }
        Measure::FullSurfaceTo(model) => {
            let to = along::full_surface_to(&sweep.points(), model).and_then(|f| f.last_full());
            let first = FIG4_FIRST_SPEED_RPM;
            let ours = to
                .map(|v| format!("{first}–{v} rpm"))
                .unwrap_or_else(|| format!("not at {first} rpm"));
            let reasons = Reasons::unless_reproduced(match to {
                Some(v) => format!("the full-contact range ends at {v} rpm"),
                None => format!("separation already at {first} rpm"),
            });
            Observation::new(Measured::Values(vec![to]), ours, reasons)
        }
        Measure::SurfaceShareAt { model, speed_rpm } => {
            let ours = sweep
                .of(model)
                .iter()
                .find(|r| (r.point.value - speed_rpm).abs() < 1e-9)
                .map(|r| r.point.shares[0]);
            let text = ours
                .map(|v| format!("{:.3} %", 100.0 * v))
                .unwrap_or_else(|| "-".to_string());
            let reasons = Reasons::unless_reproduced(
                ours.map(|v| format!("{:+.3} percentage points", 100.0 * (v - paper)))
                    .unwrap_or_default(),
            );
            Observation::new(Measured::Values(vec![ours]), text, reasons)
        }
        _ => return observe_sweep_more(statement, sweep),
    })
}

/// Fig. 4's back contact, windows, full-contact ranges and relations.
fn observe_sweep_more(statement: &Statement, sweep: &Fig4Sweep<'_>) -> Option<Observation> {
    let paper = paper_number(statement, 0);
    Some(match statement.measure {
        Measure::NeverFullSurface { model, up_to_rpm } => {
            let in_range: Vec<&SweepRow> = sweep
                .of(model)
                .into_iter()
                .filter(|r| r.point.value <= up_to_rpm)
                .collect();
            let full = in_range.iter().filter(|r| r.point.shares[0] >= 1.0).count();
            let ours = if full == 0 {
                "never".to_string()
            } else {
                format!(
                    "100 % at {full} of its {} speeds in the range",
                    in_range.len()
                )
            };
            Observation::new(Measured::holds(full == 0), ours, Reasons::default())
        }
        Measure::FirstBackContact(model) => {
            let back = along::first_back_contact(&sweep.points(), model);
            let ours = back
                .map(|b| format!("{} rpm ({:.4} %)", b.value, 100.0 * b.share))
                .unwrap_or_else(|| "none".to_string());
            let reasons = Reasons::always(
                back.map(|b| format!("{:+} rpm from the paper's", b.value - paper))
                    .unwrap_or_else(|| "no back contact over the sweep".to_string()),
            );
            Observation::new(Measured::Values(vec![back.map(|b| b.value)]), ours, reasons)
        }
        Measure::BackContactEarlier { models, than } => {
            let [a, b] = models.map(|m| sweep.back(m));
            let t = sweep.back(than);
            let holds = match (a, b) {
                (Some(a), Some(b)) => t.is_none_or(|t| a < t && b < t),
                _ => false,
            };
            let ours = format!("{}, {} against {}", rpm(a), rpm(b), rpm(t));
            Observation::new(Measured::holds(holds), ours, Reasons::default())
        }
        Measure::ReturnToChaos { model, above_rpm } => {
            let window = along::return_to_chaos(&sweep.points(), model, above_rpm);
            let ours = window
                .map(|w| format!("{} and {} rpm", w.from, w.chaos_again))
                .unwrap_or_else(|| format!("no such window above {} rpm", thousands(above_rpm)));
            let reasons = Reasons {
                reproduced: String::new(),
                same_trend: "a window exists, at other speeds".to_string(),
                not_reproduced: format!(
                    "no chaotic → non-chaotic → chaotic sequence above {} rpm",
                    thousands(above_rpm)
                ),
            };
            let measured =
                Measured::Values(vec![window.map(|w| w.from), window.map(|w| w.chaos_again)]);
            Observation::new(measured, ours, reasons)
        }
        _ => return observe_sweep_means(statement, sweep),
    })
}

/// Fig. 4's means over the sweep and counts of chaotic members.
fn observe_sweep_means(statement: &Statement, sweep: &Fig4Sweep<'_>) -> Option<Observation> {
    Some(match statement.measure {
        Measure::MeanLdmfHigher { model, than } => {
            let (ours, other) = (sweep.mean(model, |r| r.ldmf), sweep.mean(than, |r| r.ldmf));
            let (rows, other_rows) = (sweep.of(model), sweep.of(than));
            let above = rows
                .iter()
                .zip(&other_rows)
                .filter(|(a, b)| a.ldmf > b.ldmf)
                .count();
            let text = format!(
                "mean {ours:.3} against {other:.3}; higher at {above} of {} speeds",
                rows.len()
            );
            let measured = Measured::Margin {
                gain: ours - other,
                scale: other,
            };
            Observation::new(measured, text, Reasons::default())
        }
        Measure::MeanDteHigher { models, than } => {
            let [a, b] = models.map(|m| sweep.mean(m, |r| r.dte_pp_um));
            let other = sweep.mean(than, |r| r.dte_pp_um);
            let text = format!("mean p-p {a:.3} and {b:.3} against {other:.3} µm");
            Observation::new(
                Measured::holds(a > other && b > other),
                text,
                Reasons::default(),
            )
        }
        Measure::MeanDteRateLower { model, than } => {
            let rate = |m| sweep.mean(m, |r| r.dte_rate_pp_m_per_s);
            let (ours, other) = (rate(model), rate(than));
            let text = format!(
                "mean p-p of dq/dt {ours:.4} against {other:.4} m/s ({:+.1} %)",
                100.0 * (ours / other - 1.0)
            );
            let reasons = Reasons::always(if ours < 0.9 * other {
                String::new()
            } else {
                "less than a 10 % drop".to_string()
            });
            let measured = Measured::Margin {
                gain: other - ours,
                scale: other,
            };
            Observation::new(measured, text, reasons)
        }
        Measure::MeanAlphaHigher { model, than } => {
            let alpha = |m| sweep.mean(m, |r| r.alpha_pp_deg);
            let (ours, other) = (alpha(model), alpha(than));
            let text = format!("mean α p-p {ours:.5}° against {other:.5}°");
            let measured = Measured::Margin {
                gain: ours - other,
                scale: other,
            };
            Observation::new(measured, text, Reasons::default())
        }
        Measure::FewerChaotic { model, than } => {
            let chaotic = |m| {
                sweep
                    .of(m)
                    .iter()
                    .filter(|r| r.point.class == ResponseClass::Chaotic)
                    .count()
            };
            let (fewer, more) = (chaotic(model), chaotic(than));
            let text = format!(
                "{fewer} chaotic speeds against {more} of {}",
                sweep.of(model).len()
            );
            let spreads = match statement.tolerance {
                Tolerance::CountingSpreads(k) => k,
                _ => f64::NAN,
            };
            let reasons = Reasons::unless_reproduced(format!(
                "a difference of {} members is within twice its counting spread ({:.1})",
                more as i64 - fewer as i64,
                counting_threshold(spreads, fewer, more)
            ));
            Observation::new(Measured::Counts { fewer, more }, text, reasons)
        }
        _ => return None,
    })
}

fn describe(run: &SingleRun) -> String {
    format!(
        "{} ({} distinct Poincaré points; LLE {})",
        run.class.name(),
        run.poincare_distinct,
        run.lyapunov
            .map(|l| format!("{:+.2} /s", l.per_second))
            .unwrap_or_else(|| "-".to_string())
    )
}

fn observe_fig5(statement: &Statement, runs: &[SingleRun]) -> Option<Observation> {
    let run = |model: Variant| runs.iter().find(|r| r.model == model);
    let pair = |a, b| run(a).zip(run(b));
    Some(match statement.measure {
        Measure::Class(model) => match run(model) {
            Some(r) => Observation::new(
                Measured::Class(r.class),
                describe(r),
                Reasons {
                    not_reproduced: format!("ours is {}", r.class.name()),
                    ..Reasons::default()
                },
            ),
            None => return None,
        },
        Measure::MoreDispersed { model, than } => match pair(model, than) {
            Some((c, t)) => {
                let dispersed = c.poincare_distinct > t.poincare_distinct
                    || (c.poincare_spread_um > 2.0 * t.poincare_spread_um && c.spread_resolvable);
                let ours = format!(
                    "{} against {} distinct points; spread {:.2e} against {:.2e} µm",
                    c.poincare_distinct,
                    t.poincare_distinct,
                    c.poincare_spread_um,
                    t.poincare_spread_um
                );
                Observation::new(Measured::holds(dispersed), ours, Reasons::default())
            }
            None => return None,
        },
        Measure::AlphaConstantAndVarying { constant, varying } => match pair(constant, varying) {
            Some((t, c)) => {
                let ours = format!("α p-p {:.5}° / {:.5}°", t.alpha_pp_deg, c.alpha_pp_deg);
                let holds = t.alpha_pp_deg == 0.0 && c.alpha_pp_deg > 0.0;
                Observation::new(Measured::holds(holds), ours, Reasons::default())
            }
            None => return None,
        },
        _ => return None,
    })
}

/// Figs. 6–7: the series of single runs along D or Ra.
fn observe_series(statement: &Statement, runs: &[SingleRun]) -> Option<Observation> {
    let of = |f: fn(&SingleRun) -> f64| -> Vec<f64> { runs.iter().map(f).collect() };
    let amplitude = |values: Vec<f64>, unit: &str| {
        let measured = Measured::Values(values.iter().copied().map(Some).collect());
        let reasons = Reasons {
            reproduced: match statement.tolerance {
                Tolerance::Relative(r) => format!("each within {:.0} %", 100.0 * r),
                _ => String::new(),
            },
            same_trend: "the values differ, the direction agrees".to_string(),
            not_reproduced: "the direction differs".to_string(),
        };
        Observation::new(measured, format!("{} {unit}", list(&values, 4)), reasons)
    };
    Some(match statement.measure {
        Measure::DtePpAlong(_) => amplitude(of(|r| r.dte_pp_um), "µm"),
        Measure::AlphaPpAlong(_) => amplitude(of(|r| r.alpha_pp_deg), "°"),
        Measure::SpreadRisesAlong(_) => {
            let spread = of(|r| r.poincare_spread_um);
            let ours = format!(
                "{} distinct points; spread {} µm",
                runs.iter()
                    .map(|r| r.poincare_distinct.to_string())
                    .collect::<Vec<_>>()
                    .join(" / "),
                spread
                    .iter()
                    .map(|v| format!("{v:.2e}"))
                    .collect::<Vec<_>>()
                    .join(" / ")
            );
            let holds = increasing(&spread) && runs.iter().skip(1).all(|r| r.spread_resolvable);
            Observation::new(Measured::holds(holds), ours, Reasons::default())
        }
        Measure::LleAlong(_) => {
            let (per_second, per_cycle) =
                (of(SingleRun::lle_per_second), of(SingleRun::lle_per_cycle));
            let reading = |v: &[f64]| v.iter().map(|x| Some(*x).filter(|x| !x.is_nan())).collect();
            let measured = Measured::Readings(vec![reading(&per_second), reading(&per_cycle)]);
            let ours = format!(
                "{} /s ({} per mesh period)",
                list(&per_second, 2),
                list(&per_cycle, 4)
            );
            let reasons = Reasons {
                reproduced: String::new(),
                same_trend: "signs and order agree, values differ".to_string(),
                not_reproduced: "the signs or the order differ".to_string(),
            };
            Observation::new(measured, ours, reasons)
        }
        Measure::AlphaRisesAlong(_) => {
            let alpha = of(|r| r.alpha_pp_deg);
            let ours = format!("{} °", list(&alpha, 5));
            Observation::new(
                Measured::holds(increasing(&alpha)),
                ours,
                Reasons::default(),
            )
        }
        Measure::RegularToChaoticAlong(_) => {
            let classes: Vec<String> = runs.iter().map(|r| r.class.name()).collect();
            let holds = runs
                .first()
                .is_some_and(|r| r.class != ResponseClass::Chaotic)
                && runs
                    .last()
                    .is_some_and(|r| r.class == ResponseClass::Chaotic);
            Observation::new(
                Measured::holds(holds),
                classes.join(" → "),
                Reasons::default(),
            )
        }
        _ => return None,
    })
}

/// Conclusion 3, from Figs. 6 (`dims`) and 7 (`ras`).
fn observe_conclusion3(
    statement: &Statement,
    dims: &[SingleRun],
    ras: &[SingleRun],
) -> Option<Observation> {
    let lle =
        |runs: &[SingleRun]| -> Vec<f64> { runs.iter().map(SingleRun::lle_per_second).collect() };
    let (d, r) = (lle(dims), lle(ras));
    Some(match statement.measure {
        Measure::LleRisesAlongBoth => {
            let ours = format!(
                "LLE over D: {} /s; over Ra: {} /s",
                list(&d, 2),
                list(&r, 2)
            );
            let measured = Measured::Relation {
                holds: increasing(&d) && increasing(&r),
                partly: increasing(&r) || increasing(&d),
            };
            let reasons = Reasons::unless_reproduced("not monotonic along both".to_string());
            Observation::new(measured, ours, reasons)
        }
        Measure::LleSpanRaOverDim => {
            let span = |v: &[f64]| v.last().zip(v.first()).map_or(f64::NAN, |(l, f)| l - f);
            let (span_d, span_r) = (span(&d), span(&r));
            let [ra0, _, ra2] = FIG67.fig7_ras_um;
            let [d0, _, d2] = FIG67.fig6_dims;
            let ours = format!(
                "LLE change {span_r:+.2} /s over Ra {ra0}–{ra2} against {span_d:+.2} /s over D {d0}–{d2}"
            );
            let holds = span_r.abs() > span_d.abs();
            Observation::new(Measured::holds(holds), ours, Reasons::default())
        }
        _ => return None,
    })
}

#[cfg(test)]
#[path = "observe_tests.rs"]
mod tests;

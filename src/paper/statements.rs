//! Every quantitative statement of Yu, Wang & Ren beside the settings of the
//! figures they come from: one table, [`STATEMENTS`], that `gearsweep paper`
//! scores into its report and a calibration can score the same way. An entry
//! says what the paper states (its text, its value or relation as printed, the
//! numbers in a unit), how close ours must come (a [`Tolerance`], and when a
//! value that misses still counts as the same trend), and how ours is measured
//! (a [`Measure`], implemented in [`super::observe`]).

use crate::model::Variant;

/// Where a statement is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Figure {
    /// Fig. n.
    Fig(u8),
    /// Conclusion n of the paper's summary.
    Conclusion(u8),
}

impl Figure {
    /// "4", "conclusion 2".
    pub fn label(self) -> String {
        match self {
            Figure::Fig(n) => n.to_string(),
            Figure::Conclusion(n) => format!("conclusion {n}"),
        }
    }
}

/// A number to match, or a relation (an ordering, a direction) to hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Value,
    Trend,
}

/// A response class the paper names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClassPattern {
    QuasiPeriodic,
    /// "Approximately multi-periodic": period-n with n > 1 (period-1 is the
    /// same trend: periodic, not multi-periodic).
    MultiPeriodic,
}

/// What the paper gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaperValue {
    /// Numbers in the statement's [`Unit`], each scored against ours.
    Numbers(&'static [f64]),
    /// A response class.
    Class(ClassPattern),
    /// A relation, scored by whether ours holds.
    Relation,
}

/// The unit of the paper's numbers, or of the quantity a relation is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    Rpm,
    /// A fraction of the recorded steps (printed in %).
    Share,
    Micrometre,
    Degree,
    MetrePerSecond,
    PerSecond,
    /// Members of a sweep.
    Count,
    /// A ratio (the LDMF) or a class.
    Dimensionless,
    /// The paper gives none (its Lyapunov exponents).
    NotGiven,
}

/// How close ours must come to be reproduced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// |ours − paper| ≤ this many steps of the Fig. 4 sweep, for each number
    /// (a landmark on a grid of speeds moves by a step with the grid).
    SpeedSteps(f64),
    /// |ours − paper| ≤ this, in the statement's unit, for each number.
    Absolute(f64),
    /// |ours − paper| ≤ this fraction of |paper|, for each number.
    Relative(f64),
    /// A class that must match, or a relation that must hold.
    Holds,
    /// A relation measured by a gain on a scale (> 0 when it holds):
    /// reproduced beyond `reproduced` of the scale, the same trend beyond
    /// `same_trend` (a difference of a percent is within what another speed
    /// step or another orbit of a multistable member changes).
    Margin { reproduced: f64, same_trend: f64 },
    /// A relation between two counts of members: it holds when their
    /// difference exceeds this many counting spreads √(n1 + n2).
    CountingSpreads(f64),
}

/// When numbers that miss the tolerance still show the paper's trend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SameTrend {
    /// Never: within the tolerance or not reproduced.
    Never,
    /// Ours reach at least the paper's (a range that extends further).
    AtLeast,
    /// Ours exist at all (a window the paper places elsewhere).
    Exists,
    /// Ours increase along the series exactly when the paper's do.
    SameDirection,
    /// Ours have the paper's signs and increase along the series (judged on
    /// the first reading).
    SignsAndIncreasing,
}

/// The members of a sweep's series of single runs (Figs. 6–7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Series {
    /// Fig. 6: D = 1.1, 1.5, 1.9 (Ra 0.8 µm).
    Dim,
    /// Fig. 7: Ra = 0.8, 1.6, 3.2 µm (D 1.1).
    Ra,
}

/// How ours is measured. Fig. 4's measures read the sweep over speed per
/// model (crate::sweep::along for the landmarks); Figs. 5–7 read single runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// Fig. 4: the first speed classed chaotic (LLE above
    /// `analysis.chaos_lle_per_cycle`).
    ChaosOnset(Variant),
    /// Fig. 4: `model`'s chaos onset is below `than`'s (both exist).
    ChaosEarlier { model: Variant, than: Variant },
    /// Fig. 4: `model`'s chaos onset is above `than`'s (both exist).
    ChaosLater { model: Variant, than: Variant },
    /// Fig. 4: the last speed of the run of 100 % tooth-surface contact from
    /// the first speed.
    FullSurfaceTo(Variant),
    /// Fig. 4: the tooth-surface share at a speed of the sweep.
    SurfaceShareAt { model: Variant, speed_rpm: f64 },
    /// Fig. 4: no speed up to `up_to_rpm` has 100 % tooth-surface contact.
    NeverFullSurface { model: Variant, up_to_rpm: f64 },
    /// Fig. 4: the first speed with back contact (and its share).
    FirstBackContact(Variant),
    /// Fig. 4: back contact appears in both `models` and below `than`'s
    /// first (or `than` has none).
    BackContactEarlier { models: [Variant; 2], than: Variant },
    /// Fig. 4: above `above_rpm`, where the last non-chaotic window between
    /// chaotic speeds starts and where chaos returns.
    ReturnToChaos { model: Variant, above_rpm: f64 },
    /// Fig. 4: mean LDMF over the sweep, `model` above `than` (a margin on
    /// `than`'s).
    MeanLdmfHigher { model: Variant, than: Variant },
    /// Fig. 4: mean peak-to-peak DTE of both `models` above `than`'s.
    MeanDteHigher { models: [Variant; 2], than: Variant },
    /// Fig. 4: mean peak-to-peak dq/dt, `model` below `than` (a margin on
    /// `than`'s).
    MeanDteRateLower { model: Variant, than: Variant },
    /// Fig. 4: mean peak-to-peak α, `model` above `than` (a margin on
    /// `than`'s).
    MeanAlphaHigher { model: Variant, than: Variant },
    /// Fig. 4: `model` has fewer members classed chaotic than `than`.
    FewerChaotic { model: Variant, than: Variant },
    /// Fig. 5: the response class at 8000 rpm.
    Class(Variant),
    /// Fig. 5: `model`'s Poincaré points are more dispersed than `than`'s:
    /// more distinct points, or a spread (std of q) above twice `than`'s
    /// that the distinct-point tolerance resolves.
    MoreDispersed { model: Variant, than: Variant },
    /// Fig. 5: α p-p is zero for `constant` and positive for `varying`.
    AlphaConstantAndVarying { constant: Variant, varying: Variant },
    /// Figs. 6–7: peak-to-peak DTE along the series.
    DtePpAlong(Series),
    /// Figs. 6–7: peak-to-peak α along the series.
    AlphaPpAlong(Series),
    /// Figs. 6–7: the Poincaré spread increases along the series, and every
    /// run after the first resolves it.
    SpreadRisesAlong(Series),
    /// Figs. 6–7: the LLE along the series, per second and per mesh period.
    LleAlong(Series),
    /// Figs. 6–7: peak-to-peak α increases along the series.
    AlphaRisesAlong(Series),
    /// Figs. 6–7: the first run is not chaotic, the last is.
    RegularToChaoticAlong(Series),
    /// Conclusion 3: the LLE (1/s) increases along both series (the same trend
    /// along one).
    LleRisesAlongBoth,
    /// Conclusion 3: the LLE changes more over Ra's series than over D's
    /// (|last − first|).
    LleSpanRaOverDim,
}

/// Which runs a measure reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    Fig4,
    Fig5,
    Fig6,
    Fig7,
    /// Figs. 6 and 7 together.
    Figs6And7,
}

impl Measure {
    pub fn source(&self) -> Source {
        use Measure::*;
        match self {
            ChaosOnset(_)
            | ChaosEarlier { .. }
            | ChaosLater { .. }
            | FullSurfaceTo(_)
            | SurfaceShareAt { .. }
            | NeverFullSurface { .. }
            | FirstBackContact(_)
            | BackContactEarlier { .. }
            | ReturnToChaos { .. }
            | MeanLdmfHigher { .. }
            | MeanDteHigher { .. }
            | MeanDteRateLower { .. }
            | MeanAlphaHigher { .. }
            | FewerChaotic { .. } => Source::Fig4,
            Class(_) | MoreDispersed { .. } | AlphaConstantAndVarying { .. } => Source::Fig5,
            DtePpAlong(s)
            | AlphaPpAlong(s)
            | SpreadRisesAlong(s)
            | LleAlong(s)
            | AlphaRisesAlong(s)
            | RegularToChaoticAlong(s) => match s {
                Series::Dim => Source::Fig6,
                Series::Ra => Source::Fig7,
            },
            LleRisesAlongBoth | LleSpanRaOverDim => Source::Figs6And7,
        }
    }
}

/// One statement of the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Statement {
    /// Stable identifier ("fig4.onset.improved"), the key of numbers.json.
    pub id: &'static str,
    pub figure: Figure,
    pub kind: Kind,
    /// The statement, as the report prints it.
    pub text: &'static str,
    pub paper: PaperValue,
    /// The paper's value or relation as the report prints it.
    pub paper_text: &'static str,
    pub unit: Unit,
    pub tolerance: Tolerance,
    pub same_trend: SameTrend,
    pub measure: Measure,
}

impl Statement {
    /// The paper's numbers (none for a class or a relation).
    pub fn numbers(&self) -> &'static [f64] {
        match self.paper {
            PaperValue::Numbers(values) => values,
            PaperValue::Class(_) | PaperValue::Relation => &[],
        }
    }
}

const T: Variant = Variant::Traditional;
const C: Variant = Variant::Compared;
const I: Variant = Variant::Improved;

/// Two speed steps: speeds of Fig. 4 count as reproduced within them.
const SPEED: Tolerance = Tolerance::SpeedSteps(2.0);
/// The 10 % / 1 % margin of a relation between means.
const MARGIN: Tolerance = Tolerance::Margin {
    reproduced: 0.10,
    same_trend: 0.01,
};

/// A relation that holds or not (fill in the rest).
const TREND: Statement = Statement {
    id: "",
    figure: Figure::Fig(4),
    kind: Kind::Trend,
    text: "",
    paper: PaperValue::Relation,
    paper_text: "",
    unit: Unit::Dimensionless,
    tolerance: Tolerance::Holds,
    same_trend: SameTrend::Never,
    measure: Measure::LleSpanRaOverDim,
};

/// A speed of Fig. 4 within two steps (fill in the rest).
const SPEED_VALUE: Statement = Statement {
    kind: Kind::Value,
    unit: Unit::Rpm,
    tolerance: SPEED,
    ..TREND
};

/// Fig. 4's speed axis, rpm: 2000 to 15000 (the paper's step: 20).
pub const FIG4_FIRST_SPEED_RPM: f64 = 2000.0;
pub const FIG4_LAST_SPEED_RPM: f64 = 15000.0;
/// Fig. 5: the three models at this speed.
pub const FIG5_SPEED_RPM: f64 = 8000.0;

/// The single runs of Figs. 6 and 7 (improved model): the settings the paper
/// changes from its Table 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig67Setting {
    pub speed_rpm: f64,
    pub backlash_half_um: f64,
    pub input_torque_n_m: f64,
    pub damping_ratio: f64,
    /// Fig. 6: the fractal dimensions, at `fig6_ra_um`.
    pub fig6_dims: [f64; 3],
    pub fig6_ra_um: f64,
    /// Fig. 7: the roughnesses, at `fig7_dim`.
    pub fig7_ras_um: [f64; 3],
    pub fig7_dim: f64,
}

/// b0 = 10 µm, T_M = 30 N m, ξ = 0.1, 7500 rpm.
pub const FIG67: Fig67Setting = Fig67Setting {
    speed_rpm: 7500.0,
    backlash_half_um: 10.0,
    input_torque_n_m: 30.0,
    damping_ratio: 0.1,
    fig6_dims: [1.1, 1.5, 1.9],
    fig6_ra_um: 0.8,
    fig7_ras_um: [0.8, 1.6, 3.2],
    fig7_dim: 1.1,
};

/// Every statement, in the order the report numbers them (Fig. 4 and
/// conclusion 2 from the sweep, then Figs. 5, 6, 7 and conclusion 3).
pub const STATEMENTS: &[Statement] = &[
    Statement {
        id: "fig4.onset.traditional",
        text: "the traditional model enters chaos at",
        paper: PaperValue::Numbers(&[3360.0]),
        paper_text: "3360 rpm",
        measure: Measure::ChaosOnset(T),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.onset.compared",
        text: "the compared model enters chaos at",
        paper: PaperValue::Numbers(&[2960.0]),
        paper_text: "2960 rpm",
        measure: Measure::ChaosOnset(C),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.onset.improved",
        text: "the improved model enters chaos at",
        paper: PaperValue::Numbers(&[3340.0]),
        paper_text: "3340 rpm",
        measure: Measure::ChaosOnset(I),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.onset.compared_before_traditional",
        text: "dynamic pressure angle and centre distance make chaos come earlier (Ω2 < Ω3)",
        paper_text: "2960 < 3360 rpm",
        unit: Unit::Rpm,
        measure: Measure::ChaosEarlier { model: C, than: T },
        ..TREND
    },
    Statement {
        id: "fig4.onset.friction_delays",
        text: "friction suppresses chaos: the improved model enters chaos later than the compared one (Ω1 > Ω2)",
        paper_text: "3340 > 2960 rpm",
        unit: Unit::Rpm,
        measure: Measure::ChaosLater { model: I, than: C },
        ..TREND
    },
    Statement {
        id: "fig4.full_surface.compared",
        text: "the compared model keeps 100 % tooth-surface meshing over",
        paper: PaperValue::Numbers(&[2520.0]),
        paper_text: "2000–2520 rpm",
        same_trend: SameTrend::AtLeast,
        measure: Measure::FullSurfaceTo(C),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.full_surface.improved",
        text: "the improved model keeps 100 % tooth-surface meshing over",
        paper: PaperValue::Numbers(&[2520.0]),
        paper_text: "2000–2520 rpm",
        same_trend: SameTrend::AtLeast,
        measure: Measure::FullSurfaceTo(I),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.surface_share.traditional.2000",
        text: "tooth-surface share of the traditional model at 2000 rpm",
        paper: PaperValue::Numbers(&[0.99747]),
        paper_text: "99.747 %",
        unit: Unit::Share,
        tolerance: Tolerance::Absolute(0.001),
        measure: Measure::SurfaceShareAt {
            model: T,
            speed_rpm: 2000.0,
        },
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.surface_share.traditional.2520",
        text: "tooth-surface share of the traditional model at 2520 rpm",
        paper: PaperValue::Numbers(&[0.98672]),
        paper_text: "98.672 %",
        unit: Unit::Share,
        tolerance: Tolerance::Absolute(0.001),
        measure: Measure::SurfaceShareAt {
            model: T,
            speed_rpm: 2520.0,
        },
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.full_surface.traditional_never",
        text: "the traditional model never has 100 % tooth-surface meshing over 2000–2520 rpm",
        paper_text: "never",
        unit: Unit::Rpm,
        measure: Measure::NeverFullSurface {
            model: T,
            up_to_rpm: 2520.0,
        },
        ..TREND
    },
    // The paper's back-contact shares are quoted, not scored: the speed decides.
    Statement {
        id: "fig4.first_back.traditional",
        text: "tooth-back meshing first appears in the traditional model at",
        paper: PaperValue::Numbers(&[9280.0]),
        paper_text: "9280 rpm (0.3906 %)",
        measure: Measure::FirstBackContact(T),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.first_back.compared",
        text: "tooth-back meshing first appears in the compared model at",
        paper: PaperValue::Numbers(&[6040.0]),
        paper_text: "6040 rpm (0.0260 %)",
        measure: Measure::FirstBackContact(C),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.first_back.improved",
        text: "tooth-back meshing first appears in the improved model at",
        paper: PaperValue::Numbers(&[6080.0]),
        paper_text: "6080 rpm (0.0234 %)",
        measure: Measure::FirstBackContact(I),
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.first_back.earlier_with_dynamic_geometry",
        text: "tooth-back meshing appears earlier in the compared and improved models than in the traditional one",
        paper_text: "6040, 6080 < 9280 rpm",
        unit: Unit::Rpm,
        measure: Measure::BackContactEarlier {
            models: [C, I],
            than: T,
        },
        ..TREND
    },
    Statement {
        id: "fig4.high_window.traditional",
        text: "the traditional model leaves chaos for a multi-period window and re-enters chaos at",
        paper: PaperValue::Numbers(&[13800.0, 14040.0]),
        paper_text: "13800 and 14040 rpm",
        same_trend: SameTrend::Exists,
        measure: Measure::ReturnToChaos {
            model: T,
            above_rpm: 13000.0,
        },
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.high_window.compared",
        text: "the compared model leaves chaos for a multi-period window and re-enters chaos at",
        paper: PaperValue::Numbers(&[14240.0, 14480.0]),
        paper_text: "14240 and 14480 rpm",
        same_trend: SameTrend::Exists,
        measure: Measure::ReturnToChaos {
            model: C,
            above_rpm: 13000.0,
        },
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.high_window.improved",
        text: "the improved model leaves chaos for a multi-period window and re-enters chaos at",
        paper: PaperValue::Numbers(&[14160.0, 14480.0]),
        paper_text: "14160 and 14480 rpm",
        same_trend: SameTrend::Exists,
        measure: Measure::ReturnToChaos {
            model: I,
            above_rpm: 13000.0,
        },
        ..SPEED_VALUE
    },
    Statement {
        id: "fig4.ldmf.friction_raises",
        text: "friction raises the LDMF overall (improved above compared)",
        paper_text: "higher overall",
        tolerance: MARGIN,
        measure: Measure::MeanLdmfHigher { model: I, than: C },
        ..TREND
    },
    Statement {
        id: "fig4.dte.dynamic_geometry_raises",
        text: "the DTE of the compared and improved models is larger than the traditional model's",
        paper_text: "larger",
        unit: Unit::Micrometre,
        measure: Measure::MeanDteHigher {
            models: [C, I],
            than: T,
        },
        ..TREND
    },
    Statement {
        id: "conclusion2.dte_velocity_drops",
        figure: Figure::Conclusion(2),
        text: "with friction the velocity of the DTE drops significantly",
        paper_text: "drops",
        unit: Unit::MetrePerSecond,
        tolerance: MARGIN,
        measure: Measure::MeanDteRateLower { model: I, than: C },
        ..TREND
    },
    Statement {
        id: "conclusion2.alpha_rises",
        figure: Figure::Conclusion(2),
        text: "with friction the amplitude of the dynamic pressure angle increases",
        paper_text: "increases",
        unit: Unit::Degree,
        tolerance: MARGIN,
        measure: Measure::MeanAlphaHigher { model: I, than: C },
        ..TREND
    },
    Statement {
        id: "conclusion2.friction_suppresses_chaos",
        figure: Figure::Conclusion(2),
        text: "friction suppresses the chaotic motion (fewer chaotic speeds, improved against compared)",
        paper_text: "suppressed",
        unit: Unit::Count,
        // Counts of members: a difference within twice its Poisson spread is none.
        tolerance: Tolerance::CountingSpreads(2.0),
        measure: Measure::FewerChaotic { model: I, than: C },
        ..TREND
    },
    Statement {
        id: "conclusion2.improved_chaos_earlier",
        figure: Figure::Conclusion(2),
        text: "the improved model enters chaos earlier than the traditional one",
        paper_text: "3340 < 3360 rpm",
        unit: Unit::Rpm,
        measure: Measure::ChaosEarlier { model: I, than: T },
        ..TREND
    },
    Statement {
        id: "fig5.traditional_quasi_periodic",
        figure: Figure::Fig(5),
        kind: Kind::Value,
        text: "at 8000 rpm the traditional model's response is quasi-periodic",
        paper: PaperValue::Class(ClassPattern::QuasiPeriodic),
        paper_text: "quasi-periodic",
        measure: Measure::Class(T),
        ..TREND
    },
    Statement {
        id: "fig5.compared_more_dispersed",
        figure: Figure::Fig(5),
        text: "the compared model's Poincaré points are more dispersed than the traditional model's",
        paper_text: "more dispersed",
        unit: Unit::Micrometre,
        measure: Measure::MoreDispersed { model: C, than: T },
        ..TREND
    },
    Statement {
        id: "fig5.improved_multi_period",
        figure: Figure::Fig(5),
        kind: Kind::Value,
        text: "with friction the response becomes approximately multi-periodic",
        paper: PaperValue::Class(ClassPattern::MultiPeriodic),
        paper_text: "approximately multi-cycle",
        measure: Measure::Class(I),
        ..TREND
    },
    Statement {
        id: "fig5.traditional_alpha_constant",
        figure: Figure::Fig(5),
        text: "the traditional model's pressure angle is constant, the compared model's varies",
        paper_text: "constant / varying",
        unit: Unit::Degree,
        measure: Measure::AlphaConstantAndVarying {
            constant: T,
            varying: C,
        },
        ..TREND
    },
    Statement {
        id: "fig6.dte_amplitude",
        figure: Figure::Fig(6),
        kind: Kind::Value,
        text: "DTE amplitude (peak-to-peak) for D = 1.1 / 1.5 / 1.9",
        paper: PaperValue::Numbers(&[41.3107, 42.3190, 45.4078]),
        paper_text: "41.3107 / 42.3190 / 45.4078 µm",
        unit: Unit::Micrometre,
        tolerance: Tolerance::Relative(0.05),
        same_trend: SameTrend::SameDirection,
        measure: Measure::DtePpAlong(Series::Dim),
    },
    Statement {
        id: "fig6.alpha_amplitude",
        figure: Figure::Fig(6),
        kind: Kind::Value,
        text: "pressure-angle amplitude (peak-to-peak) for D = 1.1 / 1.5 / 1.9",
        paper: PaperValue::Numbers(&[0.0097, 0.0102, 0.0105]),
        paper_text: "0.0097 / 0.0102 / 0.0105 °",
        unit: Unit::Degree,
        tolerance: Tolerance::Relative(0.05),
        same_trend: SameTrend::SameDirection,
        measure: Measure::AlphaPpAlong(Series::Dim),
    },
    Statement {
        id: "fig6.poincare_disperse",
        figure: Figure::Fig(6),
        text: "as D increases the Poincaré points gradually disperse",
        paper_text: "disperse",
        unit: Unit::Micrometre,
        measure: Measure::SpreadRisesAlong(Series::Dim),
        ..TREND
    },
    Statement {
        id: "fig7.lle",
        figure: Figure::Fig(7),
        kind: Kind::Value,
        text: "largest Lyapunov exponent for Ra = 0.8 / 1.6 / 3.2 µm (unit not given)",
        paper: PaperValue::Numbers(&[-2.2143, 4.2156, 5.4352]),
        paper_text: "-2.2143 / 4.2156 / 5.4352",
        unit: Unit::NotGiven,
        tolerance: Tolerance::Relative(0.1),
        same_trend: SameTrend::SignsAndIncreasing,
        measure: Measure::LleAlong(Series::Ra),
    },
    Statement {
        id: "fig7.alpha_rises",
        figure: Figure::Fig(7),
        text: "the pressure-angle amplitude increases with the roughness",
        paper_text: "increases",
        unit: Unit::Degree,
        measure: Measure::AlphaRisesAlong(Series::Ra),
        ..TREND
    },
    Statement {
        id: "fig7.regular_to_chaotic",
        figure: Figure::Fig(7),
        text: "as Ra increases the response changes from quasi-multi-periodic to chaotic",
        paper_text: "quasi-multi-periodic → chaotic",
        measure: Measure::RegularToChaoticAlong(Series::Ra),
        ..TREND
    },
    Statement {
        id: "conclusion3.stability_falls",
        figure: Figure::Conclusion(3),
        text: "the stability of the response falls as Ra and D increase (LLE rises)",
        paper_text: "falls with both",
        unit: Unit::PerSecond,
        measure: Measure::LleRisesAlongBoth,
        ..TREND
    },
    Statement {
        id: "conclusion3.roughness_matters_more",
        figure: Figure::Conclusion(3),
        text: "roughness changes the stability more than the fractal dimension",
        paper_text: "Ra more than D",
        unit: Unit::PerSecond,
        measure: Measure::LleSpanRaOverDim,
        ..TREND
    },
];

/// The statement with this id.
pub fn statement(id: &str) -> Option<&'static Statement> {
    STATEMENTS.iter().find(|s| s.id == id)
}

/// The statements whose measure reads `source`, in the table's order.
pub fn statements_of(source: Source) -> impl Iterator<Item = &'static Statement> {
    STATEMENTS
        .iter()
        .filter(move |s| s.measure.source() == source)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_every_source_has_statements() {
        let mut ids: Vec<&str> = STATEMENTS.iter().map(|s| s.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), STATEMENTS.len());
        assert!(STATEMENTS
            .iter()
            .all(|s| !s.id.is_empty() && !s.text.is_empty() && !s.paper_text.is_empty()));
        for source in [
            Source::Fig4,
            Source::Fig5,
            Source::Fig6,
            Source::Fig7,
            Source::Figs6And7,
        ] {
            assert!(statements_of(source).next().is_some(), "{source:?}");
        }
    }

    /// The numbers scored are the numbers printed: each appears in the
    /// paper's text (shares in %).
    #[test]
    fn every_scored_number_is_in_the_printed_paper_value() {
        for s in STATEMENTS {
            let PaperValue::Numbers(values) = s.paper else {
                continue;
            };
            let printed: Vec<f64> = s
                .paper_text
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
                .filter_map(|t| t.parse().ok())
                .collect();
            let scale = if s.unit == Unit::Share { 100.0 } else { 1.0 };
            for v in values {
                assert!(
                    printed
                        .iter()
                        .any(|p| (p - scale * v).abs() <= 1e-9 * p.abs().max(1.0)),
                    "{}: {v} not in {:?}",
                    s.id,
                    s.paper_text
                );
            }
        }
    }

    /// Numbers come with a numeric tolerance, relations and classes without.
    #[test]
    fn tolerances_fit_what_the_paper_gives() {
        for s in STATEMENTS {
            let numeric = matches!(
                s.tolerance,
                Tolerance::SpeedSteps(_) | Tolerance::Absolute(_) | Tolerance::Relative(_)
            );
            match s.paper {
                PaperValue::Numbers(values) => {
                    assert!(numeric && !values.is_empty(), "{}", s.id);
                    assert_eq!(s.kind, Kind::Value, "{}", s.id);
                }
                PaperValue::Class(_) => {
                    assert_eq!(s.tolerance, Tolerance::Holds, "{}", s.id);
                    assert_eq!(s.same_trend, SameTrend::Never, "{}", s.id);
                }
                PaperValue::Relation => {
                    assert!(!numeric, "{}", s.id);
                    assert_eq!(s.kind, Kind::Trend, "{}", s.id);
                    assert_eq!(s.same_trend, SameTrend::Never, "{}", s.id);
                }
            }
        }
    }

    #[test]
    fn the_table_is_ordered_by_source() {
        let order = |s: &Statement| s.measure.source() as u8;
        assert!(STATEMENTS.windows(2).all(|w| order(&w[0]) <= order(&w[1])));
    }
}

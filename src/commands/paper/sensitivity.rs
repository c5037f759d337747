//! How the improved model's chaos onset and first back contact (the paper's
//! 3340 and 6080 rpm) move with the values the paper leaves out: the
//! static-transmission-error amplitude A_e over 5–40 µm (a 2D map over
//! speed × A_e), the stiffness wave and the friction law.

use std::path::Path;

use anyhow::{Context, Result};

use gearsweep::model::friction::FrictionLaw;
use gearsweep::model::stiffness::StiffnessWave;
use gearsweep::model::{Config, Variant};
use gearsweep::output::colour::Scale;
use gearsweep::output::figure::FigureStyle;
use gearsweep::output::sweep_plot::heatmap;
use gearsweep::paper::observe::rpm;
use gearsweep::paper::statement;
use gearsweep::paper::statements::{FIG4_FIRST_SPEED_RPM, FIG4_LAST_SPEED_RPM};
use gearsweep::sweep::along::{chaos_onset, first_back_contact, AxisPoints};
use gearsweep::sweep::{parse_axis, Backend, Grid, Outcome, RunPlan, Sweep, SweepAxis};

use crate::cli::UsageError;
use crate::commands::out::outln;

/// One alternative of a value the paper leaves out, for the sensitivity study.
struct Alternative {
    label: String,
    config: Config,
}

/// The improved model along speed for `config`: chaos onset, first back
/// contact, and each member's class code and back share (for the map).
struct Line {
    onset: Option<f64>,
    back: Option<f64>,
    classes: Vec<f64>,
    back_shares: Vec<f64>,
}

fn improved_line(config: &Config, speeds: &[f64], backend: &mut dyn Backend) -> Result<Line> {
    config.validate().map_err(UsageError::from)?;
    let grid = Grid::along_speed(vec![Variant::Improved], speeds.to_vec(), config)
        .map_err(UsageError::from)?;
    // No DTE series: the study reads classes and shares, not spectra.
    let plan = RunPlan::new(config, 100, 100).with_lyapunov(config, true);
    let sweep = Sweep::from_plan(grid, config.clone(), plan)
        .map_err(UsageError::from)?
        .with_stop(crate::commands::stop::token());
    let mut along = AxisPoints::new(SweepAxis::SPEED);
    match sweep.run(backend, &mut [&mut along], &|_| {})? {
        Outcome::Complete => {}
        Outcome::Interrupted => anyhow::bail!("the sensitivity sweep was interrupted"),
    }
    let mut points = along.points;
    points.sort_by(|a, b| a.value.total_cmp(&b.value));
    Ok(Line {
        onset: chaos_onset(&points, Variant::Improved),
        back: first_back_contact(&points, Variant::Improved).map(|b| b.value),
        classes: points
            .iter()
            .map(|p| p.class.code(config.analysis.period_limit) as f64)
            .collect(),
        back_shares: points.iter().map(|p| p.shares[2]).collect(),
    })
}

/// The paper's improved-model onset and first back contact, rpm.
fn paper_landmarks() -> (f64, f64) {
    let first = |id: &str| {
        statement(id)
            .and_then(|s| s.numbers().first().copied())
            .unwrap_or(f64::NAN)
    };
    (
        first("fig4.onset.improved"),
        first("fig4.first_back.improved"),
    )
}

/// Runs the study into `out/sensitivity/` and returns the report's section.
pub(super) fn sensitivity(
    out: &Path,
    backend: &mut dyn Backend,
    speed_step: f64,
    style: &FigureStyle,
) -> Result<String> {
    let dir = out.join("sensitivity");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let step = (5.0 * speed_step).max(100.0);
    let speeds = parse_axis(
        SweepAxis::SPEED,
        &format!("{FIG4_FIRST_SPEED_RPM}:{FIG4_LAST_SPEED_RPM}:{step}"),
    )
    .map_err(UsageError::from)?;
    let amplitudes: Vec<f64> = (1..=8).map(|i| 5.0 * i as f64).collect();
    outln!(
        "  sensitivity: improved model, {} speeds × {} values of A_e, and the stiffness wave and friction law",
        speeds.len(),
        amplitudes.len()
    );
    let mut lines = Vec::new();
    for &ae in &amplitudes {
        let mut c = Config::default();
        c.run.model = Variant::Improved;
        c.mesh.ste_amplitude_um = ae;
        lines.push((ae, improved_line(&c, &speeds, backend)?));
    }
    amplitude_maps((&dir, style), &speeds, &amplitudes, &lines)?;
    let mut alt_lines = Vec::new();
    for alt in alternatives() {
        let mut c = alt.config;
        c.run.model = Variant::Improved;
        alt_lines.push((alt.label, improved_line(&c, &speeds, backend)?));
    }
    Ok(section(step, &lines, &alt_lines))
}

/// The maps over speed × A_e of the class and of the back-contact share.
fn amplitude_maps(
    (dir, style): (&Path, &FigureStyle),
    speeds: &[f64],
    amplitudes: &[f64],
    lines: &[(f64, Line)],
) -> Result<()> {
    let period_limit = Config::default().analysis.period_limit;
    let stack = |f: &dyn Fn(&Line) -> &Vec<f64>| -> Vec<f64> {
        lines
            .iter()
            .flat_map(|(_, l)| f(l).iter().copied())
            .collect()
    };
    let classes = stack(&|l| &l.classes);
    let base = Config::default();
    let conditions = format!(
        "improved model, {}, {} + {} cycles",
        gearsweep::output::run_plot::surface(&base),
        base.run.transient_cycles,
        base.run.recorded_cycles
    );
    let labels = (SweepAxis::SPEED.label(), "STE amplitude Aₑ (µm)");
    heatmap(
        (dir, "map_ste_amplitude_class", style),
        format!("Response class over speed and Aₑ, {conditions}"),
        labels,
        (speeds, amplitudes),
        &classes,
        (Scale::Classes { period_limit }, "response class"),
    )?;
    let backs: Vec<f64> = stack(&|l| &l.back_shares)
        .iter()
        .map(|b| 100.0 * b)
        .collect();
    let hi = backs.iter().copied().fold(0.0, f64::max);
    heatmap(
        (dir, "map_ste_amplitude_back_share", style),
        format!("Back-contact share over speed and Aₑ, {conditions}"),
        labels,
        (speeds, amplitudes),
        &backs,
        (
            Scale::Linear {
                lo: 0.0,
                hi: hi.max(1e-4),
            },
            "back-contact share (% of recorded steps)",
        ),
    )?;
    Ok(())
}

/// The harmonic stiffness wave and Coulomb friction at μ = 0.05 and 0.1.
fn alternatives() -> Vec<Alternative> {
    let mut alternatives = Vec::new();
    let mut harmonic = Config::default();
    harmonic.mesh.stiffness_wave = StiffnessWave::Harmonic;
    alternatives.push(Alternative {
        label: "harmonic stiffness wave (A_e 20 µm)".to_string(),
        config: harmonic,
    });
    for mu in [0.05, 0.1] {
        let mut c = Config::default();
        c.friction.law = FrictionLaw::Constant;
        c.friction.coefficient = mu;
        alternatives.push(Alternative {
            label: format!("Coulomb friction μ = {mu} (A_e 20 µm)"),
            config: c,
        });
    }
    alternatives
}

/// The report's section "Values the paper leaves out".
fn section(step: f64, lines: &[(f64, Line)], alt_lines: &[(String, Line)]) -> String {
    let (paper_onset, paper_back) = paper_landmarks();
    let mut text = format!(
        "## Values the paper leaves out\n\n\
The chaos onset and the first back contact depend on values the paper does not give \
(docs/MODEL.md, \"Values the paper leaves out\"). The improved model along speed ({step} rpm \
steps), with the defaults but for the one value varied; the paper's values are {paper_onset} rpm (chaos) \
and {paper_back} rpm (back contact). Maps over speed × A_e: `sensitivity/map_ste_amplitude_class.png`, \
`sensitivity/map_ste_amplitude_back_share.png`.\n\n\
| value varied | chaos onset | first back contact |\n|---|---|---|\n"
    );
    for (ae, l) in lines {
        text.push_str(&format!(
            "| A_e = {ae} µm{} | {} | {} |\n",
            if *ae == 20.0 { " (default)" } else { "" },
            rpm(l.onset),
            rpm(l.back)
        ));
    }
    for (label, l) in alt_lines {
        text.push_str(&format!(
            "| {label} | {} | {} |\n",
            rpm(l.onset),
            rpm(l.back)
        ));
    }
    let near = |v: Option<f64>, p: f64| v.is_some_and(|v| (v - p).abs() <= step);
    let matches = |l: &Line| near(l.onset, paper_onset) || near(l.back, paper_back);
    let landmarks = |l: &Line| format!("onset {}, back contact {}", rpm(l.onset), rpm(l.back));
    let matching: Vec<String> = lines
        .iter()
        .filter(|(_, l)| matches(l))
        .map(|(ae, l)| format!("A_e = {ae} µm ({})", landmarks(l)))
        .chain(
            alt_lines
                .iter()
                .filter(|(_, l)| matches(l))
                .map(|(label, l)| format!("{label} ({})", landmarks(l))),
        )
        .collect();
    text.push_str(&format!(
        "\nA step of {step} rpm can step over a window narrower than it, so a row need not show \
Fig. 4's narrow features (compare the default's first back contact there). \
Within one step ({step} rpm) of either of the paper's values: {}.\n\n",
        if matching.is_empty() {
            "none of these".to_string()
        } else {
            matching.join("; ")
        }
    ));
    text
}

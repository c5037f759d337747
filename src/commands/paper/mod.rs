//! `gearsweep paper`: regenerates the paper's Figs. 4–7 from the defaults of
//! docs/MODEL.md (nothing tuned per figure), and sets every quantitative
//! statement of the paper beside ours with a verdict: `numbers.json` (every
//! number), `REPRODUCTION.md` (the table, the conclusions, the runtimes), the
//! PNGs and one MCAP per figure.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::Serialize;

use gearsweep::analysis::classify::{classify, ResponseClass};
use gearsweep::analysis::lyapunov::largest_lyapunov;
use gearsweep::analysis::{Summary, Trajectory};
use gearsweep::backend::cpu;
use gearsweep::model::{Config, Variant};
use gearsweep::output::plot::{simulation_plots, sweep_plots, SweepPoint};
use gearsweep::output::run_file::{now_utc, write_simulations, Provenance, SimulationRun};
use gearsweep::output::sweep_file::{Part, Status, SweepIdentity, SweepRecorder};
use gearsweep::sweep::{parse_axis, run_sweep, Grid, RunPlan, SweepAxis};

use super::{command_line, progress_bar, provenance, select_backend};
use crate::cli::{PaperArgs, UsageError};

const MODELS: [Variant; 3] = [Variant::Traditional, Variant::Compared, Variant::Improved];

/// How a statement of the paper fares against ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Reproduced,
    SameTrend,
    NotReproduced,
}

impl Verdict {
    fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::SameTrend => "same trend",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// One statement of the paper beside ours.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    pub id: String,
    pub figure: String,
    /// "value" (a number to match) or "trend" (an ordering or a direction).
    pub kind: String,
    pub statement: String,
    pub paper: String,
    pub ours: String,
    pub verdict: Verdict,
    pub reason: String,
}

#[allow(clippy::too_many_arguments)]
fn claim(
    id: &str,
    figure: &str,
    kind: &str,
    statement: &str,
    paper: String,
    ours: String,
    verdict: Verdict,
    reason: String,
) -> Claim {
    Claim {
        id: id.to_string(),
        figure: figure.to_string(),
        kind: kind.to_string(),
        statement: statement.to_string(),
        paper,
        ours,
        verdict,
        reason,
    }
}

/// A number within `tolerance` (absolute) of the paper's: reproduced.
fn value_verdict(ours: Option<f64>, paper: f64, tolerance: f64) -> Verdict {
    match ours {
        Some(v) if (v - paper).abs() <= tolerance => Verdict::Reproduced,
        _ => Verdict::NotReproduced,
    }
}

fn trend_verdict(holds: bool) -> Verdict {
    if holds {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

/// A relation measured by `gain` (> 0 when it holds) on a `scale`: reproduced
/// beyond 10 % of the scale, the same trend beyond 1 %, otherwise not (a
/// difference of a percent is within what another speed step or another
/// orbit of a multistable member changes).
fn margin_verdict(gain: f64, scale: f64) -> Verdict {
    let relative = gain / scale.abs().max(f64::MIN_POSITIVE);
    if relative > 0.10 {
        Verdict::Reproduced
    } else if relative > 0.01 {
        Verdict::SameTrend
    } else {
        Verdict::NotReproduced
    }
}

fn rpm(v: Option<f64>) -> String {
    v.map(|s| format!("{s} rpm"))
        .unwrap_or_else(|| "none".to_string())
}

/// One member of the Fig. 4 sweep, as the claims need it.
struct Row {
    model: Variant,
    speed: f64,
    shares: [f64; 3],
    ldmf: f64,
    class: ResponseClass,
    dte_pp: f64,
    rate_pp: f64,
    alpha_pp: f64,
}

fn rows_of(rows: &[Row], model: Variant) -> Vec<&Row> {
    let mut out: Vec<&Row> = rows.iter().filter(|r| r.model == model).collect();
    out.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    out
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

/// First speed classed chaotic.
fn onset(rows: &[&Row]) -> Option<f64> {
    rows.iter()
        .find(|r| r.class == ResponseClass::Chaotic)
        .map(|r| r.speed)
}

/// The last speed of the run of 100 % tooth-surface contact from the first speed.
fn full_surface_to(rows: &[&Row]) -> Option<f64> {
    rows.iter()
        .take_while(|r| r.shares[0] >= 1.0)
        .last()
        .map(|r| r.speed)
}

fn first_back(rows: &[&Row]) -> Option<(f64, f64)> {
    rows.iter()
        .find(|r| r.shares[2] > 0.0)
        .map(|r| (r.speed, r.shares[2]))
}

fn share_at(rows: &[&Row], speed: f64) -> Option<f64> {
    rows.iter()
        .find(|r| (r.speed - speed).abs() < 1e-9)
        .map(|r| r.shares[0])
}

/// Above 13,000 rpm: where the last non-chaotic window before a return to
/// chaos starts, and where chaos returns ((None, None) without one).
fn high_speed_window(rows: &[&Row]) -> (Option<f64>, Option<f64>) {
    let high: Vec<&&Row> = rows.iter().filter(|r| r.speed >= 13000.0).collect();
    let mut window_start = None;
    let mut result = (None, None);
    for pair in high.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if a.class == ResponseClass::Chaotic && b.class != ResponseClass::Chaotic {
            window_start = Some(b.speed);
        }
        if a.class != ResponseClass::Chaotic && b.class == ResponseClass::Chaotic {
            if let Some(start) = window_start {
                result = (Some(start), Some(b.speed));
            }
        }
    }
    result
}

struct Context4<'a> {
    out: &'a Path,
    speed_step: f64,
    speed_max: f64,
    backend: crate::cli::BackendChoice,
}

/// Fig. 4: the three models over 2000–15000 rpm, with the Lyapunov shadow.
fn fig4(ctx: &Context4<'_>, claims: &mut Vec<Claim>) -> Result<()> {
    let dir = ctx.out.join("fig4");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let base = Config::default();
    let speeds = parse_axis(
        SweepAxis::Speed,
        &format!("2000:{}:{}", ctx.speed_max, ctx.speed_step),
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let grid = Grid::new(
        MODELS.to_vec(),
        speeds,
        vec![base.surface.ra_1_um],
        vec![base.surface.dim_1],
        &base,
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let plan = RunPlan::new(&base, 100, 100)
        .with_lyapunov(&base, true)
        .with_series(&base, true);
    let (mut backend, _) = select_backend(ctx.backend)?;
    let info = backend.info();
    println!(
        "  Fig. 4: {} members (3 models × {} speeds) on {} ({})",
        grid.len(),
        grid.speeds_rpm.len(),
        info.backend,
        info.adapter
    );
    let start_time = now_utc();
    let path = dir.join("fig4.mcap");
    let mut recorder = SweepRecorder::create(&path, &base, Some(SweepAxis::Speed))?;
    let mut rows = Vec::new();
    let mut points = Vec::new();
    let tolerance = base.run.poincare_tolerance;
    let bar = progress_bar(grid.len() * plan.member_steps());
    run_sweep(
        &grid,
        &base,
        &plan,
        backend.as_mut(),
        None,
        &|n| bar.inc(n),
        |record| -> Result<()> {
            let analysed = record.analyse(tolerance, &base.analysis);
            recorder.write_member(&record, &analysed, &plan)?;
            let metrics = analysed.metrics;
            rows.push(Row {
                model: record.spec.model,
                speed: record.spec.speed_rpm,
                shares: record.shares(),
                ldmf: record.ldmf(),
                class: metrics.class,
                dte_pp: record.dte_pp_um(),
                rate_pp: record.dte_rate_max_m_per_s - record.dte_rate_min_m_per_s,
                alpha_pp: record.alpha_pp_deg(),
            });
            points.push(SweepPoint::new(
                &record,
                &analysed,
                record.spec.speed_rpm,
                &plan,
            ));
            Ok(())
        },
    )?;
    bar.finish_and_clear();
    let provenance = provenance(&info, start_time);
    recorder.finish(
        &provenance,
        &SweepIdentity::new(&grid, &base, &plan),
        Part::All,
        Status::Complete,
    )?;
    sweep_plots(&dir, SweepAxis::Speed.label(), &points)?;

    let [t, c, i] = MODELS.map(|m| rows_of(&rows, m));
    let step = ctx.speed_step;
    let tol = 2.0 * step;
    let onsets = [onset(&t), onset(&c), onset(&i)];
    for ((model, paper), ours) in MODELS.iter().zip([3360.0, 2960.0, 3340.0]).zip(onsets) {
        let verdict = value_verdict(ours, paper, tol);
        claims.push(claim(
            &format!("fig4.onset.{}", model.name()),
            "4",
            "value",
            &format!("the {} model enters chaos at", model.name()),
            format!("{paper} rpm"),
            rpm(ours),
            verdict,
            match ours {
                Some(v) if verdict != Verdict::Reproduced => format!(
                    "first member classed chaotic (LLE > {} per mesh period) is {:+} rpm from the paper's",
                    Config::default().analysis.chaos_lle_per_cycle,
                    v - paper
                ),
                None => "no member classed chaotic".to_string(),
                _ => format!("within {tol} rpm (two speed steps)"),
            },
        ));
    }
    let earlier = matches!(onsets, [Some(t), Some(c), _] if c < t);
    claims.push(claim(
        "fig4.onset.compared_before_traditional",
        "4",
        "trend",
        "dynamic pressure angle and centre distance make chaos come earlier (Ω2 < Ω3)",
        "2960 < 3360 rpm".to_string(),
        format!("{} against {}", rpm(onsets[1]), rpm(onsets[0])),
        trend_verdict(earlier),
        if earlier {
            String::new()
        } else {
            "the compared model's first chaotic member is not below the traditional one's"
                .to_string()
        },
    ));
    let suppressed = matches!(onsets, [_, Some(c), Some(i)] if i > c);
    claims.push(claim(
        "fig4.onset.friction_delays",
        "4",
        "trend",
        "friction suppresses chaos: the improved model enters chaos later than the compared one (Ω1 > Ω2)",
        "3340 > 2960 rpm".to_string(),
        format!("{} against {}", rpm(onsets[2]), rpm(onsets[1])),
        trend_verdict(suppressed),
        if suppressed { String::new() } else { "the improved model's first chaotic member is not above the compared one's".to_string() },
    ));
    for (model, rows) in [(Variant::Compared, &c), (Variant::Improved, &i)] {
        let to = full_surface_to(rows);
        let ok = to.is_some_and(|v| v >= 2520.0);
        claims.push(claim(
            &format!("fig4.full_surface.{}", model.name()),
            "4",
            "value",
            &format!(
                "the {} model keeps 100 % tooth-surface meshing over",
                model.name()
            ),
            "2000–2520 rpm".to_string(),
            to.map(|v| format!("2000–{v} rpm"))
                .unwrap_or_else(|| "not at 2000 rpm".to_string()),
            if to.is_some_and(|v| (v - 2520.0).abs() <= tol) {
                Verdict::Reproduced
            } else if ok {
                Verdict::SameTrend
            } else {
                Verdict::NotReproduced
            },
            match to {
                Some(v) if (v - 2520.0).abs() <= tol => String::new(),
                Some(v) => format!("the full-contact range ends at {v} rpm"),
                None => "separation already at 2000 rpm".to_string(),
            },
        ));
    }
    for (speed, paper) in [(2000.0, 0.99747), (2520.0, 0.98672)] {
        let ours = share_at(&t, speed);
        claims.push(claim(
            &format!("fig4.surface_share.traditional.{speed}"),
            "4",
            "value",
            &format!("tooth-surface share of the traditional model at {speed} rpm"),
            format!("{:.3} %", 100.0 * paper),
            ours.map(|v| format!("{:.3} %", 100.0 * v))
                .unwrap_or_else(|| "-".to_string()),
            value_verdict(ours, paper, 0.001),
            ours.map(|v| {
                if (v - paper).abs() <= 0.001 {
                    String::new()
                } else {
                    format!("{:+.3} percentage points", 100.0 * (v - paper))
                }
            })
            .unwrap_or_default(),
        ));
    }
    let full_in_range: Vec<f64> = t
        .iter()
        .filter(|r| r.speed <= 2520.0 && r.shares[0] >= 1.0)
        .map(|r| r.speed)
        .collect();
    claims.push(claim(
        "fig4.full_surface.traditional_never",
        "4",
        "trend",
        "the traditional model never has 100 % tooth-surface meshing over 2000–2520 rpm",
        "never".to_string(),
        if full_in_range.is_empty() {
            "never".to_string()
        } else {
            format!(
                "100 % at {} of its {} speeds in the range",
                full_in_range.len(),
                t.iter().filter(|r| r.speed <= 2520.0).count()
            )
        },
        trend_verdict(full_in_range.is_empty()),
        String::new(),
    ));
    let backs = [first_back(&t), first_back(&c), first_back(&i)];
    for ((model, (paper_speed, paper_share)), ours) in MODELS
        .iter()
        .zip([(9280.0, 0.003906), (6040.0, 0.000260), (6080.0, 0.000234)])
        .zip(backs)
    {
        claims.push(claim(
            &format!("fig4.first_back.{}", model.name()),
            "4",
            "value",
            &format!(
                "tooth-back meshing first appears in the {} model at",
                model.name()
            ),
            format!("{paper_speed} rpm ({:.4} %)", 100.0 * paper_share),
            ours.map(|(s, f)| format!("{s} rpm ({:.4} %)", 100.0 * f))
                .unwrap_or_else(|| "none".to_string()),
            value_verdict(ours.map(|b| b.0), paper_speed, tol),
            ours.map(|(s, _)| format!("{:+} rpm from the paper's", s - paper_speed))
                .unwrap_or_else(|| "no back contact over the sweep".to_string()),
        ));
    }
    let back_earlier = match backs {
        [t, Some((c, _)), Some((i, _))] => t.is_none_or(|(t, _)| c < t && i < t),
        _ => false,
    };
    claims.push(claim(
        "fig4.first_back.earlier_with_dynamic_geometry",
        "4",
        "trend",
        "tooth-back meshing appears earlier in the compared and improved models than in the traditional one",
        "6040, 6080 < 9280 rpm".to_string(),
        format!("{}, {} against {}", rpm(backs[1].map(|b| b.0)), rpm(backs[2].map(|b| b.0)), rpm(backs[0].map(|b| b.0))),
        trend_verdict(back_earlier),
        String::new(),
    ));
    for ((model, (paper_from, paper_again)), rows) in MODELS
        .iter()
        .zip([(13800.0, 14040.0), (14240.0, 14480.0), (14160.0, 14480.0)])
        .zip([&t, &c, &i])
    {
        let (from, again) = high_speed_window(rows);
        let verdict = match (from, again) {
            (Some(f), Some(a))
                if (f - paper_from).abs() <= tol && (a - paper_again).abs() <= tol =>
            {
                Verdict::Reproduced
            }
            (Some(_), Some(_)) => Verdict::SameTrend,
            _ => Verdict::NotReproduced,
        };
        claims.push(claim(
            &format!("fig4.high_window.{}", model.name()),
            "4",
            "value",
            &format!(
                "the {} model leaves chaos for a multi-period window and re-enters chaos at",
                model.name()
            ),
            format!("{paper_from} and {paper_again} rpm"),
            match (from, again) {
                (Some(f), Some(a)) => format!("{f} and {a} rpm"),
                _ => "no such window above 13,000 rpm".to_string(),
            },
            verdict,
            match verdict {
                Verdict::NotReproduced => {
                    "no chaotic → non-chaotic → chaotic sequence above 13,000 rpm".to_string()
                }
                Verdict::SameTrend => "a window exists, at other speeds".to_string(),
                Verdict::Reproduced => String::new(),
            },
        ));
    }
    let (ldmf_c, ldmf_i) = (
        mean(c.iter().map(|r| r.ldmf)),
        mean(i.iter().map(|r| r.ldmf)),
    );
    let above = i.iter().zip(&c).filter(|(a, b)| a.ldmf > b.ldmf).count();
    claims.push(claim(
        "fig4.ldmf.friction_raises",
        "4",
        "trend",
        "friction raises the LDMF overall (improved above compared)",
        "higher overall".to_string(),
        format!(
            "mean {ldmf_i:.3} against {ldmf_c:.3}; higher at {above} of {} speeds",
            i.len()
        ),
        margin_verdict(ldmf_i - ldmf_c, ldmf_c),
        String::new(),
    ));
    let (pp_t, pp_c, pp_i) = (
        mean(t.iter().map(|r| r.dte_pp)),
        mean(c.iter().map(|r| r.dte_pp)),
        mean(i.iter().map(|r| r.dte_pp)),
    );
    claims.push(claim(
        "fig4.dte.dynamic_geometry_raises",
        "4",
        "trend",
        "the DTE of the compared and improved models is larger than the traditional model's",
        "larger".to_string(),
        format!("mean p-p {pp_c:.3} and {pp_i:.3} against {pp_t:.3} µm"),
        trend_verdict(pp_c > pp_t && pp_i > pp_t),
        String::new(),
    ));
    let (rate_c, rate_i) = (
        mean(c.iter().map(|r| r.rate_pp)),
        mean(i.iter().map(|r| r.rate_pp)),
    );
    claims.push(claim(
        "conclusion2.dte_velocity_drops",
        "conclusion 2",
        "trend",
        "with friction the velocity of the DTE drops significantly",
        "drops".to_string(),
        format!(
            "mean p-p of dq/dt {rate_i:.4} against {rate_c:.4} m/s ({:+.1} %)",
            100.0 * (rate_i / rate_c - 1.0)
        ),
        margin_verdict(rate_c - rate_i, rate_c),
        if rate_i < 0.9 * rate_c {
            String::new()
        } else {
            "less than a 10 % drop".to_string()
        },
    ));
    let (alpha_c, alpha_i) = (
        mean(c.iter().map(|r| r.alpha_pp)),
        mean(i.iter().map(|r| r.alpha_pp)),
    );
    claims.push(claim(
        "conclusion2.alpha_rises",
        "conclusion 2",
        "trend",
        "with friction the amplitude of the dynamic pressure angle increases",
        "increases".to_string(),
        format!("mean α p-p {alpha_i:.5}° against {alpha_c:.5}°"),
        margin_verdict(alpha_i - alpha_c, alpha_c),
        String::new(),
    ));
    let chaotic = |rows: &[&Row]| {
        rows.iter()
            .filter(|r| r.class == ResponseClass::Chaotic)
            .count()
    };
    let (n_c, n_i) = (chaotic(&c), chaotic(&i));
    claims.push(claim(
        "conclusion2.friction_suppresses_chaos",
        "conclusion 2",
        "trend",
        "friction suppresses the chaotic motion (fewer chaotic speeds, improved against compared)",
        "suppressed".to_string(),
        format!("{n_i} chaotic speeds against {n_c} of {}", i.len()),
        // Counts of members: a difference within twice its Poisson spread is none.
        trend_verdict(n_c as f64 - n_i as f64 > 2.0 * ((n_c + n_i) as f64).sqrt()),
        if n_c as f64 - n_i as f64 > 2.0 * ((n_c + n_i) as f64).sqrt() {
            String::new()
        } else {
            format!(
                "a difference of {} members is within twice its counting spread ({:.1})",
                n_c as i64 - n_i as i64,
                2.0 * ((n_c + n_i) as f64).sqrt()
            )
        },
    ));
    let i_earlier = matches!(onsets, [Some(t), _, Some(i)] if i < t);
    claims.push(claim(
        "conclusion2.improved_chaos_earlier",
        "conclusion 2",
        "trend",
        "the improved model enters chaos earlier than the traditional one",
        "3340 < 3360 rpm".to_string(),
        format!("{} against {}", rpm(onsets[2]), rpm(onsets[0])),
        trend_verdict(i_earlier),
        String::new(),
    ));
    Ok(())
}

/// One single run of Figs. 5–7 with its summary, class and LLE.
struct Single {
    label: String,
    config: Config,
    trajectory: Trajectory,
    summary: Summary,
    lyapunov: Option<gearsweep::analysis::lyapunov::Lyapunov>,
    class: ResponseClass,
}

fn single(label: &str, config: Config) -> Result<Single> {
    config.validate().map_err(|e| UsageError(e.to_string()))?;
    let trajectory = cpu::simulate::<f64>(&config)?;
    let summary = trajectory.summary(config.run.poincare_tolerance);
    let lyapunov = largest_lyapunov(&config, config.run.recorded_cycles as u64);
    let class = classify(
        summary.poincare_distinct,
        lyapunov.map(|l| l.per_cycle),
        &config.analysis,
    );
    Ok(Single {
        label: label.to_string(),
        config,
        trajectory,
        summary,
        lyapunov,
        class,
    })
}

/// Plots per run in `dir/<label>/` and one MCAP `dir/<name>.mcap` of all runs.
fn write_singles(dir: &Path, name: &str, runs: &[Single]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let start_time = now_utc();
    for run in runs {
        let title = format!(
            "{} model, {} rpm, Ra {} µm, D {}",
            run.config.run.model.name(),
            run.config.run.speed_rpm,
            run.config.surface.ra_1_um,
            run.config.surface.dim_1
        );
        simulation_plots(
            &dir.join(&run.label),
            &title,
            &run.trajectory,
            &run.summary.spectrum,
        )?;
    }
    let records: Vec<SimulationRun<'_>> = runs
        .iter()
        .map(|r| SimulationRun {
            label: &r.label,
            config: &r.config,
            trajectory: &r.trajectory,
            summary: &r.summary,
            lyapunov: r.lyapunov,
        })
        .collect();
    let provenance = Provenance {
        command_line: command_line(),
        backend: "cpu".to_string(),
        adapter: "none (CPU reference, f64)".to_string(),
        precision: "f64".to_string(),
        start_time,
        end_time: now_utc(),
    };
    write_simulations(&dir.join(format!("{name}.mcap")), &records, &provenance)?;
    Ok(())
}

/// Whether a run's Poincaré spread is above what the distinct-point tolerance
/// resolves (a period-1 orbit's residual transient is not dispersion).
fn resolvable(s: &Summary, config: &Config) -> bool {
    poincare_spread(s) > config.run.poincare_tolerance * s.dte_pp_um
}

/// The spread of a run's Poincaré q (standard deviation, µm).
fn poincare_spread(s: &Summary) -> f64 {
    let q: Vec<f64> = s.poincare.iter().map(|p| p.0).collect();
    let m = mean(q.iter().copied());
    mean(q.iter().map(|v| (v - m) * (v - m))).sqrt()
}

fn describe(run: &Single) -> String {
    format!(
        "{} ({} distinct Poincaré points; LLE {})",
        run.class.name(),
        run.summary.poincare_distinct,
        run.lyapunov
            .map(|l| format!("{:+.2} /s", l.per_second))
            .unwrap_or_else(|| "-".to_string())
    )
}

/// Fig. 5: the three models at 8000 rpm.
fn fig5(out: &Path, claims: &mut Vec<Claim>) -> Result<()> {
    println!("  Fig. 5: the three models at 8000 rpm (CPU reference)");
    let runs: Vec<Single> = MODELS
        .iter()
        .map(|&m| {
            let mut c = Config::default();
            c.run.model = m;
            c.run.speed_rpm = 8000.0;
            single(m.name(), c)
        })
        .collect::<Result<_>>()?;
    write_singles(&out.join("fig5"), "fig5", &runs)?;
    let [t, c, i] = [&runs[0], &runs[1], &runs[2]];
    claims.push(claim(
        "fig5.traditional_quasi_periodic",
        "5",
        "value",
        "at 8000 rpm the traditional model's response is quasi-periodic",
        "quasi-periodic".to_string(),
        describe(t),
        trend_verdict(t.class == ResponseClass::QuasiPeriodic),
        if t.class == ResponseClass::QuasiPeriodic {
            String::new()
        } else {
            format!("ours is {}", t.class.name())
        },
    ));
    let dispersed = c.summary.poincare_distinct > t.summary.poincare_distinct
        || (poincare_spread(&c.summary) > 2.0 * poincare_spread(&t.summary)
            && resolvable(&c.summary, &c.config));
    claims.push(claim(
        "fig5.compared_more_dispersed",
        "5",
        "trend",
        "the compared model's Poincaré points are more dispersed than the traditional model's",
        "more dispersed".to_string(),
        format!(
            "{} against {} distinct points; spread {:.2e} against {:.2e} µm",
            c.summary.poincare_distinct,
            t.summary.poincare_distinct,
            poincare_spread(&c.summary),
            poincare_spread(&t.summary)
        ),
        trend_verdict(dispersed),
        String::new(),
    ));
    let multi = matches!(i.class, ResponseClass::Periodic(_));
    claims.push(claim(
        "fig5.improved_multi_period",
        "5",
        "value",
        "with friction the response becomes approximately multi-periodic",
        "approximately multi-cycle".to_string(),
        describe(i),
        if matches!(i.class, ResponseClass::Periodic(n) if n > 1) {
            Verdict::Reproduced
        } else if multi {
            Verdict::SameTrend
        } else {
            Verdict::NotReproduced
        },
        if multi {
            String::new()
        } else {
            format!("ours is {}", i.class.name())
        },
    ));
    claims.push(claim(
        "fig5.traditional_alpha_constant",
        "5",
        "trend",
        "the traditional model's pressure angle is constant, the compared model's varies",
        "constant / varying".to_string(),
        format!(
            "α p-p {:.5}° / {:.5}°",
            t.summary.alpha_pp_deg, c.summary.alpha_pp_deg
        ),
        trend_verdict(t.summary.alpha_pp_deg == 0.0 && c.summary.alpha_pp_deg > 0.0),
        String::new(),
    ));
    Ok(())
}

/// The configuration of Figs. 6 and 7: b0 = 10 µm, T_M = 30 N m, ξ = 0.1,
/// 7500 rpm, improved model.
fn fig67_config(ra: f64, dim: f64) -> Config {
    let mut c = Config::default();
    c.run.model = Variant::Improved;
    c.run.speed_rpm = 7500.0;
    c.mesh.backlash_half_um = 10.0;
    c.load.input_torque_n_m = 30.0;
    c.mesh.damping_ratio = 0.1;
    c.surface.ra_1_um = ra;
    c.surface.ra_2_um = ra;
    c.surface.dim_1 = dim;
    c.surface.dim_2 = dim;
    c
}

fn label(prefix: &str, v: f64) -> String {
    format!("{prefix}_{}", format!("{v}").replace('.', "_"))
}

fn increasing(values: &[f64]) -> bool {
    values.windows(2).all(|w| w[1] > w[0])
}

fn list(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// A triple of amplitudes against the paper's: reproduced within 5 %, the same
/// trend when both increase.
fn amplitude_claim(
    id: &str,
    figure: &str,
    statement: &str,
    paper: &[f64],
    ours: &[f64],
    unit: &str,
    digits: usize,
) -> Claim {
    let close = paper
        .iter()
        .zip(ours)
        .all(|(p, o)| (o - p).abs() <= 0.05 * p.abs());
    let verdict = if close {
        Verdict::Reproduced
    } else if increasing(ours) == increasing(paper) {
        Verdict::SameTrend
    } else {
        Verdict::NotReproduced
    };
    claim(
        id,
        figure,
        "value",
        statement,
        format!("{} {unit}", list(paper, digits)),
        format!("{} {unit}", list(ours, digits)),
        verdict,
        match verdict {
            Verdict::Reproduced => "each within 5 %".to_string(),
            Verdict::SameTrend => "the values differ, the direction agrees".to_string(),
            Verdict::NotReproduced => "the direction differs".to_string(),
        },
    )
}

struct Stability {
    dims: Vec<Single>,
    ras: Vec<Single>,
}

fn fig6(out: &Path, claims: &mut Vec<Claim>) -> Result<Vec<Single>> {
    println!("  Fig. 6: D = 1.1, 1.5, 1.9 at 7500 rpm (CPU reference)");
    let dims = [1.1, 1.5, 1.9];
    let runs: Vec<Single> = dims
        .iter()
        .map(|&d| single(&label("d", d), fig67_config(0.8, d)))
        .collect::<Result<_>>()?;
    write_singles(&out.join("fig6"), "fig6", &runs)?;
    let dte: Vec<f64> = runs.iter().map(|r| r.summary.dte_pp_um).collect();
    let alpha: Vec<f64> = runs.iter().map(|r| r.summary.alpha_pp_deg).collect();
    claims.push(amplitude_claim(
        "fig6.dte_amplitude",
        "6",
        "DTE amplitude (peak-to-peak) for D = 1.1 / 1.5 / 1.9",
        &[41.3107, 42.3190, 45.4078],
        &dte,
        "µm",
        4,
    ));
    claims.push(amplitude_claim(
        "fig6.alpha_amplitude",
        "6",
        "pressure-angle amplitude (peak-to-peak) for D = 1.1 / 1.5 / 1.9",
        &[0.0097, 0.0102, 0.0105],
        &alpha,
        "°",
        4,
    ));
    let spread: Vec<f64> = runs.iter().map(|r| poincare_spread(&r.summary)).collect();
    claims.push(claim(
        "fig6.poincare_disperse",
        "6",
        "trend",
        "as D increases the Poincaré points gradually disperse",
        "disperse".to_string(),
        format!(
            "{} distinct points; spread {} µm",
            runs.iter()
                .map(|r| r.summary.poincare_distinct.to_string())
                .collect::<Vec<_>>()
                .join(" / "),
            spread
                .iter()
                .map(|v| format!("{v:.2e}"))
                .collect::<Vec<_>>()
                .join(" / ")
        ),
        trend_verdict(
            increasing(&spread)
                && runs
                    .iter()
                    .skip(1)
                    .all(|r| resolvable(&r.summary, &r.config)),
        ),
        String::new(),
    ));
    Ok(runs)
}

fn fig7(out: &Path, claims: &mut Vec<Claim>) -> Result<Vec<Single>> {
    println!("  Fig. 7: Ra = 0.8, 1.6, 3.2 µm at 7500 rpm (CPU reference)");
    let ras = [0.8, 1.6, 3.2];
    let runs: Vec<Single> = ras
        .iter()
        .map(|&ra| single(&label("ra", ra), fig67_config(ra, 1.1)))
        .collect::<Result<_>>()?;
    write_singles(&out.join("fig7"), "fig7", &runs)?;
    let lle_s: Vec<f64> = runs
        .iter()
        .map(|r| r.lyapunov.map_or(f64::NAN, |l| l.per_second))
        .collect();
    let lle_c: Vec<f64> = runs
        .iter()
        .map(|r| r.lyapunov.map_or(f64::NAN, |l| l.per_cycle))
        .collect();
    let paper: [f64; 3] = [-2.2143, 4.2156, 5.4352];
    let signs = lle_s
        .iter()
        .zip(paper)
        .all(|(o, p)| (o.signum() == p.signum()) && o.is_finite());
    let close = |ours: &[f64]| {
        ours.iter()
            .zip(paper)
            .all(|(o, p)| (o - p).abs() <= 0.1 * p.abs())
    };
    let verdict = if close(&lle_s) || close(&lle_c) {
        Verdict::Reproduced
    } else if signs && increasing(&lle_s) {
        Verdict::SameTrend
    } else {
        Verdict::NotReproduced
    };
    claims.push(claim(
        "fig7.lle",
        "7",
        "value",
        "largest Lyapunov exponent for Ra = 0.8 / 1.6 / 3.2 µm (unit not given)",
        list(&paper, 4),
        format!(
            "{} /s ({} per mesh period)",
            list(&lle_s, 2),
            list(&lle_c, 4)
        ),
        verdict,
        match verdict {
            Verdict::Reproduced => String::new(),
            Verdict::SameTrend => "signs and order agree, values differ".to_string(),
            Verdict::NotReproduced => "the signs or the order differ".to_string(),
        },
    ));
    let alpha: Vec<f64> = runs.iter().map(|r| r.summary.alpha_pp_deg).collect();
    claims.push(claim(
        "fig7.alpha_rises",
        "7",
        "trend",
        "the pressure-angle amplitude increases with the roughness",
        "increases".to_string(),
        format!("{} °", list(&alpha, 5)),
        trend_verdict(increasing(&alpha)),
        String::new(),
    ));
    let classes: Vec<String> = runs.iter().map(|r| r.class.name()).collect();
    let regular_to_chaotic =
        !matches!(runs[0].class, ResponseClass::Chaotic) && runs[2].class == ResponseClass::Chaotic;
    claims.push(claim(
        "fig7.regular_to_chaotic",
        "7",
        "trend",
        "as Ra increases the response changes from quasi-multi-periodic to chaotic",
        "quasi-multi-periodic → chaotic".to_string(),
        classes.join(" → "),
        trend_verdict(regular_to_chaotic),
        String::new(),
    ));
    Ok(runs)
}

/// Conclusion 3: stability falls as Ra and D rise, and Ra matters more.
fn conclusion3(s: &Stability, claims: &mut Vec<Claim>) {
    let lle = |runs: &[Single]| -> Vec<f64> {
        runs.iter()
            .map(|r| r.lyapunov.map_or(f64::NAN, |l| l.per_second))
            .collect()
    };
    let (d, r) = (lle(&s.dims), lle(&s.ras));
    claims.push(claim(
        "conclusion3.stability_falls",
        "conclusion 3",
        "trend",
        "the stability of the response falls as Ra and D increase (LLE rises)",
        "falls with both".to_string(),
        format!(
            "LLE over D: {} /s; over Ra: {} /s",
            list(&d, 2),
            list(&r, 2)
        ),
        if increasing(&d) && increasing(&r) {
            Verdict::Reproduced
        } else if increasing(&r) || increasing(&d) {
            Verdict::SameTrend
        } else {
            Verdict::NotReproduced
        },
        if increasing(&d) && increasing(&r) {
            String::new()
        } else {
            "not monotonic along both".to_string()
        },
    ));
    let (span_d, span_r) = (d[2] - d[0], r[2] - r[0]);
    claims.push(claim(
        "conclusion3.roughness_matters_more",
        "conclusion 3",
        "trend",
        "roughness changes the stability more than the fractal dimension",
        "Ra more than D".to_string(),
        format!(
            "LLE change {span_r:+.2} /s over Ra 0.8–3.2 against {span_d:+.2} /s over D 1.1–1.9"
        ),
        trend_verdict(span_r.abs() > span_d.abs()),
        String::new(),
    ));
}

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

fn improved_line(
    config: &Config,
    speeds: &[f64],
    backend: &mut dyn gearsweep::sweep::Backend,
) -> Result<Line> {
    config.validate().map_err(|e| UsageError(e.to_string()))?;
    let grid = Grid::new(
        vec![Variant::Improved],
        speeds.to_vec(),
        vec![config.surface.ra_1_um],
        vec![config.surface.dim_1],
        config,
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let plan = RunPlan::new(config, 100, 100).with_lyapunov(config, true);
    let mut rows: Vec<(f64, ResponseClass, f64)> = Vec::new();
    run_sweep(
        &grid,
        config,
        &plan,
        backend,
        None,
        &|_| {},
        |record| -> Result<()> {
            let metrics = record.metrics(config.run.poincare_tolerance, &config.analysis);
            rows.push((record.spec.speed_rpm, metrics.class, metrics.back_share));
            Ok(())
        },
    )?;
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Line {
        onset: rows
            .iter()
            .find(|r| r.1 == ResponseClass::Chaotic)
            .map(|r| r.0),
        back: rows.iter().find(|r| r.2 > 0.0).map(|r| r.0),
        classes: rows
            .iter()
            .map(|r| r.1.code(config.analysis.period_limit) as f64)
            .collect(),
        back_shares: rows.iter().map(|r| r.2).collect(),
    })
}

/// How the improved model's chaos onset and first back contact (the paper's
/// 3340 and 6080 rpm) move with the values the paper leaves out: the
/// static-transmission-error amplitude A_e over 5–40 µm (a 2D map over
/// speed × A_e), the stiffness wave and the friction law. Returns the
/// report's section.
fn sensitivity(
    out: &Path,
    backend_choice: crate::cli::BackendChoice,
    speed_step: f64,
) -> Result<String> {
    use gearsweep::model::friction::FrictionLaw;
    use gearsweep::model::stiffness::StiffnessWave;
    use gearsweep::output::colour::Scale;
    use gearsweep::output::plot::heatmap;

    let dir = out.join("sensitivity");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let step = (5.0 * speed_step).max(100.0);
    let speeds = parse_axis(SweepAxis::Speed, &format!("2000:15000:{step}"))
        .map_err(|e| UsageError(e.to_string()))?;
    let (mut backend, _) = select_backend(backend_choice)?;
    let amplitudes: Vec<f64> = (1..=8).map(|i| 5.0 * i as f64).collect();
    println!(
        "  sensitivity: improved model, {} speeds × {} values of A_e, and the stiffness wave and friction law",
        speeds.len(),
        amplitudes.len()
    );
    let mut lines = Vec::new();
    for &ae in &amplitudes {
        let mut c = Config::default();
        c.run.model = Variant::Improved;
        c.mesh.ste_amplitude_um = ae;
        lines.push((ae, improved_line(&c, &speeds, backend.as_mut())?));
    }
    let period_limit = Config::default().analysis.period_limit;
    let stack = |f: &dyn Fn(&Line) -> &Vec<f64>| -> Vec<f64> {
        lines
            .iter()
            .flat_map(|(_, l)| f(l).iter().copied())
            .collect()
    };
    let classes = stack(&|l| &l.classes);
    heatmap(
        &dir.join("map_ste_amplitude_class.png"),
        "Response class of the improved model over speed and A_e",
        SweepAxis::Speed.label(),
        "static transmission error amplitude A_e (µm)",
        (&speeds, &amplitudes),
        &classes,
        &Scale::Classes { period_limit },
        "response class",
    )?;
    let backs = stack(&|l| &l.back_shares);
    let hi = backs.iter().copied().fold(0.0, f64::max);
    heatmap(
        &dir.join("map_ste_amplitude_back_share.png"),
        "Back-contact share of the improved model over speed and A_e",
        SweepAxis::Speed.label(),
        "static transmission error amplitude A_e (µm)",
        (&speeds, &amplitudes),
        &backs,
        &Scale::Linear {
            lo: 0.0,
            hi: hi.max(1e-6),
        },
        "back-contact share",
    )?;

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
    let mut alt_lines = Vec::new();
    for alt in &alternatives {
        let mut c = alt.config.clone();
        c.run.model = Variant::Improved;
        alt_lines.push((
            alt.label.clone(),
            improved_line(&c, &speeds, backend.as_mut())?,
        ));
    }

    let mut text = format!(
        "## Values the paper leaves out\n\n\
The chaos onset and the first back contact depend on values the paper does not give \
(docs/MODEL.md, \"Values the paper leaves out\"). The improved model along speed ({step} rpm \
steps), with the defaults but for the one value varied; the paper's values are 3340 rpm (chaos) \
and 6080 rpm (back contact). Maps over speed × A_e: `sensitivity/map_ste_amplitude_class.png`, \
`sensitivity/map_ste_amplitude_back_share.png`.\n\n\
| value varied | chaos onset | first back contact |\n|---|---|---|\n"
    );
    for (ae, l) in &lines {
        text.push_str(&format!(
            "| A_e = {ae} µm{} | {} | {} |\n",
            if *ae == 20.0 { " (default)" } else { "" },
            rpm(l.onset),
            rpm(l.back)
        ));
    }
    for (label, l) in &alt_lines {
        text.push_str(&format!(
            "| {label} | {} | {} |\n",
            rpm(l.onset),
            rpm(l.back)
        ));
    }
    let near = |v: Option<f64>, p: f64| v.is_some_and(|v| (v - p).abs() <= step);
    let matching: Vec<String> = lines
        .iter()
        .filter(|(_, l)| near(l.onset, 3340.0) || near(l.back, 6080.0))
        .map(|(ae, l)| {
            format!(
                "A_e = {ae} µm (onset {}, back contact {})",
                rpm(l.onset),
                rpm(l.back)
            )
        })
        .chain(
            alt_lines
                .iter()
                .filter(|(_, l)| near(l.onset, 3340.0) || near(l.back, 6080.0))
                .map(|(label, l)| {
                    format!(
                        "{label} (onset {}, back contact {})",
                        rpm(l.onset),
                        rpm(l.back)
                    )
                }),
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
    Ok(text)
}

/// Runtimes of every backend that ran into this directory (s per figure).
fn update_runtimes(
    out: &Path,
    backend: &str,
    seconds: &BTreeMap<String, f64>,
) -> Result<BTreeMap<String, BTreeMap<String, f64>>> {
    let path = out.join("runtimes.json");
    let mut all: BTreeMap<String, BTreeMap<String, f64>> = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    all.insert(backend.to_string(), seconds.clone());
    std::fs::write(&path, serde_json::to_string_pretty(&all)?)
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(all)
}

fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".to_string())
}

/// Text of `REPRODUCTION.md`, from the claims and the runtimes.
fn report(
    claims: &[Claim],
    runtimes: &BTreeMap<String, BTreeMap<String, f64>>,
    backend: &str,
    speed_step: f64,
) -> String {
    let mut s = String::new();
    s.push_str("# Reproducing Yu, Wang & Ren: what `gearsweep paper` finds\n\n");
    s.push_str(&format!(
        "Generated by `{}` at commit {} on {} (UTC), Fig. 4 on the {backend} backend with {speed_step} rpm steps, Figs. 5–7 on the CPU reference (f64). \
Every value comes from the defaults of docs/MODEL.md; nothing is tuned per figure. \
Numbers are in `numbers.json`; plots and one MCAP per figure in `fig4/` … `fig7/` \
(the MCAP files, 28–31 MB each, are not committed: this command rebuilds them). \
Verdicts: *reproduced* (a number within the stated tolerance, or a relation that holds), \
*same trend* (the direction agrees, the value does not), *not reproduced*. \
Speeds count as reproduced within two speed steps; chaos means an LLE above {} per mesh period \
(docs/MODEL.md, \"Analyses of a sweep\").\n\n",
        command_line().replace('\n', " "),
        git_commit(),
        now_utc(),
        Config::default().analysis.chaos_lle_per_cycle
    ));
    let section = |title: &str, filter: &dyn Fn(&Claim) -> bool| -> String {
        let mut t = format!("## {title}\n\n| # | statement | paper | ours | verdict | why it differs |\n|---|---|---|---|---|---|\n");
        for (n, c) in claims.iter().filter(|c| filter(c)).enumerate() {
            let place = if c.figure.starts_with("conclusion") {
                c.figure.clone()
            } else {
                format!("Fig. {}", c.figure)
            };
            t.push_str(&format!(
                "| {} | {} ({place}) | {} | {} | **{}** | {} |\n",
                n + 1,
                c.statement,
                c.paper,
                c.ours,
                c.verdict.text(),
                c.reason
            ));
        }
        t.push('\n');
        t
    };
    s.push_str(&section(
        "The paper's quantitative statements",
        &|c: &Claim| !c.figure.starts_with("conclusion"),
    ));
    s.push_str(&section("The paper's conclusions", &|c: &Claim| {
        c.figure.starts_with("conclusion")
    }));
    // The statements above that the conclusions also rest on, by their row.
    let figures: Vec<&Claim> = claims
        .iter()
        .filter(|c| !c.figure.starts_with("conclusion"))
        .collect();
    let row = |id: &str| -> String {
        figures
            .iter()
            .position(|c| c.id == id)
            .map(|i| format!("{} ({})", i + 1, figures[i].verdict.text()))
            .unwrap_or_else(|| "-".to_string())
    };
    s.push_str(&format!(
        "Conclusion 1 is a modelling statement; its checkable part is that the pressure angle varies \
only where it is modelled: statement {}. Conclusion 2 also rests on statements {} (DTE amplitude), \
{} (LDMF), {} (100 % tooth-surface meshing of the improved model) and {} (earlier back meshing); \
conclusion 3 on statements {} and {} (Figs. 6–7).\n\n",
        row("fig5.traditional_alpha_constant"),
        row("fig4.dte.dynamic_geometry_raises"),
        row("fig4.ldmf.friction_raises"),
        row("fig4.full_surface.improved"),
        row("fig4.first_back.earlier_with_dynamic_geometry"),
        row("fig6.poincare_disperse"),
        row("fig7.regular_to_chaotic"),
    ));
    let counts = [
        Verdict::Reproduced,
        Verdict::SameTrend,
        Verdict::NotReproduced,
    ]
    .map(|v| (v, claims.iter().filter(|c| c.verdict == v).count()));
    s.push_str(&format!(
        "In all: {} reproduced, {} same trend, {} not reproduced, of {} statements.\n\n",
        counts[0].1,
        counts[1].1,
        counts[2].1,
        claims.len()
    ));
    s.push_str(
        "## Why the numbers differ\n\n\
The paper does not give the static transmission error amplitude A_e, the shape of the \
stiffness variation, the friction law and its lubricant, the face width, the addendum, \
the Weierstrass–Mandelbrot frequency range and argument, the initial state or the length \
of the transient; docs/MODEL.md lists the values used here, with their sources, and the \
printing errors corrected. The chaos onsets, the back-contact speeds and the multi-period \
windows are bifurcation points of a multistable system: they move with each of those values \
(see \"Values the paper leaves out\" below) and, near them, with the initial state. The paper's Figs. 6–7 \
\"amplitudes\" are read as peak-to-peak values, and its Lyapunov exponents carry no unit: ours \
are given per second and per mesh period. Its classification of Fig. 5 (quasi-periodic, \
chaotic, multi-cycle) is by eye; ours is the rule of docs/MODEL.md.\n\n",
    );
    s.push_str("## Runtime\n\n| backend | figure | seconds |\n|---|---|---|\n");
    for (b, figures) in runtimes {
        for (figure, secs) in figures {
            s.push_str(&format!("| {b} | {figure} | {secs:.1} |\n"));
        }
    }
    s.push_str("\n(each backend's row is from its own `gearsweep paper` run into this directory; Figs. 5–7 always run on the CPU reference)\n\n");
    s
}

pub fn run(args: &PaperArgs) -> Result<()> {
    if !(args.speed_max > 2000.0 && args.speed_max <= 1.0e5) {
        return Err(UsageError(format!(
            "invalid parameter --speed-max = {}: allowed 2000 < max <= 100000 rpm",
            args.speed_max
        ))
        .into());
    }
    if !(args.speed_step > 0.0 && args.speed_step.is_finite() && args.speed_step <= 1000.0) {
        return Err(UsageError(format!(
            "invalid parameter --speed-step = {}: allowed 0 < step <= 1000 rpm",
            args.speed_step
        ))
        .into());
    }
    let figures: Vec<u32> = match args.fig.as_str() {
        "all" => vec![4, 5, 6, 7],
        f => match f.parse::<u32>() {
            Ok(n @ 4..=7) => vec![n],
            _ => {
                return Err(UsageError(format!(
                    "invalid parameter --fig = {f}: allowed 4, 5, 6, 7 or all"
                ))
                .into())
            }
        },
    };
    let out: PathBuf = args.out.clone();
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    println!("gearsweep paper: Figs. {figures:?} into {}", out.display());
    let mut claims = Vec::new();
    let mut seconds = BTreeMap::new();
    let (probe, _) = select_backend(args.backend)?;
    let backend = probe.info().backend;
    drop(probe);
    let total = Instant::now();
    let mut stability = Stability {
        dims: Vec::new(),
        ras: Vec::new(),
    };
    for fig in &figures {
        let clock = Instant::now();
        match fig {
            4 => fig4(
                &Context4 {
                    out: &out,
                    speed_step: args.speed_step,
                    speed_max: args.speed_max,
                    backend: args.backend,
                },
                &mut claims,
            )?,
            5 => fig5(&out, &mut claims)?,
            6 => stability.dims = fig6(&out, &mut claims)?,
            _ => stability.ras = fig7(&out, &mut claims)?,
        }
        let s = clock.elapsed().as_secs_f64();
        println!("    done in {s:.1} s");
        seconds.insert(format!("fig{fig}"), s);
    }
    if !stability.dims.is_empty() && !stability.ras.is_empty() {
        conclusion3(&stability, &mut claims);
    }
    let sensitivity_text = if figures.len() == 4 {
        let clock = Instant::now();
        let text = sensitivity(&out, args.backend, args.speed_step)?;
        seconds.insert("sensitivity".to_string(), clock.elapsed().as_secs_f64());
        text
    } else {
        String::new()
    };
    seconds.insert("total".to_string(), total.elapsed().as_secs_f64());
    std::fs::write(
        out.join("numbers.json"),
        serde_json::to_string_pretty(&claims)?,
    )
    .context("cannot write numbers.json")?;
    let runtimes = update_runtimes(&out, &backend, &seconds)?;
    if figures.len() == 4 {
        let text = report(&claims, &runtimes, &backend, args.speed_step) + &sensitivity_text;
        std::fs::write(out.join("REPRODUCTION.md"), text)
            .context("cannot write REPRODUCTION.md")?;
    }
    for c in &claims {
        println!(
            "  [{}] {}: paper {}, ours {}",
            c.verdict.text(),
            c.statement,
            c.paper,
            c.ours
        );
    }
    println!(
        "  wrote {} (numbers.json{})",
        out.display(),
        if figures.len() == 4 {
            ", REPRODUCTION.md"
        } else {
            ""
        }
    );
    Ok(())
}

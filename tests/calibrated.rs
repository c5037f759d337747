//! The shipped calibrated configuration, `configs/paper-calibrated.toml`, is
//! the search's best (results/calibration/fig4to7/search, Figs. 4–7 at the
//! paper's 20 rpm step, from the defaults) and still earns the verdicts on
//! the fit set that the search recorded for it: its Fig. 4 sweep and its
//! Figs. 5–7 are scored again, with the search's plan, on the backend the
//! search ran on (lavapipe in CI; the verdicts of multistable landmarks may differ on
//! another device or in f64, so without a GPU adapter this test skips,
//! unless GEARSWEEP_REQUIRE_GPU is set).

mod common;

use std::path::Path;

use common::{gearsweep, scratch, text};
use gearsweep::model::Config;
use gearsweep::paper::calibrate::{split, Evaluation, SplitLine};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The search's evaluations, and the best by fit loss (ties: the first
/// scored), as `gearsweep calibrate` chooses it.
fn best_of_search() -> Evaluation {
    let log = std::fs::read_to_string(
        root().join("results/calibration/fig4to7/search/evaluations.jsonl"),
    )
    .expect("the full search's evaluations are committed");
    let evaluations: Vec<Evaluation> = log
        .lines()
        .skip(1) // the split, declared before the first candidate
        .map(|l| serde_json::from_str(l).expect("an evaluation"))
        .collect();
    let mut best = evaluations[0].clone();
    for e in &evaluations[1..] {
        if e.fit_loss < best.fit_loss {
            best = e.clone();
        }
    }
    best
}

#[test]
fn the_calibrated_configuration_is_the_searchs_best_and_keeps_its_fit_verdicts() {
    let best = best_of_search();
    let shipped_path = root().join("configs/paper-calibrated.toml");
    let shipped_text = std::fs::read_to_string(&shipped_path).expect("shipped");
    assert!(shipped_text.starts_with("# FITTED"), "labelled FITTED");
    let shipped = Config::from_toml(&shipped_text).expect("a configuration");
    // The search's base: the defaults.
    let base = Config::default();
    let searched = best
        .candidate
        .config(&base)
        .expect("the best candidate's configuration");
    assert_eq!(
        shipped.to_toml(),
        searched.to_toml(),
        "not the search's best"
    );

    if !common::gpu_available() {
        assert!(
            std::env::var("GEARSWEEP_REQUIRE_GPU").is_err(),
            "GEARSWEEP_REQUIRE_GPU is set but no adapter is available"
        );
        eprintln!("skipped: no GPU adapter (the search ran on one)");
        return;
    }
    assert!(best.speed_step_rpm > 0.0, "the search's plan is recorded");
    let out = scratch("calibrated").join("again");
    let run = gearsweep(&[
        "calibrate",
        "--base-only",
        "--backend",
        "gpu",
        "--config",
        shipped_path.to_str().expect("utf-8"),
        "--speed-step",
        &best.speed_step_rpm.to_string(),
        "--speed-max",
        &best.speed_max_rpm.to_string(),
        "--initial",
        &best.starts.to_string(),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    // The search ran on lavapipe: a multistable landmark's verdict may
    // differ on another adapter, so its verdicts are required there only.
    if !text(&run).contains("llvmpipe") {
        eprintln!("skipped: not the search's adapter (lavapipe)");
        return;
    }
    // The log declares the split on its first line, before the evaluation.
    let log = std::fs::read_to_string(out.join("evaluations.jsonl")).expect("log");
    let mut lines = log.lines();
    let declared: SplitLine =
        serde_json::from_str(lines.next().expect("a first line")).expect("the split");
    assert_eq!(declared.split, split());
    let again: Evaluation =
        serde_json::from_str(lines.next().expect("an evaluation line")).expect("an evaluation");
    assert_eq!(again.figures, "4-7");
    let mut compared = 0;
    for (id, verdict, fit) in &best.verdicts {
        if !fit {
            continue;
        }
        let now = again
            .verdicts
            .iter()
            .find(|(i, _, _)| i == id)
            .map(|(_, v, _)| *v);
        assert_eq!(now, Some(*verdict), "{id}: the search recorded {verdict:?}");
        compared += 1;
    }
    assert_eq!(
        compared,
        gearsweep::paper::calibrate::FIT_SET.len()
            + gearsweep::paper::calibrate::SINGLES_FIT_SET.len()
    );
    assert_eq!(again.fit_loss, best.fit_loss);
    assert_eq!(again.held_loss, best.held_loss);
}

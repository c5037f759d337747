//! `gearsweep calibrate` end to end on a tiny plan: the search scores the
//! defaults and the candidates, writes its evaluations as it goes, labels the
//! best as fitted with its held-out score, and resumes without re-running.

mod common;

use common::{gearsweep, scratch, text};

#[test]
fn a_tiny_search_writes_its_evaluations_and_resumes_without_rerunning() {
    let dir = scratch("calibrate");
    let config = dir.join("tiny.toml");
    std::fs::write(
        &config,
        "[run]\ntransient_cycles = 60\nrecorded_cycles = 20\nsteps_per_cycle = 64\n",
    )
    .expect("write");
    let out = dir.join("out");
    let args = |resume: bool| {
        let mut a = vec![
            "calibrate".to_string(),
            "--backend".into(),
            "cpu".into(),
            "--config".into(),
            config.display().to_string(),
            "--speed-step".into(),
            "1000".into(),
            "--speed-max".into(),
            "4000".into(),
            "--readings".into(),
            "bearing.damping_gate=displacement,always".into(),
            "--values".into(),
            "mesh.ste_amplitude_um=10:30".into(),
            "--iterations".into(),
            "1".into(),
            "--out".into(),
            out.display().to_string(),
        ];
        if resume {
            a.push("--resume".into());
        }
        a
    };
    let first = gearsweep(&args(false).iter().map(String::as_str).collect::<Vec<_>>());
    let printed = text(&first);
    assert!(first.status.success(), "{printed}");
    assert!(printed.contains("defaults: fit loss"), "{printed}");
    assert!(printed.contains("best by fit loss (FITTED)"), "{printed}");
    let log = std::fs::read_to_string(out.join("evaluations.jsonl")).expect("log");
    let lines = log.lines().count();
    // The defaults, and the two simplices' other vertex at least (their
    // start is the defaults' configuration: scored once).
    assert!(lines >= 3, "{lines} evaluations");
    let best = std::fs::read_to_string(out.join("best.toml")).expect("best.toml");
    assert!(best.starts_with("# FITTED"), "{best}");
    let report = std::fs::read_to_string(out.join("CALIBRATION.md")).expect("md");
    assert!(
        report.contains("| fig4.onset.traditional | fit |"),
        "{report}"
    );
    assert!(
        report.contains("| fig4.onset.improved | held out |"),
        "{report}"
    );

    // An existing search is not overwritten; --resume re-runs nothing.
    let again = gearsweep(&args(false).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    let resumed = gearsweep(&args(true).iter().map(String::as_str).collect::<Vec<_>>());
    let printed = text(&resumed);
    assert!(resumed.status.success(), "{printed}");
    assert!(
        printed.contains(&format!("resumed: {lines} evaluations")),
        "{printed}"
    );
    assert!(printed.contains("(0 swept in this run"), "{printed}");
    let log_again = std::fs::read_to_string(out.join("evaluations.jsonl")).expect("log");
    assert_eq!(log_again, log);
}

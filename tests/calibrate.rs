//! `gearsweep calibrate` end to end on a tiny plan: the search scores the
//! defaults and the candidates, writes its evaluations as it goes, labels the
//! best as fitted with its held-out score, and resumes without re-running.

mod common;

use common::{gearsweep, scratch, text};

#[test]
fn a_tiny_search_writes_its_evaluations_and_resumes_without_rerunning() {
    let dir = scratch("calibrate");
    let config = tiny_config(&dir);
    let out = dir.join("out");
    const SEARCH: [&str; 6] = [
        "--readings",
        "bearing.damping_gate=displacement,always",
        "--values",
        "mesh.ste_amplitude_um=10:30",
        "--iterations",
        "1",
    ];
    let args = |resume: bool| -> Vec<&str> {
        let mut a = SEARCH.to_vec();
        if resume {
            a.push("--resume");
        }
        a
    };
    let first = tiny(&config, &out, &args(false));
    let printed = text(&first);
    assert!(first.status.success(), "{printed}");
    // The base is the --config file's configuration, named so.
    assert!(printed.contains("base ("), "{printed}");
    assert!(printed.contains("tiny.toml): fit loss"), "{printed}");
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
    let again = tiny(&config, &out, &args(false));
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    let resumed = tiny(&config, &out, &args(true));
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

/// A short plan's configuration, written into `dir`.
fn tiny_config(dir: &std::path::Path) -> std::path::PathBuf {
    let config = dir.join("tiny.toml");
    std::fs::write(
        &config,
        "[run]\ntransient_cycles = 60\nrecorded_cycles = 20\nsteps_per_cycle = 64\n",
    )
    .expect("write");
    config
}

/// `calibrate` on the tiny plan with `extra` arguments into `out`.
fn tiny(config: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let config = config.display().to_string();
    let out = out.display().to_string();
    let mut args = vec![
        "calibrate",
        "--backend",
        "cpu",
        "--config",
        &config,
        "--speed-step",
        "1000",
        "--speed-max",
        "4000",
        "--out",
        &out,
    ];
    args.extend_from_slice(extra);
    gearsweep(&args)
}

#[test]
fn a_screening_scores_each_reading_alone_and_ensembles_count_their_starts() {
    let dir = scratch("calibrate-screen");
    let config = tiny_config(&dir);
    let out = dir.join("screen");
    let screen = tiny(
        &config,
        &out,
        &[
            "--screen",
            "--readings",
            "bearing.damping_gate=displacement,velocity,always",
            "--values",
            "mesh.ste_amplitude_um=20:30",
        ],
    );
    let printed = text(&screen);
    assert!(screen.status.success(), "{printed}");
    // The base, its two other gates, and A_e = 30 (20 is the base's own value:
    // the same configuration, scored once).
    let log = std::fs::read_to_string(out.join("evaluations.jsonl")).expect("log");
    assert_eq!(log.lines().count(), 4, "{log}");
    let table = std::fs::read_to_string(out.join("SCREENING.md")).expect("table");
    for heading in [
        "tiny.toml) |",
        "| bearing.damping_gate=velocity |",
        "| bearing.damping_gate=always |",
        "| mesh.ste_amplitude_um=30.0000 |",
    ] {
        assert!(table.contains(heading), "{heading} missing:\n{table}");
    }
    assert!(!out.join("best.toml").exists(), "a screening fits nothing");

    // Three starts per speed: every statement counts three verdicts.
    let robust = dir.join("robust");
    let base = tiny(&config, &robust, &["--base-only", "--initial", "3"]);
    assert!(base.status.success(), "{}", text(&base));
    let log = std::fs::read_to_string(robust.join("evaluations.jsonl")).expect("log");
    let evaluation: serde_json::Value = serde_json::from_str(log.trim()).expect("json");
    assert_eq!(evaluation["starts"], 3);
    let statements = evaluation["statements"].as_array().expect("statements");
    assert!(!statements.is_empty());
    for s in statements {
        let counts: u64 = s["counts"]
            .as_array()
            .expect("counts")
            .iter()
            .map(|c| c.as_u64().expect("count"))
            .sum();
        assert_eq!(counts, 3, "{s}");
        assert_eq!(s["ours"].as_array().expect("ours").len(), 3, "{s}");
    }
    let table = std::fs::read_to_string(robust.join("SCREENING.md")).expect("table");
    assert!(table.contains("/3 "), "{table}");

    // A log of one plan is not continued with another.
    let other = tiny(&config, &robust, &["--base-only", "--resume"]);
    assert_eq!(other.status.code(), Some(2), "{}", text(&other));
    assert!(
        text(&other).contains("3 starts per speed"),
        "{}",
        text(&other)
    );
}

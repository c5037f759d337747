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
    // The split is declared on the first line, before any candidate.
    let first_line: serde_json::Value =
        serde_json::from_str(log.lines().next().expect("a line")).expect("json");
    assert_eq!(first_line["split"]["figures"], "4-7", "{first_line}");
    let fit = first_line["split"]["fit"].as_array().expect("fit");
    assert!(
        fit.iter().any(|id| id == "fig6.dte_amplitude"),
        "{first_line}"
    );
    let lines = log.lines().count() - 1;
    // The defaults, and the two simplices' other vertex at least (their
    // start is the defaults' configuration: scored once).
    assert!(lines >= 3, "{lines} evaluations");
    let best = std::fs::read_to_string(out.join("best.toml")).expect("best.toml");
    assert!(best.starts_with("# FITTED"), "{best}");
    // A search over A_e leaves Table 1 as printed, and the header says so.
    assert!(best.contains("# Table 1: as printed."), "{best}");
    let report = std::fs::read_to_string(out.join("CALIBRATION.md")).expect("md");
    assert!(
        report.contains("| fig4.onset.traditional | fit |"),
        "{report}"
    );
    assert!(
        report.contains("| fig4.onset.improved | held out |"),
        "{report}"
    );
    // Figs. 5–7 are scored from each candidate's single trajectories.
    assert!(report.contains("| fig6.dte_amplitude | fit |"), "{report}");
    assert!(report.contains("| fig7.lle | held out |"), "{report}");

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
    assert_eq!(
        log.lines().count(),
        1 + 4,
        "the split and 4 evaluations: {log}"
    );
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
    let evaluation: serde_json::Value =
        serde_json::from_str(log.lines().last().expect("a line")).expect("json");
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
        // Fig. 4's statements over the three starts; Figs. 5–7's from
        // their one run each.
        let id = s["id"].as_str().expect("id");
        let runs = if id.starts_with("fig4.") || id.starts_with("conclusion2.") {
            3
        } else {
            1
        };
        assert_eq!(counts, runs, "{s}");
        assert_eq!(
            s["ours"].as_array().expect("ours").len(),
            runs as usize,
            "{s}"
        );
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

    // A search of Fig. 4 alone (a log without the split line, as committed
    // in results/calibration) is not continued: its split was another.
    let old = dir.join("fig4-only");
    std::fs::create_dir_all(&old).expect("dir");
    let evaluations = log.lines().last().expect("an evaluation");
    std::fs::write(old.join("evaluations.jsonl"), format!("{evaluations}\n")).expect("write");
    let refused = tiny(&config, &old, &["--base-only", "--resume"]);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    assert!(
        text(&refused).contains("another fit / held-out split"),
        "{}",
        text(&refused)
    );
}

/// `calibrate` and `paper` write their files whole and never through a link
/// (issue 27, item 7): a `best.toml`, `CALIBRATION.md` or `numbers.json`
/// that is a symbolic link is replaced by the file, its target left as it
/// was; no `.partial` is left beside them.
#[cfg(unix)]
#[test]
fn calibrate_and_paper_replace_a_link_instead_of_writing_through_it() {
    let dir = scratch("calibrate-links");
    let config = tiny_config(&dir);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).expect("out");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep").expect("victim");
    for name in ["best.toml", "CALIBRATION.md"] {
        std::os::unix::fs::symlink(&victim, out.join(name)).expect("link");
    }
    let search = [
        "--values",
        "mesh.ste_amplitude_um=10:30",
        "--iterations",
        "1",
    ];
    let run = tiny(&config, &out, &search);
    assert!(run.status.success(), "{}", text(&run));
    let screen = dir.join("screen");
    std::fs::create_dir_all(&screen).expect("screen");
    std::os::unix::fs::symlink(&victim, screen.join("SCREENING.md")).expect("link");
    let run = tiny(&config, &screen, &["--base-only"]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "keep");
    for path in [
        out.join("best.toml"),
        out.join("CALIBRATION.md"),
        screen.join("SCREENING.md"),
    ] {
        let meta = std::fs::symlink_metadata(&path).expect("written");
        assert!(
            meta.file_type().is_file(),
            "{} is still a link",
            path.display()
        );
        assert!(!gearsweep::output::recorder::partial_path(&path).exists());
    }

    let paper = dir.join("paper");
    std::fs::create_dir_all(&paper).expect("paper");
    std::os::unix::fs::symlink(&victim, paper.join("numbers.json")).expect("link");
    let run = gearsweep(&[
        "paper",
        "--fig",
        "5",
        "--config",
        config.to_str().expect("utf-8"),
        "--out",
        paper.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "keep");
    assert!(std::fs::symlink_metadata(paper.join("numbers.json"))
        .expect("numbers")
        .file_type()
        .is_file());
}

/// The evaluation log is held to the sweep record's standard: a second
/// `calibrate` on the same `--out` is refused while the first holds its
/// lock (exit 2, naming the holder); a FIFO or a link as the log is refused
/// at once instead of blocking or writing elsewhere; a line cut by a kill
/// stays a line of its own (counted as cut), the next evaluation is not
/// glued onto it.
#[cfg(unix)]
#[test]
fn the_evaluation_log_is_locked_regular_and_never_glued_onto_a_cut_line() {
    let dir = scratch("calibrate-log");
    let config = tiny_config(&dir);

    let locked = dir.join("locked");
    std::fs::create_dir_all(&locked).expect("out");
    let held = gearsweep::output::lock::OutputLock::acquire(
        &locked.join("evaluations.jsonl"),
        "the test holding the lock",
    )
    .expect("lock");
    let run = tiny(&config, &locked, &["--base-only"]);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    assert!(
        text(&run).contains("the test holding the lock"),
        "{}",
        text(&run)
    );
    drop(held);

    let fifo = dir.join("fifo");
    std::fs::create_dir_all(&fifo).expect("out");
    let path =
        std::ffi::CString::new(fifo.join("evaluations.jsonl").to_str().expect("utf-8")).expect("c");
    // SAFETY: a valid NUL-terminated path; mkfifo does not retain it.
    assert_eq!(unsafe { libc::mkfifo(path.as_ptr(), 0o600) }, 0, "mkfifo");
    let started = std::time::Instant::now();
    let run = tiny(&config, &fifo, &["--base-only", "--resume"]);
    assert!(!run.status.success(), "{}", text(&run));
    assert!(text(&run).contains("not a regular file"), "{}", text(&run));
    assert!(started.elapsed().as_secs() < 30, "it waited on the FIFO");

    let linked = dir.join("linked");
    std::fs::create_dir_all(&linked).expect("out");
    let victim = dir.join("victim.jsonl");
    std::fs::write(&victim, "").expect("victim");
    std::os::unix::fs::symlink(&victim, linked.join("evaluations.jsonl")).expect("link");
    let run = tiny(&config, &linked, &["--base-only", "--resume"]);
    assert!(!run.status.success(), "{}", text(&run));
    assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "");

    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).expect("out");
    // The split line the search declared, then an evaluation cut by a kill.
    let split = serde_json::to_string(&gearsweep::paper::calibrate::SplitLine {
        split: gearsweep::paper::calibrate::split(),
    })
    .expect("json");
    std::fs::write(
        cut.join("evaluations.jsonl"),
        format!("{split}\n{{\"candidate\": {{\"readi"),
    )
    .expect("cut line");
    let run = tiny(&config, &cut, &["--base-only", "--resume"]);
    assert!(run.status.success(), "{}", text(&run));
    assert!(
        text(&run).contains("(1 cut lines left out)"),
        "{}",
        text(&run)
    );
    let log = std::fs::read_to_string(cut.join("evaluations.jsonl")).expect("log");
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 3, "{log}");
    assert_eq!(lines[0], split);
    let (evaluations, other_lines) = gearsweep_log(&log);
    assert_eq!(
        (evaluations, other_lines),
        (1, 2),
        "the split and the cut line: {log}"
    );
}

/// Lines of an evaluation log that parse as an evaluation, and those that do not.
fn gearsweep_log(log: &str) -> (usize, usize) {
    let parsed = log
        .lines()
        .filter(|l| serde_json::from_str::<gearsweep::paper::calibrate::Evaluation>(l).is_ok())
        .count();
    (parsed, log.lines().count() - parsed)
}

/// A configuration or a `--baseline` `numbers.json` that is a device is
/// refused before any work (it would be read until memory ran out).
#[cfg(unix)]
#[test]
fn a_device_as_a_configuration_or_a_baseline_is_refused() {
    let dir = scratch("calibrate-devices");
    for args in [
        vec!["simulate", "--config", "/dev/zero"],
        vec!["sweep", "--config", "/dev/zero", "--speed", "2000"],
        vec!["paper", "--fig", "5", "--config", "/dev/zero"],
    ] {
        let run = gearsweep(&args);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {}", text(&run));
        assert!(
            text(&run).contains("not a regular file"),
            "{args:?}: {}",
            text(&run)
        );
    }
    let baseline = dir.join("baseline");
    std::fs::create_dir_all(&baseline).expect("dir");
    std::os::unix::fs::symlink("/dev/zero", baseline.join("numbers.json")).expect("link");
    let out = dir.join("paper");
    let run = gearsweep(&[
        "paper",
        "--fig",
        "5",
        "--baseline",
        baseline.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run));
    assert!(text(&run).contains("not a regular file"), "{}", text(&run));
}

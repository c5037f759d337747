//! The reproduction report's qualitative verdicts are a regression test: a
//! reduced Fig. 4 (2000–8000 rpm in the paper's 20 rpm steps, 301 speeds,
//! 903 members) must still find every trend of Fig. 4 that the committed
//! results/paper/numbers.json calls reproduced or the same trend, so a change
//! that breaks one fails here. (A narrower step would step over narrow
//! features: at 40 rpm the improved model's back-contact window at 3540 rpm
//! falls between two speeds.) Every run writes the statements of the library's
//! table (gearsweep::paper), in its order, with the paper's text from it.

mod common;

use std::path::Path;

use common::{gearsweep, gpu_available, scratch};
use gearsweep::paper::statements::{statements_of, Source};
use serde_json::Value;

fn claims(path: &Path) -> Vec<Value> {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|_| panic!("{} missing", path.display()));
    serde_json::from_str(&text).expect("numbers.json is JSON")
}

/// The claims of a run are the table's statements of `sources`, in order,
/// with the table's figure, kind, text and paper value.
fn assert_claims_follow_the_table(claims: &[Value], sources: &[Source]) {
    let table: Vec<_> = sources.iter().flat_map(|&s| statements_of(s)).collect();
    assert_eq!(claims.len(), table.len());
    for (claim, statement) in claims.iter().zip(table) {
        assert_eq!(claim["id"], statement.id);
        assert_eq!(claim["figure"], statement.figure.label());
        assert_eq!(
            claim["kind"],
            serde_json::to_value(statement.kind).expect("kind")
        );
        assert_eq!(claim["statement"], statement.text);
        assert_eq!(claim["paper"], statement.paper_text);
    }
}

#[test]
fn fig5_on_the_cpu_writes_the_tables_fig5_statements() {
    let out = scratch("fig5");
    let run = gearsweep(&[
        "paper",
        "--fig",
        "5",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        run.status.success(),
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let written = claims(&out.join("numbers.json"));
    assert_claims_follow_the_table(&written, &[Source::Fig5]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(stdout.matches("  [").count(), written.len(), "{stdout}");
    assert_fingerprints(&stdout);
    let _ = std::fs::remove_dir_all(&out);
}

/// The fingerprints `paper` prints with Fig. 5 or 6 (issue 25, item 3):
/// the α/DTE ratio is the quotient of the α and DTE p-p it prints beside
/// it, the STE's DTE rate is 2 A_e 2π f_m = 2 · 20 µm · 2π · 5333.3 Hz, and
/// the leverage of a μ up to 1.0 is measured (finite).
fn assert_fingerprints(stdout: &str) {
    let line = |prefix: &str| -> String {
        stdout
            .lines()
            .find(|l| l.trim_start().starts_with(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` line in {stdout}"))
            .to_string()
    };
    let number = |text: &str, after: &str, unit: &str| -> f64 {
        let start = text.find(after).expect(after) + after.len();
        let rest = &text[start..];
        rest[..rest.find(unit).expect(unit)]
            .trim()
            .parse()
            .expect("a number")
    };
    let ratio = line("α/DTE p-p");
    let ours = number(&ratio, "ours ", "°/µm");
    let alpha = number(&ratio, "°/µm (", "°");
    let dte = number(&ratio, "° / ", "µm)");
    assert!((ours - alpha / dte).abs() < 2e-3 * ours, "{ratio}");
    assert!(ratio.contains("paper 2.348e-4 °/µm"), "{ratio}");
    let ste = line("DTE rate of the STE alone");
    assert!(ste.contains("= 1.3404 m/s"), "{ste}");
    let leverage = line("friction's leverage");
    for what in ["DTE p-p ", "dq/dt p-p ", "LDMF "] {
        let value = number(&leverage, what, "%");
        assert!(value.is_finite(), "{leverage}");
    }
}

#[test]
fn reduced_fig4_keeps_the_reports_trend_verdicts() {
    if !gpu_available() {
        return; // the reduced Fig. 4 takes minutes on the CPU
    }
    let committed =
        claims(&Path::new(env!("CARGO_MANIFEST_DIR")).join("results/paper/numbers.json"));
    let out = scratch("fig4");
    let run = gearsweep(&[
        "paper",
        "--fig",
        "4",
        "--speed-step",
        "20",
        "--speed-max",
        "8000",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        run.status.success(),
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let reduced = claims(&out.join("numbers.json"));
    assert_claims_follow_the_table(&reduced, &[Source::Fig4]);
    let mut compared = 0;
    let holds = |c: &Value| c["verdict"] == "reproduced" || c["verdict"] == "same_trend";
    for claim in committed
        .iter()
        .filter(|c| c["kind"] == "trend" && holds(c))
    {
        let id = claim["id"].as_str().expect("id");
        let Some(ours) = reduced.iter().find(|c| c["id"] == claim["id"]) else {
            continue; // Figs. 5–7: not part of the reduced run
        };
        assert!(
            holds(ours),
            "{id}: {} — committed: {} ({}), reduced: {} ({})",
            claim["statement"],
            claim["ours"],
            claim["verdict"],
            ours["ours"],
            ours["verdict"]
        );
        compared += 1;
    }
    assert!(compared >= 2, "only {compared} trend claims compared");
}

#[test]
fn paper_reads_its_configuration_from_config() {
    let out = scratch("fig5-config");
    let config = out.join("reading.toml");
    std::fs::write(&config, "[bearing]\ndamping_gate = \"always\"\n").expect("write");
    let run = |extra: &[&str], dir: &str| {
        let dir = out.join(dir);
        let mut args = vec!["paper", "--fig", "5", "--backend", "cpu"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", dir.to_str().expect("utf-8")]);
        let output = gearsweep(&args);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        claims(&dir.join("numbers.json"))
    };
    let defaults = run(&[], "defaults");
    let always = run(&["--config", config.to_str().expect("utf-8")], "always");
    // The same statements; at least one of ours differs under the other reading.
    assert_eq!(defaults.len(), always.len());
    assert!(
        defaults
            .iter()
            .zip(&always)
            .any(|(a, b)| a["ours"] != b["ours"]),
        "--config changed nothing"
    );
}

#[test]
fn a_baseline_or_calibration_without_its_files_is_refused_before_any_work() {
    let out = scratch("paper-baseline");
    let empty = out.join("empty");
    std::fs::create_dir_all(&empty).expect("dir");
    for flag in ["--baseline", "--calibration"] {
        let target = out.join(flag.trim_start_matches('-'));
        let output = gearsweep(&[
            "paper",
            "--backend",
            "cpu",
            flag,
            empty.to_str().expect("utf-8"),
            "--out",
            target.to_str().expect("utf-8"),
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(flag), "{flag}: {stderr}");
        assert!(!target.exists(), "{flag}: {} was created", target.display());
    }
}

/// Issue 25, item 4: `--fitted` takes a FITTED configuration only, and
/// `--starts` a count the report can run; both are refused before any work.
#[test]
fn a_fitted_file_that_is_not_fitted_or_too_many_starts_are_refused_before_any_work() {
    let out = scratch("paper-fitted");
    let symmetric = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/symmetric.toml");
    let calibrated = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-calibrated.toml");
    let cases: [(&str, &[&str]); 4] = [
        (
            "--fitted",
            &["--fitted", symmetric.to_str().expect("utf-8")],
        ),
        ("--starts", &["--starts", "65"]),
        // Outside the defaults' --fig all they would be ignored.
        ("--starts", &["--fig", "5", "--starts", "2"]),
        (
            "--fitted",
            &[
                "--config",
                calibrated.to_str().expect("utf-8"),
                "--fitted",
                calibrated.to_str().expect("utf-8"),
            ],
        ),
    ];
    for (flag, extra) in cases {
        let target = out.join(flag.trim_start_matches('-'));
        let mut args = vec!["paper", "--backend", "cpu"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", target.to_str().expect("utf-8")]);
        let output = gearsweep(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(flag), "{flag}: {stderr}");
        assert!(!target.exists(), "{flag}: {} was created", target.display());
    }
}

/// Issue 25, item 4, end to end on the CPU (a coarse grid, 2 starts): the
/// defaults' `--fig all` gives every statement of the table one cause of
/// the documented classes, each start scores every statement once, and the
/// fit is named with its values off Table 1.
#[test]
fn the_defaults_report_gives_every_statement_a_cause() {
    let out = scratch("paper-causes");
    let fitted = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-calibrated.toml");
    let run = gearsweep(&[
        "paper",
        "--backend",
        "cpu",
        "--speed-step",
        "1000",
        "--speed-max",
        "4000",
        "--starts",
        "2",
        "--fitted",
        fitted.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", common::text(&run));
    let causes: Vec<Value> = serde_json::from_str(
        &std::fs::read_to_string(out.join("causes.json")).expect("causes.json"),
    )
    .expect("JSON");
    let ids: Vec<&str> = gearsweep::paper::STATEMENTS.iter().map(|s| s.id).collect();
    assert_eq!(causes.len(), ids.len());
    let classes = [
        "reproduced",
        "multistable",
        "under_fit",
        "same_trend",
        "definition_missing",
        "structural",
        "unexplained",
    ];
    for c in &causes {
        let id = c["id"].as_str().expect("id");
        assert!(ids.contains(&id), "{id}");
        let class = c["cause"]["cause"].as_str().expect("a cause");
        assert!(classes.contains(&class), "{id}: {class}");
        let counts: Vec<u64> = c["starts"]
            .as_array()
            .expect("counts over the starts")
            .iter()
            .map(|n| n.as_u64().expect("a count"))
            .collect();
        assert_eq!(counts.iter().sum::<u64>(), 2, "{id}: {counts:?}");
    }
    let report = std::fs::read_to_string(out.join("REPRODUCTION.md")).expect("report");
    assert!(report.contains("*Third edition:"), "{report}");
    let section = report
        .split("## A cause for every statement")
        .nth(1)
        .expect("the causes section")
        .split("\n## ")
        .next()
        .expect("up to the next section");
    let numbered = |l: &&str| {
        let mut c = l.chars().skip(2);
        matches!(c.next(), Some('S' | 'C')) && c.next().is_some_and(|d| d.is_ascii_digit())
    };
    let rows = section.lines().filter(numbered).count();
    assert_eq!(rows, ids.len(), "{section}");
    assert!(section.contains("contradicts Table 1"), "{section}");
}

/// Issue 27, item 10: Ctrl-C during `paper`'s Fig. 4 sweep said "its
/// unfinished fig4.mcap was removed" while the file was (rightly) kept,
/// finished as interrupted with its completed members. What it says now is
/// true: the file it names exists and holds the members it counts.
#[test]
fn an_interrupted_fig4_names_the_file_it_kept_and_its_members() {
    let dir = scratch("paper-interrupted");
    let out = dir.join("paper");
    let record = out.join("fig4").join("fig4.mcap");
    let partial = out.join("fig4").join("fig4.mcap.partial");
    let child = common::gearsweep_command()
        .args([
            "paper",
            "--fig",
            "4",
            "--backend",
            "cpu",
            "--speed-step",
            "100",
        ])
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starts");
    let started = std::time::Instant::now();
    while common::recoverable_members(&partial) == 0 {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(300),
            "no member written"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let signal = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success());
    let output = child.wait_with_output().expect("ends");
    let said = common::text(&output);
    assert_eq!(output.status.code(), Some(130), "{said}");
    assert!(!said.contains("removed"), "{said}");
    let members = common::member_summaries(&record).len();
    assert!(members > 0, "{said}");
    let kept = format!("{members} of 393 members kept in {}", record.display());
    assert!(said.contains(&kept), "{said} (expected: {kept})");
    assert!(!partial.exists(), "{said}");
}

//! Long sweeps that survive: an interrupted sweep keeps a valid file with its
//! completed members and resumes to the uninterrupted records; shards merge
//! to the unsharded records; a device fault falls back to the CPU without
//! losing chunks; the same configuration gives the same records.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

use common::{gearsweep, gearsweep_command, gpu_available, member_messages, scratch, text};

fn log_lines(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).expect("file");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .filter_map(|m| m.ok())
        .filter(|m| m.channel.topic == "/log")
        .map(|m| String::from_utf8_lossy(&m.data).to_string())
        .collect()
}

/// A small CPU sweep: 29 speeds, the default transient (about 0.2 s a member).
const SWEEP: &[&str] = &[
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "2000:9000:250",
    "--cycles",
    "40",
    "--poincare",
    "20",
    "--chunk",
    "2",
];

fn sweep(extra: &[&str]) -> Output {
    let args: Vec<&str> = SWEEP.iter().chain(extra).copied().collect();
    gearsweep(&args)
}

#[test]
fn interrupted_then_resumed_sweep_equals_the_uninterrupted_one() {
    let dir = scratch("interrupt");
    let full = dir.join("full.mcap");
    let started = Instant::now();
    let run = sweep(&["--out", full.to_str().expect("utf-8")]);
    assert!(run.status.success(), "{}", text(&run));
    // Interrupted halfway through the time the whole sweep took, so that some,
    // not all, members are done however loaded the machine is.
    let halfway = started.elapsed() / 2;

    let part = dir.join("part.mcap");
    let args: Vec<&str> = SWEEP
        .iter()
        .copied()
        .chain(["--out", part.to_str().expect("utf-8")])
        .collect();
    let child = gearsweep_command()
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(halfway);
    let signal = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success());
    let stopped = child.wait_with_output().expect("ends");
    assert_eq!(stopped.status.code(), Some(130), "{}", text(&stopped));
    assert!(text(&stopped).contains("--resume"), "{}", text(&stopped));

    // A finished, readable file with some, not all, members.
    let kept = member_messages(&part);
    let all = member_messages(&full);
    assert!(
        !kept.is_empty() && kept.len() < all.len(),
        "kept {} of {}",
        kept.len(),
        all.len()
    );
    for (key, bytes) in &kept {
        assert_eq!(
            Some(bytes),
            all.get(key),
            "{key:?} as in the uninterrupted run"
        );
    }
    let inspect = gearsweep(&["inspect", part.to_str().expect("utf-8")]);
    assert!(inspect.status.success(), "{}", text(&inspect));
    assert!(
        log_lines(&part).iter().any(|l| l.contains("interrupted")),
        "the interruption is in /log"
    );

    // Another configuration is refused, and the file is left as it was.
    let before = std::fs::read(&part).expect("file");
    let other = sweep(&[
        "--resume",
        part.to_str().expect("utf-8"),
        "--transient",
        "100",
    ]);
    assert_eq!(other.status.code(), Some(2), "{}", text(&other));
    assert!(
        text(&other).contains("--resume") && text(&other).contains("configuration"),
        "{}",
        text(&other)
    );
    assert_eq!(std::fs::read(&part).expect("file"), before);

    let resumed = sweep(&["--resume", part.to_str().expect("utf-8")]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert_eq!(
        member_messages(&part),
        all,
        "resumed records equal the uninterrupted ones"
    );
}

#[test]
fn shards_merge_into_the_unsharded_records() {
    let dir = scratch("shards");
    let quick = ["--transient", "100"];
    let full = dir.join("full.mcap");
    let run = sweep(&[&quick[..], &["--out", full.to_str().expect("utf-8")]].concat());
    assert!(run.status.success(), "{}", text(&run));
    let shard = |k: usize| dir.join(format!("shard_{k}.mcap"));
    for k in 0..4 {
        let spec = format!("{k}/4");
        let path = shard(k);
        let out = sweep(
            &[
                &quick[..],
                &["--shard", &spec, "--out", path.to_str().expect("utf-8")],
            ]
            .concat(),
        );
        assert!(out.status.success(), "{}", text(&out));
    }
    let merged = dir.join("merged.mcap");
    let paths: Vec<String> = [3, 0, 2, 1]
        .iter()
        .map(|&k| shard(k).to_str().expect("utf-8").to_string())
        .collect();
    let mut args = vec!["merge", merged.to_str().expect("utf-8")];
    args.extend(paths.iter().map(String::as_str));
    let out = gearsweep(&args);
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(member_messages(&merged), member_messages(&full));

    // A missing shard is named; a shard of another sweep is refused.
    let missing = gearsweep(&[
        "merge",
        dir.join("bad.mcap").to_str().expect("utf-8"),
        &paths[0],
        &paths[1],
        &paths[3],
    ]);
    assert_eq!(missing.status.code(), Some(2), "{}", text(&missing));
    assert!(text(&missing).contains("shard 2/4"), "{}", text(&missing));
    assert!(!dir.join("bad.mcap").exists());
    let other = dir.join("other.mcap");
    let out = sweep(&[
        "--transient",
        "101",
        "--shard",
        "2/4",
        "--out",
        other.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let mixed = gearsweep(&[
        "merge",
        dir.join("bad.mcap").to_str().expect("utf-8"),
        &paths[0],
        &paths[1],
        other.to_str().expect("utf-8"),
        &paths[3],
    ]);
    assert_eq!(mixed.status.code(), Some(2), "{}", text(&mixed));
    assert!(text(&mixed).contains("another sweep"), "{}", text(&mixed));
}

/// A device that fails after two chunks (the fault-injection hook): the
/// sweep finishes on the CPU, keeps the GPU's chunks, and says so on the
/// terminal and in /log.
#[test]
fn a_device_fault_falls_back_to_the_cpu_and_keeps_completed_chunks() {
    if !gpu_available() {
        return;
    }
    let dir = scratch("fault");
    let out = dir.join("fault.mcap");
    let run = gearsweep_command()
        .args([
            "sweep",
            "--backend",
            "gpu",
            "--speed",
            "3000:6000:500",
            "--transient",
            "50",
            "--cycles",
            "20",
            "--chunk",
            "2",
            "--check",
            "0",
            "--out",
            out.to_str().expect("utf-8"),
        ])
        .env("GEARSWEEP_INJECT_DEVICE_FAULT", "2")
        .output()
        .expect("runs");
    assert!(run.status.success(), "{}", text(&run));
    assert!(text(&run).contains("device fault"), "{}", text(&run));
    assert_eq!(member_messages(&out).len(), 2 * 7, "every member kept");
    assert!(log_lines(&out).iter().any(|l| l.contains("device fault")));
}

/// The same configuration and backend give byte-identical member records.
#[test]
fn records_are_deterministic_per_backend() {
    let dir = scratch("determinism");
    let mut backends = vec!["cpu"];
    if gpu_available() {
        backends.push("gpu");
    }
    for backend in backends {
        let paths: Vec<PathBuf> = (0..2)
            .map(|i| dir.join(format!("{backend}_{i}.mcap")))
            .collect();
        for path in &paths {
            let run = gearsweep(&[
                "sweep",
                "--backend",
                backend,
                "--speed",
                "2000:8000:1500",
                "--ra",
                "0.8,2.4",
                "--transient",
                "60",
                "--cycles",
                "20",
                "--lyapunov",
                "--check",
                "0",
                "--out",
                path.to_str().expect("utf-8"),
            ]);
            assert!(run.status.success(), "{}", text(&run));
        }
        let (a, b) = (member_messages(&paths[0]), member_messages(&paths[1]));
        assert_eq!(a.len(), 2 * 10);
        assert_eq!(a, b, "{backend}: two runs differ");
    }
}

/// A finished file cut short (a copy that stopped, a disk that filled):
/// `inspect` and `--resume`'s refusal say how to keep its complete chunks,
/// and the advice is true: moved aside as the `.partial` of a killed run,
/// `--resume` keeps the members `inspect` counted and completes the file
/// (issue 27, item 8: the advice named a `--resume` that refused the file).
#[test]
fn the_advice_for_a_truncated_finished_file_is_true() {
    let dir = common::scratch("resume-truncated");
    let file = dir.join("cut.mcap");
    let path = file.to_str().expect("utf-8");
    let flags = [
        "--speed",
        "2000:6000:20",
        "--cycles",
        "10",
        "--transient",
        "10",
        "--backend",
        "cpu",
    ];
    let mut first = vec!["sweep", "--quiet"];
    first.extend(flags);
    first.extend(["--out", path]);
    let run = common::gearsweep(&first);
    assert!(run.status.success(), "{}", common::text(&run));
    let bytes = std::fs::read(&file).expect("file");
    std::fs::write(&file, &bytes[..bytes.len() * 9 / 10]).expect("cut");
    let inspect = common::gearsweep(&["inspect", path]);
    let advice = common::text(&inspect);
    assert!(
        advice.contains(&format!("mv {path} {path}.partial")),
        "{advice}"
    );
    let kept: usize = advice
        .split("keeps the ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("a count of members");
    assert!(kept > 0, "{advice}");
    let mut resume = vec!["sweep"];
    resume.extend(flags);
    resume.extend(["--resume", path]);
    let refused = common::gearsweep(&resume);
    assert_eq!(refused.status.code(), Some(2), "{}", common::text(&refused));
    assert!(
        common::text(&refused).contains("gearsweep inspect"),
        "{}",
        common::text(&refused)
    );
    std::fs::rename(&file, dir.join("cut.mcap.partial")).expect("move aside");
    let resumed = common::gearsweep(&resume);
    assert!(resumed.status.success(), "{}", common::text(&resumed));
    assert!(
        common::text(&resumed).contains(&format!("kept {kept} members")),
        "{}",
        common::text(&resumed)
    );
    assert_eq!(common::member_summaries(&file).len(), 201);
}

/// `--resume` of a complete file that lacks no member runs nothing and
/// leaves the file byte for byte as it was (issue 27, item 9: it rewrote the
/// command line and the start and end times, and once the attractors).
#[test]
fn a_no_op_resume_of_a_complete_file_leaves_it_untouched() {
    let dir = common::scratch("resume-noop");
    let file = dir.join("done.mcap");
    let path = file.to_str().expect("utf-8");
    let flags = [
        "--speed",
        "2000:2100:50",
        "--initial",
        "3",
        "--cycles",
        "10",
        "--transient",
        "10",
        "--backend",
        "cpu",
    ];
    let mut first = vec!["sweep", "--quiet"];
    first.extend(flags);
    first.extend(["--out", path]);
    let run = common::gearsweep(&first);
    assert!(run.status.success(), "{}", common::text(&run));
    let before = std::fs::read(&file).expect("file");
    let mut again = vec!["sweep"];
    again.extend(flags);
    again.extend(["--resume", path]);
    let resumed = common::gearsweep(&again);
    assert!(resumed.status.success(), "{}", common::text(&resumed));
    assert!(
        common::text(&resumed).contains("nothing to run"),
        "{}",
        common::text(&resumed)
    );
    assert_eq!(
        std::fs::read(&file).expect("file"),
        before,
        "the file was rewritten"
    );
    assert!(!dir.join("done.mcap.lock").exists() && !dir.join("done.mcap.partial").exists());
}

/// Issue 27, item 10: a `--resume` with other arguments than the file's was
/// refused naming the wrong things (a TOML line without its section for
/// `--cycles`, "continuation=none against mesh.damping_ratio=0.05" for an
/// added axis, "--poincare" or "--shard" without values). The refusal names
/// the option that differs, the file's value and the given one, and leaves
/// the file as it was.
#[test]
fn a_resume_with_other_arguments_names_the_option_and_both_values() {
    let dir = scratch("resume-mismatch");
    let path = dir.join("r.mcap");
    let file = path.to_str().expect("utf-8");
    let common = [
        "sweep",
        "--backend",
        "cpu",
        "--check",
        "0",
        "--transient",
        "2",
        "--speed",
        "2000,3000",
    ];
    let made = gearsweep(&[&common[..], &["--cycles", "4", "--out", file]].concat());
    assert!(made.status.success(), "{}", text(&made));
    let before = std::fs::read(&path).expect("file");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--cycles", "5"],
            "--cycles (run.recorded_cycles): 4 in the file, 5 given",
        ),
        (
            &["--cycles", "4", "--axis", "mesh.damping_ratio=0.05,0.06"],
            "--axis mesh.damping_ratio: not swept in the file, 0.05,0.06 given",
        ),
        (
            &["--cycles", "4", "--poincare", "7"],
            "--poincare: 100 in the file, 7 given",
        ),
        (
            &["--cycles", "4", "--model", "traditional"],
            "--model: improved in the file, traditional given",
        ),
        (
            &["--cycles", "4", "--shard", "1/2"],
            "--shard: none (the whole grid) in the file, 1/2 given",
        ),
    ];
    for (flags, named) in cases {
        let refused = gearsweep(&[&common[..], flags, &["--resume", file]].concat());
        assert_eq!(
            refused.status.code(),
            Some(2),
            "{flags:?}: {}",
            text(&refused)
        );
        assert!(
            text(&refused).contains(named),
            "{flags:?}: {}",
            text(&refused)
        );
        assert!(
            !text(&refused).contains("continuation="),
            "{}",
            text(&refused)
        );
    }
    assert_eq!(
        std::fs::read(&path).expect("file"),
        before,
        "left as it was"
    );
}

//! Runs that cannot lose or leave behind their files: a CPU sweep interrupted
//! halfway keeps its completed chunks and resumes to the uninterrupted
//! records; a closed stdout or stderr does not cost a run its file or its
//! exit status; an interrupted `simulate --out` leaves no `.partial`.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use common::{gearsweep, gearsweep_command, member_messages, scratch, text};

/// How long any wait in these tests may take at most, however loaded the
/// machine: far beyond the few seconds each run takes on an idle one.
const PATIENCE: Duration = Duration::from_secs(300);

/// One test at a time: the interruption is timed against a measured run, and
/// the simulations would load the cores under it.
fn serial() -> MutexGuard<'static, ()> {
    static SERIAL: Mutex<()> = Mutex::new(());
    SERIAL
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn partial(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

fn utf8(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

fn interrupt(child: &Child) {
    let signal = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success(), "kill -INT {}", child.id());
}

/// A CPU sweep of 71 speeds with a short transient, with the backend's own
/// chunks (no --chunk): several chunks of a few members per thread.
const SWEEP: &[&str] = &[
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "2000:9000:100",
    "--transient",
    "500",
    "--cycles",
    "40",
    "--poincare",
    "20",
];

fn sweep(extra: &[&str]) -> Output {
    let args: Vec<&str> = SWEEP.iter().chain(extra).copied().collect();
    gearsweep(&args)
}

#[test]
fn interrupted_cpu_sweep_keeps_completed_chunks_and_resumes_to_the_same_records() {
    let _serial = serial();
    let dir = scratch("cpu-interrupt");
    let full = dir.join("full.mcap");
    let started = Instant::now();
    let run = sweep(&["--out", utf8(&full)]);
    assert!(run.status.success(), "{}", text(&run));
    // Halfway through the time the whole sweep took: some, not all, members
    // are done however loaded the machine is.
    let halfway = started.elapsed() / 2;

    let part = dir.join("part.mcap");
    let args: Vec<&str> = SWEEP
        .iter()
        .copied()
        .chain(["--out", utf8(&part)])
        .collect();
    let child = gearsweep_command()
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(halfway);
    interrupt(&child);
    let stopped = child.wait_with_output().expect("ends");
    assert_eq!(stopped.status.code(), Some(130), "{}", text(&stopped));
    assert!(!partial(&part).exists(), "no .partial left");

    let kept = member_messages(&part);
    let all = member_messages(&full);
    assert!(
        !kept.is_empty() && kept.len() < all.len(),
        "kept {} of {} messages: the CPU's chunks must be small enough that an interrupt keeps the completed members\n{}",
        kept.len(),
        all.len(),
        text(&stopped)
    );
    for (key, bytes) in &kept {
        assert_eq!(Some(bytes), all.get(key), "{key:?} as uninterrupted");
    }
    let resumed = sweep(&["--resume", utf8(&part)]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert_eq!(
        member_messages(&part),
        all,
        "resumed = uninterrupted records"
    );
}

#[test]
fn sweep_whose_reader_closes_stdout_after_one_line_still_finishes_its_file() {
    let _serial = serial();
    let dir = scratch("closed-stdout");
    let path = dir.join("sweep.mcap");
    let args: Vec<&str> = SWEEP
        .iter()
        .copied()
        .chain(["--out", utf8(&path)])
        .collect();
    let mut child = gearsweep_command()
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let mut reader = BufReader::new(child.stdout.take().expect("piped stdout"));
    let mut first = String::new();
    reader.read_line(&mut first).expect("a first line");
    assert!(first.starts_with("gearsweep sweep"), "{first}");
    drop(reader); // as `| head -1` does: the results are printed to no one
    let output = child.wait_with_output().expect("ends");
    assert!(
        output.status.success(),
        "exit {:?}\n{}",
        output.status.code(),
        text(&output)
    );
    assert!(!partial(&path).exists(), "no .partial left");
    let inspect = gearsweep(&["inspect", utf8(&path)]);
    assert!(inspect.status.success(), "{}", text(&inspect));
    assert_eq!(
        member_messages(&path)
            .keys()
            .filter(|(topic, _)| topic == "/sweep/member")
            .count(),
        71,
        "every member in the file"
    );
}

/// The write end of a pipe whose reader has already exited: every write to
/// it fails with EPIPE.
fn closed_pipe() -> Stdio {
    let mut reader = Command::new("true")
        .stdin(Stdio::piped())
        .spawn()
        .expect("true runs");
    let write_end = reader.stdin.take().expect("piped stdin");
    reader.wait().expect("true ends");
    Stdio::from(write_end)
}

#[test]
fn closed_stderr_does_not_turn_a_usage_error_into_a_panic() {
    let _serial = serial();
    let output = gearsweep_command()
        .args(["sweep", "--backend", "cpu", "--speed", "fast"])
        .stdout(Stdio::piped())
        .stderr(closed_pipe())
        .output()
        .expect("runs");
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
}

#[test]
fn closed_stdout_does_not_turn_a_printed_config_into_a_panic() {
    let _serial = serial();
    let output = gearsweep_command()
        .arg("config")
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .expect("runs");
    assert!(output.status.success(), "{}", text(&output));
}

/// A long `simulate --out` (10 000 recorded cycles: a file of some 300 MB).
fn long_simulation(path: &Path) -> Child {
    gearsweep_command()
        .args(["simulate", "--cycles", "10000", "--out", utf8(path)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts")
}

#[test]
fn simulate_interrupted_while_integrating_exits_130_and_writes_nothing() {
    let _serial = serial();
    let dir = scratch("simulate-integrating");
    let path = dir.join("run.mcap");
    let child = long_simulation(&path);
    std::thread::sleep(Duration::from_millis(500));
    interrupt(&child);
    let output = child.wait_with_output().expect("ends");
    assert_eq!(output.status.code(), Some(130), "{}", text(&output));
    assert!(!partial(&path).exists(), "no .partial left");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_interrupted_while_writing_exits_130_and_leaves_no_partial() {
    let _serial = serial();
    let dir = scratch("simulate-writing");
    let path = dir.join("run.mcap");
    let mut child = long_simulation(&path);
    let started = Instant::now();
    // The signal arrives once the file is being written.
    while !partial(&path).exists() {
        assert!(
            child.try_wait().expect("waits").is_none(),
            "simulate ended before its .partial was seen"
        );
        assert!(started.elapsed() < PATIENCE, "no .partial appeared");
        std::thread::sleep(Duration::from_millis(2));
    }
    interrupt(&child);
    let output = child.wait_with_output().expect("ends");
    assert_eq!(output.status.code(), Some(130), "{}", text(&output));
    assert!(!partial(&path).exists(), "no .partial left");
    // What is kept is a whole file, never part of one.
    if path.exists() {
        let inspect = gearsweep(&["inspect", utf8(&path)]);
        assert!(inspect.status.success(), "{}", text(&inspect));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_killed_with_sigkill_resumes_from_its_partial_to_the_same_records() {
    let _serial = serial();
    let dir = scratch("sigkill");
    let full = dir.join("full.mcap");
    let run = sweep(&["--out", utf8(&full)]);
    assert!(run.status.success(), "{}", text(&run));
    let all = member_messages(&full);
    let members = all.len() / 2;

    let killed = dir.join("killed.mcap");
    let args: Vec<&str> = SWEEP
        .iter()
        .copied()
        .chain(["--out", utf8(&killed)])
        .collect();
    let kept = common::kill_once_a_member_is_written(&args, &partial(&killed));
    assert!(!killed.exists(), "a killed run leaves no finished file");
    assert!(kept < members, "killed before the end: {kept} of {members}");
    let inspect = gearsweep(&["inspect", utf8(&partial(&killed))]);
    assert_eq!(inspect.status.code(), Some(1), "{}", text(&inspect));
    assert!(
        text(&inspect).contains("TRUNCATED OR CORRUPT") && text(&inspect).contains("--resume"),
        "inspect says what a resume keeps: {}",
        text(&inspect)
    );

    let resumed = sweep(&["--resume", utf8(&killed)]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    let printed = text(&resumed);
    let kept_line = printed
        .lines()
        .find(|line| line.contains("kept") && line.contains(".partial"))
        .unwrap_or_else(|| panic!("no line on the kept members: {printed}"));
    let kept_now: usize = kept_line
        .split_whitespace()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{kept_line}"));
    assert!(kept_now >= kept, "{kept_line}: at least the {kept} seen");
    assert!(!partial(&killed).exists(), "the .partial became the file");
    assert_eq!(
        member_messages(&killed),
        all,
        "resumed after SIGKILL = uninterrupted records"
    );
}

/// A run whose recorded cycles cannot fit in memory (or on disk) is refused
/// at once with exit 2 naming `--cycles`, and leaves no file: `sweep` (the
/// DTE series of each member in flight) and `simulate` (every recorded step),
/// with and without `--out`. Before, the sweep aborted on a 128 GB allocation
/// and `simulate` with a backtrace.
#[test]
fn cycles_too_many_to_fit_are_refused_at_once_naming_cycles_and_leave_no_file() {
    let dir = scratch("huge-cycles");
    let out = dir.join("huge.mcap");
    let sweep = [
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000:2400:200",
        "--cycles",
        "1000000000",
    ];
    let simulate = ["simulate", "--cycles", "1000000000"];
    for args in [&sweep[..], &simulate[..]] {
        for with_out in [false, true] {
            let mut args = args.to_vec();
            if with_out {
                args.extend_from_slice(&["--out", utf8(&out)]);
            }
            let started = Instant::now();
            let run = gearsweep(&args);
            let printed = text(&run);
            assert_eq!(run.status.code(), Some(2), "{args:?}: {printed}");
            assert!(
                started.elapsed() < Duration::from_secs(10),
                "{args:?} took {:?}",
                started.elapsed()
            );
            assert!(
                printed.contains("--cycles = 1000000000") && printed.contains("available"),
                "{args:?}: {printed}"
            );
            assert!(!printed.contains("panicked"), "{printed}");
            let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
            assert!(left.is_empty(), "{args:?} left {left:?}");
        }
    }
}

/// The summary printed after a resume describes the whole sweep: its class
/// counts add up to every member of the file, not only those run now, and
/// its along-axis line equals the uninterrupted run's.
#[test]
fn the_summary_after_a_resume_describes_every_member_of_the_file() {
    let _serial = serial();
    let dir = scratch("resume-summary");
    let full = dir.join("full.mcap");
    let run = sweep(&["--out", utf8(&full)]);
    assert!(run.status.success(), "{}", text(&run));
    let killed = dir.join("killed.mcap");
    let args: Vec<&str> = SWEEP
        .iter()
        .copied()
        .chain(["--out", utf8(&killed)])
        .collect();
    common::kill_once_a_member_is_written(&args, &partial(&killed));
    let resumed = sweep(&["--resume", utf8(&killed)]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    let summary_lines = |output: &Output| -> Vec<String> {
        String::from_utf8_lossy(&output.stdout)
            .lines()
            .filter(|l| {
                l.contains("response classes")
                    || l.contains("full tooth-surface contact")
                    || l.contains("chaotic")
            })
            .map(str::to_string)
            .collect()
    };
    assert_eq!(
        summary_lines(&resumed),
        summary_lines(&run),
        "the resumed run's summary = the uninterrupted run's\n{}",
        text(&resumed)
    );
    let classes = summary_lines(&resumed)[0].clone();
    let counted: u64 = classes
        .split(": ")
        .nth(1)
        .expect("counts")
        .split(", ")
        .map(|c| {
            c.rsplit(' ')
                .next()
                .expect("n")
                .parse::<u64>()
                .expect("a count")
        })
        .sum();
    assert_eq!(counted, 71, "{classes}");
}

/// SIGTERM while a sweep draws its figures stops the drawing (issue 27,
/// item 5: it drew every figure and exited 0). The record was finished
/// before the figures, so it is complete; the run exits 130; the figures
/// written are whole and fewer than an undisturbed run writes.
#[test]
fn sigterm_while_figures_are_drawn_stops_the_drawing() {
    let _serial = serial();
    let dir = scratch("plot-stop");
    let out = dir.join("sweep.mcap");
    let plots = dir.join("plots");
    let child = gearsweep_command()
        .args([
            "sweep",
            "--model",
            "all",
            "--speed",
            "2000:2600:20",
            "--cycles",
            "30",
            "--transient",
            "10",
            "--spectrum",
            "--backend",
            "cpu",
            "--format",
            "png,svg,pdf",
            "--out",
            utf8(&out),
            "--plot",
            utf8(&plots),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let started = Instant::now();
    let figures = |dir: &Path| -> usize {
        std::fs::read_dir(dir).map_or(0, |entries| {
            entries
                .filter_map(Result::ok)
                .filter(|e| !e.file_name().to_string_lossy().ends_with(".partial"))
                .count()
        })
    };
    while figures(&plots) == 0 && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let signal = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success());
    let stopped = child.wait_with_output().expect("ends");
    assert_eq!(stopped.status.code(), Some(130), "{}", text(&stopped));
    assert!(
        text(&stopped).contains("while the figures were drawn"),
        "{}",
        text(&stopped)
    );
    assert!(
        out.exists() && !partial(&out).exists(),
        "the record is complete"
    );
    let drawn = figures(&plots);
    // The undisturbed run: the same sweep's figures, drawn from its file.
    let again = dir.join("again");
    let all = gearsweep_command()
        .args([
            "plot",
            utf8(&out),
            "--format",
            "png,svg,pdf",
            "--plot",
            utf8(&again),
        ])
        .output()
        .expect("plot runs");
    assert!(all.status.success(), "{}", text(&all));
    assert!(
        drawn >= 1 && drawn < figures(&again),
        "{drawn} of {} figures drawn",
        figures(&again)
    );
}

/// A stop in the middle of a CPU chunk keeps the members that chunk had
/// finished (issue 27, item 5: the whole chunk was dropped, "kept 0 of 16"
/// for a sweep of one chunk): here 16 members, one chunk of lane groups run
/// one after another on each core, stopped at 60 % of the time the whole
/// sweep takes. The kept members are the uninterrupted run's, and
/// `--resume` completes the file to the same records.
#[test]
fn a_stop_inside_a_cpu_chunk_keeps_the_members_it_finished() {
    let _serial = serial();
    let dir = scratch("cpu-chunk-stop");
    let flags = [
        "sweep",
        "--speed",
        "2000:2150:10",
        "--transient",
        "1500",
        "--cycles",
        "10",
        "--backend",
        "cpu",
    ];
    let full = dir.join("full.mcap");
    let started = Instant::now();
    let run = gearsweep_command()
        .args(flags)
        .args(["--out", utf8(&full)])
        .output()
        .expect("runs");
    assert!(run.status.success(), "{}", text(&run));
    let whole = started.elapsed();
    let part = dir.join("part.mcap");
    let child = gearsweep_command()
        .args(flags)
        .args(["--out", utf8(&part)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(whole.mul_f64(0.6));
    interrupt(&child);
    let stopped = child.wait_with_output().expect("ends");
    assert_eq!(stopped.status.code(), Some(130), "{}", text(&stopped));
    let kept = member_messages(&part);
    let all = member_messages(&full);
    assert!(
        !kept.is_empty() && kept.len() < all.len(),
        "kept {} of {} messages of a one-chunk sweep\n{}",
        kept.len(),
        all.len(),
        text(&stopped)
    );
    for (key, bytes) in &kept {
        assert_eq!(Some(bytes), all.get(key), "{key:?} as uninterrupted");
    }
    let resumed = gearsweep_command()
        .args(flags)
        .args(["--resume", utf8(&part)])
        .output()
        .expect("runs");
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert_eq!(
        member_messages(&part),
        all,
        "resumed = uninterrupted records"
    );
}

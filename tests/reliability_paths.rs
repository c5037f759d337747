//! Files that cannot be lost or corrupted (docs/RELIABILITY.md): one writer
//! per output file (a second run is refused naming the first; a lock left by
//! a killed run does not block), and output paths that are checked before any
//! work (a directory, a missing directory, a special file, a `.partial` that
//! is a link, an unusable `--plot` directory, a name that is not UTF-8).
//! Every path is under the test's scratch directory.

mod common;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use common::{gearsweep, gearsweep_command, scratch, text};

/// A CPU sweep of a few seconds: 81 speeds × 150 cycles.
const LONG_SWEEP: &[&str] = &[
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "1000:9000:100",
    "--transient",
    "100",
    "--cycles",
    "50",
];

/// A sweep of a fraction of a second (3 speeds, 4 cycles).
const SHORT_SWEEP: &[&str] = &[
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "2000,4000,6000",
    "--transient",
    "2",
    "--cycles",
    "2",
];

const SHORT_SIMULATE: &[&str] = &["simulate", "--transient", "2", "--cycles", "2"];

fn run(base: &[&str], extra: &[&str]) -> Output {
    let args: Vec<&str> = base.iter().chain(extra).copied().collect();
    gearsweep(&args)
}

fn utf8(path: &Path) -> &str {
    path.to_str().expect("scratch paths are UTF-8")
}

fn lock_of(path: &Path) -> PathBuf {
    PathBuf::from(format!("{}.lock", utf8(path)))
}

fn partial_of(path: &Path) -> PathBuf {
    PathBuf::from(format!("{}.partial", utf8(path)))
}

/// Starts the long sweep into `out` and waits until it holds the lock.
fn start_long_sweep(out: &Path) -> Child {
    let mut child = gearsweep_command()
        .args(LONG_SWEEP)
        .args(["--out", utf8(out)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    while !lock_of(out).exists() {
        if let Some(status) = child.try_wait().expect("wait") {
            panic!("the first sweep ended ({status}) before taking its lock");
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no lock file after 60 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// The `/sweep/member` messages of a readable MCAP file.
fn members_in(path: &Path) -> usize {
    let bytes = std::fs::read(path).expect("the file");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|message| message.expect("a readable message"))
        .filter(|message| message.channel.topic == "/sweep/member")
        .count()
}

/// The run stopped with exit 2 before integrating anything.
fn assert_refused_before_work(output: &Output, what: &str) {
    assert_eq!(output.status.code(), Some(2), "{what}: {}", text(output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        !stdout.contains("integrated") && !stdout.contains("DTE peak-to-peak"),
        "{what}: work was done before the refusal: {stdout}"
    );
}

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("scratch directory")
        .map(|entry| {
            entry
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}

#[test]
fn a_second_sweep_on_one_out_is_refused_naming_the_first_which_completes() {
    let dir = scratch("concurrent");
    let out = dir.join("x.mcap");
    let mut first = start_long_sweep(&out);
    let second = run(SHORT_SWEEP, &["--out", utf8(&out)]);
    let first_pid = first.id();
    let status = first.wait().expect("the first sweep ends");
    assert_eq!(second.status.code(), Some(2), "{}", text(&second));
    let message = String::from_utf8_lossy(&second.stderr);
    assert!(
        message.contains(&format!("pid {first_pid}")) && message.contains("1000:9000:100"),
        "the refusal names the holder: {message}"
    );
    assert!(status.success(), "the first sweep completes: {status}");
    assert_eq!(members_in(&out), 81, "the first sweep's file is whole");
    assert_eq!(entries(&dir), ["x.mcap"], "no lock or partial left");
}

#[test]
fn a_resume_of_a_file_another_process_holds_is_refused_then_proceeds() {
    let dir = scratch("resume-held");
    let out = dir.join("x.mcap");
    let made = run(SHORT_SWEEP, &["--out", utf8(&out)]);
    assert!(made.status.success(), "{}", text(&made));
    // This test process plays the other writer: it holds the lock file.
    let holder = File::create_new(lock_of(&out)).expect("lock file");
    std::io::Write::write_all(&mut &holder, b"pid 4242\ncommand the other run\n").expect("write");
    holder.try_lock().expect("the test holds the lock");
    let before = std::fs::read(&out).expect("file");
    let refused = run(SHORT_SWEEP, &["--resume", utf8(&out)]);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("pid 4242 command the other run"),
        "{}",
        text(&refused)
    );
    assert_eq!(std::fs::read(&out).expect("file"), before, "file untouched");
    drop(holder);
    let resumed = run(SHORT_SWEEP, &["--resume", utf8(&out)]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert_eq!(members_in(&out), 3);
}

#[test]
fn a_lock_left_by_a_killed_sweep_does_not_block_the_next() {
    let dir = scratch("stale");
    let out = dir.join("x.mcap");
    let mut first = start_long_sweep(&out);
    first.kill().expect("SIGKILL");
    first.wait().expect("reaped");
    assert!(lock_of(&out).exists(), "a killed run leaves its lock file");
    let next = run(SHORT_SWEEP, &["--out", utf8(&out)]);
    assert!(next.status.success(), "{}", text(&next));
    assert_eq!(members_in(&out), 3);
    assert_eq!(entries(&dir), ["x.mcap"], "stale lock and partial gone");
}

#[test]
fn a_directory_as_out_is_refused_before_work() {
    let dir = scratch("out-dir");
    let out = dir.join("d");
    std::fs::create_dir(&out).expect("dir");
    for base in [SHORT_SWEEP, SHORT_SIMULATE] {
        let output = run(base, &["--out", utf8(&out)]);
        assert_refused_before_work(&output, base[0]);
        assert_eq!(entries(&dir), ["d"]);
        assert!(entries(&out).is_empty());
    }
}

#[test]
fn an_out_in_a_missing_directory_is_refused_before_work() {
    let dir = scratch("out-missing");
    for out in ["newdir/", "newdir/x.mcap"] {
        let out = format!("{}/{out}", utf8(&dir));
        for base in [SHORT_SWEEP, SHORT_SIMULATE] {
            let output = run(base, &["--out", &out]);
            assert_refused_before_work(&output, &format!("{} --out {out}", base[0]));
            assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
        }
    }
}

#[cfg(unix)]
#[test]
fn a_special_file_as_out_is_refused_before_work() {
    let dir = scratch("out-fifo");
    let out = dir.join("pipe.mcap");
    let made = std::process::Command::new("mkfifo")
        .arg(&out)
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    for base in [SHORT_SWEEP, SHORT_SIMULATE] {
        let output = run(base, &["--out", utf8(&out)]);
        assert_refused_before_work(&output, base[0]);
        assert_eq!(entries(&dir), ["pipe.mcap"]);
    }
}

#[cfg(unix)]
#[test]
fn a_partial_that_is_a_link_is_refused_and_its_target_unchanged() {
    let dir = scratch("partial-link");
    let out = dir.join("x.mcap");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "keep me").expect("victim");
    std::os::unix::fs::symlink(&victim, partial_of(&out)).expect("link");
    for base in [SHORT_SWEEP, SHORT_SIMULATE] {
        let output = run(base, &["--out", utf8(&out)]);
        assert_refused_before_work(&output, base[0]);
        assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "keep me");
        assert_eq!(entries(&dir), ["victim.txt", "x.mcap.partial"]);
    }
}

#[test]
fn a_regular_partial_left_by_a_dead_run_is_replaced() {
    let dir = scratch("partial-stale");
    let out = dir.join("x.mcap");
    std::fs::write(partial_of(&out), "half a file").expect("stale partial");
    let output = run(SHORT_SWEEP, &["--out", utf8(&out)]);
    assert!(output.status.success(), "{}", text(&output));
    assert_eq!(members_in(&out), 3);
    assert_eq!(entries(&dir), ["x.mcap"]);
}

#[test]
fn an_unusable_plot_directory_is_refused_before_work() {
    let dir = scratch("plot");
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").expect("file");
    let missing = dir.join("missing").join("plots");
    for plot in [&file, &missing] {
        for base in [SHORT_SWEEP, SHORT_SIMULATE] {
            let output = run(base, &["--plot", utf8(plot)]);
            assert_refused_before_work(&output, &format!("{} --plot {}", base[0], plot.display()));
            assert_eq!(entries(&dir), ["a-file"]);
        }
    }
}

#[cfg(unix)]
#[test]
fn an_out_name_that_is_not_utf8_is_written() {
    use std::os::unix::ffi::OsStrExt;
    let dir = scratch("non-utf8");
    let out = dir.join(std::ffi::OsStr::from_bytes(b"run-\xff.mcap"));
    for (base, name) in [(SHORT_SIMULATE, "simulate"), (SHORT_SWEEP, "sweep")] {
        let output = gearsweep_command()
            .args(base)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("the binary runs");
        assert!(output.status.success(), "{name}: {}", text(&output));
        assert!(out.is_file(), "{name}");
        assert_eq!(entries(&dir).len(), 1, "{name}: {:?}", entries(&dir));
    }
}

/// A `NAME.png.partial` that is a symbolic link (left by anyone) neither
/// fails the run after its work nor is written through: the link is
/// removed, its target kept, and the figure written (issue 27, item 10).
#[cfg(unix)]
#[test]
fn a_plot_partial_that_is_a_link_is_removed_not_followed() {
    let dir = scratch("plot-partial-link");
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).expect("plots");
    let victim = dir.join("victim");
    std::fs::write(&victim, "keep").expect("victim");
    std::os::unix::fs::symlink(&victim, plots.join("bifurcation.png.partial")).expect("link");
    let run = run(SHORT_SWEEP, &["--plot", utf8(&plots)]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(std::fs::read_to_string(&victim).expect("victim"), "keep");
    assert!(std::fs::symlink_metadata(plots.join("bifurcation.png"))
        .expect("figure")
        .is_file());
    assert!(std::fs::symlink_metadata(plots.join("bifurcation.png.partial")).is_err());
}

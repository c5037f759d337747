//! The sweep job (`gearsweep::job`) that every front door runs: the records
//! derived from members (attractors and basins, maps, counts) come from the
//! file's complete member set whether the run was whole, stopped and resumed,
//! or sharded and merged; an unfinished record is removed by its drop; a
//! stopped job finishes its file as interrupted and resumable.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::job::{JobError, SweepJob, SweepReport, SweepSpec};
use gearsweep::model::{Config, Variant};
use gearsweep::output::recorder::Compression;
use gearsweep::output::sweep_file::Part;
use gearsweep::output::sweep_run::RecordSink;
use gearsweep::sweep::resources::{check_resources, InFlight, Machine};
use gearsweep::sweep::study::GridRequest;
use gearsweep::sweep::{
    keys, Axis, Backend, BackendError, BackendInfo, MemberJob, MemberRecord, Outcome, RunPlan,
    StopToken, SweepOptions,
};

use common::{gearsweep, member_messages, scratch, text};

/// 2 speeds × 12 starts of the traditional model, short runs, chunks of 5
/// members (so chunks cut across parameter points).
fn ensemble_spec(out: &Path, resume: Option<PathBuf>) -> SweepSpec {
    let mut base = Config::default();
    base.run.transient_cycles = 10;
    base.run.recorded_cycles = 10;
    let request = GridRequest {
        models: vec![Variant::Traditional],
        axes: vec![Axis::numbers(keys::SPEED, vec![2000.0, 2200.0])],
        initial: Some(12),
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: None,
        continuation_axis: None,
    };
    let grid = request.build(&base).expect("grid");
    SweepSpec {
        base,
        grid,
        options: SweepOptions {
            poincare_k: 10,
            chunk_limit: Some(5),
            ..SweepOptions::default()
        },
        part: Part::All,
        out: Some(out.to_path_buf()),
        resume,
        check: 0,
        figures: false,
        command_line: "test".to_string(),
        stop: StopToken::new(),
        compression: Compression::Zstd,
        limits: Default::default(),
    }
}

/// The CPU reference that stops (as after Ctrl-C) before its chunk number
/// `stop_at`, or fails with a device error there.
struct StopAt {
    chunks: AtomicUsize,
    stop_at: usize,
    error: Option<BackendError>,
}

impl StopAt {
    fn new(stop_at: usize) -> StopAt {
        StopAt {
            chunks: AtomicUsize::new(0),
            stop_at,
            error: None,
        }
    }
}

impl Backend for StopAt {
    fn info(&self) -> BackendInfo {
        CpuBackend.info()
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        CpuBackend.max_chunk_members(plan)
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        if self.chunks.fetch_add(1, Ordering::SeqCst) == self.stop_at {
            return Err(match &self.error {
                Some(BackendError::Device(text)) => BackendError::Device(text.clone()),
                _ => BackendError::Stopped,
            });
        }
        CpuBackend.integrate(jobs, plan, progress)
    }
}

fn run(spec: SweepSpec, backend: &mut dyn Backend) -> Result<SweepReport, JobError> {
    SweepJob::prepare(spec)
        .expect("a valid job")
        .run(backend, None, &mut [], &mut |_| {}, &|_| {})
}

/// Every message of `topic` in `path`, in file order.
fn messages(path: &Path, topic: &str) -> Vec<Vec<u8>> {
    let bytes = std::fs::read(path).expect("file");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|m| m.expect("readable"))
        .filter(|m| m.channel.topic == topic)
        .map(|m| m.data.to_vec())
        .collect()
}

#[test]
fn a_stopped_then_resumed_ensemble_has_the_attractors_of_the_uninterrupted_one() {
    let dir = scratch("job-resume");
    let full = dir.join("full.mcap");
    let whole = run(ensemble_spec(&full, None), &mut CpuBackend).expect("runs");
    assert_eq!(whole.outcome, Outcome::Complete);

    // Stopped before its third chunk of five members: points cut mid-way.
    let part = dir.join("part.mcap");
    let stopped = run(ensemble_spec(&part, None), &mut StopAt::new(2)).expect("stops cleanly");
    assert_eq!(stopped.outcome, Outcome::Interrupted);
    assert_eq!(stopped.written.as_ref().map(|w| w.members), Some(10));
    assert!(part.exists(), "an interrupted job finishes its file");

    let resumed = run(ensemble_spec(&part, Some(part.clone())), &mut CpuBackend).expect("resumes");
    assert_eq!(resumed.outcome, Outcome::Complete);
    assert_eq!(member_messages(&part), member_messages(&full));
    let attractors = messages(&full, "/sweep/attractors");
    assert_eq!(attractors.len(), 2, "one set per parameter point");
    assert_eq!(messages(&part, "/sweep/attractors"), attractors);
    assert_eq!(resumed.attractors, whole.attractors);
    assert_eq!(resumed.tally, whole.tally, "the counts cover every member");
    assert_eq!((resumed.members_kept, resumed.members_run), (10, 14));

    // A resume of the complete file runs nothing and keeps its attractors.
    let again = run(ensemble_spec(&part, Some(part.clone())), &mut CpuBackend).expect("no-op");
    assert_eq!((again.members_kept, again.members_run), (24, 0));
    assert_eq!(messages(&part, "/sweep/attractors"), attractors);
}

#[test]
fn a_failed_job_removes_its_unfinished_file_and_lock() {
    let dir = scratch("job-failed");
    let out = dir.join("failed.mcap");
    let mut backend = StopAt::new(1);
    backend.error = Some(BackendError::Device("lost".to_string()));
    let failed = run(ensemble_spec(&out, None), &mut backend);
    assert!(matches!(failed, Err(JobError::Sweep(_))), "a device error");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert!(left.is_empty(), "nothing left behind: {left:?}");
}

#[test]
fn a_record_dropped_unfinished_removes_its_partial() {
    let dir = scratch("job-drop");
    let out = dir.join("dropped.mcap");
    let job = SweepJob::prepare(ensemble_spec(&out, None)).expect("job");
    let record =
        RecordSink::create(&out, &job.sweep, Part::All, Compression::Zstd).expect("created");
    assert!(dir.join("dropped.mcap.partial").exists());
    drop(record);
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(left.is_empty(), "no .partial, no .lock after the drop");
}

#[test]
fn merged_shards_of_an_ensemble_regroup_the_attractors_over_all_starts() {
    let dir = scratch("job-merge");
    let path = |name: &str| dir.join(name).to_str().expect("utf-8").to_string();
    let common = [
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000,2200",
        "--cycles",
        "10",
        "--transient",
        "10",
        "--initial",
        "12",
        "--poincare",
        "10",
    ];
    let whole = path("whole.mcap");
    let ran = gearsweep(&[&common[..], &["--out", &whole]].concat());
    assert!(ran.status.success(), "{}", text(&ran));
    // Three shards of 8 members: the first point's starts span two of them.
    let mut shards = Vec::new();
    for k in 0..3 {
        let shard = path(&format!("shard{k}.mcap"));
        let spec = format!("{k}/3");
        let ran = gearsweep(&[&common[..], &["--shard", &spec, "--out", &shard]].concat());
        assert!(ran.status.success(), "{}", text(&ran));
        shards.push(shard);
    }
    let merged = path("merged.mcap");
    // Named in reverse order (merge puts them in shard order).
    let mut args = vec!["merge", merged.as_str()];
    args.extend(shards.iter().rev().map(String::as_str));
    let ran = gearsweep(&args);
    assert!(ran.status.success(), "{}", text(&ran));
    let expected = messages(Path::new(&whole), "/sweep/attractors");
    assert_eq!(expected.len(), 2);
    assert_eq!(messages(Path::new(&merged), "/sweep/attractors"), expected);
}

#[test]
fn a_continuation_job_refuses_a_shard_naming_the_flag() {
    let dir = scratch("job-continuation");
    let mut spec = ensemble_spec(&dir.join("c.mcap"), None);
    let request = GridRequest {
        models: vec![Variant::Traditional],
        axes: vec![Axis::numbers(keys::SPEED, vec![2000.0, 2200.0])],
        initial: None,
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: Some("up".to_string()),
        continuation_axis: None,
    };
    spec.grid = request.build(&spec.base).expect("grid");
    spec.part = Part::Shard(0, 2);
    let refused = SweepJob::prepare(spec).expect_err("refused");
    assert!(refused.is_input());
    assert!(refused.to_string().contains("--shard"), "{refused}");
}

#[test]
fn a_grid_whose_size_overflows_64_bits_is_refused_naming_its_size() {
    // 3 axes of 65,536 values × 65,536 starts = 2^64 members: the product
    // wrapped to 0 and ran an empty "complete" sweep.
    let base = Config::default();
    let values = |first: f64, step: f64| (0..65_536).map(|i| first + i as f64 * step).collect();
    let request = GridRequest {
        models: vec![Variant::Traditional],
        axes: vec![
            Axis::numbers(keys::SPEED, values(1000.0, 1.0)),
            Axis::numbers(&keys::RA, values(0.1, 1e-5)),
            Axis::numbers(&keys::DIM, values(1.1, 1e-6)),
        ],
        initial: Some(65_536),
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: None,
        continuation_axis: None,
    };
    let refused = request.build(&base).expect_err("refused");
    let text = refused.to_string();
    assert!(text.contains("grid size"), "{text}");
    assert!(text.contains("1.8447e19 members"), "{text}");
    // One axis fewer is within 64 bits, and still past the member limit.
    let mut smaller = request.clone();
    smaller.axes.pop();
    let text = smaller.build(&base).expect_err("refused").to_string();
    assert!(text.contains("2.8147e14 members"), "{text}");
}

/// The small sweep of the file-size-limit test: 29 members in chunks of 2.
const LIMITED: &[&str] = &[
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "2000:9000:250",
    "--cycles",
    "40",
    "--transient",
    "100",
    "--poincare",
    "20",
    "--chunk",
    "2",
];

#[test]
fn a_write_past_the_file_size_limit_keeps_the_complete_chunks_for_resume() {
    let dir = scratch("job-fsize");
    let full = dir.join("full.mcap");
    let mut args: Vec<&str> = LIMITED.to_vec();
    args.extend(["--out", full.to_str().expect("utf-8")]);
    let ran = gearsweep(&args);
    assert!(ran.status.success(), "{}", text(&ran));
    let size = std::fs::metadata(&full).expect("written").len();

    // `ulimit -f` in KiB: half the record. SIGXFSZ used to end the run
    // without a word and the failed write removed every completed member.
    let limited = dir.join("limited.mcap");
    let limit_kib = (size / 2 / 1024).max(1);
    let mut script = format!(
        "ulimit -f {limit_kib}; exec '{}'",
        env!("CARGO_BIN_EXE_gearsweep")
    );
    for arg in LIMITED {
        script.push_str(&format!(" '{arg}'"));
    }
    script.push_str(&format!(" --out '{}'", limited.display()));
    let cut = std::process::Command::new("bash")
        .args(["-c", &script])
        .output()
        .expect("bash runs");
    let said = text(&cut);
    assert_eq!(cut.status.code(), Some(1), "{said}");
    let partial = dir.join("limited.mcap.partial");
    assert!(
        said.contains(&partial.display().to_string()),
        "names the file: {said}"
    );
    assert!(said.contains("--resume"), "{said}");
    let kept = common::recoverable_members(&partial);
    assert!(kept > 0 && kept < 29, "kept {kept} members");

    let mut resume: Vec<&str> = LIMITED.to_vec();
    resume.extend(["--resume", limited.to_str().expect("utf-8")]);
    let resumed = gearsweep(&resume);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert!(
        text(&resumed).contains(&format!("kept {kept} members")),
        "{}",
        text(&resumed)
    );
    assert_eq!(member_messages(&limited), member_messages(&full));
}

/// The CPU reference that requests `token` as its chunk number `at` starts
/// (as a signal handler would mid-chunk), then integrates it under the token.
struct RequestAt {
    token: StopToken,
    at: usize,
    chunks: usize,
}

impl Backend for RequestAt {
    fn info(&self) -> BackendInfo {
        CpuBackend.info()
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        CpuBackend.max_chunk_members(plan)
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        if self.chunks == self.at {
            self.token.request();
        }
        self.chunks += 1;
        CpuBackend.integrate_until(jobs, plan, progress, &self.token)
    }
}

#[test]
fn two_jobs_in_one_process_stop_separately() {
    let dir = scratch("job-two-stops");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let token = StopToken::new();
    let mut spec = ensemble_spec(&a, None);
    spec.stop = token.clone();
    let mut backend = RequestAt {
        token: token.clone(),
        at: 1,
        chunks: 0,
    };
    // Stopped while its second chunk runs: that chunk is dropped.
    let stopped = run(spec, &mut backend).expect("stops cleanly");
    assert_eq!(stopped.outcome, Outcome::Interrupted);
    assert_eq!(stopped.written.map(|w| w.members), Some(5));
    assert!(token.is_requested());
    // Another job in the same process, with its own token, runs whole.
    let whole = run(ensemble_spec(&b, None), &mut CpuBackend).expect("runs");
    assert_eq!(whole.outcome, Outcome::Complete);
    assert_eq!(whole.members_run, 24);
}

/// The chunk compressions of a file's chunks ("zstd", "" for none).
fn chunk_compressions(path: &Path) -> BTreeSet<String> {
    let bytes = std::fs::read(path).expect("file");
    mcap::read::LinearReader::new(&bytes)
        .expect("an MCAP file")
        .filter_map(|record| match record.expect("readable") {
            mcap::records::Record::Chunk { header, .. } => Some(header.compression),
            _ => None,
        })
        .collect()
}

#[test]
fn the_compression_variable_is_an_option_of_the_edge_and_a_bad_value_is_refused() {
    let dir = scratch("job-compression");
    let sweep = |name: &str, value: Option<&str>| {
        let out = dir.join(name);
        let mut command = common::gearsweep_command();
        command.args([
            "sweep",
            "--backend",
            "cpu",
            "--speed",
            "2000",
            "--cycles",
            "5",
            "--transient",
            "5",
            "--out",
        ]);
        command.arg(&out);
        if let Some(value) = value {
            command.env("GEARSWEEP_MCAP_COMPRESSION", value);
        }
        (command.output().expect("runs"), out)
    };
    let (ran, plain) = sweep("none.mcap", Some("none"));
    assert!(ran.status.success(), "{}", text(&ran));
    assert_eq!(chunk_compressions(&plain), BTreeSet::from([String::new()]));
    let (ran, packed) = sweep("zstd.mcap", None);
    assert!(ran.status.success(), "{}", text(&ran));
    assert_eq!(
        chunk_compressions(&packed),
        BTreeSet::from(["zstd".to_string()])
    );
    // lz4 (not built in) and a typo used to write zstd without a word.
    for value in ["lz4", "bogus"] {
        let (refused, out) = sweep(&format!("{value}.mcap"), Some(value));
        assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
        assert!(
            text(&refused).contains("GEARSWEEP_MCAP_COMPRESSION"),
            "{}",
            text(&refused)
        );
        assert!(!out.exists() && !dir.join(format!("{value}.mcap.partial")).exists());
    }
}

/// A machine of stated means.
struct Means {
    memory: Option<u64>,
    disk: Option<u64>,
}

impl Machine for Means {
    fn available_memory_bytes(&self) -> Option<u64> {
        self.memory
    }

    fn free_disk_bytes(&self, _dir: &Path) -> Option<u64> {
        self.disk
    }
}

#[test]
fn the_estimates_count_the_poincare_points_a_member_keeps_on_the_machine_they_are_given() {
    let sweep_of = |cycles: u32, poincare_k: u32| {
        let mut base = Config::default();
        base.run.recorded_cycles = cycles;
        let speeds = (0..1000).map(|i| 2000.0 + i as f64).collect();
        let grid = gearsweep::sweep::Grid::along_speed(vec![Variant::Improved], speeds, &base)
            .expect("grid");
        let options = SweepOptions {
            poincare_k,
            ..SweepOptions::default()
        };
        gearsweep::sweep::Sweep::new(grid, base, &options).expect("sweep")
    };
    let out = Path::new("sweep.mcap");
    let unknown = Means {
        memory: None,
        disk: None,
    };
    let estimate = |sweep: &gearsweep::sweep::Sweep, machine: &dyn Machine| {
        check_resources(
            sweep,
            false,
            Some(out),
            1000,
            InFlight {
                members: 8,
                ..InFlight::default()
            },
            machine,
        )
    };
    // Ten recorded cycles leave ten Poincaré points whatever --poincare keeps
    // at most (the estimate assumed 100: 1.02 GB for 22.6 MB written).
    let ten = estimate(&sweep_of(10, 100), &unknown).expect("fits");
    let kept = estimate(&sweep_of(10, 10), &unknown).expect("fits");
    assert_eq!(ten.record_bytes, kept.record_bytes);
    assert!(
        ten.record_bytes
            < estimate(&sweep_of(100, 100), &unknown)
                .expect("fits")
                .record_bytes
    );
    // A disk with less free than the record needs refuses, naming --out.
    let small = Means {
        memory: None,
        disk: Some(ten.record_bytes / 2),
    };
    let refused = estimate(&sweep_of(10, 100), &small).expect_err("refused");
    assert!(refused.to_string().contains("--out"), "{refused}");
    let low_memory = Means {
        memory: Some(1000),
        disk: None,
    };
    assert!(estimate(&sweep_of(10, 100), &low_memory).is_err());
}

#[test]
fn requests_that_would_run_otherwise_than_asked_are_refused_naming_the_flag() {
    let cases: &[(&[&str], &str)] = &[
        // A value given twice ran twice, silently.
        (&["--speed", "2000,2000"], "--speed"),
        (&["--axis", "friction.law=xu2007,xu2007"], "friction.law"),
        // A seed without --initial seeded nothing.
        (
            &["--speed", "2000", "--initial-seed", "3"],
            "--initial-seed",
        ),
        // Continuation over an unsorted list ran in list order.
        (
            &["--speed", "2400,2000", "--continuation", "up"],
            "--continuation",
        ),
        (
            &["--speed", "2000", "--continuation-axis", "run.speed_rpm"],
            "--continuation-axis",
        ),
        // --ra sets both gears: the record named one Ra while gear 1 ran another.
        (
            &["--ra", "0.4,0.8", "--axis", "surface.ra_1_um=0.6"],
            "surface.ra_1_um",
        ),
    ];
    for (flags, named) in cases {
        let mut args = vec![
            "sweep",
            "--backend",
            "cpu",
            "--cycles",
            "5",
            "--transient",
            "5",
        ];
        args.extend_from_slice(flags);
        let refused = gearsweep(&args);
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
    }
}

#[test]
fn a_stopped_continuation_job_keeps_its_file_and_refuses_a_resume() {
    let dir = scratch("job-continuation-stop");
    let out = dir.join("c.mcap");
    let mut spec = ensemble_spec(&out, None);
    let request = GridRequest {
        models: vec![Variant::Traditional],
        axes: vec![Axis::numbers(keys::SPEED, vec![2000.0, 2100.0, 2200.0])],
        initial: None,
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: Some("up".to_string()),
        continuation_axis: None,
    };
    spec.grid = request.build(&spec.base).expect("grid");
    let stopped = run(spec.clone(), &mut StopAt::new(1)).expect("stops cleanly");
    assert_eq!(stopped.outcome, Outcome::Interrupted);
    // The file is kept, and a resume of it is refused.
    spec.resume = Some(out.clone());
    let refused = SweepJob::prepare(spec).expect_err("refused");
    assert!(refused.to_string().contains("--resume"), "{refused}");
}

#[test]
fn an_interrupted_continuation_sweep_says_to_run_it_again_not_to_resume() {
    let dir = scratch("job-continuation-sigint");
    let out = dir.join("c.mcap");
    let args = [
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000:9000:250",
        "--continuation",
        "up",
        "--cycles",
        "40",
        "--transient",
        "200",
        "--out",
    ];
    let started = std::time::Instant::now();
    let whole = common::gearsweep_command()
        .args(args)
        .arg(&out)
        .output()
        .expect("runs");
    assert!(whole.status.success(), "{}", text(&whole));
    let halfway = started.elapsed() / 2;
    std::fs::remove_file(&out).expect("removed");
    let child = common::gearsweep_command()
        .args(args)
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(halfway);
    let signal = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(signal.success());
    let stopped = child.wait_with_output().expect("ends");
    let said = text(&stopped);
    assert_eq!(stopped.status.code(), Some(130), "{said}");
    assert!(said.contains("cannot be resumed: run it again"), "{said}");
    assert!(!said.contains("continue with --resume"), "{said}");
}

#[test]
fn the_cpu_backend_stops_within_a_mesh_cycle_of_a_long_transient() {
    // SIGINT used to wait for every unit of the chunk to end its transient
    // (13 s and more with --transient 4000000000). Now each unit looks at the
    // stop before every mesh cycle: in lanes, and on the scalar path that
    // the Lyapunov shadow takes.
    let dir = scratch("job-cpu-stop");
    for extra in [&[][..], &["--lyapunov"][..]] {
        let out = dir.join("long.mcap");
        let mut command = common::gearsweep_command();
        command
            .args([
                "sweep",
                "--backend",
                "cpu",
                "--speed",
                "2000,3000",
                "--cycles",
                "10",
                "--transient",
                "4000000000",
                "--out",
            ])
            .arg(&out)
            .args(extra)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped());
        let child = command.spawn().expect("starts");
        // Well inside the transient.
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let signalled = std::time::Instant::now();
        let signal = std::process::Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(signal.success());
        let stopped = child.wait_with_output().expect("ends");
        let waited = signalled.elapsed();
        assert_eq!(
            stopped.status.code(),
            Some(130),
            "{extra:?}: {}",
            text(&stopped)
        );
        // A mesh cycle takes well under a millisecond; the bound leaves room
        // for a loaded machine, against the minutes a transient takes.
        assert!(
            waited < std::time::Duration::from_secs(5),
            "{extra:?}: stopped after {waited:?}"
        );
        assert!(out.exists(), "the interrupted file is kept");
        std::fs::remove_file(&out).expect("removed");
    }
}

#[test]
fn values_that_size_an_allocation_are_bounded_before_any_file_is_made() {
    // Each aborted on an allocation of tens of gigabytes (exit 134), and the
    // sweep left its .lock and .partial.
    let dir = scratch("job-bounds");
    let config = dir.join("samples.toml");
    std::fs::write(&config, "[surface]\nwm_ra_samples = 4294967295\n").expect("written");
    let out = dir.join("b.mcap");
    let cases: &[(&[&str], &str)] = &[
        (&["--steps-per-cycle", "1000000000"], "--steps-per-cycle"),
        (
            &["--config", config.to_str().expect("utf-8")],
            "surface.wm_ra_samples",
        ),
        (
            &["--axis", "surface.wm_ra_samples=4294967295"],
            "surface.wm_ra_samples",
        ),
    ];
    for (flags, named) in cases {
        for command in ["sweep", "simulate"] {
            if command == "simulate" && flags[0] == "--axis" {
                continue;
            }
            let mut args = vec![command, "--cycles", "5", "--transient", "5", "--out"];
            args.push(out.to_str().expect("utf-8"));
            if command == "sweep" {
                args.extend(["--backend", "cpu"]);
            }
            args.extend_from_slice(flags);
            let refused = gearsweep(&args);
            assert_eq!(
                refused.status.code(),
                Some(2),
                "{args:?}: {}",
                text(&refused)
            );
            assert!(
                text(&refused).contains(named),
                "{args:?}: {}",
                text(&refused)
            );
            let left: Vec<_> = std::fs::read_dir(&dir)
                .expect("dir")
                .map(|e| e.expect("entry").file_name())
                .filter(|n| n != "samples.toml")
                .collect();
            assert!(left.is_empty(), "{args:?} left {left:?}");
        }
    }
}

/// `simulate --out` on a disk too small for its record is refused naming
/// `--out` and the path, the reason saying to lower `--cycles` (issue 27,
/// item 10: it named "--cycles = PATH").
#[test]
fn a_simulation_record_too_large_for_the_disk_names_out() {
    let config = Config::default();
    let out = Path::new("run.mcap");
    let small = Means {
        memory: None,
        disk: Some(1000),
    };
    let refused =
        gearsweep::sweep::resources::check_simulation_resources(&config, Some(out), &small)
            .expect_err("refused");
    let said = refused.to_string();
    assert!(
        said.contains("--out = run.mcap") && said.contains("lower --cycles"),
        "{said}"
    );
    assert!(!said.contains("--cycles = "), "{said}");
}

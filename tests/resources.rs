//! The resource estimate before work (`sweep::resources`, `SweepJob::estimate`):
//! it counts the stage tables the backends hold for the chunk in flight (one
//! per distinct table, not one per member) and the samples of W_D for the Ra
//! correction, and it takes the limits a user states (`--max-memory`,
//! `--max-disk`, as `job::machine::Limited`) in place of the machine's.

mod common;

use std::cell::Cell;
use std::path::Path;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::backend::gpu::layout::{stage_table_key, MemberParamsGpu};
use gearsweep::integrate::StageTable;
use gearsweep::job::machine::{Limited, Limits};
use gearsweep::job::{SweepJob, SweepSpec};
use gearsweep::model::{Config, Params, Variant};
use gearsweep::output::recorder::Compression;
use gearsweep::output::sweep_file::Part;
use gearsweep::sweep::keys::{self, Key, Setter, KEYS};
use gearsweep::sweep::resources::{shapes_stage_table, stage_tables_at_most, Machine};
use gearsweep::sweep::study::GridRequest;
use gearsweep::sweep::{
    Axis, Backend, BackendError, BackendInfo, MemberJob, MemberRecord, RunPlan, StopToken,
    SweepOptions,
};

use common::{gearsweep, scratch, text};

/// A machine of stated memory and disk (None: unknown).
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

/// A job of `axes` over `base` (see [`base`]), one model,
/// recording to `sweep.mcap` (never created: only estimated).
fn sweep_job(axes: Vec<Axis>, base: Config) -> SweepJob {
    let request = GridRequest {
        models: vec![Variant::Improved],
        axes,
        initial: None,
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: None,
        continuation_axis: None,
    };
    let grid = request.build(&base).expect("grid");
    SweepJob::prepare(SweepSpec {
        base,
        grid,
        options: SweepOptions::default(),
        part: Part::All,
        out: Some(Path::new("sweep.mcap").to_path_buf()),
        resume: None,
        check: 0,
        figures: false,
        command_line: "test".to_string(),
        stop: StopToken::new(),
        compression: Compression::Zstd,
        limits: Limits::default(),
    })
    .expect("a valid job")
}

fn base(steps: u32) -> Config {
    let mut base = Config::default();
    base.run.steps_per_cycle = steps;
    base.run.transient_cycles = 0;
    base.run.recorded_cycles = 2;
    base
}

fn speeds(n: usize) -> Axis {
    Axis::numbers(
        keys::SPEED,
        (0..n).map(|i| 2000.0 + 100.0 * i as f64).collect(),
    )
}

fn ras(n: usize) -> Axis {
    Axis::numbers(&keys::RA, (0..n).map(|i| 0.1 + 0.02 * i as f64).collect())
}

/// A backend that says what it was asked about its stage tables: a
/// megabyte a table, chunks of 16 members; it integrates nothing.
struct Tables {
    asked: Cell<Option<(u64, u64)>>,
}

impl Backend for Tables {
    fn info(&self) -> BackendInfo {
        CpuBackend.info()
    }

    fn max_chunk_members(&self, _plan: &RunPlan) -> usize {
        16
    }

    fn stage_table_bytes(&self, _plan: &RunPlan, members: u64, tables: u64) -> u64 {
        self.asked.set(Some((members, tables)));
        tables * 1_000_000
    }

    fn integrate(
        &mut self,
        _jobs: &[MemberJob],
        _plan: &RunPlan,
        _progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        Err(BackendError::Device("not for running".to_string()))
    }
}

/// Issue 27, item 6: the estimate counted each member's series and ring but
/// not the stage tables (2N+1 entries each) nor the W_D samples, so a sweep
/// at 65,536 steps per cycle or with 16,777,216 samples was estimated at
/// under a megabyte.
#[test]
fn the_estimate_counts_the_stage_tables_and_the_wm_samples() {
    let unknown = Means {
        memory: None,
        disk: None,
    };
    // The CPU: each thread's unit of four members holds four tables and
    // their lanes' copy, 416 bytes a stage phase (measured: 54.5 MB above
    // the defaults on one thread at 65,536 steps).
    let long = sweep_job(vec![speeds(8)], base(65_536));
    let threads = rayon::current_num_threads() as u64;
    let tables = threads.min(8) * 416 * (2 * 65_536 + 1);
    let estimate = long.estimate_on(&CpuBackend, &unknown).expect("fits");
    assert!(estimate.memory_bytes >= tables, "{estimate:?}");
    let short = sweep_job(vec![speeds(8)], base(128));
    let small = short.estimate_on(&CpuBackend, &unknown).expect("fits");
    assert!(small.memory_bytes < tables / 10, "{small:?}");
    // A machine with room for the short sweep but not the tables refuses
    // the long one, naming --steps-per-cycle.
    let machine = Means {
        memory: Some(tables / 2),
        disk: None,
    };
    short.estimate_on(&CpuBackend, &machine).expect("fits");
    let refused = long
        .estimate_on(&CpuBackend, &machine)
        .expect_err("refused")
        .to_string();
    assert!(refused.contains("--steps-per-cycle = 65536"), "{refused}");
    assert!(refused.contains("stage tables"), "{refused}");

    // The W_D samples of the Ra correction: 8 bytes a sample.
    let mut samples = base(128);
    samples.surface.wm_ra_samples = 1 << 24;
    let wm = sweep_job(vec![speeds(8)], samples.clone());
    let estimate = wm.estimate_on(&CpuBackend, &unknown).expect("fits");
    assert!(estimate.memory_bytes >= 8 << 24, "{estimate:?}");
    let machine = Means {
        memory: Some(100_000_000),
        disk: None,
    };
    let refused = wm
        .estimate_on(&CpuBackend, &machine)
        .expect_err("refused")
        .to_string();
    assert!(refused.contains("surface.wm_ra_samples"), "{refused}");
    let simulated =
        gearsweep::sweep::resources::check_simulation_resources(&samples, None, &machine)
            .expect_err("refused")
            .to_string();
    assert!(simulated.contains("surface.wm_ra_samples"), "{simulated}");
}

/// The GPU shares one table among the members of a chunk with the same
/// table key; the estimate asks the backend for the tables a chunk can
/// hold, not one per member (which would refuse a large GPU sweep along
/// speed that holds one table).
#[test]
fn the_estimate_asks_for_one_table_per_distinct_surface_not_per_member() {
    let unknown = Means {
        memory: None,
        disk: None,
    };
    let cases = [
        (vec![speeds(40)], 16, 1),
        (vec![ras(8)], 8, 8),
        (vec![speeds(5), ras(8)], 16, 8),
        (vec![ras(40)], 16, 16),
    ];
    for (axes, members, tables) in cases {
        let job = sweep_job(axes, base(128));
        let backend = Tables {
            asked: Cell::new(None),
        };
        let estimate = job.estimate_on(&backend, &unknown).expect("fits");
        assert_eq!(backend.asked.get(), Some((members, tables)));
        assert!(estimate.memory_bytes >= tables * 1_000_000, "{estimate:?}");
    }
    assert_eq!(
        stage_tables_at_most(&sweep_job(vec![speeds(40)], base(128)).sweep.grid),
        1
    );
}

/// The GPU's table key (and the CPU's f64 table) of `config`.
fn table_of(config: &Config) -> (Vec<u64>, Vec<u64>) {
    let member = MemberParamsGpu::new(&Params::<f32>::new(config)).expect("fits the kernel");
    let entries = StageTable::new(&Params::<f64>::new(config))
        .entries
        .iter()
        .flat_map(|e| [e.heights.0, e.heights.1, e.ste.0, e.ste.1, e.stiffness])
        .map(f64::to_bits)
        .collect();
    (stage_table_key(&member), entries)
}

/// Other values of `key` than the defaults' that validate: two numbers, or
/// every word it takes (read from its refusal of a word it does not).
fn other_values(key: &Key) -> Vec<Config> {
    let valid = |config: Config| config.validate().is_ok().then_some(config);
    match key.setter {
        Setter::Real(set) => [1.1, 0.9, 1.3]
            .iter()
            .filter_map(|scale| {
                let mut config = base(16);
                let now = value_of(key, &config);
                set(&mut config, if now == 0.0 { 0.05 } else { now * scale });
                valid(config)
            })
            .collect(),
        Setter::Count(set) => [1u32, 2, 3]
            .iter()
            .filter_map(|step| {
                let mut config = base(16);
                let now = value_of(key, &config) as u32;
                set(&mut config, now + step);
                valid(config)
            })
            .collect(),
        Setter::Word(set) => {
            let why = set(&mut base(16), "no-such-word").expect_err("refused");
            why.split('`')
                .skip(3)
                .step_by(2)
                .chain(["true", "false"])
                .filter_map(|word| {
                    let mut config = base(16);
                    set(&mut config, word).ok()?;
                    valid(config)
                })
                .collect()
        }
    }
}

/// `key`'s value in `config`, read back through its TOML.
fn value_of(key: &Key, config: &Config) -> f64 {
    let table: toml::Table = toml::from_str(&config.to_toml()).expect("toml");
    let (section, field) = key.name.split_once('.').expect("section.key");
    let value = &table[section][field];
    value
        .as_float()
        .or_else(|| value.as_integer().map(|i| i as f64))
        .expect("a number")
}

/// [`shapes_stage_table`] is what the GPU shares tables by: every key it
/// says leaves the table alone leaves the GPU's table key and the CPU's
/// table as they are, for every other value tried; and the check can fail
/// (a key that shapes the table changes both).
#[test]
fn keys_said_not_to_shape_a_stage_table_leave_it_as_it_is() {
    let reference = table_of(&base(16));
    let mut tried = 0;
    for key in KEYS.iter().filter(|k| !shapes_stage_table(k)) {
        let others = other_values(key);
        assert!(!others.is_empty(), "{}: no other value tried", key.name);
        for config in others {
            assert!(
                table_of(&config) == reference,
                "{} shapes the table",
                key.name
            );
            tried += 1;
        }
    }
    assert!(tried > 40, "{tried} values tried");
    for key in ["surface.ra_1_um", "mesh.ste_amplitude_um", "gear.teeth_1"] {
        let key = keys::key(key).expect("a key");
        assert!(shapes_stage_table(key));
        let changed = other_values(key).into_iter().next().expect("a value");
        let (gpu, cpu) = table_of(&changed);
        assert!(gpu != reference.0 && cpu != reference.1, "{}", key.name);
    }
}

/// Issue 27, item 9: the estimate had no override. A stated limit replaces
/// the machine's figure in both directions, and a refusal names the option
/// as the way out (or as what refused).
#[test]
fn a_stated_limit_replaces_the_machines_figure_both_ways() {
    let sweep = sweep_job(vec![speeds(8)], base(65_536));
    let small = Means {
        memory: Some(10_000_000),
        disk: Some(1_000),
    };
    let refused = sweep
        .estimate_on(&CpuBackend, &small)
        .expect_err("the machine's figure refuses")
        .to_string();
    assert!(refused.contains("--max-memory SIZE"), "{refused}");
    let raised = Limited::new(
        Means {
            memory: Some(10_000_000),
            disk: Some(1_000),
        },
        Limits {
            memory_bytes: Some(1 << 40),
            disk_bytes: None,
        },
    );
    let refused = sweep
        .estimate_on(&CpuBackend, &raised)
        .expect_err("the machine's disk refuses")
        .to_string();
    assert!(
        refused.contains("--out") && refused.contains("--max-disk SIZE"),
        "{refused}"
    );
    let both = Limited::new(
        small,
        Limits {
            memory_bytes: Some(1 << 40),
            disk_bytes: Some(1 << 40),
        },
    );
    sweep
        .estimate_on(&CpuBackend, &both)
        .expect("the stated limits let it through");

    // Lowered below what a large machine has, a limit refuses, naming itself.
    let large = Means {
        memory: Some(1 << 40),
        disk: Some(1 << 40),
    };
    let short = sweep_job(vec![speeds(8)], base(128));
    short.estimate_on(&CpuBackend, &large).expect("fits");
    for (limits, option) in [
        (
            Limits {
                memory_bytes: Some(1_000),
                disk_bytes: None,
            },
            "--max-memory allows",
        ),
        (
            Limits {
                memory_bytes: None,
                disk_bytes: Some(10),
            },
            "--max-disk allows",
        ),
    ] {
        let lowered = Limited::new(
            Means {
                memory: Some(1 << 40),
                disk: Some(1 << 40),
            },
            limits,
        );
        let refused = short
            .estimate_on(&CpuBackend, &lowered)
            .expect_err("the limit refuses")
            .to_string();
        assert!(refused.contains(option), "{refused}");
    }
}

/// Through the binary: a tiny `--max-memory` or `--max-disk` refuses a small
/// `sweep` and `simulate` (exit 2, naming the option, no file), a large one
/// lets it run with a notice, and a bad SIZE is refused naming the option.
#[test]
fn max_memory_and_max_disk_are_honoured_by_sweep_and_simulate() {
    let dir = scratch("limits");
    let out = dir.join("s.mcap");
    let out = out.to_str().expect("utf-8");
    let sweep = [
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000,2100",
        "--cycles",
        "2",
        "--transient",
        "0",
        "--check",
        "0",
        "--out",
        out,
    ];
    let simulate = [
        "simulate",
        "--cycles",
        "2",
        "--transient",
        "0",
        "--out",
        out,
    ];
    for command in [&sweep[..], &simulate[..]] {
        for (flags, named) in [
            (["--max-memory", "100"], "--max-memory allows 100 bytes"),
            (["--max-disk", "100"], "--max-disk allows 100 bytes"),
            (["--max-memory", "5X"], "--max-memory"),
            (["--max-disk", "0"], "--max-disk"),
        ] {
            let refused = gearsweep(&[command, &flags[..]].concat());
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
            let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
            assert!(left.is_empty(), "{flags:?} left {left:?}");
        }
        let raised =
            gearsweep(&[command, &["--max-memory", "1000T", "--max-disk", "1000T"]].concat());
        assert!(raised.status.success(), "{}", text(&raised));
        assert!(
            text(&raised).contains("at your own risk"),
            "{}",
            text(&raised)
        );
        std::fs::remove_file(out).expect("written");
    }
}

//! The library sweep pipeline driven from code, with in-memory sinks and no
//! files: what `paper`, a calibration and the Python package call. Its results
//! are the backend's records, member for member, whatever the chunking; backend
//! notices reach every sink before the chunk they concern; a device fault moves
//! the rest of the sweep to the CPU reference without losing a member.

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::backend::FallbackBackend;
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::maps::MapCollector;
use gearsweep::sweep::pipeline::Collected;
use gearsweep::sweep::{
    jobs, keys, Analysed, Axis, Backend, BackendError, BackendInfo, Grid, MemberJob, MemberRecord,
    Outcome, RunPlan, Sink, Sweep, SweepError, SweepOptions, SweepTable,
};

/// A short sweep: 3 models × 3 speeds × 2 Ra, 30 + 12 cycles.
fn short_sweep(chunk_limit: Option<usize>) -> Sweep {
    let mut base = Config::default();
    base.run.transient_cycles = 30;
    base.run.recorded_cycles = 12;
    let grid = Grid::new(
        vec![Variant::Traditional, Variant::Compared, Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![2000.0, 5000.0, 9000.0]),
            Axis::numbers(&keys::RA, vec![0.4, 1.2]),
            Axis::numbers(&keys::DIM, vec![base.surface.dim_1]),
        ],
        &base,
    )
    .expect("grid");
    let options = SweepOptions {
        poincare_k: 8,
        dispatch_cycles: 10,
        lyapunov: true,
        chunk_limit,
        ..SweepOptions::default()
    };
    Sweep::new(grid, base, &options).expect("sweep")
}

#[test]
fn table_holds_the_backends_records_member_for_member() {
    let sweep = short_sweep(None);
    let direct = CpuBackend
        .integrate(
            &jobs(&sweep.grid, &sweep.base, 0..sweep.grid.len()),
            &sweep.plan,
            &|_| {},
        )
        .expect("runs");
    let mut table = SweepTable::default();
    let mut collected = Collected::default();
    let outcome = sweep
        .run(&mut CpuBackend, &mut [&mut table, &mut collected], &|_| {})
        .expect("runs");
    assert_eq!(outcome, Outcome::Complete);
    assert_eq!(table.len() as u64, sweep.grid.len());
    let tolerance = sweep.base.run.poincare_tolerance;
    for (row, record) in direct.iter().enumerate() {
        let analysis = record.analyse(tolerance, &sweep.base.analysis);
        assert_eq!(collected.0[row].record, *record, "member {row}");
        assert_eq!(table.index[row], record.spec.index);
        assert_eq!(table.row_of(record.spec.index), Some(row));
        assert_eq!(table.model[row], record.spec.model);
        assert_eq!(table.speed_rpm[row], record.spec.speed_rpm);
        assert_eq!(table.ra_um[row], record.spec.ra_um);
        assert_eq!(table.class[row], analysis.metrics.class);
        assert_eq!(table.distinct[row], analysis.distinct);
        assert_eq!(table.shares[row], record.shares());
        assert_eq!(table.ldmf[row].to_bits(), record.ldmf().to_bits());
        assert_eq!(table.poincare[row], record.poincare);
        assert_eq!(table.spectrum[row], analysis.spectrum);
        let lle = record.lyapunov.map_or(f64::NAN, |l| l.per_cycle);
        assert_eq!(table.lle_per_cycle[row].to_bits(), lle.to_bits());
    }
    // Two axes are swept, so no DTE series is kept and no spectrum computed.
    assert!(table.spectrum.iter().all(Vec::is_empty));
}

#[test]
fn results_do_not_depend_on_the_chunk_limit() {
    let run = |limit: Option<usize>| {
        let sweep = short_sweep(limit);
        let mut collected = Collected::default();
        let mut maps = MapCollector::new(&sweep.grid, 32).expect("two axes");
        sweep
            .run(&mut CpuBackend, &mut [&mut collected, &mut maps], &|_| {})
            .expect("runs");
        (collected, maps.maps())
    };
    let (whole, whole_maps) = run(None);
    for limit in [1, 4, 7] {
        let (chunked, chunked_maps) = run(Some(limit));
        assert_eq!(whole, chunked, "chunk limit {limit}");
        // NaN cells (the LLE map without a value) compare by bits.
        let bits = |maps: &[gearsweep::sweep::maps::MetricMap]| -> Vec<Vec<u64>> {
            maps.iter()
                .map(|m| m.values.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        assert_eq!(
            bits(&whole_maps),
            bits(&chunked_maps),
            "maps, chunk limit {limit}"
        );
    }
}

/// A backend whose device fails after `good_chunks` chunks, as a lost GPU does.
struct FailingDevice {
    good_chunks: u32,
    calls: u32,
}

impl Backend for FailingDevice {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "gpu".to_string(),
            adapter: "a device that fails".to_string(),
            precision: "f64".to_string(),
        }
    }

    fn max_chunk_members(&self, _plan: &RunPlan) -> usize {
        4
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        self.calls += 1;
        if self.calls > self.good_chunks {
            return Err(BackendError::Device("device lost".to_string()));
        }
        CpuBackend.integrate(jobs, plan, progress)
    }
}

/// Records the order of notices and chunks.
#[derive(Default)]
struct Journal {
    events: Vec<String>,
}

impl Sink for Journal {
    fn accept(&mut self, members: &[Analysed]) -> Result<(), SweepError> {
        let first = members.first().map_or(0, |m| m.record.spec.index);
        self.events.push(format!("chunk from {first}"));
        Ok(())
    }

    fn notice(&mut self, text: &str) -> Result<(), SweepError> {
        self.events.push(format!("notice: {text}"));
        Ok(())
    }
}

#[test]
fn a_device_fault_moves_the_rest_to_the_cpu_without_losing_a_member() {
    let sweep = short_sweep(None);
    let mut reference = Collected::default();
    sweep
        .run(&mut CpuBackend, &mut [&mut reference], &|_| {})
        .expect("runs");
    let mut backend = FallbackBackend::new(Box::new(FailingDevice {
        good_chunks: 2,
        calls: 0,
    }));
    let mut journal = Journal::default();
    let mut collected = Collected::default();
    let outcome = sweep
        .run(&mut backend, &mut [&mut journal, &mut collected], &|_| {})
        .expect("the fall-back keeps the sweep going");
    assert_eq!(outcome, Outcome::Complete);
    assert!(backend.fell_back());
    assert!(backend
        .info()
        .backend
        .contains("then cpu after a device fault"));
    assert_eq!(collected, reference, "every member, as the CPU computes it");
    // Chunks of 4: two succeed, the third fails and is re-run on the CPU,
    // whose notice comes before that chunk; the CPU's own chunks follow.
    assert_eq!(journal.events[..2], ["chunk from 0", "chunk from 4"]);
    assert!(
        journal.events[2].starts_with(
            "notice: device fault (device lost); members from 8 on run on the CPU backend"
        ),
        "{:?}",
        journal.events
    );
    assert_eq!(journal.events[3], "chunk from 8");
    assert_eq!(
        journal
            .events
            .iter()
            .filter(|e| e.starts_with("notice"))
            .count(),
        1,
        "one notice: {:?}",
        journal.events
    );
}

#[test]
fn a_sink_error_stops_the_run_and_is_returned() {
    struct Full;
    impl Sink for Full {
        fn accept(&mut self, _members: &[Analysed]) -> Result<(), SweepError> {
            Err(SweepError::Backend(BackendError::Unsupported(
                "the sink is full".to_string(),
            )))
        }
    }
    let sweep = short_sweep(Some(2));
    let mut journal = Journal::default();
    let error = sweep
        .run(&mut CpuBackend, &mut [&mut journal, &mut Full], &|_| {})
        .expect_err("the sink fails");
    assert_eq!(error.to_string(), "the sink is full");
    assert_eq!(
        journal.events,
        ["chunk from 0"],
        "no chunk after the failure"
    );
}

#[test]
fn every_run_checks_n_of_its_own_members_whole_grid_shard_or_resumed_rest() {
    use gearsweep::backend::reference_check::members_to_check;
    use gearsweep::sweep::check::check_indices;
    use gearsweep::sweep::Selection;
    let sweep = short_sweep(None);
    let members = sweep.grid.len();
    let whole: Vec<u64> = members_to_check(&sweep, 5).into_iter().collect();
    assert_eq!(whole, check_indices(members, 5), "the whole grid as before");
    let shard = sweep.clone().with_selection(Selection::Range(10..15));
    let in_shard: Vec<u64> = members_to_check(&shard, 3).into_iter().collect();
    assert_eq!(
        in_shard,
        [10, 12, 14],
        "first, middle and last of the shard"
    );
    let rest = sweep.with_selection(Selection::Indices(vec![1, 4, 9, 16]));
    let in_rest: Vec<u64> = members_to_check(&rest, 2).into_iter().collect();
    assert_eq!(in_rest, [1, 16], "the first and last member still missing");
    assert_eq!(
        members_to_check(&rest, 10).len(),
        4,
        "no more than the run has"
    );
}

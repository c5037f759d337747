//! The per-member analyses of a sweep: the response class, the decimated DTE
//! series and its spectrum, and the 2D map layout.

mod common;

use gearsweep::analysis::classify::{classify, LleEstimate, ResponseClass};
use gearsweep::backend::cpu::{simulate, sweep_member};
use gearsweep::model::params::AnalysisConfig;
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::maps::{MapCollector, MapMetric};
use gearsweep::sweep::{jobs, keys, Axis, Grid, RunPlan};

#[test]
fn classes_follow_the_stated_rules() {
    let limits = AnalysisConfig::default();
    assert_eq!(
        classify((3, 300), None, &limits),
        ResponseClass::Periodic(3)
    );
    // The period rule and the LLE disagree: a period-n set with an LLE
    // above the chaos threshold beyond its error is neither (issue 25).
    assert_eq!(
        classify((32, 300), Some(LleEstimate::exact(1.0)), &limits),
        ResponseClass::Unresolved
    );
    let lle = |per_cycle: f64, error_per_cycle: f64| {
        Some(LleEstimate {
            per_cycle,
            error_per_cycle,
        })
    };
    assert_eq!(
        classify((1, 100), lle(0.5352, 0.0), &limits),
        ResponseClass::Unresolved,
        "the compared model at 1273.2 rpm with the default shadow"
    );
    // Within its error of the threshold the LLE does not contradict the
    // period rule: the map's 13150 rpm member on the subspace, +0.0049 ±
    // 0.0136 per mesh period (a stable orbit, |μ| 0.9945).
    assert_eq!(
        classify((1, 100), lle(0.0049, 0.0136), &limits),
        ResponseClass::Periodic(1)
    );
    assert_eq!(
        classify((1, 100), lle(0.03, 0.015), &limits),
        ResponseClass::Unresolved
    );
    assert_eq!(
        classify((1, 100), lle(0.03, 0.025), &limits),
        ResponseClass::Periodic(1)
    );
    assert_eq!(
        classify((2, 100), lle(-0.05, 0.001), &limits),
        ResponseClass::Periodic(2)
    );
    assert_eq!(
        classify((33, 300), Some(LleEstimate::exact(0.5)), &limits),
        ResponseClass::Chaotic
    );
    assert_eq!(
        classify((33, 300), Some(LleEstimate::exact(0.0)), &limits),
        ResponseClass::QuasiPeriodic
    );
    assert_eq!(
        classify(
            (33, 300),
            Some(LleEstimate::exact(limits.chaos_lle_per_cycle)),
            &limits
        ),
        ResponseClass::QuasiPeriodic,
        "the threshold itself is not chaotic"
    );
    assert_eq!(classify((33, 300), None, &limits), ResponseClass::Aperiodic);
    assert_eq!(classify((0, 0), None, &limits), ResponseClass::Unknown);
    // Period-n needs 2n kept points: from 50 recorded cycles, 31 distinct
    // points cannot all have been seen twice (the CPU and the GPU once called
    // such a member period-31 and period-30).
    assert_eq!(classify((31, 50), None, &limits), ResponseClass::Unresolved);
    assert_eq!(
        classify((31, 50), Some(LleEstimate::exact(0.0)), &limits),
        ResponseClass::Unresolved
    );
    assert_eq!(
        classify((31, 50), Some(LleEstimate::exact(0.5)), &limits),
        ResponseClass::Chaotic
    );
    assert_eq!(
        classify((25, 50), None, &limits),
        ResponseClass::Periodic(25)
    );
    assert_eq!(classify((26, 51), None, &limits), ResponseClass::Unresolved);
    assert_eq!(classify((1, 2), None, &limits), ResponseClass::Periodic(1));
    assert_eq!(classify((1, 1), None, &limits), ResponseClass::Unresolved);
    // With 2 × period_limit kept, every period up to the limit resolves.
    let kept = 2 * limits.period_limit as usize;
    assert_eq!(
        classify((limits.period_limit as usize, kept), None, &limits),
        ResponseClass::Periodic(limits.period_limit)
    );
    // Codes keep the classes apart on a map.
    let codes: Vec<u32> = [
        ResponseClass::Periodic(1),
        ResponseClass::Periodic(32),
        ResponseClass::QuasiPeriodic,
        ResponseClass::Chaotic,
        ResponseClass::Aperiodic,
        ResponseClass::Diverged,
        ResponseClass::Unresolved,
    ]
    .iter()
    .map(|c| c.code(32))
    .collect();
    assert_eq!(codes, vec![1, 32, 33, 34, 35, 36, 37]);
    for class in [ResponseClass::Unresolved, ResponseClass::Periodic(7)] {
        assert_eq!(ResponseClass::from_name(&class.name()), Some(class));
    }
}

/// The sweep's decimated series is the block mean of the CPU trajectory's q
/// over `steps_per_cycle / spectrum_samples_per_cycle` steps, sample for
/// sample (both f64, one integration).
#[test]
fn decimated_series_is_the_block_mean_of_the_trajectory() {
    let mut config = common::config(Variant::Improved, 5000.0);
    config.run.transient_cycles = 30;
    config.run.recorded_cycles = 12;
    let trajectory = simulate::<f64>(&config).expect("bounded");
    let grid = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![5000.0]),
            Axis::numbers(&keys::RA, vec![config.surface.ra_1_um]),
            Axis::numbers(&keys::DIM, vec![config.surface.dim_1]),
        ],
        &config,
    )
    .expect("grid");
    let job = &jobs(&grid, &config, 0..1)[0];
    let plan = RunPlan::new(&config, 4, 100).with_series(&config, true);
    let record = sweep_member::<f64>(job, &plan);
    let per = (config.run.steps_per_cycle / config.analysis.spectrum_samples_per_cycle) as usize;
    let expected: Vec<f64> = trajectory
        .records
        .chunks(per)
        .map(|block| block.iter().map(|r| r.dte_um).sum::<f64>() / per as f64)
        .collect();
    assert_eq!(record.series.len(), 12 * 16);
    for (i, (a, b)) in record.series.iter().zip(&expected).enumerate() {
        assert!(
            (a - b).abs() < 1e-9 * b.abs().max(1.0),
            "sample {i}: {a} vs {b}"
        );
    }
    // A period-1 response at 5000 rpm: the strongest line is the mesh frequency
    // (or its harmonic), and bins sit at k / recorded cycles.
    let spectrum = record.spectrum(4.0);
    assert_eq!(spectrum.len(), 4 * 12 + 1);
    assert!((spectrum[12].0 - 1.0).abs() < 1e-12);
}

/// A map cell holds the metrics of the member at that (x, y), whatever the
/// order the records arrive in.
#[test]
fn map_cells_follow_the_axes() {
    let mut config = Config::default();
    config.run.transient_cycles = 5;
    config.run.recorded_cycles = 30;
    let speeds = vec![3000.0, 6000.0, 9000.0];
    let dims = vec![1.1, 1.5];
    let grid = Grid::new(
        vec![Variant::Compared, Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, speeds.clone()),
            Axis::numbers(&keys::RA, vec![config.surface.ra_1_um]),
            Axis::numbers(&keys::DIM, dims.clone()),
        ],
        &config,
    )
    .expect("grid");
    let plan = RunPlan::new(&config, 10, 100);
    let mut collector = MapCollector::new(&grid, 32).expect("two swept axes");
    let mut all = jobs(&grid, &config, 0..grid.len());
    all.reverse();
    let records: Vec<_> = all.iter().map(|j| sweep_member::<f64>(j, &plan)).collect();
    for r in &records {
        collector.add(&r.spec, &r.metrics(1e-3, &config.analysis));
    }
    let maps = collector.maps();
    // No LLE without the shadow; the common mode, which the default start
    // asymmetry makes non-zero: six metrics per model.
    assert_eq!(maps.len(), 2 * 6);
    for map in maps.iter().filter(|m| m.metric == MapMetric::Ldmf) {
        assert_eq!(
            (map.xs.clone(), map.ys.clone()),
            (speeds.clone(), dims.clone())
        );
        for r in records.iter().filter(|r| r.spec.model == map.model) {
            let ix = speeds
                .iter()
                .position(|&s| s == r.spec.speed_rpm)
                .expect("x");
            let iy = dims.iter().position(|&d| d == r.spec.dim).expect("y");
            assert_eq!(map.at(ix, iy), r.ldmf());
        }
    }
}

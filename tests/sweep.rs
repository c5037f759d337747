//! Sweep orchestration on the CPU backend: grid order, the check's member
//! choice, and records that do not depend on chunking or order and agree with
//! `simulate`'s summary. The axis syntax is tested in tests/units.rs.

mod common;

use gearsweep::backend::cpu::{self, sweep_member, CpuBackend};
use gearsweep::model::Variant;
use gearsweep::sweep::check::check_indices;
use gearsweep::sweep::{
    jobs, keys, run_sweep, Axis, Backend, BackendError, Grid, MemberJob, RunPlan,
};

#[test]
fn grid_values_are_validated_and_ordered_model_speed_ra_dim() {
    let base = common::config(Variant::Improved, 8000.0);
    let bad = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![1000.0, -5.0]),
            Axis::numbers(&keys::RA, vec![0.8]),
            Axis::numbers(&keys::DIM, vec![1.1]),
        ],
        &base,
    );
    assert!(bad
        .expect_err("negative speed")
        .to_string()
        .contains("(--speed) = -5"));
    let bad = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![1000.0]),
            Axis::numbers(&keys::RA, vec![0.8]),
            Axis::numbers(&keys::DIM, vec![1.5, 2.0]),
        ],
        &base,
    );
    assert!(bad.expect_err("D = 2").to_string().contains("(--dim) = 2"));
    let grid = Grid::new(
        vec![Variant::Traditional, Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![1.0, 2.0, 3.0]),
            Axis::numbers(&keys::RA, vec![0.4, 0.8]),
            Axis::numbers(&keys::DIM, vec![1.1, 1.5]),
        ],
        &base,
    )
    .expect("grid");
    assert_eq!(grid.len(), 24);
    let m = grid.member(0);
    assert_eq!(
        (m.model, m.speed_rpm, m.ra_um, m.dim),
        (Variant::Traditional, 1.0, 0.4, 1.1)
    );
    let m = grid.member(1);
    assert_eq!((m.speed_rpm, m.ra_um, m.dim), (1.0, 0.4, 1.5));
    let m = grid.member(23);
    assert_eq!(
        (m.model, m.speed_rpm, m.ra_um, m.dim),
        (Variant::Improved, 3.0, 0.8, 1.5)
    );
}

#[test]
fn check_members_spread_over_the_grid() {
    assert_eq!(
        check_indices(1953, 8),
        vec![0, 279, 558, 837, 1115, 1394, 1673, 1952]
    );
    assert_eq!(check_indices(3, 8), vec![0, 1, 2]);
    assert_eq!(check_indices(10, 1), vec![0]);
    assert!(check_indices(10, 0).is_empty());
}

#[test]
fn cpu_records_do_not_depend_on_chunk_size_or_order() {
    let base = common::config(Variant::Improved, 8000.0);
    let grid = Grid::new(
        vec![Variant::Compared, Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![3000.0, 7000.0, 11000.0]),
            Axis::numbers(&keys::RA, vec![0.8, 1.6]),
            Axis::numbers(&keys::DIM, vec![1.1]),
        ],
        &base,
    )
    .expect("grid");
    let mut short = base.clone();
    short.run.transient_cycles = 20;
    short.run.recorded_cycles = 10;
    let plan = RunPlan::new(&short, 6, 5);
    let all: Vec<MemberJob> = jobs(&grid, &short, 0..grid.len());
    let whole = CpuBackend.integrate(&all, &plan, &|_| {}).expect("runs");
    let mut chunked = Vec::new();
    run_sweep(
        &grid,
        &short,
        &plan,
        &mut CpuBackend,
        Some(5),
        &|_| {},
        |r| -> Result<(), BackendError> {
            chunked.push(r);
            Ok(())
        },
    )
    .expect("runs");
    let reversed: Vec<MemberJob> = all.iter().rev().cloned().collect();
    let mut backwards = CpuBackend
        .integrate(&reversed, &plan, &|_| {})
        .expect("runs");
    backwards.reverse();
    assert_eq!(whole, chunked);
    assert_eq!(whole, backwards);
}

#[test]
fn sweep_record_agrees_with_the_simulate_summary() {
    let mut config = common::config(Variant::Improved, 5000.0);
    config.run.transient_cycles = 300;
    config.run.recorded_cycles = 60;
    let trajectory = cpu::simulate::<f64>(&config).expect("bounded");
    let summary = trajectory.summary(config.run.poincare_tolerance);
    let grid = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, vec![5000.0]),
            Axis::numbers(&keys::RA, vec![0.8]),
            Axis::numbers(&keys::DIM, vec![1.1]),
        ],
        &config,
    )
    .expect("grid");
    let job = jobs(&grid, &config, 0..1).remove(0);
    let record = sweep_member::<f64>(&job, &RunPlan::new(&config, 60, 100));
    let shares = record.shares();
    assert_eq!(record.samples() as usize, summary.samples);
    assert_eq!(
        shares,
        [
            summary.surface_share,
            summary.separation_share,
            summary.back_share
        ]
    );
    assert_eq!(record.ldmf(), summary.ldmf);
    assert_eq!(record.dte_pp_um(), summary.dte_pp_um);
    assert_eq!(record.alpha_pp_deg(), summary.alpha_pp_deg);
    assert_eq!(record.poincare, summary.poincare);
    assert_eq!(
        record.poincare_distinct(config.run.poincare_tolerance),
        summary.poincare_distinct
    );
}

//! A listed member integrated alone from its recorded start is the sweep's
//! member: what Python's `SweepResult.simulate(i)` rests on. (An integration
//! test: the sweep layer may not import the backends.)

use gearsweep::backend::cpu;
use gearsweep::integrate::Start;
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::{keys, Axis, RunPlan};

#[test]
fn a_member_integrated_alone_from_its_start_is_the_sweeps_member() {
    // What Python's `SweepResult.simulate(i)` rests on: the reference
    // from the member's start records the member's Poincaré points.
    let mut base = Config::default();
    base.run.transient_cycles = 20;
    base.run.recorded_cycles = 20;
    let request = gearsweep::sweep::study::GridRequest {
        models: vec![Variant::Traditional],
        axes: vec![Axis::numbers(keys::SPEED, vec![2500.0])],
        initial: Some(3),
        initial_seed: None,
        initial_grid: None,
        initial_over: None,
        continuation: None,
        continuation_axis: None,
    };
    let grid = request.build(&base).expect("grid");
    let plan = RunPlan::new(&base, 20, 100);
    for index in 0..grid.len() {
        let job = grid.job(&base, index);
        assert!(matches!(job.start, Start::Offset(_)));
        let member = cpu::sweep_member::<f64>(&job, &plan);
        let alone = cpu::simulate_from::<f64>(&job.config, &job.start).expect("bounded");
        let section: Vec<f64> = alone
            .records
            .iter()
            .filter(|r| r.step == 0)
            .map(|r| r.dte_um)
            .collect();
        let kept: Vec<f64> = member.poincare.iter().map(|p| p.0).collect();
        assert_eq!(kept.len(), 20);
        assert_eq!(section, kept, "member {index}");
    }
}

//! Periodic orbits by shooting (`sweep::orbits`): the linear limit against
//! the modes' eigenvalues, the subspace orbits an independent shooting code
//! found, the attractor a stable orbit coincides with, and refusals.

mod common;

use gearsweep::analysis::modes::{jacobian, ContactState};
use gearsweep::backend::cpu::CpuBackend;
use gearsweep::model::backlash::WmArgument;
use gearsweep::model::{Config, Params, Variant};
use gearsweep::sweep::orbits::{
    attractor_seeds, continue_branches, locate, run, shoot, Afterwards, ContinuationOptions, Loss,
    Orbit, Seed, ShootingOptions,
};

fn config(model: Variant, speed_rpm: f64) -> Config {
    let mut c = Config::default();
    c.run.model = model;
    c.run.speed_rpm = speed_rpm;
    // On the symmetric subspace (configs/symmetric.toml's start).
    c.start.x1_um = 0.0;
    c.start.y1_um = 0.0;
    c.validate().expect("valid");
    c
}

fn shoot_one(c: &Config, periods: Vec<u32>) -> (Seed, Orbit) {
    let mut backend = CpuBackend;
    let seed = attractor_seeds(&mut backend, std::slice::from_ref(c), &|_| {})
        .expect("seeds")
        .remove(0)
        .expect("a bounded transient");
    let options = ShootingOptions {
        periods,
        ..ShootingOptions::default()
    };
    let orbit = shoot(&mut backend, std::slice::from_ref(&seed), &options, &|_| {})
        .expect("shoot")
        .remove(0);
    (seed, orbit)
}

/// Without a wave in the stiffness, without STE and roughness, the
/// traditional model is linear inside its loaded contact state, whose fixed
/// point is the static equilibrium: the monodromy of one mesh period is
/// the RK4 map of the Jacobian A, and its multipliers are exp(λ) of A's
/// eigenvalues (per mesh period) to the RK4 error, (h|λ|)⁵/120 per step
/// with h|λ| ≤ 0.06 here: below 1e-6 relative over 128 steps.
#[test]
fn the_linear_limit_has_the_multipliers_of_the_modes() {
    let mut c = config(Variant::Traditional, 6000.0);
    c.mesh.stiffness_amplitude = 0.0;
    c.mesh.ste_amplitude_um = 0.0;
    c.surface.ra_1_um = 0.0;
    c.surface.ra_2_um = 0.0;
    c.validate().expect("valid");
    let (_, orbit) = shoot_one(&c, vec![1]);
    assert!(orbit.converged, "{orbit:?}");
    let f = orbit.floquet.expect("multipliers");
    let a = jacobian(&Params::new(&c), ContactState::Loaded).expect("jacobian");
    let mut expected: Vec<f64> = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.exp().norm())
        .collect();
    expected.sort_by(|x, y| y.total_cmp(x));
    for (m, e) in f.multipliers.iter().zip(&expected) {
        assert!(
            (m.modulus - e).abs() <= 1e-5 * e,
            "{} against {e}",
            m.modulus
        );
    }
    assert!(f.stable);
}

/// An independent shooting code (issue 24) found the traditional model's
/// period-2 orbit at 3000 rpm stable inside the subspace (largest
/// multiplier 0.971) and unstable in the common mode (+1.33 at 128 steps
/// per cycle, +1.21 at 256), and the period-1 orbit at 2000 rpm at +1.81 in
/// the common mode.
#[test]
fn the_subspace_orbits_have_the_independent_codes_multipliers() {
    let c = config(Variant::Traditional, 3000.0);
    let (_, orbit) = shoot_one(&c, vec![2]);
    assert!(orbit.converged, "{orbit:?}");
    let f = orbit.floquet.as_ref().expect("multipliers");
    let relative = f.relative.as_ref().expect("split")[0];
    let common = f.common.as_ref().expect("split")[0];
    assert!((relative.modulus - 0.971).abs() < 1e-3, "{relative:?}");
    assert!(
        (common.re - 1.33).abs() < 5e-3 && common.im == 0.0,
        "{common:?}"
    );
    assert_eq!(f.loss, Some(Loss::SymmetryBreaking));

    let mut fine = c.clone();
    fine.run.steps_per_cycle = 256;
    let (_, orbit) = shoot_one(&fine, vec![2]);
    let common = orbit.floquet.expect("multipliers").common.expect("split")[0];
    assert!((common.re - 1.21).abs() < 5e-3, "{common:?}");

    let (_, orbit) = shoot_one(&config(Variant::Traditional, 2000.0), vec![1]);
    let common = orbit.floquet.expect("multipliers").common.expect("split")[0];
    assert!((common.re - 1.81).abs() < 5e-3, "{common:?}");
}

/// Where the brute-force run settles on a stable period-1 orbit, shooting
/// from it finds that orbit. Its largest multiplier is 0.9935, so a start
/// 1 µm away is still ~1e-6 µm away after the default 2000 cycles
/// (0.9935²⁰⁰⁰ = 2e-6) and ~1e-17 after 6000: with 6000 the attractor is
/// the fixed point to 1e-8 µm.
#[test]
fn a_stable_orbit_coincides_with_the_brute_force_attractor() {
    let mut c = config(Variant::Traditional, 2500.0);
    c.run.transient_cycles = 6000;
    let (seed, orbit) = shoot_one(&c, vec![1]);
    assert!(orbit.converged);
    assert!(orbit.floquet.as_ref().expect("multipliers").stable);
    let distance = seed
        .state
        .iter()
        .zip(&orbit.state)
        .enumerate()
        .filter(|(i, _)| *i != 5 && *i != 11)
        .map(|(_, (a, b))| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(distance < 1e-8, "{distance} µm");
}

/// A change of stability between two speeds is located by bisection to
/// the width asked for, with its ends differing in stability.
#[test]
fn a_change_of_stability_is_located_to_the_width_asked() {
    let speeds = [2100.0, 2200.0];
    let mut backend = CpuBackend;
    let pairs: Vec<(Config, Orbit)> = speeds
        .iter()
        .map(|&s| {
            let c = config(Variant::Traditional, s);
            let (_, o) = shoot_one(&c, vec![1]);
            (c, o)
        })
        .collect();
    let crossings = locate(
        &mut backend,
        &pairs,
        &ShootingOptions::default(),
        0.01,
        &|_| {},
    )
    .expect("locate");
    assert_eq!(crossings.len(), 1, "{crossings:?}");
    let c = &crossings[0];
    assert!(c.stopped.is_none(), "{c:?}");
    assert!(c.bracket_rpm.1 - c.bracket_rpm.0 <= 0.01);
    assert!(c.speed_rpm > 2100.0 && c.speed_rpm < 2200.0);
    assert!(!c.stable_below);
    assert!(c.leading.expect("a multiplier").modulus > 1.0);
}

#[test]
fn a_seed_that_is_no_orbit_is_not_called_one() {
    let c = config(Variant::Improved, 8000.0);
    let seed = Seed {
        config: c,
        state: [0.0; 12],
    };
    let options = ShootingOptions {
        max_iterations: 1,
        ..ShootingOptions::default()
    };
    let orbit = shoot(&mut CpuBackend, &[seed], &options, &|_| {})
        .expect("shoot")
        .remove(0);
    assert!(!orbit.converged);
    assert!(orbit.failure.expect("a reason").contains("no convergence"));
}

#[test]
fn bad_periods_and_a_time_argument_are_refused_by_name() {
    let options = ShootingOptions {
        periods: vec![0],
        ..ShootingOptions::default()
    };
    let err = options.validate().expect_err("period 0");
    assert!(err.to_string().contains("--period"), "{err}");
    let mut c = config(Variant::Traditional, 3000.0);
    c.surface.wm_argument = WmArgument::Time;
    let seed = Seed {
        config: c,
        state: [0.0; 12],
    };
    let err = shoot(
        &mut CpuBackend,
        &[seed],
        &ShootingOptions::default(),
        &|_| {},
    )
    .expect_err("time argument");
    assert!(err.to_string().contains("surface.wm_argument"), "{err}");
}

/// Continuation follows the period-1 branch from 2500 rpm upwards through
/// its period doubling, which it places where bisection placed it (to the
/// spacing of its points), and the branch's points are orbits: shooting at
/// a branch point's speed from its state converges at once.
#[test]
fn continuation_crosses_the_period_doubling_where_bisection_found_it() {
    let start = config(Variant::Traditional, 2500.0);
    let (_, orbit) = shoot_one(&start, vec![1]);
    let options = ContinuationOptions {
        range_rpm: (2400.0, 3100.0),
        step_rpm: 5.0,
        min_step_rpm: 0.01,
        max_step_rpm: 25.0,
        ..ContinuationOptions::default()
    };
    let branches = continue_branches(
        &mut CpuBackend,
        &[(start.clone(), orbit)],
        &options,
        &|_| {},
    )
    .expect("continue");
    let up = branches.iter().find(|b| b.direction > 0).expect("up");
    let doubling = up
        .events
        .iter()
        .find(|e| e.kind.starts_with("period doubling"))
        .unwrap_or_else(|| {
            let last = up.points.last().map(|p| p.speed_rpm);
            panic!(
                "no period doubling: {:?}; {} at {last:?}",
                up.events, up.stopped
            )
        });
    // Bisection from the attractors' orbits (results/orbits): 2924.063 rpm.
    assert!(doubling.kind.contains("located"), "{doubling:?}");
    assert!((doubling.speed_rpm - 2924.063).abs() < 0.02, "{doubling:?}");
    assert!(up.points.last().expect("points").speed_rpm > 3000.0);
    let middle = &up.points[up.points.len() / 2];
    let mut at = start.clone();
    at.run.speed_rpm = middle.speed_rpm;
    let seed = Seed {
        config: at,
        state: middle.state,
    };
    let again = shoot(
        &mut CpuBackend,
        &[seed],
        &ShootingOptions::default(),
        &|_| {},
    )
    .expect("shoot")
    .remove(0);
    assert!(again.converged && again.iterations <= 2, "{again:?}");
}

#[test]
fn a_continuation_range_the_wrong_way_round_is_refused_by_name() {
    let options = ContinuationOptions {
        range_rpm: (3000.0, 2000.0),
        ..ContinuationOptions::default()
    };
    let err = options.validate().expect_err("reversed");
    assert!(err.to_string().contains("--continue"), "{err}");
}

/// At a period doubling the switch finds a period-2 orbit and continues
/// it, saying how far from the period-1 orbit it starts: at the
/// traditional model's doubling (2924.06 rpm) the transient past it
/// settles on a period-2 orbit ~10 µm from the period-1 orbit — another
/// period-2 orbit than the one the doubling gives birth to, and the output
/// says so by its distance.
#[test]
fn switching_at_a_period_doubling_continues_a_period_two_branch() {
    let start = config(Variant::Traditional, 2500.0);
    let mut backend = CpuBackend;
    let then = Afterwards {
        locate_to: None,
        continuation: Some(ContinuationOptions {
            range_rpm: (2400.0, 3100.0),
            ..ContinuationOptions::default()
        }),
        switch_at_doubling: true,
        ..Afterwards::default()
    };
    let report = run(
        &mut backend,
        &[start],
        &ShootingOptions::default(),
        &then,
        &|_| {},
    )
    .expect("run");
    let doubled: Vec<_> = report.branches.iter().filter(|b| b.period == 2).collect();
    assert_eq!(
        doubled.len(),
        2,
        "{:?}",
        report
            .branches
            .iter()
            .map(|b| (b.period, &b.stopped))
            .collect::<Vec<_>>()
    );
    let origin = doubled[0].origin.as_ref().expect("an origin");
    assert!(origin.contains("doubling at 2924.0"), "{origin}");
    assert!(doubled.iter().all(|b| b.points.len() > 5));
}

/// `orbits --out`: the orbits, the branch points and the events in the
/// record, one message each, readable by the mcap crate.
#[test]
fn the_record_holds_every_orbit_branch_point_and_event() {
    let start = config(Variant::Traditional, 2500.0);
    let then = Afterwards {
        locate_to: None,
        continuation: Some(ContinuationOptions {
            range_rpm: (2400.0, 3000.0),
            ..ContinuationOptions::default()
        }),
        switch_at_doubling: false,
        ..Afterwards::default()
    };
    let report = run(
        &mut CpuBackend,
        std::slice::from_ref(&start),
        &ShootingOptions::default(),
        &then,
        &|_| {},
    )
    .expect("run");
    let path = common::scratch("orbit-record").join("orbits.mcap");
    let provenance = gearsweep::output::run_file::Provenance {
        command_line: "test".to_string(),
        backend: "cpu".to_string(),
        adapter: "test".to_string(),
        precision: "f64".to_string(),
        start_time: String::new(),
        end_time: String::new(),
        table1: String::new(),
    };
    gearsweep::output::orbit_file::write_orbits(
        &path,
        &report,
        &[start],
        &provenance,
        gearsweep::output::recorder::Compression::Zstd,
    )
    .expect("write");
    let bytes = std::fs::read(&path).expect("read");
    let mut counts = std::collections::BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("mcap") {
        let message = message.expect("a message");
        *counts
            .entry(message.channel.topic.clone())
            .or_insert(0usize) += 1;
    }
    let points: usize = report.branches.iter().map(|b| b.points.len()).sum();
    let events: usize = report.branches.iter().map(|b| b.events.len()).sum();
    assert_eq!(counts.get("/orbits/orbit"), Some(&1));
    assert_eq!(counts.get("/orbits/branch"), Some(&points));
    assert_eq!(counts.get("/orbits/event").copied().unwrap_or(0), events);
    assert!(events >= 1);
}

//! The contacts of periodic orbits as events (`sweep::orbits::contacts`),
//! the monodromy's evidence against 10 h and 2N, and the orbits against the
//! brute-force attractors they should coincide with.

mod common;

use std::sync::OnceLock;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::model::{Config, MeshState, Variant};
use gearsweep::sweep::orbits::{
    orbit_contacts, run, shoot, Afterwards, ContinuationOptions, OrbitReport, Seed,
    ShootingOptions, MONODROMY_TOLERANCE,
};

fn config(model: Variant, speed_rpm: f64) -> Config {
    let mut c = Config::default();
    c.run.model = model;
    c.run.speed_rpm = speed_rpm;
    c.validate().expect("valid");
    c
}

/// The traditional model's period-1 branch from 2500 rpm over 2400–3100 rpm,
/// with its contacts, grazings and evidence (once for every test).
fn traditional_branch() -> &'static OrbitReport {
    static REPORT: OnceLock<OrbitReport> = OnceLock::new();
    REPORT.get_or_init(|| {
        let then = Afterwards {
            locate_to: None,
            continuation: Some(ContinuationOptions {
                range_rpm: (2400.0, 3100.0),
                step_rpm: 5.0,
                min_step_rpm: 0.01,
                max_step_rpm: 25.0,
                ..ContinuationOptions::default()
            }),
            ..Afterwards::default()
        };
        run(
            &mut CpuBackend,
            &[config(Variant::Traditional, 2500.0)],
            &ShootingOptions::default(),
            &then,
            &|_| {},
        )
        .expect("run")
    })
}

/// The orbit's contacts say what the brute-force run counts: at 2500 rpm the
/// traditional model's stable period-1 orbit (the attractor) keeps the teeth
/// in contact at every step exactly when its run counts no separation.
#[test]
fn an_orbits_smallest_surface_gap_agrees_with_the_runs_meshing_counts() {
    for (model, speed) in [(Variant::Traditional, 2500.0), (Variant::Compared, 2500.0)] {
        let c = config(model, speed);
        let trajectory = gearsweep::backend::cpu::simulate::<f64>(&c).expect("bounded");
        let separated = trajectory
            .records
            .iter()
            .filter(|r| r.mesh_state != MeshState::ToothSurface)
            .count();
        let report = run(
            &mut CpuBackend,
            std::slice::from_ref(&c),
            &ShootingOptions::default(),
            &Afterwards::default(),
            &|_| {},
        )
        .expect("run");
        let orbit = report.rows[0].orbit.as_ref().expect("an orbit");
        assert!(orbit.converged, "{orbit:?}");
        let contacts = orbit.contacts.expect("contacts");
        assert_eq!(contacts.steps, c.run.steps_per_cycle);
        assert_eq!(
            contacts.surface_gap_um() > 0.0,
            separated == 0,
            "{model:?}: gap {} µm, {separated} steps apart",
            contacts.surface_gap_um()
        );
    }
}

/// A grazing on the branch is located to the width asked (0.01 rpm): the
/// orbit shot 0.02 rpm either side of it makes the contact on one side only.
#[test]
fn a_grazing_is_located_where_the_contact_changes() {
    let report = traditional_branch();
    let up = report
        .branches
        .iter()
        .find(|b| b.direction > 0)
        .expect("up");
    let grazing = up
        .events
        .iter()
        .find(|e| e.kind.starts_with("grazing: 100 % tooth-surface meshing"))
        .unwrap_or_else(|| panic!("no loss of full meshing: {:?}", up.events));
    assert!(grazing.kind.contains("located to 0.01 rpm"), "{grazing:?}");
    let state = up.points[grazing.between.0].state;
    let gap_at = |speed: f64| {
        let c = config(Variant::Traditional, speed);
        let orbit = shoot(
            &mut CpuBackend,
            &[Seed {
                config: c.clone(),
                state,
            }],
            &ShootingOptions::default(),
            &|_| {},
        )
        .expect("shoot")
        .remove(0);
        assert!(orbit.converged, "{speed}: {orbit:?}");
        orbit_contacts(&c, 1, &orbit.state)
            .expect("bounded")
            .surface_gap_um()
    };
    let (below, above) = (
        gap_at(grazing.speed_rpm - 0.02),
        gap_at(grazing.speed_rpm + 0.02),
    );
    assert!(
        (below > 0.0) != (above > 0.0),
        "{below} and {above} µm around {grazing:?}"
    );
}

/// Where the field is smooth along the orbit the three monodromies (h and
/// 10 h at N steps, h at 2N) agree to the tolerance, each measured.
#[test]
fn a_smooth_orbits_monodromy_agrees_over_two_perturbations_and_two_step_counts() {
    let report = traditional_branch();
    let first = report.rows[0].orbit.as_ref().expect("orbit");
    let s = first.step_sensitivity.expect("measured");
    assert!(s.steps_change.is_finite() && s.steps_change > 0.0, "{s:?}");
    assert!(s.monodromy_spread <= MONODROMY_TOLERANCE, "{s:?}");
    assert!(s.agrees && s.same_verdict, "{s:?}");
    let measured = report
        .branches
        .iter()
        .flat_map(|b| &b.points)
        .filter(|p| p.step_sensitivity.is_some())
        .count();
    let points: usize = report.branches.iter().map(|b| b.points.len()).sum();
    assert_eq!(measured, points);
}

/// A Ctrl-C ends `gearsweep orbits` after the batch in flight with exit
/// 130, printing the orbits and the branches as far as they got.
#[test]
fn an_interrupted_continuation_prints_what_it_found_and_exits_130() {
    let args = [
        "orbits",
        "--model",
        "compared",
        "--speed",
        "2500",
        "--continue",
        "2000:15000",
    ];
    let started = std::time::Instant::now();
    let whole = common::gearsweep(&args);
    assert!(whole.status.success(), "{}", common::text(&whole));
    let halfway = started.elapsed() / 2;
    let child = common::gearsweep_command()
        .args(args)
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
    let out = common::text(&stopped);
    assert_eq!(stopped.status.code(), Some(130), "{out}");
    assert!(out.contains("what was found before the stop"), "{out}");
    assert!(out.contains("compared       2500.0       1"), "{out}");
}

/// Where the brute-force run from the start is period-1 (its last 32
/// Poincaré points within 1e-6 µm after 6000 cycles), its attractor is the
/// stable orbit continuation found at that speed: within Newton's tolerance
/// amplified by 1/(1 − |μ|), times 10, for branch points with |μ| ≤ 0.995
/// (|μ|⁶⁰⁰⁰ ≤ 9e-14). Elsewhere along the stable part the run settles on
/// another attractor (the period-2 orbit beside it: multistability), which
/// is counted, not failed; at least one speed must be compared.
#[test]
fn the_continued_stable_orbits_are_the_brute_force_attractors() {
    let report = traditional_branch();
    let stable: Vec<_> = report
        .branches
        .iter()
        .flat_map(|b| &b.points)
        .filter(|p| p.smooth && p.floquet.as_ref().is_some_and(|f| f.largest <= 0.995))
        .collect();
    assert!(stable.len() >= 8, "{} stable points", stable.len());
    let tolerance = ShootingOptions::default().tolerance_um;
    let (mut compared, mut elsewhere) = (0, 0);
    for k in 0..4 {
        let p = stable[k * (stable.len() - 1) / 3];
        let mut c = config(Variant::Traditional, p.speed_rpm);
        c.run.transient_cycles = 6000;
        let column = gearsweep::sweep::orbits::cloud(
            &mut CpuBackend,
            std::slice::from_ref(&c),
            (p.speed_rpm, p.speed_rpm + 1.0),
            10.0,
            &|_| {},
        )
        .expect("cloud")
        .remove(0);
        let (low, high) = column
            .dte_um
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let periodic = high - low < 1e-6;
        if !periodic {
            elsewhere += 1;
            continue;
        }
        compared += 1;
        let seed = gearsweep::sweep::orbits::attractor_seeds(&mut CpuBackend, &[c], &|_| {})
            .expect("seeds")
            .remove(0)
            .expect("bounded");
        let largest = p.floquet.as_ref().expect("multipliers").largest;
        let bound = 10.0 * tolerance / (1.0 - largest);
        let distance = (0..12)
            .filter(|&i| i != 5 && i != 11)
            .map(|i| {
                let scale = if i < 6 { 1.0 } else { std::f64::consts::TAU };
                (seed.state[i] - p.state[i]).abs() / scale
            })
            .fold(0.0, f64::max);
        assert!(
            distance <= bound,
            "{} rpm: {distance} µm from the attractor (bound {bound})",
            p.speed_rpm
        );
    }
    assert!(
        compared >= 1,
        "no period-1 brute-force run ({elsewhere} elsewhere)"
    );
}

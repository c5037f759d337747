//! Clearance functions, the WM surface, the model variants and precision.

mod common;

use gearsweep::backend::cpu;
use gearsweep::integrate::{initial_state, run};
use gearsweep::model::backlash::{
    arithmetic_mean_deviation, bearing_clearance, bearing_damping_gate, dead_zone, surface_heights,
    wm_cycle_phase, BearingDampingGate, WmArgument,
};
use gearsweep::model::friction::FrictionLaw;
use gearsweep::model::{Config, Params, Variant};
use proptest::prelude::*;

proptest! {
    #[test]
    fn dead_zone_is_odd_and_zero_inside(q in -1.0e3f64..1.0e3, b in 0.0f64..100.0) {
        prop_assert_eq!(dead_zone(-q, b), -dead_zone(q, b));
        prop_assert_eq!(bearing_clearance(-q, b), -bearing_clearance(q, b));
        if q.abs() <= b {
            prop_assert_eq!(dead_zone(q, b), 0.0);
        } else {
            prop_assert_eq!(dead_zone(q, b), q - b * q.signum());
        }
    }

    #[test]
    fn dead_zone_is_continuous_at_the_edges(b in 0.0f64..100.0, eps in 1.0e-9f64..1.0e-3) {
        for edge in [b, -b] {
            let jump = (dead_zone(edge + eps, b) - dead_zone(edge - eps, b)).abs();
            // Slope is at most 1 on either side: a jump is at most 2 eps.
            prop_assert!(jump <= 2.0 * eps + 1e-12, "jump {} at {}", jump, edge);
        }
    }

    #[test]
    fn bearing_damping_acts_only_outside_the_clearance(delta in -50.0f64..50.0, rate in -10.0f64..10.0, b in 0.0f64..20.0) {
        let gate = BearingDampingGate::Displacement;
        let gated = bearing_damping_gate(delta, rate, b, gate, 0.0);
        if delta.abs() > b { prop_assert_eq!(gated, rate) } else { prop_assert_eq!(gated, 0.0) }
        prop_assert_eq!(bearing_damping_gate(-delta, -rate, b, gate, 0.0), -gated);
    }
}

/// Ra of the corrected profile z1 = φ1 W_D1, sampled independently of the
/// sampling that computed φ (4× denser, offset): over τ ∈ [0, ε) for the roll
/// argument (one wavelength of the lowest term), over t ∈ [0, 2π s) through the
/// exact per-cycle phase reduction for the time argument.
fn corrected_ra(config: &Config) -> f64 {
    let p = Params::<f64>::new(config);
    let samples = 4 * config.surface.wm_ra_samples as usize;
    let mut phases = Vec::new();
    let heights: Vec<f64> = (0..samples)
        .map(|j| {
            let u = (j as f64 + 0.25) / samples as f64;
            match config.surface.wm_argument {
                WmArgument::Roll => {
                    wm_cycle_phase(0, &p, &mut phases);
                    surface_heights(u * p.contact_ratio, &phases, &p).0
                }
                WmArgument::Time => {
                    let tau = u * std::f64::consts::TAU / p.period_s;
                    wm_cycle_phase(tau.floor() as u64, &p, &mut phases);
                    surface_heights(tau.fract(), &phases, &p).0
                }
            }
        })
        .collect();
    arithmetic_mean_deviation(&heights)
}

#[test]
fn corrected_wm_profile_has_the_target_ra() {
    for argument in [WmArgument::Roll, WmArgument::Time] {
        for &dim in &[1.1, 1.5, 1.9] {
            let mut config = common::config(Variant::Improved, 8000.0);
            config.surface.wm_argument = argument;
            config.surface.dim_1 = dim;
            config.surface.ra_1_um = 0.8;
            let ra = corrected_ra(&config);
            eprintln!(
                "{argument:?} D = {dim}: Ra of the corrected profile {ra:.5} µm (target 0.8)"
            );
            assert!(
                (ra - 0.8).abs() < 0.008,
                "{argument:?} D = {dim}: Ra = {ra} µm, target 0.8 µm"
            );
        }
    }
}

#[test]
fn traditional_keeps_nominal_pressure_angle_and_zero_position_angle() {
    let mut config = common::config(Variant::Traditional, 8000.0);
    config.run.transient_cycles = 20;
    config.run.recorded_cycles = 20;
    let trajectory = cpu::simulate::<f64>(&config).expect("bounded");
    let alpha0 = 20f64.to_radians();
    assert!(trajectory
        .records
        .iter()
        .all(|r| r.alpha_rad == alpha0 && r.beta_rad == 0.0));
    // The compared model does move them (so the check above can fail).
    config.run.model = Variant::Compared;
    let compared = cpu::simulate::<f64>(&config).expect("bounded");
    assert!(compared
        .records
        .iter()
        .any(|r| r.alpha_rad != alpha0 && r.beta_rad != 0.0));
}

#[test]
fn improved_with_zero_friction_equals_compared() {
    let mut config = common::config(Variant::Improved, 6000.0);
    config.run.transient_cycles = 50;
    config.run.recorded_cycles = 30;
    config.friction.law = FrictionLaw::Constant;
    config.friction.coefficient = 0.0;
    let improved = cpu::simulate::<f64>(&config).expect("bounded");
    config.run.model = Variant::Compared;
    let compared = cpu::simulate::<f64>(&config).expect("bounded");
    assert_eq!(improved.records, compared.records);
    // With friction on they differ.
    config.run.model = Variant::Improved;
    config.friction.coefficient = 0.05;
    let rough = cpu::simulate::<f64>(&config).expect("bounded");
    assert_ne!(rough.records, compared.records);
}

#[test]
fn f32_and_f64_agree_over_a_short_horizon() {
    for model in [Variant::Traditional, Variant::Compared, Variant::Improved] {
        let config = common::config(model, 8000.0);
        let p64 = Params::<f64>::new(&config);
        let p32 = Params::<f32>::new(&config);
        let cycles = 4;
        let mut q64 = Vec::new();
        let mut q32 = Vec::new();
        run(&p64, initial_state(&p64), 0, cycles, None, |s| {
            q64.push(s.snapshot.dte_um)
        })
        .expect("bounded");
        run(&p32, initial_state(&p32), 0, cycles, None, |s| {
            q32.push(s.snapshot.dte_um as f64)
        })
        .expect("bounded");
        let scale = q64.iter().fold(0.0f64, |m, q| m.max(q.abs()));
        // Over a few cycles the dynamics barely expand: the random walk of f32 rounding.
        let steps = q64.len();
        let tolerance = common::f32_rounding_bound(steps as u64, scale);
        let worst = q64
            .iter()
            .zip(&q32)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("{model:?}: max |q32 − q64| = {worst:.3e} µm over {steps} steps, bound {tolerance:.3e} µm");
        assert!(
            worst < tolerance,
            "{model:?}: |q32 − q64| = {worst} µm > {tolerance} µm"
        );
        assert!(worst > 0.0, "f32 and f64 cannot agree exactly");
    }
}

#[test]
fn spectrum_recovers_known_lines_on_their_bins() {
    use gearsweep::analysis::spectrum::{amplitude_spectrum, strongest_lines};
    let (steps, cycles) = (128u32, 40usize);
    let n = steps as usize * cycles;
    let samples: Vec<f64> = (0..n)
        .map(|j| {
            let tau = j as f64 / steps as f64;
            3.0 + 2.0 * (std::f64::consts::TAU * tau).sin()
                + 0.5 * (std::f64::consts::TAU * 2.5 * tau).cos()
        })
        .collect();
    let spectrum = amplitude_spectrum(&samples, steps, 5.0);
    assert_eq!(spectrum.len(), 5 * cycles + 1);
    let at = |order: f64| {
        spectrum
            .iter()
            .find(|(f, _)| (f - order).abs() < 1e-12)
            .expect("bin")
            .1
    };
    // A rotated phasor accumulates rounding like n ε; 1e-9 is far above it.
    assert!((at(1.0) - 2.0).abs() < 1e-9, "{}", at(1.0));
    assert!((at(2.5) - 0.5).abs() < 1e-9, "{}", at(2.5));
    assert!(at(0.0) < 1e-9 && at(1.5) < 1e-9 && at(4.0) < 1e-9);
    let lines = strongest_lines(&spectrum, 2);
    assert_eq!(lines.len(), 2);
    assert!(
        (lines[0].0 - 1.0).abs() < 1e-12 && (lines[1].0 - 2.5).abs() < 1e-12,
        "{lines:?}"
    );
}

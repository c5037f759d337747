//! Analytic limits of the model and of the integrator.

mod common;

use gearsweep::analysis::Record;
use gearsweep::backend::cpu;
use gearsweep::integrate::{initial_state, rk4_step, run, step_excitation};
use gearsweep::model::backlash::wm_cycle_phase;
use gearsweep::model::geometry::GearGeometry;
use gearsweep::model::stiffness::{mesh_damping, StiffnessWave};
use gearsweep::model::{Config, Params, Variant};
use nalgebra::{Complex, SMatrix, SVector};

type M5 = SMatrix<f64, 5, 5>;

/// The linear system in SI units, written from the paper independently of the
/// non-dimensional code: coordinates X = [x1, y1, x2, y2, r] (m), r = u1 − u2,
/// mesh direction d = [sin α0, cos α0, −sin α0, −cos α0, 1]:
/// ```text
/// M X'' + (C_b + c1 d dᵀ) X' + (K_b + k_m d dᵀ) X = d (k_m e + c1 e') + F_s e_r
/// ```
/// with M = diag(m1, m1, m2, m2, M_r), M_r = 1/(r_b1²/J1 + r_b2²/J2).
struct LinearSystem {
    mass: M5,
    damping: M5,
    stiffness: M5,
    direction: SVector<f64, 5>,
    km: f64,
    c1: f64,
}

impl LinearSystem {
    fn new(config: &Config) -> LinearSystem {
        let g = GearGeometry::new(&config.gear);
        let (s, c) = g.alpha0.sin_cos();
        let d = SVector::<f64, 5>::from_column_slice(&[s, c, -s, -c, 1.0]);
        let gear = &config.gear;
        let reduced = 1.0
            / (g.rb1_m * g.rb1_m / gear.inertia_1_kg_m2 + g.rb2_m * g.rb2_m / gear.inertia_2_kg_m2);
        let mass = M5::from_diagonal(&SVector::from_column_slice(&[
            gear.mass_1_kg,
            gear.mass_1_kg,
            gear.mass_2_kg,
            gear.mass_2_kg,
            reduced,
        ]));
        let kh = config.bearing.stiffness_n_per_m;
        let ch = config.bearing.damping_n_s_per_m;
        let km = config.mesh.stiffness_mean_n_per_m;
        let c1 = mesh_damping(
            config.mesh.damping_ratio,
            km,
            gear.inertia_1_kg_m2,
            gear.inertia_2_kg_m2,
            g.rb1_m,
            g.rb2_m,
        );
        let bearing = |v: f64| M5::from_diagonal(&SVector::from_column_slice(&[v, v, v, v, 0.0]));
        LinearSystem {
            mass,
            damping: bearing(ch) + d * d.transpose() * c1,
            stiffness: bearing(kh) + d * d.transpose() * km,
            direction: d,
            km,
            c1,
        }
    }

    /// Complex amplitude of q = dᵀX − e for e = A sin(ω t): with e = Re(−i A e^{iωt}),
    /// X̂ = (K − ω² M + iω C)⁻¹ d (−i A)(k_m + iω c1), q̂ = dᵀ X̂ + i A.
    fn dte_amplitude_m(&self, omega: f64, amplitude_m: f64) -> f64 {
        let to_c = |m: &M5| m.map(|v| Complex::new(v, 0.0));
        let dynamic = to_c(&(self.stiffness - self.mass * omega * omega))
            + to_c(&self.damping) * Complex::new(0.0, omega);
        let forcing = self.direction.map(|v| Complex::new(v, 0.0))
            * (Complex::new(0.0, -amplitude_m) * Complex::new(self.km, omega * self.c1));
        let response = dynamic
            .lu()
            .solve(&forcing)
            .expect("the forced system is regular");
        let q = self.direction.map(|v| Complex::new(v, 0.0)).dot(&response)
            + Complex::new(0.0, amplitude_m);
        q.norm()
    }

    /// Slowest decay rate of the free response, 1/s: the smallest −Re λ of the
    /// state matrix [0 I; −M⁻¹K −M⁻¹C].
    fn slowest_decay_rate(&self) -> f64 {
        let m_inv = self.mass.try_inverse().expect("masses are positive");
        let mut a = SMatrix::<f64, 10, 10>::zeros();
        a.fixed_view_mut::<5, 5>(0, 5).copy_from(&M5::identity());
        a.fixed_view_mut::<5, 5>(5, 0)
            .copy_from(&(-m_inv * self.stiffness));
        a.fixed_view_mut::<5, 5>(5, 5)
            .copy_from(&(-m_inv * self.damping));
        a.complex_eigenvalues()
            .iter()
            .map(|l| -l.re)
            .fold(f64::INFINITY, f64::min)
    }

    /// Highest undamped natural frequency, rad/s.
    fn highest_natural_frequency(&self) -> f64 {
        let inv_sqrt_m = self.mass.map_diagonal(|m| 1.0 / m.sqrt());
        let scaled =
            M5::from_diagonal(&inv_sqrt_m) * self.stiffness * M5::from_diagonal(&inv_sqrt_m);
        scaled.symmetric_eigenvalues().max().sqrt()
    }
}

/// First-harmonic amplitude of q over whole recorded mesh cycles (exact for the
/// steady harmonic response, since the rectangle rule integrates trig polynomials).
fn first_harmonic_um(records: &[Record], steps_per_cycle: u32) -> f64 {
    let n = records.len() as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for r in records {
        let phase = std::f64::consts::TAU * r.step as f64 / steps_per_cycle as f64;
        a += r.dte_um * phase.sin();
        b += r.dte_um * phase.cos();
    }
    2.0 * (a * a + b * b).sqrt() / n
}

#[test]
fn linear_limit_matches_closed_form_steady_state() {
    for &speed in &[2000.0, 5000.0, 11000.0] {
        let mut config = common::linear_config(speed);
        let system = LinearSystem::new(&config);
        let period_s = 60.0 / (speed * config.gear.teeth_1 as f64);
        let h = period_s / config.run.steps_per_cycle as f64;
        // RK4 on y' = λy errs by |λh|⁵/120 per step; a mode decaying at σ = ζ|λ|
        // accumulates that over ~1/(σh) steps, so the steady state errs by about
        // |λh|⁴ |λ|/(120 σ). With the slowest modes (ζ ≈ 0.01) and the highest
        // frequency that is below |λ_max h|⁴, the bound used here.
        let tolerance = (system.highest_natural_frequency() * h).powi(4);
        // The free response must have decayed to a tenth of the tolerance.
        let settle_s = (10.0 / tolerance).ln() / system.slowest_decay_rate();
        config.run.transient_cycles = (settle_s / period_s).ceil() as u32;
        config.run.recorded_cycles = 20;
        let trajectory = cpu::simulate::<f64>(&config).expect("linear run is bounded");
        let measured = first_harmonic_um(&trajectory.records, config.run.steps_per_cycle);
        let omega_mesh = std::f64::consts::TAU / trajectory.period_s;
        let expected =
            system.dte_amplitude_m(omega_mesh, config.mesh.ste_amplitude_um * 1e-6) * 1e6;

        let error = (measured - expected).abs() / expected;
        assert!(
            error < tolerance,
            "{speed} rpm: |q| = {measured} µm, closed form {expected} µm, relative error {error:e} > {tolerance:e}"
        );
    }
}

/// q after `cycles` mesh cycles at `steps` steps per cycle, from the initial state
/// with the bearings slightly off centre: the bearing damping gate (Eq. 22) is a
/// switch at |δ| = b, and a start exactly on it would cost RK4 an order.
fn dte_after(config: &Config, steps: u32, cycles: u64) -> f64 {
    let mut config = config.clone();
    config.run.steps_per_cycle = steps;
    let p = Params::<f64>::new(&config);
    let mut start = initial_state(&p);
    start[0] = 0.5;
    start[1] = -0.7;
    start[2] = 0.3;
    start[3] = 0.9;
    let mut last = None;
    let end = run(&p, start, cycles, 1, None, |s| {
        if last.is_none() {
            last = Some(s.snapshot.dte_um);
        }
    })
    .expect("smooth run is bounded");
    assert!(end.iter().all(|v| v.is_finite()));
    last.expect("one recorded step")
}

#[test]
fn rk4_error_shrinks_16x_when_step_halves() {
    // Smooth case: no backlash or clearance (the dead zones are the identity),
    // harmonic stiffness (a parametric excitation), fixed geometry.
    let mut config = common::linear_config(8000.0);
    config.mesh.stiffness_wave = StiffnessWave::Harmonic;
    config.mesh.stiffness_amplitude = 0.275;
    config.validate().expect("valid");
    let cycles = 3;
    let reference = dte_after(&config, 4096, cycles);
    let errors: Vec<f64> = [32, 64, 128]
        .iter()
        .map(|&n| (dte_after(&config, n, cycles) - reference).abs())
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (13.0..19.5).contains(&ratio),
            "errors {errors:?}: ratio {ratio} is not about 16"
        );
    }
}

/// Mechanical energy in J from a record: kinetic (translations and the two
/// rotations as M_i u_i'²) plus the clearance and backlash potentials.
fn energy(r: &Record, config: &Config, p: &Params<f64>) -> f64 {
    let g = GearGeometry::new(&config.gear);
    let gear = &config.gear;
    let reduced = [
        gear.inertia_1_kg_m2 / (g.rb1_m * g.rb1_m),
        gear.inertia_2_kg_m2 / (g.rb2_m * g.rb2_m),
    ];
    let v = &r.state[6..];
    let kinetic = 0.5 * gear.mass_1_kg * (v[0] * v[0] + v[1] * v[1])
        + 0.5 * gear.mass_2_kg * (v[2] * v[2] + v[3] * v[3])
        + 0.5 * reduced[0] * v[4] * v[4]
        + 0.5 * reduced[1] * v[5] * v[5];
    let b = p.clearance_half_um;
    let dead = |x: f64, half: f64| {
        if x > half {
            x - half
        } else if x < -half {
            x + half
        } else {
            0.0
        }
    };
    let kh = config.bearing.stiffness_n_per_m;
    let bearing: f64 = r.state[..4]
        .iter()
        .map(|&x| 0.5 * kh * (dead(x, b) * 1e-6).powi(2))
        .sum();
    let mesh = 0.5
        * config.mesh.stiffness_mean_n_per_m
        * (dead(r.dte_um, r.backlash_half_um) * 1e-6).powi(2);
    kinetic + bearing + mesh
}

#[test]
fn damped_unforced_run_never_gains_energy() {
    let mut config = common::config(Variant::Traditional, 6000.0);
    config.load.input_torque_n_m = 0.0;
    config.mesh.ste_amplitude_um = 0.0;
    config.mesh.stiffness_amplitude = 0.0;
    config.surface.ra_1_um = 0.0;
    config.surface.ra_2_um = 0.0;
    config.validate().expect("valid");
    let p = Params::<f64>::new(&config);
    let mut start = initial_state(&p);
    start[0] = 35.0; // x1, µm: beyond the 10 µm clearance
    start[3] = -20.0; // y2
    start[4] = 60.0; // r: teeth pressed 35 µm beyond the 25 µm half backlash
    start[8] = 50.0; // x2' (µm per mesh period)
    let mut energies = Vec::new();
    run(&p, start, 0, 200, None, |s| {
        let record = Record::new(s.cycle, s.step, s.state, s.snapshot, &p);
        energies.push(energy(&record, &config, &p));
    })
    .expect("bounded");
    let initial = energies[0];
    assert!(initial > 1e-6, "the test must start with energy: {initial}");
    // A rise of more than RK4's local error (|λh|⁵ relative per step, |λh| ≈ 0.05
    // here) at any step is a gain; 1e-6 of the initial energy is 300× that bound.
    let slack = 1e-6 * initial;
    for (i, pair) in energies.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0] + slack,
            "energy rose at step {i}: {} -> {}",
            pair[0],
            pair[1]
        );
    }
    assert!(
        *energies.last().expect("recorded") < 0.5 * initial,
        "damping must remove energy"
    );
}

#[test]
fn rk4_step_is_deterministic_and_finite() {
    let config = common::config(Variant::Improved, 8000.0);
    let p = Params::<f64>::new(&config);
    let mut phases = Vec::new();
    wm_cycle_phase(0, &p, &mut phases);
    let s0 = initial_state(&p);
    let ex = step_excitation(0, &phases, &p);
    let (a, _) = rk4_step(&s0, ex.stages(), &p);
    let (b, _) = rk4_step(&s0, ex.stages(), &p);
    assert_eq!(a, b);
    assert!(a.iter().all(|v| v.is_finite()));
    assert_ne!(a, s0);
}

#[test]
fn lyapunov_exponent_of_the_linear_limit_is_its_slowest_decay_rate() {
    use gearsweep::analysis::lyapunov::largest_lyapunov;
    // The variational equation of a linear system is the system itself: every
    // separation decays at the rates of its modes, and the renormalised one
    // aligns with the slowest, so the exponent per second is −σ_min.
    let config = common::linear_config(2000.0);
    let system = LinearSystem::new(&config);
    let expected = -system.slowest_decay_rate();
    let period_s = 60.0 / (2000.0 * config.gear.teeth_1 as f64);
    // The start's projection c on the slowest mode biases the average by
    // ln(c)/(σ t): over t = 100/σ and |ln c| ≲ 1 that is ≤ 1 %; allowed 2 %.
    let cycles = (100.0 / (system.slowest_decay_rate() * period_s)) as u64;
    let lle = largest_lyapunov(&config, cycles).expect("bounded");
    let error = (lle.per_second - expected).abs() / expected.abs();
    eprintln!(
        "linear: LLE {:.3} /s, slowest decay {expected:.3} /s over {cycles} cycles",
        lle.per_second
    );
    assert!(error < 0.02, "LLE {} /s vs {expected} /s", lle.per_second);
}

#[test]
fn lyapunov_exponent_is_negative_when_periodic_and_positive_when_chaotic() {
    use gearsweep::analysis::lyapunov::largest_lyapunov;
    let periodic =
        largest_lyapunov(&common::config(Variant::Improved, 8000.0), 300).expect("bounded");
    let chaotic =
        largest_lyapunov(&common::config(Variant::Improved, 2120.0), 300).expect("bounded");
    eprintln!("8000 rpm: {periodic:?}\n2120 rpm: {chaotic:?}");
    assert!(periodic.per_cycle < 0.0, "{periodic:?}");
    assert!(chaotic.per_cycle > 0.0, "{chaotic:?}");
}

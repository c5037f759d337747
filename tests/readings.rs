//! The readings of the paper's ambiguous equations (docs/MODEL.md,
//! "Readings"): each switch does what its documentation says, and nothing
//! where it should not matter.

mod common;

use gearsweep::backend::cpu::sweep_member;
use gearsweep::model::backlash::{bearing_damping_gate, BearingDampingGate};
use gearsweep::model::friction::FrictionGate;
use gearsweep::model::geometry::{gamma_rate, mesh_geometry, CentreFrame, DteRate};
use gearsweep::model::{evaluate, excitation, Config, Params, State, Variant};
use gearsweep::sweep::{Grid, MemberRecord, RunPlan};

fn record(config: &Config) -> MemberRecord {
    let plan = RunPlan::new(config, 50, 100);
    let grid = Grid::new(vec![config.run.model], Vec::new(), config).expect("grid");
    sweep_member::<f64>(&grid.job(config, 0), &plan)
}

fn short(model: Variant, speed_rpm: f64) -> Config {
    let mut config = common::config(model, speed_rpm);
    config.run.transient_cycles = 300;
    config.run.recorded_cycles = 50;
    config
}

#[test]
fn gamma_rate_is_the_derivative_of_the_mesh_geometry() {
    for frame in [CentreFrame::Single, CentreFrame::Printed] {
        let mut config = Config::default();
        config.gear.centre_distance_frame = frame;
        let p = Params::<f64>::new(&config);
        for (d, v) in [((3.0, -2.0), (40.0, 25.0)), ((-8.0, 5.0), (-10.0, 60.0))] {
            let h = 1e-4;
            let gamma = |t: f64| mesh_geometry(d.0 + v.0 * t, d.1 + v.1 * t, &p).gamma;
            let numeric = (gamma(h) - gamma(-h)) / (2.0 * h);
            let analytic = gamma_rate(d, v, &p);
            assert!(
                (numeric - analytic).abs() <= 1e-7 * analytic.abs().max(1e-12),
                "{frame:?}: {numeric} vs {analytic}"
            );
        }
    }
}

#[test]
fn the_printed_frame_flips_only_the_centre_distance() {
    let mut printed = Config::default();
    printed.gear.centre_distance_frame = CentreFrame::Printed;
    let (single, printed) = (
        Params::<f64>::new(&Config::default()),
        Params::<f64>::new(&printed),
    );
    let a = mesh_geometry(4.0, 3.0, &single);
    let b = mesh_geometry(4.0, 3.0, &printed);
    let c = mesh_geometry(-4.0, -3.0, &single);
    assert_eq!(b.beta, a.beta, "β keeps Eq. 18's frame");
    assert_eq!(b.centre_distance_um, c.centre_distance_um);
    assert_eq!(b.alpha, c.alpha);
    assert_ne!(b.alpha, a.alpha);
}

#[test]
fn each_bearing_gate_damps_when_its_reading_says() {
    let (b, gate) = (10.0, 0.002);
    for (delta, rate, displacement, velocity, always) in [
        (5.0, 3.0, 0.0, 3.0, 3.0),
        (12.0, 3.0, 3.0, 3.0, 3.0),
        (5.0, 0.001, 0.0, 0.0, 0.001),
        (-12.0, -0.001, -0.001, 0.0, -0.001),
    ] {
        let f = |g| bearing_damping_gate(delta, rate, b, g, gate);
        assert_eq!(f(BearingDampingGate::Displacement), displacement);
        assert_eq!(f(BearingDampingGate::Velocity), velocity);
        assert_eq!(f(BearingDampingGate::Always), always);
    }
    // The velocity reading's threshold is b (m) read as m/s: b T in µm per
    // mesh period, tiny against the rates of a run (so damping is on almost
    // always).
    let config = Config::default();
    let p = Params::<f64>::new(&config);
    let expected = config.bearing.clearance_half_um * p.period_s;
    assert!((p.bearing_velocity_gate - expected).abs() < 1e-15);
    assert!(p.bearing_velocity_gate < 1e-2);
}

#[test]
fn switches_change_the_run_where_they_act_and_nothing_where_they_cannot() {
    // The traditional model has no dynamic geometry: Eq. 7's frame and γ'
    // cannot matter; it has no friction: the friction gate cannot either.
    let base = short(Variant::Traditional, 4000.0);
    let reference = record(&base);
    let mut c = base.clone();
    c.gear.centre_distance_frame = CentreFrame::Printed;
    c.mesh.dte_rate = DteRate::WithGammaRate;
    c.friction.gate = FrictionGate::Contact;
    assert_eq!(record(&c), reference);
    // With the dynamic geometry both do.
    let base = short(Variant::Compared, 4000.0);
    let reference = record(&base);
    let mut c = base.clone();
    c.gear.centre_distance_frame = CentreFrame::Printed;
    assert_ne!(record(&c), reference);
    let mut c = base.clone();
    c.mesh.dte_rate = DteRate::WithGammaRate;
    assert_ne!(record(&c), reference);
    // The bearing gate acts in every model.
    let mut c = base.clone();
    c.bearing.damping_gate = BearingDampingGate::Always;
    assert_ne!(record(&c), reference);
}

#[test]
fn friction_only_in_contact_is_zero_while_apart_and_unchanged_in_contact() {
    let mut literal = Config::default();
    literal.run.model = Variant::Improved;
    let mut contact = literal.clone();
    contact.friction.gate = FrictionGate::Contact;
    let (pl, pc) = (Params::<f64>::new(&literal), Params::<f64>::new(&contact));
    let phases = vec![0.0; pl.wm_wavenumber.len()];
    let ex = excitation(0.3, &phases, &pl);
    let equilibrium = pl.backlash_half_um + pl.static_force_n / pl.km_n_per_um;
    // Teeth in contact at q = the static deflection; apart at q = 0 (inside
    // the backlash), both with a rate so that the damping force c1 q' is not
    // 0. q = r − e(τ) at the centred bearings.
    let ste = ex.ste.0;
    for (r, touching) in [(equilibrium + ste, true), (ste, false)] {
        let mut state = State::<f64>::zeros();
        state[4] = r;
        state[10] = 5.0;
        let (dl, sl) = evaluate(&state, &ex, &pl);
        let (dc, sc) = evaluate(&state, &ex, &pc);
        assert_ne!(sl.mesh_force_n, 0.0);
        assert_ne!(
            sl.friction.force_n, 0.0,
            "r = {r}: the literal reading's friction"
        );
        if touching {
            assert_eq!(dc, dl, "in contact the gate changes nothing");
        } else {
            assert_eq!(sc.friction.force_n, 0.0, "apart: no friction");
            assert_ne!(dc, dl);
        }
    }
}

//! The linear modes (`analysis::modes`) against closed forms of reduced
//! cases, and the resonance speeds of the Campbell diagram.

use gearsweep::analysis::modes::{linear_modes, resonances, ContactState, Subspace};
use gearsweep::model::geometry::GearGeometry;
use gearsweep::model::{Config, Variant};

fn config(model: Variant, speed_rpm: f64) -> Config {
    let mut c = Config::default();
    c.run.model = model;
    c.run.speed_rpm = speed_rpm;
    c.validate().expect("valid");
    c
}

fn tau() -> f64 {
    std::f64::consts::TAU
}

/// With the journals inside their clearance the only stiffness is the mesh
/// spring k_m along q = r + (x1 − x2) sin γ + (y1 − y2) cos γ: K = k_m g gᵀ
/// is of rank one and its one mode has ω² = k_m gᵀ M⁻¹ g =
/// k_m (1/m1 + 1/m2 + r_b1²/J1 + r_b2²/J2); the other four are rigid.
#[test]
fn the_bearings_free_mode_is_the_mesh_spring_on_every_mass() {
    let c = config(Variant::Traditional, 6000.0);
    let m = linear_modes(&c, ContactState::BearingsFree).expect("modes");
    let g = GearGeometry::new(&c.gear);
    let km = c.mesh.stiffness_mean_n_per_m;
    let (gear, rb1, rb2) = (&c.gear, g.rb1_m, g.rb2_m);
    let inverse = 1.0 / gear.mass_1_kg
        + 1.0 / gear.mass_2_kg
        + rb1 * rb1 / gear.inertia_1_kg_m2
        + rb2 * rb2 / gear.inertia_2_kg_m2;
    let expected = (km * inverse).sqrt() / tau();
    let rigid = m.modes.iter().filter(|m| m.frequency_hz == 0.0).count();
    assert_eq!(rigid, 4, "{:?}", m.modes);
    let top = m.modes.last().expect("a mode");
    let relative = (top.frequency_hz - expected).abs() / expected;
    assert!(
        relative < 1e-7,
        "{} Hz against {expected} Hz",
        top.frequency_hz
    );
    assert_eq!(top.subspace, Subspace::Symmetric);
    // The mode is damped by the mesh damping alone (Eq. 17): 0 < ζ < 1.
    let zeta = top.damping_ratio.expect("a damped mode");
    assert!(zeta > 0.0 && zeta < 1.0, "ζ = {zeta}");
}

/// Bearings far stiffer than the mesh hold the translations still, and the
/// lowest mode tends to the torsional mode of the two inertias on the mesh
/// spring, ω² = k_m (r_b1²/J1 + r_b2²/J2), with an error of order k_m/k_h.
#[test]
fn stiff_bearings_leave_the_torsional_mode_of_the_two_inertias() {
    let mut c = config(Variant::Traditional, 6000.0);
    c.bearing.stiffness_n_per_m = 1.0e4 * c.mesh.stiffness_mean_n_per_m;
    c.validate().expect("valid");
    let m = linear_modes(&c, ContactState::Loaded).expect("modes");
    let g = GearGeometry::new(&c.gear);
    let km = c.mesh.stiffness_mean_n_per_m;
    let torsional = (km
        * (g.rb1_m * g.rb1_m / c.gear.inertia_1_kg_m2
            + g.rb2_m * g.rb2_m / c.gear.inertia_2_kg_m2))
        .sqrt()
        / tau();
    let lowest = &m.modes[0];
    let relative = (lowest.frequency_hz - torsional).abs() / torsional;
    assert!(
        relative < 1e-3,
        "{} Hz against {torsional} Hz",
        lowest.frequency_hz
    );
    assert_eq!(lowest.dominant, "r");
    assert!(m.modes.iter().all(|m| m.frequency_hz > 0.0));
}

/// A and its eigenvalues scale with the mesh period exactly, so the
/// frequencies in Hz do not depend on the speed the model is built at.
#[test]
fn the_natural_frequencies_do_not_depend_on_the_speed() {
    for model in [Variant::Traditional, Variant::Compared, Variant::Improved] {
        let slow = linear_modes(&config(model, 3000.0), ContactState::Loaded).expect("modes");
        let fast = linear_modes(&config(model, 12000.0), ContactState::Loaded).expect("modes");
        for (a, b) in slow.modes.iter().zip(&fast.modes) {
            let relative = (a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz;
            assert!(
                relative < 1e-6,
                "{model:?}: {} against {}",
                a.frequency_hz,
                b.frequency_hz
            );
        }
    }
}

/// Identical gears and bearings: every mode lies in the symmetric subspace
/// or in the common mode, never across them; the common modes leave r still.
#[test]
fn equal_gears_split_the_modes_into_the_symmetric_subspace_and_the_common_mode() {
    for model in [Variant::Traditional, Variant::Compared] {
        let m = linear_modes(&config(model, 6000.0), ContactState::Loaded).expect("modes");
        let symmetric = m
            .modes
            .iter()
            .filter(|m| m.subspace == Subspace::Symmetric)
            .count();
        let common = m
            .modes
            .iter()
            .filter(|m| m.subspace == Subspace::CommonMode)
            .count();
        assert_eq!((symmetric, common), (3, 2), "{model:?}: {:?}", m.modes);
    }
    // Unequal masses couple them.
    let mut c = config(Variant::Traditional, 6000.0);
    c.gear.mass_2_kg = 2.0;
    let m = linear_modes(&c, ContactState::Loaded).expect("modes");
    assert!(m.modes.iter().any(|m| m.subspace == Subspace::Mixed));
}

#[test]
fn a_resonance_speed_is_where_an_order_of_the_mesh_frequency_meets_a_mode() {
    let c = config(Variant::Traditional, 6000.0);
    let m = linear_modes(&c, ContactState::Loaded).expect("modes");
    let found = resonances(&m, c.gear.teeth_1, &[0.5, 1.0, 2.0], (0.0, 1.0e9));
    assert_eq!(found.len(), 3 * m.modes.len());
    for r in &found {
        let mesh_hz = c.gear.teeth_1 as f64 * r.speed_rpm / 60.0;
        assert!((r.order * mesh_hz - r.frequency_hz).abs() < 1e-9 * r.frequency_hz);
    }
    assert!(found.windows(2).all(|w| w[0].speed_rpm <= w[1].speed_rpm));
    let window = resonances(&m, c.gear.teeth_1, &[1.0], (2000.0, 15000.0));
    assert!(window
        .iter()
        .all(|r| (2000.0..=15000.0).contains(&r.speed_rpm)));
}

#[test]
fn a_state_without_room_is_refused_by_name() {
    let mut c = config(Variant::Traditional, 6000.0);
    c.mesh.backlash_half_um = 0.0;
    let err = linear_modes(&c, ContactState::TeethApart).expect_err("no room");
    assert!(err.to_string().contains("teeth apart"), "{err}");
    assert!(err.to_string().contains("b0"), "{err}");
}

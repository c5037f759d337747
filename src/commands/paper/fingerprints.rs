//! Fingerprints (issue 25, item 3): diagnostics that isolate one mechanism
//! and do not depend on the values the paper leaves out, each set beside
//! the paper's value. They say whether a statement can be reproduced at all:
//!
//! - the ratio of the pressure-angle p-p to the DTE p-p in Fig. 6 (paper
//!   0.0097° / 41.3107 µm = 2.35e-4 °/µm, at D = 1.1);
//! - friction's leverage: the largest relative change of the DTE p-p, the
//!   DTE-rate p-p and the LDMF that any μ makes at Fig. 5's 8000 rpm, by an
//!   experiment with a constant μ far above the Xu law's (0.3 and 1.0,
//!   against μ = 0); the paper's friction statements ask for tens of per cent;
//! - the DTE rate the static transmission error alone imposes: e(τ) = A_e
//!   sin 2πτ (Eq. 15) gives de/dt p-p = 2 A_e · 2π f_m, against the measured
//!   dq/dt p-p of each model at 8000 rpm.

use anyhow::Result;

use gearsweep::analysis::Summary;
use gearsweep::backend::cpu;
use gearsweep::model::friction::FrictionLaw;
use gearsweep::model::params::mesh_period_s;
use gearsweep::model::{Config, Variant};
use gearsweep::paper::statements::{FIG5_SPEED_RPM, FIG67};

use crate::cli::UsageError;
use crate::commands::out::outln;

/// The paper's Fig. 6 at D = 1.1: α p-p 0.0097°, DTE p-p 41.3107 µm.
const PAPER_FIG6_ALPHA_PP_DEG: f64 = 0.0097;
const PAPER_FIG6_DTE_PP_UM: f64 = 41.3107;

/// The constant friction coefficients of the leverage experiment: 0 (no
/// friction), then far above the Xu law's (capped at 0.15 by default).
pub const LEVERAGE_MU: [f64; 3] = [0.0, 0.3, 1.0];

/// The three numbers a run gives the fingerprints.
#[derive(Clone, Copy, Debug)]
struct Measured {
    dte_pp_um: f64,
    rate_pp_m_per_s: f64,
    ldmf: f64,
    alpha_pp_deg: f64,
}

fn measure(config: &Config) -> Result<Measured> {
    config.validate().map_err(UsageError::from)?;
    let trajectory = cpu::simulate::<f64>(config)?;
    let s: Summary = trajectory.summary(config.run.poincare_tolerance);
    let (lo, hi) = trajectory
        .records
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r.dte_rate_m_per_s), hi.max(r.dte_rate_m_per_s))
        });
    Ok(Measured {
        dte_pp_um: s.dte_pp_um,
        rate_pp_m_per_s: hi - lo,
        ldmf: s.ldmf,
        alpha_pp_deg: s.alpha_pp_deg,
    })
}

/// de/dt p-p of Eq. 15 alone, m/s: 2 A_e · 2π f_m (A_e µm, f_m = 1/T).
pub fn ste_rate_pp_m_per_s(config: &Config) -> f64 {
    2.0 * config.mesh.ste_amplitude_um * 1e-6 * std::f64::consts::TAU / mesh_period_s(config)
}

/// The relative change of `value` from `reference`.
fn change(value: f64, reference: f64) -> f64 {
    (value - reference) / reference
}

/// Runs the fingerprints over `base` (CPU reference, f64), prints them and
/// returns their section of REPRODUCTION.md.
pub(super) fn fingerprints(base: &Config) -> Result<String> {
    outln!("  fingerprints: Fig. 6's α/DTE ratio, friction's leverage, the STE's DTE rate (CPU reference)");
    let mut s = String::from(
        "## Fingerprints\n\nDiagnostics that isolate one mechanism and do not depend on the values the paper leaves out (src/commands/paper/fingerprints.rs; CPU reference, f64; every other value from the configuration of this run).\n\n| fingerprint | paper | ours | what it isolates |\n|---|---|---|---|\n",
    );
    // 1. α / DTE in Fig. 6 at D = 1.1.
    let mut fig6 = base.clone();
    fig6.run.model = Variant::Improved;
    fig6.run.speed_rpm = FIG67.speed_rpm;
    fig6.mesh.backlash_half_um = FIG67.backlash_half_um;
    fig6.load.input_torque_n_m = FIG67.input_torque_n_m;
    fig6.mesh.damping_ratio = FIG67.damping_ratio;
    fig6.surface.ra_1_um = FIG67.fig6_ra_um;
    fig6.surface.ra_2_um = FIG67.fig6_ra_um;
    fig6.surface.dim_1 = FIG67.fig6_dims[0];
    fig6.surface.dim_2 = FIG67.fig6_dims[0];
    let m = measure(&fig6)?;
    let ours = m.alpha_pp_deg / m.dte_pp_um;
    let paper = PAPER_FIG6_ALPHA_PP_DEG / PAPER_FIG6_DTE_PP_UM;
    outln!("    α/DTE p-p (Fig. 6, D = {}): paper {paper:.3e} °/µm, ours {ours:.3e} °/µm ({:.5}° / {:.3} µm)", FIG67.fig6_dims[0], m.alpha_pp_deg, m.dte_pp_um);
    s.push_str(&format!(
        "| α p-p / DTE p-p, Fig. 6 at D = {} | {paper:.3e} °/µm (0.0097° / 41.3107 µm) | {ours:.3e} °/µm ({:.5}° / {:.3} µm; ours / paper = {:.2}) | how far the gear centres move per µm of DTE: set by the translational masses and the bearings against the mesh (not by A_e, the readings or the roughness) |\n",
        FIG67.fig6_dims[0],
        m.alpha_pp_deg,
        m.dte_pp_um,
        ours / paper
    ));
    // 2. Friction's leverage at Fig. 5's speed.
    let mut fig5 = base.clone();
    fig5.run.model = Variant::Improved;
    fig5.run.speed_rpm = FIG5_SPEED_RPM;
    let runs: Vec<(f64, Measured)> = LEVERAGE_MU
        .iter()
        .map(|&mu| {
            let mut c = fig5.clone();
            c.friction.law = FrictionLaw::Constant;
            c.friction.coefficient = mu;
            measure(&c).map(|m| (mu, m))
        })
        .collect::<Result<_>>()?;
    let reference = runs[0].1;
    let largest = |f: fn(&Measured) -> f64| {
        runs[1..]
            .iter()
            .map(|(mu, m)| (*mu, change(f(m), f(&reference))))
            .fold((0.0, 0.0), |best: (f64, f64), (mu, c)| {
                if c.abs() > best.1.abs() {
                    (mu, c)
                } else {
                    best
                }
            })
    };
    let (q_mu, q) = largest(|m| m.dte_pp_um);
    let (v_mu, v) = largest(|m| m.rate_pp_m_per_s);
    let (l_mu, l) = largest(|m| m.ldmf);
    let mus: Vec<String> = LEVERAGE_MU[1..].iter().map(|m| m.to_string()).collect();
    outln!(
        "    friction's leverage at {FIG5_SPEED_RPM} rpm (μ = {} against 0): DTE p-p {:+.3} % (μ {q_mu}), dq/dt p-p {:+.3} % (μ {v_mu}), LDMF {:+.3} % (μ {l_mu})",
        mus.join(", "),
        100.0 * q,
        100.0 * v,
        100.0 * l
    );
    s.push_str(&format!(
        "| friction's leverage: the largest change of DTE p-p, dq/dt p-p and LDMF that a constant μ = {} makes against μ = 0 (improved model, {FIG5_SPEED_RPM} rpm) | \"drops significantly\", \"rose overall\" (statements 18, 22, conclusions 1–3: tens of per cent) | DTE p-p {:+.3} % (μ {q_mu}), dq/dt p-p {:+.3} % (μ {v_mu}), LDMF {:+.3} % (μ {l_mu}) | the most any friction law can do in this model: friction acts across the line of action, its torque on the torsional inertia |\n",
        mus.join(", "),
        100.0 * q,
        100.0 * v,
        100.0 * l
    ));
    // 3. The DTE rate of the STE alone, against each model's.
    let ste = ste_rate_pp_m_per_s(&fig5);
    let mut cells = Vec::new();
    for model in [Variant::Traditional, Variant::Compared, Variant::Improved] {
        let mut c = base.clone();
        c.run.model = model;
        c.run.speed_rpm = FIG5_SPEED_RPM;
        let m = measure(&c)?;
        cells.push(format!(
            "{} {:.4} m/s ({:.1} % of it)",
            model.name(),
            m.rate_pp_m_per_s,
            100.0 * m.rate_pp_m_per_s / ste
        ));
    }
    outln!(
        "    DTE rate of the STE alone at {FIG5_SPEED_RPM} rpm: 2 A_e 2π f_m = {ste:.4} m/s; measured dq/dt p-p: {}",
        cells.join(", ")
    );
    s.push_str(&format!(
        "| the DTE rate the static transmission error alone imposes at {FIG5_SPEED_RPM} rpm: de/dt p-p = 2 A_e · 2π f_m (Eq. 15, A_e = {} µm) | not given (\"the velocity of DTE decreased significantly\" with friction) | {ste:.4} m/s; measured dq/dt p-p: {} | above the torsional mode the bodies barely follow e(t), so dq/dt is set by A_e and the speed, which friction does not touch |\n\n",
        fig5.mesh.ste_amplitude_um,
        cells.join(", ")
    ));
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ste_rate_is_two_a_e_omega_m() {
        // 8000 rpm, 40 teeth: f_m = 5333.3 Hz; 2 · 20 µm · 2π · 5333.3 Hz.
        let mut c = Config::default();
        c.run.speed_rpm = 8000.0;
        let expected = 2.0 * 20e-6 * std::f64::consts::TAU * 8000.0 * 40.0 / 60.0;
        assert!((ste_rate_pp_m_per_s(&c) - expected).abs() < 1e-12);
        assert!((expected - 1.3404).abs() < 1e-4);
    }
}

//! Linear modes of the gear pair about its static equilibrium and the
//! resonance speeds they give (the Campbell diagram): what the mesh
//! excitation can meet before any nonlinearity acts (docs/MODEL.md, "Linear
//! modes").
//!
//! The model is linearised in one contact state at a time: the dead zones of
//! the mesh (Eq. 20) and of the bearings (Eq. 21) are piecewise linear, so
//! inside one state the right-hand side is linear in the state but for the
//! small geometric terms of the dynamic centre distance (Eqs. 7, 8, 18). The
//! Jacobian of `model::rhs::evaluate` with respect to the ten states that
//! carry force (the mean rotation m and its rate are free and left out, as
//! the Lyapunov exponent leaves them out) is taken by central differences at
//! a point inside the state, under the mean excitation: k1 = k_m (Eq. 14
//! without its wave), e = 0 (Eq. 15), no roughness, and no friction (its
//! direction flips at the pitch point inside every mesh period, Eq. 24: it is
//! no constant stiffness or damping). From the Jacobian A (per mesh period):
//! ```text
//! A = [0  I; −M⁻¹K  −M⁻¹C]   (τ units; M = diag(m1, m1, m2, m2, M_r),
//!                              1/M_r = r_b1²/J1 + r_b2²/J2, Eq. 29)
//! undamped modes: M^{-1/2} K M^{-1/2} v = ω² v,  φ = M^{-1/2} v
//! damped:         eigenvalues λ of A, λ / T in 1/s, ζ = −Re λ / |λ|
//! ```
//! The frequencies in Hz do not depend on the speed: A scales with the mesh
//! period T exactly (K with T², C with T), and λ/T undoes it.

use nalgebra::{Complex, DMatrix, DVector, SMatrix};
use serde::Serialize;

use crate::model::params::mesh_period_s;
use crate::model::{evaluate, Config, Excitation, Params, State, Variant};

/// The ten states that carry force: x1, y1, x2, y2, r and their rates (the
/// indices into `model::State`).
pub const FORCED: [usize; 10] = [0, 1, 2, 3, 4, 6, 7, 8, 9, 10];
/// Names of the five displacement coordinates, in [`FORCED`]'s order.
pub const COORDINATES: [&str; 5] = ["x1", "y1", "x2", "y2", "r"];

/// Which contacts are closed in the linearisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactState {
    /// The teeth in drive-side contact and every journal against its race
    /// (|x| > b): the loaded operating state.
    Loaded,
    /// The teeth in contact, the journals inside their clearance (no bearing
    /// stiffness: the gears' translations are held by the mesh alone).
    BearingsFree,
    /// The journals against their races, the teeth apart (|q| < b1): no
    /// mesh stiffness, so r is a free rotation.
    TeethApart,
}

impl ContactState {
    pub const ALL: [ContactState; 3] = [
        ContactState::Loaded,
        ContactState::BearingsFree,
        ContactState::TeethApart,
    ];

    pub fn describe(self) -> &'static str {
        match self {
            ContactState::Loaded => "teeth and bearings in contact",
            ContactState::BearingsFree => "teeth in contact, bearings in their clearance",
            ContactState::TeethApart => "teeth apart, bearings in contact",
        }
    }
}

/// Where a mode's shape lies with respect to the symmetric subspace
/// x2 = −x1, y2 = −y1 (docs/MODEL.md, "Off the symmetric subspace").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Subspace {
    /// x1 + x2 = y1 + y2 = 0: the relative motion the torsion couples to.
    Symmetric,
    /// x1 = x2, y1 = y2, r = 0: both gears moving together.
    CommonMode,
    /// Neither (unequal gears or bearings).
    Mixed,
}

/// One linear mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mode {
    /// Undamped natural frequency, Hz (0 for a rigid-body mode).
    pub frequency_hz: f64,
    /// Damped natural frequency, Hz, and damping ratio ζ, from the
    /// eigenvalue of A nearest the undamped one; None for a rigid mode or
    /// one without an oscillating eigenvalue.
    pub damped_frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
    /// The undamped shape over x1, y1, x2, y2, r (µm), the largest
    /// component +1.
    pub shape: [f64; 5],
    /// The coordinate with the largest share of the mode's kinetic energy.
    pub dominant: &'static str,
    pub subspace: Subspace,
}

/// The modes of one model in one contact state, lowest first.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Modes {
    pub model: Variant,
    pub state: ContactState,
    pub modes: Vec<Mode>,
    /// Largest |K − Kᵀ| over the largest |K|: the dynamic geometry's
    /// geometric stiffness is not symmetric; the undamped modes use the
    /// symmetric part.
    pub stiffness_asymmetry: f64,
}

/// Why a state has no linearisation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    #[error("{state}: {why}")]
    StateAbsent { state: &'static str, why: String },
}

type Matrix10 = SMatrix<f64, 10, 10>;

/// Central-difference step, µm and µm per mesh period: far below the
/// distance from the base point to any switch (≥ 0.1 µm) and far above the
/// rounding of the accelerations.
const STEP: f64 = 1.0e-4;

/// The base point inside `state` (the m and m′ components zero), or why it
/// does not exist.
fn base_point(p: &Params<f64>, state: ContactState) -> Result<State<f64>, ModesError> {
    let b = p.clearance_half_um;
    let b0 = p.backlash_half_um;
    let mut s = State::<f64>::zeros();
    let (teeth, bearings) = match state {
        ContactState::Loaded => (true, true),
        ContactState::BearingsFree => (true, false),
        ContactState::TeethApart => (false, true),
    };
    if bearings {
        // Every journal past its clearance by the same amount, so the
        // centre offsets x2 − x1, y2 − y1 stay zero (the geometry centred).
        let past = b + 1.0_f64.max(0.1 * b);
        (0..4).for_each(|i| s[i] = past);
    } else if b <= 10.0 * STEP {
        return Err(ModesError::StateAbsent {
            state: state.describe(),
            why: format!("the bearing clearance b = {b} µm leaves no room inside it"),
        });
    }
    s[4] = if teeth {
        // The static compression of the mesh, at least 0.1 µm.
        b0 + (p.static_force_n / p.km_n_per_um).max(0.1)
    } else if b0 > 10.0 * STEP {
        0.0
    } else {
        return Err(ModesError::StateAbsent {
            state: state.describe(),
            why: format!("the half backlash b0 = {b0} µm leaves no room for the teeth to part"),
        });
    };
    Ok(s)
}

/// The Jacobian A of the ten forced states (per mesh period) of `p` in
/// `state`, under the mean excitation, friction left out.
pub fn jacobian(p: &Params<f64>, state: ContactState) -> Result<Matrix10, ModesError> {
    let mut p = p.clone();
    if p.variant == Variant::Improved {
        p.variant = Variant::Compared;
    }
    let ex = Excitation {
        tau_c: 0.0,
        heights: (0.0, 0.0),
        ste: (0.0, 0.0),
        stiffness: p.km_n_per_um,
        pairs: 1.0,
    };
    let base = base_point(&p, state)?;
    let mut a = Matrix10::zeros();
    for (j, &column) in FORCED.iter().enumerate() {
        let moved = |d: f64| {
            let mut s = base;
            s[column] += d;
            evaluate(&s, &ex, &p).0
        };
        let (up, down) = (moved(STEP), moved(-STEP));
        for (i, &row) in FORCED.iter().enumerate() {
            a[(i, j)] = (up[row] - down[row]) / (2.0 * STEP);
        }
    }
    Ok(a)
}

/// The diagonal of M⁻¹ in the units of A: µm per mesh period² per N.
fn inverse_masses(p: &Params<f64>) -> [f64; 5] {
    [p.acc_x1, p.acc_x1, p.acc_x2, p.acc_x2, p.acc_u1 + p.acc_u2]
}

/// The linear modes of `config`'s model in `state` (docs/MODEL.md, "Linear
/// modes"); `config` must have passed `Config::validate`.
pub fn linear_modes(config: &Config, state: ContactState) -> Result<Modes, ModesError> {
    let p = Params::<f64>::new(config);
    let a = jacobian(&p, state)?;
    let period_s = mesh_period_s(config);
    let inv_m = inverse_masses(&p);
    // G = M⁻¹K = −A_x and A_v, the accelerations' blocks over the
    // positions and the rates (per mesh period² and per mesh period).
    let g = DMatrix::from_fn(5, 5, |i, j| -a[(5 + i, j)]);
    let damping = DMatrix::from_fn(5, 5, |i, j| a[(5 + i, 5 + j)]);
    // K = M G (N/µm): symmetric but for the dynamic geometry's terms.
    let k = DMatrix::from_fn(5, 5, |i, j| g[(i, j)] / inv_m[i]);
    let stiffness_asymmetry = (&k - k.transpose()).amax() / k.amax().max(f64::MIN_POSITIVE);
    let largest = g.amax();
    let to_hz = |omega_tau: f64| omega_tau / (std::f64::consts::TAU * period_s);
    let mut modes = Vec::new();
    for basis in blocks(&g, &damping) {
        let gb = basis.transpose() * &g * &basis;
        let vb = basis.transpose() * &damping * &basis;
        let damped = oscillating_eigenvalues(&gb, &vb);
        for (omega_squared, v) in real_eigenpairs(&gb) {
            let rigid = omega_squared.abs() <= 1.0e-9 * largest;
            let omega_tau = omega_squared.max(0.0).sqrt();
            let v = &basis * v;
            let phi: [f64; 5] = std::array::from_fn(|i| v[i]);
            let distance = |l: &Complex<f64>| (l.norm() - omega_tau).abs();
            let nearest = damped
                .iter()
                .min_by(|l, m| distance(l).total_cmp(&distance(m)))
                .filter(|_| !rigid);
            modes.push(Mode {
                frequency_hz: if rigid { 0.0 } else { to_hz(omega_tau) },
                damped_frequency_hz: nearest.map(|l| to_hz(l.im)),
                damping_ratio: nearest.map(|l| -l.re / l.norm()),
                shape: normalised(phi),
                dominant: dominant(&phi, &inv_m),
                subspace: subspace(&phi),
            });
        }
    }
    modes.sort_by(|m, n| m.frequency_hz.total_cmp(&n.frequency_hz));
    Ok(Modes {
        model: p.variant,
        state,
        modes,
        stiffness_asymmetry,
    })
}

/// The eigenvalues with positive imaginary part of a block's first-order
/// matrix [0 I; −G_b V_b].
fn oscillating_eigenvalues(gb: &DMatrix<f64>, vb: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = gb.nrows();
    let mut ab = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        ab[(i, n + i)] = 1.0;
        for j in 0..n {
            ab[(n + i, j)] = -gb[(i, j)];
            ab[(n + i, n + j)] = vb[(i, j)];
        }
    }
    eigenvalues(&ab)
        .unwrap_or_default()
        .into_iter()
        .filter(|l| l.im > 0.0)
        .collect()
}

/// The exchange of the gears, (x1, y1, x2, y2, r) → (−x2, −y2, −x1, −y1, r):
/// +1 on the symmetric subspace, −1 on the common mode.
fn exchange() -> DMatrix<f64> {
    let mut s = DMatrix::zeros(5, 5);
    s[(0, 2)] = -1.0;
    s[(1, 3)] = -1.0;
    s[(2, 0)] = -1.0;
    s[(3, 1)] = -1.0;
    s[(4, 4)] = 1.0;
    s
}

/// Orthonormal bases of subspaces that G and the damping leave invariant:
/// where both commute with the exchange of the gears (identical gears and
/// bearings), its two eigenspaces — the symmetric subspace (x1 − x2,
/// y1 − y2, r) and the common mode (x1 + x2, y1 + y2) — so that modes of
/// equal frequency in both (the bearing modes) are not mixed across them;
/// otherwise the whole space.
fn blocks(g: &DMatrix<f64>, damping: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
    let s = exchange();
    // The central differences round at about 1e-10 of the largest entry.
    let commutes =
        |m: &DMatrix<f64>| (&s * m - m * &s).amax() <= 1e-7 * m.amax().max(f64::MIN_POSITIVE);
    if !(commutes(g) && commutes(damping)) {
        return vec![DMatrix::identity(5, 5)];
    }
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let columns = |cs: &[[f64; 5]]| DMatrix::from_fn(5, cs.len(), |i, j| cs[j][i]);
    vec![
        columns(&[
            [h, 0.0, -h, 0.0, 0.0],
            [0.0, h, 0.0, -h, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0],
        ]),
        columns(&[[h, 0.0, h, 0.0, 0.0], [0.0, h, 0.0, h, 0.0]]),
    ]
}

/// The real eigenvalues of `m` with unit eigenvectors, a cluster of k equal
/// ones (to 1e-6 of the largest entry) with k independent vectors: the right
/// singular vectors of m − μI with the k smallest singular values. Complex
/// pairs (a non-conservative coupling strong enough to make them) are left
/// out.
fn real_eigenpairs(m: &DMatrix<f64>) -> Vec<(f64, DVector<f64>)> {
    let n = m.nrows();
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let mut values: Vec<f64> = eigenvalues(m)
        .unwrap_or_default()
        .iter()
        .filter(|l| l.im.abs() <= 1e-9 * scale)
        .map(|l| l.re)
        .collect();
    values.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    let mut i = 0;
    while i < values.len() {
        let mut j = i + 1;
        while j < values.len() && (values[j] - values[i]).abs() <= 1e-6 * scale {
            j += 1;
        }
        let mu = values[i..j].iter().sum::<f64>() / (j - i) as f64;
        let shifted = m - DMatrix::identity(n, n) * mu;
        let svd = shifted.svd(false, true);
        let v_t = svd.v_t.expect("invariant: asked for V");
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
        for &row in order.iter().take(j - i) {
            out.push((mu, v_t.row(row).transpose()));
        }
        i = j;
    }
    out
}

/// `phi` scaled so that its largest component is +1.
fn normalised(phi: [f64; 5]) -> [f64; 5] {
    let top = phi
        .iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(1.0);
    if top == 0.0 {
        phi
    } else {
        phi.map(|v| v / top)
    }
}

/// The coordinate with the largest kinetic-energy share m_i φ_i².
fn dominant(phi: &[f64; 5], inv_m: &[f64; 5]) -> &'static str {
    let energy = |i: usize| phi[i] * phi[i] / inv_m[i];
    let top = (0..5)
        .max_by(|&a, &b| energy(a).total_cmp(&energy(b)))
        .unwrap_or(4);
    COORDINATES[top]
}

fn subspace(phi: &[f64; 5]) -> Subspace {
    let norm = phi.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let tolerance = 1.0e-6 * norm;
    let common = (phi[0] + phi[2]).abs().max((phi[1] + phi[3]).abs());
    let relative = (phi[0] - phi[2])
        .abs()
        .max((phi[1] - phi[3]).abs())
        .max(phi[4].abs());
    if common <= tolerance {
        Subspace::Symmetric
    } else if relative <= tolerance {
        Subspace::CommonMode
    } else {
        Subspace::Mixed
    }
}

/// A speed where an order of the mesh frequency meets a natural frequency.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Resonance {
    /// Index into [`Modes::modes`].
    pub mode: usize,
    pub frequency_hz: f64,
    /// k of k f_m: 1 the primary resonance, 2, 3 … superharmonic, ½ the
    /// principal parametric resonance of the mesh stiffness (f_m = 2 f_n).
    pub order: f64,
    pub speed_rpm: f64,
}

/// The speeds within `speeds` (rpm, inclusive) where order k of the mesh
/// frequency f_m = Z1 n / 60 (Eq. 16) meets a natural frequency f_n:
/// n = 60 f_n / (k Z1); by speed.
pub fn resonances(
    modes: &Modes,
    teeth_1: u32,
    orders: &[f64],
    (low, high): (f64, f64),
) -> Vec<Resonance> {
    let mut out: Vec<Resonance> = modes
        .modes
        .iter()
        .enumerate()
        .filter(|(_, m)| m.frequency_hz > 0.0)
        .flat_map(|(index, m)| {
            orders.iter().map(move |&order| Resonance {
                mode: index,
                frequency_hz: m.frequency_hz,
                order,
                speed_rpm: 60.0 * m.frequency_hz / (order * teeth_1 as f64),
            })
        })
        .filter(|r| r.speed_rpm >= low && r.speed_rpm <= high)
        .collect();
    out.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    out
}

/// The eigenvalues of the square matrix `m`, or None where the QR
/// iteration does not settle. nalgebra's `complex_eigenvalues` iterates
/// without a bound and without exceptional shifts, and cycles for ever on
/// some monodromy matrices (the traditional model's period-1 orbit at
/// 3100 rpm): here it is bounded, and a matrix on which it cycles is tried
/// again under a fixed orthogonal similarity (which leaves the eigenvalues
/// as they are and breaks the cycle).
pub fn eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    use nalgebra::linalg::Schur;
    let n = m.nrows();
    let attempt = |a: DMatrix<f64>| {
        Schur::try_new(a, f64::EPSILON, 10_000)
            .map(|s| s.complex_eigenvalues().iter().copied().collect())
    };
    attempt(m.clone()).or_else(|| {
        let q = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 + if i == j { 5.0 } else { 0.0 }
        })
        .qr()
        .q();
        attempt(q.transpose() * m * &q)
    })
}

/// The modes of one model in every contact state, and its resonance speeds
/// (teeth and bearings in contact): what `gearsweep modes` prints and the
/// Python package returns.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelModes {
    pub model: &'static str,
    pub states: Vec<StateModes>,
    pub resonances: Vec<Resonance>,
}

/// One contact state's modes, or why it has none.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateModes {
    pub state: ContactState,
    pub describe: &'static str,
    pub modes: Option<Modes>,
    pub error: Option<String>,
}

/// [`ModelModes`] of each of `models` over `config` (validated), the
/// resonances of `orders` within `speeds` (rpm).
pub fn report(
    config: &Config,
    models: &[Variant],
    orders: &[f64],
    speeds: (f64, f64),
) -> Vec<ModelModes> {
    models
        .iter()
        .map(|&model| {
            let mut c = config.clone();
            c.run.model = model;
            let states: Vec<StateModes> = ContactState::ALL
                .iter()
                .map(|&state| {
                    let found = linear_modes(&c, state);
                    StateModes {
                        state,
                        describe: state.describe(),
                        error: found.as_ref().err().map(|e| e.to_string()),
                        modes: found.ok(),
                    }
                })
                .collect();
            let resonances = states
                .iter()
                .find(|s| s.state == ContactState::Loaded)
                .and_then(|s| s.modes.as_ref())
                .map_or_else(Vec::new, |m| resonances(m, c.gear.teeth_1, orders, speeds));
            ModelModes {
                model: model.name(),
                states,
                resonances,
            }
        })
        .collect()
}

//! One recorded trajectory in f64 and its summary.

use crate::model::{MeshSnapshot, MeshState, Params, Real, State, STATE_DIM};

/// One recorded step, widened to f64, in output units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Mesh cycle since t = 0 (transient included).
    pub cycle: u64,
    /// Step inside the cycle; 0 is the Poincaré section.
    pub step: u32,
    /// Physical time since t = 0, s.
    pub time_s: f64,
    /// [x1, y1, x2, y2, u1, u2] in µm, then their rates in m/s.
    pub state: [f64; STATE_DIM],
    /// DTE q, µm.
    pub dte_um: f64,
    /// dq/dt, m/s.
    pub dte_rate_m_per_s: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub centre_distance_um: f64,
    pub backlash_half_um: f64,
    pub mesh_force_n: f64,
    pub friction_force_n: f64,
    pub mesh_state: MeshState,
}

impl Record {
    pub fn new<T: Real>(
        cycle: u64,
        step: u32,
        state: &State<T>,
        snapshot: &MeshSnapshot<T>,
        p: &Params<T>,
    ) -> Record {
        let to_m_per_s = p.velocity_to_m_per_s();
        let s: Vec<f64> = state.iter().map(|v| v.to_f64()).collect();
        let [w1, w2] = p.rotation_weights;
        // u1 = m + w1 r, u2 = m − w2 r.
        let values = [
            s[0],
            s[1],
            s[2],
            s[3],
            s[5] + w1 * s[4],
            s[5] - w2 * s[4],
            s[6] * to_m_per_s,
            s[7] * to_m_per_s,
            s[8] * to_m_per_s,
            s[9] * to_m_per_s,
            (s[11] + w1 * s[10]) * to_m_per_s,
            (s[11] - w2 * s[10]) * to_m_per_s,
        ];
        Record {
            cycle,
            step,
            time_s: (cycle as f64 + step as f64 / p.steps_per_cycle as f64) * p.period_s,
            state: values,
            dte_um: snapshot.dte_um.to_f64(),
            dte_rate_m_per_s: snapshot.dte_rate.to_f64() * to_m_per_s,
            alpha_rad: snapshot.geometry.alpha.to_f64(),
            beta_rad: snapshot.geometry.beta.to_f64(),
            centre_distance_um: snapshot.geometry.centre_distance_um.to_f64(),
            backlash_half_um: snapshot.backlash_half_um.to_f64(),
            mesh_force_n: snapshot.mesh_force_n.to_f64(),
            friction_force_n: snapshot.friction.force_n.to_f64(),
            mesh_state: snapshot.state(),
        }
    }
}

/// A recorded trajectory.
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub records: Vec<Record>,
    pub steps_per_cycle: u32,
    /// Static mesh force F_s = T_M / r_b1, N.
    pub static_force_n: f64,
    /// Mesh period, s.
    pub period_s: f64,
}

/// The short summary `simulate` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub samples: usize,
    pub dte_pp_um: f64,
    pub dte_min_um: f64,
    pub dte_max_um: f64,
    pub alpha_pp_deg: f64,
    /// Shares of recorded steps in tooth-surface contact, separation, back contact.
    pub surface_share: f64,
    pub separation_share: f64,
    pub back_share: f64,
    /// LDMF = max F_p / F_s (Eq. 30).
    pub ldmf: f64,
    /// Poincaré points (q µm, q' m/s), one per recorded mesh period.
    pub poincare: Vec<(f64, f64)>,
    /// Distinct Poincaré points under the tolerance, at the set's own
    /// extent ([`attractor_distinct_points`]).
    pub poincare_distinct: usize,
    /// Largest |x1 + x2| and |y1 + y2| over the recorded steps, µm: the
    /// common mode, zero on the symmetric subspace.
    pub common_max_um: [f64; 2],
    /// DTE amplitude spectrum: (f / f_m, µm) up to SPECTRUM_ORDERS.
    pub spectrum: Vec<(f64, f64)>,
}

/// Highest frequency of the DTE spectrum, in mesh orders.
pub const SPECTRUM_ORDERS: f64 = 5.0;

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// Distinct points: two points are one when both coordinates differ by less than
/// `tolerance` times that coordinate's `scale`.
pub fn distinct_points(points: &[(f64, f64)], scale: (f64, f64), tolerance: f64) -> usize {
    distinct_within(
        points,
        (
            tolerance * scale.0.max(f64::MIN_POSITIVE),
            tolerance * scale.1.max(f64::MIN_POSITIVE),
        ),
    )
}

/// Distinct points: two points are one when both coordinates differ by less
/// than that coordinate's tolerance.
fn distinct_within(points: &[(f64, f64)], (tol_q, tol_v): (f64, f64)) -> usize {
    let mut representatives: Vec<(f64, f64)> = Vec::new();
    for &(q, v) in points {
        let known = representatives
            .iter()
            .any(|&(rq, rv)| (q - rq).abs() < tol_q && (v - rv).abs() < tol_v);
        if !known {
            representatives.push((q, v));
        }
    }
    representatives.len()
}

/// The extent of a set of points: the range of each coordinate (0 for an
/// empty set).
pub fn extent(points: &[(f64, f64)]) -> (f64, f64) {
    if points.is_empty() {
        return (0.0, 0.0);
    }
    let (q_lo, q_hi) = range(points.iter().map(|p| p.0));
    let (v_lo, v_hi) = range(points.iter().map(|p| p.1));
    (q_hi - q_lo, v_hi - v_lo)
}

/// Distinct points of an attractor's Poincaré set, measured against the
/// set's own extent (docs/MODEL.md, "Analyses of a sweep"):
///
/// - a set whose extent is below `tolerance` × the trajectory's range
///   `trajectory` in both coordinates is one point (the trajectory's
///   resolution: the old rule's answer for one cluster);
/// - otherwise two points are one when both coordinates differ by less
///   than `tolerance` × the set's own range of that coordinate, and never
///   by less than [`POINCARE_RESOLUTION`] × the trajectory's range (so the
///   rounding of a coordinate the set hardly spreads in does not split it).
///
/// A slowly modulated orbit, whose points lie on a small closed curve, is
/// so no longer counted as the few boxes of `tolerance` × the trajectory's
/// range the curve crosses ("period-9…16"): at its own scale it is a cloud.
pub fn attractor_distinct_points(
    points: &[(f64, f64)],
    trajectory: (f64, f64),
    tolerance: f64,
) -> usize {
    if points.is_empty() {
        return 0;
    }
    let cloud = extent(points);
    if cloud.0 < tolerance * trajectory.0 && cloud.1 < tolerance * trajectory.1 {
        return 1;
    }
    let within = |c: f64, t: f64| (tolerance * c).max(POINCARE_RESOLUTION * t);
    distinct_within(
        points,
        (
            within(cloud.0, trajectory.0).max(f64::MIN_POSITIVE),
            within(cloud.1, trajectory.1).max(f64::MIN_POSITIVE),
        ),
    )
}

/// The finest difference of two Poincaré points that counts, as a fraction
/// of the trajectory's range: about 100 roundings of an f32 state (the GPU
/// kernel's) of the DTE's size (q ≈ 40 µm, range ≈ 30 µm: one rounding is
/// 4e-6 µm, 1.3e-7 of the range).
pub const POINCARE_RESOLUTION: f64 = 1.0e-5;

/// The spread of a Poincaré set: the standard deviation of its q (the first
/// coordinate, µm), over the points as given (1/n); 0 for an empty set.
///
/// ```text
/// spread = sqrt( (1/n) Σ (q_i − q̄)² ),   q̄ = (1/n) Σ q_i
/// ```
pub fn poincare_spread(points: &[(f64, f64)]) -> f64 {
    let n = points.len().max(1) as f64;
    let mean = points.iter().fold(0.0, |sum, p| sum + p.0) / n;
    let squares = points
        .iter()
        .fold(0.0, |sum, p| sum + (p.0 - mean) * (p.0 - mean));
    (squares / n).sqrt()
}

impl Trajectory {
    pub fn poincare(&self) -> Vec<(f64, f64)> {
        self.records
            .iter()
            .filter(|r| r.step == 0)
            .map(|r| (r.dte_um, r.dte_rate_m_per_s))
            .collect()
    }

    pub fn summary(&self, poincare_tolerance: f64) -> Summary {
        let n = self.records.len();
        let (q_lo, q_hi) = range(self.records.iter().map(|r| r.dte_um));
        let (v_lo, v_hi) = range(self.records.iter().map(|r| r.dte_rate_m_per_s));
        let (a_lo, a_hi) = range(self.records.iter().map(|r| r.alpha_rad));
        let count = |s: MeshState| {
            self.records.iter().filter(|r| r.mesh_state == s).count() as f64 / n as f64
        };
        let max_force = range(self.records.iter().map(|r| r.mesh_force_n)).1;
        let poincare = self.poincare();
        let poincare_distinct =
            attractor_distinct_points(&poincare, (q_hi - q_lo, v_hi - v_lo), poincare_tolerance);
        Summary {
            samples: n,
            dte_pp_um: q_hi - q_lo,
            dte_min_um: q_lo,
            dte_max_um: q_hi,
            alpha_pp_deg: (a_hi - a_lo).to_degrees(),
            surface_share: count(MeshState::ToothSurface),
            separation_share: count(MeshState::Separation),
            back_share: count(MeshState::BackSide),
            ldmf: max_force / self.static_force_n,
            poincare,
            poincare_distinct,
            common_max_um: [
                range(self.records.iter().map(|r| (r.state[0] + r.state[2]).abs())).1,
                range(self.records.iter().map(|r| (r.state[1] + r.state[3]).abs())).1,
            ],
            spectrum: super::spectrum::amplitude_spectrum(
                &self.records.iter().map(|r| r.dte_um).collect::<Vec<_>>(),
                self.steps_per_cycle,
                SPECTRUM_ORDERS,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{attractor_distinct_points, distinct_points, poincare_spread};

    /// A slowly modulated orbit: 100 points on a small circle of radius
    /// 0.004 of the trajectory's range, around (10, 1).
    fn modulated() -> Vec<(f64, f64)> {
        (0..100)
            .map(|k| {
                let phase = k as f64 * 0.618_033_988_749_895 * std::f64::consts::TAU;
                (10.0 + 0.004 * phase.cos(), 1.0 + 0.004 * phase.sin())
            })
            .collect()
    }

    #[test]
    fn a_modulated_orbit_is_a_cloud_at_its_own_scale() {
        let points = modulated();
        // At 1e-3 of the trajectory's range (1, 1) the circle crosses a few
        // boxes: the old rule read it as a long period.
        let old = distinct_points(&points, (1.0, 1.0), 1e-3);
        assert!((2..=32).contains(&old), "old rule: {old}");
        // At 1e-3 of the circle's own extent every point is its own.
        assert_eq!(attractor_distinct_points(&points, (1.0, 1.0), 1e-3), 100);
    }

    #[test]
    fn periods_and_jitter_keep_their_count() {
        // Period-1 with jitter below the trajectory's resolution: one point.
        let one: Vec<(f64, f64)> = (0..100)
            .map(|k| (5.0 + 1e-5 * (k % 7) as f64, -2.0 + 1e-5 * (k % 3) as f64))
            .collect();
        assert_eq!(attractor_distinct_points(&one, (30.0, 2.0), 1e-3), 1);
        // Period-3 with the same jitter: three points.
        let three: Vec<(f64, f64)> = (0..99)
            .map(|k| {
                let j = 1e-7 * (k % 5) as f64;
                [(1.0 + j, 0.5), (4.0, 0.1 + j), (2.0 - j, -0.3)][k % 3]
            })
            .collect();
        assert_eq!(attractor_distinct_points(&three, (30.0, 2.0), 1e-3), 3);
        // Period-2 spread along q only: the rounding of q' (4e-6 of the
        // trajectory's q' range, below POINCARE_RESOLUTION) does not split it.
        let two: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                (
                    if k % 2 == 0 { 1.0 } else { 3.0 },
                    0.2 + 1e-6 * (k % 9) as f64,
                )
            })
            .collect();
        assert_eq!(attractor_distinct_points(&two, (30.0, 2.0), 1e-3), 2);
        assert_eq!(attractor_distinct_points(&[], (30.0, 2.0), 1e-3), 0);
    }

    #[test]
    fn poincare_spread_is_the_population_std_of_q() {
        // q = 1, 3: mean 2, deviations ±1; q' does not enter.
        assert_eq!(poincare_spread(&[(1.0, 5.0), (3.0, -7.0)]), 1.0);
        assert_eq!(poincare_spread(&[(4.0, 1.0); 3]), 0.0);
        assert_eq!(poincare_spread(&[]), 0.0);
    }
}

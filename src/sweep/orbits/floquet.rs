//! The Floquet multipliers of a monodromy matrix and what they say
//! (`sweep::orbits`).

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use super::{Matrix10, Vector10};
use crate::analysis::modes::eigenvalues;

/// How an orbit loses (or has lost) its stability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Loss {
    /// A real multiplier beyond +1.
    Fold,
    /// A real multiplier beyond −1.
    PeriodDoubling,
    /// A complex pair outside the unit circle.
    NeimarkSacker,
    /// A real multiplier beyond +1 in the common mode of an orbit on the
    /// symmetric subspace: the subspace is invariant, so the +1 crossing is
    /// a pitchfork that breaks the symmetry, not a fold.
    SymmetryBreaking,
}

impl Loss {
    /// How a loss of stability is named in the printouts and the record's
    /// events: "period doubling (−1)", …; "stability change" for none.
    pub fn describe(loss: Option<Loss>) -> &'static str {
        match loss {
            Some(Loss::Fold) => "fold (+1)",
            Some(Loss::PeriodDoubling) => "period doubling (−1)",
            Some(Loss::NeimarkSacker) => "Neimark–Sacker (complex pair)",
            Some(Loss::SymmetryBreaking) => "symmetry breaking (+1 in the common mode)",
            None => "stability change",
        }
    }
}

/// A Floquet multiplier.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Multiplier {
    pub re: f64,
    pub im: f64,
    pub modulus: f64,
}

impl Multiplier {
    /// Whether it is one of a complex pair: an imaginary part above 1e-5 of
    /// the modulus. The monodromy's central differences round at about
    /// 1e-9, and a real multiplier of a near-degenerate cluster (the
    /// bearing modes come in threes) splits into a pair by more than that:
    /// −1.0000763 ± 1.7e-9 i at the traditional model's period doubling
    /// near 2924 rpm.
    pub fn is_complex(&self) -> bool {
        self.im.abs() > 1e-5 * self.modulus
    }
}

impl From<Complex<f64>> for Multiplier {
    fn from(z: Complex<f64>) -> Multiplier {
        Multiplier {
            re: z.re,
            im: z.im,
            modulus: z.norm(),
        }
    }
}

/// The multipliers of an orbit, largest modulus first, and what they say.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Floquet {
    pub multipliers: Vec<Multiplier>,
    /// With identical gears and bearings and an orbit on the symmetric
    /// subspace the monodromy splits: the multipliers of the relative motion
    /// (x1 − x2, y1 − y2, r and rates) and of the common mode (x1 + x2,
    /// y1 + y2 and rates). None where it does not split.
    pub relative: Option<Vec<Multiplier>>,
    pub common: Option<Vec<Multiplier>>,
    pub stable: bool,
    /// The largest modulus.
    pub largest: f64,
    /// How the largest multiplier leaves the circle, where it does.
    pub loss: Option<Loss>,
}

/// The symmetric-subspace / common-mode basis of the reduced state
/// (positions and rates alike), relative coordinates first.
fn exchange_basis() -> DMatrix<f64> {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let position: [[f64; 5]; 5] = [
        [h, 0.0, -h, 0.0, 0.0],
        [0.0, h, 0.0, -h, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [h, 0.0, h, 0.0, 0.0],
        [0.0, h, 0.0, h, 0.0],
    ];
    // Columns: relative positions (3), relative rates (3), common positions
    // (2), common rates (2).
    let order: [(usize, usize); 10] = [
        (0, 0),
        (1, 0),
        (2, 0),
        (0, 5),
        (1, 5),
        (2, 5),
        (3, 0),
        (4, 0),
        (3, 5),
        (4, 5),
    ];
    DMatrix::from_fn(10, 10, |i, j| {
        let (vector, offset) = order[j];
        if i >= offset && i < offset + 5 {
            position[vector][i - offset]
        } else {
            0.0
        }
    })
}

fn sorted(values: impl IntoIterator<Item = Complex<f64>>) -> Vec<Multiplier> {
    let mut out: Vec<Multiplier> = values.into_iter().map(Multiplier::from).collect();
    out.sort_by(|a, b| b.modulus.total_cmp(&a.modulus).then(b.im.total_cmp(&a.im)));
    out
}

/// The Floquet multipliers of monodromy `jacobian` at section state `x`.
pub fn floquet(jacobian: &Matrix10, x: &Vector10) -> Option<Floquet> {
    let j = DMatrix::from_fn(10, 10, |r, c| jacobian[(r, c)]);
    let multipliers = sorted(eigenvalues(&j)?);
    let b = exchange_basis();
    let t = b.transpose() * &j * &b;
    let coupling = t
        .view((0, 6), (6, 4))
        .amax()
        .max(t.view((6, 0), (4, 6)).amax());
    let on_subspace = (x[0] + x[2]).abs().max((x[1] + x[3]).abs()) <= 1e-9;
    let (relative, common) = if on_subspace && coupling <= 1e-7 * t.amax() {
        (
            eigenvalues(&t.view((0, 0), (6, 6)).into_owned()).map(sorted),
            eigenvalues(&t.view((6, 6), (4, 4)).into_owned()).map(sorted),
        )
    } else {
        (None, None)
    };
    let largest = multipliers.first().map_or(0.0, |m| m.modulus);
    let common_leads = common
        .as_ref()
        .and_then(|c| c.first())
        .is_some_and(|c| c.modulus >= largest * (1.0 - 1e-12));
    let loss = multipliers.first().filter(|m| m.modulus > 1.0).map(|m| {
        if m.is_complex() {
            Loss::NeimarkSacker
        } else if m.re > 0.0 && common_leads {
            Loss::SymmetryBreaking
        } else if m.re > 0.0 {
            Loss::Fold
        } else {
            Loss::PeriodDoubling
        }
    });
    Some(Floquet {
        multipliers,
        relative,
        common,
        stable: largest < 1.0,
        largest,
        loss,
    })
}

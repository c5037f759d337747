//! Per-trajectory analyses (docs/MODEL.md, "Recorded quantities"):
//! meshing-state proportions counted over every recorded step, LDMF (Eq. 30),
//! peak-to-peak of DTE and α, and the Poincaré points once per mesh period with
//! their count of distinct points, and the DTE's frequency spectrum, and the
//! largest Lyapunov exponent.

pub mod classify;
pub mod lyapunov;
pub mod modes;
pub mod spectrum;
pub mod trajectory;

pub use trajectory::{Record, Summary, Trajectory};

//! gearsweep: nonlinear dynamics of a single-stage spur gear pair with fractal
//! (Weierstrass–Mandelbrot) backlash, bearing clearance, dynamic centre distance,
//! time-varying pressure and position angle and tooth friction, after Yu, Wang and
//! Ren, "Chaos analysis of single-stage spur gear system considering backlash
//! fractal". See `docs/MODEL.md` for the model as implemented.
//!
//! Rooms: [`model`] holds every equation, [`integrate`] the fixed-step RK4 and the
//! run loop, [`analysis`] the per-trajectory statistics, [`output`] MCAP and plots.

pub mod analysis;
pub mod backend;
pub mod integrate;
pub mod model;
pub mod output;
pub mod paper;
pub mod sweep;

//! gearsweep: nonlinear dynamics of a single-stage spur gear pair with fractal
//! (Weierstrass–Mandelbrot) backlash, bearing clearance, dynamic centre distance,
//! time-varying pressure and position angle and tooth friction, after Yu, Wang and
//! Ren, "Chaos analysis of single-stage spur gear system considering backlash
//! fractal". See `docs/MODEL.md` for the model as implemented.
//!
//! Rooms (docs/ARCHITECTURE.md: what each may import): [`model`] holds every
//! equation, [`integrate`] the fixed-step RK4 and the run loop, [`analysis`] the
//! per-trajectory statistics, [`sweep`] grids, run plans, member records and the
//! sweep pipeline (a [`sweep::Sweep`] run against a [`sweep::Backend`] into
//! [`sweep::Sink`]s), [`backend`] the CPU reference, the WGSL kernel and the
//! fall-back between them, [`output`] MCAP files, their readers and plots, and [`job`] the whole run of
//! a sweep that every front door (the CLI, Python, `paper`) calls.

pub mod analysis;
pub mod backend;
pub mod integrate;
pub mod job;
pub mod model;
pub mod output;
pub mod paper;
pub mod sweep;

//! Backends that integrate trajectories: `cpu`, the f64 (or f32) reference,
//! `gpu`, the WGSL ensemble kernel, and `fallback`, which opens one of them
//! and moves a sweep to the CPU when the device fails.

pub mod cpu;
pub mod fallback;
pub mod gpu;
pub mod lanes;
pub mod reference_check;

pub use fallback::{open, open_with, BackendKind, FallbackBackend, OpenError, OpenOptions};

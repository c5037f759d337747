//! A run from start to file, once for every front door (docs/ARCHITECTURE.md,
//! "One job"): the command line, the Python package and `paper` build a
//! [`SweepSpec`] from what their user typed and call [`SweepJob::run`] (and
//! `simulate` a [`simulation::SimulationSpec`]), so a
//! fix made for one door is made for all. The job owns what surrounds
//! [`crate::sweep::Sweep::run`]: the run's options checked, the resource
//! estimate, the record's life (created as `.partial`, finished, or removed by
//! its drop when the job fails), the members a resumed file keeps, the CPU
//! reference check, provenance (from the command line its caller passes in:
//! the library reads none), and the records derived from members — the
//! counts, maps, attractors and basins, the points of the plots along one
//! axis — computed by one set of sinks from the file's complete member set,
//! whether the members were just integrated or kept from a resumed file.
//!
//! It prints nothing: what a caller may show arrives as [`JobEvent`]s, and
//! what the run found comes back as a [`SweepReport`].

pub mod machine;
pub mod simulation;
pub mod sweep;

pub use sweep::{JobError, JobEvent, SweepJob, SweepReport, SweepSpec, Written};

//! Command-line arguments (what was typed) turned into a validated [`Config`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

use gearsweep::backend::BackendKind;
use gearsweep::model::{InvalidParameter, ModelError, Variant};
use gearsweep::output::figure::{FigureStyle, Format, Size};
use gearsweep::sweep::SweepOptions;

use crate::commands::limits::LimitFlags;

mod resolve;
pub use resolve::*;

#[derive(Parser, Debug)]
#[command(
    name = "gearsweep",
    version,
    about = "Nonlinear dynamics of a spur gear pair with fractal backlash (Yu, Wang, Ren)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// `--json` and `--quiet` of the commands that have them.
    pub fn output_flags(&self) -> Option<OutputFlags> {
        match &self.command {
            Command::Simulate(args) => Some(args.output),
            Command::Sweep(args) => Some(args.output),
            Command::Bench(args) => Some(args.output),
            Command::Plot(args) => Some(args.output),
            Command::Modes(args) => Some(args.output),
            Command::Orbits(args) => Some(args.output),
            Command::Compare { output, .. } | Command::Inspect { output, .. } => Some(*output),
            _ => None,
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Integrate one trajectory on the CPU reference, print its summary, write MCAP and plots.
    Simulate(SimulateArgs),
    /// Integrate a grid of members (any configuration values as axes, models,
    /// initial states, continuation) on the GPU (WGSL) or the CPU.
    Sweep(Box<SweepArgs>),
    /// Regenerate the paper's Figs. 4–7 and the reproduction report
    Paper(PaperArgs),
    /// Linear modes about the static equilibrium in each contact state, and
    /// the speeds where an order of the mesh frequency meets one (Campbell)
    Modes(crate::commands::modes::ModesArgs),
    /// Periodic orbits by shooting from the attractor at each speed, their
    /// Floquet multipliers, and the speeds where they change stability
    Orbits(Box<crate::commands::orbits::OrbitsArgs>),
    /// Draw the figures of a sweep file again from its records, in any
    /// --format and --size (nothing is integrated)
    Plot(PlotArgs),
    /// Search readings and unreported values for agreement with the paper's
    /// Fig. 4 statements (fit on a declared subset, the rest held out)
    Calibrate(CalibrateArgs),
    /// Join the shards of one sweep (`sweep --shard K/N`) into one file, after
    /// checking that they belong to one sweep, are disjoint and complete
    Merge {
        /// The merged file.
        out: PathBuf,
        /// The shard files, in any order.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        #[command(flatten)]
        limits: LimitFlags,
    },
    /// Compare two sweep files member by member with the check's tolerances
    /// (e.g. a GPU sweep against the same sweep on the CPU backend).
    Compare {
        /// The reference sweep (e.g. --backend cpu).
        reference: PathBuf,
        /// The sweep to judge against it.
        candidate: PathBuf,
        #[command(flatten)]
        output: OutputFlags,
    },
    /// Summarise a gearsweep MCAP file (channels, counts, configuration,
    /// provenance), or report it truncated or corrupt and what of it verified
    /// (exit 1); a file it cannot read (missing, not regular, over 4 GiB) is
    /// refused (exit 2).
    Inspect {
        /// The MCAP file.
        file: PathBuf,
        #[command(flatten)]
        output: OutputFlags,
    },
    /// List the GPU adapters wgpu finds and the limits that matter.
    Devices,
    /// Time one fixed sweep on each available backend (member-steps per second).
    Bench(BenchArgs),
    /// Print the full configuration as TOML: the defaults, or FILE resolved over them.
    Config {
        /// TOML file to resolve over the defaults.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
    },
    /// Print the shell completion script for bash, zsh or fish.
    Completions {
        #[arg(value_enum)]
        shell: ShellArg,
    },
    /// Print the manual page (roff), e.g. `gearsweep man > gearsweep.1`.
    Man,
}

/// A shell of `gearsweep completions`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShellArg {
    Bash,
    Zsh,
    Fish,
}

/// What a command prints: `--json` and `--quiet`.
#[derive(Args, Debug, Clone, Copy)]
pub struct OutputFlags {
    /// Print one JSON document on stdout (schema: docs/OUTPUT.md); the human
    /// text goes to stderr.
    #[arg(long)]
    pub json: bool,
    /// Leave out the human text (errors and warnings still go to stderr).
    #[arg(long)]
    pub quiet: bool,
}

/// Floating-point precision of the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Precision {
    F64,
    F32,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Model variant [default: improved, or the config file's run.model].
    #[arg(long, value_enum)]
    pub model: Option<VariantArg>,
    /// Input speed of gear 1, rpm [default: 8000].
    #[arg(long, value_name = "RPM", allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Roughness Ra of both gears, µm [default: 0.8].
    #[arg(long, value_name = "UM", allow_negative_numbers = true)]
    pub ra: Option<f64>,
    /// Fractal dimension D of both gears, 1 < D < 2 [default: 1.1].
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub dim: Option<f64>,
    /// TOML configuration; every field optional over the defaults (see `gearsweep config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunFlags,
    /// Write the MCAP record of the run here.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Write the figures into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureFlags,
    #[command(flatten)]
    pub output: OutputFlags,
    /// Precision of the reference integration.
    #[arg(long, value_enum, default_value = "f64")]
    pub precision: Precision,
    /// Also estimate the largest Lyapunov exponent over the recorded cycles
    /// (a shadow trajectory, renormalised once per mesh period; f64).
    #[arg(long)]
    pub lyapunov: bool,
    /// Poincaré points of the section figure (`poincare_map`, with
    /// `--plot`): with fewer recorded cycles the run is integrated again
    /// for that many cycles for the figure alone (the record and the
    /// summary keep `--cycles`).
    #[arg(long, value_name = "N", default_value_t = gearsweep::job::simulation::SECTION_POINTS)]
    pub section_points: u32,
    #[command(flatten)]
    pub limits: LimitFlags,
}

/// `--model` of `simulate`: a [`Variant`] as typed (the model knows nothing of clap).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum VariantArg {
    /// Fractal backlash, constant α = α0, β = 0, fixed centre distance.
    Traditional,
    /// Traditional + dynamic centre distance, time-varying α and β (Eqs. 7, 8, 13, 18).
    Compared,
    /// Compared + tooth friction (Eqs. 24–26).
    Improved,
}

impl From<VariantArg> for Variant {
    fn from(arg: VariantArg) -> Variant {
        match arg {
            VariantArg::Traditional => Variant::Traditional,
            VariantArg::Compared => Variant::Compared,
            VariantArg::Improved => Variant::Improved,
        }
    }
}

/// The integration flags `simulate` and `sweep` share.
#[derive(Args, Debug)]
pub struct RunFlags {
    /// Recorded mesh cycles [default: 300].
    #[arg(long, value_name = "N")]
    pub cycles: Option<u32>,
    /// Transient mesh cycles discarded before recording [default: 2000].
    #[arg(long, value_name = "N")]
    pub transient: Option<u32>,
    /// RK4 steps per mesh period, >= 4 [default: 128].
    #[arg(long, value_name = "N")]
    pub steps_per_cycle: Option<u32>,
}

/// Which variants a sweep runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelChoice {
    Traditional,
    Compared,
    Improved,
    /// All three variants.
    All,
}

impl ModelChoice {
    pub fn variants(self) -> Vec<Variant> {
        match self {
            ModelChoice::Traditional => vec![Variant::Traditional],
            ModelChoice::Compared => vec![Variant::Compared],
            ModelChoice::Improved => vec![Variant::Improved],
            ModelChoice::All => vec![Variant::Traditional, Variant::Compared, Variant::Improved],
        }
    }
}

/// Where a sweep runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendChoice {
    /// A GPU adapter (a real one before a software one), else the CPU with a notice.
    Auto,
    /// A GPU adapter or an error.
    Gpu,
    /// The CPU f64 reference on every core.
    Cpu,
}

impl BackendChoice {
    pub fn kind(self) -> BackendKind {
        match self {
            BackendChoice::Auto => BackendKind::Auto,
            BackendChoice::Gpu => BackendKind::Gpu,
            BackendChoice::Cpu => BackendKind::Cpu,
        }
    }
}

/// The GPU kernel's scalar.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PrecisionChoice {
    /// f64 on the data-centre GPUs whose f64 rate is half of f32's (A100,
    /// H100, MI250, …), f32 on every other adapter (`gearsweep devices`).
    Auto,
    /// The f32 kernel (the GPU only; the CPU backend is f64).
    F32,
    /// The f64 kernel: an adapter with SHADER_F64, or the CPU backend.
    F64,
}

impl PrecisionChoice {
    /// The precision asked for (None: the adapter's [`auto_precision`]).
    ///
    /// [`auto_precision`]: gearsweep::backend::gpu::auto_precision
    pub fn asked(self) -> Option<gearsweep::backend::gpu::Precision> {
        match self {
            PrecisionChoice::Auto => None,
            PrecisionChoice::F32 => Some(gearsweep::backend::gpu::Precision::F32),
            PrecisionChoice::F64 => Some(gearsweep::backend::gpu::Precision::F64),
        }
    }
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// TOML configuration; every field optional over the defaults.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Model variant(s).
    #[arg(long, value_enum, default_value = "improved")]
    pub model: ModelChoice,
    /// Speeds, rpm: A:B:STEP (inclusive) or a comma-separated list [default: the config's speed].
    #[arg(long, value_name = "A:B:STEP|LIST", allow_hyphen_values = true)]
    pub speed: Option<String>,
    /// Roughness Ra of both gears, µm: A:B:STEP or a list [default: the config's].
    #[arg(long, value_name = "A:B:STEP|LIST", allow_hyphen_values = true)]
    pub ra: Option<String>,
    /// Fractal dimension D of both gears: A:B:STEP or a list [default: the config's].
    #[arg(long, value_name = "A:B:STEP|LIST", allow_hyphen_values = true)]
    pub dim: Option<String>,
    /// Any configuration value as an axis: KEY=A:B:STEP or KEY=v1,v2,… (words
    /// for enumerated keys), KEY as `gearsweep config` prints it (e.g.
    /// mesh.ste_amplitude_um). Repeatable; after the config file's [sweep] axes.
    #[arg(long = "axis", value_name = "KEY=VALUES", allow_hyphen_values = true)]
    pub axes: Vec<String>,
    /// N initial states per parameter point from a seeded scrambled Sobol set
    /// over the box Δr ∈ ±b0, Δr′ ∈ ±2π b0 per mesh period around the static
    /// equilibrium (docs/MODEL.md); reports attractors and basin fractions.
    #[arg(long, value_name = "N")]
    pub initial: Option<u64>,
    /// Seed of the --initial set.
    #[arg(long, value_name = "SEED")]
    pub initial_seed: Option<u32>,
    /// A regular grid of initial states: offsets of r (µm) and r′ (µm per mesh
    /// period) from the static equilibrium, N and M points, ends included;
    /// draws the basins of attraction.
    #[arg(long, value_name = "R0:R1:N,V0:V1:M", allow_hyphen_values = true)]
    pub initial_grid: Option<String>,
    /// The state coordinates --initial moves (each within its box: ±b0 for r,
    /// ±b for a bearing displacement, 2π times that for a rate) or the two
    /// that --initial-grid spans: among r, r_rate, x1, y1, x2, y2, x1_rate,
    /// y1_rate, x2_rate, y2_rate [default: r,r_rate].
    #[arg(long, value_name = "COORDS")]
    pub initial_over: Option<String>,
    /// Continuation along one axis: each member starts from the final state of
    /// its neighbour before it (up: ascending, down: descending, both).
    #[arg(long, value_name = "up|down|both")]
    pub continuation: Option<String>,
    /// The continuation axis' key [default: the first swept axis].
    #[arg(long, value_name = "KEY")]
    pub continuation_axis: Option<String>,
    /// Backend.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
    /// The GPU kernel's scalar: f64 (an adapter with SHADER_F64; with
    /// --backend auto and none, the CPU), f32, or auto (f64 only on the
    /// data-centre GPUs whose f64 rate is half of f32's).
    #[arg(long, value_enum, default_value = "auto")]
    pub precision: PrecisionChoice,
    /// Members re-run on the CPU f64 reference and compared (0 skips).
    #[arg(long, value_name = "N", default_value_t = 8)]
    pub check: usize,
    /// Write the MCAP record of the sweep here.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// Write the figures into this directory: along one axis the
    /// bifurcation diagrams, meshing-state shares, LDMF, LLE and the spectrum
    /// waterfalls; over two axes a map per metric.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureFlags,
    #[command(flatten)]
    pub output: OutputFlags,
    /// Poincaré points kept per member (the last K).
    #[arg(long, value_name = "K", default_value_t = 100)]
    pub poincare: u32,
    /// Also estimate each member's largest Lyapunov exponent (a shadow
    /// trajectory per member, renormalised once per mesh period).
    #[arg(long)]
    pub lyapunov: bool,
    /// Keep each member's decimated DTE series for its spectrum even when the
    /// grid sweeps more than one axis (1D sweeps always keep it).
    #[arg(long)]
    pub spectrum: bool,
    #[command(flatten)]
    pub run: RunFlags,
    /// Members per chunk at most (the backend's limits apply too).
    #[arg(long, value_name = "N")]
    pub chunk: Option<usize>,
    /// Mesh cycles per GPU dispatch at most (software adapters use fewer).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub dispatch_cycles: u32,
    /// Run only shard K of N (0 <= K < N): the K-th of N contiguous blocks of
    /// the grid, for cluster job arrays; `gearsweep merge` joins the shards.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue the interrupted sweep in FILE (same configuration, axes and
    /// flags): integrate only the members it lacks and complete FILE.
    #[arg(long, value_name = "FILE.mcap")]
    pub resume: Option<PathBuf>,
    #[command(flatten)]
    pub limits: LimitFlags,
}

impl SweepArgs {
    /// What the flags add to the configuration's `[run]` table.
    pub fn options(&self) -> SweepOptions {
        SweepOptions {
            poincare_k: self.poincare,
            dispatch_cycles: self.dispatch_cycles,
            lyapunov: self.lyapunov,
            spectrum: self.spectrum,
            chunk_limit: self.chunk,
        }
    }
}

/// `--shard K/N` as (k, n), 0 <= k < n.
pub fn parse_shard(text: &str) -> Result<(u64, u64), UsageError> {
    let bad = || {
        UsageError::from(InvalidParameter::new(
            "--shard",
            text,
            "K/N with integers 0 <= K < N (e.g. 0/4)",
        ))
    };
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

#[derive(Args, Debug)]
pub struct PaperArgs {
    /// TOML configuration the figures start from [default: the documented
    /// defaults] (e.g. configs/paper-calibrated.toml); Figs. 6–7 set the
    /// paper's b0, T_M, ξ and speed over it.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Which figure: 4, 5, 6, 7 or all (all also writes REPRODUCTION.md).
    #[arg(long, default_value = "all")]
    pub fig: String,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "results/paper")]
    pub out: PathBuf,
    /// Backend of the Fig. 4 sweep (Figs. 5–7 are single runs on the CPU reference).
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
    /// Speed step of the Fig. 4 sweep, rpm (the paper's: 20).
    #[arg(long, value_name = "RPM", default_value_t = 20.0)]
    pub speed_step: f64,
    /// Highest speed of the Fig. 4 sweep, rpm (the paper's: 15000).
    #[arg(long, value_name = "RPM", default_value_t = 15000.0)]
    pub speed_max: f64,
    /// A directory of an earlier `gearsweep paper` run (its numbers.json) to
    /// set beside this one in REPRODUCTION.md: with --config, the defaults'
    /// run (e.g. results/paper), giving both columns.
    #[arg(long, value_name = "DIR")]
    pub baseline: Option<PathBuf>,
    /// A `gearsweep calibrate` results directory whose screening
    /// (DIR/screen), search (DIR/search) and robustness runs
    /// (DIR/robustness-*) REPRODUCTION.md tabulates, each where it is there:
    /// readings × statements, the search's base beside its best, and each
    /// statement over initial states.
    #[arg(long, value_name = "DIR")]
    pub calibration: Option<PathBuf>,
    /// Initial states per speed, off the symmetric subspace (an
    /// Owen-scrambled Sobol set over Δr ∈ ±b0, Δr′ ∈ ±2π b0 per mesh period,
    /// Δx1, Δy1 ∈ ±b), from which --fig all scores every statement again:
    /// Fig. 4 at the same speed step and the single runs of Figs. 5–7;
    /// REPRODUCTION.md counts the starts that reproduce each statement
    /// (the defaults' edition: --fig all without --config and --baseline;
    /// 0: none) [default: 8]
    #[arg(long, value_name = "N")]
    pub starts: Option<u32>,
    /// A FITTED configuration (`gearsweep calibrate`'s best.toml) whose
    /// statements --fig all scores beside the run's (Fig. 4 at the same
    /// speed step, Figs. 5–7), for REPRODUCTION.md's causes: "reproduced
    /// under a labelled fit" (the defaults' edition)
    #[arg(long, value_name = "FILE")]
    pub fitted: Option<PathBuf>,
    #[command(flatten)]
    pub figures: FigureFlags,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// The sweep file (`sweep --out`, finished or interrupted).
    pub file: PathBuf,
    /// Write the figures into this directory (the files `sweep --plot` writes).
    #[arg(long, value_name = "DIR")]
    pub plot: PathBuf,
    #[command(flatten)]
    pub figures: FigureFlags,
    #[command(flatten)]
    pub output: OutputFlags,
}

#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// TOML configuration the candidates start from [default: the defaults].
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// A reading to search: KEY=w1,w2,… of a word key (docs/MODEL.md,
    /// Readings); repeatable [default: bearing.damping_gate=displacement,velocity,always].
    #[arg(long = "readings", value_name = "KEY=WORDS")]
    pub readings: Vec<String>,
    /// A value to search: KEY=LO:HI of a real key; repeatable [default:
    /// mesh.ste_amplitude_um=5:40 and mesh.stiffness_amplitude=0.1:0.4].
    #[arg(long = "values", value_name = "KEY=LO:HI")]
    pub values: Vec<String>,
    /// Speed step of each candidate's Fig. 4 sweep, rpm.
    #[arg(long, value_name = "RPM", default_value_t = 100.0)]
    pub speed_step: f64,
    /// Highest speed of each candidate's Fig. 4 sweep, rpm.
    #[arg(long, value_name = "RPM", default_value_t = 15000.0)]
    pub speed_max: f64,
    /// Nelder–Mead iterations per combination of readings.
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub iterations: u64,
    /// Backend of the sweeps.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
    /// Output directory: evaluations.jsonl, best.toml, CALIBRATION.md.
    #[arg(long, value_name = "DIR", default_value = "results/calibration")]
    pub out: PathBuf,
    /// Continue the search recorded in DIR/evaluations.jsonl: candidates
    /// already scored are not run again.
    #[arg(long)]
    pub resume: bool,
    /// Initial states per speed of each candidate's sweep (an Owen-scrambled
    /// Sobol set over the box of `sweep --initial`): every statement is
    /// scored on each start's sweep and the loss is the mean over the starts.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub initial: u32,
    /// Instead of the search, score the base and then each reading's other
    /// words and each value's range ends alone; writes DIR/SCREENING.md, the
    /// table of readings × statements.
    #[arg(long)]
    pub screen: bool,
    /// Score the base configuration alone (with --initial: how robust each
    /// statement is over initial states); writes DIR/SCREENING.md.
    #[arg(long)]
    pub base_only: bool,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Backends to time.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
    /// Members of the benchmark sweep (speeds spread over 2000–15000 rpm).
    #[arg(long, value_name = "N", default_value_t = 1024)]
    pub members: u32,
    /// Mesh cycles per member (half transient, half recorded).
    #[arg(long, value_name = "N", default_value_t = 40)]
    pub cycles: u32,
    /// Peak f32 rate of the GPU in GFLOP/s, when the tool does not know the adapter.
    #[arg(long, value_name = "GFLOPS")]
    pub peak_gflops: Option<f64>,
    /// The GPU kernel's scalar (as `sweep --precision`).
    #[arg(long, value_enum, default_value = "auto")]
    pub precision: PrecisionChoice,
    /// Also time the analyses: the bare integration (no Poincaré points, no
    /// series, no shadow) against the sweep's analyses (100 Poincaré points,
    /// the decimated DTE series, class and spectrum on the host) and against
    /// those with the Lyapunov shadow.
    #[arg(long)]
    pub analyses: bool,
    #[command(flatten)]
    pub output: OutputFlags,
}

/// The printed width of the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SizeArg {
    /// One journal column, 3.5 in.
    Column,
    /// The full text width, 7 in.
    TwoColumn,
}

/// How the figures of `--plot` are written.
#[derive(Args, Debug)]
pub struct FigureFlags {
    /// File formats of the figures, comma-separated: png (200 dpi), svg, pdf
    /// (vector, the font embedded).
    #[arg(long, value_name = "png,svg,pdf", default_value = "png")]
    pub format: String,
    /// Printed width of the figures (type stays 7–8 pt).
    #[arg(long, value_enum, default_value = "two-column")]
    pub size: SizeArg,
    /// No titles above the figures (as a journal sets them): each figure's
    /// title, with the run's parameters, goes to NAME.caption.txt beside it.
    #[arg(long)]
    pub no_title: bool,
}

impl FigureFlags {
    pub fn style(&self) -> Result<FigureStyle, UsageError> {
        let mut formats = Vec::new();
        for word in self.format.split(',') {
            let format = Format::parse(word).ok_or_else(|| {
                InvalidParameter::new("--format", word, "png, svg or pdf, comma-separated")
            })?;
            if format == Format::Pdf && !cfg!(feature = "pdf") {
                return Err(InvalidParameter::refused(
                    "--format",
                    word,
                    "this build writes no PDF (built without the `pdf` feature): png or svg",
                )
                .into());
            }
            if !formats.contains(&format) {
                formats.push(format);
            }
        }
        let size = match self.size {
            SizeArg::Column => Size::Column,
            SizeArg::TwoColumn => Size::TwoColumn,
        };
        Ok(FigureStyle {
            formats,
            size,
            titles: !self.no_title,
            stop: None,
        })
    }
}

/// Bad input: reported on one line, exit code 2, nothing written.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// A run stopped by Ctrl-C or SIGTERM after saving its work: exit code 130.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

impl From<InvalidParameter> for UsageError {
    fn from(error: InvalidParameter) -> Self {
        UsageError(error.to_string())
    }
}

impl From<ModelError> for UsageError {
    fn from(error: ModelError) -> Self {
        UsageError(error.to_string())
    }
}

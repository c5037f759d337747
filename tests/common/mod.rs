//! Shared helpers of the integration tests: configurations, the `gearsweep`
//! binary and scratch directories, and the GPU (through the binary or as one
//! in-process context). Every test binary that declares `mod common;` compiles
//! all of them and uses some, hence the `dead_code` allowance.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use gearsweep::backend::cpu::{reference_twins, sweep_member};
use gearsweep::backend::gpu::{DeviceOptions, GpuContext, Precision};
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::check::{compare, Tolerances};
use gearsweep::sweep::{
    jobs, keys, Axis, Backend, BackendError, BackendInfo, Grid, MemberJob, MemberRecord, RunPlan,
};

/// The defaults with the given model and speed, validated.
pub fn config(model: Variant, speed_rpm: f64) -> Config {
    let mut config = Config::default();
    config.run.model = model;
    config.run.speed_rpm = speed_rpm;
    config.validate().expect("test configuration is valid");
    config
}

/// `config` started on the symmetric subspace: the default start asymmetry
/// (`[start]`) removed (docs/MODEL.md, "Off the symmetric subspace").
pub fn on_subspace(mut config: Config) -> Config {
    config.start = gearsweep::model::params::StartConfig {
        x1_um: 0.0,
        y1_um: 0.0,
        ..config.start
    };
    config.validate().expect("test configuration is valid");
    config
}

/// Backlash, clearance, stiffness variation, roughness and friction removed:
/// the linear 6-DOF system forced by the static transmission error.
pub fn linear_config(speed_rpm: f64) -> Config {
    let mut config = config(Variant::Traditional, speed_rpm);
    config.mesh.backlash_half_um = 0.0;
    config.bearing.clearance_half_um = 0.0;
    config.mesh.stiffness_amplitude = 0.0;
    config.surface.ra_1_um = 0.0;
    config.surface.ra_2_um = 0.0;
    config.validate().expect("linear configuration is valid");
    config
}

/// Bound on the f32 rounding error of a quantity of size `scale` after `steps`
/// RK4 steps: each step rounds the state to ε32 relative in each of its 4
/// stages; unbiased rounding accumulates like a random walk, σ ≈ 4 √n ε32
/// scale, over horizons in which the dynamics barely expand. Bound: 4σ.
pub fn f32_rounding_bound(steps: u64, scale: f64) -> f64 {
    16.0 * (steps as f64).sqrt() * f32::EPSILON as f64 * scale
}

/// The `gearsweep` binary of this build, with a runtime directory for the
/// Vulkan loader (the caller's XDG_RUNTIME_DIR, else the temporary directory)
/// so that a GPU path does not fail or complain for the want of one.
pub fn gearsweep_command() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_gearsweep"));
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        command.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    command
}

/// Runs the binary with `args` to completion.
pub fn gearsweep(args: &[&str]) -> Output {
    gearsweep_command()
        .args(args)
        .output()
        .expect("the binary runs")
}

/// What a run printed, stdout then stderr: for assertion messages and for
/// searching a notice that may go to either.
pub fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// An empty directory of its own for test `name` of this test binary and
/// process, under the temporary directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "gearsweep-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Without an adapter a GPU test prints a notice and passes, unless
/// GEARSWEEP_REQUIRE_GPU is set, under which it fails.
fn skip_without_gpu(found: bool, what: &str) -> bool {
    if !found {
        assert!(
            std::env::var("GEARSWEEP_REQUIRE_GPU").is_err(),
            "GEARSWEEP_REQUIRE_GPU is set but {what} (install mesa-vulkan-drivers libvulkan1)"
        );
        eprintln!("skipped: {what} (install mesa-vulkan-drivers libvulkan1 for lavapipe)");
    }
    found
}

/// Whether the binary finds a GPU adapter (`gearsweep devices`).
pub fn gpu_available() -> bool {
    let out = gearsweep(&["devices"]);
    let found =
        out.status.success() && !String::from_utf8_lossy(&out.stdout).contains("no GPU adapter");
    skip_without_gpu(found, "the binary finds no GPU adapter")
}

/// The process's one GPU context with the f32 kernel (whatever `auto` would
/// pick on the adapter), opened on first use; None without an adapter.
pub fn gpu_context() -> Option<&'static GpuContext> {
    static CONTEXT: OnceLock<Option<GpuContext>> = OnceLock::new();
    let context = CONTEXT
        .get_or_init(|| {
            GpuContext::with_options(&DeviceOptions {
                precision: Some(Precision::F32),
                ..DeviceOptions::default()
            })
            .expect("an adapter that wgpu finds must open")
        })
        .as_ref();
    skip_without_gpu(context.is_some(), "wgpu finds no GPU adapter");
    context
}

/// The process's one GPU context with the f64 kernel, opened on first use;
/// None without an adapter that has SHADER_F64 (lavapipe has it).
pub fn gpu_context_f64() -> Option<&'static GpuContext> {
    static CONTEXT: OnceLock<Option<GpuContext>> = OnceLock::new();
    let context = CONTEXT
        .get_or_init(|| {
            let options = DeviceOptions {
                precision: Some(Precision::F64),
                ..DeviceOptions::default()
            };
            let f64_adapter = gearsweep::backend::gpu::list_adapters(&options)
                .first()
                .is_some_and(|a| a.shader_f64);
            f64_adapter.then(|| {
                GpuContext::with_options(&options)
                    .expect("an adapter with SHADER_F64 must open the f64 kernel")
                    .expect("the adapter is there")
            })
        })
        .as_ref();
    skip_without_gpu(context.is_some(), "wgpu finds no adapter with SHADER_F64");
    context
}

/// The GPU as a sweep backend over the shared context.
pub struct SharedGpu(pub &'static GpuContext);

impl Backend for SharedGpu {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "gpu".into(),
            adapter: self.0.summary.name.clone(),
            precision: "f32".into(),
        }
    }

    fn max_chunk_members(&self, plan: &RunPlan) -> usize {
        self.0.max_chunk_members(plan)
    }

    fn integrate(
        &mut self,
        jobs: &[MemberJob],
        plan: &RunPlan,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<MemberRecord>, BackendError> {
        self.0.integrate(jobs, plan, progress)
    }
}

/// Every `/sweep/member` and `/sweep/poincare` message's bytes by (topic, index).
pub fn member_messages(path: &Path) -> std::collections::BTreeMap<(String, u64), Vec<u8>> {
    use gearsweep::output::schema::{MemberPoincare, MemberSummary};
    use prost::Message;
    let bytes = std::fs::read(path).expect("file");
    let mut out = std::collections::BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let message = message.expect("readable");
        let index = match message.channel.topic.as_str() {
            "/sweep/member" => {
                MemberSummary::decode(&message.data[..])
                    .expect("decodes")
                    .index
            }
            "/sweep/poincare" => {
                MemberPoincare::decode(&message.data[..])
                    .expect("decodes")
                    .index
            }
            _ => continue,
        };
        out.insert(
            (message.channel.topic.clone(), index),
            message.data.to_vec(),
        );
    }
    out
}

/// The members whose chunks `partial` holds whole (what `--resume` keeps of
/// the `.partial` of a killed run); 0 when it is missing or unreadable.
pub fn recoverable_members(partial: &Path) -> usize {
    let bytes = std::fs::read(partial).unwrap_or_default();
    gearsweep::output::sweep_file::recovered_parts_of(&bytes, partial)
        .map_or(0, |parts| parts.members.len())
}

/// Starts `gearsweep args` and SIGKILLs it as soon as `partial` holds a whole
/// member; returns how many it held then. Panics if the run ends first.
pub fn kill_once_a_member_is_written(args: &[&str], partial: &Path) -> usize {
    let mut child = gearsweep_command()
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("starts");
    let started = std::time::Instant::now();
    loop {
        let kept = recoverable_members(partial);
        if kept > 0 {
            child.kill().expect("SIGKILL");
            child.wait().expect("ends");
            return kept;
        }
        assert!(
            child.try_wait().expect("wait").is_none(),
            "the run ended before {} held a member",
            partial.display()
        );
        assert!(
            started.elapsed() < std::time::Duration::from_secs(300),
            "no member written"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Every `/sweep/member` summary of a sweep file, in file order.
pub fn member_summaries(path: &Path) -> Vec<gearsweep::output::schema::MemberSummary> {
    use prost::Message;
    let bytes = std::fs::read(path).expect("file");
    mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|m| m.expect("readable"))
        .filter(|m| m.channel.topic == "/sweep/member")
        .map(|m| gearsweep::output::schema::MemberSummary::decode(&m.data[..]).expect("decodes"))
        .collect()
}

/// The `sweep` (or other) metadata record `name` of a finished file.
pub fn metadata(path: &Path, name: &str) -> std::collections::BTreeMap<String, String> {
    let bytes = std::fs::read(path).expect("file");
    mcap::read::LinearReader::new(&bytes)
        .expect("an MCAP file")
        .filter_map(|record| match record.expect("readable") {
            mcap::records::Record::Metadata(m) if m.name == name => Some(m.metadata),
            _ => None,
        })
        .last()
        .unwrap_or_else(|| panic!("no {name} metadata in {}", path.display()))
}

/// Members of every model in periodic and in chaotic regimes (defaults, Ra
/// 0.8 µm, D 1.1): what a backend's check against the reference must cover.
pub fn regime_members(base: &Config) -> Vec<MemberJob> {
    let members = [
        (Variant::Improved, 8000.0),
        (Variant::Traditional, 8000.0),
        (Variant::Compared, 12000.0),
        (Variant::Improved, 2120.0),
        (Variant::Traditional, 2160.0),
    ];
    members
        .iter()
        .map(|&(model, speed)| {
            let grid = Grid::new(
                vec![model],
                vec![
                    Axis::numbers(keys::SPEED, vec![speed]),
                    Axis::numbers(&keys::RA, vec![0.8]),
                    Axis::numbers(&keys::DIM, vec![1.1]),
                ],
                base,
            )
            .expect("grid");
            jobs(&grid, base, 0..1).remove(0)
        })
        .collect()
}

/// Asserts that every record of `js` (a backend's) passes the sweep's check
/// against the f64 reference and its twins, and that the members covered at
/// least two periodic and one chaotic regime.
pub fn assert_passes_the_check(
    js: &[MemberJob],
    records: &[MemberRecord],
    plan: &RunPlan,
    base: &Config,
) {
    let tol = Tolerances::new(
        plan.steps_per_cycle,
        plan.recorded_cycles,
        plan.poincare_k,
        base.run.poincare_tolerance,
    );
    let (mut periodic, mut chaotic) = (0, 0);
    for (job, record) in js.iter().zip(records) {
        let reference = sweep_member::<f64>(job, plan);
        let twins = reference_twins(job, plan, &tol.perturbations_um);
        let check = compare(record, &reference, &twins, &tol);
        eprintln!("{:?} {} rpm: {check:?}", job.spec.model, job.spec.speed_rpm);
        assert!(
            check.passed,
            "{:?} {} rpm outside the stated tolerances: {check:?}",
            job.spec.model, job.spec.speed_rpm
        );
        if check.periodic {
            periodic += 1;
        } else {
            chaotic += 1;
        }
    }
    assert!(
        periodic >= 2 && chaotic >= 1,
        "the members must cover both regimes: {periodic} periodic, {chaotic} chaotic"
    );
}

/// Every reading of the ambiguous equations (docs/MODEL.md, "Readings") and
/// both stiffness waves as word axes, over the three models and `speeds_rpm`:
/// a grid of every combination.
pub fn every_reading_jobs(base: &Config, speeds_rpm: &[f64]) -> Vec<MemberJob> {
    let axes = [
        "bearing.damping_gate=displacement,velocity,always",
        "friction.gate=literal,contact",
        "mesh.dte_rate=without_gamma_rate,with_gamma_rate",
        "gear.centre_distance_frame=single,printed",
        "mesh.stiffness_wave=rectangular,harmonic",
        "surface.wm_scaling=mean_deviation,unnormalised",
    ];
    let grid = Grid::new(
        vec![Variant::Traditional, Variant::Compared, Variant::Improved],
        std::iter::once(Axis::numbers(keys::SPEED, speeds_rpm.to_vec()))
            .chain(
                axes.iter()
                    .map(|a| Axis::parse_assignment(a).expect("axis")),
            )
            .collect(),
        base,
    )
    .expect("grid");
    jobs(&grid, base, 0..grid.len())
}

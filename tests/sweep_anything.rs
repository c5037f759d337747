//! "Sweep anything": every configuration key as an axis (`--axis`, the
//! `[sweep]` table), initial-state ensembles grouped into attractors, and
//! continuation from the neighbour's final state; the CPU check of each mode.

mod common;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::model::{Config, Variant};
use gearsweep::output::sweep_file::read_sweep_records;
use gearsweep::sweep::attractors::AttractorSink;
use gearsweep::sweep::keys::{self, Setter, KEYS};
use gearsweep::sweep::pipeline::Collected;
use gearsweep::sweep::starts::{carried, Coordinate, Start, Starts, DEFAULT_OVER};
use gearsweep::sweep::study::GridRequest;
use gearsweep::sweep::{Axis, Backend, Branches, Grid, Outcome, Sweep, SweepOptions};

use common::{gearsweep, gpu_available, scratch, text};

/// A short plan: what these tests need is the wiring, not converged orbits.
fn short(mut config: Config) -> Config {
    config.run.transient_cycles = 60;
    config.run.recorded_cycles = 20;
    config.run.steps_per_cycle = 64;
    config
}

/// `section.key` of every leaf `gearsweep config` prints.
fn printed_keys() -> Vec<String> {
    let table: toml::Table = Config::default().to_toml().parse().expect("toml");
    let mut out = Vec::new();
    for (section, value) in &table {
        for key in value.as_table().expect("sections").keys() {
            out.push(format!("{section}.{key}"));
        }
    }
    out
}

#[test]
fn every_printed_key_is_sweepable_or_refused_with_its_reason() {
    let printed = printed_keys();
    assert!(printed.len() > 40, "{printed:?}");
    for name in &printed {
        match keys::key(name) {
            Ok(key) => assert_eq!(key.name, name),
            Err(why) => assert!(
                why.contains("cannot be swept") && why.contains(name.as_str()),
                "{name}: {why}"
            ),
        }
    }
    // Every sweepable key but the two-gear shorthands is a printed key.
    for key in KEYS {
        assert!(
            printed.iter().any(|p| p == key.name),
            "{} is not printed",
            key.name
        );
    }
    assert!(keys::key("nope.key").unwrap_err().contains("unknown key"));
}

#[test]
fn each_key_sets_the_field_its_toml_name_names() {
    let base = Config::default();
    let table: toml::Table = base.to_toml().parse().expect("toml");
    for key in KEYS {
        let (section, field) = key.name.split_once('.').expect("section.key");
        let printed = &table[section][field];
        let mut by_key = base.clone();
        let mut edited = table.clone();
        let new_value = match key.setter {
            Setter::Real(set) => {
                let v = printed.as_float().expect("a float") * 1.01 + 0.001;
                set(&mut by_key, v);
                toml::Value::Float(v)
            }
            Setter::Count(set) => {
                let v = printed.as_integer().expect("an integer") + 1;
                set(&mut by_key, v as u32);
                toml::Value::Integer(v)
            }
            Setter::Word(set) => {
                // A switch flips; an enumeration takes its other word.
                let other_word = |w: &str| match w {
                    "rectangular" => "harmonic",
                    "roll" => "time",
                    "xu2007" => "constant",
                    "equal" => "full",
                    "single" => "printed",
                    "without_gamma_rate" => "with_gamma_rate",
                    "displacement" => "velocity",
                    "literal" => "contact",
                    "mean_deviation" => "unnormalised",
                    w => panic!("no other word for {w} in this test"),
                };
                let word = match printed {
                    toml::Value::Boolean(b) => (!b).to_string(),
                    other => other_word(other.as_str().expect("a word")).to_string(),
                };
                set(&mut by_key, &word).expect("a valid word");
                match printed {
                    toml::Value::Boolean(b) => toml::Value::Boolean(!b),
                    _ => toml::Value::String(word),
                }
            }
        };
        edited[section]
            .as_table_mut()
            .expect("section")
            .insert(field.to_string(), new_value);
        let by_toml = Config::from_toml(&toml::to_string(&edited).expect("toml")).expect("config");
        assert_eq!(by_key, by_toml, "{}", key.name);
        assert_ne!(by_key, base, "{} changed nothing", key.name);
    }
}

#[test]
fn a_grid_of_any_keys_sets_them_per_member_last_axis_fastest() {
    let base = short(Config::default());
    let grid = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::parse_assignment("mesh.ste_amplitude_um=10:20:10").expect("axis"),
            Axis::parse_assignment("mesh.stiffness_wave=rectangular,harmonic").expect("axis"),
            Axis::parse_assignment("gear.teeth_2=40,41,42").expect("axis"),
        ],
        &base,
    )
    .expect("grid");
    assert_eq!(grid.len(), 12);
    let job = grid.job(&base, 7); // positions (1, 0, 1)
    assert_eq!(job.config.mesh.ste_amplitude_um, 20.0);
    assert_eq!(
        job.config.mesh.stiffness_wave,
        gearsweep::model::stiffness::StiffnessWave::Rectangular
    );
    assert_eq!(job.config.gear.teeth_2, 41);
    assert_eq!(job.spec.coords[..3], [20.0, 0.0, 41.0]);
    let job = grid.job(&base, 4); // positions (0, 1, 1)
    assert_eq!(
        job.config.mesh.stiffness_wave,
        gearsweep::model::stiffness::StiffnessWave::Harmonic
    );
    // The file's description reads back to the same grid.
    let again = Grid::from_description(grid.models.clone(), &grid.describe(), &base).expect("grid");
    assert_eq!(again, grid);
}

#[test]
fn bad_axes_are_refused_before_work_naming_key_value_and_reason() {
    let dir = scratch("bad-axes");
    let out = dir.join("never.mcap");
    let cases: [(&str, &str); 6] = [
        ("mesh.damping_ratio=-1:1:1", "mesh.damping_ratio"),
        ("run.recorded_cycles=10,20", "cannot be swept"),
        ("nope.key=1", "unknown key"),
        ("gear.teeth_1=40.5", "whole numbers"),
        ("mesh.stiffness_wave=square", "square"),
        ("mesh.ste_amplitude_um", "KEY=A:B:STEP"),
    ];
    for (axis, expected) in cases {
        let output = gearsweep(&[
            "sweep",
            "--backend",
            "cpu",
            "--axis",
            axis,
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        assert_eq!(output.status.code(), Some(2), "{axis}: {}", text(&output));
        assert!(
            text(&output).contains(expected),
            "{axis}: {}",
            text(&output)
        );
        assert!(!out.exists() && !dir.join("never.mcap.partial").exists());
    }
    // A key swept twice, and a combination the contact ratio refuses.
    let twice = gearsweep(&[
        "sweep",
        "--speed",
        "3000,4000",
        "--axis",
        "run.speed_rpm=5000",
    ]);
    assert_eq!(twice.status.code(), Some(2), "{}", text(&twice));
}

#[test]
fn a_sweep_table_is_the_same_study_as_the_flags() {
    let dir = scratch("sweep-table");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "[run]\ntransient_cycles = 40\nrecorded_cycles = 10\nsteps_per_cycle = 64\n\n[sweep]\naxes = [\"run.speed_rpm=3000,5000\", \"load.input_torque_n_m=20,40\"]\n",
    )
    .expect("write");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let by_file = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--config",
        study.to_str().expect("utf-8"),
        "--out",
        a.to_str().expect("utf-8"),
    ]);
    assert!(by_file.status.success(), "{}", text(&by_file));
    let by_flags = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--transient",
        "40",
        "--cycles",
        "10",
        "--steps-per-cycle",
        "64",
        "--speed",
        "3000,5000",
        "--axis",
        "load.input_torque_n_m=20,40",
        "--out",
        b.to_str().expect("utf-8"),
    ]);
    assert!(by_flags.status.success(), "{}", text(&by_flags));
    let (ra, _) = read_sweep_records(&a).expect("a");
    let (rb, _) = read_sweep_records(&b).expect("b");
    assert_eq!(ra.len(), 4);
    assert_eq!(ra, rb);
    assert_eq!(ra[1].spec.coords[..2], [3000.0, 40.0]);
}

#[test]
fn sampled_starts_are_seeded_reproducible_and_fill_their_box() {
    let config = Config::default();
    let b0 = config.mesh.backlash_half_um;
    let starts = Starts::sampled(256, 7).expect("starts");
    let offsets: Vec<(f64, f64)> = (0..256)
        .map(|i| starts.start(i, &config).offset().expect("an offset"))
        .collect();
    let again: Vec<(f64, f64)> = (0..256)
        .map(|i| starts.start(i, &config).offset().expect("an offset"))
        .collect();
    assert_eq!(offsets, again);
    let other = Starts::sampled(256, 8).expect("starts");
    assert_ne!(other.start(0, &config), starts.start(0, &config));
    let tau = std::f64::consts::TAU;
    assert!(offsets
        .iter()
        .all(|&(r, v)| r.abs() <= b0 && v.abs() <= tau * b0));
    // Every quarter of the box in each coordinate holds starts.
    for q in 0..4 {
        let lo = -1.0 + 0.5 * q as f64;
        assert!(offsets
            .iter()
            .any(|&(r, _)| r / b0 >= lo && r / b0 < lo + 0.5));
        assert!(offsets
            .iter()
            .any(|&(_, v)| v / (tau * b0) >= lo && v / (tau * b0) < lo + 0.5));
    }
    assert!(Starts::sampled(0, 1).is_err() && Starts::sampled(70_000, 1).is_err());
    let grid = Starts::regular("-10:10:3,0:5:2").expect("a grid");
    assert_eq!(grid.len(), 6);
    assert_eq!(grid.start(3, &config).offset(), Some((0.0, 5.0)));
    assert!(Starts::regular("10:-10:3,0:5:2").is_err());
}

/// `--initial-over` moves the coordinates it names, each within its box (±b
/// for a bearing displacement, ±2π b for its rate), and nothing else; the
/// record's description names them and reads back; the default (r, r′)
/// keeps the description and the offsets of before.
#[test]
fn initial_over_moves_the_named_coordinates_within_their_boxes() {
    let config = Config::default();
    let (b, tau) = (config.bearing.clearance_half_um, std::f64::consts::TAU);
    let over = Coordinate::parse_list("y1,y2,x1_rate").expect("a list");
    let starts = Starts::sampled_over(128, 3, &over).expect("starts");
    let mut common = 0.0f64;
    for i in 0..128 {
        let start = starts.start(i, &config);
        let o = start.offsets().expect("offsets");
        assert!(
            o[1].abs() <= b && o[3].abs() <= b && o[6].abs() <= tau * b,
            "{o:?}"
        );
        for (j, d) in o.iter().enumerate() {
            if ![1, 3, 6].contains(&j) {
                assert_eq!(*d, 0.0, "start {i} moved component {j}");
            }
        }
        assert!(start.moves_more_than_r());
        common = common.max((o[1] + o[3]).abs());
    }
    assert!(
        common > b,
        "the starts leave the subspace: largest y1 + y2 offset {common}"
    );
    assert_eq!(starts.describe(), "sobol:128:3@y1,y2,x1_rate");
    assert_eq!(
        Starts::parse_description(&starts.describe()).expect("parses"),
        starts
    );
    let default = Starts::sampled(4, 1).expect("starts");
    assert_eq!(default.describe(), "sobol:4:1");
    assert!(!default.start(0, &config).moves_more_than_r());
    let grid =
        Starts::regular_over("-5:5:3,0:1:2", [Coordinate::Y1, Coordinate::Y2]).expect("a grid");
    let o = grid.start(5, &config).offsets().expect("offsets");
    assert_eq!((o[1], o[3], o[4]), (5.0, 1.0, 0.0));
    assert_eq!(
        Starts::parse_description(&grid.describe()).expect("parses"),
        grid
    );
    for bad in ["y1,y1", "m", "", "r,,x1"] {
        assert!(Coordinate::parse_list(bad).is_err(), "{bad:?} accepted");
    }
}

/// Runs `grid` on the CPU into the attractor sink and the collected records.
fn run_cpu(grid: Grid, base: Config) -> (Sweep, Collected, AttractorSink) {
    let sweep = Sweep::new(grid, base, &SweepOptions::default()).expect("sweep");
    let mut collected = Collected::default();
    let mut attractors = AttractorSink::new(&sweep.grid);
    let outcome = sweep
        .run(
            &mut CpuBackend,
            &mut [&mut collected, &mut attractors],
            &|_| {},
        )
        .expect("run");
    assert_eq!(outcome, Outcome::Complete);
    (sweep, collected, attractors)
}

#[test]
fn identical_starts_reach_one_attractor_and_fractions_add_up() {
    let base = short(Config::default());
    // Two starts at the equilibrium and one far from it, at two speeds.
    let starts = Starts::Regular {
        first: vec![0.0, 0.0, -20.0],
        second: vec![0.0],
        over: DEFAULT_OVER,
    };
    let grid = Grid::with_starts(
        vec![Variant::Traditional],
        vec![Axis::numbers(keys::SPEED, vec![3000.0, 9000.0])],
        Branches::One,
        starts,
        &base,
    )
    .expect("grid");
    let (_, collected, sink) = run_cpu(grid, base);
    assert_eq!(collected.0.len(), 6);
    let points: Vec<_> = sink.into_points();
    assert_eq!(points.len(), 2);
    for p in &points {
        assert_eq!(p.starts, 3);
        let total: u32 = p.attractors.iter().map(|a| a.starts).sum();
        assert_eq!(total, 3);
        assert_eq!(
            p.basin[0], p.basin[1],
            "identical starts, different attractors"
        );
        assert!(p.basin.iter().all(|&b| (b as usize) < p.attractors.len()));
        let fractions: f64 = (0..p.attractors.len()).map(|a| p.fraction(a)).sum();
        assert!((fractions - 1.0).abs() < 1e-12);
    }
}

#[test]
fn continuation_starts_each_member_from_its_neighbours_final_state() {
    let base = short(Config::default());
    let mut request = GridRequest {
        models: vec![Variant::Improved],
        axes: vec![Axis::numbers(keys::SPEED, vec![3000.0, 3400.0, 3800.0])],
        continuation: Some("both".to_string()),
        ..GridRequest::default()
    };
    let grid = request.build(&base).expect("grid");
    assert_eq!(grid.len(), 6);
    let (sweep, collected, _) = run_cpu(grid, base.clone());
    let by_index = |i: u64| {
        collected
            .0
            .iter()
            .find(|m| m.record.spec.index == i)
            .map(|m| &m.record)
            .expect("every member arrived")
    };
    let g = &sweep.grid;
    for index in 0..g.len() {
        let record = by_index(index);
        let job = g.job(&base, index);
        match g.continued_from(0, index) {
            None => assert_eq!(record.start, Start::Equilibrium, "member {index}"),
            Some(from) => {
                let neighbour = by_index(from);
                let expected = carried(
                    neighbour.final_state.expect("a final state"),
                    &g.job(&base, from).config,
                    &job.config,
                );
                assert_eq!(record.start, expected, "member {index} from {from}");
                // The rates are rescaled by the mesh periods (3000 → 3400 rpm
                // shortens the period by 3000/3400).
                let (Start::State(s), Some(f)) = (record.start, neighbour.final_state) else {
                    panic!("a whole state")
                };
                let ratio = neighbour.spec.speed_rpm / record.spec.speed_rpm;
                assert!((s[10] - f[10] * ratio).abs() <= 1e-12 * f[10].abs().max(1.0));
                assert_eq!(s[4], f[4]);
            }
        }
        // The record is what the CPU backend gives from that start, run
        // alone: its lanes do not depend on each other. (It is the reference's
        // record from that start bit for bit where no friction enters, within
        // the rounding of the lanes' exp and ln otherwise: tests/cpu_lanes.rs.)
        let mut again = job.clone();
        again.start = record.start;
        let alone = CpuBackend
            .integrate(std::slice::from_ref(&again), &sweep.plan, &|_| {})
            .expect("integrates");
        assert_eq!(&alone[0], record, "member {index}");
    }
    // The up branch climbs: its member at 3400 continues 3000; the down
    // branch descends: its member at 3400 continues 3800.
    let up_3400 = (0..g.len())
        .find(|&i| g.member(i).branch == 0 && g.member(i).speed_rpm == 3400.0)
        .expect("up at 3400");
    let down_3400 = (0..g.len())
        .find(|&i| g.member(i).branch == 1 && g.member(i).speed_rpm == 3400.0)
        .expect("down at 3400");
    assert_eq!(
        g.member(g.continued_from(0, up_3400).expect("up"))
            .speed_rpm,
        3000.0
    );
    assert_eq!(
        g.member(g.continued_from(0, down_3400).expect("down"))
            .speed_rpm,
        3800.0
    );
    request.continuation = Some("sideways".to_string());
    assert!(request.build(&base).is_err());
}

#[test]
fn the_gpu_check_covers_ensembles_and_continuation_from_the_same_starts() {
    if !gpu_available() {
        return;
    }
    for mode in [
        vec!["--initial", "4"],
        vec!["--initial-grid", "-10:10:2,-20:20:2"],
        vec!["--continuation", "up"],
    ] {
        let mut args = vec![
            "sweep",
            "--backend",
            "gpu",
            "--model",
            "improved",
            "--speed",
            "6000,7000",
            "--transient",
            "200",
            "--cycles",
            "40",
            "--check",
            "8",
        ];
        args.extend(&mode);
        let output = gearsweep(&args);
        let out = text(&output);
        assert!(output.status.success(), "{mode:?}: {out}");
        assert!(out.contains("check passed"), "{mode:?}: {out}");
        assert!(out.contains("attractor"), "{mode:?}: {out}");
    }
}

/// A study file's `[sweep]` table is neither dropped nor ignored without a
/// word (issue 27, item 10): `config --config` prints it after the
/// configuration, and `simulate`, which runs one trajectory, says it ignores it.
#[test]
fn a_sweep_table_is_printed_by_config_and_noted_by_simulate() {
    let dir = common::scratch("study-table");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "[mesh]\ndamping_ratio = 0.08\n\n[sweep]\naxes = [\"run.speed_rpm=2000:2400:200\"]\ninitial = 4\n",
    )
    .expect("study");
    let path = study.to_str().expect("utf-8");
    let config = common::gearsweep(&["config", "--config", path]);
    assert!(config.status.success(), "{}", common::text(&config));
    let printed = String::from_utf8_lossy(&config.stdout).to_string();
    assert!(printed.contains("damping_ratio = 0.08"), "{printed}");
    let table = printed
        .split("[sweep]")
        .nth(1)
        .expect("the [sweep] table printed");
    assert!(
        table.contains("run.speed_rpm=2000:2400:200") && table.contains("initial = 4"),
        "{printed}"
    );
    // What config prints reads back as the same study.
    let again = dir.join("again.toml");
    std::fs::write(&again, &printed).expect("again");
    let (c1, s1) =
        gearsweep::sweep::study::read_study(&std::fs::read_to_string(&study).expect("study"))
            .expect("parses");
    let (c2, s2) = gearsweep::sweep::study::read_study(&printed).expect("parses");
    assert_eq!((c1, s1), (c2, s2));
    let simulate = common::gearsweep(&[
        "simulate",
        "--config",
        path,
        "--cycles",
        "5",
        "--transient",
        "5",
    ]);
    assert!(simulate.status.success(), "{}", common::text(&simulate));
    assert!(
        String::from_utf8_lossy(&simulate.stderr).contains("[sweep] table"),
        "{}",
        common::text(&simulate)
    );
}

/// A `[sweep]` table that sweeps one key twice is refused naming the table,
/// not a flag the user never gave (issue 27, item 10: it said "--speed").
#[test]
fn a_key_twice_in_a_sweep_table_names_the_table() {
    let dir = common::scratch("study-twice");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "[sweep]\naxes = [\"run.speed_rpm=2000:2100:50\", \"run.speed_rpm=2000,2100\"]\n",
    )
    .expect("study");
    let run = common::gearsweep(&[
        "sweep",
        "--config",
        study.to_str().expect("utf-8"),
        "--cycles",
        "5",
    ]);
    assert_eq!(run.status.code(), Some(2), "{}", common::text(&run));
    let said = common::text(&run);
    assert!(
        said.contains("[sweep] axes") && !said.contains("--speed"),
        "{said}"
    );
}

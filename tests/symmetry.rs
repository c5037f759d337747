//! The symmetric subspace x2 = −x1, y2 = −y1 (docs/MODEL.md, "Off the
//! symmetric subspace"): identical gears and bearings leave it invariant to
//! the last bit on every path, an asymmetric start leaves it where the
//! subspace's orbit is unstable in the common mode, and the full Lyapunov
//! shadow sees that instability where the symmetric one cannot.

mod common;

use gearsweep::analysis::lyapunov::{Shadow, ShadowPlan};
use gearsweep::backend::cpu::{sweep_member, CpuBackend};
use gearsweep::integrate::{common_mode, initial_state, run};
use gearsweep::model::params::ShadowDirection;
use gearsweep::model::{Config, Params, Variant};
use gearsweep::sweep::{jobs, keys, Axis, Backend, Grid, MemberJob, RunPlan};

/// The members of `speeds` under `base`, one start each.
fn speed_jobs(base: &Config, speeds: &[f64]) -> Vec<MemberJob> {
    let grid = Grid::new(
        vec![base.run.model],
        vec![Axis::numbers(keys::SPEED, speeds.to_vec())],
        base,
    )
    .expect("grid");
    jobs(&grid, base, 0..grid.len())
}

fn short_plan(base: &Config, transient: u32, recorded: u32, lyapunov: bool) -> RunPlan {
    let mut c = base.clone();
    c.run.transient_cycles = transient;
    c.run.recorded_cycles = recorded;
    RunPlan::new(&c, 50, 100).with_lyapunov(&c, lyapunov)
}

/// A symmetric start keeps x1 + x2 = y1 + y2 = 0 exactly on the scalar
/// reference, the SIMD lanes and the GPU kernel, with the full shadow
/// beside it (the shadow leaves the subspace, the reference does not), at a
/// periodic (3000 rpm, traditional) and a chaotic (4000 rpm, improved) speed.
#[test]
fn a_symmetric_start_stays_on_the_subspace_to_the_last_bit() {
    for (model, speed) in [(Variant::Traditional, 3000.0), (Variant::Improved, 4000.0)] {
        let base = common::on_subspace(common::config(model, speed));
        let js = speed_jobs(&base, &[speed]);
        let shadowed = short_plan(&base, 200, 100, true);
        let plain = short_plan(&base, 200, 100, false);
        let scalar = sweep_member::<f64>(&js[0], &shadowed);
        let scalar_f32 = sweep_member::<f32>(&js[0], &shadowed);
        let lanes = CpuBackend
            .integrate(&js, &plain, &|_| {})
            .expect("the CPU runs")
            .remove(0);
        let mut records = vec![
            ("scalar f64", scalar),
            ("scalar f32", scalar_f32),
            ("lanes", lanes),
        ];
        if let Some(gpu) = common::gpu_context() {
            let g = gpu
                .integrate(&js, &shadowed, &|_| {})
                .expect("the kernel runs");
            records.push(("gpu", g.into_iter().next().expect("one record")));
        }
        for (path, record) in records {
            assert!(
                record.diverged_cycle.is_none(),
                "{path} {speed} rpm diverged"
            );
            assert_eq!(
                record.common_max_um,
                [0.0, 0.0],
                "{path} {speed} rpm: the common mode left zero"
            );
            let end = record.final_state.expect("a final state");
            assert_eq!(end[0], -end[2], "{path} {speed} rpm: x1 = -x2 at the end");
            assert_eq!(end[1], -end[3], "{path} {speed} rpm: y1 = -y2 at the end");
            assert_eq!(end[6], -end[8], "{path} {speed} rpm: x1' = -x2' at the end");
            assert_eq!(end[7], -end[9], "{path} {speed} rpm: y1' = -y2' at the end");
        }
    }
}

/// The traditional model's period-1 orbit at 2000 rpm is stable in the
/// subspace and unstable in the common mode of y: y1 moved by 1e-6 µm on the
/// orbit (a common mode y1 + y2 of 1e-6 µm) grows by a rate (the slope of ln |x1 + x2| at the Poincaré
/// section while it is below 0.1 µm) of at least 0.3 per mesh period
/// (measured 0.58: a Floquet multiplier of about 1.8), the full shadow's
/// exponent agrees with that rate within 0.1 per mesh period, and the
/// symmetric shadow's is negative (the subspace's orbit is stable).
#[test]
fn the_common_mode_grows_where_the_subspace_orbit_is_unstable_and_the_full_shadow_sees_it() {
    let mut base = common::on_subspace(common::config(Variant::Traditional, 2000.0));
    let p = Params::<f64>::new(&base);
    // Onto the orbit, on the subspace.
    let on_orbit = run(&p, initial_state(&p), 2000, 0, None, |_| {}).expect("settles");
    assert_eq!(common_mode(&on_orbit), (0.0, 0.0));
    let mut kicked = on_orbit;
    kicked[1] += 1e-6;
    let mut section = Vec::new();
    run(&p, kicked, 0, 40, None, |s| {
        if s.step == 0 {
            let (x, y) = common_mode(s.state);
            section.push(x.abs().max(y.abs()));
        }
    })
    .expect("runs");
    // Least-squares slope of ln c over the cycles in the linear range.
    let points: Vec<(f64, f64)> = section
        .iter()
        .enumerate()
        .filter(|(_, &c)| c > 0.0 && c < 0.1)
        .map(|(n, &c)| (n as f64, c.ln()))
        .collect();
    assert!(points.len() >= 10, "too few linear cycles: {section:?}");
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let slope = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum::<f64>()
        / points.iter().map(|(x, _)| (x - mx).powi(2)).sum::<f64>();
    eprintln!(
        "common-mode growth at 2000 rpm: {slope:.4} per mesh period over {} cycles",
        points.len()
    );
    assert!(slope > 0.3, "growth rate {slope}");

    let exponent = |direction: ShadowDirection, base: &mut Config| {
        base.analysis.lyapunov_shadow = direction;
        let p = Params::<f64>::new(base);
        let mut shadow = Shadow::new(ShadowPlan::new(base), (100, 300));
        run(&p, on_orbit, 100, 300, Some(&mut shadow), |_| {}).expect("runs");
        shadow.estimate(p.period_s).expect("an estimate").per_cycle
    };
    let full = exponent(ShadowDirection::Full, &mut base);
    let symmetric = exponent(ShadowDirection::Symmetric, &mut base);
    eprintln!(
        "LLE at 2000 rpm: full shadow {full:.4}, symmetric shadow {symmetric:.4} per mesh period"
    );
    assert!(symmetric < 0.0, "symmetric shadow {symmetric}");
    assert!(
        (full - slope).abs() < 0.1,
        "full shadow {full} against growth {slope}"
    );
}

/// An asymmetric start (`[start]`) is where every path begins: the scalar
/// reference and the lanes record the same bits (the compared model: no
/// friction, whose lanes' exp and tanh differ by an ulp) from x1 moved by
/// 5 µm, whose common mode starts at 5 µm, and the GPU follows the CPU's f32
/// run off the subspace within the f32 rounding bound over 20 cycles.
#[test]
fn every_path_starts_off_the_subspace_from_the_start_key() {
    let mut base = common::on_subspace(common::config(Variant::Compared, 8000.0));
    base.start.x1_um = 5.0;
    base.validate().expect("valid");
    let js = speed_jobs(&base, &[8000.0]);
    let plan = short_plan(&base, 0, 20, false);
    let scalar = sweep_member::<f64>(&js[0], &plan);
    let lanes = CpuBackend
        .integrate(&js, &plan, &|_| {})
        .expect("the CPU runs")
        .remove(0);
    assert!(
        (5.0..5.01).contains(&scalar.common_max_um[0]),
        "{:?}",
        scalar.common_max_um
    );
    assert_eq!(lanes, scalar, "the lanes' record is the reference's");
    let reference = sweep_member::<f32>(&js[0], &plan);
    if let Some(gpu) = common::gpu_context() {
        let g = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs");
        let (g, c) = (&g[0], &reference);
        let bound = common::f32_rounding_bound(plan.member_steps(), 10.0);
        for i in 0..2 {
            let (a, b) = (g.common_max_um[i], c.common_max_um[i]);
            assert!(
                (a - b).abs() <= bound,
                "common mode {i}: gpu {a} cpu f32 {b} > {bound:e}"
            );
        }
        let (gs, cs) = (g.final_state.expect("gpu"), c.final_state.expect("cpu"));
        for i in 0..4 {
            let bound = common::f32_rounding_bound(plan.member_steps(), 10.0);
            assert!(
                (gs[i] - cs[i]).abs() <= bound,
                "state {i}: gpu {} cpu f32 {}",
                gs[i],
                cs[i]
            );
        }
    }
}

/// The full shadow on the GPU sees the common-mode instability as the CPU
/// reference does: at 2000 rpm (traditional) both exponents are positive and
/// agree within 10 % (the reference orbit is periodic, so the f32 and f64
/// shadows measure one linearisation).
#[test]
fn the_gpu_full_shadow_sees_the_common_mode_instability() {
    let Some(gpu) = common::gpu_context() else {
        return;
    };
    let base = common::on_subspace(common::config(Variant::Traditional, 2000.0));
    let js = speed_jobs(&base, &[2000.0]);
    let plan = short_plan(&base, 600, 200, true);
    let g = gpu.integrate(&js, &plan, &|_| {}).expect("the kernel runs")[0]
        .lyapunov
        .expect("a GPU estimate");
    let c = sweep_member::<f64>(&js[0], &plan)
        .lyapunov
        .expect("a CPU estimate");
    eprintln!(
        "2000 rpm full shadow: GPU {:.4}, CPU {:.4} per mesh period",
        g.per_cycle, c.per_cycle
    );
    assert!(g.per_cycle > 0.3 && c.per_cycle > 0.3);
    assert!((g.per_cycle - c.per_cycle).abs() < 0.1 * c.per_cycle);
}

/// The command line takes the start keys as axes and `--initial-over` for
/// ensembles: a sweep over `start.y1_um` from the symmetric configuration
/// records a zero common mode at 0 and the offset where it is moved (the
/// member marked asymmetric, its class named so in the summary); a
/// `--initial-over` ensemble records each start's offsets; bad uses are
/// refused with exit 2 and no file.
#[test]
fn the_command_line_sweeps_the_start_keys_and_draws_over_named_coordinates() {
    let dir = common::scratch("symmetry-cli");
    let root = env!("CARGO_MANIFEST_DIR");
    let symmetric = format!("{root}/configs/symmetric.toml");
    let out = dir.join("axis.mcap");
    let run = common::gearsweep(&[
        "sweep",
        "--config",
        &symmetric,
        "--model",
        "traditional",
        "--speed",
        "2000",
        "--axis",
        "start.y1_um=0,5",
        "--transient",
        "20",
        "--cycles",
        "20",
        "--backend",
        "cpu",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", common::text(&run));
    let members = common::member_summaries(&out);
    assert_eq!(members.len(), 2);
    assert_eq!(
        (members[0].common_x_max_um, members[0].common_y_max_um),
        (0.0, 0.0)
    );
    assert!(!members[0].asymmetric);
    assert!(members[1].common_y_max_um >= 5.0 && members[1].asymmetric);
    assert!(
        common::text(&run).contains("(asymmetric)"),
        "{}",
        common::text(&run)
    );

    let ensemble = dir.join("over.mcap");
    let run = common::gearsweep(&[
        "sweep",
        "--config",
        &symmetric,
        "--speed",
        "2000",
        "--initial",
        "4",
        "--initial-over",
        "x1,x2,y1_rate",
        "--transient",
        "10",
        "--cycles",
        "10",
        "--backend",
        "cpu",
        "--out",
        ensemble.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", common::text(&run));
    let b = gearsweep::model::Config::default()
        .bearing
        .clearance_half_um;
    for m in common::member_summaries(&ensemble) {
        let o = &m.start_offsets;
        assert_eq!(o.len(), 12, "member {}: {o:?}", m.index);
        assert!(
            o[0].abs() <= b && o[2].abs() <= b && o[4] == 0.0 && o[1] == 0.0,
            "{o:?}"
        );
        assert_eq!((m.start_r_offset_um, m.start_r_rate_offset), (0.0, 0.0));
    }

    for (args, what) in [
        (vec!["--initial-over", "x1"], "--initial-over"),
        (
            vec!["--initial", "4", "--initial-over", "x1,q"],
            "--initial-over",
        ),
        (
            vec!["--initial-grid", "0:1:2,0:1:2", "--initial-over", "x1"],
            "--initial-over",
        ),
        (vec!["--axis", "start.x1_um=0,200"], "start.x1_um"),
    ] {
        let refused = dir.join("refused.mcap");
        let mut all = vec![
            "sweep",
            "--speed",
            "2000",
            "--cycles",
            "5",
            "--transient",
            "5",
        ];
        all.extend(args.iter().copied());
        all.extend([
            "--backend",
            "cpu",
            "--out",
            refused.to_str().expect("utf-8"),
        ]);
        let run = common::gearsweep(&all);
        assert_eq!(
            run.status.code(),
            Some(2),
            "{args:?}: {}",
            common::text(&run)
        );
        assert!(
            common::text(&run).contains(what),
            "{args:?}: {}",
            common::text(&run)
        );
        assert!(!refused.exists(), "{args:?} left a file");
    }
}

//! Unit tests of the building blocks, through the public API: the axis syntax
//! (`sweep::parse_axis`), the shards of a grid (`sweep::shard_range`), the WM
//! phases at each mesh-cycle start (`model::backlash::wm_cycle_phase`) and the
//! number of WM terms (`model::backlash::wm_term_count`).

mod common;

use std::f64::consts::{PI, TAU};

use gearsweep::model::backlash::{
    arithmetic_mean_deviation, surface_heights, wm_cycle_phase, wm_series_ra, wm_term_count,
    WmArgument, WmScaling,
};
use gearsweep::model::geometry::GearGeometry;
use gearsweep::model::params::mesh_period_s;
use gearsweep::model::{Config, InvalidParameter, ModelError, Params, Requirement, Variant};
use gearsweep::sweep::grid::MAX_AXIS_VALUES;
use gearsweep::sweep::{parse_axis, shard_range, SweepAxis};
use proptest::prelude::*;

const AXES: [SweepAxis; 3] = [SweepAxis::SPEED, SweepAxis::RA, SweepAxis::DIM];

// ---------------------------------------------------------------- parse_axis

#[test]
fn axis_ranges_include_their_end_and_hold_the_typed_decimals() {
    // 0.4 + 28 × 0.1 is 3.1999999999999997 in f64; the axis holds 3.2, the
    // same f64 as the literal, and so for every value in between.
    let ra = parse_axis(SweepAxis::RA, "0.4:3.2:0.1").expect("a range");
    let typed: Vec<f64> = (4..=32)
        .map(|tenths: u32| {
            format!("{}.{}", tenths / 10, tenths % 10)
                .parse()
                .expect("decimal")
        })
        .collect();
    assert_eq!(ra, typed);

    let speeds = parse_axis(SweepAxis::SPEED, "2000:15000:20").expect("a range");
    assert_eq!(speeds.len(), (15000 - 2000) / 20 + 1);
    assert_eq!((speeds[0], speeds[speeds.len() - 1]), (2000.0, 15000.0));
}

#[test]
fn axis_ranges_stop_at_the_last_step_not_beyond_the_end() {
    assert_eq!(
        parse_axis(SweepAxis::RA, "0:1:0.3").expect("a range"),
        vec![0.0, 0.3, 0.6, 0.9]
    );
    // (0.3 − 0) / 0.1 is 2.9999999999999996: the end is still reached.
    assert_eq!(
        parse_axis(SweepAxis::RA, "0:0.3:0.1").expect("a range"),
        vec![0.0, 0.1, 0.2, 0.3]
    );
}

#[test]
fn a_range_from_a_value_to_itself_and_a_single_number_are_one_value() {
    assert_eq!(
        parse_axis(SweepAxis::SPEED, "5000:5000:100").expect("a range"),
        vec![5000.0]
    );
    assert_eq!(
        parse_axis(SweepAxis::SPEED, "8000").expect("one number"),
        vec![8000.0]
    );
}

#[test]
fn axis_lists_keep_their_order_and_allow_spaces_around_numbers() {
    assert_eq!(
        parse_axis(SweepAxis::DIM, "1.9, 1.1 ,1.5").expect("a list"),
        vec![1.9, 1.1, 1.5]
    );
    assert_eq!(
        parse_axis(SweepAxis::SPEED, " 1000 : 2000 : 500 ").expect("a range"),
        vec![1000.0, 1500.0, 2000.0]
    );
}

#[test]
fn bad_axes_are_invalid_parameter_errors_naming_the_flag_and_the_text() {
    let bad = [
        "", "1:2", "3:1:1", "1:2:0", "1:2:-1", "a", "1,,2", "1:2:3:4", "nan", "inf:5:1", "1e400",
    ];
    for axis in AXES {
        for text in bad {
            match parse_axis(axis, text) {
                Err(ModelError::InvalidParameter(InvalidParameter {
                    name,
                    value,
                    requirement: Requirement::Allowed(allowed),
                })) => {
                    assert_eq!(name, axis.flag(), "{text:?}");
                    assert_eq!(value.as_deref(), Some(text), "{text:?}");
                    assert!(allowed.contains("A:B:STEP"), "{text:?}: {allowed}");
                }
                Err(other) => panic!("{} {text:?}: {other}", axis.flag()),
                Ok(values) => panic!("{} {text:?} parsed as {values:?}", axis.flag()),
            }
        }
    }
}

#[test]
fn an_axis_of_more_than_the_maximum_values_is_refused_before_it_is_built() {
    // 0..=MAX_AXIS_VALUES is one value too many.
    let text = format!("0:{MAX_AXIS_VALUES}:1");
    for axis in AXES {
        match parse_axis(axis, &text) {
            Err(ModelError::InvalidParameter(InvalidParameter {
                name,
                requirement: Requirement::Allowed(allowed),
                ..
            })) => {
                assert_eq!(name, axis.flag());
                assert!(allowed.contains("at most"), "{allowed}");
            }
            Err(other) => panic!("{}: {other}", axis.flag()),
            Ok(values) => panic!("{} values accepted", values.len()),
        }
    }
}

// --------------------------------------------------------------- shard_range

/// The shards of `members` in `n`, checked to be contiguous from 0 to
/// `members` (so disjoint and covering) and near-equal (floor or ceil of
/// members / n each).
fn check_shards(members: u64, n: u64) {
    let (floor, ceil) = (members / n, members.div_ceil(n));
    let mut next = 0;
    for k in 0..n {
        let shard = shard_range(members, k, n);
        assert_eq!(shard.start, next, "shard {k} of {n} over {members}");
        let size = shard.end - shard.start;
        assert!(
            size == floor || size == ceil,
            "shard {k} of {n} over {members}: {size} members, not {floor} or {ceil}"
        );
        next = shard.end;
    }
    assert_eq!(next, members, "{n} shards over {members}");
}

#[test]
fn shards_are_contiguous_disjoint_covering_and_near_equal() {
    for members in [0, 1, 2, 3, 10, 97, 1000, 1_000_003] {
        for n in (1..=12).chain([members.max(1), members + 1, 2 * members + 3]) {
            check_shards(members, n);
        }
    }
}

#[test]
fn more_shards_than_members_hold_one_member_or_none() {
    let (members, n) = (3, 8);
    check_shards(members, n);
    let sizes: Vec<u64> = (0..n)
        .map(|k| {
            let shard = shard_range(members, k, n);
            shard.end - shard.start
        })
        .collect();
    assert_eq!(sizes.iter().filter(|&&size| size == 1).count(), 3);
    assert!(sizes.iter().all(|&size| size <= 1), "{sizes:?}");
}

#[test]
fn shards_of_the_largest_grid_do_not_overflow() {
    check_shards(u64::MAX, 3);
    check_shards(u64::MAX, 1000);
    // As many shards as there are members: one member each, the last ending
    // at the grid's end.
    let n = u64::MAX;
    assert_eq!(shard_range(u64::MAX, 0, n), 0..1);
    assert_eq!(shard_range(u64::MAX, n - 1, n), n - 1..u64::MAX);
}

proptest! {
    #[test]
    fn any_grid_splits_into_contiguous_near_equal_shards(members in 0u64..1_000_000_000_000, n in 1u64..300) {
        check_shards(members, n);
    }
}

// ------------------------------------------------------------ wm_cycle_phase

/// 2π − TAU: the tail of 2π beyond its f64 (2π = 6.283185307179586476925286766559…).
const TAU_TAIL: f64 = 2.449_293_598_294_706_4e-16;

/// hi + lo with |lo| ≤ ½ ulp(hi): about 106 bits, so a phase advanced by
/// additions of it over a long run keeps errors far below one f64 rounding.
#[derive(Clone, Copy, Debug)]
struct DoubleDouble {
    hi: f64,
    lo: f64,
}

impl DoubleDouble {
    /// a + b with its rounding error (Knuth's two-sum), renormalised.
    fn sum(a: f64, b: f64, tail: f64) -> DoubleDouble {
        let s = a + b;
        let v = s - a;
        let error = (a - (s - v)) + (b - v) + tail;
        let hi = s + error;
        DoubleDouble {
            hi,
            lo: error - (hi - s),
        }
    }

    fn add(self, other: DoubleDouble) -> DoubleDouble {
        DoubleDouble::sum(self.hi, other.hi, self.lo + other.lo)
    }

    /// self − q·2π for a whole number q (|q| < 2⁵³): the product's rounding
    /// error by a fused multiply-add.
    fn minus_turns(self, q: f64) -> DoubleDouble {
        let product = q * TAU;
        let product_error = q.mul_add(TAU, -product) + q * TAU_TAIL;
        DoubleDouble::sum(self.hi, -product, self.lo - product_error)
    }

    /// Reduced into [0, 2π).
    fn reduced(self) -> DoubleDouble {
        let mut x = self.minus_turns((self.hi / TAU).floor());
        while x.hi < 0.0 {
            x = x.minus_turns(-1.0);
        }
        while x.hi > TAU || (x.hi == TAU && x.lo >= TAU_TAIL) {
            x = x.minus_turns(1.0);
        }
        x
    }
}

/// |a − b| on the circle (both in [0, 2π)).
fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).abs();
    d.min(TAU - d)
}

fn time_argument_config(speed_rpm: f64) -> Config {
    let mut config = common::config(Variant::Improved, speed_rpm);
    config.surface.wm_argument = WmArgument::Time;
    config.validate().expect("the time argument is valid");
    config
}

#[test]
fn wm_phase_at_each_cycle_start_is_the_advance_reduced_mod_2pi_to_f64_accuracy() {
    // About 90 default runs (2300 cycles each) at 8000 rpm: the phases of
    // every term, advanced one cycle at a time in double-double arithmetic,
    // against wm_cycle_phase's direct λ^i T n mod 2π.
    let cycles: u64 = 200_000;
    for speed_rpm in [2000.0, 8000.0] {
        let p = Params::<f64>::new(&time_argument_config(speed_rpm));
        let advance = &p.wm_wavenumber_f64;
        assert!(advance.len() > 1, "{} WM terms", advance.len());
        let mut exact = vec![DoubleDouble { hi: 0.0, lo: 0.0 }; advance.len()];
        let mut direct = Vec::new();
        let mut worst = 0.0f64;
        for cycle in 0..=cycles {
            wm_cycle_phase(cycle, &p, &mut direct);
            for ((phase, reference), &k) in direct.iter().zip(&exact).zip(advance) {
                assert!(
                    (0.0..TAU).contains(phase),
                    "cycle {cycle}: phase {phase} outside [0, 2π)"
                );
                // Rounding k n to f64 (½ ulp ≤ ½ ε k n), reducing against
                // TAU rather than 2π (TAU_TAIL per turn), and an ulp of 2π
                // (≤ ε 2π) each for the reference's and the distance's last
                // rounding. The bound is all but reached: a product just
                // above a power of two rounds by nearly ½ ε k n.
                let unreduced = k * cycle as f64;
                let tolerance = 0.5 * f64::EPSILON * unreduced
                    + (unreduced / TAU).ceil() * TAU_TAIL
                    + 2.0 * f64::EPSILON * TAU;
                let error = circular_distance(*phase, reference.hi + reference.lo);
                assert!(
                    error <= tolerance,
                    "{speed_rpm} rpm, cycle {cycle}, advance {k} rad: {phase} vs {:?}, error {error:e} > {tolerance:e}",
                    reference
                );
                worst = worst.max(error / tolerance);
            }
            for (reference, &k) in exact.iter_mut().zip(advance) {
                *reference = reference.add(DoubleDouble { hi: k, lo: 0.0 }).reduced();
            }
        }
        eprintln!("{speed_rpm} rpm: worst phase error {worst:.3} of its bound");
    }
}

#[test]
fn wm_phases_in_f32_are_the_f64_reduction_rounded_once() {
    // Reduced in f64 and rounded once: a reduction in f32 would be off by
    // whole radians once λ^i T n outgrows f32's 24 bits.
    let config = time_argument_config(8000.0);
    let (p64, p32) = (Params::<f64>::new(&config), Params::<f32>::new(&config));
    let (mut phases_64, mut phases_32) = (Vec::new(), Vec::new());
    for cycle in [0, 1, 2299, 123_456, 10_000_000] {
        wm_cycle_phase(cycle, &p64, &mut phases_64);
        wm_cycle_phase(cycle, &p32, &mut phases_32);
        let rounded: Vec<f32> = phases_64.iter().map(|&phase| phase as f32).collect();
        assert_eq!(phases_32, rounded, "cycle {cycle}");
    }
}

#[test]
fn roll_argument_phases_restart_at_zero_every_cycle() {
    let config = common::config(Variant::Improved, 8000.0);
    assert_eq!(config.surface.wm_argument, WmArgument::Roll);
    let p = Params::<f64>::new(&config);
    let mut phases = vec![1.0; 3];
    for cycle in [0, 1, 2299, u64::MAX] {
        wm_cycle_phase(cycle, &p, &mut phases);
        assert_eq!(phases, vec![0.0; p.wm_wavenumber.len()], "cycle {cycle}");
    }
}

// ------------------------------------------------------------- wm_term_count

fn wm_config(argument: WmArgument, speed_rpm: f64, steps_per_cycle: u32) -> Config {
    let mut config = common::config(Variant::Improved, speed_rpm);
    config.surface.wm_argument = argument;
    config.run.steps_per_cycle = steps_per_cycle;
    config.validate().expect("valid WM configuration");
    config
}

/// The number of `config`'s WM terms, as `Params::new` takes it.
fn term_count(config: &Config) -> usize {
    wm_term_count(
        &config.surface,
        &GearGeometry::new(&config.gear),
        config.run.steps_per_cycle,
        mesh_period_s(config),
    )
}

#[test]
fn wm_terms_are_those_whose_phase_advances_less_than_pi_per_step() {
    for argument in [WmArgument::Roll, WmArgument::Time] {
        for speed_rpm in [2000.0, 8000.0, 14000.0] {
            for steps in [4, 16, 128, 512] {
                let config = wm_config(argument, speed_rpm, steps);
                let p = Params::<f64>::new(&config);
                let per_step: Vec<f64> = p
                    .wm_wavenumber_f64
                    .iter()
                    .map(|k| k / steps as f64)
                    .collect();
                let what = format!("{argument:?}, {speed_rpm} rpm, N = {steps}");
                assert_eq!(per_step.len(), term_count(&config), "{what}");
                assert!(
                    per_step.iter().all(|&advance| advance < PI),
                    "{what}: a kept term advances π or more per step: {per_step:?}"
                );
                // The first term left out would reach the Nyquist limit.
                let next = per_step[0] * config.surface.wm_lambda.powi(per_step.len() as i32);
                assert!(
                    next >= PI,
                    "{what}: term {} advances only {next} rad",
                    per_step.len()
                );
            }
        }
    }
}

#[test]
fn wm_term_count_never_falls_as_the_steps_per_cycle_grow() {
    for argument in [WmArgument::Roll, WmArgument::Time] {
        for speed_rpm in [2000.0, 14000.0] {
            let counts: Vec<usize> = (4..=2048)
                .map(|steps| term_count(&wm_config(argument, speed_rpm, steps)))
                .collect();
            assert!(
                counts.windows(2).all(|pair| pair[0] <= pair[1]),
                "{argument:?}, {speed_rpm} rpm: {counts:?}"
            );
            assert!(
                counts[counts.len() - 1] > counts[0],
                "{argument:?}, {speed_rpm} rpm: finer steps resolve more terms"
            );
        }
    }
}

#[test]
fn auto_wm_term_count_stops_at_the_largest_explicit_count_allowed() {
    let allowed = |terms: u32| {
        let mut config = Config::default();
        config.surface.wm_terms = terms;
        config.validate().is_ok()
    };
    let cap = (1..)
        .take_while(|&terms| allowed(terms))
        .last()
        .expect("some count allowed");
    // λ = 1.01: λ^cap ≈ 7 is far below the roll argument's limit ε N / 2 ≈ 100.
    let mut config = wm_config(WmArgument::Roll, 8000.0, 128);
    config.surface.wm_lambda = 1.01;
    config.validate().expect("λ = 1.01 is valid");
    assert_eq!(term_count(&config), cap as usize);
}

#[test]
fn explicit_wm_terms_override_the_nyquist_count() {
    for steps in [4, 128, 2048] {
        let mut config = wm_config(WmArgument::Time, 8000.0, steps);
        config.surface.wm_terms = 5;
        assert_eq!(term_count(&config), 5, "N = {steps}");
    }
}

// ------------------------------------------------------------ validation

#[test]
fn too_few_teeth_name_the_gear_that_has_them() {
    for (gear, name) in [(1, "gear.teeth_1"), (2, "gear.teeth_2")] {
        let mut config = Config::default();
        if gear == 1 {
            config.gear.teeth_1 = 5;
        } else {
            config.gear.teeth_2 = 5;
        }
        let error = config.validate().expect_err("5 teeth are refused");
        assert_eq!(
            error.to_string(),
            format!("invalid parameter {name} = 5: allowed >= 8")
        );
    }
}

#[test]
fn a_huge_value_is_cut_on_the_error_line_but_kept_whole_in_the_error() {
    use gearsweep::model::MAX_ECHOED_CHARS;
    let huge = "9".repeat(10 * MAX_ECHOED_CHARS);
    let error = InvalidParameter::new("--fig", &huge, "4, 5, 6, 7 or all");
    assert_eq!(error.value.as_deref(), Some(huge.as_str()));
    let line = error.to_string();
    assert!(
        line.len() < 2 * MAX_ECHOED_CHARS + 100,
        "{} bytes",
        line.len()
    );
    assert!(
        line.contains(&format!("({} characters in all)", huge.len())),
        "{line}"
    );
    assert!(line.ends_with(": allowed 4, 5, 6, 7 or all"), "{line}");
    let short = InvalidParameter::new("--fig", "8", "4, 5, 6, 7 or all");
    assert_eq!(
        short.to_string(),
        "invalid parameter --fig = 8: allowed 4, 5, 6, 7 or all"
    );
}

// ------------------------------------------------------------- wm_scaling

/// Ra of the corrected heights z1 = φ1 W_D1 sampled over the longest
/// wavelength (the sampling length of Eq. 4).
fn height_ra(p: &Params<f64>, samples: u32) -> f64 {
    let phases = vec![0.0; p.wm_wavenumber.len()];
    let span = TAU / p.wm_wavenumber_f64[0];
    let heights: Vec<f64> = (0..samples)
        .map(|j| surface_heights(span * (j as f64 + 0.5) / samples as f64, &phases, p).0)
        .collect();
    arithmetic_mean_deviation(&heights)
}

#[test]
fn wm_scaling_gives_the_target_ra_or_the_bare_series_times_ra() {
    let mut config = common::config(Variant::Improved, 8000.0);
    config.surface.ra_1_um = 1.6;
    let chen = Params::<f64>::new(&config);
    assert_eq!(config.surface.wm_scaling, WmScaling::MeanDeviation);
    // Eq. 4: the heights have the target Ra, to the sampling's accuracy.
    let ra = height_ra(&chen, 65_536);
    assert!((ra - 1.6).abs() < 1e-3 * 1.6, "Ra of φ W_D = {ra} µm");

    config.surface.wm_scaling = WmScaling::Unnormalised;
    config.validate().expect("valid");
    let bare = Params::<f64>::new(&config);
    assert_eq!(bare.wm_phi[0], 1.6, "φ = Ra under the unnormalised reading");
    let series_ra = wm_series_ra(1.1, 1.5, bare.wm_wavenumber.len(), 65_536);
    let ra = height_ra(&bare, 65_536);
    assert!(
        (ra - 1.6 * series_ra).abs() < 1e-3 * ra,
        "Ra {ra} µm against 1.6 × Ra(W_D) = {}",
        1.6 * series_ra
    );
    assert!(
        (series_ra - 1.0).abs() > 0.05,
        "the readings differ: Ra(W_D) = {series_ra}"
    );
    eprintln!(
        "Ra(W_D) = {series_ra:.4} with {} terms",
        bare.wm_wavenumber.len()
    );
}

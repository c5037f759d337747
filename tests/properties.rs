//! Arbitrary input never panics the parsers: an axis is a valid list of finite
//! values or a clear error naming the flag; a TOML text is a configuration or a
//! parse error, and a parsed configuration validates or names its parameter.

use gearsweep::model::Config;
use gearsweep::sweep::{grid::MAX_AXIS_VALUES, parse_axis, SweepAxis};
use proptest::prelude::*;

fn check_axis(text: &str) {
    match parse_axis(SweepAxis::SPEED, text) {
        Ok(values) => {
            assert!(
                !values.is_empty() && values.len() <= MAX_AXIS_VALUES,
                "{text:?}: {} values",
                values.len()
            );
            assert!(
                values.iter().all(|v| v.is_finite()),
                "{text:?}: non-finite value"
            );
        }
        Err(error) => assert!(error.to_string().contains("--speed"), "{text:?}: {error}"),
    }
}

/// An f64 as a TOML float (nan, inf and -inf included).
fn toml_float(v: f64) -> String {
    if v.is_nan() {
        "nan".to_string()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".to_string()
        } else {
            "-inf".to_string()
        }
    } else {
        format!("{v:?}")
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn any_text_is_an_axis_or_a_named_error(text in "\\PC{0,40}") {
        check_axis(&text);
    }

    #[test]
    fn any_range_of_numbers_is_an_axis_or_a_named_error(a in any::<f64>(), b in any::<f64>(), step in any::<f64>()) {
        check_axis(&format!("{a}:{b}:{step}"));
        check_axis(&format!("{a},{b},{step}"));
    }

    #[test]
    fn small_ranges_are_inclusive(start in 0.0f64..1.0e4, count in 1usize..500, step in 1.0e-3f64..100.0) {
        let end = start + step * (count - 1) as f64;
        let values = parse_axis(SweepAxis::SPEED, &format!("{start}:{end}:{step}")).expect("a valid range");
        prop_assert_eq!(values.len(), count);
        prop_assert!((values[count - 1] - end).abs() <= 1e-9 * end.abs().max(1.0));
    }

    #[test]
    fn any_text_is_a_config_or_an_error(text in "\\PC{0,200}") {
        if let Ok(config) = Config::from_toml(&text) {
            if let Err(error) = config.validate() {
                prop_assert!(error.to_string().contains("invalid parameter"));
            }
        }
    }

    #[test]
    fn any_numbers_in_a_config_validate_or_name_the_parameter(
        speed in any::<f64>(), ra in any::<f64>(), dim in any::<f64>(), mass in any::<f64>(), steps in any::<u32>(),
    ) {
        let text = format!(
            "[run]\nspeed_rpm = {}\nsteps_per_cycle = {steps}\n[surface]\nra_1_um = {}\ndim_2 = {}\n[gear]\nmass_1_kg = {}\n",
            toml_float(speed), toml_float(ra), toml_float(dim), toml_float(mass)
        );
        let config = Config::from_toml(&text).map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?;
        match config.validate() {
            Ok(()) => {
                prop_assert!(speed > 0.0 && speed.is_finite() && ra >= 0.0 && ra.is_finite() && dim > 1.0 && dim < 2.0 && mass > 0.0 && mass.is_finite() && steps >= 4);
            }
            Err(error) => prop_assert!(error.to_string().contains("invalid parameter"), "{}", error),
        }
    }
}

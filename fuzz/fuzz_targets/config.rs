//! Fuzz target: the TOML configuration parser (`Config::from_toml`, `validate`,
//! the `to_toml` round trip) and the sweep-axis parser (`parse_axis`).
//!
//! The property: never a panic; always a valid result or a clear error.
//! - A parsed configuration either validates or is refused with a `ModelError`
//!   whose message names a parameter and the allowed range.
//! - A validated configuration survives `to_toml` → `from_toml` unchanged
//!   (validation rejects non-finite values, so no NaN breaks `PartialEq`).
//! - The first line of the input, as an axis of every `SweepAxis`, gives
//!   1..=MAX_AXIS_VALUES finite values, or an error naming the axis's flag.
//!
//! Run with `scripts/fuzz.sh [SECONDS]` (or `cargo +nightly fuzz run config`
//! from fuzz/).
#![no_main]

use gearsweep::model::{Config, ModelError};
use gearsweep::sweep::grid::MAX_AXIS_VALUES;
use gearsweep::sweep::{parse_axis, SweepAxis};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    check_config(text);
    let first_line = text.split_once('\n').map_or(text, |(line, _)| line);
    for axis in [SweepAxis::SPEED, SweepAxis::RA, SweepAxis::DIM] {
        check_axis(axis, first_line);
    }
});

fn check_config(text: &str) {
    // A TOML or schema error is a clear error: nothing more to check.
    let Ok(config) = Config::from_toml(text) else {
        return;
    };
    match config.validate() {
        Ok(()) => {
            let written = config.to_toml();
            let reread = Config::from_toml(&written).unwrap_or_else(|e| {
                panic!("to_toml output does not parse back: {e}\n--- written ---\n{written}")
            });
            assert_eq!(
                reread, config,
                "to_toml → from_toml changed a validated config\n--- written ---\n{written}"
            );
            assert_eq!(
                reread.validate(),
                Ok(()),
                "the round-tripped config no longer validates"
            );
        }
        Err(e) => {
            let ModelError::InvalidParameter { name, allowed, .. } = &e;
            assert!(!name.is_empty(), "validate error names no parameter: {e}");
            assert!(
                !allowed.is_empty(),
                "validate error gives no allowed range: {e}"
            );
            let message = e.to_string();
            assert!(
                message.contains(name.as_str()) && message.contains(allowed.as_str()),
                "validate error message lacks name or range: {message}"
            );
        }
    }
}

fn check_axis(axis: SweepAxis, text: &str) {
    match parse_axis(axis, text) {
        Ok(values) => {
            assert!(
                !values.is_empty(),
                "{}: {text:?} parsed to no values",
                axis.flag()
            );
            assert!(
                values.len() <= MAX_AXIS_VALUES,
                "{}: {text:?} parsed to {} values (> {MAX_AXIS_VALUES})",
                axis.flag(),
                values.len()
            );
            if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                panic!(
                    "{}: {text:?} parsed to a non-finite value {bad}",
                    axis.flag()
                );
            }
        }
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains(axis.flag()),
                "{} error does not name the flag: {message}",
                axis.flag()
            );
        }
    }
}

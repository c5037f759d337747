//! Fuzz target: the verified reader of gearsweep files
//! (`output::reader::verify`) and the sweep-file parsers behind it
//! (`sweep_parts_of`, `sweep_file_of`), on arbitrary bytes; and the reading
//! of a killed sweep's `.partial` (`recovered_parts_of`), which takes a
//! file's complete chunks without the whole file verifying.
//!
//! The property: never a panic, no allocation beyond the input and
//! `MAX_RECORD_BYTES`, always an end; a clean result or a clear error. Only
//! bytes that verify reach the parsers of finished files, as in every command.
//!
//! Run with `scripts/fuzz.sh [SECONDS] sweep_file` (or `cargo +nightly fuzz run
//! sweep_file` from fuzz/); seeds: real sweep files in fuzz/seeds/sweep_file/.
//! Without cargo-fuzz, tests/reliability_files.rs's
//! `mutated_sweep_files_never_panic_the_readers` mutates a real file the same way.
#![no_main]

use std::path::Path;

use gearsweep::output::reader::verify;
use gearsweep::output::sweep_file::{recovered_parts_of, sweep_file_of, sweep_parts_of};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = recovered_parts_of(data, Path::new("fuzz-input.mcap.partial"));
    if verify(data).is_ok() {
        let path = Path::new("fuzz-input.mcap");
        let _ = sweep_parts_of(data, path);
        let _ = sweep_file_of(data, path);
    }
});

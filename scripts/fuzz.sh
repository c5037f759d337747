#!/usr/bin/env bash
# Fuzzes with cargo-fuzz (libFuzzer) one of two targets:
# - `config` (the default), fuzz/fuzz_targets/config.rs: arbitrary bytes to
#   Config::from_toml + validate + the to_toml round trip, and the first line to
#   parse_axis for --speed, --ra and --dim;
# - `sweep_file`, fuzz/fuzz_targets/sweep_file.rs: arbitrary bytes to the
#   verified reader of sweep files (output::reader::verify) and, when they
#   verify, to the sweep-file parsers, seeded with a real sweep file.
# The property: never a panic, always a valid result or a clear error.
#
# Run:   scripts/fuzz.sh [SECONDS] [TARGET]   (default 60 seconds of `config`)
#
# How long: the first run installs cargo-fuzz (`cargo install cargo-fuzz
# --locked`, a few minutes) if `cargo fuzz` is missing, then builds the crate
# and all its dependencies with sanitizer instrumentation (ASan) on the nightly
# toolchain, or on the stable one with RUSTC_BOOTSTRAP=1 where no nightly is
# installed or installable, into fuzz/target (several minutes the first time,
# seconds after),
# then fuzzes for SECONDS. This is NOT part of .ci/run (too slow to build
# there); it is a separate, manual step.
#
# The seeds in fuzz/seeds/TARGET/ are copied to a scratch corpus outside the
# repository (removed at exit; set FUZZ_CORPUS=DIR to keep and grow one).
# A crash leaves its input under fuzz/artifacts/TARGET/ (git-ignored); replay
# it with `cargo +nightly fuzz run TARGET fuzz/artifacts/TARGET/crash-...`
# (`RUSTC_BOOTSTRAP=1 cargo +stable fuzz run ...` without a nightly)
# from fuzz/. Exits non-zero on any crash, and prints one closing line with
# the number of runs executed.
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
export CARGO_TERM_COLOR=never

seconds="${1:-60}"
target="${2:-config}"
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]] || ! [[ "$target" =~ ^(config|sweep_file)$ ]]; then
    echo "usage: scripts/fuzz.sh [SECONDS] [TARGET]  (a positive whole number, default 60; config or sweep_file)" >&2
    exit 2
fi

# cargo fuzz passes -Z flags to rustc (the sanitizer, sancov), which only a
# nightly accepts; without one (none installed and none reachable) the stable
# toolchain is told to accept them with RUSTC_BOOTSTRAP=1. FUZZ_TOOLCHAIN=stable
# (or nightly) chooses one.
echo "== toolchain"
toolchain="${FUZZ_TOOLCHAIN:-}"
if [[ -z "$toolchain" ]]; then
    if cargo +nightly --version >/dev/null 2>&1 \
        || rustup toolchain install nightly --profile minimal; then
        toolchain=nightly
    else
        echo "no nightly toolchain: the stable one with RUSTC_BOOTSTRAP=1"
        toolchain=stable
    fi
fi
if [[ "$toolchain" != nightly ]]; then
    export RUSTC_BOOTSTRAP=1
fi
cargo +"$toolchain" --version

echo "== cargo-fuzz"
if ! cargo +"$toolchain" fuzz --version >/dev/null 2>&1; then
    echo "cargo fuzz is missing: installing it (takes a few minutes)"
    cargo install cargo-fuzz --locked
fi
cargo +"$toolchain" fuzz --version

if [[ -n "${FUZZ_CORPUS:-}" ]]; then
    corpus="$FUZZ_CORPUS"
    mkdir -p "$corpus"
else
    corpus="$(mktemp -d "${TMPDIR:-/tmp}/gearsweep-fuzz-corpus.XXXXXX")"
fi
log="$(mktemp "${TMPDIR:-/tmp}/gearsweep-fuzz-log.XXXXXX")"
cleanup() {
    rm -f "$log"
    if [[ -z "${FUZZ_CORPUS:-}" ]]; then rm -rf "$corpus"; fi
}
trap cleanup EXIT
cp seeds/"$target"/* "$corpus"/

echo "== build (fuzz/target)"
build_start=$SECONDS
cargo +"$toolchain" fuzz build "$target"
echo "build: $((SECONDS - build_start)) s"

echo "== fuzz $target for ${seconds} s (corpus $corpus)"
run_start=$SECONDS
set +e
cargo +"$toolchain" fuzz run "$target" "$corpus" -- \
    -max_total_time="$seconds" -print_final_stats=1 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
elapsed=$((SECONDS - run_start))

# libFuzzer: "Done N runs in S second(s)" on a clean finish, and
# "stat::number_of_executed_units: N" (from -print_final_stats) either way.
runs="$(sed -n 's/^Done \([0-9]\+\) runs in.*/\1/p' "$log" | tail -n 1)"
fuzzed="$(sed -n 's/^Done [0-9]\+ runs in \([0-9]\+\) second.*/\1/p' "$log" | tail -n 1)"
if [[ -z "$runs" ]]; then
    runs="$(sed -n 's/^stat::number_of_executed_units: *\([0-9]\+\).*/\1/p' "$log" | tail -n 1)"
fi
if [[ "$status" -ne 0 ]]; then
    echo "fuzz: $target FAILED (exit $status, $toolchain) after ${runs:-?} runs (${elapsed} s with the rebuild check); the input is under fuzz/artifacts/$target/"
    exit 1
fi
echo "fuzz: $target: ${runs:-?} runs in ${fuzzed:-?} s of fuzzing (${elapsed} s with the rebuild check, $toolchain), no crash"

#!/usr/bin/env bash
# gpu-bench.sh: the measurement for the first real GPU this project runs on.
# Builds the release binary, runs the GPU tests (f32 and f64), `gearsweep
# bench` in f32 and in f64, a
# time-WM-argument sweep with the WM terms from the buffer (the GPU default)
# and then private (the only kernels that read them), a
# 1024 × 1024 speed × Ra map (2000 + 300 cycles, improved model) with the CPU
# check, the same map on every fourth speed and Ra in f64 (65,536 members,
# checked with the f64 tolerances), and an initial-state ensemble (1,000,000
# members); every step names its precision (`auto` would take f64 on an
# H100: docs/PERFORMANCE.md, "Double precision"); writes the
# adapter information (nvidia-smi, `gearsweep devices`), every command's
# output, its /usr/bin/time -v report, the figures and a timings table under
# $OUT. Sized to fit in 8 minutes on an H100 (docs/PERFORMANCE.md).
#
#   OUT=DIR scripts/gpu-bench.sh
#
# Environment:
#   OUT               where everything goes (default: ./gpu-bench-out)
#   GPU_BENCH_SIZE    full (default) or reduced: a 16 × 16 map of 20 + 10
#                     cycles, a 64-member bench of 4 cycles and a 160-member
#                     ensemble, which runs end to end on lavapipe in seconds
#   GEARSWEEP_BIN     an already built binary: skips the build
#   GPU_BENCH_TESTS   1 runs `cargo test --release --test gpu` (default 1 in
#                     full mode, 0 in reduced mode)
#   STEP_TIMEOUT      seconds allowed to each step (default 420)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${OUT:-$PWD/gpu-bench-out}"
SIZE="${GPU_BENCH_SIZE:-full}"
STEP_TIMEOUT="${STEP_TIMEOUT:-420}"
mkdir -p "$OUT"
OUT="$(realpath "$OUT")"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

case "$SIZE" in
    full)
        TESTS="${GPU_BENCH_TESTS:-1}"
        BENCH=(bench --backend gpu --analyses --members 262144)
        SPEEDS="$(seq -s, 2000 12 14276)"                                  # 1024 speeds, rpm
        RAS="$(awk 'BEGIN { for (i = 0; i < 1024; i++) printf "%s%.3f", (i ? "," : ""), 0.1 + 0.003 * i }')"
        SPEEDS_F64="$(seq -s, 2000 48 14240)"                              # 256 speeds, rpm
        RAS_F64="$(awk 'BEGIN { for (i = 0; i < 256; i++) printf "%s%.3f", (i ? "," : ""), 0.1 + 0.012 * i }')"
        MAP_CYCLES=(--transient 2000 --cycles 300)
        ENSEMBLE=(--speed 2000:11990:10 --initial 1000)
        TIME_WM=(--speed 2000:14999:0.1 --transient 100 --cycles 100)    # 129,991 members
        ;;
    reduced)
        TESTS="${GPU_BENCH_TESTS:-0}"
        BENCH=(bench --backend gpu --members 64 --cycles 4)
        SPEEDS="$(seq -s, 2000 500 9500)"                                  # 16 speeds, rpm
        RAS="$(awk 'BEGIN { for (i = 0; i < 16; i++) printf "%s%.1f", (i ? "," : ""), 0.1 + 0.2 * i }')"
        SPEEDS_F64="$(seq -s, 2000 2000 8000)"                             # 4 speeds, rpm
        RAS_F64="0.1,0.9,1.7,2.5"
        MAP_CYCLES=(--transient 20 --cycles 10)
        ENSEMBLE=(--speed 2000:2090:10 --initial 16)
        TIME_WM=(--speed 2000:2300:100 --transient 4 --cycles 4)
        ;;
    *)
        echo "GPU_BENCH_SIZE must be full or reduced, not '$SIZE'" >&2
        exit 2
        ;;
esac

TIMINGS="$OUT/timings.txt"
printf '%-10s %9s  %s\n' step wall_s command > "$TIMINGS"

# step NAME COMMAND…: runs COMMAND under /usr/bin/time -v (where installed) and the step
# timeout, its output in $OUT/NAME.log, the time report in $OUT/NAME.time, a
# row in timings.txt; a failing step fails the script after its row is written.
step() {
    local name="$1"
    shift
    echo "== $name: $*"
    local start end status=0
    start="$(date +%s.%N)"
    local timer=()
    if [[ -x /usr/bin/time ]]; then
        timer=(/usr/bin/time -v -o "$OUT/$name.time")
    fi
    timeout "$STEP_TIMEOUT" "${timer[@]}" "$@" > "$OUT/$name.log" 2>&1 || status=$?
    end="$(date +%s.%N)"
    local command="$*"
    printf '%-10s %9.2f  %s\n' "$name" "$(awk "BEGIN { print $end - $start }")" "${command:0:160}" >> "$TIMINGS"
    tail -n 5 "$OUT/$name.log"
    if [[ "$status" != 0 ]]; then
        echo "step $name failed with status $status (see $OUT/$name.log)" >&2
        exit "$status"
    fi
}

{
    echo "date: $(date -u +%FT%TZ)"
    echo "host: $(uname -a)"
    echo "commit: $(git rev-parse HEAD 2>/dev/null || echo unknown)"
    echo "size: $SIZE"
    nproc | sed 's/^/cpus: /'
} > "$OUT/machine.txt"
if command -v nvidia-smi > /dev/null 2>&1; then
    nvidia-smi > "$OUT/nvidia-smi.txt" 2>&1 || true
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm,power.limit --format=csv \
        >> "$OUT/nvidia-smi.txt" 2>&1 || true
else
    echo "nvidia-smi not found" > "$OUT/nvidia-smi.txt"
fi

if [[ -n "${GEARSWEEP_BIN:-}" ]]; then
    BIN="$(realpath "$GEARSWEEP_BIN")"
else
    step build cargo build --release
    BIN="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/gearsweep"
fi
"$BIN" devices > "$OUT/devices.txt" 2>&1

if [[ "$TESTS" == 1 ]]; then
    step tests env GEARSWEEP_REQUIRE_GPU=1 cargo test --release --test gpu --test gpu_f64
fi
step bench "$BIN" "${BENCH[@]}" --precision f32
step bench_f64 "$BIN" "${BENCH[@]}" --precision f64
# Where the time argument's kernels read the WM terms (WmTerms, docs/PERFORMANCE.md
# "Register pressure"): the buffer is a GPU's default, the private copies
# lavapipe's. The roll argument (bench, the map) compiles the WM sum out.
TIME_SWEEP=(sweep --backend gpu --precision f32 --model improved "${TIME_WM[@]}"
    --axis surface.wm_argument=time --poincare 16 --check 0)
step wm_buffer env GEARSWEEP_WM_TERMS=buffer "$BIN" "${TIME_SWEEP[@]}"
step wm_private env GEARSWEEP_WM_TERMS=private "$BIN" "${TIME_SWEEP[@]}"
step map "$BIN" sweep --backend gpu --precision f32 --model improved --speed "$SPEEDS" --ra "$RAS" \
    "${MAP_CYCLES[@]}" --poincare 16 --check 8 --plot "$OUT/map"
step map_f64 "$BIN" sweep --backend gpu --precision f64 --model improved --speed "$SPEEDS_F64" \
    --ra "$RAS_F64" "${MAP_CYCLES[@]}" --poincare 16 --check 8 --plot "$OUT/map_f64"
step ensemble "$BIN" sweep --backend gpu --precision f32 --model improved "${ENSEMBLE[@]}" \
    --transient 20 --cycles 20 --steps-per-cycle 32 --poincare 20 --check 2 --plot "$OUT/ensemble"
echo "== done: $OUT"
cat "$TIMINGS"

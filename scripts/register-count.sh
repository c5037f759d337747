#!/usr/bin/env bash
# register-count.sh: what a real GPU compiler makes of the sweep kernel,
# without a GPU. Mesa's AMD Vulkan driver (RADV) creates a "null hardware"
# device for RADV_FORCE_FAMILY when no AMD GPU is present, and its compiler
# (ACO) builds pipelines on it; examples/kernel_registers.rs builds every
# specialisation of the kernel there and prints the driver's statistics
# (SGPRs, VGPRs, spills, scratch, code size, subgroups per SIMD). Nothing is
# dispatched (docs/PERFORMANCE.md, "Roofline", "Register pressure").
#
#   scripts/register-count.sh [KERNEL.wgsl]
#
# Environment:
#   FAMILIES    RADV families to compile for (default "navi21": RDNA 2,
#               gfx1030; Mesa 22.3 knows e.g. vega10, navi10, navi21, not navi31)
#   WAVES       subgroup sizes for compute (default "64 32": RADV's default
#               wave64, and wave32 via RADV_PERFTEST=cswave32)
#   DRIVER      radv-null (default) or system: the machine's own Vulkan
#               driver, e.g. on a real GPU whose driver exposes
#               VK_KHR_pipeline_executable_properties (FAMILIES, WAVES unused)
#   PRECISION   f32 (default) or f64: which kernel (f64 needs shaderFloat64)
#   KERNEL_REGISTERS_BIN   an already built example: skips the build
#   RADV_ICD    the RADV ICD file (default /usr/share/vulkan/icd.d/radeon_icd.x86_64.json)
set -euo pipefail
cd "$(dirname "$0")/.."
FAMILIES="${FAMILIES:-navi21}"
WAVES="${WAVES:-64 32}"
DRIVER="${DRIVER:-radv-null}"
RADV_ICD="${RADV_ICD:-/usr/share/vulkan/icd.d/radeon_icd.x86_64.json}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR"

if [[ -n "${KERNEL_REGISTERS_BIN:-}" ]]; then
    BIN="$KERNEL_REGISTERS_BIN"
else
    cargo build --release --example kernel_registers >&2
    BIN="${CARGO_TARGET_DIR:-target}/release/examples/kernel_registers"
fi

if [[ "$DRIVER" == system ]]; then
    exec "$BIN" "$@"
fi
[[ -f "$RADV_ICD" ]] || { echo "no RADV ICD at $RADV_ICD (Debian: mesa-vulkan-drivers)" >&2; exit 1; }
# The null device only exists when RADV finds no AMD GPU; the shader cache
# is off so that every pipeline is compiled.
export VK_ICD_FILENAMES="$RADV_ICD" MESA_SHADER_CACHE_DISABLE=true
for family in $FAMILIES; do
    for wave in $WAVES; do
        perftest="${RADV_PERFTEST:-}"
        [[ "$wave" == 32 ]] && perftest="${perftest:+$perftest,}cswave32"
        echo "## RADV_FORCE_FAMILY=$family, compute wave$wave"
        RADV_FORCE_FAMILY="$family" RADV_PERFTEST="$perftest" "$BIN" "$@"
        echo
    done
done

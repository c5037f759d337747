#!/usr/bin/env bash
# slurm-check.sh BINARY: proves that a sweep run as a Slurm job array equals
# the same sweep on one machine. Brings up a single-node Slurm cluster
# (scripts/slurm-local.sh), submits a 4-task array in which task K runs
# `BINARY sweep … --shard K/4`, merges the shards with `BINARY merge`, runs the
# unsharded sweep, and compares every /sweep/member and /sweep/poincare
# message of the two files byte for byte. Root on Debian; run by .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="$(realpath "${1:?usage: scripts/slurm-check.sh path/to/gearsweep}")"
WORK="$(mktemp -d)"
SWEEP=(sweep --backend cpu --speed 2000:9000:250 --transient 100 --cycles 40 --poincare 20 --check 0)

scripts/slurm-local.sh up
trap 'scripts/slurm-local.sh down' EXIT

cat > "$WORK/task.sh" <<TASK
#!/bin/bash
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
OUT="$WORK/shard_\${SLURM_ARRAY_TASK_ID}.mcap"
# A requeued task, or one whose node was lost (only OUT.partial left), resumes.
if [[ -e "\$OUT" || -e "\$OUT.partial" ]]; then
    exec "$BIN" ${SWEEP[*]} --shard "\${SLURM_ARRAY_TASK_ID}/4" --resume "\$OUT"
fi
exec "$BIN" ${SWEEP[*]} --shard "\${SLURM_ARRAY_TASK_ID}/4" --out "\$OUT"
TASK
chmod +x "$WORK/task.sh"

scripts/slurm-local.sh run-array 4 "$WORK/task.sh"
"$BIN" merge "$WORK/merged.mcap" "$WORK"/shard_*.mcap
"$BIN" "${SWEEP[@]}" --out "$WORK/full.mcap" > "$WORK/full.log"

python3 - "$WORK/merged.mcap" "$WORK/full.mcap" <<'PY'
import sys
from mcap.reader import make_reader

def members(path):
    out = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(
                topics=["/sweep/member", "/sweep/poincare"]):
            out.setdefault(channel.topic, []).append(bytes(message.data))
    return {topic: sorted(data) for topic, data in out.items()}

merged, full = members(sys.argv[1]), members(sys.argv[2])
count = len(full.get("/sweep/member", []))
if count == 0 or merged != full:
    sys.exit(f"slurm-check: the merged shards differ from the unsharded sweep ({count} members)")
print(f"slurm-check: 4 Slurm array tasks, merged: {count} members equal the unsharded sweep's, byte for byte")
PY

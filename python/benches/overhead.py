"""Overhead of a Python sweep against the same CLI sweep (docs/PERFORMANCE.md).

    python python/benches/overhead.py BIN [--backend cpu] [--speed A:B:STEP] [--repeats 5] [--out]

Runs `BIN sweep --speed A:B:STEP --transient 300 --cycles 100 --check 0`
and `gearsweep.sweep(...)` with the same grid, alternating, and prints the
median wall time of each (the CLI as a whole process, Python as the call),
the median CPU time (user + system, all threads; less disturbed by other
load on the machine than the wall time) and the overhead of Python over the
CLI in both.
"""

import argparse
import os
import resource
import statistics
import subprocess
import tempfile
import time

import gearsweep as g

parser = argparse.ArgumentParser()
parser.add_argument("bin")
parser.add_argument("--backend", default="cpu")
parser.add_argument("--repeats", type=int, default=5)
parser.add_argument("--speed", default="2000:12000:50")
parser.add_argument("--out", action="store_true", help="both write the MCAP record")
args = parser.parse_args()

SPEED = args.speed
flags = ["--speed", SPEED, "--transient", "300", "--cycles", "100", "--check", "0",
         "--backend", args.backend]
workdir = tempfile.mkdtemp()
cli, py, cli_cpu, py_cpu = [], [], [], []


def cpu_seconds(who):
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


# One Python call first: the backend (a GPU context) opens once per process.
g.sweep(axes={"speed": [2000]}, transient=10, cycles=10, check=0, backend=args.backend, progress=False)
for i in range(args.repeats):
    out = ["--out", os.path.join(workdir, f"cli{i}.mcap")] if args.out else []
    clock, cpu = time.perf_counter(), cpu_seconds(resource.RUSAGE_CHILDREN)
    subprocess.run([args.bin, "sweep", *flags, *out], check=True, capture_output=True)
    cli.append(time.perf_counter() - clock)
    cli_cpu.append(cpu_seconds(resource.RUSAGE_CHILDREN) - cpu)
    clock, cpu = time.perf_counter(), cpu_seconds(resource.RUSAGE_SELF)
    r = g.sweep(axes={"speed": SPEED}, transient=300, cycles=100, check=0, backend=args.backend,
                progress=False, out=os.path.join(workdir, f"py{i}.mcap") if args.out else None)
    py.append(time.perf_counter() - clock)
    py_cpu.append(cpu_seconds(resource.RUSAGE_SELF) - cpu)
members = len(r)
print(f"backend {args.backend} ({r.provenance.get('adapter')}), --speed {SPEED}: {members} members "
      f"x 400 cycles x 128 steps, {'with' if args.out else 'without'} the record, {args.repeats} runs each")
for what, a, b in [("wall", cli, py), ("CPU", cli_cpu, py_cpu)]:
    cli_s, py_s = statistics.median(a), statistics.median(b)
    print(f"  {what:4} CLI    median {cli_s:7.3f} s  (runs: {', '.join(f'{t:.2f}' for t in a)})")
    print(f"  {what:4} Python median {py_s:7.3f} s  (runs: {', '.join(f'{t:.2f}' for t in b)})")
    print(f"  {what:4} overhead of Python: {100 * (py_s / cli_s - 1):+.1f} %")

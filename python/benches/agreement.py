"""How far the backends and precisions agree (python/README.md, "Agreement").

    python python/benches/agreement.py [--speed A:B:STEP] [--transient N] [--cycles N]

One grid, all three models, run four ways: `sweep(backend="cpu")` (the CPU
lanes, f64), each member again alone on the scalar f64 reference
(`SweepResult.simulate(i)`), `sweep(backend="gpu")` (f32 on whatever
adapter wgpu takes; skipped without one) and `simulate(precision="f32")`
on the CPU. Prints, against the CPU sweep, how many members share its class
and the largest and median |difference| of DTE p-p (µm) and LDMF, with the
wall time of each sweep.
"""

import argparse
import time

import numpy as np

import gearsweep as g

parser = argparse.ArgumentParser()
parser.add_argument("--speed", default="2000:12000:1000")
parser.add_argument("--transient", type=int, default=None)
parser.add_argument("--cycles", type=int, default=None)
args = parser.parse_args()
run = dict(transient=args.transient, cycles=args.cycles)

clock = time.monotonic()
cpu = g.sweep(axes={"speed": args.speed}, model="all", backend="cpu", check=0, progress=False, **run)
c = cpu.config["run"]
print(f"{c['transient_cycles']} + {c['recorded_cycles']} cycles of {c['steps_per_cycle']} steps")
print(f"cpu sweep: {len(cpu)} members in {time.monotonic() - clock:.1f} s ({cpu.provenance['adapter']})")


def compare(name, dte_pp, ldmf, seconds, classes=None, points=None):
    print(f"{name}  ({seconds:.1f} s)")
    for model in ("traditional", "compared", "improved"):
        mine = cpu.flat["model"] == model
        d_pp = np.abs(dte_pp - cpu.flat["dte_pp_um"])[mine]
        d_ldmf = np.abs(ldmf - cpu.flat["ldmf"])[mine]
        alike = ""
        if classes is not None:
            alike = f"class alike {int(np.sum(classes[mine] == cpu.flat['class'][mine]))}/{int(mine.sum())}; "
        if points is not None:
            same = sum(np.array_equal(p, q, equal_nan=True)
                       for p, q in zip(points[mine], cpu.flat["poincare_q_um"][mine]))
            alike = f"last {points.shape[1]} Poincaré points equal {same}/{int(mine.sum())}; "
        exact = int(np.sum(d_pp == 0))
        print(f"  {model:<12} {alike}DTE p-p equal {exact}/{int(mine.sum())}, |Δ| max {np.nanmax(d_pp):.3g} µm,"
              f" median {np.nanmedian(d_pp):.3g}; |ΔLDMF| max {np.nanmax(d_ldmf):.3g}")


def alone(precision):
    clock = time.monotonic()
    runs = [cpu.simulate(i, precision=precision) for i in range(len(cpu))]
    return (np.array([s.summary["dte_pp_um"] for s in runs]), np.array([s.summary["ldmf"] for s in runs]),
            time.monotonic() - clock, None,
            np.array([s.poincare_q_um[-cpu.flat["poincare_q_um"].shape[1]:] for s in runs]))


compare("each member alone, scalar f64 reference: cpu.simulate(i)", *alone("f64"))
compare("each member alone, f32: cpu.simulate(i, precision='f32')", *alone("f32"))
try:
    clock = time.monotonic()
    gpu = g.sweep(axes={"speed": args.speed}, model="all", backend="gpu", check=0, progress=False, **run)
    compare(f"sweep(backend='gpu'), f32 on {gpu.provenance['adapter']}", gpu.flat["dte_pp_um"],
            gpu.flat["ldmf"], time.monotonic() - clock, classes=gpu.flat["class"])
except g.GearsweepError as error:
    print(f"gpu sweep: {error}")

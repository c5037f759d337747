"""Checked by mypy against the stubs (.ci/run), not run by pytest: the
calls a researcher writes type-check, and a wrong one would not."""

import numpy as np

import gearsweep as g

r: g.SweepResult = g.sweep(axes={"speed": (2000, 3000, 100), "ra": [0.6, 0.8]}, model="all", backend="cpu")
ldmf: np.ndarray = r.ldmf
run: g.Simulation = r.simulate(0, transient=0)
again = g.simulate(model="traditional", speed=2500, initial_state=run.start_state)
listed = g.sweep(points=[{"speed": 2000, "ra": 0.6}], progress=False)
shape: tuple = listed.shape
read = g.read("sweep.mcap")
defaults = g.config({"run": {"speed_rpm": 2500}})
fig = g.plot.map(r, "ldmf", model="improved", cmap="magma")
fig.savefig("ldmf.png")
g.plot.bifurcation(g.sweep(axes={"speed": (2000, 3000, 100)}), s=2)
g.plot.poincare(run, ax=fig.axes[0])

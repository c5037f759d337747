"""gearsweep.plot on the Agg backend: each figure holds what the result
recorded (every Poincaré point a dot, every cell of a map its member's
value), in the CLI's colours read from the Rust tables, labelled with the
quantity table's names and units; bad arguments are refused naming the
argument; nothing calls plt.show()."""

import numpy as np
import pytest

import gearsweep as g
from gearsweep import _native
from gearsweep._quantities import QUANTITIES
from test_api import SHORT

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import CenteredNorm, to_hex  # noqa: E402

from gearsweep import plot  # noqa: E402

SPEEDS = (2000, 4000, 500)


@pytest.fixture(autouse=True)
def no_show(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("gearsweep.plot called plt.show()")

    monkeypatch.setattr(plt, "show", refuse)
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def line():
    """5 speeds × 3 models."""
    return g.sweep(axes={"speed": SPEEDS}, model="all", backend="cpu", progress=False, poincare=20, **SHORT)


@pytest.fixture(scope="module")
def grid():
    """3 speeds × 2 Ra × 2 models, with the LLE."""
    return g.sweep(axes={"speed": [2000, 3000, 4000], "ra": [0.4, 1.2]}, model=["traditional", "improved"],
                   backend="cpu", progress=False, lyapunov=True, **SHORT)


@pytest.fixture(scope="module")
def ensemble():
    """20 starts at 5000 rpm: two quasi-periodic attractors and a chaotic one
    (with 300 + 100 cycles; 20 + 20 leave every start unresolved)."""
    return g.sweep(axes={"speed": [5000]}, initial_grid="-25:25:5,-150:150:4", backend="cpu",
                   progress=False, lyapunov=True, cycles=100, transient=300)


def scatter_points(ax):
    return sum(len(c.get_offsets()) for c in ax.collections)


def finite_points(result, rows):
    return int(np.isfinite(result.flat["poincare_q_um"][rows]).sum())


def test_the_colours_come_from_the_rust_tables():
    classes = dict(_native.class_colours(32))
    assert sorted(classes) == list(range(38))
    assert classes[0] == _native.fixed_colours()["missing"]
    # Period-n by octave: 3 and 4 share a colour, 2 and 3 do not.
    assert classes[3] == classes[4] != classes[2]
    # A basin's first attractor takes its class's colour; the second of a
    # class a shade of it, named apart.
    (first, c1), (second, c2), (third, c3) = _native.attractor_colours(["chaotic", "chaotic", "period-1"], 32)
    assert (first, second, third) == ("chaotic", "chaotic #2", "period-1")
    assert c1 == classes[34] and c3 == classes[1] and c2 not in (c1, c3)
    assert plot.class_colours(32) == classes
    with pytest.raises(g.InvalidParameterError, match="parameter period_limit = 0"):
        plot.class_colours(0)
    with pytest.raises(_native.InvalidParameterError, match=r"parameter classes\[0\] = \"wobbly\""):
        _native.attractor_colours(["wobbly"], 32)


def test_bifurcation_panels_hold_every_poincare_point_in_the_model_colours(line):
    fig = plot.bifurcation(line)
    assert isinstance(fig, matplotlib.figure.Figure)
    assert len(fig.axes) == 3
    models = line.flat["model"]
    for ax, model in zip(fig.axes, line.models):
        assert ax.get_title(loc="left") == f"{model} model"
        assert scatter_points(ax) == finite_points(line, models == model) > 0
        (dots,) = ax.collections
        assert {to_hex(c) for c in dots.get_facecolors()} == {_native.fixed_colours()[model]}
    assert fig.get_supylabel() == "DTE q at the Poincaré section (µm)"
    assert fig.axes[-1].get_xlabel() == "gear 1 speed (rpm)"


def test_bifurcation_on_a_given_axes_overlays_the_models_with_a_legend(line):
    fig, ax = plt.subplots()
    assert plot.bifurcation(line, ax=ax, s=4) is fig
    assert [t.get_text() for t in ax.get_legend().get_texts()] == line.models
    assert scatter_points(ax) == finite_points(line, slice(None))
    assert all(c.get_sizes()[0] == 4 for c in ax.collections)
    assert ax.get_ylabel() == "DTE q at the Poincaré section (µm)"


def test_bifurcation_needs_one_swept_axis(grid):
    with pytest.raises(g.InvalidParameterError, match="parameter result"):
        plot.bifurcation(grid)
    with pytest.raises(ValueError, match="parameter axis = 'speed'"):
        plot.bifurcation(grid, axis="speed")
    with pytest.raises(ValueError, match="parameter axis = 'nope'"):
        plot.bifurcation(grid, axis="nope")


def test_the_class_map_uses_the_cli_colours_and_names_the_classes_present(grid):
    fig = plot.map(grid, "class")
    limit = plot.period_limit(grid)
    colours = dict(_native.class_colours(limit))
    codes = grid.class_code  # (model, speed, ra)
    for i, ax in enumerate(fig.axes[:2]):
        (quad,) = ax.collections
        # Cell (iy = ra, ix = speed) in the colour of its member's class.
        shown = [to_hex(c) for c in quad.to_rgba(quad.get_array().ravel())]
        assert shown == [colours[int(c)] for c in codes[i].T.ravel()]
        assert ax.get_xlabel() == "gear 1 speed (rpm)"
    assert fig.axes[0].get_ylabel() == "roughness Ra (µm)"
    legend = fig.axes[1].get_legend()
    expected = _native.class_legend_of(codes.ravel().astype(float).tolist(), limit)
    assert [t.get_text() for t in legend.get_texts()] == [name for name, _ in expected]
    assert [to_hex(h.get_facecolor()) for h in legend.legend_handles] == [c for _, c in expected]
    present = {grid.flat["class"][k].split(" (")[0] for k in range(len(grid))}
    assert all(any(name in text for text, _ in expected) for name in present if not name.startswith("period"))


def test_a_continuous_map_has_a_colour_bar_with_the_long_name_and_units(grid):
    fig = plot.map(grid, "dte_pp_um", model="improved")
    main, bar = fig.axes
    units, long_name = QUANTITIES["dte_pp_um"]
    assert bar.get_ylabel() == f"{long_name} (µm)" and units == "um"
    (quad,) = main.collections
    values = grid.dte_pp_um[grid.models.index("improved")]
    np.testing.assert_array_equal(quad.get_array().ravel(), values.T.ravel())
    assert quad.norm.vmin == values.min() and quad.norm.vmax == values.max()
    assert plot.map(grid, "ldmf").axes[-1].get_ylabel() == QUANTITIES["ldmf"][1]


def test_the_lle_map_is_diverging_about_zero_with_the_chaotic_outlined(grid):
    fig = plot.map(grid, "lyapunov_per_second")
    quad = fig.axes[0].collections[0]
    assert isinstance(quad.norm, CenteredNorm) and quad.norm.vcenter == 0
    assert quad.get_cmap().name.startswith("RdBu_r")
    assert fig.axes[-1].get_ylabel() == "largest Lyapunov exponent (1/s)"
    chaotic = grid.class_code == plot.period_limit(grid) + 2
    outlined = [len(ax.collections) == 2 for ax in fig.axes[:2]]
    assert outlined == [bool(c.any()) for c in chaotic]


def test_the_lle_map_of_a_sweep_without_it_says_so():
    r = g.sweep(axes={"speed": [2000, 3000], "ra": [0.4, 1.2]}, model="traditional", backend="cpu",
                progress=False, **SHORT)
    with pytest.raises(g.GearsweepError, match="lyapunov=True"):
        plot.map(r, "lyapunov_per_cycle")


def test_bad_map_arguments_name_the_argument(line, grid):
    with pytest.raises(g.InvalidParameterError, match="parameter quantity = 'wobble'.*ldmf"):
        plot.map(grid, "wobble")
    with pytest.raises(ValueError, match="parameter quantity = 'poincare_q_um'"):
        plot.map(grid, "poincare_q_um")
    with pytest.raises(ValueError, match="parameter result.*two axes"):
        plot.map(line, "ldmf")
    with pytest.raises(ValueError, match="parameter model = 'compared'"):
        plot.map(grid, "ldmf", model="compared")
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="parameter model = None"):
        plot.map(grid, "ldmf", ax=ax)
    with pytest.raises(ValueError, match="parameter x = 'dim'"):
        plot.map(grid, "ldmf", x="dim")


def test_basins_paint_each_start_in_its_attractor_class_colour(ensemble):
    fig = plot.basins(ensemble)
    (ax,) = fig.axes
    (quad,) = ax.collections
    image, classes, fractions = ensemble.basins(0)
    assert quad.get_array().shape == image.shape == (4, 5)
    p = ensemble.attractors[0]
    limit = plot.period_limit(ensemble)
    colours = dict(_native.class_colours(limit))
    codes = [int(ensemble.flat["class_code"][m]) for m in p["first_members"]]
    assert len(set(codes)) > 1, "the ensemble should reach attractors of different classes"
    largest = int(np.argmax(p["start_counts"]))
    shown = quad.to_rgba(quad.get_array())
    # Every start in the colour of the class of the attractor it reached (no
    # two attractors here share a label, so none takes a shade).
    assert len(set(classes)) == len(classes)
    for a, code in enumerate(codes):
        assert {to_hex(c) for c in shown[image == a]} == {colours[code]}, classes[a]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts[0].startswith(classes[largest]) and texts[0].endswith(f"{100 * fractions[largest]:.1f} %")
    assert len(texts) == len(classes)
    assert ax.get_xlabel() == "initial Δr from the static equilibrium (µm)"
    assert ax.get_ylabel() == "initial Δr′ (µm per mesh period)"


def test_basins_need_an_initial_grid(line, ensemble):
    with pytest.raises(ValueError, match="parameter result.*initial_grid"):
        plot.basins(line)
    with pytest.raises(ValueError, match="parameter point = 5"):
        plot.basins(ensemble, point=5)


def test_a_poincare_section_holds_every_point_scaled_to_their_count(line):
    run = g.simulate(model="improved", speed=2000, **SHORT)
    fig = plot.poincare(run)
    (dots,) = fig.axes[0].collections
    assert len(dots.get_offsets()) == int(np.isfinite(run.poincare_q_um).sum()) > 0
    assert dots.get_sizes()[0] == plot.poincare_style(len(dots.get_offsets()))["s"]
    assert fig.axes[0].get_ylabel() == "DTE rate q′ at the Poincaré section (m/s)"
    fig = plot.poincare(line, member=3)
    (dots,) = fig.axes[0].collections
    assert len(dots.get_offsets()) == finite_points(line, 3)
    code = int(line.flat["class_code"][3])
    assert to_hex(dots.get_facecolors()[0]) == dict(_native.class_colours(plot.period_limit(line)))[code]
    few, many = plot.poincare_style(1), plot.poincare_style(10_000)
    assert few["s"] > many["s"] and few["alpha"] > many["alpha"]
    with pytest.raises(ValueError, match="parameter member = None"):
        plot.poincare(line)
    with pytest.raises(ValueError, match="parameter member = 99"):
        plot.poincare(line, member=99)
    with pytest.raises(TypeError, match="Simulation or a SweepResult"):
        plot.poincare("sweep.mcap")


def test_continuation_branches_are_overlaid_in_the_cli_branch_colours():
    r = g.sweep(axes={"speed": (2000, 3000, 500)}, continuation="both", backend="cpu", progress=False, **SHORT)
    fig = plot.bifurcation(r)
    (ax,) = fig.axes
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["up", "down"]
    palette = _native.branch_colours()
    for b, dots in enumerate(ax.collections):
        assert len(dots.get_offsets()) == finite_points(r, r.flat["branch"] == b) > 0
        assert to_hex(dots.get_facecolors()[0]) == palette[b]


def test_at_fixes_the_other_dimensions_of_a_map():
    r = g.sweep(axes={"speed": [2000, 3000], "ra": [0.4, 1.2]}, initial=2, backend="cpu", progress=False, **SHORT)
    assert r.dims == ("speed", "ra", "start")
    with pytest.raises(ValueError, match="parameter at = None"):
        plot.map(r, "ldmf")
    with pytest.raises(ValueError, match=r"parameter at = \{'start': 2\}"):
        plot.map(r, "ldmf", at={"start": 2})
    fig = plot.map(r, "ldmf", at={"start": 1})
    (quad,) = fig.axes[0].collections
    np.testing.assert_array_equal(quad.get_array().ravel(), r.ldmf[..., 1].T.ravel())

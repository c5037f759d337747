"""Figures of gearsweep results as matplotlib figures you can restyle: the
bifurcation diagram of a speed sweep, a map of any member quantity over two
axes, the basins of an `initial_grid=` ensemble and a Poincaré section.

    import gearsweep as g
    from gearsweep import plot
    r = g.sweep(axes={"speed": (2000, 6000, 50)}, model="all")
    fig = plot.bifurcation(r)                 # one panel per model
    fig.savefig("bifurcation.png", dpi=200)

Each function takes an optional `ax=` (a matplotlib Axes to draw in) and
returns the Figure; none calls `plt.show()`. Keyword arguments past the
named ones go to the matplotlib call that draws the data (`scatter`,
`pcolormesh`), so `s=`, `alpha=`, `cmap=`, `norm=`, `rasterized=` override
the defaults.

The class, attractor, model and missing-value colours are the CLI's own
(`gearsweep._native.class_colours()` and friends read them from the Rust
tables of `gearsweep plot`'s figures, src/output/colour.rs); the labels'
names and units come from the table `to_xarray()` uses
(`gearsweep.QUANTITIES`). matplotlib is an optional dependency:
`pip install 'gearsweep[plot]'`.
"""

from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple, cast

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

from . import _native
from ._native import GearsweepError
from ._quantities import attrs, key_attrs

__all__ = ["bifurcation", "map", "basins", "poincare", "class_colours", "label"]

#: CF units as a figure prints them.
_UNIT_TEXT = {"um": "µm", "m s-1": "m/s", "s-1": "1/s", "degree": "°", "kg m2": "kg m²",
              "N m-1": "N/m", "N s m-1": "N s/m"}
#: A class's offset above `analysis.period_limit` in `class_code`.
_CLASS_OFFSETS = {"quasi-periodic": 1, "chaotic": 2, "aperiodic": 3, "diverged": 4, "unresolved": 5}
#: Member fields that are no quantity to map.
_NOT_MAPPED = ("index", "model", "class", "axis_values", "start_offsets", "poincare_q_um",
               "poincare_rate_m_per_s", "spectrum_um")
_LLE = ("lyapunov_per_cycle", "lyapunov_per_second")
#: The CLI's dots: 0.45 pt radius on a bifurcation diagram, 0.9 − 0.3 i
#: for branch i of an overlay (matplotlib's `s` is the area in pt²).
_DOT_PT = 0.45


def _invalid(name, value, allowed):
    from . import InvalidParameterError

    return InvalidParameterError(f"invalid parameter {name} = {value!r}: {allowed}")


def _checked(function, *args):
    """A native call, its refusals as `gearsweep.InvalidParameterError`."""
    from . import _call

    return _call(function, *args)


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - the extra is missing
        raise ImportError("gearsweep.plot needs matplotlib: pip install 'gearsweep[plot]'") from error
    return plt


def _subplots(nrows=1, ncols=1, **kwargs):
    plt = _pyplot()
    width = 6.4 if ncols == 1 else 4.2 * ncols
    height = 4.0 if nrows == 1 else 2.2 * nrows + 0.8
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, figsize=(width, height),
                             layout="constrained", **kwargs)
    return fig, list(axes.ravel())


def label(name: Optional[str] = None, *, units: Optional[str] = None,
          long_name: Optional[str] = None) -> str:
    """An axis or colour-bar label, "long_name (units)", from the quantity
    table (`gearsweep.QUANTITIES`, the xarray attrs) or as given; no unit
    for a dimensionless number."""
    a = attrs(name or "", units=units, long_name=long_name)
    unit = a.get("units", "")
    shown = _UNIT_TEXT.get(unit, unit)
    return a["long_name"] if shown in ("", "1") else f"{a['long_name']} ({shown})"


def _figure_of(ax: "Axes") -> "Figure":
    """The figure holding `ax` (a SubFigure where `ax` is in one)."""
    return cast("Figure", ax.figure)


def _fixed():
    return _native.fixed_colours()


def period_limit(result: Any) -> int:
    """`analysis.period_limit` of a result: its configuration's, else
    from a member that is not periodic (`class_code` − the class's offset),
    else the default."""
    limit = ((getattr(result, "config", None) or {}).get("analysis") or {}).get("period_limit")
    if limit:
        return int(limit)
    for name, code in zip(result.flat["class"], result.flat["class_code"]):
        offset = _CLASS_OFFSETS.get(str(name).split(" (")[0])
        if offset:
            return int(code) - offset
    from . import config

    return int(config()["analysis"]["period_limit"])


def class_colours(limit: int = 32) -> Dict[int, str]:
    """The CLI's figure colour of every class code up to `limit` + 5, as
    "#rrggbb" by code (from the Rust table)."""
    return dict(_checked(_native.class_colours, limit))


def _axis_label(result, name):
    a = next(a for a in result.grid["axes"] if a["key"] == result.keys[name])
    return label(**_key_label(a))


def _key_label(a):
    k = key_attrs(a["key"], a["label"], a["unit"], bool(a["words"]))
    return {"long_name": k["long_name"], "units": k.get("units", "")}


def _varied_axis(result, axis):
    """The one axis a bifurcation diagram runs along."""
    names = list(result.keys)
    if axis is not None and axis not in names:
        raise _invalid("axis", axis, f"allowed one of the result's axes: {', '.join(names) or 'none'}")
    varied = [n for n in names if len(np.unique(result.axes[n])) > 1]
    if axis is not None:
        if not set(varied) <= {axis}:
            raise _invalid("axis", axis, f"allowed the only axis that varies (this result varies "
                                         f"{', '.join(varied)})")
        return axis
    if len(varied) != 1:
        raise _invalid("result", f"<SweepResult over {', '.join(varied) or 'no axis'}>",
                       "allowed a sweep along one axis (name it with axis= when the others hold one value)")
    return varied[0]


def bifurcation(result: Any, *, axis: Optional[str] = None, ax: Optional["Axes"] = None,
                **scatter: Any) -> "Figure":
    """The bifurcation diagram: every member's recorded Poincaré q against
    the swept value, as the CLI's `bifurcation` figure draws it: one panel
    per model sharing the axes, in the model's colour (on a given `ax`, all
    models on it with a legend). With continuation the branches are overlaid
    in the CLI's branch colours (`bifurcation_overlay`); several starts per
    point are drawn together. `axis` names the swept axis when the result
    has several (the others must hold one value)."""
    name = _varied_axis(result, axis)
    slot = list(result.keys).index(name)
    x_all = result.flat["axis_values"][:, slot].astype(float)
    q_all = result.flat["poincare_q_um"]
    models = [m for m in result.models if np.any(result.flat["model"] == m)]
    if ax is None:
        fig, panels = _subplots(len(models), 1, sharex=True, sharey=True)
        fig.suptitle("Bifurcation diagrams (Poincaré points of q)")
    else:
        fig, panels = _figure_of(ax), [ax] * len(models)
    colours = _fixed()
    branches = list(result.grid.get("branches") or [])
    overlay = ax is not None and len(models) > 1
    for model, panel in zip(models, panels):
        mine = result.flat["model"] == model
        if branches:
            palette = _native.branch_colours()
            groups = [(f"{model} {b}" if overlay else b, result.flat["branch"] == i, palette[i % len(palette)])
                      for i, b in enumerate(branches)]
        else:
            groups = [(model if overlay else None, np.ones_like(mine), colours[model])]
        for i, (text, where, colour) in enumerate(groups):
            rows = mine & where
            x = np.repeat(x_all[rows], q_all.shape[1])
            q = q_all[rows].ravel()
            keep = np.isfinite(q)
            radius = 0.9 - 0.3 * i if len(groups) > 1 else _DOT_PT
            style = {"s": (2 * radius) ** 2, "c": colour, "linewidths": 0, "rasterized": True, **scatter}
            panel.scatter(x[keep], q[keep], label=text, **style)
        if ax is None:
            panel.set_title(f"{model} model", loc="left", fontsize="small")
        if ax is not None:
            panel.set_ylabel(label("poincare_q_um", long_name="DTE q at the Poincaré section"))
        if branches or overlay:
            panel.legend(markerscale=4, fontsize="small")
    if ax is None:
        fig.supylabel(label("poincare_q_um", long_name="DTE q at the Poincaré section"))
    panels[-1].set_xlabel(_axis_label(result, name))
    if name in result.words:
        panels[-1].set_xticks(range(len(result.words[name])), result.words[name])
    return fig


def _select(result, values, dims, at):
    """`values` (shaped by `dims`) at the positions or values `at` names."""
    for dim, wanted in (at or {}).items():
        if dim not in dims:
            raise _invalid("at", {dim: wanted}, f"allowed a dimension of the result: {', '.join(dims)}")
        coords = np.asarray(result.coords[dim])
        if isinstance(wanted, str) or not isinstance(wanted, (int, np.integer)):
            hits = np.flatnonzero(coords == wanted) if coords.dtype.kind in "OUS" else np.flatnonzero(
                np.isclose(coords.astype(float), float(wanted)))
            if not len(hits):
                raise _invalid("at", {dim: wanted}, f"allowed a value of {dim}: {list(coords)}")
            wanted = int(hits[0])
        if not 0 <= wanted < len(coords):
            raise _invalid("at", {dim: wanted}, f"allowed a position 0 to {len(coords) - 1} along {dim}")
        axis = dims.index(dim)
        values = np.take(values, wanted, axis=axis)
        dims = dims[:axis] + dims[axis + 1:]
    return values, dims


def _map_quantity(result, quantity):
    if quantity == "class":
        quantity = "class_code"
    column = result.flat.get(quantity) if isinstance(quantity, str) else None
    if column is None or quantity in _NOT_MAPPED or column.ndim != 1 or column.dtype.kind not in "biuf":
        allowed = sorted(["class"] + [k for k, v in result.flat.items()
                                      if k not in _NOT_MAPPED and v.ndim == 1 and v.dtype.kind in "biuf"])
        raise _invalid("quantity", quantity, f"allowed a member quantity: {', '.join(allowed)}")
    return quantity


def _map_grid(result, quantity, x, y, at):
    """(values shaped (models, ny, nx), x name, y name)."""
    if result.listed or not result.complete:
        what = "listed points" if result.listed else "an incomplete grid"
        raise _invalid("result", f"<SweepResult of {what}>", "allowed a complete grid over two axes")
    values, dims = _select(result, result.column(quantity).astype(float), result.dims, at)
    if "model" not in dims:
        values, dims = values[np.newaxis], ("model",) + dims
    rest = [d for d in dims if d != "model"]
    if len(rest) != 2 or any(d not in result.keys for d in rest):
        what = f"<SweepResult over {', '.join(rest) or 'one point'}>"
        if len(rest) < 2:
            raise _invalid("result", what, "allowed a sweep over two axes (this one has fewer)")
        raise _invalid("at", at, f"allowed positions fixing all but two axes of {', '.join(rest)}")
    x = rest[0] if x is None else x
    y = ([d for d in rest if d != x] or [None])[0] if y is None else y
    for name, value in (("x", x), ("y", y)):
        if value not in rest or x == y:
            raise _invalid(name, value, f"allowed one of {', '.join(rest)} (x and y apart)")
    order = [dims.index("model"), dims.index(y), dims.index(x)]
    return np.transpose(values, order), x, y


def _centres(result, name):
    values = np.asarray(result.coords[name])
    return np.arange(len(values), dtype=float) if values.dtype.kind in "OUS" else values.astype(float)


def _outline(ax, xs, ys, inside, **style):
    """The cell borders between `inside` and the rest (the CLI's outline of
    the chaotic members on its LLE map)."""
    from matplotlib.collections import LineCollection

    def edges(v):
        if len(v) == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])

    xe, ye = edges(xs), edges(ys)
    padded = np.pad(inside, 1)
    segments = []
    for iy, ix in zip(*np.nonzero(inside)):
        x0, x1, y0, y1 = xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]
        if not padded[iy + 1, ix]:
            segments.append([(x0, y0), (x0, y1)])
        if not padded[iy + 1, ix + 2]:
            segments.append([(x1, y0), (x1, y1)])
        if not padded[iy, ix + 1]:
            segments.append([(x0, y0), (x1, y0)])
        if not padded[iy + 2, ix + 1]:
            segments.append([(x0, y1), (x1, y1)])
    ax.add_collection(LineCollection(segments, **{"colors": "k", "linewidths": 0.9, **style}))


def _class_scale(result, values):
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    limit = period_limit(result)
    table = _native.class_colours(limit)
    cmap = ListedColormap([c for _, c in table], name="gearsweep_classes").with_extremes(
        bad=_fixed()["missing"])
    norm = BoundaryNorm(np.arange(len(table) + 1) - 0.5, len(table))
    legend = [Patch(facecolor=c, edgecolor="none", label=text)
              for text, c in _native.class_legend_of(values.ravel().tolist(), limit)]
    return cmap, norm, legend


def map(result: Any, quantity: str, *, x: Optional[str] = None, y: Optional[str] = None,
        model: Optional[str] = None, at: Optional[Dict[str, Any]] = None, ax: Optional["Axes"] = None,
        **mesh: Any) -> "Figure":
    """A map of member quantity `quantity` (`ldmf`, `back_share`,
    `dte_pp_um`, `lyapunov_per_cycle`, `class`, …) over the sweep's two
    axes (`x`, `y`: the first and the second by default), one panel per
    model (or `model=` one of them, which a given `ax` needs with several).
    The classes take the CLI's colours with the legend of those present;
    the LLE is diverging (blue–white–red) centred on 0 with the members
    classed chaotic outlined; any other quantity viridis with a colour bar
    labelled with its long name and units. No value (NaN): the CLI's grey.
    `at` fixes the other dimensions (`{"start": 0}`, `{"dim": 1.3}`: a
    position or a value)."""
    from matplotlib import colormaps
    from matplotlib.colors import CenteredNorm

    quantity = _map_quantity(result, quantity)
    values, x, y = _map_grid(result, quantity, x, y, at)
    models = result.models if "model" in result.dims else result.models[:1]
    if model is not None:
        if model not in models:
            raise _invalid("model", model, f"allowed one of the result's models: {', '.join(models)}")
        values, models = values[[models.index(model)]], [model]
    if ax is not None and len(models) > 1:
        raise _invalid("model", model, f"allowed one of {', '.join(models)} when ax= is given")
    if quantity in _LLE and not np.isfinite(values).any():
        raise GearsweepError(f"map of {quantity}: the LLE was not computed (sweep with lyapunov=True)")
    if ax is None:
        fig, panels = _subplots(1, len(models), sharex=True, sharey=True)
    else:
        fig, panels = _figure_of(ax), [ax]
    legend, missing = None, _fixed()["missing"]
    if quantity == "class_code":
        cmap, norm, legend = _class_scale(result, values)
        style = {"cmap": cmap, "norm": norm}
    elif quantity in _LLE:
        # Blue (negative) – white (0) – red: ColorBrewer's RdBu, as the CLI's.
        halfrange = float(np.nanmax(np.abs(values))) or 1.0
        style = {"cmap": colormaps["RdBu_r"].with_extremes(bad=missing), "norm": CenteredNorm(0.0, halfrange)}
    else:
        finite = values[np.isfinite(values)]
        lo, hi = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
        style = {"cmap": colormaps["viridis"].with_extremes(bad=missing), "vmin": lo,
                 "vmax": hi if hi > lo else lo + 1.0}
    style = {"shading": "nearest", **style, **mesh}
    xs, ys = _centres(result, x), _centres(result, y)
    chaotic = None
    if quantity in _LLE:
        codes, _, _ = _map_grid(result, "class_code", x, y, at)
        codes = codes if model is None else codes[[result.models.index(model)]]
        chaotic = codes == period_limit(result) + _CLASS_OFFSETS["chaotic"]
    for i, (name, panel) in enumerate(zip(models, panels)):
        quad = panel.pcolormesh(xs, ys, np.ma.masked_invalid(values[i]), **style)
        if chaotic is not None and chaotic[i].any():
            _outline(panel, xs, ys, chaotic[i], label="classed chaotic")
        panel.set_title(f"{name} model", loc="left", fontsize="small")
        panel.set_xlabel(_axis_label(result, x))
        for name_, setter in ((x, panel.set_xticks), (y, panel.set_yticks)):
            if name_ in result.words:
                setter(range(len(result.words[name_])), result.words[name_])
    panels[0].set_ylabel(_axis_label(result, y))
    if legend is not None:
        panels[-1].legend(handles=legend, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                          fontsize="small", title="class")
    else:
        bar = fig.colorbar(quad, ax=panels)
        bar.set_label(label(quantity))
        if chaotic is not None and chaotic.any():
            panels[-1].legend(loc="best", fontsize="small")
    return fig


#: A basin start that reached no attractor, and one that did not arrive
#: (`/sweep/attractors`' basin values).
_UNPLACED, _NO_START = 2**16 - 2, 2**16 - 1


def basin_slots(result: Any, point: int = 0) -> Tuple["np.ndarray", List[str], List[str]]:
    """The CLI's basin figure of parameter point `point` as numbers: the
    colour slot of each start ((r′ values × r values), NaN where no start
    arrived), each slot's legend text ("chaotic #2, 5.0 %") and its colour.
    The seven largest basins take a slot each in order of size, in their
    class's colour (a second or third attractor of a class a shade of it);
    the rest and the starts placed in none share "others"."""
    if "start_r_um" not in result.grid:
        raise _invalid("result", "<SweepResult without initial_grid=>", "allowed a sweep with initial_grid=")
    if isinstance(point, bool) or not isinstance(point, (int, np.integer)) or not (
            0 <= point < len(result.attractors)):
        raise _invalid("point", point, f"allowed 0 to {len(result.attractors) - 1}")
    p = result.attractors[point]
    counts, classes = list(p["start_counts"]), list(p["classes"])
    own = len(_native.branch_colours()) - 1
    by_size = sorted(range(len(classes)), key=lambda a: -counts[a])
    named = _checked(_native.attractor_colours, [classes[a] for a in by_size[:own]], period_limit(result))
    slot_of = np.full(max(len(classes), 1), own, dtype=float)
    for rank, a in enumerate(by_size[:own]):
        slot_of[a] = rank
    basin = np.asarray(p["basin"], dtype=np.int64)
    cells = np.where(basin == _NO_START, np.nan, own).astype(float)
    placed = basin < _UNPLACED
    cells[placed] = slot_of[basin[placed]]
    nr, nv = len(result.grid["start_r_um"]), len(result.grid["start_rate"])
    starts = max(int(p["starts"]), 1)
    legend = [f"{name}, {100 * counts[a] / starts:.1f} %" for (name, _), a in zip(named, by_size)]
    colours = [c for _, c in named]
    small = sum(counts[a] for a in by_size[own:]) + int(np.sum(basin == _UNPLACED))
    if small:
        legend.append(f"others, {100 * small / starts:.1f} %")
        colours.append(_fixed()["others"])
    return cells.reshape(nr, nv).T, legend, colours


def basins(result: Any, point: int = 0, *, ax: Optional["Axes"] = None, **mesh: Any) -> "Figure":
    """The basins of attraction of parameter point `point` of an
    `initial_grid=` sweep, as the CLI's `basins_<model>_<point>` figure:
    each start's cell in its attractor's colour (the CLI's attractor
    colours: the class's colour, a second attractor of one class lighter, a
    third darker), the legend naming each attractor and its share of the
    starts, grey where no start arrived."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    cells, legend, colours = basin_slots(result, point)
    fixed = _fixed()
    own = len(_native.branch_colours()) - 1
    table = (colours[:own] + [fixed["others"]] * own)[:own] + [fixed["others"]]
    cmap = ListedColormap(table, name="gearsweep_basins").with_extremes(bad=fixed["no_start"])
    if ax is None:
        fig, (ax,) = _subplots()
    fig = _figure_of(ax)
    ax.pcolormesh(np.asarray(result.grid["start_r_um"], float),
                         np.asarray(result.grid["start_rate"], float), np.ma.masked_invalid(cells),
                         **{"shading": "nearest", "cmap": cmap,
                            "norm": BoundaryNorm(np.arange(own + 2) - 0.5, own + 1), **mesh})
    labels = result.grid.get("start_grid_labels") or [f"initial {c}" for c in result.grid["start_grid_over"]]
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    p = result.attractors[point]
    where = ", ".join(f"{name} {value:g}" for name, value in zip(result.keys, p["axis_values"])
                      if len(np.unique(result.axes[name])) > 1)
    ax.set_title(f"Basins of attraction, {p['model']} model" + (f", {where}" if where else ""),
                 fontsize="medium")
    ax.legend(handles=[Patch(facecolor=c, edgecolor="none", label=t) for t, c in zip(legend, colours)],
              loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    return fig


def poincare_style(count: int) -> Dict[str, float]:
    """Dot area (pt²) and opacity for `count` points: a period-1 point
    large and opaque, a chaotic cloud of thousands small and see-through
    (s = 900/n within 1…36, alpha = 30/√n within 0.15…1)."""
    n = max(int(count), 1)
    return {"s": float(np.clip(900.0 / n, 1.0, 36.0)), "alpha": float(np.clip(30.0 / np.sqrt(n), 0.15, 1.0))}


def poincare(result_or_simulation: Any, *, member: Optional[int] = None, ax: Optional["Axes"] = None,
             **scatter: Any) -> "Figure":
    """The Poincaré section (q, q′ once per mesh period) of a `Simulation`
    or of member `member` of a `SweepResult` (its last recorded points),
    dot size and opacity scaled to the number of points
    (`poincare_style`); a member in its class's colour, a simulation in its
    model's."""
    from . import Simulation, SweepResult

    obj = result_or_simulation
    fixed = _fixed()
    if isinstance(obj, Simulation):
        q, rate = obj.poincare_q_um, obj.poincare_rate_m_per_s
        model = ((obj.config or {}).get("run") or {}).get("model", "")
        colour = fixed.get(model, "k")
        title = f"Poincaré section, {model} model" if model else "Poincaré section"
    elif isinstance(obj, SweepResult):
        if member is None and len(obj) == 1:
            member = 0
        if isinstance(member, bool) or not isinstance(member, (int, np.integer)) or not 0 <= member < len(obj):
            raise _invalid("member", member, f"allowed a member index 0 to {len(obj) - 1}")
        q = obj.flat["poincare_q_um"][member]
        rate = obj.flat["poincare_rate_m_per_s"][member]
        code = int(obj.flat["class_code"][member])
        colour = dict(_native.class_colours(period_limit(obj)))[code]
        values = ", ".join(f"{name} {v:g}" for name, v in zip(obj.keys, obj.flat["axis_values"][member]))
        title = f"Poincaré section, member {member}: {obj.flat['model'][member]} model, {values}, " \
                f"{obj.flat['class'][member]}"
    else:
        raise TypeError(f"poincare() takes a Simulation or a SweepResult, not {type(obj).__name__}")
    keep = np.isfinite(q) & np.isfinite(rate)
    if ax is None:
        fig, (ax,) = _subplots()
    ax.scatter(q[keep], rate[keep], **{"c": colour, "linewidths": 0, **poincare_style(keep.sum()), **scatter})
    ax.set_xlabel(label("poincare_q_um", long_name="DTE q at the Poincaré section"))
    ax.set_ylabel(label("poincare_rate_m_per_s", long_name="DTE rate q′ at the Poincaré section"))
    ax.set_title(title, fontsize="medium")
    return _figure_of(ax)



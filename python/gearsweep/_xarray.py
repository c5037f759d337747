"""Results as xarray Datasets: the grid's dimensions under their short
names, one variable per quantity, CF `units` and `long_name` on every
variable and coordinate (from `_quantities`), NaN where a value was not
computed, and attributes a netCDF file can hold (`to_netcdf` round-trips)."""

import json
from typing import Any, Dict

import numpy as np

from ._quantities import QUANTITIES, attrs, key_attrs

#: Fields that are the grid's coordinates, or that NaN already stands for.
_NOT_VARIABLES = ("index", "model", "axis_values", "start", "branch", "x", "lyapunov_computed",
                  "speed_rpm", "ra_um", "dim", "start_r_offset_um", "start_r_rate_offset",
                  "start_offsets")
#: Run settings, one value for the whole run when no member differs.
_SETTINGS = ("samples", "steps_per_cycle", "recorded_cycles", "lyapunov_cycles", "lyapunov_blocks")
#: The extra dimension of a field of several values per member.
_EXTRA = {"poincare_q_um": "poincare", "poincare_rate_m_per_s": "poincare", "spectrum_um": "order"}
#: The state's components, in `start_offsets`' order.
COMPONENTS = ("x1", "y1", "x2", "y2", "r", "m", "x1'", "y1'", "x2'", "y2'", "r'", "m'")


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind in "OUS" or b.dtype.kind in "OUS":
        return a.shape == b.shape and bool(np.all(a == b))
    return bool(np.all((a == b) | (np.isnan(a.astype(float)) & np.isnan(b.astype(float)))))


def _reduce(values, dims, keep):
    """(dims, values) with the dimensions not in `keep` taken away where
    `values` does not change along them (NaN equal to NaN)."""
    for axis in reversed(range(len(dims))):
        if dims[axis] in keep:
            continue
        first = np.take(values, [0], axis=axis)
        if _same(np.broadcast_to(first, values.shape), values):
            values = np.take(values, 0, axis=axis)
            dims = dims[:axis] + dims[axis + 1:]
    return dims, values


def _plain(values):
    """Counts as int64 (netCDF-3 and pandas take no uint64), the rest as is."""
    values = np.asarray(values)
    if values.dtype.kind == "u":
        return values.astype(np.int64)
    return values


def netcdf_attrs(d: Dict[str, Any]) -> Dict[str, Any]:
    """Attributes netCDF can hold: numbers, strings and 1-D arrays; a bool
    as 0/1, None left out, anything else as JSON text."""
    out: Dict[str, Any] = {}
    for k, v in d.items():
        if v is None:
            continue
        if isinstance(v, (bool, np.bool_)):
            out[k] = int(v)
        elif isinstance(v, (int, float, str, np.integer, np.floating)):
            out[k] = v
        else:
            out[k] = json.dumps(v, default=str)
    return out


def _class_flags(r) -> Dict[str, Any]:
    limit = int(((r.config or {}).get("analysis") or {}).get("period_limit", 0)) or int(
        max([0, *r.flat["period"].tolist()]))
    names = ["unknown"] + [f"period-{n}" for n in range(1, limit + 1)] + [
        "quasi-periodic", "chaotic", "aperiodic", "diverged", "unresolved"]
    return {"flag_values": np.arange(len(names), dtype=np.int64), "flag_meanings": " ".join(names)}


def _grid_coords(r) -> Dict[str, Any]:
    """The dimension coordinates, the scalar `model`, and `member`."""
    coords: Dict[str, Any] = {}
    axes = {a["key"]: a for a in r.grid["axes"]}
    for dim in r.dims:
        if dim in r.keys:
            a = axes[r.keys[dim]]
            coords[dim] = (dim, r.coords[dim], key_attrs(a["key"], a["label"], a["unit"], bool(a["words"])))
        else:
            coords[dim] = (dim, _plain(r.coords[dim]), attrs(dim))
    if r.listed:
        # Listed points: each key a coordinate along `point`.
        for name, key in r.keys.items():
            a = axes[key]
            coords[name] = ("point", r.axes[name], key_attrs(key, a["label"], a["unit"], bool(a["words"])))
    if "model" not in r.dims:
        coords["model"] = ((), r.models[0], attrs("model"))
    coords["member"] = (r.dims, _plain(r.column("index")), attrs("member"))
    return coords


def _along(r, name, shape):
    """The values of axis `name` broadcast over the grid (None for words)."""
    values = np.asarray(r.axes[name] if not r.words.get(name) else r.words[name])
    if values.dtype.kind in "OUS":
        return None
    where = [1] * len(shape)
    where[r.dims.index("point" if r.listed else name)] = len(values)
    return np.broadcast_to(values.reshape(where), shape)


def _member_coords(r, coords) -> None:
    """The members' own speed, Ra and D where no axis gives them (one value,
    or per member), and their starts' offsets along `start`."""
    keep = ("start",)
    for field, name in (("speed_rpm", "speed"), ("ra_um", "ra"), ("dim", "dim")):
        values = r.column(field)
        along = [_along(r, d, values.shape) for d in r.keys]
        if name in r.dims or any(a is not None and _same(a, values) for a in along):
            continue
        dims, reduced = _reduce(values, r.dims, ())
        coords[name] = (dims, reduced, attrs(field))
    for field in ("start_r_offset_um", "start_r_rate_offset"):
        dims, reduced = _reduce(r.column(field), r.dims, keep)
        coords[field] = (dims, reduced, attrs(field))
    if r.flat["start_offsets"].shape[1]:
        dims, reduced = _reduce(r.column("start_offsets"), r.dims + ("component",), keep + ("component",))
        coords["start_offsets"] = (dims, reduced, attrs("start_offsets"))
        coords["component"] = ("component", np.array(COMPONENTS), attrs("component"))


def sweep_dataset(r):
    """`SweepResult.to_xarray()`."""
    import xarray as xr

    coords = _grid_coords(r)
    _member_coords(r, coords)
    computed = r.column("lyapunov_computed")
    data = {}
    for name in r.flat:
        if name in _NOT_VARIABLES:
            continue
        values = _plain(r.column(name))
        if name in ("lyapunov_cycles", "lyapunov_blocks"):
            values = np.where(computed, values, np.nan)
        dims = r.dims + ((_EXTRA[name],) if name in _EXTRA else ())
        if name in _EXTRA and values.shape[-1] == 0:
            continue
        if name in _SETTINGS:
            dims, values = _reduce(values, dims, ())
        extra = _class_flags(r) if name == "class_code" else {}
        data[name] = (dims, values, {**attrs(name), **extra})
    if "poincare_q_um" in data:
        k = r.flat["poincare_q_um"].shape[1]
        coords["poincare"] = ("poincare", np.arange(k, dtype=np.int64), attrs("poincare"))
    if "spectrum_um" in data:
        n = r.flat["spectrum_um"].shape[1]
        coords["order"] = ("order", np.arange(n) * r.order_step, attrs("order"))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = netcdf_attrs({
        "Conventions": "CF-1.8",
        "title": "gearsweep sweep",
        "status": r.status,
        **{f"provenance_{k}": v for k, v in r.provenance.items()},
        "gearsweep_config": r.config,
        "gearsweep_grid": {k: v for k, v in r.grid.items()},
    })
    return ds


def simulation_dataset(run):
    """`Simulation.to_xarray()`: the steps along `time`, the summary as
    attributes."""
    import xarray as xr

    coords = {"time": ("time", run.data["time_s"], attrs("time_s")),
              "cycle": ("time", _plain(run.data["cycle"]), attrs("cycle")),
              "step": ("time", _plain(run.data["step"]), attrs("step"))}
    data = {k: ("time", _plain(v), attrs(k)) for k, v in run.data.items()
            if k not in ("time_s", "cycle", "step")}
    data["mesh_state"][2].update(flag_values=np.array([-1, 0, 1], dtype=np.int64),
                                 flag_meanings="back separation surface")
    if len(run.spectrum_order):
        coords["order"] = ("order", run.spectrum_order, attrs("order"))
        data["spectrum_um"] = ("order", run.spectrum_um, attrs("spectrum_um"))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = netcdf_attrs({
        "Conventions": "CF-1.8",
        "title": "gearsweep simulate",
        **{f"summary_{k}": v for k, v in run.summary.items()},
        **{f"provenance_{k}": v for k, v in (run.provenance or {}).items()},
        "gearsweep_config": run.config,
    })
    return ds


__all__ = ["sweep_dataset", "simulation_dataset", "netcdf_attrs", "COMPONENTS", "QUANTITIES"]

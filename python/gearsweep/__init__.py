"""gearsweep from Python: spur-gear dynamics with fractal backlash, dynamic
centre distance and tooth friction (the Rust library, through PyO3).

    import gearsweep as g
    run = g.simulate(model="improved", speed=2000)        # one trajectory
    r = g.sweep(axes={"speed": (2000, 3000, 100)})        # a sweep, any keys
    r.class_code, r.poincare_q_um, r.axes                 # arrays shaped by the grid
    g.read("sweep.mcap")                                  # a file, same objects

Every function takes the `gearsweep` command's options as keywords and
raises its errors with the CLI's messages: `InvalidParameterError` (also a
`ValueError`) where the CLI exits 2, `GearsweepError` otherwise. The
integration runs without the GIL; Ctrl-C stops a sweep between chunks with
KeyboardInterrupt (a file given as `out=` is finished as interrupted and can
be resumed with `gearsweep sweep --resume`).
"""

import json
import math
import os
import warnings

import numpy as np

from . import _native
from ._native import GearsweepError
from ._quantities import QUANTITIES, SHORTHANDS, short_name

__version__ = _native.__version__

__all__ = [
    "config",
    "simulate",
    "sweep",
    "read",
    "modes",
    "orbits",
    "Simulation",
    "SweepResult",
    "GearsweepError",
    "InvalidParameterError",
    "SoftwareAdapterWarning",
    "SHORTHANDS",
    "QUANTITIES",
    "AXIS_KEYS",
    "short_name",
    "plot",
]


class InvalidParameterError(_native.InvalidParameterError, ValueError):
    """A value the model or the command refuses (the CLI's exit 2)."""


class SoftwareAdapterWarning(UserWarning):
    """`backend="auto"` took a software Vulkan adapter (lavapipe, …): f32 on
    the CPU through a driver, where `backend="cpu"` is the f64 reference."""


#: Every key `sweep(axes=...)` takes: `section.key` → (label, unit), as
#: `gearsweep config` prints them, then `surface.ra_um` and `surface.dim`.
AXIS_KEYS = {name: (label, unit) for name, label, unit in _native.axis_keys()}
_BY_SHORT_NAME = {short_name(key): key for key in AXIS_KEYS}


def _axis_key(name):
    """The key an `axes=` name stands for: a key as `gearsweep config`
    prints it, or its short name (`speed`, `ste_amplitude_um`)."""
    return _BY_SHORT_NAME.get(name, name) if name not in AXIS_KEYS else name


def _call(function, *args, **kwargs):
    try:
        return function(*args, **kwargs)
    except _native.InvalidParameterError as error:
        raise InvalidParameterError(*error.args) from None


_U32 = 2**32 - 1
_U64 = 2**64 - 1


def _counts(_bound=_U32, **values):
    """Each of the keyword arguments that is not None as an int in
    0…`_bound` (the native layer's u32 or u64), or an InvalidParameterError
    naming it."""
    out = {}
    for name, value in values.items():
        if value is None:
            out[name] = None
            continue
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise InvalidParameterError(
                f"invalid parameter {name} = {value!r}: allowed a whole number from 0 to {_bound}")
        if not 0 <= int(value) <= _bound:
            raise InvalidParameterError(
                f"invalid parameter {name} = {value}: allowed a whole number from 0 to {_bound}")
        out[name] = int(value)
    return out


def _config_args(config):
    """(config_json, config_path) for a dict, a path or None."""
    if config is None:
        return None, None
    if isinstance(config, dict):
        return json.dumps(config, allow_nan=False), None
    if isinstance(config, (str, os.PathLike)):
        return None, os.fspath(config)
    raise TypeError("config must be a dict, a path to a TOML file, or None")


def config(config=None):
    """The configuration as a dict: the defaults (what `gearsweep config`
    prints), or `config` (a dict of overrides or a TOML path) resolved over
    them and validated."""
    config_json, config_path = _config_args(config)
    if config_json is None and config_path is None:
        return json.loads(_native.config_defaults())
    return json.loads(_call(_native.resolve_config, config_json, config_path))


def _array(column):
    """A native column: (numpy type code, bytes, shape) or a list of strings."""
    if isinstance(column, list):
        return np.array(column, dtype=object) if not column else np.array(column)
    code, data, shape = column
    return np.frombuffer(data, dtype=np.dtype(code)).reshape(shape).copy()


def _columns(table):
    return {name: _array(column) for name, column in table.items()}


def _command_line(name, kwargs):
    shown = ", ".join(f"{k}={v!r}" for k, v in kwargs.items() if v is not None)
    return f"python gearsweep {__version__}: gearsweep.{name}({shown})"


class Simulation:
    """One trajectory of the CPU reference.

    Arrays per recorded step (`/gear/state`'s fields, the same names):
    `time_s`, `cycle`, `step`, `x1_um` … `u2_um` and their `_rate_m_per_s`,
    `dte_um` (q), `dte_rate_m_per_s` (q′), `alpha_deg`, `beta_deg`,
    `centre_distance_um`, `backlash_half_um`, `mesh_force_n` (F_p),
    `friction_force_n` (F_f), `mesh_state` (+1 surface, 0 separation,
    −1 back). `state` stacks the twelve state columns (µm, then m/s).
    `summary` is `/run/summary` as a dict; `spectrum_order`,
    `spectrum_um` the DTE spectrum; `poincare_q_um`, `poincare_rate_m_per_s`
    the points at step 0.
    """

    STATE = (
        "x1_um", "y1_um", "x2_um", "y2_um", "u1_um", "u2_um",
        "x1_rate_m_per_s", "y1_rate_m_per_s", "x2_rate_m_per_s",
        "y2_rate_m_per_s", "u1_rate_m_per_s", "u2_rate_m_per_s",
    )

    def __init__(self, raw):
        self.data = _columns(raw["states"])
        self.summary = dict(raw["summary"])
        spectrum = _columns(raw["spectrum"])
        self.spectrum_order = spectrum["frequency_order"]
        self.spectrum_um = spectrum["amplitude_um"]
        self.config = json.loads(raw["config_json"]) if raw.get("config_json") else None
        self.provenance = raw.get("provenance")
        start = raw.get("start_state")
        #: The state the run integrated from, in the integrator's coordinates
        #: (`initial_state=`'s order; None for a file read back).
        self.start_state = None if start is None else np.array(start)

    def __getattr__(self, name):
        data = self.__dict__.get("data", {})
        if name in data:
            return data[name]
        raise AttributeError(name)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.data))

    @property
    def time(self):
        return self.data["time_s"]

    @property
    def state(self):
        return np.stack([self.data[name] for name in self.STATE], axis=1)

    @property
    def q(self):
        return self.data["dte_um"]

    @property
    def q_rate(self):
        return self.data["dte_rate_m_per_s"]

    @property
    def poincare_q_um(self):
        return self.q[self.data["step"] == 0]

    @property
    def poincare_rate_m_per_s(self):
        return self.q_rate[self.data["step"] == 0]

    def __len__(self):
        return len(self.time)

    def __repr__(self):
        s = self.summary
        return (
            f"<gearsweep.Simulation {s['model']} {s['speed_rpm']} rpm: {len(self)} steps, "
            f"DTE p-p {s['dte_pp_um']:.4g} µm, LDMF {s['ldmf']:.4g}, "
            f"{s['poincare_distinct']} distinct Poincaré points>"
        )

    def to_pandas(self):
        """The steps as a DataFrame indexed by time_s (pandas needed)."""
        import pandas as pd

        return pd.DataFrame(self.data).set_index("time_s")

    def to_xarray(self):
        """The steps as an xarray Dataset along `time` (s), with `cycle` and
        `step` as coordinates, CF `units`/`long_name` on every variable and
        the summary as `summary_*` attributes (xarray needed; round-trips
        through `to_netcdf`)."""
        from ._xarray import simulation_dataset

        return simulation_dataset(self)


class SweepResult:
    """A sweep's members, as arrays shaped by its grid.

    `dims` names the dimensions: `model` (with more than one model), each
    axis under its short name (`speed`, `ra`, `dim`; any other key as the
    part past its section: `mesh.ste_amplitude_um` → `ste_amplitude_um`),
    `branch` (with continuation) and `start` (with several initial
    states); `coords` holds their values (words for a word axis), `axes`
    the axis values and `keys` the full key by short name. Each
    `/sweep/member` field (`class_code`, `ldmf`, `back_share`, `dte_pp_um`,
    `lyapunov_per_second`, …) is an attribute of shape `shape`;
    `poincare_q_um` and `poincare_rate_m_per_s` add the last K Poincaré
    points (NaN-padded), `spectrum_um` the spectrum bins (bin k at k ×
    `order_step` f/f_m). `lyapunov_per_cycle`/`_per_second` are NaN where
    not computed. `flat` holds every column in member (index) order.
    `attractors`, `checks`, `notices`, `provenance`, `config` come from the
    run or the file. `to_xarray()` is the labelled form (units, names).
    """

    def __init__(self, raw):
        self.grid = raw["grid"]
        self.flat = _columns(raw["members"])
        for name in ("lyapunov_per_cycle", "lyapunov_per_second"):
            self.flat[name] = np.where(self.flat["lyapunov_computed"], self.flat[name], np.nan)
        self.attractors = list(raw["attractors"])
        self.checks = list(raw["checks"])
        self.order_step = raw["order_step"]
        self.config = json.loads(raw["config_json"]) if raw.get("config_json") else None
        self.provenance = dict(raw.get("provenance") or {})
        self.notices = list(raw.get("notices") or [])
        self.status = raw.get("status", "complete")
        self.out = raw.get("out")
        self.models = list(self.grid["models"])
        self.keys = {short_name(a["key"]): a["key"] for a in self.grid["axes"]}
        self.axes = {short_name(a["key"]): np.array(a["values"]) for a in self.grid["axes"]}
        self.words = {short_name(a["key"]): list(a["words"]) for a in self.grid["axes"] if a["words"]}
        dims, shape, coords = [], [], {}
        if len(self.models) > 1:
            dims.append("model")
            shape.append(len(self.models))
            coords["model"] = np.array(self.models)
        points = self.grid.get("points")
        #: Whether the parameter points were listed (`points=`): then `point`
        #: is their dimension and each axis a coordinate along it.
        self.listed = points is not None
        if self.listed:
            dims.append("point")
            shape.append(len(points))
            coords["point"] = np.arange(len(points))
            where = np.array(points, dtype=np.int64).reshape(len(points), len(self.grid["axes"]))
            for slot, a in enumerate(self.grid["axes"]):
                self.axes[short_name(a["key"])] = np.array(a["words"] or a["values"])[where[:, slot]]
        for a in self.grid["axes"] if not self.listed else ():
            dims.append(short_name(a["key"]))
            shape.append(len(a["values"]))
            coords[short_name(a["key"])] = np.array(a["words"] or a["values"])
        if self.grid["branches"]:
            dims.append("branch")
            shape.append(len(self.grid["branches"]))
            coords["branch"] = np.array(self.grid["branches"])
        if self.grid["starts"] > 1:
            dims.append("start")
            shape.append(self.grid["starts"])
            coords["start"] = np.arange(self.grid["starts"])
        self.dims, self.shape, self.coords = tuple(dims), tuple(shape), coords
        index = self.flat["index"]
        self.complete = len(index) == self.grid["members"] and bool(
            np.all(index == np.arange(len(index)))
        )

    def __len__(self):
        return len(self.flat["index"])

    def column(self, name):
        """Column `name` shaped by the grid (flat when the grid is incomplete:
        an interrupted or sharded file)."""
        values = self.flat[name]
        if not self.complete:
            return values
        return values.reshape(self.shape + values.shape[1:])

    def __getattr__(self, name):
        flat = self.__dict__.get("flat", {})
        if name in flat:
            return self.column(name)
        raise AttributeError(name)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.flat))

    @property
    def check_passed(self):
        """Whether every checked member agreed with the CPU f64 reference (True with no check)."""
        return all(c["passed"] for c in self.checks)

    def simulate(self, i, *, cycles=None, transient=None, lyapunov=False, precision="f64", out=None):
        """Member `i`'s whole time history: the CPU f64 reference run on the
        member's configuration (the base with its model and axis values)
        from the member's recorded start, for the member's transient and
        recorded cycles, as a `Simulation`.

        Its summary and its last Poincaré points are the member's: exactly
        for the CPU backend's traditional and compared members and for every
        scalar member (the CPU lanes evaluate the improved model's exp and
        ln with their own polynomials: 1e-14 relative over a short run, and
        a chaotic member drifts apart as between any two implementations);
        a GPU member ran in f32 (see the README's "Agreement"). `cycles`,
        `transient` override the member's (`transient=0` and `cycles=` the
        sum records from the start itself). A continuation member past its
        branch's first step is refused: it started from its neighbour's
        final state, which the record does not keep."""
        (i,) = _counts(_U64, i=i).values()
        if self.config is None:
            raise GearsweepError("simulate(i) needs the sweep's configuration (this result has none)")
        config_json, offsets = _call(_native.member_job, json.dumps(self.config, allow_nan=False),
                                     self.models, self.grid["description"], i)
        return _simulate(config=json.loads(config_json), cycles=cycles, transient=transient,
                         lyapunov=lyapunov, precision=precision, out=out, _start_offsets=offsets,
                         _command=f"SweepResult.simulate({i})")

    def basins(self, point=0):
        """The attractor each start of parameter point `point` reached, as an
        (r′ values × r values) array of an `initial_grid` run (row 0 the
        smallest r′), with the attractors' classes and basin fractions."""
        if "start_r_um" not in self.grid:
            raise GearsweepError("basins() needs a sweep with initial_grid=")
        p = self.attractors[point]
        nr, nv = len(self.grid["start_r_um"]), len(self.grid["start_rate"])
        image = np.array(p["basin"]).reshape(nr, nv).T
        fractions = np.array(p["start_counts"]) / max(p["starts"], 1)
        return image, list(p["classes"]), fractions

    def __repr__(self):
        classes, counts = np.unique(self.flat["class"].astype(str), return_counts=True) if len(self) else ([], [])
        tally = ", ".join(f"{c} {n}" for c, n in zip(classes, counts))
        shape = " × ".join(f"{n} {d}" for d, n in zip(self.dims, self.shape)) or "1 member"
        backend = self.provenance.get("backend", "?")
        if self.provenance.get("precision"):
            backend += f" in {self.provenance['precision']}"
        if any(n.startswith(_native.SOFTWARE_NOTICE) for n in self.notices):
            backend += " (a software adapter)"
        return f"<gearsweep.SweepResult {len(self)} members ({shape}) on {backend}, {self.status}: {tally}>"

    SCALARS_SKIPPED = ("axis_values", "poincare_q_um", "poincare_rate_m_per_s", "spectrum_um",
                       "start_offsets")

    def to_pandas(self):
        """One row per member with its axis values and every scalar field (pandas needed)."""
        import pandas as pd

        frame = {k: v for k, v in self.flat.items() if k not in self.SCALARS_SKIPPED}
        values = self.flat["axis_values"]
        for i, key in enumerate(self.axes):
            column = values[:, i]
            if key in self.words:
                column = np.array(self.words[key])[column.astype(int)]
            frame[key] = column
        return pd.DataFrame(frame).set_index("index")

    def to_xarray(self):
        """The members as an xarray Dataset (xarray needed; a complete grid
        only).

        Dimensions: `model` (several models; else a scalar coordinate), each
        axis under its short name (`speed`, `ra`, `dim`, else the key past
        its section: `ste_amplitude_um`, `law`), `branch`, `start`, and
        `poincare`/`order` for the Poincaré points and the spectrum. One
        variable per quantity, each with CF `units` and `long_name`; the
        members' own `speed`, `ra`, `dim` are coordinates where no axis
        gives them, `member` their index; an LLE not computed is NaN. The
        attributes are netCDF's kinds, so `ds.to_netcdf(path)` and
        `xarray.open_dataset(path)` give the Dataset back."""
        if not self.complete:
            raise GearsweepError("to_xarray() needs every member of the grid (this one is incomplete: use to_pandas())")
        from ._xarray import sweep_dataset

        return sweep_dataset(self)


def _number_text(value):
    if isinstance(value, bool):
        raise TypeError("axis values are numbers or words, not booleans")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return str(value)
        return repr(float(value))
    return str(value)


def _axis_text(values):
    """(A, B, STEP) as A:B:STEP, a list as v1,v2,…, a number or a word as itself,
    a string as typed."""
    if isinstance(values, str):
        return values
    if isinstance(values, tuple):
        if len(values) != 3:
            raise TypeError("an axis tuple is (start, stop, step), inclusive; give a list for values")
        return ":".join(_number_text(v) for v in values)
    if isinstance(values, (list, np.ndarray, range)):
        return ",".join(_number_text(v) for v in values)
    return _number_text(values)


def _points(points):
    """`points=` as axes (each key's values, first seen first, as text) and
    each point's position on every axis."""
    bad = lambda why: InvalidParameterError(f"invalid parameter points = {_short(points)}: {why}")
    if isinstance(points, dict) or not hasattr(points, "__iter__"):
        raise bad("allowed a list of dicts of key → value, e.g. [{\"speed\": 2000, \"ra\": 0.6}, …]")
    points = list(points)
    if not points or not all(isinstance(p, dict) for p in points):
        raise bad("allowed a non-empty list of dicts of key → value")
    keys = list(points[0])
    for i, p in enumerate(points):
        if set(p) != set(keys):
            raise bad(f"point {i} gives {sorted(p)}, point 0 {sorted(keys)}: every point gives the same keys")
    values = {key: [] for key in keys}
    positions = []
    for p in points:
        row = []
        for key in keys:
            value = p[key]
            if isinstance(value, (list, tuple, dict, np.ndarray)):
                raise bad(f"{key} = {value!r}: a point gives one value of each key")
            text = _number_text(value)
            if text not in values[key]:
                values[key].append(text)
            row.append(values[key].index(text))
        positions.append(row)
    axes = [(_axis_key(key), ",".join(values[key])) for key in keys]
    return axes, positions


def _short(value, limit=80):
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "…"


def _progress(enabled, total_hint=None):
    """A progress callback over tqdm, when installed and enabled, or the
    caller's own `callback(steps_since_last_call, total_steps)`."""
    if enabled is False:
        return None, None
    if callable(enabled):
        return enabled, None
    try:
        import ipywidgets  # noqa: F401 (tqdm.auto's notebook bar needs it)
        from tqdm.auto import tqdm
    except ImportError:
        try:
            from tqdm import tqdm
        except ImportError:
            return None, None
    bar = {}

    def report(steps, total):
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, unit=" member-steps", unit_scale=True, leave=False)
        bar["bar"].update(steps)

    def close():
        if "bar" in bar:
            bar["bar"].close()

    return report, close


def _state(name, values):
    """Twelve finite numbers as a list, or an InvalidParameterError naming `name`."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"invalid parameter {name} = {values!r}: allowed 12 numbers "
            "[x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'] (µm, then µm per mesh period)") from None
    if array.ndim != 1:
        raise InvalidParameterError(
            f"invalid parameter {name}: allowed a flat sequence of 12 numbers, got shape {array.shape}")
    return array.tolist()


def simulate(model=None, speed=None, config=None, *, ra=None, dim=None, cycles=None,
             transient=None, steps_per_cycle=None, precision="f64", lyapunov=False, out=None,
             initial_state=None):
    """One trajectory on the CPU reference, as `gearsweep simulate`.

    `config`: a dict of overrides (e.g. `{"mesh": {"damping_ratio": 0.08}}`)
    or a TOML path; `model`, `speed` (rpm), `ra` (µm), `dim`, `cycles`,
    `transient`, `steps_per_cycle` override it as the CLI's flags do;
    `lyapunov=True` adds the largest Lyapunov exponent to the summary;
    `out=` writes the MCAP record. `initial_state=` starts the run (its
    transient included) from a whole state in the integrator's coordinates
    [x1, y1, x2, y2, r, m, x1', y1', x2', y2', r', m'] (µm, then µm per mesh
    period; r = u1 − u2, m the inertia-weighted mean rotation), 12 finite
    numbers, instead of the static equilibrium; `Simulation.start_state`
    is the state a run started from, in the same order. Returns a
    `Simulation`."""
    return _simulate(model, speed, config, ra=ra, dim=dim, cycles=cycles, transient=transient,
                     steps_per_cycle=steps_per_cycle, precision=precision, lyapunov=lyapunov,
                     out=out, initial_state=initial_state)


def _simulate(model=None, speed=None, config=None, *, ra=None, dim=None, cycles=None,
              transient=None, steps_per_cycle=None, precision="f64", lyapunov=False, out=None,
              initial_state=None, _start_offsets=None, _command=None):
    if initial_state is not None:
        initial_state = _state("initial_state", initial_state)
    counts = _counts(cycles=cycles, transient=transient, steps_per_cycle=steps_per_cycle)
    cycles, transient, steps_per_cycle = (counts[k] for k in ("cycles", "transient", "steps_per_cycle"))
    config_json, config_path = _config_args(config)
    command = _command_line("simulate", dict(model=model, speed=speed, config=config, ra=ra, dim=dim,
                                              cycles=cycles, transient=transient, out=out,
                                              initial_state=initial_state))
    if _command:
        command = f"python gearsweep {__version__}: {_command}"
    raw = _call(
        _native.simulate, config_json, config_path, model, speed, ra, dim, cycles, transient,
        steps_per_cycle, precision, lyapunov, None if out is None else os.fspath(out), command,
        initial_state, _start_offsets,
    )
    return Simulation(raw)


def sweep(axes=None, model="improved", backend="auto", *, initial=None, initial_seed=None,
          initial_grid=None, initial_over=None, continuation=None, continuation_axis=None,
          check=8, out=None,
          config=None, poincare=100, lyapunov=False, spectrum=False, cycles=None,
          transient=None, steps_per_cycle=None, chunk=None, dispatch_cycles=100,
          progress=None, points=None, precision="auto"):
    """A parameter sweep, as `gearsweep sweep`.

    `axes`: a dict of key → values, in grid order; keys are `speed`, `ra`,
    `dim` or any key `gearsweep config` prints (`mesh.ste_amplitude_um`);
    values `(start, stop, step)` (inclusive), a list, a number or a word, or
    the CLI's text (`"2000:3000:100"`). `model`: a name, `"all"` or a list.
    `initial=N` (with `initial_seed`) or `initial_grid="R0:R1:N,V0:V1:M"`
    start each parameter point from several states, moving r and r′ or the
    coordinates `initial_over="r,r_rate,y1,y2"` names (two for a grid); `continuation="up" |
    "down" | "both"` carries each member's final state to its neighbour.
    `check=N` re-runs N members on the CPU f64 reference (GPU backends);
    `precision="f64"` runs the GPU kernel in f64 (an adapter with
    SHADER_F64; lavapipe has it), `"f32"` in f32, `"auto"` f64 only on the
    data-centre GPUs whose f64 rate is half of f32's (as `--precision`);
    `points=[{"speed": 2000, "ra": 0.6}, {"speed": 3500, "ra": 1.2}, …]`
    runs listed parameter points instead of a product (every point gives
    the same keys; the result's dimension is `point`, each key a
    coordinate along it; not with `axes` or `continuation`).
    `out=` writes the MCAP record as the CLI does; `progress=False` hides
    the tqdm bar, a callable `progress(steps, total)` gets the member-steps
    done since its last call before each chunk and at the end. Returns a
    `SweepResult`."""
    if axes is not None and not isinstance(axes, dict):
        raise InvalidParameterError(
            f"invalid parameter axes = {axes!r}: allowed a dict of key → values, in grid order "
            "(e.g. {\"speed\": (2000, 3000, 100)})")
    counts = _counts(cycles=cycles, transient=transient, steps_per_cycle=steps_per_cycle,
                     poincare=poincare, dispatch_cycles=dispatch_cycles, initial_seed=initial_seed)
    counts.update(_counts(_U64, chunk=chunk, check=check, initial=initial))
    cycles, transient, steps_per_cycle, chunk, check, poincare, dispatch_cycles, initial, initial_seed = (
        counts[k] for k in ("cycles", "transient", "steps_per_cycle", "chunk", "check", "poincare",
                            "dispatch_cycles", "initial", "initial_seed"))
    models = [model] if isinstance(model, str) else list(model)
    axis_list, positions = [], None
    if points is not None:
        if axes:
            raise InvalidParameterError("invalid parameter points: give points= or axes=, not both")
        axis_list, positions = _points(points)
    for key, values in (axes or {}).items():
        axis_list.append((_axis_key(key), _axis_text(values)))
    config_json, config_path = _config_args(config)
    command = _command_line("sweep", dict(axes=axes, model=model, backend=backend,
                                          precision=None if precision == "auto" else precision, initial=initial,
                                          initial_grid=initial_grid, initial_over=initial_over,
                                          continuation=continuation, points=points,
                                          config=config, cycles=cycles, transient=transient))
    report, close = _progress(progress)
    try:
        raw = _call(
            _native.sweep, config_json, config_path, models, axis_list, initial, initial_seed,
            initial_grid, initial_over, continuation, continuation_axis, backend, check,
            None if out is None else os.fspath(out), poincare, lyapunov, spectrum, cycles,
            transient, steps_per_cycle, chunk, dispatch_cycles, report, command, positions,
            precision=precision,
        )
    finally:
        if close:
            close()
    result = SweepResult(raw)
    for notice in result.notices:
        if notice.startswith(_native.SOFTWARE_NOTICE):
            warnings.warn(notice, SoftwareAdapterWarning, stacklevel=2)
    failed = [c["index"] for c in result.checks if not c["passed"]]
    if failed:
        warnings.warn(
            f"the CPU reference check failed for {len(failed)} member(s): {failed}",
            RuntimeWarning,
            stacklevel=2,
        )
    return result


def _models(model):
    return [model] if isinstance(model, str) else list(model)


def modes(model="all", config=None, *, orders=(0.5, 1, 2, 3), speed_range=(2000, 15000)):
    """The linear modes of each model about its static equilibrium in each
    contact state, and the resonance speeds, as `gearsweep modes`.

    Returns a list with one dict per model: `model`, `states` (each with
    `state`, `describe` and `modes` — a dict whose `modes` list holds each
    mode's `frequency_hz`, `damped_frequency_hz`, `damping_ratio`, `shape`
    over (x1, y1, x2, y2, r), `dominant` and `subspace` — or `error` where
    the state has no linearisation) and `resonances` (`speed_rpm`,
    `order`, `frequency_hz`, `mode`) within `speed_range` (rpm) for the
    mesh-frequency `orders`. Frequencies in Hz (docs/MODEL.md, "Linear
    modes")."""
    config_json, config_path = _config_args(config)
    return json.loads(_call(
        _native.modes_json, config_json, config_path, _models(model),
        [float(k) for k in orders], (float(speed_range[0]), float(speed_range[1])),
    ))


def orbits(speeds, model="improved", config=None, *, periods=(1,), tolerance=1e-8,
           perturbation=1e-5, iterations=30, locate=None, transient=None,
           steps_per_cycle=None, backend="cpu", continue_range=None, step=10.0,
           max_points=400, switch=False):
    """Periodic orbits shot from the attractor at each speed (rpm) for each
    model, as `gearsweep orbits`: Newton on the stroboscopic map, the
    Floquet multipliers, and with `locate=W` (rpm) each change of stability
    between neighbouring speeds to W.

    Returns a dict: `rows`, one per model and speed (`model`, `speed_rpm`,
    `orbit`: None where the transient diverged, else a dict with `period`,
    `converged`, `iterations`, `residual_um`, `state` (the section state, µm
    and µm per mesh period), `floquet` (`multipliers`, `relative`, `common`
    — each a list of {re, im, modulus} —, `stable`, `largest`, `loss`),
    `step_sensitivity` and `failure`); `crossings` (`speed_rpm`,
    `bracket_rpm`, `period`, `stable_below`, `loss`, `leading`);
    `branches` with `continue_range=(low, high)` (rpm): each converged
    orbit followed both ways by pseudo-arclength continuation, first step
    `step` rpm (`model`, `period`, `direction`, `points` — each with
    `speed_rpm`, `state`, `floquet`, `smooth` —, `events`, `stopped`, and
    with `switch=True` also the period-2n branches past each located period
    doubling, each with its `origin`); and
    `largest`, a numpy array of the largest |μ| per row (NaN where no orbit
    converged); with `continue_range`, `branch_arrays`: per branch (in the
    order of `branches`) its `model`, `period`, `direction` and numpy arrays
    along its points — `speed_rpm`, `largest` (|μ|, NaN without
    multipliers), `stable` (bool), `surface_gap_um` and `back_gap_um` (the
    orbit's smallest tooth-surface and back gaps, NaN where not computed) —
    ready to plot a bifurcation diagram of the branches. An orbit whose Newton iteration did not converge has
    `converged` False and is never called found (docs/MODEL.md, "Periodic
    orbits and their stability")."""
    config_json, config_path = _config_args(config)
    speeds = [float(speeds)] if np.isscalar(speeds) else [float(v) for v in speeds]
    report = json.loads(_call(
        _native.orbits_json, config_json, config_path, _models(model), speeds,
        [int(n) for n in periods], float(tolerance), float(perturbation), int(iterations),
        None if locate is None else float(locate), transient, steps_per_cycle, backend,
        None if continue_range is None else (float(continue_range[0]), float(continue_range[1])),
        float(step), int(max_points), bool(switch),
    ))
    report["largest"] = np.array([
        r["orbit"]["floquet"]["largest"]
        if r["orbit"] and r["orbit"]["converged"] and r["orbit"]["floquet"] else math.nan
        for r in report["rows"]
    ])
    if "branches" in report:
        report["branch_arrays"] = [_branch_arrays(b) for b in report["branches"]]
    return report


def _branch_arrays(branch):
    points = branch["points"]

    def column(get):
        return np.array([get(p) for p in points], dtype=float)

    def largest(p):
        return p["floquet"]["largest"] if p.get("floquet") else math.nan

    # As the library's Contacts::surface_gap_um and back_gap_um: min(q − b1)
    # and q + b1 at its smallest, µm (negative where that contact is made).
    def gap(p, key, side, sign):
        c = p.get("contacts")
        return sign * c[key][side] if c else math.nan

    return {
        "model": branch["model"],
        "period": branch["period"],
        "direction": branch["direction"],
        "speed_rpm": column(lambda p: p["speed_rpm"]),
        "largest": column(largest),
        "stable": np.array([bool(p["floquet"]["stable"]) if p.get("floquet") else False for p in points]),
        "surface_gap_um": column(lambda p: gap(p, "surface_um", 0, 1.0)),
        "back_gap_um": column(lambda p: gap(p, "back_um", 1, -1.0)),
    }


def read(path):
    """A gearsweep MCAP file (simulate or sweep) through the Rust verified
    reader: a `Simulation`, a `SweepResult`, or for a file of several runs
    (`gearsweep paper`) a dict of label → `Simulation`."""
    raw = _call(_native.read, os.fspath(path))
    if raw["kind"] == "simulate":
        return Simulation(raw)
    if raw["kind"] == "simulations":
        return {label: Simulation(run) for label, run in raw["runs"].items()}
    return SweepResult(raw)


from . import plot  # noqa: E402  (matplotlib is imported only when a figure is drawn)

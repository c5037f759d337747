"""The Python API against the CLI: the same sweep gives the same values as
the CLI's MCAP file, arrays are shaped by the grid, errors carry the CLI's
messages, Ctrl-C stops a sweep cleanly and the next one runs, the GIL is
released while members integrate.

The CLI binary: $GEARSWEEP_BIN, else target/release/gearsweep under
$CARGO_TARGET_DIR or the repository. With GEARSWEEP_REQUIRE_CLI=1 (CI) a
missing binary fails the CLI tests instead of skipping them.
"""

import json
import os
import pathlib
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import gearsweep as g

ROOT = pathlib.Path(__file__).resolve().parents[2]
# Short runs: every test integrates members for 20 + 20 mesh cycles.
SHORT = dict(cycles=20, transient=20)
SHORT_FLAGS = ["--cycles", "20", "--transient", "20"]


def cli_binary():
    candidates = [os.environ.get("GEARSWEEP_BIN")]
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(os.path.join(os.environ["CARGO_TARGET_DIR"], "release", "gearsweep"))
    candidates.append(str(ROOT / "target" / "release" / "gearsweep"))
    for path in candidates:
        if path and os.access(path, os.X_OK):
            return path
    if os.environ.get("GEARSWEEP_REQUIRE_CLI") == "1":
        pytest.fail(f"no gearsweep binary at any of {candidates}")
    pytest.skip("no gearsweep binary (cargo build --release, or set GEARSWEEP_BIN)")


def run_cli(*args, expect=0):
    done = subprocess.run([cli_binary(), *args], capture_output=True, text=True)
    assert done.returncode == expect, done.stderr
    return done


def assert_same_members(a, b):
    """Every column of two sweep results equal, NaN where NaN."""
    assert set(a.flat) == set(b.flat)
    for name in a.flat:
        x, y = a.flat[name], b.flat[name]
        assert x.shape == y.shape, name
        if x.dtype.kind == "f":
            np.testing.assert_array_equal(x, y, err_msg=name)
        else:
            assert (x == y).all(), name


def test_config_is_the_cli_defaults():
    defaults = g.config()
    assert defaults["run"]["speed_rpm"] == 8000.0
    assert g.config({"run": {"speed_rpm": 2500}})["run"]["speed_rpm"] == 2500.0
    # Every section the CLI prints is there.
    printed = run_cli("config").stdout
    sections = [line.strip("[]") for line in printed.splitlines() if line.startswith("[")]
    assert sections == list(defaults)


def test_sweep_equals_the_cli_record(tmp_path):
    path = tmp_path / "cli.mcap"
    run_cli("sweep", "--speed", "2000:2400:100", "--model", "improved", "--backend", "cpu",
            *SHORT_FLAGS, "--out", str(path))
    from_file = g.read(path)
    live = g.sweep(axes={"speed": (2000, 2400, 100)}, model="improved", backend="cpu", **SHORT)
    assert len(live) == 5 and from_file.status == "complete"
    assert_same_members(live, from_file)
    np.testing.assert_array_equal(live.axes["speed"], [2000, 2100, 2200, 2300, 2400])
    assert live.config == from_file.config


def test_sweep_out_writes_the_file_the_cli_writes(tmp_path):
    cli_path, py_path = tmp_path / "cli.mcap", tmp_path / "py.mcap"
    flags = ["--axis", "mesh.ste_amplitude_um=10,20", "--ra", "0.6,0.8", "--model", "all"]
    run_cli("sweep", *flags, "--backend", "cpu", *SHORT_FLAGS, "--out", str(cli_path))
    # The CLI puts the shorthands (--speed, --ra, --dim) before --axis; a dict keeps its order.
    live = g.sweep(axes={"ra": [0.6, 0.8], "mesh.ste_amplitude_um": [10, 20]}, model="all",
                   backend="cpu", out=py_path, **SHORT)
    assert_same_members(live, g.read(cli_path))
    assert_same_members(g.read(py_path), g.read(cli_path))
    # Both files hold the same channels with the same message counts.
    inspect_cli = run_cli("inspect", str(cli_path)).stdout
    inspect_py = run_cli("inspect", str(py_path)).stdout
    channels = lambda text: sorted(l.split()[0:2] for l in text.splitlines() if l.strip().startswith("/") and " messages " in l)
    assert channels(inspect_cli) == channels(inspect_py)


def record_messages(path):
    """Every /sweep/* and /map/* message of a file (topic, log time, bytes) in
    file order, and its provenance metadata."""
    from mcap.reader import make_reader

    with open(path, "rb") as stream:
        reader = make_reader(stream)
        messages = [(c.topic, m.log_time, bytes(m.data))
                    for _, c, m in reader.iter_messages(log_time_order=False)
                    if c.topic.startswith(("/sweep/", "/map/"))]
    with open(path, "rb") as stream:
        provenance = [dict(m.metadata) for m in make_reader(stream).iter_metadata()
                      if m.name == "provenance"]
    return messages, provenance[-1]


@pytest.mark.parametrize("flags, keywords", [
    (["--speed", "2000,2200"], dict(axes={"speed": [2000, 2200]})),
    (["--speed", "2000,2200", "--initial", "4"], dict(axes={"speed": [2000, 2200]}, initial=4)),
    (["--speed", "2000:2500:250", "--ra", "0.6,0.8"],
     dict(axes={"speed": (2000, 2500, 250), "ra": [0.6, 0.8]})),
])
def test_the_cli_and_python_write_one_record_but_for_the_command_line(tmp_path, flags, keywords):
    pytest.importorskip("mcap")
    cli_path, py_path = tmp_path / "cli.mcap", tmp_path / "py.mcap"
    run_cli("sweep", *flags, "--backend", "cpu", *SHORT_FLAGS, "--out", str(cli_path))
    g.sweep(**keywords, backend="cpu", out=py_path, progress=False, **SHORT)
    cli_messages, cli_provenance = record_messages(cli_path)
    py_messages, py_provenance = record_messages(py_path)
    assert cli_messages and py_messages == cli_messages
    times = ("command_line", "start_time", "end_time")
    strip = lambda p: {k: v for k, v in p.items() if k not in times}
    assert strip(py_provenance) == strip(cli_provenance)
    assert cli_provenance["command_line"] != py_provenance["command_line"]


def test_arrays_are_shaped_by_the_grid():
    r = g.sweep(axes={"speed": [2000, 2500, 3000], "mesh.ste_amplitude_um": (10, 20, 10)},
                model=["traditional", "improved"], backend="cpu", poincare=7, **SHORT)
    assert r.dims == ("model", "speed", "ste_amplitude_um")
    assert r.keys == {"speed": "run.speed_rpm", "ste_amplitude_um": "mesh.ste_amplitude_um"}
    assert r.shape == (2, 3, 2)
    assert r.class_code.shape == (2, 3, 2)
    assert r.poincare_q_um.shape == (2, 3, 2, 7)
    # Grid order: model outermost, the last axis fastest.
    assert list(r.model[:, 0, 0]) == ["traditional", "improved"]
    np.testing.assert_array_equal(r.speed_rpm[0, :, 0], [2000, 2500, 3000])
    np.testing.assert_array_equal(r.axis_values[1, 2, 1], [3000, 20])
    np.testing.assert_array_equal(r.index.ravel(), np.arange(12))


def test_ensembles_and_continuation_add_start_and_branch_dims():
    r = g.sweep(axes={"speed": [2000, 2100]}, initial=3, backend="cpu", **SHORT)
    assert r.dims == ("speed", "start") and r.shape == (2, 3)
    assert len(r.attractors) == 2 and sum(r.attractors[0]["start_counts"]) == 3
    c = g.sweep(axes={"speed": [2000, 2100, 2200]}, continuation="both", backend="cpu", **SHORT)
    assert c.dims == ("speed", "branch") and c.shape == (3, 2)
    assert list(c.coords["branch"]) == ["up", "down"]
    b = g.sweep(axes={"speed": [2000]}, initial_grid="-20:20:3,-100:100:2", backend="cpu", **SHORT)
    image, classes, fractions = b.basins(0)
    assert image.shape == (2, 3) and abs(fractions.sum() - 1) < 1e-12
    assert image.max() < len(classes)


def test_to_xarray_with_several_models_and_starts():
    # `model` and `start` are both fields and dimensions: the Dataset keeps
    # them as coordinates (it raised "found in both data_vars and coords").
    xr = pytest.importorskip("xarray")
    r = g.sweep(axes={"speed": [2000, 2500]}, model="all", initial=2, backend="cpu", **SHORT)
    ds = r.to_xarray()
    assert ds.sizes["model"] == 3 and ds.sizes["start"] == 2
    assert list(ds["model"].values) == ["traditional", "compared", "improved"]
    assert ds["ldmf"].dims == r.dims
    assert isinstance(ds, xr.Dataset)


def test_the_start_asymmetry_and_the_common_mode_reach_python():
    # The default start is 1 nm off the symmetric subspace; [start] zeroed
    # keeps x1 + x2 = y1 + y2 = 0 exactly (docs/MODEL.md, "Off the symmetric
    # subspace"), in simulate and in a sweep, whose members record it.
    on = {"start": {"x1_um": 0.0, "y1_um": 0.0}}
    sym = g.simulate(model="traditional", speed=2000, config=on, **SHORT)
    assert sym.summary["common_x_max_um"] == 0.0 and sym.summary["common_y_max_um"] == 0.0
    off = g.simulate(model="traditional", speed=2000, **SHORT)
    assert off.summary["common_x_max_um"] > 0.0
    r = g.sweep(axes={"speed": [2000], "start.y1_um": [0.0, 5.0]}, model="traditional",
                config=on, backend="cpu", **SHORT)
    assert r.dims == ("speed", "y1_um")
    np.testing.assert_array_equal(r.common_y_max_um[0, 0], 0.0)
    assert r.common_y_max_um[0, 1] >= 5.0 and bool(r.asymmetric[0, 1])
    assert not bool(r.asymmetric[0, 0])
    e = g.sweep(axes={"speed": [2000]}, initial=4, initial_over="y1,y2", config=on,
                backend="cpu", **SHORT)
    assert e.grid["starts_description"] == "sobol:4:1@y1,y2"
    assert e.start_offsets.shape[-1] == 12 and np.all(e.start_offsets[..., 4] == 0.0)


def test_simulate_equals_the_cli_record(tmp_path):
    path = tmp_path / "run.mcap"
    run_cli("simulate", "--model", "compared", "--speed", "3000", *SHORT_FLAGS, "--out", str(path))
    live = g.simulate(model="compared", speed=3000, **SHORT)
    from_file = g.read(path)
    assert len(live) == 20 * 128
    assert live.state.shape == (20 * 128, 12)
    for name in live.data:
        np.testing.assert_array_equal(live.data[name], from_file.data[name], err_msg=name)
    # NaN (an LLE not computed) equals NaN here, as assert_array_equal has it.
    assert live.summary.keys() == from_file.summary.keys()
    for key, value in live.summary.items():
        other = from_file.summary[key]
        both_nan = isinstance(value, float) and np.isnan(value) and np.isnan(other)
        assert both_nan or value == other, key
    np.testing.assert_array_equal(live.spectrum_um, from_file.spectrum_um)
    assert set(np.unique(live.mesh_state)) <= {-1, 0, 1}
    np.testing.assert_array_equal(live.poincare_q_um, live.q[live.step == 0])


def test_the_lle_and_its_error_equal_the_cli_record(tmp_path):
    path = tmp_path / "lle.mcap"
    flags = ("--transient", "100", "--cycles", "40")
    run_cli("simulate", "--model", "traditional", "--speed", "2100", "--lyapunov", *flags, "--out", str(path))
    live = g.simulate(model="traditional", speed=2100, lyapunov=True, transient=100, cycles=40)
    assert live.summary == g.read(path).summary
    s = live.summary
    assert s["lyapunov_computed"] and s["lyapunov_blocks"] == 10
    assert 0 < s["lyapunov_error_per_cycle"] < abs(s["lyapunov_per_cycle"])


def cli_error(*args):
    return run_cli(*args, expect=2).stderr.strip().removeprefix("error: ")


def test_errors_carry_the_cli_messages(tmp_path):
    with pytest.raises(g.InvalidParameterError) as bad_key:
        g.sweep(axes={"mesh.nope": [1, 2]}, backend="cpu")
    assert str(bad_key.value) == cli_error("sweep", "--axis", "mesh.nope=1,2")
    with pytest.raises(ValueError) as bad_range:
        g.sweep(axes={"speed": "3000:2000:100"}, backend="cpu")
    assert str(bad_range.value) == cli_error("sweep", "--speed", "3000:2000:100")
    with pytest.raises(g.InvalidParameterError) as bad_value:
        g.simulate(config={"mesh": {"damping_ratio": -1.0}})
    toml = tmp_path / "bad.toml"
    toml.write_text("[mesh]\ndamping_ratio = -1.0\n")
    assert str(bad_value.value) == cli_error("simulate", "--config", str(toml))
    with pytest.raises(g.GearsweepError):
        g.read(tmp_path / "missing.mcap")
    not_mcap = tmp_path / "text.mcap"
    not_mcap.write_text("not an MCAP file")
    with pytest.raises(g.GearsweepError):
        g.read(not_mcap)


def test_ctrl_c_stops_the_sweep_and_the_next_one_runs(tmp_path):
    path = tmp_path / "stopped.mcap"
    axes = {"speed": (2000, 9990, 10)}  # 800 members, many chunks
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    clock = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt) as stopped:
        g.sweep(axes=axes, backend="cpu", out=path, progress=False, cycles=50, transient=50)
    seconds = time.monotonic() - clock
    timer.cancel()
    assert "interrupted: kept" in str(stopped.value)
    kept = g.read(path)
    assert kept.status == "interrupted"
    assert 0 < len(kept) < 800 and not kept.complete
    # The stop was this call's own token: the next sweep runs whole.
    again = g.sweep(axes={"speed": [2000, 2100]}, backend="cpu", **SHORT)
    assert len(again) == 2 and again.complete
    assert seconds < 30


def test_the_gil_is_released_while_members_integrate():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    clock = time.monotonic()
    # Long enough (about 0.5 s or more here) for a thread that holds the GIL
    # to leave a visible gap; the property is counted in ticks, not seconds.
    g.sweep(axes={"speed": (2000, 2600, 50)}, backend="cpu", progress=False, cycles=200, transient=200)
    seconds = time.monotonic() - clock
    done.set()
    counter.join()
    during = [t for t in ticks if clock < t < clock + seconds]
    # A thread that held the GIL for the whole run would leave no ticks
    # (at most one, taken as the sweep began).
    assert len(during) >= 20 and len(during) > 0.25 * seconds / 0.002


def test_to_pandas_and_to_xarray():
    r = g.sweep(axes={"speed": [2000, 2500], "friction.law": "xu2007,constant"}, backend="cpu", **SHORT)
    pd = pytest.importorskip("pandas")
    frame = r.to_pandas()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 4
    assert list(frame["law"]) == ["xu2007", "constant", "xu2007", "constant"]
    xr = pytest.importorskip("xarray")
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["ldmf"].dims == ("speed", "law")
    assert list(ds.coords["law"].values) == ["xu2007", "constant"]


def test_the_reader_in_output_md_agrees_with_read(tmp_path, monkeypatch):
    pytest.importorskip("mcap_protobuf")
    text = (ROOT / "docs" / "OUTPUT.md").read_text()
    section = text.split("## Reading a file from Python without the package", 1)[1]
    snippet = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert len([line for line in snippet.splitlines() if line.strip()]) <= 11
    monkeypatch.chdir(tmp_path)
    run_cli("sweep", "--speed", "2000:2300:100", "--backend", "cpu", *SHORT_FLAGS, "--out", "sweep.mcap")
    scope = {}
    exec(compile(snippet, "OUTPUT.md", "exec"), scope)
    r = g.read("sweep.mcap")
    np.testing.assert_array_equal(scope["ldmf"], r.ldmf)
    np.testing.assert_array_equal(scope["index"], r.index)
    np.testing.assert_array_equal(np.sort(scope["q"]), np.sort(r.poincare_q_um.ravel()))
    np.testing.assert_array_equal(np.unique(scope["x"]), r.axes["speed"])


def test_the_proto_files_compile_and_decode_the_cli_record(tmp_path):
    """protoc (grpcio-tools) compiles proto/, and its classes decode the
    CLI's messages to the values read() gives."""
    protoc = pytest.importorskip("grpc_tools.protoc")
    import importlib.util

    from mcap.reader import make_reader

    protos = sorted(str(p.relative_to(ROOT / "proto")) for p in (ROOT / "proto").rglob("*.proto"))
    include = os.path.join(os.path.dirname(protoc.__file__), "_proto")
    status = protoc.main(["protoc", f"-I{ROOT / 'proto'}", f"-I{include}", f"--python_out={tmp_path}", *protos])
    assert status == 0

    def load(relative, name):
        # By path: the package `gearsweep` is already the Python API.
        spec = importlib.util.spec_from_file_location(name, tmp_path / relative)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    summary = load("gearsweep/MemberSummary_pb2.py", "member_summary_pb2").MemberSummary
    log = load("foxglove/Log_pb2.py", "log_pb2").Log
    path = tmp_path / "cli.mcap"
    run_cli("sweep", "--speed", "2000:2300:100", "--backend", "cpu", *SHORT_FLAGS, "--out", str(path))
    members, logs = [], []
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/sweep/member", "/log"]):
            cls = summary if channel.topic == "/sweep/member" else log
            (members if cls is summary else logs).append(cls.FromString(message.data))
    r = g.read(path)
    np.testing.assert_array_equal([m.ldmf for m in members], r.ldmf)
    assert [m.__getattribute__("class") for m in members] == list(r.flat["class"])
    np.testing.assert_array_equal([list(m.axis_values) for m in members], r.flat["axis_values"])
    assert logs and logs[0].name == "gearsweep"


def test_progress_reports_every_member_step(capfd):
    calls = []
    g.sweep(axes={"speed": (2000, 2300, 100)}, backend="cpu", chunk=1,
            progress=lambda steps, total: calls.append((steps, total)), **SHORT)
    # 4 members × (20 + 20) cycles × 128 steps, reported chunk by chunk.
    assert sum(steps for steps, _ in calls) == 4 * 40 * 128
    assert {total for _, total in calls} == {4 * 40 * 128} and len(calls) >= 4
    pytest.importorskip("tqdm")
    g.sweep(axes={"speed": [2000, 2100]}, backend="cpu", progress=True, **SHORT)
    assert "member-steps" in capfd.readouterr().err
    g.sweep(axes={"speed": [2000, 2100]}, backend="cpu", progress=False, **SHORT)
    assert "member-steps" not in capfd.readouterr().err


def test_modes_and_orbits_equal_the_cli_reports():
    """`modes()` and `orbits()` return the library's reports, as the CLI's
    `--json` prints them."""
    modes = g.modes(model="traditional")
    cli = json.loads(run_cli("modes", "--model", "traditional", "--json").stdout)
    assert modes == cli["models"]
    loaded = modes[0]["states"][0]
    assert loaded["state"] == "loaded"
    assert len(loaded["modes"]["modes"]) == 5
    report = g.orbits([2500, 3000], model="traditional", periods=[1])
    cli = json.loads(run_cli("orbits", "--model", "traditional", "--speed", "2500,3000",
                             "--period", "1", "--json").stdout)
    assert report["rows"] == cli["orbits"]
    assert report["largest"].shape == (2,)
    assert report["largest"][0] < 1 < report["largest"][1]


def test_orbits_continue_a_branch_as_the_cli_does():
    report = g.orbits(2500, model="traditional", continue_range=(2400, 3000))
    cli = json.loads(run_cli("orbits", "--model", "traditional", "--speed", "2500",
                             "--continue", "2400:3000", "--json").stdout)
    assert report["branches"] == cli["branches"]
    switched = g.orbits(2500, model="traditional", continue_range=(2400, 3000), switch=True)
    assert any(b["period"] == 2 and b["origin"] for b in switched["branches"])
    up = [b for b in report["branches"] if b["direction"] == 1][0]
    assert any(e["kind"].startswith("period doubling") for e in up["events"])
    # The branches as numpy arrays, point for point.
    arrays = report["branch_arrays"]
    assert len(arrays) == len(report["branches"])
    for a, b in zip(arrays, report["branches"]):
        assert a["speed_rpm"].shape == (len(b["points"]),)
        assert list(a["speed_rpm"]) == [p["speed_rpm"] for p in b["points"]]
        assert a["stable"].dtype == bool and a["largest"].shape == a["speed_rpm"].shape
    up_arrays = arrays[report["branches"].index(up)]
    # Stable below the doubling, unstable past it.
    assert up_arrays["stable"][0] and not up_arrays["stable"][-1]


def test_orbits_refuse_a_period_of_zero_by_name():
    with pytest.raises(g.InvalidParameterError, match="--period"):
        g.orbits(3000, model="traditional", periods=[0])


def test_counts_and_axes_of_the_wrong_kind_name_the_argument():
    """`cycles=-5` raised an OverflowError naming nothing, `axes` as a list an
    AttributeError; both are InvalidParameterError naming the argument."""
    with pytest.raises(g.InvalidParameterError, match="cycles = -5"):
        g.simulate(cycles=-5)
    with pytest.raises(g.InvalidParameterError, match="transient"):
        g.sweep(axes={"speed": [2000]}, backend="cpu", transient=1.5)
    with pytest.raises(g.InvalidParameterError, match="axes"):
        g.sweep(axes=["speed"], backend="cpu")


def test_a_simulation_without_a_file_has_its_provenance():
    """`Simulation.provenance` was None unless `out=` wrote a file."""
    run = g.simulate(model="traditional", speed=3000, **SHORT)
    assert run.provenance["backend"] == "cpu"
    assert run.provenance["precision"] == "f64"
    assert run.provenance["tool"] == "gearsweep"

"""Honest defaults: `backend="auto"` says when the adapter it took is a
software rasteriser (f32 on the CPU through a driver), and a result's repr
names the precision it ran in."""

import os
import warnings

import numpy as np
import pytest

import gearsweep as g
from test_api import SHORT


def sweep_warnings(backend):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = g.sweep(axes={"speed": [2000, 2100]}, backend=backend, progress=False, **SHORT)
    return r, [w for w in caught if issubclass(w.category, g.SoftwareAdapterWarning)]


def test_the_cpu_backend_never_warns_and_says_f64():
    r, warned = sweep_warnings("cpu")
    assert not warned and "on cpu in f64" in repr(r)


def test_auto_warns_exactly_when_it_takes_a_software_adapter():
    r, warned = sweep_warnings("auto")
    if r.provenance["backend"] != "gpu":
        if os.environ.get("GEARSWEEP_REQUIRE_GPU") == "1":
            pytest.fail(f"auto found no adapter: {r.notices}")
        assert not warned
        pytest.skip("no GPU adapter: auto ran on the CPU (its notice says so)")
    # wgpu's device type, as the provenance's adapter line gives it.
    software = "(Cpu," in r.provenance["adapter"]
    assert bool(warned) == software, (r.provenance["adapter"], warned)
    if software:
        message = str(warned[0].message)
        assert message.startswith('backend="auto" took a software adapter') and 'backend="cpu"' in message
        assert "in f32 (a software adapter)" in repr(r)
        assert any(n == message for n in r.notices)


def test_precision_f64_runs_the_gpu_kernel_in_f64_and_agrees_with_the_cpu():
    axes = {"speed": [3000.0, 6000.0]}
    kw = dict(cycles=50, transient=300, check=2, progress=False)
    try:
        gpu = g.sweep(axes, backend="gpu", precision="f64", **kw)
    except g.GearsweepError as error:
        if "adapter" in str(error) and not os.environ.get("GEARSWEEP_REQUIRE_GPU"):
            pytest.skip(f"no GPU adapter with SHADER_F64: {error}")
        raise
    assert "f64" in gpu.provenance["precision"]
    assert all(c["passed"] for c in gpu.checks)
    cpu = g.sweep(axes, backend="cpu", **kw)
    # Periodic members at these speeds: the f64 kernel lands on the reference's orbit.
    assert np.allclose(gpu.dte_pp_um, cpu.dte_pp_um, rtol=1e-9, atol=0)


def test_a_bad_precision_is_refused_naming_it():
    with pytest.raises(g.InvalidParameterError, match="precision"):
        g.sweep({"speed": 3000.0}, backend="cpu", precision="f32", cycles=2, transient=2, progress=False)
    with pytest.raises(g.InvalidParameterError, match="precision"):
        g.sweep({"speed": 3000.0}, backend="cpu", precision="f16", cycles=2, transient=2, progress=False)

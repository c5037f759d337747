"""Honest defaults: `backend="auto"` says when the adapter it took is a
software rasteriser (f32 on the CPU through a driver), and a result's repr
names the precision it ran in."""

import os
import warnings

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

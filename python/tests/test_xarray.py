"""xarray as the native result: dimensions under the names the user
passes, one variable per quantity, CF units and long names everywhere, NaN
where a value was not computed, and a round trip through netCDF; for one
and several models, 1D and 2D grids, several starts, continuation and files
read back."""

import numpy as np
import pytest

import gearsweep as g
from gearsweep._quantities import CF_UNITS, QUANTITIES, short_name
from test_api import SHORT, SHORT_FLAGS, run_cli

xr = pytest.importorskip("xarray")

#: A field name's unit suffix and the unit the table must give it.
SUFFIXES = [("_m_per_s", "m s-1"), ("_per_second", "s-1"), ("_um", "um"), ("_deg", "degree"),
            ("_rpm", "rpm"), ("_n", "N"), ("_s", "s")]


def sweep(**kwargs):
    return g.sweep(backend="cpu", progress=False, **{**SHORT, **kwargs})


def check_labelled(ds):
    """Every variable and coordinate has a long_name, every numeric one
    CF units; no data variable repeats a coordinate."""
    for name, variable in {**ds.coords, **ds.data_vars}.items():
        assert variable.attrs.get("long_name"), name
        if variable.dtype.kind not in "OUS":
            assert variable.attrs.get("units"), name
    for name, variable in ds.data_vars.items():
        for coord in ds.coords.values():
            if variable.shape == coord.shape and variable.dtype == coord.dtype:
                assert not np.array_equal(variable.values, coord.values), (name, coord.name)
    for field in ("axis_values", "index", "x", "speed_rpm", "lyapunov_computed"):
        assert field not in ds


def same_attrs(a, b):
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def round_trip(ds, tmp_path, name="ds.nc"):
    """The Dataset written with to_netcdf and read back, identical."""
    pytest.importorskip("netCDF4")
    path = tmp_path / name
    ds.to_netcdf(path, engine="netcdf4")
    with xr.open_dataset(path, engine="netcdf4") as back:
        back.load()
    xr.testing.assert_identical(ds, back)
    return back


def test_the_table_gives_every_field_its_units_from_its_name():
    r = sweep(axes={"speed": [2000]})
    s = g.simulate(model="traditional", speed=2000, **SHORT)
    for name in [*r.flat, *s.data]:
        assert name in QUANTITIES, name
    for name, (units, _) in QUANTITIES.items():
        for suffix, unit in SUFFIXES:
            if name.endswith(suffix):
                assert units == unit, name
                break
    assert all(unit in CF_UNITS for _, unit in g.AXIS_KEYS.values())


def test_short_names_are_unique_and_accepted_as_axes():
    names = [short_name(key) for key in g.AXIS_KEYS]
    assert len(set(names)) == len(names)
    assert short_name("run.speed_rpm") == "speed" and short_name("mesh.ste_amplitude_um") == "ste_amplitude_um"
    a = sweep(axes={"ste_amplitude_um": [10, 20]})
    # Neither a member's field nor a dimension of the Dataset (`dim` is the
    # members' own D, the same quantity).
    taken = {"model", "start", "branch", "member", "poincare", "order", "component", "point", *a.flat}
    assert set(names) & taken == {"dim"}
    b = sweep(axes={"mesh.ste_amplitude_um": [10, 20]})
    assert a.dims == b.dims == ("ste_amplitude_um",)
    np.testing.assert_array_equal(a.ldmf, b.ldmf)


def test_one_model_along_the_speed(tmp_path):
    r = sweep(axes={"speed": (2000, 2400, 100)}, model="improved")
    ds = r.to_xarray()
    assert ds.sizes["speed"] == 5 and ds.sizes["poincare"] == 20
    assert ds["ldmf"].dims == ("speed",) and ds["poincare_q_um"].dims == ("speed", "poincare")
    assert ds["model"].values[()] == "improved" and ds["model"].dims == ()
    assert ds["speed"].attrs == {"long_name": "gear 1 speed", "units": "rpm", "gearsweep_key": "run.speed_rpm"}
    assert ds["dte_pp_um"].attrs["units"] == "um"
    assert float(ds["ra"]) == r.ra_um[0] and ds["ra"].attrs["units"] == "um"
    np.testing.assert_array_equal(ds.sel(speed=2300)["ldmf"], r.ldmf[3])
    np.testing.assert_array_equal(ds["member"], np.arange(5))
    # No LLE asked for: NaN, never a fake 0.
    assert np.isnan(ds["lyapunov_per_second"]).all() and np.isnan(ds["lyapunov_cycles"]).all()
    assert ds["steps_per_cycle"].dims == () and int(ds["steps_per_cycle"]) == 128
    check_labelled(ds)
    round_trip(ds, tmp_path)


def test_several_models_on_a_2d_grid_with_words(tmp_path):
    r = sweep(axes={"speed": [2000, 2500], "friction.law": "xu2007,constant"}, model="all",
              lyapunov=True, spectrum=True)
    ds = r.to_xarray()
    assert ds["ldmf"].dims == ("model", "speed", "law")
    assert list(ds["model"].values) == ["traditional", "compared", "improved"]
    assert list(ds["law"].values) == ["xu2007", "constant"] and "units" not in ds["law"].attrs
    np.testing.assert_array_equal(ds["back_share"].sel(model="compared", speed=2500, law="constant"),
                                  r.back_share[1, 1, 1])
    assert np.isfinite(ds["lyapunov_per_cycle"]).all()
    assert ds["spectrum_um"].dims == ("model", "speed", "law", "order")
    np.testing.assert_allclose(ds["order"][1], r.order_step)
    flags = ds["class_code"].attrs
    meanings = flags["flag_meanings"].split()
    for code, name in zip(ds["class_code"].values.ravel(), ds["class"].values.ravel()):
        assert meanings[list(flags["flag_values"]).index(code)] == name.split(" ")[0]
    check_labelled(ds)
    round_trip(ds, tmp_path)


def test_several_starts_and_continuation(tmp_path):
    e = sweep(axes={"speed": [2000, 2100]}, initial=3, model=["traditional", "improved"])
    ds = e.to_xarray()
    assert ds["ldmf"].dims == ("model", "speed", "start")
    # The starts' offsets depend on the start alone.
    assert ds["start_r_offset_um"].dims == ("start",)
    np.testing.assert_array_equal(ds["start_r_offset_um"], e.start_r_offset_um[0, 0])
    check_labelled(ds)
    round_trip(ds, tmp_path, "starts.nc")
    over = sweep(axes={"speed": [2000]}, initial=2, initial_over="y1,y2").to_xarray()
    assert over["start_offsets"].dims == ("start", "component") and over.sizes["component"] == 12
    c = sweep(axes={"speed": [2000, 2100, 2200]}, continuation="both")
    cs = c.to_xarray()
    assert cs["ldmf"].dims == ("speed", "branch") and list(cs["branch"].values) == ["up", "down"]
    np.testing.assert_array_equal(cs.sel(branch="down", speed=2100)["dte_pp_um"], c.dte_pp_um[1, 1])
    check_labelled(cs)
    round_trip(cs, tmp_path, "continuation.nc")


@pytest.mark.parametrize("flags, keywords", [
    (["--speed", "2000:2300:100", "--model", "all"], dict(axes={"speed": (2000, 2300, 100)}, model="all")),
    (["--speed", "2000,2200", "--ra", "0.6,0.8", "--initial", "2"],
     dict(axes={"speed": [2000, 2200], "ra": [0.6, 0.8]}, initial=2)),
])
def test_a_file_read_back_gives_the_live_dataset(tmp_path, flags, keywords):
    path = tmp_path / "cli.mcap"
    run_cli("sweep", *flags, "--backend", "cpu", *SHORT_FLAGS, "--out", str(path))
    live = sweep(**keywords).to_xarray()
    read = g.read(path).to_xarray()
    # The same values, names and variable attributes; the provenance (the
    # command line, the clock) is the run's own.
    xr.testing.assert_equal(live, read)
    for name in [*live.coords, *live.data_vars]:
        assert same_attrs(live[name].attrs, read[name].attrs), name
    round_trip(read, tmp_path)


def test_a_simulation_as_a_dataset(tmp_path):
    s = g.simulate(model="compared", speed=3000, **SHORT)
    ds = s.to_xarray()
    assert ds["dte_um"].dims == ("time",) and ds["time"].attrs["units"] == "s"
    assert ds["cycle"].dims == ("time",) and "cycle" in ds.coords
    assert ds["mesh_force_n"].attrs == {"long_name": "mesh force F_p", "units": "N"}
    assert ds.attrs["summary_model"] == "compared"
    assert np.isnan(ds.attrs["summary_lyapunov_per_cycle"])
    check_labelled(ds)
    round_trip(ds, tmp_path)

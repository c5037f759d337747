"""From a point to its story: `simulate(initial_state=)`, a sweep member's
whole history (`SweepResult.simulate(i)`) equal to the sweep's record of it,
and sweeps of listed parameter points (`points=`)."""

import numpy as np
import pytest

import gearsweep as g
from test_api import SHORT, run_cli

#: The statistics a member's record and a simulation's summary both hold.
SHARED = ["dte_pp_um", "alpha_pp_deg", "surface_share", "separation_share", "back_share", "ldmf",
          "common_x_max_um", "common_y_max_um"]


def sweep(**kwargs):
    return g.sweep(backend="cpu", progress=False, **{**SHORT, **kwargs})


def member_and_history(r, i):
    """The member's record and the same quantities of its simulation."""
    s = r.simulate(i)
    k = r.flat["poincare_q_um"].shape[1]
    mine = {name: s.summary[name] for name in SHARED}
    mine.update(dte_min_um=s.q.min(), dte_max_um=s.q.max(), poincare_q_um=s.poincare_q_um[-k:],
                poincare_rate_m_per_s=s.poincare_rate_m_per_s[-k:])
    theirs = {name: r.flat[name][i] for name in mine}
    return s, mine, theirs


def test_initial_state_is_checked_and_named():
    with pytest.raises(g.InvalidParameterError, match="initial_state = 3 values"):
        g.simulate(initial_state=[0.0, 1.0, 2.0])
    state = [0.0] * 12
    state[4] = float("nan")
    with pytest.raises(g.InvalidParameterError, match="initial_state.*component 4 is not a finite"):
        g.simulate(initial_state=state)
    with pytest.raises(g.InvalidParameterError, match="initial_state"):
        g.simulate(initial_state="x1=0")
    with pytest.raises(g.InvalidParameterError, match="initial_state"):
        g.simulate(initial_state=np.zeros((3, 4)))


def test_a_simulation_from_a_state_runs_from_it():
    base = g.simulate(model="traditional", speed=2500, **SHORT)
    again = g.simulate(model="traditional", speed=2500, initial_state=base.start_state, **SHORT)
    np.testing.assert_array_equal(again.q, base.q)
    moved = base.start_state.copy()
    moved[4] += 5.0  # r, µm
    other = g.simulate(model="traditional", speed=2500, initial_state=moved, **SHORT)
    np.testing.assert_array_equal(other.start_state, moved)
    assert not np.array_equal(other.q, base.q)


def test_a_members_history_is_its_record_on_the_cpu_backend():
    r = sweep(axes={"speed": [2500, 6000, 9000]}, initial=4, model="all")
    for i in range(len(r)):
        s, mine, theirs = member_and_history(r, i)
        assert s.summary["model"] == r.flat["model"][i] and s.summary["speed_rpm"] == r.flat["speed_rpm"][i]
        if r.flat["model"][i] != "improved":
            # The lanes repeat the reference's operations: the same bits.
            for name in mine:
                np.testing.assert_array_equal(mine[name], theirs[name], err_msg=f"{name} of member {i}")
        else:
            # The lanes' own exp and ln (docs/PERFORMANCE.md): 4.2e-9
            # relative at most over these 40 cycles, measured.
            for name in mine:
                np.testing.assert_allclose(mine[name], theirs[name], rtol=1e-7, atol=1e-9,
                                           err_msg=f"{name} of member {i}")


def test_a_members_history_from_a_file_and_with_a_word_axis(tmp_path):
    path = tmp_path / "sweep.mcap"
    live = sweep(axes={"friction.law": "xu2007,constant", "ra": [0.6, 1.2]}, model="traditional",
                 initial=2, initial_over="y1,y2", out=path)
    read = g.read(path)
    for i in range(len(read)):
        s, mine, theirs = member_and_history(read, i)
        for name in mine:
            np.testing.assert_array_equal(mine[name], theirs[name], err_msg=f"{name} of member {i}")
    s = read.simulate(7)  # constant law, Ra 1.2, start 1
    assert s.config["friction"]["law"] == "constant" and s.config["surface"]["ra_2_um"] == 1.2
    np.testing.assert_array_equal(s.q, live.simulate(7).q)
    longer = read.simulate(7, transient=0, cycles=40)
    np.testing.assert_array_equal(longer.q[-len(s.q):], s.q)
    with pytest.raises(g.InvalidParameterError, match="invalid parameter i = 8"):
        read.simulate(8)


def test_a_continuation_member_past_its_first_step_is_refused():
    c = sweep(axes={"speed": [2000, 2100, 2200]}, continuation="up", model="traditional")
    _, mine, theirs = member_and_history(c, 0)
    np.testing.assert_array_equal(mine["poincare_q_um"], theirs["poincare_q_um"])
    with pytest.raises(g.InvalidParameterError, match="neighbour's final state"):
        c.simulate(1)


def test_listed_points_are_the_product_grids_members():
    points = [{"speed": 2000, "ra": 0.6}, {"speed": 3500, "ra": 1.2}, {"speed": 2000, "ra": 1.2}]
    r = sweep(points=points, model=["traditional", "compared"])
    assert r.dims == ("model", "point") and r.shape == (2, 3) and r.listed
    np.testing.assert_array_equal(r.axes["speed"], [2000, 3500, 2000])
    np.testing.assert_array_equal(r.speed_rpm[1], [2000, 3500, 2000])
    np.testing.assert_array_equal(r.ra_um[0], [0.6, 1.2, 1.2])
    product = sweep(axes={"speed": [2000, 3500], "ra": [0.6, 1.2]}, model=["traditional", "compared"])
    for m in range(2):
        for p, (s, a) in enumerate([(0, 0), (1, 1), (0, 1)]):
            for name in ("ldmf", "dte_pp_um", "poincare_q_um", "class"):
                np.testing.assert_array_equal(getattr(r, name)[m, p], getattr(product, name)[m, s, a])
    ds = r.to_xarray()
    assert ds["ldmf"].dims == ("model", "point")
    assert ds["speed"].dims == ("point",) and ds["speed"].attrs["units"] == "rpm"
    _, mine, theirs = member_and_history(r, 4)
    np.testing.assert_array_equal(mine["poincare_q_um"], theirs["poincare_q_um"])


def test_listed_points_through_a_file(tmp_path):
    path = tmp_path / "points.mcap"
    live = sweep(points=[{"speed": 2600, "friction.law": "constant"},
                         {"speed": 2200, "friction.law": "xu2007"}], initial=2, out=path)
    read = g.read(path)
    assert read.dims == ("point", "start") and list(read.axes["law"]) == ["constant", "xu2007"]
    np.testing.assert_array_equal(read.ldmf, live.ldmf)
    # The CLI reads the file's listed grid too.
    assert "4 members" in run_cli("inspect", str(path)).stdout


@pytest.mark.parametrize("points, match", [
    ([], "non-empty list"),
    ({"speed": 2000}, "a list of dicts"),
    ([{"speed": 2000}, {"ra": 0.6}], "every point gives the same keys"),
    ([{"speed": [2000, 3000]}], "one value of each key"),
    ([{"speed": 2000}, {"speed": 2000}], "given twice"),
    ([{"mesh.nope": 1}], "unknown key mesh.nope"),
])
def test_bad_points_are_refused_naming_points(points, match):
    with pytest.raises(g.InvalidParameterError, match=match):
        sweep(points=points)


def test_points_with_axes_or_continuation_are_refused():
    with pytest.raises(g.InvalidParameterError, match="points= or axes="):
        sweep(points=[{"speed": 2000}], axes={"ra": [0.6]})
    with pytest.raises(g.InvalidParameterError, match="a list of points has none"):
        sweep(points=[{"speed": 2000}, {"speed": 2100}], continuation="up")

"""The supported ranges of the drag solver (dragkit.limits), refused fast and in one place.

Every refusal here comes before any mesh is made (the tests would take minutes otherwise:
h = 1e-300 used to hang, rtol = 1e-15 ran for 23 s). The predicted sizes are checked
against real level-0 meshes (a few milliseconds each).
"""

import math

import numpy as np
import pytest

import dragkit
from dragkit.errors import InputError, SpecError, TableError
from dragkit.geometry import make_body
from dragkit.limits import (
    H_RATIO_MAX,
    H_RATIO_MIN,
    MAX_UNKNOWNS,
    RTOL_MIN,
    check_dim,
    check_integer,
    check_mesh_request,
    check_request,
    predicted_ladder,
    predicted_unknowns,
)

pytestmark = pytest.mark.usefixtures("no_fem")  # conftest: a refused request never meshes


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(h=1e-300), "1e-07 <= h/R"), (dict(h=1e-15), "1e-07 <= h/R"),
    (dict(h=1e300), "h/R <= 10000"), (dict(h=1e20), "h/R <= 10000"),
    (dict(h=100.0, dim=2), "h/R <= 10"), (dict(h="0.1"), "`h` must be a number"),
    (dict(h=True), "`h` must be a number"), (dict(h=math.inf), "finite"),
    (dict(dim="3"), "`dim` must be the integer 2"), (dict(dim=3.0), "`dim`"),
    (dict(dim=True), "`dim`"), (dict(dim=4), "`dim`"),
    (dict(rtol=1e-15), "[1e-10, 0.1]"), (dict(rtol="1e-5"), "`rtol`"),
    (dict(rtol=1e-10), "reachable"),
    (dict(max_unknowns=-5), "`max_unknowns` must lie in"), (dict(max_unknowns=2.5), "integer"),
    (dict(max_unknowns=10**12), "`max_unknowns` must lie in"),
    (dict(max_unknowns="2e6"), "integer"),
    (dict(rtol=1e-8, max_unknowns=30_000), "predicted"),
])
def test_drag_refuses_unsupported_requests_before_meshing(kwargs, fragment):
    args = dict(h=0.01, dim=3) | kwargs
    with pytest.raises(InputError) as caught:
        dragkit.drag("sphere", args.pop("h"), **args, method="fem")
    assert fragment in str(caught.value) and isinstance(caught.value, ValueError)


@pytest.mark.parametrize("body", [None, 3, {"kind": "sphere"}])
def test_drag_refuses_a_body_that_is_not_one(body):
    with pytest.raises(InputError, match="`body` must be a dragkit Body"):
        dragkit.drag(body, 0.01, dim=3, method="fem")


@pytest.mark.parametrize("shape, fragment", [
    (dict(alpha=1e6), "under- or overflow"), (dict(alpha=1e3, width=2.0), "tall"),
    (dict(alpha=1.0, gamma=1e300), "tall"), (dict(alpha=1.0, gamma=1e-300), "so flat"),
])
def test_degenerate_power_bodies_are_refused(shape, fragment):
    with pytest.raises(InputError, match=fragment):
        dragkit.drag("power", 0.01, dim=3, **shape, method="fem")


@pytest.mark.parametrize("radius", [1e-10, 1e13])
def test_bodies_beyond_the_sizes_gmsh_meshes_are_refused(radius):
    # measured (limits.SIZE_MIN, SIZE_MAX): R = 1e-15 and 1e20 failed at their largest gaps
    # (inverted cells), R = 1e30 never finished meshing, R = 1e-100 stopped gmsh
    with pytest.raises(InputError, match=r"size .* must lie in \[1e-09, 1e\+12\]"):
        dragkit.drag("sphere", 0.01 * radius, dim=3, radius=radius, method="fem")
    assert check_request(make_body("sphere", radius=1e-9), 1e-11, 3, 1e-5, 2_000_000)


def test_a_refused_aspect_names_the_bodys_own_parameters():
    with pytest.raises(InputError, match=r"within 1000 : 1 .*: change a or b\.$"):
        dragkit.drag("spheroid", 0.01, dim=3, a=1e-6, b=1.0, method="fem")


def test_the_range_scales_with_the_body():
    # h/R is what counts: a sphere of radius 1e-3 at h = 1e-9 is h/R = 1e-6, supported
    body = make_body("sphere", radius=1e-3)
    assert check_request(body, 1e-9, 3, 1e-5, 2_000_000)[0] == 1e-9
    with pytest.raises(InputError, match=r"\[1e-10, 10\]"):
        check_request(body, 1e-11, 3, 1e-5, 2_000_000)
    assert (H_RATIO_MIN, H_RATIO_MAX[2], H_RATIO_MAX[3]) == (1e-7, 10.0, 1e4)


def test_integer_and_dim_checks():
    assert check_integer("n", 2e6, 1, 10**7) == 2_000_000
    assert check_dim(np.int64(2)) == 2
    for bad in (2.5, "3", True, None, math.nan):
        with pytest.raises(InputError):
            check_integer("n", bad, 1, 10)


@pytest.mark.parametrize("ratio, c", [(1e-7, 0.2), (1e-4, 0.5), (1e-2, 0.3), (1.0, 1.0),
                                      (10.0, 0.2), (3e-3, 0.7)])
def test_predicted_unknowns_match_real_meshes(ratio, c, monkeypatch):
    # the prediction (from SIZE_U, measured on these meshes) guards memory before meshing:
    # within a factor 2.1 of the real level-0 mesh, here and in between the measured points
    monkeypatch.undo()
    from dragkit.drag_solver import _unknowns, drag_guess
    from dragkit.estimates import truncation_radius
    from dragkit.meshing import MeshSizing, build_meshes

    body = make_body("sphere")
    L = truncation_radius(body, ratio, 3, 1e-6 * drag_guess(body, ratio, 3))
    real = _unknowns(build_meshes(body, ratio, L, sizing=MeshSizing(c=c), levels=1)[0])
    assert 1 / 2.1 <= predicted_unknowns(ratio, c) / real <= 2.1


def test_predicted_ladder_matches_the_measured_costs():
    # README "What rtol costs" (sphere, h/R = 0.01): rtol 1e-5 -> 22 273 unknowns, 1e-7 ->
    # 71 307; rtol 1e-9 measured 2026-12-15: 4 levels, 637 539 unknowns
    for rtol, unknowns in ((1e-5, 22_273), (1e-7, 71_307), (1e-9, 637_539)):
        levels, predicted = predicted_ladder(rtol, 1e-2)
        assert 1 / 1.5 <= predicted / unknowns <= 1.5
    assert predicted_ladder(1e-9, 1e-2)[0] == 4


def test_mesh_requests_are_bounded_before_meshing():
    with pytest.raises(InputError, match="before meshing"):
        check_mesh_request(1e-2, 1e-9, 5)
    with pytest.raises(InputError, match="before meshing"):
        check_mesh_request(1e-2, 0.5, 20)
    check_mesh_request(1e-2, 0.5, 7)  # the 7-level ladder of `dragkit convergence` fits
    with pytest.raises(InputError, match="sizing.c"):
        from dragkit.meshing import MeshSizing

        MeshSizing(c=-1.0)


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(c=-1.0), "`c` must lie in"), (dict(c=0.0), "`c` must lie in"),
    (dict(c=1e-9), "before meshing"), (dict(levels=2.5), "integer"), (dict(h=1e300), "h/R"),
])
def test_refinement_ladder_refuses_before_meshing(kwargs, fragment):
    args = dict(h=0.01, levels=5) | kwargs
    with pytest.raises(InputError, match=fragment):
        dragkit.refinement_ladder(make_body("sphere"), 3, args.pop("h"), args.pop("levels"),
                                  **args)


def test_near_contact_guess_is_cheap_and_close():
    # the domain-sizing guess used Brenner's series, ~(h/R)^(-1/2) terms: at 1e-300 it hung
    from dragkit.drag_solver import NEAR_CONTACT, drag_guess
    from dragkit.reference import brenner_drag, jeffrey_onishi_drag

    body = make_body("sphere")
    h = 0.99 * NEAR_CONTACT
    assert abs(drag_guess(body, h, 3) / brenner_drag(h) - 1) < 3e-4
    assert abs(drag_guess(body, h, 2) / jeffrey_onishi_drag(h) - 1) < 2e-4
    assert math.isfinite(drag_guess(body, 1e-300, 3))


def test_table_spec_uses_the_same_check():
    from dragkit.tables.spec import parse_spec

    spec = {"name": "t", "dim": 3, "rtol": 1e-5, "family": {"kind": "linear", "alpha0": 1.0},
            "grid": {"xi": [0.0], "h": [0.1, 1e300]}}
    with pytest.raises(SpecError, match=r"key `grid.h\[1\]`.*h/R <= 10000"):
        parse_spec(spec, path="t.toml")
    with pytest.raises(SpecError, match="key `rtol`"):
        parse_spec(spec | {"rtol": 1e-15, "grid": {"xi": [0.0], "h": [0.1]}}, path="t.toml")
    with pytest.raises(SpecError, match="key `rtol`.*predicted"):
        parse_spec(spec | {"rtol": 1e-9, "max_unknowns": 30_000,
                           "grid": {"xi": [0.0], "h": [0.1]}}, path="t.toml")
    with pytest.raises(SpecError, match="key `fit.h_max`"):
        parse_spec(spec | {"grid": {"xi": [0.0], "h": [0.1, 0.2, 0.4]}, "fit": {"h_max": 0.15}},
                   path="t.toml")


def test_fit_point_minimum_agrees_with_the_spec_check():
    from dragkit.tables.fit import MIN_POINTS
    from dragkit.tables.spec import FIT_MIN_POINTS

    assert MIN_POINTS == FIT_MIN_POINTS


@pytest.mark.parametrize("source, fragment", [
    (None, "got None"), (3, "got 3"), ("", "got ''"), ("/nonexistent/t.csv", "no such file"),
    ("tables", "is a directory"), ("tables/d1.toml", "expected a .csv file"),
    ("no-such-table", "shipped: cylinder, d1, sphere"),
])
def test_load_table_says_what_is_wrong_with_the_path(source, fragment, monkeypatch):
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parent.parent)
    with pytest.raises(TableError, match=fragment.replace(".", r"\.")) as caught:
        dragkit.load_table(source)
    assert "is missing" not in str(caught.value)  # it used to blame the JSON provenance


def test_a_shipped_table_loads_by_name_from_anywhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    table = dragkit.load_table("sphere")  # hash-checked like any table
    assert table.source.endswith("sphere.csv")
    exact = dragkit.brenner_drag(0.01)
    assert abs(table(0.01, 0.0) / exact - 1) < 1e-5  # README: between nodes <= 5.7e-6


@pytest.mark.parametrize("runs", [None, 3, "scenes/paper-rigid.toml", []])
def test_simulate_refuses_what_is_not_a_run(runs):
    with pytest.raises(InputError, match="`runs` must be"):
        dragkit.simulate(runs)


def test_rtol_floor_is_documented():
    assert RTOL_MIN == 1e-10 and MAX_UNKNOWNS == 10_000_000


def test_brenner_series_refuses_gaps_it_cannot_sum_in_reasonable_time():
    # ~(h/R)^(-1/2) terms: 1e-300 meant 1.6e151 terms (a hang); 1e-12 takes ~2 s
    from dragkit.reference import BRENNER_MIN_RATIO, brenner_drag

    with pytest.raises(InputError, match="h/R >= 1e-12"):
        brenner_drag(1e-300)
    with pytest.raises(InputError, match="sphere_lubrication_limit"):
        brenner_drag(0.5 * BRENNER_MIN_RATIO * 2.0, 2.0)

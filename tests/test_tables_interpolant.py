"""load_table and the DragTable interpolant, on synthetic tables (no FEM solve).

Synthetic tables hold exact drags: Brenner's sphere series (N = 3) and Jeffrey &
Onishi's cylinder formula (N = 2) from dragkit.reference, and the lubrication
closed form of the d1 family (dragkit.lubrication.power_law_drag) across xi.
The interpolation error is then the whole error, so accuracy claims can be
checked against the truth.
"""

import hashlib
import json
import warnings

import numpy as np
import pytest
from conftest import REL_ERROR, write_synthetic_table

from dragkit.errors import InputError, OutOfRangeError, TableError
from dragkit.geometry import Sphere
from dragkit.lubrication import power_law_drag
from dragkit.reference import brenner_drag, jeffrey_onishi_drag
from dragkit.tables import TableExtrapolationWarning, load_table
from dragkit.tables.families import ExponentFamily, ListFamily

SPHERE_H = np.geomspace(1e-4, 10.0, 41)  # the grid of the shipped sphere table


@pytest.fixture(scope="module")
def sphere_path(tmp_path_factory):
    D = np.array([brenner_drag(h) for h in SPHERE_H])[:, None]
    return write_synthetic_table(tmp_path_factory.mktemp("sphere"), "sphere", SPHERE_H, [0.0],
                                 D, family=ListFamily(((0.0, Sphere(1.0)),)), dim=3)


def d1_alpha(xi):
    p = 1.5 + 20.0 * xi
    return p / (3.0 - p)


D1_H = np.geomspace(1e-4, 1e-1, 13)
D1_XI = np.linspace(-0.01, 0.01, 9)


@pytest.fixture(scope="module")
def d1_path(tmp_path_factory):
    D = np.array([[power_law_drag(h, d1_alpha(x), 0.5, 2) + 7.4 for x in D1_XI] for h in D1_H])
    family = ExponentFamily(dim=2, p0=1.5, p1=20.0, gamma=0.5, width=1.0)
    return write_synthetic_table(tmp_path_factory.mktemp("d1"), "d1", D1_H, D1_XI, D,
                                 family=family, dim=2)


def test_interpolant_between_nodes_matches_brenner(sphere_path):
    table = load_table(sphere_path)
    h = np.geomspace(1e-4, 10.0, 801)
    exact = np.array([brenner_drag(x) for x in h])
    error = np.abs(table(h) / exact - 1)
    # Measured 5.6e-6 (in the last interval, 7.5 <= h <= 10; below h = 0.3: < 1e-6):
    # the not-a-knot cubic spline on 8 points per decade.
    assert error.max() < 6e-6, f"max interpolation error {error.max():.2e}"
    assert error[h < 0.3].max() < 1e-6
    np.testing.assert_allclose(table(SPHERE_H), [brenner_drag(x) for x in SPHERE_H], rtol=1e-13)


def test_error_estimate_bounds_the_true_error(sphere_path):
    table = load_table(sphere_path)
    h = np.geomspace(1e-4, 10.0, 801)
    true = np.abs(table(h) / np.array([brenner_drag(x) for x in h]) - 1)
    estimate = table.error_estimate(h)
    fem_part = 2 * REL_ERROR  # the node term: Lebesgue factor 2 x the synthetic 1e-7
    assert np.all(estimate - fem_part >= true), "the estimate is below the true error"
    # and not uselessly pessimistic: within 4x of the true maximum (measured 3.6x)
    assert estimate.max() < 4 * true.max() + fem_part


@pytest.mark.parametrize("reference, dim", [(brenner_drag, 3), (jeffrey_onishi_drag, 2)])
@pytest.mark.parametrize("n, low, high", [(17, 1e-4, 1.0), (26, 1e-4, 10.0), (31, 1e-4, 10.0),
                                          (21, 1e-5, 1.0), (36, 1e-3, 3.0)])
def test_error_estimate_bounds_every_interval(tmp_path, reference, dim, n, low, high):
    h = np.geomspace(low, high, n)
    D = np.array([reference(x) for x in h])[:, None]
    path = write_synthetic_table(tmp_path, "t", h, [0.0], D, dim=dim,
                                 family=ListFamily(((0.0, Sphere(1.0)),)))
    table = load_table(path)
    probe = np.geomspace(low, high, 15 * n)
    true = np.abs(np.log(table(probe) / np.array([reference(x) for x in probe])))
    margin = (table.error_estimate(probe) - 2 * REL_ERROR) / np.maximum(true, 1e-15)
    # Grids where a single coarse spline failed (26 and 31 points, measured ratios 0.40, 0.28)
    # are among these; with two staggered coarse splines the lowest ratio measured is 1.6.
    assert margin.min() >= 1.0, f"estimate / true error = {margin.min():.2f} somewhere"


def test_partials_match_finite_differences(d1_path):
    table = load_table(d1_path)
    h, xi = np.array([1.3e-4, 2e-3, 0.05]), np.array([-0.0093, 0.001, 0.0061])
    D, D_h, D_xi = table.partials(h, xi)
    dh, dxi = 1e-6 * h, 1e-7
    fd_h = (table(h + dh, xi) - table(h - dh, xi)) / (2 * dh)
    fd_xi = (table(h, xi + dxi) - table(h, xi - dxi)) / (2 * dxi)
    # central differences: truncation ~ (step)^2 f''' ~ 1e-10 relative, rounding ~ 1e-9
    np.testing.assert_allclose(D_h, fd_h, rtol=1e-6)
    np.testing.assert_allclose(D_xi, fd_xi, rtol=1e-6)


def test_partials_are_continuous_across_nodes(d1_path):
    # C^2 spline: the first partials are continuous at the nodes (to rounding).
    table = load_table(d1_path)
    node, xi = D1_H[5], 0.0031
    left = np.array(table.partials(node * (1 - 1e-11), xi))
    right = np.array(table.partials(node * (1 + 1e-11), xi))
    np.testing.assert_allclose(left, right, rtol=1e-8)
    node_xi = D1_XI[3]
    left = np.array(table.partials(3e-3, node_xi - 1e-13))
    right = np.array(table.partials(3e-3, node_xi + 1e-13))
    np.testing.assert_allclose(left, right, rtol=1e-8)


def test_interpolation_across_xi(d1_path):
    table = load_table(d1_path)
    xi = np.linspace(-0.01, 0.01, 161)
    for h in D1_H[[0, 6, 12]]:  # at h nodes: the xi direction alone
        exact = np.array([power_law_drag(h, d1_alpha(x), 0.5, 2) + 7.4 for x in xi])
        error = np.abs(table(h, xi) / exact - 1)
        # 9 columns: measured 4.0e-7 at worst (the lubrication prefactor's curvature in xi)
        assert error.max() < 1e-6, f"h={h}: {error.max():.2e}"


def test_scalar_and_vector_calls_agree(d1_path):
    table = load_table(d1_path)
    D, D_h, D_xi = table.partials(2e-3, 0.004)
    assert all(isinstance(v, float) for v in (D, D_h, D_xi))
    arrays = table.partials(np.array([2e-3, 2e-3]), np.array([0.004, 0.004]))
    np.testing.assert_allclose(np.array(arrays)[:, 0], [D, D_h, D_xi], rtol=1e-15)
    assert table(np.full((2, 3), 2e-3), 0.004).shape == (2, 3)


def test_single_column_table_is_a_function_of_h(sphere_path):
    table = load_table(sphere_path)
    assert table.xi_range == (0.0, 0.0) and table.h_range == (1e-4, 10.0)
    assert table(0.01) == table(0.01, 0.0)
    assert table.partials(0.01)[2] == 0.0
    with pytest.raises(OutOfRangeError, match=r"xi = 0.1 is outside \[0, 0\]"):
        table(0.01, 0.1)


def test_extrapolation_below_the_table_is_flagged_and_warned_once(sphere_path):
    table = load_table(sphere_path)
    h = np.array([1e-6, 1e-5, 5e-5, 1e-3])
    np.testing.assert_array_equal(table.extrapolated(h), [True, True, True, False])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        D = table(h)
        table(1e-6)
        table.partials(np.array([1e-7]))
    assert [w.category for w in caught] == [TableExtrapolationWarning]  # once per table
    assert "below the smallest gap" in str(caught[0].message)
    exact = np.array([brenner_drag(x) for x in h])
    # the fitted law D ~ C h^-p + c3 two decades below h_lo: measured -0.23 % (Brenner's
    # log term (1/5) ln(1/h) is not a power law); one decade: -0.11 %
    np.testing.assert_allclose(D, exact, rtol=3e-3)
    assert np.isnan(table.error_estimate(1e-5))  # not estimated outside the grid


def test_law_below_the_table_refuses_gaps_beyond_a_double(sphere_path):
    # the sphere's law D ~ h^-1 has dD/dh ~ h^-2: beyond a double below h ~ 1e-154
    table = load_table(sphere_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TableExtrapolationWarning)
        D, D_h, _ = table.partials(1e-150)
        assert np.isfinite(D) and np.isfinite(D_h)
        for h in (1e-200, np.array([1e-3, 1e-300])):
            with pytest.raises(OutOfRangeError, match=r"exceeds what a double holds; it can "
                               r"be evaluated for h >= [0-9.]+e-15[0-9]"):
                table(h)


def test_extrapolation_is_continuous_at_the_smallest_gap(d1_path):
    table = load_table(d1_path)
    h_lo = table.h_range[0]
    xi = 0.0042
    inside = np.array(table.partials(h_lo, xi))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TableExtrapolationWarning)
        below = np.array(table.partials(h_lo * (1 - 1e-9), xi))
        D_h_fd = (table(h_lo * 0.999, xi) - table(h_lo * 0.998, xi)) / (h_lo * 0.001)
    np.testing.assert_allclose(below[0], inside[0], rtol=1e-8)  # D is continuous
    # dD/dh jumps by the difference between the fitted and the local exponent: here
    # the synthetic law is exact, so the jump is small (measured 1e-7 relative)
    np.testing.assert_allclose(below[1], inside[1], rtol=1e-6)
    np.testing.assert_allclose(D_h_fd, below[1], rtol=5e-3)
    np.testing.assert_allclose(below[2], inside[2], rtol=1e-6)


def test_slope_jump_at_the_smallest_gap_is_small(sphere_path):
    # Brenner's drag is not a pure power law: the fitted exponent (window h <= 0.03) and the
    # spline's local slope at h_lo = 1e-4 differ by 4.3e-4 relative (measured); D stays C^0.
    table = load_table(sphere_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TableExtrapolationWarning)
        below = table.partials(1e-4 * (1 - 1e-9))
    inside = table.partials(1e-4)
    assert below[0] == pytest.approx(inside[0], rel=1e-8)
    assert below[1] == pytest.approx(inside[1], rel=1e-3)


def test_above_the_table_raises_unless_clamped(sphere_path, d1_path):
    with pytest.raises(OutOfRangeError, match="h = 20 is above the largest gap 10.*clamp=True"):
        load_table(sphere_path)(20.0)
    clamped = load_table(sphere_path, clamp=True)
    D, D_h, _ = clamped.partials(20.0)
    assert D == clamped(10.0) and D_h == 0.0
    d1 = load_table(d1_path, clamp=True)
    D, _, D_xi = d1.partials(1e-3, 0.05)
    assert D == d1(1e-3, 0.01) and D_xi == 0.0
    with pytest.raises(OutOfRangeError, match=r"xi = 0.05 is outside \[-0.01, 0.01\]"):
        load_table(d1_path)(1e-3, 0.05)


def test_bad_queries(sphere_path, d1_path):
    with pytest.raises(InputError, match="finite gap > 0"):
        load_table(sphere_path)(-1.0)
    with pytest.raises(InputError, match="has 9 xi columns; call it as table"):
        load_table(d1_path)(1e-3)


def _rewrite(path, text):
    path.write_text(text)
    return path


def test_modified_csv_is_caught(tmp_path, sphere_path):
    copy = tmp_path / "sphere.csv"
    lines = sphere_path.read_text().splitlines(keepends=True)
    lines[5] = lines[5].replace(",", ",1", 1)  # one changed number
    _rewrite(copy, "".join(lines))
    copy.with_suffix(".json").write_text(sphere_path.with_suffix(".json").read_text())
    with pytest.raises(TableError, match=r"sphere\.csv: sha256 is .* records .* modified"):
        load_table(copy)


def test_truncated_csv_is_caught(tmp_path, sphere_path):
    copy = _rewrite(tmp_path / "sphere.csv", sphere_path.read_text()[:-40])
    copy.with_suffix(".json").write_text(sphere_path.with_suffix(".json").read_text())
    with pytest.raises(TableError, match="truncated"):
        load_table(copy)


def test_missing_json_is_caught(tmp_path, sphere_path):
    copy = _rewrite(tmp_path / "sphere.csv", sphere_path.read_text())
    with pytest.raises(TableError, match=r"sphere\.csv: its provenance sphere\.json is missing"):
        load_table(copy)


def _with_matching_json(path, text):
    path.write_text(text)
    digest = hashlib.sha256(text.encode()).hexdigest()
    path.with_suffix(".json").write_text(json.dumps({"csv": {"sha256": digest}}))
    return path


def test_missing_columns_are_named(tmp_path):
    path = _with_matching_json(tmp_path / "t.csv", "h,xi,D\n0.1,0,5.0\n")
    with pytest.raises(TableError, match=r"t\.csv: columns error_estimate are missing"):
        load_table(path)


def test_damaged_cells_and_incomplete_grids(tmp_path):
    path = _with_matching_json(tmp_path / "a.csv", "h,xi,D,error_estimate\n0.1,0,x,1\n")
    with pytest.raises(TableError, match=r"a\.csv: line 2, column `D`: expected a number"):
        load_table(path)
    path = _with_matching_json(tmp_path / "b.csv",
                               "h,xi,D,error_estimate\n0.1,0,5,1\n0.2,0,4,1\n0.1,1,6,1\n")
    with pytest.raises(TableError, match="do not form a full grid of 2 h x 2 xi"):
        load_table(path)
    path = _with_matching_json(tmp_path / "c.csv", "h,xi,D,error_estimate\n0.1,0,nan,1\n")
    with pytest.raises(TableError, match="h = 0.1, xi = 0 has no positive finite D"):
        load_table(path)


def test_a_single_gap_cannot_be_interpolated(tmp_path):
    path = write_synthetic_table(tmp_path, "one", np.array([0.1]), [0.0], np.array([[5.0]]),
                                 family=ListFamily(((0.0, Sphere(1.0)),)), dim=3)
    with pytest.raises(TableError, match="needs at least 2 gaps; the table has 1"):
        load_table(path)


def test_the_interpolant_loads_no_fem_stack():
    # the reduced ODE model imports load_table: it must not pull in skfem, gmsh or the solver
    from conftest import modules_loaded_by

    code = ("from dragkit.tables import load_table, load_spec; "
            "import dragkit.tables.fit, dragkit.tables.interpolant")
    heavy = ("skfem", "gmsh", "dragkit.drag_solver", "dragkit.stokes", "pypardiso")
    assert modules_loaded_by(code, heavy) == []


@pytest.mark.parametrize("n_xi, n_h", [(2, 9), (3, 9), (9, 2), (9, 3), (2, 2)])
def test_small_grids_have_partials_too(tmp_path, n_xi, n_h):
    # degree min(3, n - 1) per direction; a direction with 2 nodes is linear (in log D)
    h, xi = np.geomspace(1e-4, 1e-1, n_h), np.linspace(-0.01, 0.01, n_xi)
    D = np.array([[power_law_drag(g, d1_alpha(x), 0.5, 2) for x in xi] for g in h])
    table = load_table(write_synthetic_table(
        tmp_path, "t", h, xi, D, dim=2, family=ExponentFamily(dim=2, p0=1.5, p1=20.0)))
    np.testing.assert_allclose(table(h[:, None], xi[None, :]), D, rtol=1e-13)  # interpolates
    g, x = 3e-3, 0.0031
    _, D_h, D_xi = table.partials(g, x)
    assert D_h == pytest.approx((table(g * (1 + 1e-6), x) - table(g * (1 - 1e-6), x))
                                / (2e-6 * g), rel=1e-6)
    assert D_xi == pytest.approx((table(g, x + 1e-7) - table(g, x - 1e-7)) / 2e-7, rel=1e-6)


def test_partials_at_the_edges_of_the_grid(d1_path):
    # within the edge tolerance (1e-12 relative) a point is inside: it keeps its partials
    table = load_table(d1_path)
    (h_lo, h_hi), (x_lo, x_hi) = table.h_range, table.xi_range
    for h, xi in ((h_lo * (1 - 1e-13), 0.001), (h_hi * (1 + 1e-13), x_hi * (1 + 1e-13)),
                  (h_lo, x_lo)):
        D, D_h, D_xi = table.partials(np.array([h]), np.array([xi]))
        assert D_h[0] < 0 and D_xi[0] != 0.0
        assert not table.extrapolated(h)


def test_a_too_large_c3_is_dropped_in_its_own_column_only():
    # the fitted far-field constant must stay a small correction below h_lo (< D(h_lo)/2);
    # a column where it is not continues as the pure power law, and says so
    from dragkit.tables import DragTable

    h, xi = np.geomspace(1e-3, 1.0, 8), np.array([0.0, 0.5, 1.0])
    D = np.outer(h**-1.0, [1.0, 1.0, 1.0])
    laws = [{"p": 1.0, "c3": 0.1}, {"p": 1.0, "c3": 0.2}, {"p": 1.0, "c3": 900.0}]
    table = DragTable(h, xi, D, 1e-7 * D, laws)
    assert table.pure_power_columns == (1.0,)
    with pytest.warns(TableExtrapolationWarning, match=r"xi = \(1.0,\)"):
        table(1e-4, 0.0)

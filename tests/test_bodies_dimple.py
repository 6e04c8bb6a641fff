"""Profiles with a dimple: the lowest point off the axis (a ring in N = 3).

The full model's interfaces near contact have one (the lubrication pressure pushes the
bottom in). Checked: the lowest point and the shift, the Reynolds quadrature against
the ring law (``dragkit.lubrication.ring_drag``, derived in its docstring), and the FEM
drag against the Reynolds drag of the same gap as h -> 0.
"""

import json

import numpy as np
import pytest

from dragkit.cli import main
from dragkit.drag_solver import drag
from dragkit.errors import InputError
from dragkit.geometry import Profile, make_body
from dragkit.lubrication import (
    RING_EXPONENT,
    body_lubrication_drag,
    body_theory_exponent,
    lubrication_drag,
    near_contact_drag,
    ring_drag,
)
from dragkit.meshing.gap import plan_gap_block

DEPTH, WIDTH = 0.01, 0.05  # the bump on the axis of the unit ball that makes the dimple


def dimpled(n: int) -> Profile:
    """The unit ball's outline with a Gaussian bump DEPTH x WIDTH at the bottom, n points."""
    theta = np.linspace(0.0, np.pi, n)
    x, z = np.sin(theta), 1.0 - np.cos(theta) + DEPTH * np.exp(-(np.sin(theta) / WIDTH) ** 2)
    x[-1] = 0.0
    return Profile(x=tuple(x), z=tuple(z), name="dimple")


@pytest.fixture(scope="module")
def body():
    return dimpled(2001)


def exact_outline(x):
    """f(x) = 1 - sqrt(1 - x^2) + DEPTH exp(-(x/WIDTH)^2): the lower surface sampled above."""
    return 1.0 - np.sqrt(1.0 - x**2) + DEPTH * np.exp(-((x / WIDTH) ** 2))


def exact_lowest():
    """x0 with f'(x0) = 0 (brentq), psi(0) = f(0) - f(x0) and gamma = f''(x0) / 2."""
    from scipy.optimize import brentq

    def slope(x):
        return x / np.sqrt(1 - x**2) - 2 * DEPTH * x / WIDTH**2 * np.exp(-((x / WIDTH) ** 2))

    x0 = brentq(slope, 0.5 * WIDTH, 0.3, xtol=1e-15)
    step = 1e-4
    curvature = (exact_outline(x0 + step) - 2 * exact_outline(x0) + exact_outline(x0 - step))
    return x0, DEPTH - exact_outline(x0) + exact_outline(0.0) - DEPTH, curvature / step**2 / 2


def test_the_lowest_point_of_a_dimple_is_the_spline_minimum(body):
    x0, bottom, gamma = exact_lowest()
    assert body.lowest_x == pytest.approx(x0, rel=1e-5)
    assert float(body.profile(0.0)) == pytest.approx(bottom, rel=1e-5)
    assert body.local_law == (1.0, pytest.approx(gamma, rel=1e-4))
    assert abs(float(body.profile(body.lowest_x))) < 1e-15
    assert abs(float(body.slope(body.lowest_x))) < 1e-9
    assert body.profile(np.linspace(0.0, 0.5, 20001)).min() >= -1e-15
    again = make_body(**body.params())  # tables rebuild bodies from their points: same bits
    assert again.x == body.x and again.z == body.z and again.lowest_x == body.lowest_x
    assert "lowest point at x = 0.07" in body.label()


def test_a_profile_with_its_lowest_point_on_the_axis_is_unchanged():
    theta = np.linspace(0.0, np.pi, 65)
    x, z = np.sin(theta), 1.0 - np.cos(theta)
    x[-1] = 0.0
    body = Profile(x=tuple(x), z=tuple(z))
    assert body.lowest_x == 0.0 and body.z[0] == 0.0 and body.local_law[0] == 1.0
    shifted = Profile(x=tuple(x), z=tuple(z + 3.0))  # the bottom point goes to the origin
    assert shifted.z == pytest.approx(body.z, abs=1e-14) and shifted.lowest_x == 0.0


def test_the_reynolds_drag_of_a_dimple_tends_to_the_ring_law(body):
    # D_lub -> c_N x0^k (3 pi/8) gamma^-1/2 h^-5/2 with corrections O(h / (gamma x0^2)):
    # measured 9.4e-3, 9.7e-4, 1.1e-4 (N = 2) and 1.8e-2, 1.8e-3, 1.9e-4 (N = 3) at
    # h = 1e-4, 1e-5, 1e-6, where h / (gamma x0^2) = 9.2e-3, 9.2e-4, 9.2e-5
    gamma = body.local_law[1]
    for dim in (2, 3):
        gaps = (1e-4, 1e-5, 1e-6)
        misses = [body_lubrication_drag(body, h, dim).value / near_contact_drag(body, h, dim) - 1
                  for h in gaps]
        assert 0 < misses[-1] < 3e-4
        assert 5 < misses[0] / misses[1] < 20 and 5 < misses[1] / misses[2] < 20  # O(h)
    assert near_contact_drag(body, 1e-5, 3) == ring_drag(1e-5, body.lowest_x, gamma, 3)
    assert body_theory_exponent(body, 3).exponent == RING_EXPONENT == -2.5


def test_the_quadrature_refuses_a_minimum_outside_the_body():
    with pytest.raises(InputError, match="`at`"):
        lubrication_drag(lambda r: 1e-3 + (r - 2.0) ** 2, 3, r_max=1.0, at=2.0)


def test_the_gap_block_is_graded_about_the_lowest_point(body):
    block = plan_gap_block(body, 1e-6, 0.5)
    assert block is not None
    spacing = np.diff(block.columns)
    finest = int(np.argmin(spacing))
    assert abs(block.columns[finest] - body.lowest_x) < 0.01 * body.lowest_x
    assert spacing[0] > 10 * spacing[finest]  # coarse at the axis, above the dimple's floor


@pytest.mark.parametrize("dim", [2, 3])
def test_the_fem_drag_of_a_dimple_meets_the_reynolds_drag(body, dim):
    # Near contact the Stokes drag of the same gap approaches Reynolds' (both computed here,
    # the FEM to rtol 1e-4 with its estimate): measured D/D_lub - 1 = 3.9e-3 (N = 3) and
    # 2.3e-3 (N = 2) at h = 1e-3, 2.3e-4 and 2.2e-4 at h = 1e-4: O(h)
    misses = []
    for h in (1e-3, 1e-4):
        result = drag(body, h, dim=dim, rtol=1e-4, method="fem")
        assert result.converged, result.message
        misses.append(result.D / body_lubrication_drag(body, h, dim).value - 1)
    assert 0 < misses[1] < 5e-4 and 5 < misses[0] / misses[1] < 20


def test_cli_lubrication_names_the_ring_law(tmp_path, capsys):
    theta = np.linspace(0.0, np.pi, 401)
    x, z = np.sin(theta), 1 - np.cos(theta) + DEPTH * np.exp(-(np.sin(theta) / WIDTH) ** 2)
    x[-1] = 0.0
    path = tmp_path / "dimple.csv"
    path.write_text("x,z\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(x.tolist(), z.tolist())))
    code = main(["lubrication", "--dim", "3", "--body", "profile", "--file", str(path),
                 "--h", "1e-5", "--json"])
    row = json.loads(capsys.readouterr().out)[0]
    assert code == 0 and row["closed_form"] == "ring" and row["theory_exponent"] == -2.5
    assert row["x0"] == pytest.approx(0.072, rel=0.02) and abs(row["rel_diff"]) < 3e-3

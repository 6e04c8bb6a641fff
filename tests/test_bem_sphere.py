"""The BEM against the exact drags: Brenner's sphere (N = 3), Jeffrey & Onishi's cylinder (N = 2).

For every (h/R, rtol) that the BEM's floor (dragkit.limits.bem_floor) admits:
true error <= estimate <= rtol. The exact values are dragkit.reference's
series (Brenner 1961, summed to 1e-16) and closed form (Jeffrey & Onishi 1981).
"""

import math

import pytest

from dragkit.bem import bem_drag_record
from dragkit.geometry import Sphere
from dragkit.limits import bem_reachable
from dragkit.reference import brenner_drag, jeffrey_onishi_drag

EXACT = {3: brenner_drag, 2: jeffrey_onishi_drag}


def _check(dim, h, rtol):
    if not bem_reachable(rtol, h, dim):
        pytest.skip(f"below the BEM's floor at h/R = {h:g}")
    record = bem_drag_record(Sphere(), h, dim, rtol)
    true = abs(record["D"] / EXACT[dim](h) - 1.0)
    estimate = record["error_estimate"] / abs(record["D"])
    assert record["converged"], record["message"]
    assert true <= estimate <= rtol, (
        f"N={dim} h/R={h:g} rtol={rtol:g}: true {true:.2e}, estimate {estimate:.2e}")
    return record


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("h, rtol", [(1e-3, 1e-6), (1e-2, 1e-8), (1.0, 1e-10)])
def test_bem_meets_the_exact_drag(dim, h, rtol):
    _check(dim, h, rtol)


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
@pytest.mark.parametrize("h", [1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0])
def test_bem_meets_the_exact_drag_over_the_range(dim, h, rtol):
    _check(dim, h, rtol)


def test_bem_sphere_target_case_is_cheap():
    """The issue's target: sphere, h/R = 0.01, rtol 1e-6, in a few hundred unknowns."""
    record = _check(3, 0.01, 1e-6)
    assert record["dofs"] <= 400 and len(record["bem_levels"]) == 3


def test_scaled_sphere_has_the_scaled_drag():
    """D scales like R for a sphere (h/R fixed): D(2R, 2h) = 2 D(R, h)."""
    one = bem_drag_record(Sphere(1.0), 0.05, 3, 1e-8)["D"]
    two = bem_drag_record(Sphere(2.0), 0.1, 3, 1e-8)["D"]
    assert math.isclose(two, 2.0 * one, rel_tol=1e-8)  # both within rtol 1e-8

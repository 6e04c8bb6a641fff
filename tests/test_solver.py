"""The accuracy contract of dragkit.drag: rtol met, honest estimates, hard cases, bad input.

References: Brenner's sphere series and Jeffrey & Onishi's cylinder formula, as
implemented in dragkit.reference (tested on their own in test_reference.py).
"""

import math

import numpy as np
import pytest

from dragkit import drag
from dragkit.errors import InputError
from dragkit.geometry import PowerBody
from dragkit.reference import reference_drag

GAPS = [10.0, 1.0, 0.1, 0.01, 1e-3]  # h/R, the range of the accuracy contract


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("h", GAPS)
def test_sphere_and_cylinder_meet_rtol_honestly(dim, h):
    rtol = 1e-5
    result = drag("sphere", h, dim=dim, rtol=rtol, method="fem")
    exact = reference_drag(dim, h)
    error = abs(result.D - exact)
    assert result.converged, result.message
    assert error <= rtol * exact, f"relative error {error / exact:.2e} > rtol"
    # Honest estimate, stated factor 1: the true error never exceeds the estimate
    # (measured ratio 0.29-0.62 over this grid at rtol 1e-4, 1e-5, 1e-6).
    assert error <= result.error_estimate, f"true {error:.2e} > {result.error_estimate:.2e}"


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("rtol", [1e-3, 1e-4])
def test_estimate_is_honest_at_loose_tolerances(dim, rtol):
    for h in [1.0, 0.05]:
        result = drag("sphere", h, dim=dim, rtol=rtol, method="fem")
        assert abs(result.D - reference_drag(dim, h)) <= result.error_estimate


@pytest.mark.parametrize("dim", [2, 3])
def test_observed_order_is_four(dim):
    result = drag("sphere", 0.01, dim=dim, rtol=1e-5, method="fem")
    # D of Taylor-Hood P2/P1 on P2-curved cells converges like size^4 (energy error squared).
    assert 3.3 <= result.observed_order <= 4.5, result.observed_order
    d = np.diff([level.D for level in result.levels])
    rates = np.log2(np.abs(d[:-1] / d[1:]))
    assert np.all(rates > 3.3), rates


@pytest.mark.parametrize("dim", [2, 3])
def test_traction_check_converges_to_the_dissipation(dim):
    result = drag("sphere", 0.01, dim=dim, rtol=1e-5, method="fem")
    gaps = np.array([abs(level.D_check - level.D) / level.D for level in result.levels])
    # The traction integral converges like size^2 (boundary gradients): each level cuts the
    # gap by at least 2^1.5; measured gaps on the finest level 3e-5 (N = 2), 5e-5 (N = 3).
    assert np.all(gaps[:-1] / gaps[1:] > 2**1.5), gaps
    assert result.check_gap == gaps[-1] < 2e-4


# Below this relative level an estimate is not held to factor 1: measured for alpha = 8,
# h = 1e-5, N = 3 at rtol 1e-4, the estimate 3.5e-9 against a true 5.3e-9 (a run at rtol
# 1e-9 as the truth); every estimate above it was honest.
ESTIMATE_FLOOR = 1e-8


def assert_honest_against_a_tighter_run(result, body, h, dim):
    """No closed form exists for a power body: the truth is a converged tighter run.

    Its rtol is half the run's own estimate (at most 1e-6), so that the controller must
    refine further (one level is usually enough): the same ladder would only repeat the
    numbers. That run's own
    error (its estimate, whose honesty is checked on the exact sphere and cylinder drags
    above) is added to the allowance.
    """
    rtol = max(min(1e-6, result.relative_error_estimate / 2), 1e-9)
    reference = drag(body, h, dim=dim, rtol=rtol, method="fem")
    assert reference.converged, reference.message
    assert reference.dofs > result.dofs  # a finer ladder, not the same numbers again
    true_error = abs(result.D - reference.D)
    assert true_error <= result.rtol * reference.D + reference.error_estimate  # the contract
    allowed = result.error_estimate + reference.error_estimate + ESTIMATE_FLOOR * reference.D
    assert true_error <= allowed, f"true {true_error:.2e} > estimate {result.error_estimate:.2e}"


@pytest.mark.parametrize("alpha", [0.5, 2.0])
def test_power_body_converges(alpha):
    body = PowerBody(alpha=alpha)
    result = drag(body, 0.01, dim=3, rtol=1e-4, method="fem")
    assert result.converged, result.message
    assert result.observed_order > 3.0
    assert_honest_against_a_tighter_run(result, body, 0.01, 3)


def test_quadratic_power_body_approaches_the_sphere_limit():
    # alpha = 1, gamma = 0.5: locally the sphere of radius R = 1/(2 gamma) = 1, so
    # D h -> 6 pi R^2 (paper eq:drag2, N = 3). Measured D h / (6 pi) - 1: 0.089 (h = 1e-2),
    # 0.016 (h = 1e-3); the deviation shrinks roughly like h |log h|.
    deviations = []
    for h in [1e-2, 1e-3]:
        result = drag(PowerBody(alpha=1.0, gamma=0.5), h, dim=3, rtol=1e-5, method="fem")
        deviations.append(result.D * h / (6 * math.pi / (2 * 0.5) ** 2) - 1)
    assert 0 < deviations[1] < deviations[0] / 3
    assert deviations[1] < 0.02


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("h", [1e-4, 1e-5, 1e-6, 1e-7])
def test_tiny_gaps(dim, h):
    # The gap block keeps the cost flat (~6e4-9e4 unknowns, about a second) down to h/R = 1e-7.
    # Stated factor 1 again; the worst measured ratio true/estimate was 0.91 (N = 2, 1e-7).
    result = drag("sphere", h, dim=dim, rtol=1e-5, method="fem")
    exact = reference_drag(dim, h)
    assert result.converged, result.message
    assert abs(result.D - exact) <= min(result.error_estimate, 1e-5 * exact)
    assert result.dofs < 2e5


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [0.25, 8.0])
@pytest.mark.parametrize("h", [1e-2, 1e-5])
def test_sharp_and_flat_bodies(dim, alpha, h):
    body = PowerBody(alpha=alpha)
    result = drag(body, h, dim=dim, rtol=1e-4, method="fem")
    assert result.converged, result.message
    assert np.isfinite(result.D) and result.D > 0
    assert_honest_against_a_tighter_run(result, body, h, dim)


@pytest.mark.parametrize("dim", [2, 3])
def test_far_from_the_wall(dim):
    # h/R = 10: the planar far field needs L of several hundred radii (truncation model)
    result = drag("sphere", 10.0, dim=dim, rtol=1e-6, method="fem")
    exact = reference_drag(dim, 10.0)
    assert result.converged and abs(result.D - exact) <= min(result.error_estimate, 1e-6 * exact)
    assert result.L > 100


def test_resource_limit_is_reported_not_hidden(monkeypatch):
    # rtol 1e-8 needs ~4e5 unknowns at h/R = 0.01: the prediction refuses it at once with a
    # cap of 3e4 (test_limits.py). Switched off, the ladder is coarsened to fit, and the
    # result says that it missed rtol instead of pretending.
    monkeypatch.setattr("dragkit.limits.check_reachable", lambda *args: None)
    result = drag("sphere", 0.01, dim=3, rtol=1e-8, max_unknowns=30_000, method="fem")
    assert not result.converged
    assert "max_unknowns" in result.message and "not converged" in result.message
    assert result.dofs <= 30_000
    assert np.isfinite(result.D) and result.relative_error_estimate > 1e-8
    exact = reference_drag(3, 0.01)
    assert abs(result.D - exact) <= result.error_estimate  # still honest


def test_impossible_resource_limit_is_refused():
    with pytest.raises(InputError, match="`max_unknowns`"):
        drag("sphere", 0.01, dim=3, max_unknowns=500, method="fem")


@pytest.mark.parametrize("kwargs, name", [
    (dict(h=0.0), "h"), (dict(h=-1.0), "h"), (dict(h=math.nan), "h"),
    (dict(rtol=0.0), "rtol"), (dict(rtol=0.2), "rtol"), (dict(rtol=math.nan), "rtol"),
    (dict(dim=4), "dim"), (dict(solver="lu"), "solver"),
])
def test_bad_input_is_refused(kwargs, name):
    args = dict(h=0.1, dim=3) | kwargs
    with pytest.raises(InputError, match=f"`{name}`"):
        drag("sphere", args.pop("h"), **args, method="fem")


@pytest.mark.parametrize("kind, shape, name", [
    ("sphere", dict(radius=0.0), "radius"), ("power", dict(alpha=-1.0), "alpha"),
    ("power", dict(alpha=1.0, gamma=0.0), "gamma"), ("power", dict(alpha=1.0, width=0.0), "width"),
    ("cube", {}, "body"),
])
def test_bad_bodies_are_refused(kind, shape, name):
    with pytest.raises(ValueError, match=f"`{name}`"):
        drag(kind, 0.1, dim=3, **shape, method="fem")

"""Richardson extrapolation and the truncation model (dragkit.estimates)."""

import math

import pytest

from dragkit.estimates import extrapolate, truncation_error, truncation_radius
from dragkit.estimates.richardson import SAFETY
from dragkit.geometry import PowerBody, Sphere


def ladder(exact, terms, levels=3):
    """D_k = exact + sum a (2^-k)^p over the given (a, p) terms."""
    return [exact + sum(a * 2.0 ** (-p * k) for a, p in terms) for k in range(levels)]


def test_pure_order_four_is_extrapolated_exactly():
    e = extrapolate(ladder(10.0, [(1.0, 4)]))
    assert e.method == "richardson" and e.asymptotic
    assert abs(e.value - 10.0) < 1e-13
    assert math.isclose(e.observed_order, 4.0, rel_tol=1e-9)


@pytest.mark.parametrize("q", [5, 6])
@pytest.mark.parametrize("sign", [1, -1])
def test_estimate_bounds_error_with_next_order_term(q, sign):
    # A second term of order q >= 5 (the expansion assumed in the module docstring):
    # the estimate must cover the true error of the extrapolated value.
    values = ladder(5.0, [(0.3, 4), (sign * 0.05, q)])
    e = extrapolate(values)
    assert e.method == "richardson"
    assert abs(e.value - 5.0) <= e.error


def test_estimate_is_not_wildly_pessimistic():
    # with an order-5 second term of the same sign the levels converge faster than order 4
    # (p_obs = 4.2): the estimate covers the overshoot of the nominal extrapolation, and
    # stays within a few times the truth (measured 3.8x)
    values = ladder(5.0, [(0.3, 4), (0.2, 5)], levels=4)
    e = extrapolate(values)
    assert e.observed_order > 4
    assert abs(e.value - 5.0) <= e.error <= 5 * abs(e.value - 5.0)


def test_estimate_of_slower_levels_is_the_romberg_term():
    # a second term of the opposite sign: p_obs < 4, no order-change term, SAFETY x the truth
    values = ladder(5.0, [(0.3, 4), (-0.05, 5)], levels=4)
    e = extrapolate(values)
    assert e.observed_order < 4
    assert abs(e.value - 5.0) * SAFETY * 0.9 <= e.error <= abs(e.value - 5.0) * SAFETY * 1.1


def test_low_order_ladder_falls_back_to_the_finest_value():
    # order 2 (e.g. a body with a singular tip): not asymptotic for p = 4; the finest value
    # is kept and its error is estimated with the observed order, exactly for a pure power.
    values = ladder(1.0, [(0.5, 2)])
    e = extrapolate(values)
    assert e.method == "finest" and not e.asymptotic
    assert math.isclose(e.observed_order, 2.0, rel_tol=1e-12)
    assert math.isclose(e.error, abs(values[-1] - 1.0), rel_tol=1e-9)


def test_oscillating_ladder_is_estimated_conservatively():
    e = extrapolate([1.0 + 1e-3, 1.0 - 5e-4, 1.0 + 2e-4])
    assert e.method == "finest" and math.isnan(e.observed_order)
    assert e.error >= abs(e.value - 1.0)


def test_converged_ladder_reports_roundoff():
    e = extrapolate([2.0, 2.0, 2.0])
    assert e.value == 2.0 and 0 < e.error < 1e-12


def test_extrapolation_needs_three_levels():
    with pytest.raises(ValueError, match="three"):
        extrapolate([1.0, 2.0])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("body", [Sphere(1.0), PowerBody(alpha=3.0)])
def test_truncation_radius_inverts_the_model(dim, body):
    h, budget = 0.1, 1e-6
    L = truncation_radius(body, h, dim, budget)
    assert truncation_error(body, h, dim, L) <= budget * (1 + 1e-12)
    # the minimal radius is used only when it is the binding constraint
    L_loose = truncation_radius(body, h, dim, 1e3)
    assert L_loose >= 8 * max(body.scale, h + body.height / 2)


def test_truncation_grows_with_gap_and_falls_with_radius():
    s = Sphere()
    assert truncation_error(s, 10.0, 2, 100.0) > truncation_error(s, 0.1, 2, 100.0)
    assert truncation_error(s, 0.1, 3, 200.0) < truncation_error(s, 0.1, 3, 100.0) / 16

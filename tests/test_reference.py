"""Exact sphere-wall and cylinder-wall drags (dragkit.reference)."""

import math
from decimal import Decimal, getcontext

import pytest
from numpy.testing import assert_allclose

from dragkit.errors import InputError
from dragkit.reference import (
    _beta_minus_tanh,
    brenner_drag,
    cylinder_lubrication_limit,
    jeffrey_onishi_drag,
    reference_drag,
    sphere_lubrication_limit,
)


def brenner_decimal(h: float, digits: int = 50) -> float:
    """Brenner's series evaluated naively in 50-digit decimal arithmetic (no cancellation care)."""
    getcontext().prec = digits
    d = Decimal(h)
    beta = (1 + d + (d * (2 + d)).sqrt()).ln()

    def sinh(x):
        return (x.exp() - (-x).exp()) / 2

    total, n = Decimal(0), 1
    while True:
        m = 2 * n + 1
        num = 2 * sinh(m * beta) + m * sinh(2 * beta)
        den = 4 * sinh((n + Decimal(0.5)) * beta) ** 2 - m * m * sinh(beta) ** 2
        term = Decimal(n * (n + 1)) / ((2 * n - 1) * (2 * n + 3)) * (num / den - 1)
        total += term
        if m * beta > 60:  # terms ~ y^2 e^-y: far below 1e-20 of the sum
            break
        n += 1
    lam = Decimal(4) / 3 * sinh(beta) * total
    return float(6 * Decimal(math.pi) * lam)


@pytest.mark.parametrize("h", [1e-3, 0.05, 1.0, 9.0])
def test_brenner_matches_high_precision_evaluation(h):
    # Source: the series itself in 50-digit arithmetic; the float version must lose
    # nothing to cancellation (tolerance: a few ulps times the number of terms).
    assert_allclose(brenner_drag(h), brenner_decimal(h), rtol=1e-13)


@pytest.mark.parametrize("h", [1e-5, 1e-6, 1e-8])
def test_brenner_near_contact_matches_cox_brenner(h):
    # Cox & Brenner (1967): lambda = (R/h) [1 + (1/5)(h/R) ln(R/h) + 0.9713 (h/R) + O(h^2 ln h)];
    # the remainder is below 3 (h/R)^2 ln(R/h)^2 here, and 0.9713 is known to +-5e-5.
    lam = brenner_drag(h) / (6 * math.pi)
    expansion = (1 / h) * (1 + 0.2 * h * math.log(1 / h) + 0.9713 * h)
    assert_allclose(lam, expansion, rtol=3 * h * h * math.log(1 / h) ** 2 + 5e-5 * h + 4e-14)


def test_brenner_far_field_matches_reflections():
    # Method of reflections for motion normal to a wall (Lorentz 1907):
    # lambda = 1 + (9/8)(R/d) + (9/8)^2 (R/d)^2 + O((R/d)^3), d = R + h.
    d = 1001.0
    lam = brenner_drag(d - 1.0) / (6 * math.pi)
    assert abs(lam - (1 + 9 / 8 / d + (9 / 8 / d) ** 2)) < 2 / d**3


@pytest.mark.parametrize("ratio", [1e7, 1e8, 1e9])
def test_brenner_far_branch_joins_the_series(ratio, monkeypatch):
    # above h/R = 1e8 the reflections' expansion replaces the series (which gave nan at
    # h/R ~ 1e300: sinh overflowed); its error ~0.92 (R/d)^3 is below rounding there
    import dragkit.reference as reference

    far = brenner_drag(ratio)
    monkeypatch.setattr(reference, "BRENNER_FAR_RATIO", math.inf)
    assert_allclose(far, brenner_drag(ratio), rtol=1e-14)


def test_extreme_gaps_give_stokes_law_or_a_clear_refusal():
    assert brenner_drag(1e300) == pytest.approx(6 * math.pi, rel=1e-15)
    assert brenner_drag(0.1, 1e-300) == pytest.approx(6 * math.pi * 1e-300, rel=1e-15)
    beta = math.acosh(1e300)  # tanh(beta) = 1 to rounding
    assert jeffrey_onishi_drag(1e300) == pytest.approx(4 * math.pi / (beta - 1.0), rel=1e-12)
    with pytest.raises(InputError, match="overflows a double"):  # ZeroDivisionError before
        jeffrey_onishi_drag(1e-300)


def test_brenner_scales_with_radius():
    # D is a length for N = 3: D(h; R) = R D(h/R; 1).
    assert_allclose(brenner_drag(0.2, 2.0), 2.0 * brenner_drag(0.1, 1.0), rtol=1e-14)


def test_beta_minus_tanh_series_joins_direct_formula():
    # The Taylor branch (beta < 0.1) and the direct branch must agree at the switch.
    b = 0.1
    below, above = _beta_minus_tanh(b * (1 - 1e-12)), b - math.tanh(b)
    assert_allclose(below, above, rtol=1e-10)


@pytest.mark.parametrize("h", [1e-8, 1e-6, 1e-4])
def test_cylinder_tends_to_lubrication_limit(h):
    # Jeffrey & Onishi -> 3 sqrt(2) pi (R/h)^(3/2) (paper eq:drag2) with relative correction
    # 1.05 h/R (expanding beta - tanh beta = beta^3/3 - 2 beta^5/15, cosh beta = 1 + h).
    ratio = jeffrey_onishi_drag(h) / cylinder_lubrication_limit(h)
    assert_allclose(ratio, 1 + 1.05 * h, rtol=2 * h * h + 1e-12)


def test_sphere_limit_is_paper_formula():
    assert_allclose(sphere_lubrication_limit(0.01, 2.0), 6 * math.pi * 4 / 0.01, rtol=1e-15)


def test_tiny_gap_stays_finite():
    # h/R = 1e-12 needs ~1.6e7 terms; the value must still match the lubrication limit.
    assert_allclose(brenner_drag(1e-12) * 1e-12 / (6 * math.pi), 1.0, rtol=1e-10)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "x"])
def test_bad_gap_is_refused(bad):
    with pytest.raises(InputError, match="`h`"):
        brenner_drag(bad)
    with pytest.raises(ValueError):  # InputError is a ValueError
        jeffrey_onishi_drag(bad)


def test_reference_dispatch():
    assert reference_drag(3, 0.1) == brenner_drag(0.1)
    assert reference_drag(2, 0.1) == jeffrey_onishi_drag(0.1)
    with pytest.raises(InputError, match="`dim`"):
        reference_drag(4, 0.1)

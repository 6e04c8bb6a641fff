"""Near-contact fits (dragkit.tables.fit) on exact data: known laws are recovered.

Sources: exact power laws (constructed), Brenner's sphere series (dragkit.reference,
Brenner 1961), whose near-contact expansion is
D/(6 pi R) = R/h + (1/5) ln(R/h) + 0.971... (Cox & Brenner 1967).
"""

import doctest

import numpy as np
import pytest

import dragkit.tables.fit as fit_module
from dragkit.errors import InputError
from dragkit.geometry import PowerBody, Sphere
from dragkit.reference import brenner_drag
from dragkit.tables.fit import exponent_trend, fit_column, fit_power_law


def test_doctests():
    failures, _ = doctest.testmod(fit_module, optionflags=doctest.ELLIPSIS)
    assert failures == 0


def test_an_exact_law_is_recovered():
    h = np.geomspace(1e-4, 1e-1, 13)
    solution, with_c3 = fit_power_law(h, 2.5 * h**-1.3 + 7.4, 1e-7 * (2.5 * h**-1.3 + 7.4))
    assert with_c3
    # to rounding: the data are exact (measured |p - 1.3| ~ 1e-13)
    assert solution.p == pytest.approx(1.3, rel=1e-11)
    assert (solution.C, solution.c3) == pytest.approx((2.5, 7.4), rel=1e-9)


def test_no_far_field_term_when_the_law_is_pure():
    h = np.geomspace(1e-4, 1e-1, 13)
    D = 2.5 * h**-1.3 * (1 + 1e-9 * np.sin(7 * np.log(h)))  # a pure law plus noise
    solution, with_c3 = fit_power_law(h, D)
    assert not with_c3 and solution.c3 == 0.0
    assert solution.p == pytest.approx(1.3, rel=1e-8)


def test_forced_choices_and_too_few_points():
    h = np.geomspace(1e-3, 1e-2, 6)
    assert fit_power_law(h, h**-1.0, far_field="yes")[1]
    assert not fit_power_law(h, h**-1.0 + 3.0, far_field="no")[1]
    with pytest.raises(InputError, match="at least 3 points"):
        fit_power_law(h[:2], h[:2] ** -1.0)


def test_sphere_exponent_approaches_theory():
    h = np.geomspace(1e-4, 10.0, 41)
    D = np.array([brenner_drag(x) for x in h])
    fit = fit_column(0.0, h, D, 1e-7 * D, body=Sphere(1.0), dim=3)
    # default window h <= 0.03 R: 20 points; measured p = 0.99947, max residual 5.1e-4
    assert (fit.h_min, fit.h_max, fit.n) == (1e-4, pytest.approx(0.0237, rel=1e-2), 20)
    assert fit.p_theory == 1.0 and abs(fit.p_minus_theory) < 1e-3
    assert fit.far_field and fit.rel_residual_max < 1e-3
    # C near the lubrication limit 6 pi R^2/h: measured 0.46 % above it, as C and p trade off
    # against the (1/5) ln(R/h) term that no power law holds
    assert fit.C == pytest.approx(6 * np.pi, rel=1e-2)
    assert abs(fit.p_half - 1.0) < abs(fit.p - 1.0)  # the lower half of the window: closer


def test_window_override_and_short_columns():
    h = np.geomspace(1e-2, 1.0, 5)
    body = PowerBody(alpha=1.0, gamma=0.5, width=0.5)
    fit = fit_column(0.0, h, h**-1.0, 1e-6 * h**-1.0, body=body, dim=3)
    assert fit.n == 3 and "3 smallest h used" in fit.window  # default window held 0 points
    fit = fit_column(0.0, h, h**-1.0, 1e-6 * h**-1.0, body=body, dim=3, h_max=1.0)
    assert fit.n == 5 and "[fit] h_max" in fit.window
    assert fit_column(0.0, h[:2], h[:2], h[:2], body=body, dim=3) is None


def test_theory_without_a_power_law():
    h = np.geomspace(1e-4, 1e-2, 5)
    fit = fit_column(0.0, h, 3.0 + 0 * h, 1e-6 + 0 * h, body=PowerBody(alpha=0.25), dim=3)
    assert fit.theory_kind == "bounded" and fit.p_theory is None and fit.p_minus_theory is None


def test_exponent_trend():
    h = np.geomspace(1e-4, 1e-2, 9)
    fits = [fit_column(x, h, h ** -(1.5 + 20 * x), 1e-7 * h ** -(1.5 + 20 * x),
                       body=PowerBody(alpha=1.0), dim=2) for x in (-0.01, 0.0, 0.01)]
    trend = exponent_trend(fits)
    assert trend["p0"] == pytest.approx(1.5, rel=1e-8)
    assert trend["p1"] == pytest.approx(20.0, rel=1e-8)
    assert exponent_trend(fits[:1]) is None

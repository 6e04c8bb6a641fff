"""Tests of dragkit.lubrication: closed forms, quadrature, divergence, theory exponents.

Every reference value is independent of the code under test: literature limits
(paper eq. (eq:drag2), dragkit.reference), an exact rational integral for the
sphere (N = 3), asymptotic expansions derived below, or Beta-function limits.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from numpy.testing import assert_allclose

import dragkit.lubrication as lub
from dragkit.errors import DivergentIntegralError, InputError
from dragkit.geometry import PowerBody, Sphere
from dragkit.reference import cylinder_lubrication_limit, sphere_lubrication_limit

QUAD_RTOL = 1e-10  # the brief's bar for quadrature against the closed form
CLOSED_RTOL = 1e-13  # closed form against an exact formula: a few roundings of logs and exp

ALPHAS = {2: [0.05, 0.25, 0.5, 1.0, 2.0, 5.0, 20.0], 3: [0.34, 0.4, 0.5, 1.0, 2.0, 5.0, 20.0]}
CASES = [(dim, alpha) for dim, alphas in ALPHAS.items() for alpha in alphas]


def power_gap(h: float, alpha: float, gamma: float = 1.0):
    return lambda r: h + gamma * np.power(r, 1.0 + alpha)


@pytest.mark.parametrize("module", [lub.exponents, lub.closed_forms, lub.quadrature])
def test_doctests(module):
    failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert failures == 0 and tried > 0


# --- the alpha = 1 limits of paper eq. (eq:drag2) ------------------------------------------


@pytest.mark.parametrize("R", [0.5, 1.0, 3.0])
@pytest.mark.parametrize("h", [1e-12, 1e-3, 1.0, 1e3])
def test_sphere_and_cylinder_limits(R, h):
    # eq. (eq:drag2): 6 pi R^2/h (N = 3) and 3 sqrt(2) pi (R/h)^(3/2) (N = 2), gamma = 1/(2R)
    gamma = 1.0 / (2.0 * R)
    assert_allclose(lub.power_law_drag(h, 1.0, gamma, 3), sphere_lubrication_limit(h, R),
                    rtol=CLOSED_RTOL)
    assert_allclose(lub.power_law_drag(h, 1.0, gamma, 2), cylinder_lubrication_limit(h, R),
                    rtol=CLOSED_RTOL)
    assert lub.lubrication_exponent(1.0, 3) == -1.0  # eq. (eq:drag2): D ~ 1/h
    assert lub.lubrication_exponent(1.0, 2) == -1.5  # eq. (eq:drag2): D ~ h^(-3/2)


def test_prefactor_at_alpha_one():
    # eq. (eq:drag2) with R = 1/(2 gamma): prefactors 6 pi R^2 and 3 sqrt(2) pi R^(3/2)
    assert_allclose(lub.power_law_prefactor(1.0, 0.5, 3), 6.0 * math.pi, rtol=CLOSED_RTOL)
    assert_allclose(lub.power_law_prefactor(1.0, 0.5, 2), 3.0 * math.sqrt(2.0) * math.pi,
                    rtol=CLOSED_RTOL)


def test_double_integral_constants():
    # The paper's double integrals (eq. (eq-reynolds-drag)) evaluated by scipy.dblquad for the
    # parabola h = 1, gamma = 1/2 on r < 40, against the swapped single integral of the module.
    from scipy.integrate import dblquad

    g = power_gap(1.0, 1.0, 0.5)
    inner2 = dblquad(lambda rp, r: rp / g(rp) ** 3, 0, 40, lambda r: r, lambda r: 40)[0]
    inner3 = dblquad(lambda rp, r: r * rp / g(rp) ** 3, 0, 40, lambda r: r, lambda r: 40)[0]
    assert_allclose(lub.lubrication_drag(g, 2, r_max=40.0).value, 12 * 2 * inner2, rtol=1e-8)
    assert_allclose(lub.lubrication_drag(g, 3, r_max=40.0).value, 12 * math.pi * inner3,
                    rtol=1e-8)


# --- closed form against quadrature ----------------------------------------------------------


@pytest.mark.parametrize(("dim", "alpha"), CASES)
@pytest.mark.parametrize("h", [1e-6, 1.0])
def test_closed_form_matches_quadrature(dim, alpha, h):
    gamma = 0.7  # any gamma > 0; not 1, so that a missing gamma power would show
    closed = lub.power_law_lubrication(h, alpha, gamma, dim)
    result = lub.lubrication_drag(power_gap(h, alpha, gamma), dim, h=h)
    assert result.converged
    assert_allclose(result.value, closed.value, rtol=QUAD_RTOL)
    # the error estimate is honest: it covers the actual difference
    assert abs(result.value - closed.value) <= result.error + closed.error
    assert result.error <= 3e-12 * result.value  # and it is small: 3 rtol (lubrication_drag)


def test_h_defaults_to_gap_at_zero():
    gap = power_gap(1e-3, 1.0, 0.5)
    assert lub.lubrication_drag(gap, 3).value == lub.lubrication_drag(gap, 3, h=1e-3).value


def test_finite_r_max_is_smaller_and_exact_for_constant_gap():
    # g = 1 on r < 2: D = 6 pi int_0^2 r^3 dr = 6 pi * 4 and 24 int_0^2 r^2 dr = 24 * 8/3
    flat = lambda r: np.ones_like(np.asarray(r, dtype=float))  # noqa: E731
    assert_allclose(lub.lubrication_drag(flat, 3, r_max=2.0).value, 24 * math.pi, rtol=1e-13)
    assert_allclose(lub.lubrication_drag(flat, 2, r_max=2.0).value, 64.0, rtol=1e-13)
    gap = power_gap(1e-2, 1.0)
    assert lub.lubrication_drag(gap, 3, r_max=0.1).value < lub.power_law_drag(1e-2, 1, 1, 3)


# --- divergence ------------------------------------------------------------------------------


@pytest.mark.parametrize(("dim", "alpha"), [(2, 0.0), (2, -0.5), (3, 0.3), (3, 1.0 / 3.0),
                                            (3, 0.0), (3, 1.0 / 3.0 - 1e-9)])
def test_closed_form_diverges_at_and_below_threshold(dim, alpha):
    allowed = "alpha > 0" if dim == 2 else "alpha > 1/3"
    for function in (lub.lubrication_exponent, lambda a, d: lub.power_law_prefactor(a, 1.0, d),
                     lambda a, d: lub.power_law_drag(1e-3, a, 1.0, d)):
        with pytest.raises(DivergentIntegralError, match="not dominated by the gap") as info:
            function(alpha, dim)
        assert allowed in str(info.value)


@pytest.mark.parametrize(("dim", "alpha", "b"), [(2, 1e-8, 3e-8 / (1 + 1e-8)),
                                                 (3, 1 / 3 + 1e-9, 3e-9 / (4 / 3 + 1e-9))])
def test_closed_form_just_above_threshold(dim, alpha, b):
    # As b = 3 - s -> 0, B(s, b) = 1/b + O(1), so D_lub(h = 1, gamma = 1) -> c_N / ((1+alpha) b):
    # 24 / (3 alpha) = 8/alpha (N = 2) and 6 pi / (4/3) / b = 4.5 pi / b (N = 3).
    c_N = 24.0 if dim == 2 else 6.0 * math.pi
    D = lub.power_law_drag(1.0, alpha, 1.0, dim)
    assert math.isfinite(D)
    # relative O(b) correction; and alpha itself is only known to 1e-16 absolute, which
    # moves b = 3 alpha - 1 by 3e-16, i.e. 1e-7 relative for N = 3
    assert_allclose(D, c_N / ((1 + alpha) * b), rtol=1e-6)


@pytest.mark.parametrize(("dim", "alpha"), [(2, 0.0), (2, -0.5), (3, 0.2), (3, 1.0 / 3.0)])
def test_quadrature_detects_divergence(dim, alpha):
    with pytest.raises(DivergentIntegralError, match="diverges"):
        lub.lubrication_drag(power_gap(1e-3, alpha), dim)


def test_quadrature_rejects_a_gap_that_never_grows():
    with pytest.raises(DivergentIntegralError, match="stays below 2 g"):
        lub.lubrication_drag(lambda r: 1.0 + 0.0 * np.asarray(r), 3)


@pytest.mark.parametrize(("dim", "alpha"), [(2, 1e-3), (3, 1.0 / 3.0 + 1e-3)])
def test_quadrature_just_above_threshold(dim, alpha):
    # octave ratios q = 2^(-3 alpha) and 2^(1 - 3 alpha) close to 1: the geometric tail
    closed = lub.power_law_drag(1.0, alpha, 1.0, dim)
    result = lub.lubrication_drag(power_gap(1.0, alpha), dim)
    assert_allclose(result.value, closed, rtol=QUAD_RTOL)
    assert abs(result.value - closed) <= result.error


# --- hard cases ------------------------------------------------------------------------------


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("h", [1e-12, 1e3])
@pytest.mark.parametrize("alpha", [1.0, 20.0])
def test_extreme_gaps_and_alpha(dim, h, alpha):
    closed = lub.power_law_drag(h, alpha, 1.0, dim)
    result = lub.lubrication_drag(power_gap(h, alpha), dim, h=h)
    assert result.converged and math.isfinite(closed) and closed > 0
    assert_allclose(result.value, closed, rtol=QUAD_RTOL)


@pytest.mark.parametrize("h", [1e-300, 1e200])
def test_quadrature_in_the_far_decades_of_a_double(h):
    # N = 3, alpha = 1 (D ~ h^-1): r^k / g^3 overflowed at h = 1e-300 (an OverflowError);
    # the integrand is now in power-of-two units of its size at the narrowest gap
    result = lub.lubrication_drag(power_gap(h, 1.0), 3, h=h)
    assert result.converged
    assert_allclose(result.value, lub.power_law_drag(h, 1.0, 1.0, 3), rtol=QUAD_RTOL)


@pytest.mark.parametrize(("body", "h", "match"), [
    (Sphere(1.0), 1e300, "10\\^-899.3 is beyond the range of a double"),  # underflowed to 0
    (PowerBody(alpha=1.0, gamma=0.5, width=0.5), 1e-250, "beyond the range of a double"),
])
def test_a_drag_beyond_a_double_is_refused_not_zero_or_an_overflow(body, h, match):
    with pytest.raises(InputError, match=match):
        lub.body_lubrication_drag(body, h, 3 if h > 1 else 2)


@pytest.mark.parametrize("call", [
    lambda: lub.stefan_drag(1e-300, 0.5, 3),  # ZeroDivisionError before
    lambda: lub.stefan_drag(1e300, 0.5, 3),  # underflow to a subnormal
    lambda: lub.stefan_drag(0.1, 1e300, 2),  # OverflowError before
    lambda: lub.ring_drag(1e-300, 0.1, 2.0, 3),
])
def test_closed_forms_beyond_a_double_are_refused(call):
    with pytest.raises(InputError, match="is beyond the range of a double"):
        call()


def test_a_gap_that_is_not_a_function_is_refused():
    with pytest.raises(InputError, match="`gap` must be a function g"):
        lub.lubrication_drag(0.1, 3)


@pytest.mark.filterwarnings("ignore:overflow encountered")
def test_a_gap_that_overflows_is_refused():
    # numpy's gap turned inf in the tail, whose loss (1e-8 of D) the estimate did not see
    with pytest.raises(InputError, match="overflows a double at r ="):
        lub.lubrication_drag(power_gap(1e300, 1.0), 3, h=1e300)
    with pytest.raises(InputError, match="overflows a double at r ="):  # Python floats raise
        lub.lubrication_drag(lambda r: 1e300 + r ** 2.0, 3, h=1e300)


def test_overflow_is_reported_and_log10_stays_finite():
    # N = 2, alpha = 20: exponent -60/21, so D(1e-300) ~ 10^857 overflows a double
    with pytest.raises(InputError, match="overflows a double"):
        lub.power_law_drag(1e-300, 20.0, 1.0, 2)
    log10_D = lub.log10_power_law_drag(1e-300, 20.0, 1.0, 2)
    assert_allclose(log10_D, math.log10(lub.power_law_prefactor(20.0, 1.0, 2)) + 300 * 60 / 21,
                    rtol=1e-14)


@pytest.mark.parametrize(("call", "match"), [
    (lambda: lub.power_law_drag(0.0, 1.0, 1.0, 3), "`h` must be a finite number > 0"),
    (lambda: lub.power_law_drag(math.nan, 1.0, 1.0, 3), "`h` must be finite"),
    (lambda: lub.power_law_drag(1.0, 1.0, 0.0, 3), "`gamma` must be a finite number > 0"),
    (lambda: lub.power_law_drag(1.0, math.nan, 1.0, 3), "`alpha` must be finite"),
    (lambda: lub.power_law_drag(1.0, 1.0, 1.0, 4), "`dim` must be 2"),
    (lambda: lub.theory_exponent(0.0, 2), "`alpha` must be a finite number > 0"),
    (lambda: lub.lubrication_drag(power_gap(1, 1), 3, r_max=0.0), "`r_max` must be > 0"),
    (lambda: lub.lubrication_drag(power_gap(1, 1), 3, rtol=0.0), "`rtol` must lie in"),
])
def test_bad_input_raises_input_error(call, match):
    with pytest.raises(InputError, match=match):
        call()


# --- the exact sphere gap against the parabola ----------------------------------------------


def sphere_exact_3d(h: float, R: float) -> float:
    """6 pi int_0^R r^3/g^3 dr for g = h + R - sqrt(R^2 - r^2), in closed form.

    With psi = R - sqrt(R^2 - r^2): r^2 = 2 R psi - psi^2 and r dr = (R - psi) dpsi, so
    r^3 dr = (2 R^2 psi - 3 R psi^2 + psi^3) dpsi, psi in [0, R]: a rational integrand in
    t = h + psi, integrated term by term.
    """
    psi = Polynomial([-h, 1.0])  # psi = t - h
    c0, c1, c2, c3 = (2 * R * R * psi - 3 * R * psi**2 + psi**3).coef
    a, b = h, h + R
    integral = (c0 * (1 / a**2 - 1 / b**2) / 2 + c1 * (1 / a - 1 / b) + c2 * math.log(b / a)
                + c3 * (b - a))
    return 6.0 * math.pi * integral


@pytest.mark.parametrize("R", [1.0, 2.0])
@pytest.mark.parametrize("h", [1e-1, 1e-3, 1e-6, 1e-9])
def test_sphere_exact_gap_3d(R, h):
    result = lub.body_lubrication_drag(Sphere(R), h, 3)
    assert_allclose(result.value, sphere_exact_3d(h, R), rtol=QUAD_RTOL)
    relative = result.value / sphere_lubrication_limit(h, R) - 1.0
    assert relative < 0  # the exact gap is wider than the parabola, and cut at r = R
    # Expanding the rational integral: D/(6 pi) = R^2/h - 3 R log(R/h) + 3.5 R + O(h log h),
    # so D / (6 pi R^2/h) - 1 = (h/R)(3.5 - 3 log(R/h)) + O((h/R)^2 log(R/h)).
    x = h / R
    if x <= 1e-3:  # the expansion needs x small
        assert abs(relative - x * (3.5 - 3.0 * math.log(1 / x))) <= 10 * x * x * math.log(1 / x)


@pytest.mark.parametrize("R", [1.0, 2.0])
@pytest.mark.parametrize("h", [1e-3, 1e-4, 1e-6])
def test_sphere_exact_gap_2d(R, h):
    # psi = r^2/(2R) + r^4/(8R^3) + ...: the r^4 term changes 24 int r^2/(h + psi)^3 by
    # -3 int r^2 q/(h + r^2/2R)^4 dr, q = r^4/(8R^3). With r = sqrt(2Rh) s this is
    # -(15/4)(h/R) times the leading term (int s^6/(1+s^2)^4 = 5pi/32 and int s^2/(1+s^2)^3
    # = pi/16 on (0, inf)). The cut at r = R and higher terms are O((h/R)^(3/2)).
    result = lub.body_lubrication_drag(Sphere(R), h, 2)
    relative = result.value / cylinder_lubrication_limit(h, R) - 1.0
    assert relative < 0
    assert_allclose(relative, -15.0 / 4.0 * h / R, rtol=2.0 * math.sqrt(h / R))


def test_power_body_tends_to_its_local_law():
    # PowerBody alpha = 2: the closing arc only matters at r ~ width >> r_h as h -> 0
    body = PowerBody(alpha=2.0, gamma=0.5, width=0.5)
    for h in (1e-8, 1e-10):
        result = lub.body_lubrication_drag(body, h, 3)
        assert_allclose(result.value, lub.power_law_drag(h, 2.0, 0.5, 3), rtol=1e-9)


# --- theory exponents ------------------------------------------------------------------------


@pytest.mark.parametrize(("dim", "alpha"), CASES)
def test_theory_and_lubrication_exponents_agree(dim, alpha):
    theory = lub.theory_exponent(alpha, dim)
    assert theory.kind == "power"
    assert_allclose(lub.lubrication_exponent(alpha, dim), theory.exponent, rtol=1e-14)


@pytest.mark.parametrize(("dim", "alpha"), [(2, 0.5), (3, 2.0)])
def test_fitted_slope_of_a_body_is_the_theory_exponent(dim, alpha):
    # log-log fit of the body's own quadrature (finite body, arc closure) at small h
    hs = np.logspace(-10, -8, 3)
    body = PowerBody(alpha=alpha, gamma=0.5, width=0.5)
    D = [lub.body_lubrication_drag(body, h, dim).value for h in hs]
    slope = np.polyfit(np.log(hs), np.log(D), 1)[0]
    expected = lub.theory_exponent(alpha, dim).exponent
    assert abs(slope - expected) < 1e-6, f"fitted slope {slope:.10f}, theory {expected:.10f}"


@pytest.mark.parametrize(("dim", "alpha", "kind", "exponent", "finite_time"), [
    # Theorem 2.4, eq. (drag-UB); finite time iff exponent > -1
    (2, 0.4, "power", -3 * 0.4 / 1.4, True),   # -0.857 > -1
    (2, 0.5, "power", -1.0, False),            # N = 2 threshold: -3 alpha/(1+alpha) = -1
    (2, 1.0, "power", -1.5, False),            # the cylinder
    (3, 0.9, "power", (1 - 2.7) / 1.9, True),  # -0.895 > -1
    (3, 1.0, "power", -1.0, False),            # the sphere: D ~ 1/h
    (3, 1.0 / 3.0, "log", 0.0, True),          # D ~ |log h|
    (3, 0.2, "bounded", 0.0, True),            # D bounded
])
def test_theory_cases(dim, alpha, kind, exponent, finite_time):
    theory = lub.theory_exponent(alpha, dim)
    assert (theory.kind, theory.reaches_wall_in_finite_time) == (kind, finite_time)
    assert_allclose(theory.exponent, exponent, rtol=1e-14, atol=1e-15)
    assert set(theory.as_dict()) == {"kind", "exponent", "reaches_wall_in_finite_time"}


def test_log10_theory_estimate_kinds():
    h = np.array([1e-4, 1e-2])
    assert_allclose(lub.log10_theory_estimate(h, 1.0, 3), [4.0, 2.0])  # h^-1
    assert_allclose(lub.log10_theory_estimate(h, 1 / 3, 3), np.log10(-np.log(h)))  # |log h|
    assert_allclose(lub.log10_theory_estimate(h, 0.2, 3), [0.0, 0.0])  # bounded: 1


# --- the figure's data ------------------------------------------------------------------------


def test_drag_exponent_grid():
    alphas, hs = [0.2, 1.0 / 3.0, 0.5, 2.0], [1e-4, 1e-2, 1.0]
    grid = lub.drag_exponent_grid(alphas, hs, gamma=1.0)
    assert all(len(column) == 2 * len(alphas) * len(hs) for column in grid.values())
    masked = np.isnan(grid["log10_D_lub"])
    assert_allclose(masked, (grid["dim"] == 3) & (grid["alpha"] <= 1.0 / 3.0))
    for row in np.flatnonzero(~masked):
        dim, alpha, h = int(grid["dim"][row]), grid["alpha"][row], grid["h"][row]
        assert_allclose(10 ** grid["log10_D_lub"][row], lub.power_law_drag(h, alpha, 1.0, dim),
                        rtol=1e-13)

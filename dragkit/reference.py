"""Exact drag of a sphere and of a circular cylinder approaching a plane wall.

No FEM here: these are the literature results that the solver is tested
against. In every case cosh(beta) = (R + h) / R, computed as
beta = log1p(d + sqrt(d (2 + d))) with d = h / R so that small gaps keep
full precision.

Sphere-wall, Brenner (1961), Chem. Eng. Sci. 16, 242:

    D = 6 pi R lambda,
    lambda = 4/3 sinh(beta) sum_{n>=1} n(n+1)/((2n-1)(2n+3)) [N_n / E_n - 1],
    N_n = 2 sinh((2n+1) beta) + (2n+1) sinh(2 beta),
    E_n = 4 sinh^2((n+1/2) beta) - (2n+1)^2 sinh^2(beta).

Cylinder-wall per unit length, Jeffrey & Onishi (1981), Q. J. Mech. Appl.
Math. 34, 129:

    D = 4 pi / (beta - tanh(beta)).

Near contact these tend to the lubrication limits 6 pi R^2 / h (sphere) and
3 sqrt(2) pi (R/h)^(3/2) (cylinder), paper eq. eq:drag2.

Spheroid in unbounded fluid, translating along its symmetry axis (Oberbeck
1876; Happel & Brenner, Low Reynolds Number Hydrodynamics, §4-26), semi-axes
a (equatorial, horizontal) and b (polar, along the motion), mu = U = 1:

    prolate (b > a), e = sqrt(1 - a^2/b^2):
        F = 16 pi b e^3 / ((1 + e^2) log((1+e)/(1-e)) - 2 e),
    oblate (b < a), e = sqrt(1 - b^2/a^2):
        F = 8 pi a e^3 / (e sqrt(1 - e^2) - (1 - 2 e^2) arcsin e),

with the sphere limit 6 pi a (e -> 0) and the broadside disk 16 a (oblate,
e -> 1). Near e = 0 the denominators are summed as power series (they start
at 8 e^3/3 and 4 e^3/3), so the limit is reached without cancellation.

First wall correction for any body approaching a plane wall (Brenner 1962,
J. Fluid Mech. 12, 35): D / F_inf = 1 + (9/8) k / d + O(d^-2), where
k = F_inf / (6 pi) is the body's Stokes radius and d the distance from the
wall to the centre; for the sphere (k = R) this is Lorentz's 1 + 9R/(8d).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .errors import InputError, check_choice, check_positive

__all__ = [
    "brenner_drag", "brenner_wall_correction", "cylinder_lubrication_limit",
    "jeffrey_onishi_drag", "oberbeck_drag", "reference_drag", "sphere_lubrication_limit",
]

_SERIES_TAIL = 45.0  # stop Brenner's sum where (2n+1) beta exceeds this: terms ~ y^2 e^-y < 1e-17
_CHUNK = 1 << 20  # terms summed per vectorised chunk (bounds memory for tiny gaps)
BRENNER_MIN_RATIO = 1e-12  # h/R below which the series (~16 million terms there) is refused
# h/R above which the reflections' expansion 1 + 9/8 e + 81/64 e^2 (e = R/(h+R); the next
# term ~0.92 e^3, 1e-24 here) replaces the series, whose sinh overflowed for h/R ~ 1e300
BRENNER_FAR_RATIO = 1e8
_HUGE_RATIO = 1e150  # h/R above which d (2 + d) overflows in acosh(1 + d)


def _beta(h: float, R: float) -> float:
    """acosh(1 + h/R) without cancellation for small h/R, nor overflow for large."""
    d = h / R
    if d > _HUGE_RATIO:  # d (2 + d) would overflow
        return math.log(2.0 * d) + math.log1p(1.0 / d)  # acosh(1 + d), to rounding
    return math.log1p(d + math.sqrt(d * (2.0 + d)))


def _sinh_minus_identity(t: np.ndarray) -> np.ndarray:
    """sinh(t) - t without cancellation: Taylor series below 0.5, direct above."""
    t = np.asarray(t, dtype=float)
    small = np.abs(t) < 0.5
    ts = np.where(small, t, 0.0)
    t2 = ts * ts
    # t^3 (1/3! + t^2/5! + ... + t^14/17!) by Horner; the first omitted term is < 1e-16 relative.
    series = np.zeros_like(ts)
    for k in range(17, 1, -2):
        series = series * t2 + 1.0 / math.factorial(k)
    return np.where(small, series * t2 * ts, np.sinh(t) - t)


def _brenner_terms(n: np.ndarray, beta: float) -> np.ndarray:
    m = 2.0 * n + 1.0  # 2n + 1
    y = m * beta
    sb = math.sinh(beta)
    # N_n/E_n - 1 = (N_n - E_n)/E_n, with N_n - E_n written as a sum of positive terms
    # (4 sinh^2(y/2) = 2 cosh y - 2) and E_n factored so that its cancellation is explicit:
    # 2 sinh(y/2) - m sinh(beta) = 2 shx(y/2) - m shx(beta), shx(t) = sinh(t) - t.
    excess = -2.0 * np.expm1(-y) + m * math.sinh(2.0 * beta) + (m * sb) ** 2
    first = 2.0 * _sinh_minus_identity(0.5 * y) - m * _sinh_minus_identity(np.array(beta))
    second = 2.0 * np.sinh(0.5 * y) + m * sb
    prefactor = n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0))
    return prefactor * excess / (first * second)


def brenner_drag(h: float, R: float = 1.0) -> float:
    """Exact drag D(h) = 6 pi R lambda of a sphere moving towards a wall (Brenner 1961).

    Parameters
    ----------
    h : float
        Gap between the sphere and the wall, h > 0.
    R : float
        Sphere radius.

    Examples
    --------
    >>> round(brenner_drag(1e6) / (6 * math.pi), 5)  # far from the wall: Stokes' law
    1.0
    >>> round(brenner_drag(1e-4) * 1e-4 / (6 * math.pi), 3)  # near contact: 6 pi R^2 / h
    1.0
    """
    h = check_positive("h", h)
    R = check_positive("R", R)
    if h > BRENNER_FAR_RATIO * R:  # the reflections' expansion, exact to rounding here
        eps = R / (h + R)  # radius over the centre's height
        return 6.0 * math.pi * R * (1.0 + 9.0 / 8.0 * eps + 81.0 / 64.0 * eps * eps)
    if h < BRENNER_MIN_RATIO * R:
        raise InputError(
            f"Brenner's series at h/R = {h / R:g} needs ~{22.5 / math.sqrt(2 * h / R):.1e} "
            f"terms; it is evaluated for h/R >= {BRENNER_MIN_RATIO:g} (1.7 s there). Below, "
            "use sphere_lubrication_limit (relative error ~ (h/R) (ln(R/h) / 5 + 1)).")
    beta = _beta(h, R)
    n_max = int(math.ceil(_SERIES_TAIL / (2.0 * beta))) + 10
    partial = []
    for start in range(1, n_max + 1, _CHUNK):
        n = np.arange(start, min(start + _CHUNK, n_max + 1), dtype=float)
        partial.append(float(np.sum(_brenner_terms(n, beta))))
    lam = 4.0 / 3.0 * math.sinh(beta) * math.fsum(partial)
    return 6.0 * math.pi * R * lam


def _beta_minus_tanh(beta: float) -> float:
    if beta < 0.1:
        # Taylor series of beta - tanh(beta); the omitted term is below 1e-17 relative.
        coefficients = [1 / 3, -2 / 15, 17 / 315, -62 / 2835, 1382 / 155925, -21844 / 6081075,
                        929569 / 638512875]
        b2 = beta * beta
        return beta**3 * sum(c * b2**k for k, c in enumerate(coefficients))
    return beta - math.tanh(beta)


def jeffrey_onishi_drag(h: float, R: float = 1.0) -> float:
    """Exact drag per unit length D(h) = 4 pi / (beta - tanh beta) of a cylinder (N = 2).

    >>> d = jeffrey_onishi_drag(1e-6)
    >>> round(d / (3 * math.sqrt(2) * math.pi * 1e9), 4)  # near contact: 3 sqrt2 pi (R/h)^1.5
    1.0
    """
    h = check_positive("h", h)
    R = check_positive("R", R)
    denominator = _beta_minus_tanh(_beta(h, R))
    if denominator < 4.0 * math.pi / sys.float_info.max:  # ~ (2 h/R)^(3/2) / 3
        raise InputError(f"the cylinder's drag at h/R = {h / R:g}, ~3 sqrt(2) pi (R/h)^(3/2), "
                         "overflows a double; give a gap nearer the radius.")
    return 4.0 * math.pi / denominator


def sphere_lubrication_limit(h: float, R: float = 1.0) -> float:
    """The near-contact limit 6 pi R^2 / h of the sphere drag (paper eq:drag2, N = 3)."""
    return 6.0 * math.pi * R * R / check_positive("h", h)


def cylinder_lubrication_limit(h: float, R: float = 1.0) -> float:
    """The near-contact limit 3 sqrt(2) pi (R/h)^(3/2) of the cylinder drag (eq:drag2, N = 2)."""
    return 3.0 * math.sqrt(2.0) * math.pi * (R / check_positive("h", h)) ** 1.5


def reference_drag(dim: int, h: float, R: float = 1.0) -> float:
    """Brenner's sphere (dim = 3) or Jeffrey & Onishi's cylinder (dim = 2)."""
    check_choice("dim", str(dim), {"2", "3"})
    return brenner_drag(h, R) if dim == 3 else jeffrey_onishi_drag(h, R)


_SERIES_E = 0.3  # below this eccentricity the spheroid denominators are summed as series
_SERIES_TERMS = 40  # 0.3^80 < 1e-40: far below rounding


def _prolate_denominator(e: float) -> float:
    """(1 + e^2) log((1+e)/(1-e)) - 2e = sum_k 8k e^(2k+1) / (4k^2 - 1)."""
    if e >= _SERIES_E:
        return (1.0 + e * e) * 2.0 * math.atanh(e) - 2.0 * e
    return math.fsum(8 * k * e ** (2 * k + 1) / (4 * k * k - 1) for k in range(1, _SERIES_TERMS))


def _oblate_denominator(e: float) -> float:
    """e sqrt(1 - e^2) - (1 - 2e^2) arcsin e = sum_n (s_n - c_n + 2 c_(n-1)) e^(2n+1).

    s_n: Taylor coefficients of sqrt(1 - y) in y = e^2; c_n: of arcsin e / e.
    """
    if e >= _SERIES_E:
        return e * math.sqrt(1.0 - e * e) - (1.0 - 2.0 * e * e) * math.asin(e)
    terms, s, c_prev, c = [], 1.0, 0.0, 1.0
    for n in range(1, _SERIES_TERMS):
        s *= (n - 1.5) / n  # binom(1/2, n) (-1)^n
        c_prev, c = c, c * (2 * n - 1) ** 2 / (2 * n * (2 * n + 1))
        terms.append((s - c + 2.0 * c_prev) * e ** (2 * n + 1))
    return math.fsum(terms)


def oberbeck_drag(a: float, b: float) -> float:
    """Stokes drag of a spheroid moving along its symmetry axis, unbounded fluid (mu = U = 1).

    ``a`` is the equatorial semi-axis (perpendicular to the motion), ``b`` the
    polar one (along it); formulas in the module docstring.

    Examples
    --------
    >>> round(oberbeck_drag(1.0, 1.0) / (6 * math.pi), 12)  # the sphere: Stokes' law
    1.0
    >>> round(oberbeck_drag(1.0, 1e-9) / 16, 6)  # the broadside disk: 16 mu a U
    1.0
    >>> round(oberbeck_drag(1.0, 1.0 + 1e-7) / (6 * math.pi) - 1, 10)  # 6 pi (4a + b)/5 near a = b
    2e-08
    """
    a = check_positive("a", a)
    b = check_positive("b", b)
    if a == b:
        return 6.0 * math.pi * a
    if b > a:
        e = math.sqrt((b - a) * (b + a)) / b
        return 16.0 * math.pi * b * e**3 / _prolate_denominator(e)
    e = math.sqrt((a - b) * (a + b)) / a
    return 8.0 * math.pi * a * e**3 / _oblate_denominator(e)


def brenner_wall_correction(F_inf: float, d: float) -> float:
    """Brenner's (1962) first-order wall correction D / F_inf = 1 + (9/8) k / d, k = F_inf/(6 pi).

    >>> round(brenner_wall_correction(6 * math.pi, 9.0), 12)  # sphere R = 1 at d = 9
    1.125
    """
    F_inf = check_positive("F_inf", F_inf)
    d = check_positive("d", d)
    return 1.0 + 9.0 / 8.0 * F_inf / (6.0 * math.pi) / d

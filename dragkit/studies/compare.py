"""FEM drag against lubrication theory and the theory exponents over a range of gaps.

For a body and a log-spaced set of gaps this computes, per h: the FEM drag D
with its error estimate, the lubrication drag D_lub of the body's own gap
(paper eq-reynolds-drag, quadrature), the closed form of its local power law, and
the local slope d log D / d log h of the FEM drag, which Theorems 2.3-2.4
say tends to the theory exponent as h -> 0.

The slope is a finite difference on the log grid: second order in the
interior (central), first order at the two ends. Its error estimate adds
the propagated FEM errors, (dD_i/D_i + dD_j/D_j) / |log h_i - log h_j|, and
the truncation error of the difference, estimated as the change from the
next-order stencil where one fits (else from the change of the one-sided
slopes). A power law fitted to the lowest-h third of the points (at least
three) gives the "fitted slope" of the plot.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..drag_solver import drag
from ..errors import InputError, check_interval, check_positive
from ..geometry import Body
from ..limits import DEFAULT_MAX_UNKNOWNS, DEFAULT_RTOL, check_request
from ..lubrication import body_lubrication_drag, body_theory_exponent, near_contact_drag
from .rows import result_summary, row_columns

MIN_POINTS = 3  # a slope needs at least three gaps


@dataclass(frozen=True)
class ComparisonRow:
    h: float
    D: float
    error_estimate: float
    D_lub: float  # the body's own gap, to its half-width
    D_lub_power_law: float  # closed form of the local law h + gamma x^(1+alpha) on (0, inf)
    slope: float  # d log D / d log h of the FEM drag
    slope_error: float
    theory_exponent: float
    converged: bool
    dofs: int
    seconds: float


@dataclass(frozen=True)
class Comparison:
    body: dict
    dim: int
    rtol: float
    rows: list[ComparisonRow]
    theory_kind: str
    theory_exponent: float
    fitted_slope: float  # power-law fit of D over the lowest-h points
    fitted_slope_error: float
    fit_h_max: float  # the fit uses h <= fit_h_max

    def columns(self) -> dict[str, np.ndarray]:
        """The rows as tidy numeric columns (for the CSV; ``converged`` as 1 or 0)."""
        return row_columns(self.rows, ComparisonRow)

    def summary(self) -> dict:
        return result_summary(self)


def compare_drag(
    body: Body, dim: int, h_min: float, h_max: float, n: int, rtol: float = DEFAULT_RTOL, *,
    progress: Callable[[float], None] | None = None, **drag_options,
) -> Comparison:
    """Compute the comparison on ``n`` log-spaced gaps in [h_min, h_max] (see the module doc)."""
    h_min = check_positive("h_min", h_min)
    h_max = check_positive("h_max", h_max)
    if h_max <= h_min:
        raise InputError(f"`h_max` must exceed `h_min`; got h_min={h_min:g}, h_max={h_max:g}.")
    n = int(check_interval("n", n, MIN_POINTS, 10_000, closed_low=True, closed_high=True,
                           hint="A local slope needs at least three gaps."))
    hs = np.geomspace(h_min, h_max, n)
    for h in hs:  # every gap is checked before the first solve
        check_request(body, float(h), dim, rtol, drag_options.get("max_unknowns",
                                                                  DEFAULT_MAX_UNKNOWNS))
    theory = body_theory_exponent(body, dim)
    results = []
    for h in hs:
        results.append(drag(body, float(h), dim=dim, rtol=rtol, **drag_options))
        if progress is not None:
            progress(float(h))
    D = np.array([r.D for r in results])
    errors = np.array([r.error_estimate for r in results])
    slope, slope_error = local_slopes(hs, D, errors)
    lubrication = [_lubrication(body, float(h), dim) for h in hs]
    power = [_near_contact(body, float(h), dim) for h in hs]
    rows = [
        ComparisonRow(h=float(h), D=r.D, error_estimate=r.error_estimate, D_lub=lub,
                      D_lub_power_law=pw, slope=float(s), slope_error=float(se),
                      theory_exponent=theory.exponent, converged=r.converged, dofs=r.dofs,
                      seconds=r.seconds)
        for h, r, lub, pw, s, se in zip(hs, results, lubrication, power, slope, slope_error)
    ]
    fit, fit_error, fit_h_max = fit_low_gap_slope(hs, D, errors)
    return Comparison(body=body.params(), dim=dim, rtol=rtol, rows=rows,
                      theory_kind=theory.kind, theory_exponent=theory.exponent,
                      fitted_slope=fit, fitted_slope_error=fit_error, fit_h_max=fit_h_max)


def _lubrication(body: Body, h: float, dim: int) -> float:
    try:
        return body_lubrication_drag(body, h, dim).value
    except ValueError:  # the gap integral diverges: no lubrication value to report
        return math.nan


def _near_contact(body: Body, h: float, dim: int) -> float:
    try:
        return near_contact_drag(body, h, dim)
    except ValueError:
        return math.nan


def local_slopes(h: np.ndarray, D: np.ndarray, errors: np.ndarray):
    """d log D / d log h on a log-spaced grid, with error estimates (see the module doc).

    >>> h = np.geomspace(1e-3, 1e-1, 5)
    >>> s, e = local_slopes(h, 3 * h**-1.5, 1e-9 * h**-1.5)
    >>> np.allclose(s, -1.5), bool(np.all(e < 1e-6))
    (True, True)
    """
    x, y = np.log(h), np.log(D)
    relative = errors / np.abs(D)
    n = len(x)
    slope, error = np.empty(n), np.empty(n)
    for i in range(n):
        lo, hi = max(i - 1, 0), min(i + 1, n - 1)
        slope[i] = (y[hi] - y[lo]) / (x[hi] - x[lo])
        propagated = (relative[hi] + relative[lo]) / abs(x[hi] - x[lo])
        error[i] = propagated + _truncation(x, y, i, slope[i])
    return slope, error


def _truncation(x: np.ndarray, y: np.ndarray, i: int, slope: float) -> float:
    """Change of the slope from the next-order stencil (4th-order central, or one-sided pairs)."""
    n = len(x)
    if 2 <= i <= n - 3:  # five-point central difference (uniform log grid)
        dx = (x[i + 2] - x[i - 2]) / 4
        fourth = (-y[i + 2] + 8 * y[i + 1] - 8 * y[i - 1] + y[i - 2]) / (12 * dx)
        return abs(fourth - slope)
    # near the ends: the change between the two adjacent one-sided slopes bounds the error
    j = 1 if i == 0 else (n - 2 if i == n - 1 else i)
    left = (y[j] - y[j - 1]) / (x[j] - x[j - 1])
    right = (y[j + 1] - y[j]) / (x[j + 1] - x[j])
    return abs(right - left)


def fit_low_gap_slope(h: np.ndarray, D: np.ndarray, errors: np.ndarray):
    """Least-squares slope of log D against log h over the lowest-h third (>= 3 points).

    Returns (slope, its standard error or the propagated FEM error if larger, h_max used).
    """
    k = max(MIN_POINTS, len(h) // 3)
    x, y = np.log(h[:k]), np.log(D[:k])
    coefficients, residuals, *_ = np.polyfit(x, y, 1, full=True)
    slope = float(coefficients[0])
    spread = float(np.sum((x - x.mean()) ** 2))
    dof = max(k - 2, 1)
    standard = math.sqrt(float(residuals[0]) / dof / spread) if len(residuals) else 0.0
    propagated = float(2 * np.max(errors[:k] / D[:k]) / (x[-1] - x[0]))
    return slope, max(standard, propagated), float(h[k - 1])

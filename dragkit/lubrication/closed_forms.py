"""Closed forms D_lub = prefactor h^exponent of the power-law gap h + gamma r^(1+alpha).

Computed in logs (see the package docstring for the Beta-function derivation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import betaln

from ..errors import InputError, check_positive
from .exponents import (
    ALPHA_CRITICAL,
    KERNEL,
    beta_arguments,
    check_convergent,
    is_critical,
    log10_theory_estimate,
    lubrication_exponent,
)

__all__ = ["PowerLawDrag", "drag_exponent_grid", "log10_power_law_drag", "power_law_drag",
           "power_law_lubrication", "power_law_prefactor", "representable"]

_EPS = float(np.finfo(float).eps)  # machine epsilon of a double, 2^-52
_LOG_MAX = math.log(np.finfo(float).max)  # exp() overflows above this
_LOG_TINY = math.log(np.finfo(float).tiny)  # exp() leaves the normal doubles below this


def _log_prefactor(alpha: float, gamma: float, dim: int) -> float:
    """ln of c_N gamma^(-s) B(s, 3-s) / (1+alpha), every factor kept in logs."""
    s, rest = beta_arguments(alpha, dim)
    log_c = math.log(KERNEL[dim][0])
    return log_c - math.log1p(alpha) - s * math.log(gamma) + float(betaln(s, rest))


def representable(compute, what: str) -> float:
    """``compute()`` if it is a normal double; else InputError naming ``what``.

    For results formed directly (Stefan's and the ring law, the quadrature's value in its
    power-of-two units): an overflow, a division by an underflowed zero or a subnormal
    result is refused instead of raising OverflowError or returning 0 or inf.
    """
    try:
        value = compute()
    except (OverflowError, ZeroDivisionError):
        value = math.inf
    if not (math.isfinite(value) and value >= np.finfo(float).tiny):
        raise InputError(f"{what} is beyond the range of a double; give values nearer 1 "
                         "(a gap nearer the body's scale).")
    return value


def _exp_checked(log_value: float, what: str) -> float:
    if log_value > _LOG_MAX:
        raise InputError(f"{what} = 10^{log_value / math.log(10):.1f} overflows a double; "
                         "use log10_power_law_drag, or a larger h or gamma.")
    if log_value < _LOG_TINY:
        raise InputError(f"{what} = 10^{log_value / math.log(10):.1f} underflows a double; "
                         "use log10_power_law_drag, or a smaller h or gamma.")
    return math.exp(log_value)


def power_law_prefactor(alpha: float, gamma: float, dim: int) -> float:
    """Prefactor c_N gamma^(-s) B(s, 3-s)/(1+alpha) of D_lub = prefactor h^exponent.

    s = (k+1)/(1+alpha), (c_N, k) = (24, 2) for N = 2 and (6 pi, 3) for N = 3.

    Examples
    --------
    >>> R = 2.0  # sphere: alpha = 1, gamma = 1/(2R) gives 6 pi R^2 (paper eq. (eq:drag2))
    >>> round(power_law_prefactor(1.0, 1 / (2 * R), 3) / (6 * math.pi * R**2), 12)
    1.0
    """
    alpha = check_convergent(alpha, dim)
    gamma = check_positive("gamma", gamma, "The gap is h + gamma*r^(1+alpha) with gamma > 0.")
    return _exp_checked(_log_prefactor(alpha, gamma, dim), "The prefactor")


@dataclass(frozen=True)
class PowerLawDrag:
    """Closed form D_lub = prefactor h^exponent of a power-law gap; ``error``: a rounding bound."""

    h: float
    value: float
    error: float
    log10_value: float
    prefactor: float
    exponent: float


def _closed_form_logs(h: float, alpha: float, gamma: float, dim: int):
    """Validated (ln prefactor, exponent, ln h) of the power-law closed form."""
    h = check_positive("h", h, "The gap h is the distance from the wall, h > 0.")
    alpha = check_convergent(alpha, dim)
    gamma = check_positive("gamma", gamma, "The gap is h + gamma*r^(1+alpha) with gamma > 0.")
    return _log_prefactor(alpha, gamma, dim), lubrication_exponent(alpha, dim), math.log(h)


def power_law_lubrication(h: float, alpha: float, gamma: float, dim: int) -> PowerLawDrag:
    """D_lub(h) of g = h + gamma r^(1+alpha) on (0, inf) in closed form, with its parts.

    Computed in logs (ln prefactor + exponent ln h), so that neither factor over- or
    underflows on its own. ``error`` bounds the rounding: 4 eps (1 + sum of |log terms|) D.

    Examples
    --------
    >>> r = power_law_lubrication(1e-12, 20.0, 1.0, 2)
    >>> r.exponent, f"{r.value:.4e}"
    (-2.857142857142857, '1.2716e+35')
    """
    log_prefactor, exponent, log_h = _closed_form_logs(h, alpha, gamma, dim)
    log_value = log_prefactor + exponent * log_h
    value = _exp_checked(log_value, f"D_lub(h={h:g})")
    rounding = 4.0 * _EPS * (1.0 + abs(log_prefactor) + abs(exponent * log_h))
    return PowerLawDrag(h=float(h), value=value, error=rounding * value,
                        log10_value=log_value / math.log(10.0),
                        prefactor=_exp_checked(log_prefactor, "The prefactor"), exponent=exponent)


def power_law_drag(h: float, alpha: float, gamma: float, dim: int) -> float:
    """D_lub(h) = prefactor h^exponent for g = h + gamma r^(1+alpha) on (0, inf) (§2.3.2).

    Raises DivergentIntegralError for alpha <= 0 (N = 2) or alpha <= 1/3 (N = 3).

    Examples
    --------
    >>> R, h = 1.0, 1e-3  # the cylinder of eq. (eq:drag2): 3 sqrt(2) pi (R/h)^(3/2)
    >>> round(power_law_drag(h, 1.0, 1 / (2 * R), 2) / (3 * math.sqrt(2) * math.pi * 1e3**1.5), 12)
    1.0
    """
    return power_law_lubrication(h, alpha, gamma, dim).value


def log10_power_law_drag(h: float, alpha: float, gamma: float, dim: int) -> float:
    """log10 D_lub(h) of the power-law gap; finite even where D_lub overflows a double.

    >>> round(log10_power_law_drag(1e-300, 20.0, 1.0, 2), 3)  # D_lub itself overflows
    857.961
    """
    log_prefactor, exponent, log_h = _closed_form_logs(h, alpha, gamma, dim)
    return (log_prefactor + exponent * log_h) / math.log(10.0)


def drag_exponent_grid(alphas, hs, gamma: float = 1.0) -> dict[str, np.ndarray]:
    """Tidy columns (dim, alpha, h, log10_D_lub, log10_theory) for the paper's Fig. 5.

    log10_D_lub is the closed form of the power-law gap (NaN where the integral
    diverges: N = 3, alpha <= 1/3); log10_theory is log10_theory_estimate.

    >>> grid = drag_exponent_grid([0.25, 1.0], [1e-2, 1.0])
    >>> sorted(grid), len(grid["h"])
    (['alpha', 'dim', 'h', 'log10_D_lub', 'log10_theory'], 8)
    """
    columns = {name: [] for name in ("dim", "alpha", "h", "log10_D_lub", "log10_theory")}
    hs = [check_positive("h", h) for h in hs]
    for dim in (2, 3):
        for alpha in alphas:
            convergent = alpha > ALPHA_CRITICAL[dim] and not is_critical(alpha, dim)
            for h, theory in zip(hs, log10_theory_estimate(hs, alpha, dim)):
                lub = log10_power_law_drag(h, alpha, gamma, dim) if convergent else math.nan
                for name, value in zip(columns, (dim, alpha, h, lub, theory)):
                    columns[name].append(value)
    return {name: np.asarray(values) for name, values in columns.items()}

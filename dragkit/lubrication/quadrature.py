"""The Reynolds drag D_lub = c_N int_0^R r^k / g(r)^3 dr by adaptive quadrature, any gap g.

Breakpoints at r_h 2^j (g(r_h) = 2 h) from where the gap is smallest (the axis, or
a dimple's lowest point, both ways); on (0, inf) the tail is summed in octaves and
closed by a geometric series (see :func:`lubrication_drag`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from ..errors import DivergentIntegralError, InputError, check_interval, check_positive
from .closed_forms import representable
from .exponents import KERNEL, check_dim

__all__ = ["LubricationResult", "body_lubrication_drag", "lubrication_drag"]

_EPS = float(np.finfo(float).eps)  # machine epsilon of a double, 2^-52
_QUAD_RTOL = 1e-12  # default relative tolerance of lubrication_drag
_QUAD_LIMIT = 200  # subintervals per quad call
_MAX_OCTAVES = 400  # tail pieces [r_h 2^j, r_h 2^(j+1)] tried on an infinite domain
_RATIO_FLOOR = 1e-10  # octave ratios above 1 - this are taken as 1 (a |log|-like tail)
_DIVERGENT_RUN = 3  # this many settled octave ratios >= 1 in a row mean divergence


@dataclass(frozen=True)
class LubricationResult:
    """D_lub by quadrature: ``value`` +- ``error`` (absolute estimate).

    r_h is the radius where the gap doubles, g(r_h) = 2 h, the scale of the
    breakpoints; ``pieces`` counts the quad calls. ``converged`` is False when a piece or
    the tail extrapolation missed the tolerance, or when ``error`` exceeds 3 rtol value
    (the budget of the pieces, the tail and the rounding; near a divergence threshold
    the rounding of the octave ratio q is amplified by 1/(1-q)).
    """

    value: float
    error: float
    r_h: float
    pieces: int
    converged: bool


def _doubling_radius(gap: Callable, h: float, r_max: float) -> float:
    """The radius r_h with g(r_h) = 2 h (r_max if the gap never doubles before r_max)."""
    target = 2.0 * h
    if math.isfinite(r_max) and float(gap(r_max)) < target:
        return r_max
    r = min(1.0, 0.5 * r_max)
    while float(gap(r)) < target:  # grow until bracketed (r_max, if finite, bounds the loop)
        r = min(2.0 * r, r_max)
        if r > 1e300:
            raise DivergentIntegralError(
                f"The gap g(r) stays below 2 g(0) = {target:g} up to r = 1e300: the lubrication "
                "integral diverges on (0, inf). Give a gap that grows with r, or a finite r_max."
            )
    high = r
    while r > 1e-300 and float(gap(r)) >= target:
        high, r = r, 0.5 * r
    if r <= 1e-300:
        raise InputError(f"The gap exceeds 2 h = {target:g} at r = 1e-300; expected g(0) = h.")
    return brentq(lambda x: float(gap(x)) - target, r, high, xtol=1e-300, rtol=1e-10)


def _piece(integrand: Callable, a: float, b: float, rtol: float) -> tuple[float, float, bool]:
    """int_a^b with quad to relative tolerance rtol: (value, error, converged)."""
    out = quad(integrand, a, b, epsabs=0.0, epsrel=rtol, limit=_QUAD_LIMIT, full_output=1)
    return out[0], out[1], len(out) == 3  # a 4th item is quad's warning message


@dataclass
class _Tally:
    """Running sum of quad pieces: value, error estimate, piece count, all converged."""

    value: float = 0.0
    error: float = 0.0
    pieces: int = 0
    ok: bool = True

    def add(self, value: float, error: float, ok: bool = True) -> float:
        self.value, self.error = self.value + value, self.error + error
        self.pieces, self.ok = self.pieces + 1, self.ok and ok
        return value

    def merge(self, other: _Tally) -> None:
        self.add(other.value, other.error, other.ok)
        self.pieces += other.pieces - 1


def _divergent_tail(q: float, r: float) -> DivergentIntegralError:
    return DivergentIntegralError(
        f"The lubrication integral diverges: the octave integrals of r^k/g^3 stop decreasing "
        f"(ratio {q:.6g}) beyond r = {r:.3g}, so the drag is not dominated by the gap. The gap "
        "must grow fast enough (a power law needs alpha > 0 for N = 2, alpha > 1/3 for N = 3)."
    )


def _octave_tail(integrand: Callable, start: float, head: float, rtol: float) -> _Tally:
    """int_start^inf over octaves, closed by the geometric series of the octave ratios.

    For a gap that grows like a power of r the octave integrals I_j become geometric,
    q_j = I_j/I_(j-1) -> q, and the rest of the tail is I_j q/(1-q). Stop when the
    estimate of the whole tail has settled (twice in a row) to rtol of the total; call
    it divergent when q_j >= 1 - 1e-10 has settled (its changes are 10x smaller than its
    distance from that floor), as 1/(1-q) would then amplify rounding beyond 1e-6.
    """
    tally, q, previous, before, settled, rising = _Tally(), math.nan, None, math.inf, 0, 0
    for j in range(_MAX_OCTAVES):
        value = tally.add(*_piece(integrand, start * 2.0**j, start * 2.0 ** (j + 1), rtol))
        if previous == 0.0:  # the integrand underflowed to zero: nothing is left
            return tally
        if previous is not None:
            q, q_before = value / previous, q
            floor = 1.0 - _RATIO_FLOOR
            rising = rising + 1 if q >= floor and q - floor > 10.0 * abs(q - q_before) else 0
            if rising >= _DIVERGENT_RUN:
                raise _divergent_tail(q, start * 2.0**j)
            tail = value * q / (1.0 - q) if q < 1.0 else math.inf
            change = abs(tally.value + tail - before)
            settled = settled + 1 if change <= rtol * (head + tally.value + tail) < math.inf else 0
            if settled >= 2:  # rounding in q is amplified by 1/(1-q) near divergence
                tally.add(tail, change + 8.0 * _EPS * tail / (1.0 - q))
                return tally
            before = tally.value + tail
        previous = value
    if not q < 1.0:  # still not decreasing after _MAX_OCTAVES octaves: |log|-like growth
        raise _divergent_tail(q, start * 2.0**_MAX_OCTAVES)
    tally.add(tail, change, ok=False)
    return tally


def lubrication_drag(
    gap: Callable, dim: int, r_max: float = math.inf, h: float | None = None, *,
    rtol: float = _QUAD_RTOL, points: Sequence[float] = (), at: float = 0.0,
) -> LubricationResult:
    """D_lub = c_N int_0^r_max r^k / g(r)^3 dr by adaptive quadrature (eq. (eq-reynolds-drag)).

    (c_N, k) = (24, 2) for N = 2 and (6 pi, 3) for N = 3: the double integrals of the
    paper with the order of integration swapped (module docstring).

    Parameters
    ----------
    gap : callable
        g(r) > 0, increasing, vectorised over r >= 0 (r = distance from the axis).
    dim : int
        2 (planar, D per unit length) or 3 (axisymmetric).
    r_max : float
        Where the pressure vanishes: a body's half-width, or inf (the paper's limit).
    h : float, optional
        The minimal gap g(0) [default: computed]; it sets the scale r_h, g(r_h) = 2 h.
    rtol : float
        Relative tolerance of each quad call (and of the tail extrapolation).
    points : sequence of float
        Extra breakpoints, e.g. where the profile changes formula.
    at : float
        Where the gap is smallest, g(at) = h: 0 (the axis) but for a dimple, whose
        breakpoints are graded both ways about it.

    Returns
    -------
    LubricationResult
        ``value`` and the absolute ``error`` estimate. Breakpoints sit at r_h 2^j; on
        (0, inf) the slowly decaying tail is summed in octaves and closed by a geometric
        series. Raises DivergentIntegralError if the integral diverges.

    Examples
    --------
    >>> result = lubrication_drag(lambda r: 1e-3 + r**2 / 2, dim=3)  # sphere R = 1, h = 1e-3
    >>> round(result.value / (6 * math.pi / 1e-3), 10), result.error < 1e-10 * result.value
    (1.0, True)
    """
    if not callable(gap):
        raise InputError(f"`gap` must be a function g(r) of the distance from the axis; got "
                         f"{gap!r}.")
    dim = check_dim(dim)
    rtol = check_interval("rtol", rtol, 1e-13, 0.1, closed_low=True, closed_high=True)
    r_max = float(r_max)
    if not r_max > 0.0:
        raise InputError(f"`r_max` must be > 0 (the edge of the body, or inf); got {r_max!r}.")
    at = float(at)
    if not 0.0 <= at < r_max:
        raise InputError(f"`at`, where the gap is smallest, must lie in [0, r_max); got {at!r}.")
    h = check_positive("h", float(gap(at)) if h is None else h, "The minimal gap g(at) > 0.")
    c_N, k = KERNEL[dim]
    r_h = _doubling_radius(lambda s: gap(at + s), h, r_max - at)
    # The integrand is computed in units of 2^(3 m) ~ (r_h + at)^k / h^3, its size near the
    # narrowest gap: a power of two, so that the scaling is exact (the same bits as without
    # it) while gaps like 1e-250 no longer overflow r^k / g^3 (an OverflowError before).
    m = round(math.log2(at + r_h) * k / 3.0 - math.log2(h))
    unit = math.ldexp(1.0, -m)

    def integrand(r: float) -> float:
        try:
            g = float(gap(r))
        except OverflowError:
            g = math.inf
        if not math.isfinite(g):  # dropping the rest of the tail lost 1e-8 unseen (h = 1e300)
            raise InputError(f"the gap g(r) overflows a double at r = {r:g} (h = {h:g}); give a "
                             "gap nearer the body's scale.")
        return (r ** (k / 3.0) / g * unit) ** 3  # r^k / g^3, cubed last: no underflow of g^3

    octaves = [at + r for r in _octaves(r_h, r_max - at)]
    inner = [at - r for r in _octaves(r_h, at)] if at > 0.0 else []  # a dimple's inner side
    edges = sorted({0.0, *(p for p in points if 0.0 < p < r_max)} | set(octaves)
                   | {r for r in inner if r > 0.0})
    tally = _Tally()
    for a, b in zip(edges[:-1], edges[1:]):
        tally.add(*_piece(integrand, a, b, rtol))
    if not math.isfinite(r_max):
        tally.merge(_octave_tail(integrand, edges[-1], tally.value, rtol))
    if not math.isfinite(tally.value):
        raise DivergentIntegralError(f"The lubrication integral is not finite ({tally.value}): "
                                     "the gap g(r) must stay positive on [0, r_max].")
    converged = tally.ok and tally.error <= 3.0 * rtol * tally.value  # pieces + tail + rounding
    size = c_N * tally.value
    log10 = math.log10(size) + 3 * m * math.log10(2.0) if size > 0.0 else -math.inf
    value = representable(lambda: math.ldexp(size, 3 * m),
                          f"D_lub(h={h:g}) = 10^{log10:.1f}")
    try:
        error = math.ldexp(c_N * tally.error, 3 * m)
    except OverflowError:  # an error far above the value: not converged
        error = math.inf
    return LubricationResult(value, error, r_h, tally.pieces, converged)


def _octaves(r_h: float, r_max: float) -> list[float]:
    """Breakpoints r_h 2^j inside (0, r_max], ending at r_max (at r_h alone if r_max = inf)."""
    if not math.isfinite(r_max):
        return [r_h]
    edges = [r_max]
    r = r_h
    while r < r_max:
        edges.append(r)
        r *= 2.0
    return edges


def body_lubrication_drag(body, h: float, dim: int, *, rtol: float = _QUAD_RTOL):
    """D_lub of a body with its own gap g(r) = h + psi(r), integrated to r = half_width.

    The pressure vanishes at the body's edge. For a sphere the gap is the exact
    h + R - sqrt(R^2 - r^2), not the parabola, so D_lub < 6 pi R^2 / h.

    Examples
    --------
    >>> from dragkit.geometry import Sphere
    >>> D = body_lubrication_drag(Sphere(1.0), 1e-3, 3).value
    >>> round(D / (6 * math.pi / 1e-3) - 1, 4)  # about h (3.5 - 3 log(1/h)) (see the tests)
    -0.0172
    """
    h = check_positive("h", h, "The gap h is the distance from the wall, h > 0.")
    # breakpoints where the lower surface changes formula (a PowerBody's width, a flat edge)
    return lubrication_drag(lambda r: body.gap(r, h), dim, r_max=body.lower_width, h=h,
                            rtol=rtol, points=body.lower_joints, at=body.lowest_x)

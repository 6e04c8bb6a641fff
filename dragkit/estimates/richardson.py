"""Richardson extrapolation of D over nested refinement levels, with an error estimate.

Pure Python. The levels halve every mesh size, so with Taylor-Hood P2/P1 on
P2-curved cells the dissipation behaves like

    D_k = D + a (2^-k)^p + b (2^-k)^q + ...,   p = 4 (energy error squared), q > p.

From the last three levels D0, D1, D2 (differences d1 = D1 - D0, d2 = D2 - D1):

* the observed order p_obs = log2(d1 / d2) tells whether the levels are in
  the asymptotic range (|p_obs - p| <= ORDER_TOLERANCE, d1 and d2 of one sign);
* if they are, D is the extrapolated value R2 = D2 + d2 / (2^p - 1), and its
  error is estimated like Romberg integration does: from the difference of
  the last two extrapolants, SAFETY |R2 - R1| / (2^q - 1), with q = p + 1,
  plus, when the levels converge faster than the nominal order (p_obs > p),
  the change from extrapolating with the observed order instead,
  |d2| (1/(2^p - 1) - 1/(2^p_obs - 1)), but never below |d2| / ((2^p - 1) 2^q)
  (extrapolation is not trusted to gain more than the factor 2^q over the
  finest level);
* if they are not (a singular body, or levels too coarse), D is the finest
  value D2 and the error |d2| / (2^p' - 1) uses the more pessimistic of the
  observed and nominal orders, p' = clip(p_obs, P_FLOOR, p).

Measured on the sphere and the cylinder (1e-3 <= h/R <= 10, base sizes 0.5 to
1, three and four levels; studies/calibrate_levels.py): without the safety
factor the ratio true error / estimate was 0.4-1.6 on the extrapolated branch
(so |R2 - R1| / (2^q - 1) is nearly asymptotically exact) and 0.46-0.74 on the
finest-level branch. SAFETY = 2 put every ratio of that grid below 0.82,
but the gap block at h/R <= 1e-6 showed two more effects, both for the
cylinder: levels converging faster than order 4 (p_obs = 4.11 at h/R = 1e-6,
where the Romberg term gave 2.0e-8 for a true error of 3.2e-8; the
order-change term covers it), and extrapolants improving only 8x per level
(h/R = 1e-7: true 3.0e-9 against 2.6e-9). SAFETY = 3 covers extrapolants that
improve by 2^3.5 per level or more.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

NOMINAL_ORDER = 4.0  # p: convergence order of D for P2/P1 on curved cells (measured 3.8-4.1)
NEXT_ORDER = 5.0  # q: the next term of the expansion assumed by the extrapolant's estimate
ORDER_TOLERANCE = 0.75  # |p_obs - p| up to which the levels count as asymptotic
P_FLOOR = 1.0  # the most pessimistic order used when the levels are not asymptotic
ROUNDOFF = 1e-13  # relative error floor of the assembled and solved dissipation
SAFETY = 3.0  # multiplies the extrapolant's error estimate (see the module docstring)


@dataclass(frozen=True)
class Extrapolation:
    """The best value from a ladder of levels, its estimated error, and how it was obtained."""

    value: float
    error: float
    observed_order: float  # nan when undefined (oscillating or exact levels)
    asymptotic: bool
    method: str  # "richardson" or "finest"


def extrapolate(values: Sequence[float], ratio: float = 2.0, order: float = NOMINAL_ORDER
                ) -> Extrapolation:
    """Extrapolate the last three values of a nested refinement ladder (coarsest first).

    >>> exact, a = 3.0, 0.5
    >>> e = extrapolate([exact + a * 2.0**(-4 * k) for k in range(3)])
    >>> e.method, round(e.value, 12), round(e.observed_order, 6)
    ('richardson', 3.0, 4.0)
    """
    if len(values) < 3:
        raise ValueError(f"`values` needs at least three levels; got {len(values)}.")
    v0, v1, v2 = (float(v) for v in values[-3:])
    d1, d2 = v1 - v0, v2 - v1
    floor = ROUNDOFF * abs(v2)
    if abs(d2) <= floor:
        return Extrapolation(v2, floor + abs(d2), math.nan, True, "finest")
    p_obs = math.log(d1 / d2) / math.log(ratio) if d1 * d2 > 0 else math.nan
    gain = ratio**order - 1.0
    if math.isfinite(p_obs) and abs(p_obs - order) <= ORDER_TOLERANCE:
        r1, r2 = v1 + d1 / gain, v2 + d2 / gain
        next_gain = ratio**NEXT_ORDER
        romberg = SAFETY * abs(r2 - r1) / (next_gain - 1.0)
        # Levels converging faster than the nominal order make the extrapolation overshoot
        # (the Romberg term missed it, see the module docstring); slower ones are covered.
        order_change = 0.0
        if p_obs > order:
            order_change = abs(d2) * (1.0 / gain - 1.0 / (ratio**p_obs - 1.0))
        error = max(romberg + order_change, abs(d2) / (gain * next_gain))
        return Extrapolation(r2, error + floor, p_obs, True, "richardson")
    p_used = order if not math.isfinite(p_obs) else min(max(p_obs, P_FLOOR), order)
    if not math.isfinite(p_obs):  # oscillating levels: the last change bounds nothing better
        error = max(abs(d1), abs(d2))
    else:
        error = abs(d2) / (ratio**p_used - 1.0)
    return Extrapolation(v2, error + floor, p_obs, False, "finest")

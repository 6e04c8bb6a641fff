"""The error from truncating the half-space at radius L, and the L that keeps it small.

Pure Python. The outer boundary carries s = 0 instead of the decaying far
field, which raises D by an amount that decays like a power of L and grows
with the body's size and its distance from the wall. Measured for the sphere
and the cylinder (studies/truncation_study.py: Richardson-extrapolated D
at 5 <= L/R <= 1280 against the exact drag, 1e-2 <= h/R <= 10):

    Delta D(L) ~ K_N (ell/d)^A_N (d/L)^P_N  x ell^(N-2),

with ell the body scale (largest extent), d = h + height/2 the height of
the body's centre, and the constants below. The planar far field decays
more slowly (P_2 < P_3) and needs L of several hundred body sizes at
h/R = 10 for rtol = 1e-6; the graded mesh makes that cheap (cost ~ log L).
Checked on two power bodies (alpha = 0.5; alpha = 3, gamma = 2, w = 0.8) for
1e-2 <= h <= 10, both N, against D at L = 2000 body sizes: the model with its
safety factor was 1.4 to 3.9 times the measured truncation wherever that
stood above the discretisation noise.
"""

from __future__ import annotations

import math

from ..geometry import Body

# Least-squares fits of log Delta D per dimension N (8 and 7 points above the
# discretisation floor); SAFETY multiplies the fit: the fit's model/true ratio
# lay in [0.81, 1.33], so SAFETY = 2 bounds every measured point.
MODEL = {
    2: {"K": 801.0, "A": 1.54, "P": 3.68},
    3: {"K": 1399.0, "A": 1.75, "P": 4.29},
}
SAFETY = 2.0
MIN_RADIUS = 8.0  # L is at least this many times max(ell, d)


def _scales(body: Body, h: float) -> tuple[float, float]:
    return body.scale, h + 0.5 * body.height


def truncation_error(body: Body, h: float, dim: int, L: float) -> float:
    """Estimated D(L) - D(infinity) >= 0 (absolute), with the safety factor included."""
    ell, d = _scales(body, h)
    m = MODEL[dim]
    size = ell if dim == 3 else 1.0
    return SAFETY * m["K"] * (ell / d) ** m["A"] * (d / L) ** m["P"] * size


def truncation_radius(body: Body, h: float, dim: int, budget: float) -> float:
    """The smallest L (>= MIN_RADIUS body sizes) whose estimated truncation error <= budget."""
    ell, d = _scales(body, h)
    m = MODEL[dim]
    size = ell if dim == 3 else 1.0
    needed = d * (SAFETY * m["K"] * (ell / d) ** m["A"] * size / budget) ** (1.0 / m["P"])
    reach = math.hypot(body.half_width, h + body.height)
    return max(needed, MIN_RADIUS * max(ell, d), 1.5 * reach)

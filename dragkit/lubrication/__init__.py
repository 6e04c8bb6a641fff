"""Lubrication (Reynolds) drag D_lub(h), its power-law closed forms, and the theory exponents.

Pure numpy/scipy: no FEM. Units: unit viscosity and unit approach speed, so
that F_lub = -mu D_lub(h) hdot with mu = hdot = 1 (paper §2.3.2).

Reynolds drag (paper eq. (eq-reynolds-drag), derived in Appendix A.2)
--------------------------------------------------------------------
For a gap g(r) (r = distance from the axis, g(0) = h) the pressure is
p(r) = 12/(N-1) int_r^R r'/g(r')^3 dr' (it vanishes at the edge r = R), and

    N = 2:  D_lub = 24  int_0^R int_r^R r'/g(r')^3 dr' dr  = 24    int_0^R r^2/g(r)^3 dr,
    N = 3:  D_lub = 12 pi int_0^R r int_r^R r'/g(r')^3 dr' dr = 6 pi int_0^R r^3/g(r)^3 dr.

The single integrals follow by swapping the order of integration:
int_0^R int_r^R f(r') dr' dr = int_0^R r' f(r') dr' and
int_0^R r int_r^R f(r') dr' dr = int_0^R (r'^2/2) f(r') dr'.
Hence D_lub = c_N int_0^R r^k / g^3 dr with (c_N, k) = (24, 2) or (6 pi, 3).

Power law g = h + gamma r^(1+alpha) on (0, inf)
-----------------------------------------------
With u = gamma r^(1+alpha) / h and s = (k+1)/(1+alpha),
int_0^inf r^k/g^3 dr = h^(s-3) gamma^(-s) / (1+alpha) * int_0^inf u^(s-1)/(1+u)^3 du
and the last integral is the Beta function B(s, 3-s) (finite iff 0 < s < 3). So

    D_lub = prefactor * h^exponent,   exponent = s - 3,
    prefactor = c_N gamma^(-s) B(s, 3-s) / (1+alpha),

with exponent = -3 alpha/(1+alpha) (N = 2, needs alpha > 0) and
(1 - 3 alpha)/(1+alpha) (N = 3, needs alpha > 1/3). At alpha = 1 and
gamma = 1/(2R) this is eq. (eq:drag2): 3 sqrt(2) pi (R/h)^(3/2) and 6 pi R^2/h.

Theory (Theorems 2.3-2.4)
-------------------------
D(h) ~ h^(-3 alpha/(1+alpha)) for N = 2; for N = 3, h^((1-3 alpha)/(1+alpha)) if
alpha > 1/3, |log h| at alpha = 1/3 and bounded below it. The body reaches the
wall in finite time iff int_0 D dh < inf, i.e. iff the exponent exceeds -1.
"""

from .bodies import RING_EXPONENT, body_theory_exponent, near_contact_drag, ring_drag, stefan_drag
from .closed_forms import (
    PowerLawDrag,
    drag_exponent_grid,
    log10_power_law_drag,
    power_law_drag,
    power_law_lubrication,
    power_law_prefactor,
)
from .exponents import TheoryExponent, log10_theory_estimate, lubrication_exponent, theory_exponent
from .quadrature import LubricationResult, body_lubrication_drag, lubrication_drag

__all__ = [
    "RING_EXPONENT", "LubricationResult", "PowerLawDrag", "TheoryExponent",
    "body_lubrication_drag", "body_theory_exponent", "near_contact_drag", "ring_drag",
    "stefan_drag",
    "drag_exponent_grid", "log10_power_law_drag", "log10_theory_estimate", "lubrication_drag",
    "lubrication_exponent", "power_law_drag", "power_law_lubrication", "power_law_prefactor",
    "theory_exponent",
]

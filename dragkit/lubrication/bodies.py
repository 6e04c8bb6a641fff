"""Near-contact laws of whole bodies: Stefan's squeeze film for flat bottoms, the ring law
for a dimple (lowest point off the axis), else the power law of the body's local shape,
and the matching theory exponents."""

from __future__ import annotations

import math

from ..errors import check_positive
from .closed_forms import power_law_drag, representable
from .exponents import KERNEL, TheoryExponent, check_dim, theory_exponent

__all__ = ["RING_EXPONENT", "body_theory_exponent", "near_contact_drag", "ring_drag",
           "stefan_drag"]

RING_EXPONENT = -2.5  # D ~ h^(-5/2) under a smooth off-axis minimum (ring_drag), N = 2 and 3


def stefan_drag(h: float, a: float, dim: int) -> float:
    """Stefan's squeeze film of a flat disk (N = 3) or strip (N = 2) of radius a at gap h.

    The Reynolds drag of the constant gap g = h on [0, a]: N = 3, 6 pi a^4/(4 h^3)
    = 3 pi a^4/(2 h^3); N = 2, 24 a^3/(3 h^3) = 8 a^3/h^3 per unit length (full width 2a).

    >>> round(stefan_drag(0.1, 1.0, 2), 9), round(stefan_drag(1.0, 1.0, 3) / math.pi, 12)
    (8000.0, 1.5)
    """
    dim = check_dim(dim)
    h = check_positive("h", h, "The gap h is the distance from the wall, h > 0.")
    a = check_positive("a", a, "The radius of the flat bottom, a > 0.")
    return representable(lambda: (1.5 * math.pi * a**4 if dim == 3 else 8.0 * a**3) / h**3,
                          f"Stefan's drag at h = {h:g}, a = {a:g}")


def ring_drag(h: float, x0: float, gamma: float, dim: int) -> float:
    """The Reynolds drag of a smooth off-axis minimum: the gap h + gamma (r - x0)^2 near r = x0.

    The fluid inside the ring (N = 3; between the two ridges for N = 2) leaves through
    the narrow gap, so the pressure inside is ~ c_N x0^(k-2) int ds / g^3 and pushes on
    the whole inner area: to leading order in h,

        D_lub = c_N x0^k int ds / (h + gamma s^2)^3 = c_N x0^k (3 pi / 8) gamma^(-1/2) h^(-5/2)

    with (c_N, k) = (24, 2) for N = 2 and (6 pi, 3) for N = 3 (the kernel of
    :func:`lubrication_drag`): steeper than a sphere's h^(-1) or a cylinder's h^(-3/2),
    short of Stefan's h^(-3) for a flat disk. Relative corrections O(h/(gamma x0^2)) (measured
    against the quadrature: 0.9 % at h = 0.009 gamma x0^2 for N = 2, twice that for N = 3).

    >>> round(ring_drag(1e-4, 0.1, 2.0, 3) / (6 * math.pi * 1e-3 * 3 * math.pi / 8
    ...                                       / math.sqrt(2.0) * 1e10), 12)
    1.0
    """
    dim = check_dim(dim)
    h = check_positive("h", h, "The gap h is the distance from the wall, h > 0.")
    x0 = check_positive("x0", x0, "The radius of the lowest point, x0 > 0.")
    gamma = check_positive("gamma", gamma, "The curvature psi''/2 at the lowest point, > 0.")
    c_N, k = KERNEL[dim]
    return representable(
        lambda: c_N * x0**k * (3.0 * math.pi / 8.0) / math.sqrt(gamma) * h**RING_EXPONENT,
        f"the ring law at h = {h:g}, x0 = {x0:g}, gamma = {gamma:g}")


def near_contact_drag(body, h: float, dim: int) -> float:
    """The closed-form near-contact law of a body: Stefan's for a flat bottom, the ring law
    for a dimple, else the power law of its local shape gamma x^(1+alpha) (raises if that
    integral diverges)."""
    if body.contact_radius > 0:
        return stefan_drag(h, body.contact_radius, dim)
    if body.lowest_x > 0:
        return ring_drag(h, body.lowest_x, body.local_law[1], dim)
    return power_law_drag(h, *body.local_law, dim)


def body_theory_exponent(body, dim: int) -> TheoryExponent:
    """The theory exponent of a body: -3 for a flat bottom (Stefan; the limit alpha -> inf of
    Theorems 2.3-2.4), -5/2 for a dimple (the ring law, :func:`ring_drag`; the theorems take
    the lowest point on the axis), else that of its local law alpha."""
    if body.contact_radius > 0:
        return TheoryExponent("power", -3.0, False)
    if body.lowest_x > 0:
        return TheoryExponent("power", RING_EXPONENT, False)
    return theory_exponent(body.local_law[0], dim)

"""Exact free-vibration frequencies of an incompressible linear-elastic disk and ball.

Incompressible linear elasticity (the linearisation of the paper's law, §2.1) with a
traction-free surface r = R. Harmonic pressure p = P r^n Y and a shear part of wave
number k = omega sqrt(rho/G) (Lamb 1882, "On the vibrations of an elastic sphere",
Proc. London Math. Soc. 13, for the ball; the same construction in polar coordinates
for the disk, plane strain):

    N = 2:  u = grad p / (rho omega^2) + curl(A J_n(k r) sin(n theta) e_z),  Y = cos(n theta)
    N = 3:  u = grad p / (rho omega^2) + curl curl(r A j_l(k r) Y),          Y = P_l(cos theta)

sigma_rr = sigma_r_theta = 0 at r = R gives a 2 x 2 system for (A, P); its determinant
vanishes at the eigenvalues x = k R = omega R / c_s, c_s = sqrt(G / rho).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq
from scipy.special import jv, jvp, spherical_jn

from ..errors import InputError


def _determinant(x: float, n: int, dim: int) -> float:
    """The traction determinant at k R = x, radius 1 (columns: shear A, pressure Q)."""
    if dim == 2:
        J, Jp, Jpp = jv(n, x), jvp(n, x, 1), jvp(n, x, 2)
        # u_r = U cos, u_theta = -V sin;  U = n A J_n / r + Q n r^(n-1), V = A k J_n' + Q n r^(n-1)
        U, V, dU, dV = (n * J, n), (x * Jp, n), (n * (x * Jp - J), n * (n - 1)), \
            (x**2 * Jpp, n * (n - 1))
        shear = [-n * U[i] - dV[i] + V[i] for i in range(2)]  # -(n/r) U - V' + V/r
    else:
        j, jp = spherical_jn(n, x), spherical_jn(n, x, True)
        jpp = -2.0 / x * jp - (1.0 - n * (n + 1) / x**2) * j  # the spherical Bessel equation
        # u_r = U Y, u_theta = V dY/dtheta;  U = A l(l+1) j / r + Q l r^(l-1),
        # V = A (j / r + k j') + Q r^(l-1)
        U, V = (n * (n + 1) * j, n), (j + x * jp, 1.0)
        dU = (n * (n + 1) * (x * jp - j), n * (n - 1))
        dV = (x * jp - j + x**2 * jpp, n - 1)
        shear = [U[i] + dV[i] - V[i] for i in range(2)]  # U / r + V' - V / r
    normal = [2.0 * dU[0], -(x**2) + 2.0 * dU[1]]  # -k^2 Q r^n + 2 U' (per G)
    return normal[0] * shear[1] - shear[0] * normal[1]


def incompressible_frequencies(dim: int, n: int = 2, count: int = 1, x_max: float = 20.0):
    """The lowest ``count`` values of omega R / c_s for the angular order n (n = l for N = 3).

    n = 2 gives the lowest shape mode (elliptic / prolate-oblate), the one that flattens
    the bottom of the ball.
    """
    if dim not in (2, 3) or not (isinstance(n, int) and n >= 2):
        raise InputError(f"need dim in (2, 3) and an integer order n >= 2; got {dim!r}, {n!r}.")
    xs = np.linspace(0.3, x_max, 4000)
    values = np.array([_determinant(x, n, dim) for x in xs])
    roots = [brentq(_determinant, xs[i], xs[i + 1], args=(n, dim), xtol=1e-14)
             for i in np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))]
    if len(roots) < count:
        raise InputError(f"only {len(roots)} roots below x_max = {x_max}; raise x_max.")
    return np.array(roots[:count])

"""The rigid reduced model M h'' = -mu D(h) h' (paper §2.2.1, ``reduced-pb``): the rigid limit.

D is the exact drag of ``dragkit.reference`` (Jeffrey & Onishi's cylinder, N = 2;
Brenner's sphere, N = 3), scaled to R (N = 2: D(h; R) = D(h/R; 1); N = 3: D(h; R) =
R D(h/R; 1)), which dragkit's own FEM drag reproduces to 1e-7. M is the mass of the
whole ball (per unit length for N = 2), as in the full model's full-body values. The
rigid ball never rebounds: h decreases to the asymptote h_inf with

    int_(h_inf)^(h0) D(s) ds = M |h'(0)| / mu.

``stiff_ball_parameters`` is the full-model run that this limit checks (the slow test of
tests/test_fsi_rigid.py and benchmarks/bench_fsi_rigid.py).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from ..reference import reference_drag

if TYPE_CHECKING:
    from ..fsi.control.records import FSIParameters


def stiff_ball_parameters(dim: int, resolution: int, t_end: float = 0.15) -> FSIParameters:
    """The full model's rigid limit: the paper's ball made stiff (G = 1e8) in the half-space.

    R = 0.2, rho_s = 1001, mu = 3, gap0 = 0.04, w0 = -0.5: the elastic deflection
    mu U R^(3/2) / (G h^(5/2)) stays below ~1e-4, so h(t) must follow ``rigid_gap``.
    """
    from ..fsi.control.records import FSIParameters  # the full model only when asked for

    return FSIParameters(dim=dim, radius=0.2, rho_s=1001.0, G=1e8, nu=None, mu=3.0, rho_f=1.0,
                         container="half-space", width=None, height=None, gap0=0.04,
                         velocity0=-0.5, t_end=t_end, resolution=resolution)


def ball_mass(dim: int, radius: float, rho: float) -> float:
    """rho pi R^2 (N = 2, per unit length) or rho 4/3 pi R^3 (N = 3)."""
    return rho * (math.pi * radius**2 if dim == 2 else 4.0 / 3.0 * math.pi * radius**3)


def rigid_gap(dim: int, radius: float, rho: float, mu: float, gap0: float, velocity0: float,
              times: np.ndarray) -> np.ndarray:
    """h(t) of the rigid reduced model at ``times`` (rtol 1e-11)."""
    M = ball_mass(dim, radius, rho)

    def rhs(_t, state):
        h, w = state
        return [w, -mu * reference_drag(dim, h, radius) * w / M]

    times = np.asarray(times, dtype=float)
    solution = solve_ivp(rhs, (0.0, float(times.max())), [gap0, velocity0], method="Radau",
                         t_eval=times, rtol=1e-11, atol=[1e-14 * gap0, 1e-14])
    return solution.y[0]


def rigid_asymptote(dim: int, radius: float, rho: float, mu: float, gap0: float,
                    velocity0: float) -> float:
    """h_inf, where the rigid ball comes to rest (t -> infinity)."""
    M = ball_mass(dim, radius, rho)
    target = M * abs(velocity0) / mu

    def excess(h):  # int_h^h0 D ds, integrated in log s
        return quad(lambda u: reference_drag(dim, math.exp(u), radius) * math.exp(u),
                    math.log(h), math.log(gap0), epsabs=0, epsrel=1e-12, limit=200)[0] - target

    return brentq(excess, 1e-8 * gap0, gap0, xtol=1e-16, rtol=1e-14)

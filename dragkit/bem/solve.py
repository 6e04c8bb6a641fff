"""One BEM solve: the force density of a body translating towards the wall, and D.

The single layer has the null vector n (a normal force density gives no
velocity on a closed body), so the collocation system A f = e_z is singular
up to the discretisation. Two ways to fix f, both leave D unchanged
(int n_z dS = 0 on a closed body; tests/test_bem_solve.py compares them):

* "constraint" (default): the bordered system [[A, n], [(W n)^T, 0]], i.e.
  int f.n dS = 0 with a multiplier along n;
* "deflation": (A + n (W n)^T) f = e_z (Wielandt's shift of the zero eigenvalue).

Rows and columns are equilibrated first (the traction in a gap g scales
like g^-2, the operator's entries like the panel lengths): the LU then
solves a system of condition ~1e5 instead of ~1e11 at h/R = 1e-5.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .operator import assemble_levels
from .panels import build_panels

__all__ = ["BemSolution", "solve_density", "solve_levels"]

_EQUILIBRATION_SWEEPS = 4  # alternating row/column max-norm scalings (Ruiz)


@dataclass(frozen=True)
class BemSolution:
    """The force density at the nodes and the drag of one panel level."""

    D: float
    nodes: int
    panels: int
    density: float
    seconds: float
    fx: np.ndarray
    fz: np.ndarray


def solve_density(body, h: float, dim: int, density: float, null: str = "constraint",
                  nodes: int | None = None, normal_moment: float = 0.0,
                  rtol: float | None = None) -> BemSolution:
    """Solve one level; D = int f_z dS (N = 3: 2 pi int f_z x dl; N = 2: 2 int f_z dl).

    ``normal_moment`` is the value given to int f.n dS (any value: D does not change);
    ``rtol``, the ladder's, sets the grading at joints (None: the finest).
    """
    start = time.perf_counter()
    panels = build_panels(body, h, density, nodes, rtol)
    return solve_levels([panels], [density], dim, null, normal_moment, start)[0]


def solve_levels(levels, densities, dim: int, null: str = "constraint",
                 normal_moment: float = 0.0, start: float | None = None) -> list[BemSolution]:
    """:func:`solve_density` for several panel sets of one body and gap (built with
    ``densities``), assembled in one pass (:func:`dragkit.bem.operator.assemble_levels`):
    the same D level by level. Each level's ``seconds`` is an equal share of the whole,
    from ``start`` (default: now)."""
    start = time.perf_counter() if start is None else start
    out = []
    for panels, density, A in zip(levels, densities, assemble_levels(levels, dim),
                                  strict=True):
        data = panels.node_data
        weight = data["wj"] * (data["x"] if dim == 3 else 1.0)
        f = _solve(A, data["nx"], data["nz"], weight, null, normal_moment)
        fx, fz = f[0::2], f[1::2]
        D = (2.0 * math.pi if dim == 3 else 2.0) * float(np.dot(weight, fz))
        out.append(BemSolution(D, len(weight), panels.count, density, 0.0, fx, fz))
    share = (time.perf_counter() - start) / len(out)
    return [dataclasses.replace(level, seconds=share) for level in out]


def _solve(A, nx, nz, weight, null: str, moment: float) -> np.ndarray:
    n = len(weight)
    normal = np.empty(2 * n)
    normal[0::2], normal[1::2] = nx, nz
    measure = np.repeat(weight, 2) * normal  # f -> int f.n dS (N = 3 over 2 pi)
    rhs = np.zeros(2 * n)
    rhs[1::2] = 1.0
    if null == "deflation":  # A f + n (m.f - moment) = e_z: the n-part of f is the moment
        rhs = rhs + moment * normal
        A = A + np.outer(normal, measure)
    elif null == "constraint":
        A = np.block([[A, normal[:, None]], [measure[None, :], np.zeros((1, 1))]])
        rhs = np.append(rhs, moment)
    else:
        raise ValueError(f"`null` must be 'constraint' or 'deflation'; got {null!r}.")
    r, c = _equilibrate(A)
    A *= r[:, None]  # A is this function's own (the bordered or the shifted copy)
    A *= c[None, :]
    y = np.linalg.solve(A, r * rhs)
    return (c * y)[: 2 * n]


def _equilibrate(A):
    r, c = np.ones(A.shape[0]), np.ones(A.shape[1])
    magnitude = np.abs(A)
    scaled = np.empty_like(magnitude)  # one buffer for every sweep's products
    for _ in range(_EQUILIBRATION_SWEEPS):  # max_j |A_ij| r_i c_j = r_i max_j (|A_ij| c_j)
        r /= np.sqrt(np.maximum(r * np.multiply(magnitude, c[None, :], out=scaled).max(axis=1),
                                1e-300))
        c /= np.sqrt(np.maximum(c * np.multiply(magnitude, r[:, None], out=scaled).max(axis=0),
                                1e-300))
    return r, c

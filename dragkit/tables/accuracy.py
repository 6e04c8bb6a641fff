"""How accurate the table interpolant is: a coarse/fine estimate plus the FEM errors.

Interpolation error. The cubic spline's error on a smooth function scales as
(spacing)^4. A spline through every other node (spacing 2 Delta) misses
the skipped nodes by d_k; the spline through all nodes then errs by about
d_k / 16 in the intervals next to node k. Two such coarse splines, through
the even and through the odd nodes (both keep the two end nodes), give d_k
at every interior node: one alone can pass near a node by chance. The
estimate of interval i is max(d over nodes i-1 .. i+2) / 8: the neighbours
cover the intervals where d_k changes sign, and the factor 2 over 1/16 is a
safety margin. In the
three intervals at each end the not-a-knot end condition dominates and the
1/16 rule fails (measured: the true error was up to 5.6x the rule's estimate
there, e.g. the last intervals of Jeffrey-Onishi's cylinder at 31 points), so
there the estimate is the coarse miss itself, without the 1/16. Measured on
the exact sphere (Brenner) and cylinder (Jeffrey-Onishi) drags, 13-51 points
over five h ranges within 1e-5 <= h/R <= 10 (80 grids): the estimate is at
least 1.6x the true error in every interval, and its maximum over a table is
2-100x the true maximum (the sparser the grid, the more pessimistic).
The same is done across xi when there are >= MIN_COLUMNS columns (a coarse
cubic then has >= 4 nodes); with fewer, the xi direction is not estimated.

FEM error. The spline is linear in the node values; node errors e_k
(relative, = error_estimate/D, in log D) reach the interpolant amplified by
at most the spline's Lebesgue constant (< 2 for cubic splines on these
grids), so the term is 2 x the largest e_k of the 4 x 4 nodes around a point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline

__all__ = ["InterpolationError", "MIN_COLUMNS", "interpolation_error"]

MIN_NODES = 7  # a direction is estimated when it has this many nodes (coarse spline: 4)
MIN_COLUMNS = MIN_NODES
LEBESGUE = 2.0  # bound on the amplification of node errors by the cubic spline
SAFETY = 2.0  # on the coarse/fine estimate d/16
END_INTERVALS = 3  # intervals at each end where the end condition dominates (no 1/16 there)


@dataclass(frozen=True)
class InterpolationError:
    """Per-interval error estimates of the interpolant (relative, i.e. in log D)."""

    u: np.ndarray  # log h nodes
    xi: np.ndarray
    along_h: np.ndarray  # (n_h - 1, n_xi): interpolation error estimate per h interval
    along_xi: np.ndarray | None  # (n_h, n_xi - 1), or None when not estimated
    node: np.ndarray  # (n_h, n_xi) relative FEM error estimates of the nodes

    @property
    def xi_estimated(self) -> bool:
        return self.along_xi is not None or self.xi.size == 1

    def at(self, u, xi) -> np.ndarray:
        """Relative error estimate of the interpolant at (u = log h, xi) inside the grid."""
        i = np.clip(np.searchsorted(self.u, u) - 1, 0, self.u.size - 2)
        j = np.clip(np.searchsorted(self.xi, xi) - 1, 0, max(self.xi.size - 2, 0))
        j1 = np.minimum(j + 1, self.xi.size - 1)
        total = np.maximum(self.along_h[i, j], self.along_h[i, j1])
        if self.along_xi is not None:
            total = total + np.maximum(self.along_xi[i, j], self.along_xi[i + 1, j])
        return total + LEBESGUE * self._node_term(i, j)

    def _node_term(self, i, j):
        rows = np.clip(i[:, None] + np.arange(-1, 3), 0, self.u.size - 1)
        cols = np.clip(j[:, None] + np.arange(-1, 3), 0, self.xi.size - 1)
        return self.node[rows[:, :, None], cols[:, None, :]].max(axis=(1, 2))

    def summary(self) -> dict:
        return {"max_interpolation_error_h": float(self.along_h.max()),
                "max_interpolation_error_xi": (None if self.along_xi is None
                                               else float(self.along_xi.max())),
                "xi_estimated": self.xi_estimated,
                "max_node_error": float(self.node.max())}


def interpolation_error(u, xi, logD, node_error) -> InterpolationError:
    """Coarse/fine estimates along h (per column) and along xi (per row) of log D."""
    along_h = np.stack([_along(u, logD[:, j]) for j in range(xi.size)], axis=1)
    along_xi = None
    if xi.size >= MIN_COLUMNS:
        along_xi = np.stack([_along(xi, logD[i, :]) for i in range(u.size)], axis=0)
    return InterpolationError(u=u, xi=xi, along_h=along_h, along_xi=along_xi,
                              node=np.asarray(node_error, float))


def _along(x, y) -> np.ndarray:
    """Per-interval estimates for the spline of y(x); NaN when there are too few nodes."""
    n = x.size
    if n < 2:
        return np.zeros(0)
    if n < MIN_NODES:
        return np.full(n - 1, np.nan)  # not estimated
    miss = np.zeros(n)
    for start in (0, 1):  # two staggered coarse splines: every interior node is skipped once
        keep = np.unique(np.concatenate(([0], np.arange(start, n, 2), [n - 1])))
        coarse = make_interp_spline(x[keep], y[keep], k=3)
        miss = np.maximum(miss, np.abs(coarse(x) - y))  # 0 at the kept nodes
    padded = np.pad(miss, (1, 2))
    window = np.stack([padded[k:k + n - 1] for k in range(4)]).max(axis=0)  # nodes i-1 .. i+2
    estimate = SAFETY * window / 16.0
    ends = min(END_INTERVALS, n - 1)
    estimate[:ends], estimate[-ends:] = window[:ends], window[-ends:]  # see the docstring
    return estimate

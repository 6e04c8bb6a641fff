"""Gauss-Legendre panels on the meridian curve, graded towards the gap and the joints.

The panel length wanted at a point P of the curve is

    l(P) = min(L_MAX scale, min_f GRADING (lambda_f + SLOPE |P - F_f|)) / density,

over the foci F_f of :func:`dragkit.bem.curve.focus_points` (the lowest
point with lambda = x_h, the lubrication radius; joints and singular axes
with small lambda: a geometric mesh there). Each piece gets
ceil(int dl / l) panels, equidistributed in that integral, so ``density``
scales the panel count of the whole curve (the refinement ladder).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .curve import focus_points, pieces_of

__all__ = ["NODES", "Grading", "Panels", "build_panels", "gauss_rule", "merge_panels"]

NODES = 12  # Gauss-Legendre nodes per panel
L_MAX = 0.25  # largest panel, in units of the body scale (at density 1)
GRADING = 0.5  # the panel near a focus, in units of its lambda (at density 1)
SLOPE = 0.5  # growth of the panel length with the distance from a focus
_FINE = 64  # initial samples of each piece for the integral of 1/l
_SPLIT = 0.05  # a sample interval holds at most this fraction of a panel
_PASSES = 60  # refinement passes of the samples (a guard: a few suffice)


@functools.lru_cache(maxsize=16)
def gauss_rule(n: int):
    """Gauss-Legendre nodes and weights on [-1, 1] (numpy's), read-only and cached: numpy
    forms them by an eigenvalue problem and Newton steps, ~1 ms a call."""
    nodes, weights = np.polynomial.legendre.leggauss(n)
    nodes.flags.writeable = weights.flags.writeable = False
    return nodes, weights


@dataclass(frozen=True)
class Panels:
    """Panels k: piece ``piece[k]``, parameter interval [u_a[k], u_b[k]]; nodes per panel."""

    curve: tuple
    piece: np.ndarray
    u_a: np.ndarray
    u_b: np.ndarray
    h: float
    nodes: int = NODES
    level: np.ndarray | None = None  # merged levels (:func:`merge_panels`): each panel's

    @property
    def count(self) -> int:
        return len(self.piece)

    def evaluate(self, panel: np.ndarray, sigma: np.ndarray):
        """x, z - h (the height above the lowest point's plane z = h), dx/dsigma, dz/dsigma.

        Heights are kept relative to z = h so that differences of nearby points keep their
        digits at any h (absolute heights ~ 1e4 lost 1e-12 in them); add ``h`` for z.
        """
        panel = np.asarray(panel)
        half = 0.5 * (self.u_b[panel] - self.u_a[panel])
        u = self.u_a[panel] + half * (sigma + 1.0)
        pieces = self.piece[panel]
        counts = np.bincount(pieces.ravel(), minlength=len(self.curve))
        if np.count_nonzero(counts) == 1:  # one piece: no gather and scatter
            x, z, dx, dz = self.curve[int(np.flatnonzero(counts)[0])].evaluate(u)
            return x, z, dx * half, dz * half
        out = [np.empty_like(u) for _ in range(4)]
        for k, piece in enumerate(self.curve):
            if counts[k]:
                mine = pieces == k
                for o, v in zip(out, piece.evaluate(u[mine]), strict=True):
                    o[mine] = v
        x, z, dx, dz = out
        return x, z, dx * half, dz * half

    @cached_property
    def rule(self):
        return gauss_rule(self.nodes)

    @cached_property
    def node_data(self) -> dict:
        """Nodes of every panel (panel-major): x, z - h, the Jacobian |dP/dsigma|, w J, normals."""
        sigma, weight = self.rule
        panel = np.repeat(np.arange(self.count), self.nodes)
        s = np.tile(sigma, self.count)
        x, z, dx, dz = self.evaluate(panel, s)
        jac = np.hypot(dx, dz)
        return dict(x=x, z=z, jac=jac, wj=np.tile(weight, self.count) * jac,
                    nx=dz / jac, nz=-dx / jac, panel=panel, sigma=s)

    @cached_property
    def lengths(self) -> np.ndarray:
        return self.node_data["wj"].reshape(self.count, self.nodes).sum(axis=1)

    @cached_property
    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        x, z, _, _ = self.evaluate(np.arange(self.count), np.zeros(self.count))
        return x, z


def merge_panels(levels) -> Panels:
    """Several panel sets of one curve and gap as one, each panel tagged with its set's
    index (``level``): their quadrature is then formed in one pass (only pairs of a target
    and a panel of the same set are near, :func:`dragkit.bem.quadrature.near_pairs`)."""
    first = levels[0]
    return Panels(first.curve, np.concatenate([p.piece for p in levels]),
                  np.concatenate([p.u_a for p in levels]),
                  np.concatenate([p.u_b for p in levels]), first.h, first.nodes,
                  np.concatenate([np.full(p.count, k) for k, p in enumerate(levels)]))


def build_panels(body, h: float, density: float, nodes: int | None = None,
                 rtol: float | None = None) -> Panels:
    """The graded panels of ``body`` at gap h for a given ``density`` (module docstring);
    ``rtol`` coarsens the grading at joints (:func:`dragkit.bem.curve.joint_scale`)."""
    return Grading(body, h, rtol).panels(density, nodes)


class Grading:
    """The wanted panel length l(P) of ``body`` at gap h (module docstring; ``rtol`` sets
    the joints' length), and the panels of any density that it grades.

    Each piece's breakpoints are equal shares of int |dP| / l(P) du times the density, that
    integral taken by the trapezoidal rule on samples refined until no interval holds more
    than _SPLIT of a panel. The rate |dP| / l(P) does not depend on the density and an
    interval that a density splits every larger one splits too, so the samples of one
    density are those a larger one refines further: they are kept, piece by piece, and a
    ladder's next level (:func:`dragkit.bem.drag.bem_drag_record`) refines them instead
    of sampling the curve anew. Its panels are those of a fresh start, bit for bit."""

    def __init__(self, body, h: float, rtol: float | None = None):
        self.curve = pieces_of(body)
        self.h = h
        self._foci = focus_points(body, h, rtol)
        self._cap = L_MAX * body.scale
        self._samples = [None] * len(self.curve)  # per piece: (density, u, unit rate at u)

    def panels(self, density: float, nodes: int | None = None) -> Panels:
        """The panels of ``density`` (NODES Gauss nodes each unless ``nodes``)."""
        pieces, starts, stops = [], [], []
        for k in range(len(self.curve)):
            u = self._breakpoints(k, density)
            pieces.append(np.full(len(u) - 1, k))
            starts.append(u[:-1])
            stops.append(u[1:])
        return Panels(self.curve, np.concatenate(pieces), np.concatenate(starts),
                      np.concatenate(stops), self.h, NODES if nodes is None else nodes)

    def _breakpoints(self, k: int, density: float) -> np.ndarray:
        """Breakpoints of piece k: equal shares of int |dP| / l(P) du times ``density``."""
        piece = self.curve[k]
        kept = self._samples[k]
        if kept is not None and kept[0] <= density:
            _, u, unit = kept
        else:
            u = np.linspace(piece.u0, piece.u1, _FINE + 1)
            unit = self._unit_rate(piece, u)
        for _ in range(_PASSES):
            rate = unit * density
            share = 0.5 * (rate[1:] + rate[:-1]) * np.diff(u)
            coarse = share > _SPLIT
            if not np.any(coarse):
                break
            middle = 0.5 * (u[1:] + u[:-1])[coarse]
            joined = np.concatenate([u, middle])
            order = np.argsort(joined, kind="stable")
            u = joined[order]
            unit = np.concatenate([unit, self._unit_rate(piece, middle)])[order]
        self._samples[k] = (density, u, unit)
        total = np.concatenate([[0.0], np.cumsum(share)])
        count = max(1, math.ceil(total[-1] - 1e-9))
        breaks = np.interp(np.linspace(0.0, total[-1], count + 1), total, u)
        breaks[0], breaks[-1] = piece.u0, piece.u1
        return breaks

    def _unit_rate(self, piece, u: np.ndarray) -> np.ndarray:
        """|dP/du| / l(P) at u: panels per unit of u at density 1."""
        x, z, dx, dz = piece.evaluate(u)
        return np.hypot(dx, dz) / _wanted_length(x, z, self._foci, self._cap)


def _wanted_length(x, z, foci, cap):
    best = np.full_like(x, cap)
    for fx, fz, lam in foci:
        best = np.minimum(best, GRADING * (lam + SLOPE * np.hypot(x - fx, z - fz)))
    return best

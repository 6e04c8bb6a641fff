"""The parametric spline through a profile's points, and its outline piece (numpy, scipy).

Through points P_0 ... P_(n-1) (P_0 = the bottom point on the axis, P_(n-1)
the top point on the axis) with chord-length parameters t_i, the outline is
(x(t), z(t)), 0 <= t <= T, each component a cubic spline:

    C^2:  x'' = 0 and z' = 0 at both ends (scipy CubicSpline, clamped/natural)

These end conditions make the mirror image (-x(t), z(t)) continue the curve
C^2 across the axis: x is odd and z even about each end, i.e. the body is
smooth (not pointed) on the axis. Where the C^2 spline overshoots (it dips
below the wall, crosses the axis or itself, typically near a flat bottom),
the data "do not allow" it and the modified Akima spline of the mirrored
points is used instead: C^1, even about the axis, and exactly flat where the
data are flat.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

# scipy.interpolate and scipy.spatial are imported where a profile is built: at module level
# they cost ~0.5 s of every CLI start-up (measured with python -X importtime), profile or not

__all__ = ["SplineCurve", "SplineShape", "polyline_distance"]

DENSE = 16  # dense samples per data interval (distances, curvature, checks)
_NEWTON_STEPS = 5  # nearest-point iterations (quadratic convergence from the dense guess)


class SplineShape:
    """The spline (x(t), z(t)) through the points, with dense samples for searches.

    Parameters
    ----------
    x, z : ndarray
        The points, validated (:func:`dragkit.geometry.profile.check_points`).
    smoothness : {"C2", "C1"}
        "C2": the clamped cubic spline; "C1": the modified Akima spline of the
        mirrored points (see the module docstring).
    """

    def __init__(self, x: np.ndarray, z: np.ndarray, smoothness: str = "C2"):
        from scipy.interpolate import Akima1DInterpolator, CubicSpline
        from scipy.spatial import cKDTree

        self.smoothness = smoothness
        chords = np.hypot(np.diff(x), np.diff(z))
        self.knots = np.concatenate([[0.0], np.cumsum(chords)])
        self.T = float(self.knots[-1])
        if smoothness == "C2":
            self.x = CubicSpline(self.knots, x, bc_type=((2, 0.0), (2, 0.0)))
            self.z = CubicSpline(self.knots, z, bc_type=((1, 0.0), (1, 0.0)))
        else:
            t, xm, zm = _mirrored(self.knots, x, z)
            self.x = Akima1DInterpolator(t, xm, method="makima")
            self.z = Akima1DInterpolator(t, zm, method="makima")
        self.dx, self.dz = self.x.derivative(), self.z.derivative()
        self.ddx, self.ddz = self.dx.derivative(), self.dz.derivative()
        fine = np.linspace(0.0, 1.0, DENSE + 1)[:-1]
        starts, widths = self.knots[:-1], np.diff(self.knots)
        self.t_dense = np.concatenate([(starts[:, None] + widths[:, None] * fine).ravel(),
                                       [self.T]])
        self.dense = np.vstack([self.x(self.t_dense), self.z(self.t_dense)])
        self.tree = cKDTree(self.dense.T)

    def point(self, t):
        return self.x(t), self.z(t)

    def curvature_radius(self, t):
        """|P'|^3 / |P' x P''| (inf where the curve is straight)."""
        dx, dz, ddx, ddz = self.dx(t), self.dz(t), self.ddx(t), self.ddz(t)
        cross = np.abs(dx * ddz - dz * ddx)
        with np.errstate(divide="ignore"):
            return np.where(cross > 0, np.hypot(dx, dz) ** 3 / np.maximum(cross, 1e-300),
                            np.inf)

    def nearest(self, x, z, t_lo: float = 0.0, t_hi: float | None = None) -> np.ndarray:
        """Parameters of the curve points nearest (x, z): dense-sample guess, then Newton."""
        t_hi = self.T if t_hi is None else t_hi
        x, z = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(z, dtype=float))
        shape = x.shape
        x, z = x.ravel(), z.ravel()
        _, index = self.tree.query(np.stack([x, z], axis=-1))
        t = np.clip(self.t_dense[index], t_lo, t_hi)
        for _ in range(_NEWTON_STEPS):
            ex, ez = self.x(t) - x, self.z(t) - z
            dx, dz = self.dx(t), self.dz(t)
            f = ex * dx + ez * dz
            df = dx * dx + dz * dz + ex * self.ddx(t) + ez * self.ddz(t)
            step = np.where(df > 0, f / np.where(df > 0, df, 1.0), 0.0)
            t = np.clip(t - step, t_lo, t_hi)
        return t.reshape(shape)

    def lower_end(self) -> float:
        """The parameter where x(t) first stops increasing: the end of the lower surface."""
        falling = np.flatnonzero(self.dx(self.t_dense) <= 0)
        return float(self.t_dense[falling[0]]) if falling.size else self.T

    def invert_x(self, x, t_lo: float, t_hi: float) -> np.ndarray:
        """t in [t_lo, t_hi] with x(t) = x, where x(t) increases (the lower surface)."""
        x = np.asarray(x, dtype=float)
        grid = self.t_dense[(self.t_dense >= t_lo) & (self.t_dense <= t_hi)]
        t = np.interp(x, self.x(grid), grid)
        for _ in range(_NEWTON_STEPS + 1):
            slope = self.dx(t)
            t = np.clip(t - (self.x(t) - x) / np.where(slope > 0, slope, np.inf), t_lo, t_hi)
        return t


def _mirrored(t: np.ndarray, x: np.ndarray, z: np.ndarray, m: int = 3):
    """The points continued by m mirror images (-x, z) beyond both ends (even about the axis)."""
    m = min(m, len(t) - 1)
    left, right = slice(m, 0, -1), slice(-2, -2 - m, -1)
    tm = np.concatenate([-t[left], t, 2 * t[-1] - t[right]])
    xm = np.concatenate([-x[left], x, -x[right]])
    zm = np.concatenate([z[left], z, z[right]])
    return tm, xm, zm


def polyline_distance(points: np.ndarray, vertices: np.ndarray, tree) -> np.ndarray:
    """Distance from points (n, 2) to the polyline through ``vertices`` (2, m)."""
    _, index = tree.query(points)
    best = np.full(len(points), np.inf)
    for k in (index - 1, index):
        k = np.clip(k, 0, vertices.shape[1] - 2)
        a, b = vertices[:, k].T, vertices[:, k + 1].T
        ab = b - a
        s = np.clip(np.sum((points - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1),
                                                                 1e-300), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(points - a - s[:, None] * ab).T))
    return best


@dataclass(frozen=True, eq=False)
class SplineCurve:
    """The outline piece t0 <= t <= t1 of a :class:`SplineShape`, lifted by z0.

    Points are put on it exactly: ``project`` moves a point to the nearest
    curve point (Newton's method from the nearest dense sample), ``midpoint``
    takes the parameter halfway between two curve points.
    """

    shape: SplineShape
    t0: float
    t1: float
    z0: float = 0.0
    lowest: float = 0.0  # the shape's parameter at the body's lowest point (a dimple's, or 0)

    def lifted(self, h: float) -> SplineCurve:
        return replace(self, z0=self.z0 + h)

    def point(self, t):
        x, z = self.shape.point(t)
        return x, z + self.z0

    def parameter(self, x, z):
        return self.shape.nearest(x, np.asarray(z) - self.z0, self.t0, self.t1)

    def project(self, x: np.ndarray, z: np.ndarray):
        return self.point(self.parameter(x, z))

    def midpoint(self, a: np.ndarray, b: np.ndarray):
        return self.point(0.5 * (self.parameter(a[0], a[1]) + self.parameter(b[0], b[1])))

    def distance(self, x: float, z: float) -> float:
        point = np.array([[x, z - self.z0]])
        return float(polyline_distance(point, self.shape.dense, self.shape.tree)[0])

    def cut_from(self, x: float, z: float) -> SplineCurve:
        return replace(self, t0=max(self.t0, float(self.parameter(x, z))))

    def curvature_radius(self, x: float, z: float) -> float:
        _, index = self.shape.tree.query([x, z - self.z0])
        return float(self.shape.curvature_radius(self.shape.t_dense[index]))

    def lowest_parameter(self) -> float:
        """The parameter of the body's lowest point if this piece holds it, else t0."""
        return self.lowest if self.t0 < self.lowest < self.t1 else self.t0

    def guide_points(self, first_step: float, around: float | None = None) -> np.ndarray:
        """Points (2, m) for gmsh's guiding spline: from ``around`` (default t0) in steps
        growing 15 % from ``first_step`` up to a cap (1/40 of the piece, or the median data
        spacing), both ways."""
        length = self.t1 - self.t0
        cap = min(length / 40, float(np.median(np.diff(self.shape.knots))))
        first = min(max(first_step, 1e-12 * length), cap)
        start = self.t0 if around is None else around
        ts = _growing(start, self.t1, first, cap)
        if start > self.t0:
            ts = np.concatenate([_growing(start, self.t0, first, cap)[::-1], ts[1:]])
        return np.vstack(self.point(ts))


def _growing(start: float, stop: float, step: float, cap: float) -> np.ndarray:
    """start, then steps growing 15 % up to cap towards stop, and stop (either direction)."""
    sign = 1.0 if stop >= start else -1.0
    ts = [start]
    while sign * (stop - ts[-1]) > 1.5 * step:
        ts.append(ts[-1] + sign * step)
        step = min(1.15 * step, cap)
    ts.append(stop)
    return np.array(ts)

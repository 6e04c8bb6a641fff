"""The Profile body: the spline through the points of a half outline (numpy, scipy).

The points are read and validated by :mod:`.points` (the profile format is
documented there); the spline (:mod:`.spline`) through them IS the body: C^2
where the data allow, else C^1 (Akima), even about the axis, and validated
again (it must not dip below the wall, cross the axis or itself).

Usually the bottom point on the axis is the lowest point. When points of the
lower surface lie below it (a dimple, as the full model's interfaces show near
contact), the body's lowest point is the spline's minimum there, at x = x_0 > 0:
the body is shifted so that this minimum is at z = 0, the gap h is measured
there, and psi(0) > 0. Its near-contact law is that of a ring (N = 3) or of two
ridges (N = 2) at x_0, psi ~ gamma (x - x_0)^2, which traps the fluid inside:
D_lub ~ c_N x_0^k (3 pi / 8) gamma^(-1/2) h^(-5/2)
(:func:`dragkit.lubrication.ring_drag`).
:meth:`Profile.sampling_error` estimates how far its drag is from that of the
shape the points were taken from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import InputError
from .body import Body
from .points import AXIS_TOL, MIN_POINTS, check_no_crossing, check_points, read_profile
from .spline import SplineCurve, SplineShape, polyline_distance

__all__ = ["Profile", "fit_spline"]

_LOWER_SLOPE = 2.0  # the gap block may extend to where psi' reaches this
QUADRATIC_SHARE = 0.5  # psi is taken as quadratic near the axis if c2 x^2 carries this share
SAMPLING_SAFETY = 2.0  # multiplies the half-spline estimate of the sampling error
_SENSITIVITY = 3.0  # D_lub ~ int r^k g^-3: a relative change of g changes D 3x as much
SMALL_FEATURE = 0.5  # curvature radii below this share of the scale spread to their neighbours


def fit_spline(x: np.ndarray, z: np.ndarray, floor: float | None = 0.0) -> SplineShape:
    """The C^2 spline if it keeps the profile valid, else the C^1 (Akima) one; or refuse.

    ``floor``: the spline may not dip below it (None: no such check, for a dimple,
    whose lowest point is the spline's own minimum).
    """
    first = None
    for smoothness in ("C2", "C1"):
        shape = SplineShape(x, z, smoothness)
        try:
            _check_spline(shape, floor)
            return shape
        except InputError as problem:
            first = first or problem
    raise InputError(f"{first} (also with the C1 spline); add points where the outline "
                     "bends sharply, or smooth the data.")


def _check_spline(shape: SplineShape, floor: float | None) -> None:
    xs, zs = shape.dense
    knot = np.searchsorted(shape.knots, shape.t_dense[1:-1], side="right") - 1
    size = max(np.ptp(xs), np.ptp(zs))
    low = np.zeros(zs.size - 2, bool) if floor is None else zs[1:-1] < floor
    bad = np.flatnonzero(low | (xs[1:-1] <= AXIS_TOL * size))
    if bad.size:
        k = int(knot[bad[0]])
        where = "below the wall" if low[bad[0]] else "across the axis"
        raise InputError(f"the spline through the points runs {where} between points {k} and "
                         f"{k + 1}: where no point lies below the bottom point, the lowest "
                         "point must be the first point, on the axis")
    check_no_crossing(xs, zs, what="spline pieces")


@dataclass(frozen=True)
class Profile(Body):
    """The body whose half outline is the spline through the points (x, z).

    >>> t = np.linspace(-np.pi / 2, np.pi / 2, 33)
    >>> body = Profile(x=tuple(np.cos(t)), z=tuple(1 + np.sin(t)), name="circle")
    >>> round(body.half_width, 6), round(body.height, 6), round(body.local_law[1], 3)
    (1.0, 2.0, 0.5)
    """

    x: tuple = ()
    z: tuple = ()
    name: str = ""
    kind: str = field(init=False, default="profile")

    def __post_init__(self):
        x, z, turn = check_points(self.x, self.z)
        x, z = np.maximum(x, 0.0), z.copy()
        x[0] = x[-1] = 0.0  # on the axis exactly (checked to 1e-12)
        tol = AXIS_TOL * max(np.ptp(x), np.ptp(z))
        if z[1:turn + 1].min() < z[0] - tol:
            # a dimple: the lowest point is the spline's minimum, shifted to z = 0; a shift
            # commutes with the spline, so the curve fitted again from these points is the
            # same (and already shifted points are left alone: the same bits)
            low = _spline_minimum(fit_spline(x, z, floor=None))[1]
            if abs(low) > tol:
                z -= low
        elif abs(z[0]) <= tol:
            z[0] = 0.0  # at the origin exactly
        else:
            z -= z[0]
        object.__setattr__(self, "x", tuple(float(v) for v in x))
        object.__setattr__(self, "z", tuple(float(v) for v in z))
        _ = self.shape  # fit (and validate) now: a bad profile fails at construction

    @classmethod
    def from_file(cls, path: str | Path) -> Profile:
        x, z = read_profile(path)
        try:
            return cls(x=tuple(x), z=tuple(z), name=Path(path).stem)
        except InputError as problem:
            raise InputError(f"{path}: {problem}") from None

    @cached_property
    def shape(self) -> SplineShape:
        return fit_spline(np.array(self.x), np.array(self.z), floor=None if self._dimple else 0.0)

    @cached_property
    def _dimple(self) -> bool:
        """True if the bottom point is not the lowest (psi(0) > 0, set by __post_init__)."""
        return self.z[0] > 0.0

    @cached_property
    def _lowest(self) -> tuple[float, float]:
        """(t, x) of the lowest point: (0, 0) on the axis, else the spline's minimum."""
        if not self._dimple:
            return 0.0, 0.0
        t = _spline_minimum(self.shape)[0]
        return t, float(self.shape.x(t))

    @property
    def lowest_x(self) -> float:
        return self._lowest[1]

    @cached_property
    def _t_lower(self) -> float:
        """The parameter where the lower surface ends (x(t) stops increasing)."""
        return self.shape.lower_end()

    def _t(self, x):
        return self.shape.invert_x(np.minimum(x, self.lower_width), 0.0, self._t_lower)

    def profile(self, x):
        return self.shape.z(self._t(x))

    def slope(self, x):
        t = self._t(x)
        return self.shape.dz(t) / np.maximum(self.shape.dx(t), 1e-300)

    @cached_property
    def outline(self):
        return (SplineCurve(self.shape, 0.0, self.shape.T, lowest=self._lowest[0]),)

    @cached_property
    def half_width(self) -> float:
        return float(self.shape.dense[0].max())

    @property
    def height(self) -> float:
        return float(self.z[-1])

    @cached_property
    def lower_width(self) -> float:
        return float(self.shape.x(self._t_lower))

    @cached_property
    def lower_extent(self) -> float:
        x = np.linspace(0.0, self.lower_width, 2001)[1:-1]
        steep = np.flatnonzero(self.slope(x) >= _LOWER_SLOPE)
        return float(x[steep[0]] if steep.size else x[-1])

    @cached_property
    def local_law(self) -> tuple[float, float]:
        """(alpha, gamma) of psi ~ gamma x^(1+alpha) near the axis, for the closed forms.

        The spline is even and smooth, psi = c2 x^2 + c3 x^3 + ... on its first
        interval. Where c2 x_1^2 carries most of psi(x_1) (x_1 the first point off
        the axis), alpha = 1 and gamma = c2; otherwise (data like gamma x^3) alpha
        and gamma come from the first two points off the axis, the law they were
        sampled from. A flat start (z_1 = 0) has no power law: (inf, 0). A dimple has
        the law of its ring at x_0 = ``lowest_x``, psi ~ gamma (x - x_0)^2: (1, gamma).
        """
        if self.contact_radius > 0:
            return (float("inf"), 0.0)
        if self._dimple:
            t, shape = self._lowest[0], self.shape
            return (1.0, float(shape.ddz(t) / (2.0 * shape.dx(t) ** 2)))
        shape, (x1, x2), (z1, z2) = self.shape, self.x[1:3], self.z[1:3]
        c2 = float(shape.ddz(0.0) / (2.0 * shape.dx(0.0) ** 2))
        if c2 * x1 * x1 >= QUADRATIC_SHARE * z1:
            return (1.0, c2)
        exponent = np.log(z2 / z1) / np.log(x2 / x1)
        return (float(exponent - 1.0), float(z1 / x1**exponent))

    @cached_property
    def contact_radius(self) -> float:
        """The x of the last point of a flat start (z = 0 from the axis), else 0."""
        flat = np.flatnonzero(np.asarray(self.z[1:]) > 0.0)
        return float(self.x[flat[0]]) if flat.size and flat[0] > 0 else 0.0

    def feature_size(self, x: float, z: float) -> float:
        """The curvature radius of the nearest outline point, but at most r_q + |p - q| for
        every outline point q of a small curvature radius r_q (1-Lipschitz in p, as a
        local feature size is).

        Without the bound a feature much smaller than its neighbours (measured: a node-scale
        kink of radius 3e-3 at x = 1e-4 on a mode shape of the N = 3 ball) made the size
        field a thin wedge of small cells around the normal through it, which the body's
        edges (gmsh integrates the size along the curve) did not see: a sliver between a
        0.02 body edge and the finely cut axis inverted its curved cell.
        """
        size = self.local_feature_size(x, z, 0.0)
        for radius, tree in self._small_features:
            size = min(size, radius + float(tree.query([x, z])[0]))
        return size

    @cached_property
    def _small_features(self) -> tuple:
        """(smallest radius, cKDTree of the points) per octave of curvature radius below
        SMALL_FEATURE x scale, over the spline's dense samples."""
        from scipy.spatial import cKDTree

        shape = self.shape
        radius = shape.curvature_radius(shape.t_dense)
        small = np.flatnonzero(radius < SMALL_FEATURE * self.scale)
        octave = np.floor(np.log2(radius[small])).astype(int)
        return tuple((float(radius[small[octave == k]].min()),
                      cKDTree(shape.dense[:, small[octave == k]].T))
                     for k in np.unique(octave))

    def column_scale(self, x: np.ndarray, x_h: float, h: float) -> np.ndarray:
        """max(|x - x_0|, x_h), capped by 2 g/|g'|: dense columns where the gap opens fast."""
        g, dg = h + self.profile(x), np.abs(self.slope(x))
        with np.errstate(divide="ignore"):
            return np.minimum(np.maximum(np.abs(x - self.lowest_x), x_h),
                              np.where(dg > 0, 2.0 * g / dg, np.inf))

    def sampling_error(self, h: float, dim: int) -> float:
        """Estimated |D(spline) - D(sampled shape)| / D, from the spline of every other point.

        The half spline's deviation delta from this spline, times SAMPLING_SAFETY /
        (2^2 - 1), estimates this spline's own deviation from the sampled shape: the
        spline's curvature (and so psi near the axis, psi ~ gamma x^2) converges at
        order 2 in the spacing, its values at order 4. D responds to a gap change like
        the Reynolds integral, 3 int r^k |delta|/g^4 / int r^k / g^3 (k = N - 1), plus
        delta / scale elsewhere (the far field).
        """
        x, lower, upper = self._half_spline_deviation
        g = h + self.profile(x)
        weight = x ** (dim - 1) / g**3
        lubrication = _SENSITIVITY * np.trapezoid(weight * lower / g, x) / np.trapezoid(weight, x)
        return float(SAMPLING_SAFETY * (lubrication + upper / self.scale) / 3.0)

    @cached_property
    def _half_spline_deviation(self):
        """x grid of the lower surface, |psi_half - psi| on it, max distance elsewhere."""
        keep = np.unique(np.concatenate([np.arange(0, len(self.x), 2), [len(self.x) - 1]]))
        if keep.size < MIN_POINTS:
            return np.linspace(0, self.lower_width, 3), np.full(3, np.inf), np.inf
        half = SplineShape(np.array(self.x)[keep], np.array(self.z)[keep], self.shape.smoothness)
        x = np.concatenate([[0.0], np.geomspace(1e-6 * self.lower_width, self.lower_extent, 400)])
        if self._dimple:  # graded about the lowest point too
            x = np.unique(np.clip(np.concatenate([x, self.lowest_x - x, self.lowest_x + x]),
                                  0.0, self.lower_extent))
        t_half = half.invert_x(np.minimum(x, half.x(half.lower_end())), 0.0, half.lower_end())
        lower = np.abs(half.z(t_half) - self.profile(x))
        upper = polyline_distance(self.shape.dense.T, half.dense, half.tree).max()
        return x, lower, float(upper)

    def summary(self) -> dict:
        return {"name": self.name or "points", "points": len(self.x)}

    def label(self) -> str:
        dimple = f", lowest point at x = {self.lowest_x:.4g}" if self._dimple else ""
        spline = f"{self.shape.smoothness} spline{dimple}"
        return f"{self.name or 'points'} ({len(self.x)} points, {spline})"

    def params(self) -> dict:
        return {"kind": "profile", "name": self.name, "x": list(self.x), "z": list(self.z)}


def _spline_minimum(shape: SplineShape) -> tuple[float, float]:
    """(t, z) of the spline's lowest point on the lower surface: dense samples, then Brent."""
    from scipy.optimize import minimize_scalar

    t_end = shape.lower_end()
    inside = shape.t_dense <= t_end
    k = int(np.argmin(shape.dense[1][inside]))
    lo, hi = shape.t_dense[max(k - 1, 0)], shape.t_dense[min(k + 1, int(inside.sum()) - 1)]
    if hi <= lo:
        return float(lo), float(shape.z(lo))
    best = minimize_scalar(lambda t: float(shape.z(t)), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-14 * shape.T})
    t = float(best.x) if best.fun <= shape.dense[1][k] else float(shape.t_dense[k])
    return t, float(shape.z(t))

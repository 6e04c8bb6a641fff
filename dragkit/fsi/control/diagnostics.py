"""Diagnostics of a full-model state: the gap, the centre of mass, the bottom shape (§4.2).

All functions take the interface in the current configuration as P2 nodes (2, 2k+1),
v0, m0, v1, ..., vk, from the bottom point on the axis to the top point on the axis.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

SHAPE_WINDOW = 0.3  # the §4.2 fit uses the interface nodes with |x| <= SHAPE_WINDOW * R ...
# ... or, if it reaches further, the region near the wall: where the lower surface is less than
# NEAR_RISE R above its lowest point (0.045 R: exactly 0.3 R on the undeformed ball, x^2/(2R);
# on a flattened one it takes in the rim of the flat, where the low-viscosity minima lie)
NEAR_RISE = 0.045
SHAPE_BOUNDS = (1.0, 40.0)  # the exponent a is searched in this interval
CURVE_SAMPLES = 8  # points per interface edge in the profile files (the P2 curve, not its nodes)
WAVE_POINTS = 5  # bottom_wave: each vertex against the quadratic through its WAVE_POINTS
# ... whose residual at the middle of an alternating +-eps pattern is 48/35 eps (equal spacing:
# the normal equations of the 5-point quadratic): the measure is divided by it
WAVE_GAIN = 48.0 / 35.0


def gap(interface: np.ndarray) -> float:
    """h: the lowest height of the P2 interface curve above the wall z = 0.

    Each edge is the quadratic through (vertex, midpoint, vertex); its minimum is at a
    vertex or at the stationary point of z(t) inside the edge.
    """
    z0, zm, z1 = interface[1, 0:-2:2], interface[1, 1::2], interface[1, 2::2]
    # z(t) = z0 (1-t)(1-2t) + 4 zm t(1-t) + z1 t(2t-1)
    a = 2 * z0 - 4 * zm + 2 * z1
    b = -3 * z0 + 4 * zm - z1
    lowest = min(float(interface[1, 0::2].min()), float(interface[1].min()))
    inside = (a > 0) & (-b > 0) & (-b < 2 * a)
    if np.any(inside):
        t = -b[inside] / (2 * a[inside])
        z = z0[inside] + b[inside] * t + a[inside] * t * t
        lowest = min(lowest, float(z.min()))
    return lowest


def lowest_point(interface: np.ndarray) -> tuple[float, float]:
    """(h, x): the gap (:func:`gap`) and the distance from the axis of the vertex where the
    lower surface is lowest (the P2 curve's minimum lies within an edge of it)."""
    vertices = interface[:, 0::2]
    k = int(np.argmin(vertices[1]))
    return gap(interface), float(vertices[0, k])


def near_wall(interface: np.ndarray, radius: float) -> np.ndarray:
    """The mask of the lower surface's nodes near the wall: |x| <= SHAPE_WINDOW R, or less
    than NEAR_RISE R above the lowest point (whichever reaches further)."""
    x, z = interface
    lower = np.arange(x.size) <= int(np.argmax(x))
    low = lower & (z - z[lower].min() <= NEAR_RISE * radius)
    reach = max(SHAPE_WINDOW * radius, float(x[low].max()))
    return lower & (x <= reach)


def shape_fit(interface: np.ndarray, radius: float) -> tuple[float, float]:
    """(a, d1) of the §4.2 fit z = d1 + d2 |x|^a with d2 = 1/(2R), least squares in z.

    Fitted on the interface nodes of the lower surface near the wall (:func:`near_wall`:
    |x| <= SHAPE_WINDOW R as in the paper, further where the ball has flattened, rim
    included; in the scene's units, as the paper's fit is: d2 = 2.5 for R = 0.2). For the
    undeformed ball this gives a = 2.00 (R = 0.2; the circle is not exactly a parabola);
    flattening raises a.
    """
    x, z = interface
    mask = near_wall(interface, radius)
    x, z = x[mask], z[mask]
    d2 = 1.0 / (2.0 * radius)

    def misfit(a):
        d1 = float(np.mean(z - d2 * x**a))
        return float(np.sum((z - d1 - d2 * x**a) ** 2))

    # the misfit has a sharp minimum and a plateau (a -> infinity): grid first, then refine
    grid = np.geomspace(*SHAPE_BOUNDS, 121)
    k = int(np.argmin([misfit(a) for a in grid]))
    bracket = (grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)])
    best = minimize_scalar(misfit, bounds=bracket, method="bounded", options={"xatol": 1e-10})
    a = float(best.x)
    return a, float(np.mean(z - d2 * x**a))


def bottom_wave(interface: np.ndarray, radius: float) -> float:
    """The bottom's node-to-node roughness near the wall (length, the scene's units): the
    amplitude of a wave alternating from vertex to vertex.

    The RMS over the vertices of the lower surface near the wall (:func:`near_wall`, rim
    included) of each vertex minus the least-squares quadratic in x through it and its
    WAVE_POINTS - 1 neighbours, over WAVE_GAIN: what no smooth bottom has (a smooth curve
    leaves the quadratic's truncation, ~ the node spacing cubed; an alternating wave of
    amplitude eps gives eps). A geometry iteration left
    at 1 % of the local gap put such a wave on the paper's ball (0.3 % of h_min;
    dragkit.fsi.control.driver.GEOMETRY_TOL). Accepts a :func:`profile` as well. nan with
    fewer than 2 WAVE_POINTS vertices there (a coarse ball mesh).
    """
    xz = np.asarray(interface, dtype=float)
    mask = near_wall(xz, radius)[0::2]
    x, z = xz[0, 0::2][mask], xz[1, 0::2][mask]
    if x.size < 2 * WAVE_POINTS:
        return float("nan")
    half = WAVE_POINTS // 2
    residuals = []
    for k in range(half, x.size - half):
        window = slice(k - half, k + half + 1)
        offset = x[window] - x[k]
        coefficients = np.polyfit(offset, z[window], 2)
        residuals.append(z[k] - coefficients[-1])
    return float(np.sqrt(np.mean(np.square(residuals)))) / WAVE_GAIN


def curve_points(interface: np.ndarray, per_edge: int = CURVE_SAMPLES) -> np.ndarray:
    """The P2 interface curve at ``per_edge`` equal parameter steps per edge: (2, per_edge k + 1).

    Each edge is the quadratic through (vertex, midpoint, vertex) at t = 0, 1/2, 1: the
    curve the fluid mesh conforms to. A spline through the nodes alone is a different
    body (a spline through 2k + 1 points of a curve whose slope jumps at every vertex):
    at the FSI's h_min its drag differs from the curve's by ~1 % (the profile body's own
    sampling estimate); through 8 points per edge by ~0.1 % at h/R = 3e-4.
    """
    xz = np.asarray(interface, dtype=float)
    if xz.ndim != 2 or xz.shape[0] != 2 or xz.shape[1] < 3 or xz.shape[1] % 2 == 0:
        raise ValueError(f"an interface is P2 nodes (2, 2k+1) with k >= 1; got shape {xz.shape}")
    if isinstance(per_edge, bool) or not isinstance(per_edge, int) or per_edge < 2 \
            or per_edge % 2:
        raise ValueError(f"`per_edge` must be an even integer >= 2 (the nodes are kept); got "
                         f"{per_edge!r}")
    t = np.arange(per_edge) / per_edge
    weights = np.stack([(1 - t) * (1 - 2 * t), 4 * t * (1 - t), t * (2 * t - 1)])  # (3, s)
    ends, middles, starts = xz[:, 2::2], xz[:, 1::2], xz[:, 0:-1:2]
    nodes = np.stack([starts, middles, ends], axis=-1)  # (2, k, 3)
    points = np.einsum("dkj,js->dks", nodes, weights).reshape(2, -1)
    return np.hstack([points, xz[:, -1:]])


def profile(interface: np.ndarray) -> np.ndarray:
    """The interface as a ``profile`` body: (x, z - z_axis), from (0, 0) to the top point.

    The bottom point on the axis goes to the origin (the ``profile`` format of
    ``dragkit drag --body profile``); a dimpled bottom then has points below z = 0.
    """
    xz = np.array(interface, dtype=float)
    xz[1] -= xz[1, 0]
    xz[0, [0, -1]] = 0.0
    return xz


def centre_of_mass(mass, reference_z: np.ndarray, z_dofs: np.ndarray, u: np.ndarray,
                   v: np.ndarray) -> tuple[float, float]:
    """(z_c, w_c): centre-of-mass height and vertical velocity from the consistent mass.

    e_z^T M f = int rho f_z for any P2 field f (the shape functions sum to one), so with
    e_z the indicator of the z dofs, z_c = e_z^T M (Z + u) / m and w_c = e_z^T M v / m.
    """
    e = np.zeros(mass.shape[0])
    e[z_dofs] = 1.0
    weights = mass @ e
    total = float(weights @ e)
    position = np.zeros(mass.shape[0])
    position[z_dofs] = reference_z
    return (float(weights @ (position + u[: mass.shape[0]])) / total,
            float(weights @ v[: mass.shape[0]]) / total)

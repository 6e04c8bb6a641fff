"""The points of a profile: the CSV reader and the validator (numpy only).

The profile format (shared with the full model, which writes the interface
at h_min in it):

    # any number of comment lines starting with '#'
    x,z
    0,0                    <- the bottom point, on the axis (usually the lowest point)
    0.0998,0.0050
    ...                    <- the outline in order, x >= 0
    0,2.0                  <- the top point, on the axis

A CSV file with the header ``x,z`` (other columns are ignored), the points in
order from the bottom point on the axis to the top point on the axis, in the
body's own length unit; the body is placed with its lowest point at height h.
That lowest point is usually the bottom point; when points of the lower surface
lie below it (a dimple: the lowest point is off the axis, a ring in N = 3), the
body's lowest point is the spline's minimum there (:mod:`.profile`). N = 3: the
meridian of an axisymmetric body; N = 2: the right half of a body
mirror-symmetric about x = 0.

The validator refuses, naming the offending point (numbered from 0, the
first data row): too few points, a non-finite value, x < 0, a first or last
point off the axis, a top point not above the bottom point, coinciding
neighbours, a point below the bottom point that is not on the lower surface,
a lower surface that is not a graph z = psi(x) (x must increase from the axis
until the outline turns upwards at the body's side), and a self-intersecting
outline.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..fileio import read_limited

__all__ = ["AXIS_TOL", "MAX_POINTS", "MIN_POINTS", "check_no_crossing", "check_points",
           "read_profile"]

MIN_POINTS = 4  # a cubic spline with its two end conditions needs at least four points
MAX_POINTS = 100_000  # memory and time grow with the points: 3e5 took 1.6 GB, 80 s
_MAX_BYTES = 64 * 2**20  # a file larger than this holds more than MAX_POINTS points of ~40 B
AXIS_TOL = 1e-12  # |x| below this (relative to the body size) counts as on the axis
# the profile's extent: coordinates whose squares (the spline's arc lengths) are normal
# doubles; the drag solver's own size limits (dragkit.limits.check_size) are narrower
SCALE_RANGE = (1e-150, 1e150)
_TURN_SLOPE = 1.0  # the lower surface must turn back only where it rises at least this steeply


def read_profile(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read the points (x, z) of a profile CSV (format in the module docstring).

    Raises InputError naming the file and the problem (no header x,z; a cell that is
    not a number, with its line).
    """
    path = Path(path)
    try:
        raw = read_limited(path, _MAX_BYTES, f"profile of at most {MAX_POINTS} points")
        lines = raw.decode("utf-8").removeprefix("\ufeff").splitlines()
    except OSError as problem:
        raise InputError(f"cannot read the profile {path}: {problem.strerror}.") from None
    except UnicodeDecodeError as problem:
        raise InputError(f"{path}: not UTF-8 text ({problem.reason} at byte {problem.start}); "
                         "a profile is a CSV with a header x,z and one point per line.") from None
    numbered = [(k + 1, line) for k, line in enumerate(lines)
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise InputError(f"{path}: no data; expected a header `x,z` and one point per line.")
    rows = list(csv.reader([line for _, line in numbered]))
    header = [cell.strip().lower() for cell in rows[0]]
    missing = [name for name in ("x", "z") if name not in header]
    if missing:
        raise InputError(f"{path}: the header must name the columns x and z; got "
                         f"{','.join(rows[0])!r} (missing {', '.join(missing)}).")
    columns = [header.index("x"), header.index("z")]
    values = np.empty((len(rows) - 1, 2))
    for k, ((number, _), row) in enumerate(zip(numbered[1:], rows[1:])):
        try:
            values[k] = [float(row[c]) for c in columns]
        except (ValueError, IndexError):
            raise InputError(f"{path}, line {number}: expected two numbers x,z; got "
                             f"{','.join(row)!r}.") from None
    return values[:, 0], values[:, 1]


def _where(k: int, x: np.ndarray, z: np.ndarray) -> str:
    return f"point {k} (x={x[k]:.6g}, z={z[k]:.6g})"


def check_points(x, z) -> tuple[np.ndarray, np.ndarray, int]:
    """Validate a profile's points; return them as arrays and the index of the turn.

    The turn is the last point of the lower surface (where x stops increasing).
    """
    x, z = np.asarray(x, dtype=float).ravel(), np.asarray(z, dtype=float).ravel()
    if x.size != z.size:
        raise InputError(f"a profile needs as many x as z; got {x.size} and {z.size}.")
    if x.size < MIN_POINTS:
        raise InputError(f"a profile needs at least {MIN_POINTS} points (lowest point, the "
                         f"outline, the top point); got {x.size}.")
    if x.size > MAX_POINTS:
        raise InputError(f"a profile takes at most {MAX_POINTS} points; got {x.size}: resample "
                         "it (the meshes have a few hundred nodes on a body; 3e5 points took "
                         "1.6 GB and 80 s to prepare).")
    bad = np.flatnonzero(~(np.isfinite(x) & np.isfinite(z)))
    if bad.size:
        raise InputError(f"{_where(bad[0], x, z)} is not finite; every x and z must be a number.")
    size = max(np.ptp(x), np.ptp(z))
    if not SCALE_RANGE[0] <= size <= SCALE_RANGE[1]:
        raise InputError(f"the profile spans {size:.3g} (its larger extent in x or z); a "
                         f"profile must span {SCALE_RANGE[0]:g} ... {SCALE_RANGE[1]:g} in its "
                         "units, so that the spline's squared lengths stay finite doubles: "
                         "give the points in a unit that brings its size nearer 1.")
    tol = AXIS_TOL * size
    _check_ends(x, z, tol)
    negative = np.flatnonzero(x < -tol)
    if negative.size:
        raise InputError(f"{_where(negative[0], x, z)} has x < 0; give the half outline x >= 0.")
    short = np.flatnonzero(np.hypot(np.diff(x), np.diff(z)) <= tol)
    if short.size:
        raise InputError(f"points {short[0]} and {short[0] + 1} coincide; remove one.")
    on_axis = np.flatnonzero(np.abs(x[1:-1]) <= tol)
    if on_axis.size:
        raise InputError(f"{_where(on_axis[0] + 1, x, z)} lies on the axis; only the first and "
                         "the last point may (the points must run in order along the outline).")
    turn = _lower_surface_end(x, z)
    below = np.flatnonzero(z[turn + 1:] < z[0] - tol)
    if below.size:
        raise InputError(f"{_where(turn + 1 + below[0], x, z)} lies below the bottom point but "
                         "not on the lower surface: the lowest point must be on the lower "
                         "surface (the graph z = psi(x) from the axis to the body's side).")
    check_no_crossing(x, z)
    return x, z, turn


def _check_ends(x, z, tol: float) -> None:
    if abs(x[0]) > tol:
        raise InputError(f"the first point must be the bottom point, on the axis (x = 0); got "
                         f"{_where(0, x, z)}. Start the outline on the axis, below the body.")
    if abs(x[-1]) > tol or z[-1] <= z[0] + tol:
        raise InputError(f"the last point must be the top point, on the axis (x = 0) above the "
                         f"first point; got {_where(x.size - 1, x, z)}.")


def _lower_surface_end(x: np.ndarray, z: np.ndarray) -> int:
    """Index of the last point of the lower surface; refuse a lower surface that is no graph."""
    back = np.flatnonzero(np.diff(x) <= 0)
    turn = int(back[0]) if back.size else x.size - 1
    if turn < 1:
        raise InputError(f"the profile is not single-valued near the wall: {_where(1, x, z)} "
                         "does not move away from the axis.")
    rise, run = z[turn] - z[turn - 1], x[turn] - x[turn - 1]
    if rise < _TURN_SLOPE * run:
        raise InputError(
            f"the profile is not single-valued near the wall: the outline turns back towards "
            f"the axis at {_where(turn + 1, x, z)}, after {_where(turn, x, z)} where it still "
            f"rises at slope {rise / run:.3g} < {_TURN_SLOPE:g}. The lower surface must be a "
            "graph z = psi(x) from the axis to the body's side; are the points in order?")
    return turn


def check_no_crossing(x: np.ndarray, z: np.ndarray, what: str = "segments") -> None:
    """Refuse a polyline whose non-adjacent segments cross.

    Only pairs whose x ranges overlap are tested (a sweep over the segments sorted by
    their left ends), so a simple outline costs O(n log n).
    """
    p = np.stack([x, z], axis=1)
    a, b = p[:-1], p[1:]
    n = len(a)
    low, high = np.minimum(a[:, 0], b[:, 0]), np.maximum(a[:, 0], b[:, 0])
    order = np.argsort(low, kind="stable")
    ends = np.searchsorted(low[order], high[order], side="right")  # overlap in x: [k+1, end)
    counts = np.maximum(ends - np.arange(n) - 1, 0)
    first = np.repeat(np.arange(n), counts)
    offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    i, j = order[first], order[first + 1 + offsets]
    i, j = np.minimum(i, j), np.maximum(i, j)
    keep = (j > i + 1) & ~((i == 0) & (j == n - 1))  # the two ends both touch the axis
    i, j = i[keep], j[keep]
    hits = np.flatnonzero(_segments_cross(a[i], b[i], a[j], b[j]))
    if hits.size:
        k, m = sorted((int(i[hits[0]]), int(j[hits[0]])))
        raise InputError(f"the profile intersects itself: {what} {k}-{k + 1} and "
                         f"{m}-{m + 1} cross (near x={x[k]:.6g}, z={z[k]:.6g}).")


def _segments_cross(a, b, c, d) -> np.ndarray:
    def orient(p, q, r):
        return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1])
                       - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))
    return ((orient(a, b, c) * orient(a, b, d) < 0) & (orient(c, d, a) * orient(c, d, b) < 0))

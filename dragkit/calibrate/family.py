"""The deformation families G_xi of the calibration and their drag tables (issue 14.2).

Two families of ``profile`` bodies (paper §2.2.2), both labelled by the reduced
model's xi (:class:`~dragkit.calibrate.modal.Reduction` converts from the ball's
xi_b, the decrease of the bottom point's distance to the centre of mass):

``mode``
    The ball's surface displaced by xi_b times its lowest bottom-moving mode (the
    linear mode shape, :meth:`BallMode.profile`); lowest point on the axis, up to the
    discretisation (a dimple where the mode's nodes say so).
``snapshots``
    The full model's own interfaces at chosen times, each labelled by its measured
    xi_b = R - (z_c - h) (z_c the centre-of-mass height, h the gap, at that time).

Their drags D(h, xi) are computed by the drag-table machinery
(:func:`dragkit.tables.build_table`: resumable, every point to rtol) as a
``list`` family over the (h, xi) range that the full model visits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .modal import Reduction

__all__ = ["Snapshot", "energy_bound", "h_grid", "mode_family", "snapshot_family",
           "write_profiles", "write_spec", "xi_grid"]

Members = tuple  # ((xi, Profile), ...) in increasing xi: the bodies of a `list` family
_XI_DIGITS = 10  # significant digits of the xi labels (a list family matches to 1e-12)
SNAPSHOT_SPACING = 0.02  # snapshots closer in xi than this share of the range are twins
TWIN_FLOOR = 1e-9  # ... and always when closer than this times R (xi_b = R - (z_c - h) rounding)


@dataclass(frozen=True)
class Snapshot:
    """One interface of a full-model run: (x, z) profile points and its measured xi_b."""

    mu: float
    t: float
    xi_b: float
    x: np.ndarray
    z: np.ndarray


def energy_bound(reduction: Reduction, speed: float) -> float:
    """|xi| <= |v0| sqrt((M + m)/k): the spring's share of the initial energy (paper (EE))."""
    return abs(speed) * math.sqrt((reduction.M + reduction.m) / reduction.k)


def xi_grid(low: float, high: float, n: int) -> list[float]:
    """n values from low to high including 0 when the range brackets it (rounded labels)."""
    if not (low <= high and n >= 1):
        raise InputError(f"the xi range needs low <= high and n >= 1; got [{low!r}, {high!r}], "
                         f"n = {n!r}.")
    values = np.linspace(low, high, n)
    if low < 0.0 < high:
        values[np.argmin(np.abs(values))] = 0.0
    return sorted({float(f"{v:.{_XI_DIGITS}g}") for v in values})


def h_grid(low: float, high: float, n: int) -> list[float]:
    """n log-spaced gaps from low to high (12 significant digits, as table specs round)."""
    if not (0.0 < low < high and n >= 2):
        raise InputError(f"the h range needs 0 < low < high and n >= 2; got [{low!r}, "
                         f"{high!r}], n = {n!r}.")
    return [float(f"{v:.12g}") for v in np.geomspace(low, high, n)]


def mode_family(reduction: Reduction, xi: list[float]) -> Members:
    """The mode-shape family as (xi, Profile) members: xi the reduced model's, xi_b = xi/scale."""
    from ..geometry import Profile

    members = []
    for value in xi:
        x, z = reduction.mode.profile(value / reduction.xi_per_xi_b)
        members.append((value, _profile(Profile, x, z, f"mode_xi{value:.6g}")))
    return tuple(sorted(members, key=lambda member: member[0]))


def snapshot_family(reduction: Reduction, snapshots: list[Snapshot],
                    spacing: float = SNAPSHOT_SPACING) -> tuple[Members, list[str]]:
    """The full model's interfaces as (xi, Profile) members, labelled by xi = scale * xi_b.

    Snapshots are taken in order of xi; one whose xi lies within ``spacing`` times the
    visited xi range of the last one kept is dropped (before the impact every interface
    is the undeformed circle to ~1e-9: a spline in xi through such twins would be
    ill-conditioned), and so is one that is no valid profile body. An interface whose
    lowest point has left the axis (a dimple) is a valid body, its gap measured at that
    lowest point. Returns (members, notes on the dropped).
    Raises InputError when no snapshot is left.
    """
    from ..geometry import Profile

    labelled = sorted(((reduction.xi_per_xi_b * s.xi_b, s) for s in snapshots),
                      key=lambda pair: pair[0])
    width = (labelled[-1][0] - labelled[0][0]) if labelled else 0.0
    floor = TWIN_FLOOR * reduction.mode.radius * reduction.xi_per_xi_b  # rounding of xi_b
    members, notes = [], []
    for value, snap in labelled:
        name = f"fsi_mu{snap.mu:g}_t{snap.t:g}"
        if members and value - members[-1][0] <= max(spacing * width, floor):
            continue
        try:
            body = _profile(Profile, snap.x, snap.z, name)
        except InputError as problem:
            notes.append(f"snapshot dropped: {problem}")
            continue
        members.append((float(f"{value:.{_XI_DIGITS}g}"), body))
    if not members:
        raise InputError("no interface snapshots: the full-model runs wrote no usable profiles "
                         f"({len(snapshots)} given; give [run] frames in the FSI scene, or let "
                         "the runs reach h_min).")
    return tuple(members), notes


def _profile(cls, x, z, name):
    try:
        return cls(x=tuple(np.asarray(x, float)), z=tuple(np.asarray(z, float)), name=name)
    except InputError as problem:
        raise InputError(f"shape {name} is not a valid profile body: {problem}") from None


def write_spec(path: Path, name: str, dim: int, members: Members, h: list[float],
               rtol: float) -> Path:
    """The table spec of a ``list`` family as TOML, its profiles as CSVs beside it (in NAME/).

    ``dragkit table PATH`` computes the same table (the same store keys): the spec file
    is the reproducible record of what the calibration asked for.
    """
    from ..fileio import write_text

    folder = path.parent / name
    files = write_profiles(folder, members)
    lines = [f'name = "{name}"', f"dim = {dim}", f"rtol = {rtol!r}",
             'description = "dragkit calibrate: profile bodies of the ball\'s deformation"',
             "[family]", 'kind = "list"']
    for (value, _), file in zip(members, files):
        lines += ["[[family.bodies]]", f"xi = {value!r}", 'kind = "profile"',
                  f'file = "{file.relative_to(path.parent).as_posix()}"']
    lines += ["[grid]", "h = [" + ", ".join(repr(v) for v in h) + "]"]
    write_text(path, "\n".join(lines) + "\n")
    return path


def write_profiles(folder: Path, members: Members) -> list[Path]:
    """Each member's body as a profile CSV (the format `dragkit drag` reads), in order."""
    from ..fileio import write_text

    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for _, body in members:
        lines = ["x,z"] + [f"{a!r},{b!r}" for a, b in zip(body.x, body.z)]
        path = folder / f"{body.name}.csv"
        write_text(path, "\n".join(lines) + "\n")
        paths.append(path)
    return paths

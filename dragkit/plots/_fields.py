"""Reading a full-model run's files for its figures: series, frame index, VTU fields.

Plotting only: everything here reads what :mod:`dragkit.fsi.io.output` wrote (the
series CSV, ``frames.json`` and the VTU files, through meshio) and draws the
meridian half mirrored about the axis, as the paper's pictures show the whole ball.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..fileio import read_csv_table, read_sealed_json

# the 4 linear triangles of a 6-node triangle (vertices 0 1 2, midpoints 01 12 20)
_SPLIT = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])


@dataclass(frozen=True)
class Field:
    """One VTU file mirrored about the axis: a matplotlib-ready triangulation and point data."""

    x: np.ndarray
    z: np.ndarray
    triangles: np.ndarray
    data: dict[str, np.ndarray]  # point data; vectors keep their (n, 3) shape, x mirrored

    def magnitude(self, name: str) -> np.ndarray:
        return np.linalg.norm(self.data[name][:, :2], axis=1)


def read_series(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The columns of RUN/series.csv."""
    return read_csv_table(Path(run_dir) / "series.csv")[0]


def read_frames(run_dir: str | Path) -> list[dict]:
    """The frame index RUN/frames.json ({t, fluid, solid, interface}), sorted by t."""
    path = Path(run_dir) / "frames.json"
    if not path.is_file():
        return []
    return sorted(read_sealed_json(path, "frame index of the run"), key=lambda e: e["t"])


def read_field(path: str | Path) -> Field:
    """A P2 VTU file, split into linear triangles and mirrored (x -> -x)."""
    import meshio

    mesh = meshio.read(path)
    cells = np.vstack([block.data for block in mesh.cells if block.type == "triangle6"])
    n = len(mesh.points)
    half = cells[:, _SPLIT].reshape(-1, 3)
    triangles = np.vstack([half, half[:, ::-1] + n])
    x, z = mesh.points[:, 0], mesh.points[:, 1]
    data = {}
    for name, value in mesh.point_data.items():
        value = np.asarray(value, dtype=float)
        mirrored = value.copy()
        if mirrored.ndim == 2:
            mirrored[:, 0] *= -1.0
        data[name] = np.concatenate([value, mirrored])
    return Field(np.concatenate([x, -x]), np.concatenate([z, z]), triangles, data)


def read_interface(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The interface of a frame, mirrored into one closed curve (x, z)."""
    columns = read_csv_table(path)[0]
    x, z = columns["x"], columns["z"]
    return np.concatenate([x, -x[::-1]]), np.concatenate([z, z[::-1]])


def pick_frames(frames: list[dict], series: dict[str, np.ndarray]) -> dict[str, dict]:
    """The frames "moving down", "rebound" (nearest t_min) and "moving up" (paper Fig. 7).

    A run whose gap still falls at its end has no rebound: the middle frame is then
    called "lowest (no rebound yet)".
    """
    if not frames:
        return {}
    lowest = int(np.nanargmin(series["h"]))
    t_min = float(series["t"][lowest])
    times = np.array([f["t"] for f in frames])
    rebound = int(np.argmin(np.abs(times - t_min)))
    middle = "rebound" if lowest < len(series["h"]) - 1 else "lowest (no rebound yet)"
    chosen = {middle: frames[rebound]}
    before, after = frames[:rebound], frames[rebound + 1:]
    if before:
        chosen["moving down"] = min(before, key=lambda f: abs(f["t"] - 0.75 * t_min))
    if after:
        chosen["moving up"] = min(after, key=lambda f: abs(f["t"] - 1.25 * t_min))
    order = ["moving down", middle, "moving up"]
    return {name: chosen[name] for name in order if name in chosen}


def gap_at(series: dict[str, np.ndarray], t: float) -> float:
    """h at time t, interpolated in the series."""
    return float(np.interp(t, series["t"], series["h"]))

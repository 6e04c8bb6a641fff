"""Shared pieces of the plotting layer: tidy CSV tables and an atomic figure writer.

Plot functions only read a table written by the computing side (the CSV is the
figure's data, re-plottable without recomputing). matplotlib is imported lazily
and only through its object-oriented Agg canvas, so that importing dragkit
never pulls in a GUI backend and never touches pyplot's global state. Every
writer is atomic (a temporary file beside the target, then os.replace).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from ..fileio import atomic_path


def _write_atomically(path: str | Path, write: Callable) -> Path:
    """Call write(binary_file) on a temporary file beside ``path``, then move it into place."""
    with atomic_path(path) as temporary, open(temporary, "wb") as stream:
        write(stream)
    return Path(path)


def write_csv_table(path, columns: Mapping[str, np.ndarray], meta: Mapping[str, str]) -> Path:
    """Write equal-length columns as a CSV, headed by ``# key: value`` comment lines.

    NaN is written as ``nan`` (numpy and pandas read it back as NaN).
    """
    names = list(columns)
    lines = [f"# {key}: {value}" for key, value in meta.items()] + [",".join(names)]
    for row in zip(*(np.asarray(columns[name]).tolist() for name in names)):
        lines.append(",".join(_cell(value) for value in row))
    text = "\n".join(lines) + "\n"
    return _write_atomically(path, lambda stream: stream.write(text.encode()))


def _cell(value) -> str:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def read_csv_table(path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Read a table written by write_csv_table: (columns as float arrays, meta)."""
    meta, header, rows = {}, None, []
    for line in Path(path).read_text().splitlines():
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            meta[key.strip()] = value.strip()
        elif header is None:
            header = line.split(",")
        elif line:
            rows.append([float(cell) for cell in line.split(",")])
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    return {name: data[:, i] for i, name in enumerate(header)}, meta


def new_figure(width: float, height: float, rows: int = 1, columns: int = 1, **subplots):
    """A constrained-layout Figure on an Agg canvas, with its axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False, **subplots)


def save_png(figure, path, dpi: int = 120) -> Path:
    """Write the figure as PNG, atomically (creating the directory)."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return _write_atomically(path, lambda stream: figure.savefig(stream, format="png", dpi=dpi))

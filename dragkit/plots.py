"""Figures and the tidy tables they are drawn from: output at the edge, no physics.

Every writer is atomic: it writes a temporary file in the target directory and
moves it into place with os.replace, so a crash never leaves half a file.
Plot functions only read a table written by the computing side (the CSV is
the figure's data, re-plottable without recomputing). matplotlib is imported
lazily and only through its object-oriented Agg canvas, so that importing
dragkit never pulls in a GUI backend and never touches pyplot's global state.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from .fileio import atomic_path

__all__ = ["plot_drag_exponents", "read_csv_table", "write_csv_table"]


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


def _grid(columns: dict[str, np.ndarray], dim: int, key: str):
    """(alpha, log10 h, values[h, alpha]) of one dimension of a tidy (dim, alpha, h) table."""
    rows = columns["dim"] == dim
    alphas, hs = np.unique(columns["alpha"][rows]), np.unique(columns["h"][rows])
    values = np.full((hs.size, alphas.size), np.nan)
    i = np.searchsorted(hs, columns["h"][rows])
    j = np.searchsorted(alphas, columns["alpha"][rows])
    values[i, j] = columns[key][rows]
    return alphas, np.log10(hs), values


def plot_drag_exponents(csv_path, png_path) -> Path:
    """The paper's Fig. 5 from the table of ``dragkit figure drag-exponents``.

    Left: log10 D_lub (Reynolds approximation); right: log10 of the analytic
    estimate of Theorem 2.4 with unit constants. Top row N = 2, bottom row N = 3.
    Each row shares one colour scale and the same contour levels, so equal colours
    mean equal values; cells without a value (N = 3, alpha <= 1/3) stay blank.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    columns, meta = read_csv_table(csv_path)
    figure = Figure(figsize=(11.0, 8.0), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(2, 2, sharex=True, sharey=True)
    for row, dim in enumerate((2, 3)):
        panels = [_grid(columns, dim, key) for key in ("log10_D_lub", "log10_theory")]
        finite = np.concatenate([p[2][np.isfinite(p[2])] for p in panels])
        low, high = float(finite.min()), float(finite.max())
        levels = np.arange(math.floor(low) + 1, math.ceil(high))  # integers strictly inside
        for ax, (alphas, log_h, values), title in zip(
            axes[row], panels, ("log10 D_lub (Reynolds)", "log10 h^p (Theorem 2.4, C = 1)")
        ):
            mesh = ax.pcolormesh(alphas, log_h, values, shading="nearest", vmin=low, vmax=high,
                                 cmap="viridis")
            ax.contour(alphas, log_h, values, levels=levels, colors="white", linewidths=0.6)
            ax.set_title(f"N = {dim}: {title}")
        figure.colorbar(mesh, ax=axes[row], label="log10")
    for ax in axes[1]:
        ax.set_xlabel("alpha")
    for ax in axes[:, 0]:
        ax.set_ylabel("log10 h")
    figure.suptitle(f"Drag shape factor near contact, {meta.get('title', '')}")
    return _write_atomically(png_path, lambda stream: figure.savefig(stream, format="png",
                                                                     dpi=120))

r"""Plots of reduced-model runs: h(t) and the paper's Fig. fig:giovanni (§4.1).

Plotting only: these functions read the CSV time series that ``dragkit simulate
--out`` writes (:mod:`dragkit.ode.output`: the accepted steps, with mu, h0 and
the rebound instant in the ``# key: value`` lines) and draw; they compute
nothing. Reference curves such as the hit-and-stick limit are passed in by the
caller (:mod:`dragkit.ode.exact`). matplotlib is imported lazily, through the
Agg canvas of ``_base``; files are written atomically.

Regenerate scenes/figures/fig6-rebound.png (from the repository root)::

    python -m studies.make_figures   # simulate --out, then figure_rebound on the CSVs
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..fileio import read_csv_table
from ._base import new_figure, save_png

__all__ = ["RunSeries", "figure_rebound", "plot_runs", "read_runs"]

_DPI = 110  # ~150 KB for the 2 x 2 figure


@dataclass(frozen=True)
class RunSeries:
    """One run's file: its accepted steps t, h and the meta lines it carries."""

    t: np.ndarray
    h: np.ndarray
    mu: float
    h0: float
    t_rebound: float | None


def read_runs(paths: Sequence[str | Path]) -> list[RunSeries]:
    """Read the CSV files of :func:`dragkit.ode.output.write_runs`."""
    runs = []
    for path in paths:
        columns, meta = read_csv_table(path)
        rebound = meta.get("t_rebound", "none")
        runs.append(RunSeries(t=columns["t"], h=columns["h"], mu=float(meta["mu"]),
                              h0=float(meta["h0"]),
                              t_rebound=None if rebound == "none" else float(rebound)))
    return runs


def _window(run: RunSeries, t_lo: float, t_hi: float) -> slice:
    """The steps inside [t_lo, t_hi] and one on either side (the line reaches the edges)."""
    first = max(int(np.searchsorted(run.t, t_lo)) - 1, 0)
    return slice(first, int(np.searchsorted(run.t, t_hi, side="right")) + 1)


def _colors(n: int):
    from matplotlib import colormaps

    return colormaps["plasma"](np.linspace(0.05, 0.85, max(n, 1)))


def _zoom_window(runs: Sequence[RunSeries]) -> tuple[float, float]:
    rebounds = [r.t_rebound for r in runs if r.t_rebound is not None]
    centre = float(np.median(rebounds)) if rebounds else 0.5 * runs[0].t[-1]
    return max(0.0, centre - 0.2), centre + 0.25


def _draw(ax, runs, t_lo, t_hi, references=None, h_top=None):
    for run, color in zip(runs, _colors(len(runs))):
        keep = _window(run, t_lo, t_hi)
        ax.plot(run.t[keep], run.h[keep], color=color, lw=1.2, label=rf"$\mu$ = {run.mu:.0e}")
    for label, (times, values) in (references or {}).items():
        keep = (times >= t_lo) & (times <= t_hi)
        ax.plot(times[keep], values[keep], "k--", lw=0.9, label=label)
    ax.set_xlim(t_lo, t_hi)
    ax.set_ylim(bottom=0.0, top=h_top)
    ax.set_xlabel("$t$ (the scene's time unit)")
    ax.set_ylabel("$h$ (the scene's length unit)")
    ax.grid(alpha=0.3)


def plot_runs(files: Sequence[str | Path], path, title: str | None = None, references=None,
              zoom_top: float | None = None) -> Path:
    """h(t) of every run file (left) and a zoom near the rebound instant (right); the path."""
    runs = read_runs(files)
    fig, ((full, zoom),) = new_figure(11, 4, 1, 2)
    t_end = max(r.t[-1] for r in runs)
    _draw(full, runs, 0.0, t_end, references)
    t_lo, t_hi = _zoom_window(runs)
    top = zoom_top if zoom_top is not None else 0.1 * max(r.h0 for r in runs)
    _draw(zoom, runs, t_lo, t_hi, references, h_top=top)
    full.legend(fontsize=8)
    full.set_title(title or "h(t)")
    zoom.set_title("near the rebound")
    return save_png(fig, path, dpi=_DPI)


def figure_rebound(rigid: Sequence[str | Path], deformable: Sequence[str | Path], path,
                   references=None, zoom_top: float = 0.03) -> Path:
    """The paper's 2 x 2 figure from the run files: rigid (left), deformable (right).

    Full runs on top, close-ups near the rebound below. ``references`` maps a label to
    (t, h) arrays drawn dashed in the rigid panels (e.g. the hit-and-stick limit H(t)
    of Theorem 3.2).
    """
    rigid, deformable = read_runs(rigid), read_runs(deformable)
    fig, axes = new_figure(11, 7.5, 2, 2)
    t_end = max(r.t[-1] for r in rigid + deformable)
    t_lo, t_hi = _zoom_window(rigid + deformable)
    for column, (runs, name) in enumerate([(rigid, "rigid shell (c2 = 0)"),
                                           (deformable, "deformable shell (c2 = 20)")]):
        extra = references if column == 0 else None
        _draw(axes[0, column], runs, 0.0, t_end, extra)
        _draw(axes[1, column], runs, t_lo, t_hi, extra, h_top=zoom_top)
        axes[0, column].set_title(name)
        axes[1, column].set_title("close-up near the rebound instant")
        axes[0, column].legend(fontsize=8, loc="upper left")
    return save_png(fig, path, dpi=_DPI)

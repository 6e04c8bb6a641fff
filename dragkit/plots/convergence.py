"""Accuracy against cost: the figures of ``dragkit convergence``, from their CSV files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..fileio import read_csv_table
from ._base import new_figure, save_png


def plot_ladder(csv_path, png_path) -> Path:
    """Error against seconds (left) and against unknowns (right), with the slope N^-2.

    Left: assembly + solve per level, the cost that grows with the level (the solver is
    warmed up before level 0, so no level pays its start-up), and the meshing apart: level
    0 is meshed by gmsh, the finer levels by refinement, so adding it to the levels' cost
    would bend the line at level 0.
    """
    columns, meta = read_csv_table(csv_path)
    figure, ((left, right),) = new_figure(10.0, 4.2, 1, 2)
    error, unknowns = columns["error"], columns["unknowns"]
    solve = columns["seconds_assembly"] + columns["seconds_solve"]
    left.loglog(solve, error, "o-", label="per level: assembly + solve (warm solver)")
    left.loglog(columns["seconds_mesh"], error, "s:", color="0.45", markersize=4,
                label="meshing (level 0: gmsh; finer: refinement)")
    left.set_xlabel("wall time (s)")
    left.set_ylabel(f"relative error of D (against {meta.get('reference', '?')})")
    right.loglog(unknowns, error, "o-", label="levels")
    guide = error[0] * (unknowns / unknowns[0]) ** -2.0
    right.loglog(unknowns, guide, "k:", label="slope -2 (order 4 in the mesh size)")
    right.set_xlabel("unknowns")
    for ax, place in ((left, "lower center"), (right, "upper right")):  # away from the data
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8, loc=place)
        ax.autoscale_view()
        _decade_labels(ax.xaxis)
        _decade_labels(ax.yaxis)
    figure.suptitle(meta.get("title", ""))
    return save_png(figure, png_path) if png_path is not None else None


def _decade_labels(axis) -> None:
    """Label a log axis at powers of ten only (and at 2 and 5 when it spans under a decade).

    matplotlib labels the minor ticks of a short log axis, and on a narrow panel those
    labels run into each other ("3x10^4x10^3").
    """
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    low, high = sorted(axis.get_view_interval())
    decades = math.floor(math.log10(high)) - math.ceil(math.log10(low)) + 1
    subs = (1.0,) if decades >= 2 else (1.0, 2.0, 5.0)  # powers of ten inside the view
    axis.set_major_locator(LogLocator(base=10.0, subs=subs))
    axis.set_major_formatter(LogFormatterSciNotation(base=10.0, labelOnlyBase=False))
    axis.set_minor_formatter(NullFormatter())


def plot_rtol_study(csv_path, png_path) -> Path:
    """True error and estimate against the requested rtol (left); seconds (right)."""
    columns, meta = read_csv_table(csv_path)
    figure, ((left, right),) = new_figure(10.0, 4.2, 1, 2)
    rtol = columns["rtol"]
    left.loglog(rtol, columns["true_error"], "o-", label="true error")
    left.loglog(rtol, columns["error_estimate"], "s--", label="error estimate")
    left.loglog(rtol, rtol, "k:", label="requested rtol")
    left.set_xlabel("requested rtol")
    left.set_ylabel("relative error of D")
    right.loglog(rtol, columns["seconds"], "o-")
    right.set_xlabel("requested rtol")
    right.set_ylabel("wall time, warm process (s)")
    left.legend(fontsize=8)
    return _finish(figure, (left, right), meta, png_path, decreasing=True)


def plot_ode_ladder(csv_path, png_path) -> Path:
    """Errors of the reduced model against the requested rtol, and the seconds."""
    columns, meta = read_csv_table(csv_path)
    figure, ((left, right),) = new_figure(10.0, 4.2, 1, 2)
    def positive(values):  # the reference rung has error 0: no point on a log axis
        return np.where(values > 0, values, np.nan)

    for mu in np.unique(columns["mu"]):
        rows = columns["mu"] == mu
        rtol = columns["rtol"][rows]
        line, = left.loglog(rtol, positive(columns["h_min_error"][rows]), "o-",
                            label=f"mu={mu:g}: h_min")
        left.loglog(rtol, positive(columns["energy_residual"][rows]), "x:",
                    color=line.get_color(), label=f"mu={mu:g}: energy identity")
        right.loglog(rtol, columns["seconds"][rows], "o-", color=line.get_color(),
                     label=f"mu={mu:g}")
    ladder = np.unique(columns["rtol"])
    left.loglog(ladder, ladder, "k:", lw=0.8, label="requested rtol")
    left.set_xlabel("requested rtol")
    left.set_ylabel("relative error (against the tightest run)")
    right.set_xlabel("requested rtol")
    right.set_ylabel("wall time (s)")
    _finish(figure, (left, right), meta, None, decreasing=True)
    # one legend per panel, outside the data: the left one has two entries per viscosity
    for ax in (left, right):
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.18), ncol=2,
                  frameon=False)
    return save_png(figure, png_path)


def _finish(figure, axes, meta: dict, png_path, *, decreasing: bool = False,
            legend: int | None = None) -> Path:
    """Grids, the x axis decreasing (rtol) if asked, legends, the CSV's title; save the PNG."""
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        if decreasing:
            ax.invert_xaxis()
        if legend:
            ax.legend(fontsize=legend)
    figure.suptitle(meta.get("title", ""))
    return save_png(figure, png_path) if png_path is not None else None

"""The paper's Fig. 2 (fig:miracle): h(t) of the full model against the reduced model.

Reads the series.csv of every full-model run and the CSV (t, h) of the reduced
model at the same viscosity (written by :mod:`dragkit.fsi.io.reduced_comparison`). Left: the
whole runs, full model solid, reduced model dashed, one colour per viscosity;
right: the time near the rebound, where the gap is below a tenth of its largest
value, on a logarithmic h axis (h_min is orders of magnitude below h0). SI units,
as in the shipped scenes (s, m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fileio import read_csv_table
from ._base import new_figure, save_png

__all__ = ["plot_miracle"]

NEAR = 0.1  # the right panel: the times where h is below this fraction of its largest value


def plot_miracle(curves: list[tuple[float, Path, Path | None]], png_path: str | Path,
                 title: str = "") -> Path:
    """``curves``: (mu, full-model series.csv, reduced-model CSV or None) per viscosity."""
    from matplotlib import colormaps

    colors = colormaps["plasma"](np.linspace(0.05, 0.85, max(len(curves), 1)))
    fig, ((full, zoom),) = new_figure(11, 4.2, 1, 2)
    close, top, t_end, bottom = [], 0.0, 0.0, np.inf
    for (mu, fsi_csv, ode_csv), color in zip(curves, colors):
        fsi = read_csv_table(fsi_csv)[0]
        top = max(top, float(np.nanmax(fsi["h"])))
        near = fsi["h"] < NEAR * float(np.nanmax(fsi["h"]))
        close += list(fsi["t"][near])
        bottom = min(bottom, float(np.nanmin(fsi["h"])))
        t_end = max(t_end, float(fsi["t"][-1]))
        ode = read_csv_table(ode_csv)[0] if ode_csv is not None else None
        if ode is not None:
            bottom = min(bottom, float(np.nanmin(ode["h"])))
        for ax in (full, zoom):
            ax.plot(fsi["t"], fsi["h"], color=color, lw=1.4, label=rf"FSI $\mu$ = {mu:.0e}")
            if ode is not None:
                ax.plot(ode["t"], ode["h"], "--", color=color, lw=1.0,
                        label=rf"reduced $\mu$ = {mu:.0e}")
    if close:  # where some run is near the wall, with a margin of a tenth of that time
        lo, hi = min(close), max(close)
        margin = 0.1 * (hi - lo) if hi > lo else 0.05 * (t_end or 1.0)
        zoom.set_xlim(lo - margin, hi + margin)
    zoom.set_yscale("log")
    if top > 0 and np.isfinite(bottom) and bottom > 0:
        zoom.set_ylim(bottom / 3, NEAR * top)
    for ax in (full, zoom):
        ax.set_xlabel("$t$ (s)")
        ax.set_ylabel("$h$ (m)")
        ax.grid(alpha=0.3, which="both")
    full.set_ylim(bottom=0.0)
    full.set_xlim(0.0, t_end or None)
    full.legend(fontsize=7, ncol=2)
    full.set_title(title or "h(t): full model (solid) and reduced model (dashed)", fontsize=9)
    zoom.set_title(f"near the rebound (h < {NEAR:g} of its largest value)", fontsize=9)
    return save_png(fig, png_path)

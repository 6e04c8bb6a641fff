"""The paper's Fig. 9 (fig_exponent): the exponent a of the bottom fit against the gap h.

The bottom of the interface is fitted by y = d1 + d2 |x|^a with d2 = 1/(2R)
(paper §4.2); a = 2 is the undeformed circle, a > 2 a flattened bottom. Reads
the run's series.csv (columns h, shape_a, t); approach and rebound are drawn apart.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._base import new_figure, save_png
from ._fields import read_series

__all__ = ["plot_exponent"]


def plot_exponent(run_dir: str | Path, png_path: str | Path) -> Path:
    """Fig. 9 of a run: a(h) on a logarithmic h axis, approach and rebound branches."""
    series = read_series(run_dir)
    t, h, a = series["t"], series["h"], series["shape_a"]
    keep = np.isfinite(a) & (h > 0)
    lowest = int(np.nanargmin(h))
    fig, ((ax,),) = new_figure(6, 4.2)
    for branch, label, style in ((t <= t[lowest], "approach", "-"),
                                 (t >= t[lowest], "rebound", "--")):
        rows = keep & branch
        ax.plot(h[rows], a[rows], style, lw=1.3, label=label)
    ax.plot([h[lowest]], [a[lowest]], "ko", ms=4,
            label=f"lowest sample, $h$ = {h[lowest]:.3g} m")
    ax.axhline(2.0, color="grey", lw=0.8, ls=":", label="circle, $a = 2$")
    ax.set_xscale("log")
    ax.set_xlabel("$h$ (m)")
    ax.set_ylabel("$a$ in $y = d_1 + d_2|x|^a$, $d_2 = 1/(2R)$ (dimensionless)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return save_png(fig, png_path)

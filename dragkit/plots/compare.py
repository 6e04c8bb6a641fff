"""FEM drag against lubrication theory: the figure of ``dragkit compare``, from its CSV."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fileio import read_csv_table
from ._base import new_figure, save_png


def plot_comparison(csv_path, png_path) -> Path:
    """Left: D(h) log-log with D_lub, the local power law and the fitted low-gap slope.

    Right: the local slope d log D / d log h with its error bars, against the
    theory exponent of Theorems 2.3-2.4.
    """
    columns, meta = read_csv_table(csv_path)
    h, D = columns["h"], columns["D"]
    figure, ((left, right),) = new_figure(11.0, 4.5, 1, 2)
    left.loglog(h, D, "o", color="C0", label="FEM D(h)")
    if np.isfinite(columns["D_lub"]).any():
        left.loglog(h, columns["D_lub"], "-", color="C1", label="lubrication, body's gap")
    if np.isfinite(columns["D_lub_power_law"]).any():
        left.loglog(h, columns["D_lub_power_law"], "--", color="C2",
                    label="lubrication, local power law")
    slope = float(meta["fitted_slope"])
    fit_h = h[h <= float(meta["fit_h_max"]) * (1 + 1e-12)]
    anchor = D[0] / h[0] ** slope
    left.loglog(fit_h, anchor * fit_h**slope, ":", color="k", lw=2,
                label=f"fit: slope {slope:.4f} +- {float(meta['fitted_slope_error']):.1e}")
    left.set_xlabel("h (length unit of the body: R = 1 for the shipped bodies)")
    left.set_ylabel("D = force / (mu U) (per unit length at N = 2)")
    left.legend(fontsize=8)
    left.set_title(meta.get("title", ""))
    right.errorbar(h, columns["slope"], yerr=columns["slope_error"], fmt="o-", color="C0",
                   ms=4, capsize=2, label="FEM local slope")
    theory = float(meta["theory_exponent"])
    if meta.get("theory_kind") == "power":
        right.axhline(theory, color="C3", ls="--", label=f"theory exponent {theory:.4g}")
    right.set_xscale("log")
    right.set_xlabel("h (length unit of the body: R = 1 for the shipped bodies)")
    right.set_ylabel("d log D / d log h (dimensionless)")
    right.legend(fontsize=8)
    right.grid(alpha=0.3)
    return save_png(figure, png_path)

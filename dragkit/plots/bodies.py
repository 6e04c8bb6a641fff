"""D(h) h^p of the bodies against their exact near-contact asymptotes, from the CSV."""

from __future__ import annotations

from pathlib import Path

from ..fileio import read_csv_table
from ._base import new_figure, save_png

BODIES = ("spheroid", "flat", "profile")  # the column prefixes written by the benchmark


def plot_asymptotes(csv_path, png_path) -> Path:
    """D h^p / C (FEM, dots with error bars) and D_lub h^p / C (lines) against h.

    C h^-p is each body's exact asymptote (meta ``<body>_law``): the curves tend to 1.
    """
    columns, meta = read_csv_table(csv_path)
    h = columns["h"]
    figure, ((axis,),) = new_figure(7.0, 4.5)
    for k, name in enumerate(BODIES):
        scale = h ** columns[f"{name}_p"] / columns[f"{name}_C"]
        color = f"C{k}"
        axis.errorbar(h, columns[f"{name}_D"] * scale, yerr=columns[f"{name}_error"] * scale,
                      fmt="o", color=color, ms=4, label=f"{meta[f'{name}_label']} (FEM)")
        axis.plot(h, columns[f"{name}_D_lub"] * scale, "-", color=color, lw=1,
                  label=f"lubrication, own gap; asymptote {meta[f'{name}_law']}")
    axis.axhline(1.0, color="k", ls=":", lw=1)
    axis.set_xscale("log")
    axis.set_ylim(0.0, 2.0)
    axis.set_xlabel("h (length unit of the body: R = 1 for the shipped bodies)")
    axis.set_ylabel("D(h) h^p / C (dimensionless)")
    axis.set_title(meta.get("title", ""))
    axis.legend(fontsize=7, loc="upper left")
    return save_png(figure, png_path)

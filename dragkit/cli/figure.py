"""``dragkit figure``: reproduce the paper's figures; each writes a tidy CSV and a PNG."""

from __future__ import annotations

from pathlib import Path

import click

from .common import JSON, OUTPUT_DIR, count, echo_json

# The ranges of `figure drag-exponents` (the paper does not state its own).
_ALPHA_RANGE = (0.05, 4.0)  # shape exponents alpha, linear spacing
_LOG10_H_RANGE = (-4.0, 0.0)  # gaps h, logarithmic spacing
_GAMMA = 1.0  # prefactor of g = h + gamma r^(1+alpha)
_MAX_POINTS = 2000  # per axis: 4e6 grid cells of closed forms, a few seconds


@click.group(name="figure")
def command():
    """Reproduce figures of the paper (data in DIR/<name>.csv, image in DIR/<name>.png)."""


@command.command(name="drag-exponents",
                 short_help="Paper Fig. 5: log10 D_lub against the theory over (alpha, h).")
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              required=True, help="Directory for drag-exponents.csv and .png (created).")
@click.option("--n-alpha", type=count(2, _MAX_POINTS), default=80, show_default=True,
              help=f"Number of alpha values in [{_ALPHA_RANGE[0]:g}, {_ALPHA_RANGE[1]:g}].")
@click.option("--n-h", type=count(2, _MAX_POINTS), default=61, show_default=True,
              help=f"Number of h values in [1e{_LOG10_H_RANGE[0]:g}, 1e{_LOG10_H_RANGE[1]:g}] "
                   "(log spaced).")
@JSON
def drag_exponents(out_dir: Path, n_alpha: int, n_h: int, as_json: bool):
    """Fig. 5 (fig-drag-force-comparison): log10 D_lub and log10 h^p over (alpha, h).

    \b
    Left: the Reynolds shape factor D_lub of g = h + r^(1+alpha) (gamma = 1),
    from its closed form (equal to the quadrature of eq. (eq-reynolds-drag)).
    Right: the analytic estimate of Theorem 2.4 with unit constants:
    h^p, |log h| at alpha = 1/3 (N = 3), 1 below it. Top row N = 2,
    bottom row N = 3; N = 3, alpha <= 1/3 is blank on the left (D_lub diverges).
    """
    import numpy as np

    from .. import lubrication as lub
    from .. import plots
    from ..fileio import write_csv_table

    alphas = np.linspace(*_ALPHA_RANGE, n_alpha)
    hs = np.logspace(*_LOG10_H_RANGE, n_h)
    grid = lub.drag_exponent_grid(alphas, hs, gamma=_GAMMA)
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = {
        "title": f"g = h + gamma r^(1+alpha), gamma = {_GAMMA:g}, mu = hdot = 1",
        "log10_D_lub": "closed form of the Reynolds drag, paper eq. (eq-reynolds-drag); "
                       "nan where it diverges (N = 3, alpha <= 1/3)",
        "log10_theory": "Theorem 2.4 with C = 1: h^p, |log h| (N = 3, alpha = 1/3), 1 below",
        "source": "dragkit figure drag-exponents",
    }
    csv_path = write_csv_table(out_dir / "drag-exponents.csv", grid, meta)
    png_path = plots.plot_drag_exponents(csv_path, out_dir / "drag-exponents.png")
    summary = {"csv": str(csv_path), "png": str(png_path), "rows": int(grid["h"].size),
               "gamma": _GAMMA} | _level_offsets(grid)
    if as_json:
        echo_json([summary])
    else:
        click.echo(f"wrote {csv_path} ({summary['rows']} rows) and {png_path}")
        for dim in (2, 3):
            low, high = summary[f"offset_range_N{dim}"]
            click.echo(f"N = {dim}: log10 D_lub - log10 h^p lies in [{low:.3f}, {high:.3f}] "
                       "(a constant in h: log10 of the prefactor)")


def _level_offsets(grid: dict) -> dict:
    """Range of log10 D_lub - log10 theory per dimension, over the cells where both exist."""
    import numpy as np

    offsets = {}
    for dim in (2, 3):
        rows = grid["dim"] == dim
        difference = grid["log10_D_lub"][rows] - grid["log10_theory"][rows]
        difference = difference[np.isfinite(difference)]
        offsets[f"offset_range_N{dim}"] = [float(difference.min()), float(difference.max())]
    return offsets

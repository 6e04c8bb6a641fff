"""The restitution against the Stokes number: the full model, the reduced model, experiments.

Reads the rows of a viscosity sweep (dicts with ``stokes``, ``impact_restitution``,
``restitution`` and their ``_error``; ``reduced_restitution`` where the reduced model ran;
``dim``, whose values get a series each, N = 3 in open markers)
and draws e against St on a logarithmic axis: the impact restitution (at the gap 0.1 R,
where the bulk drag of the two legs is small) with its error bars, the restitution at the
initial gap, the reduced model's, and the correlation exp(-35/St) of Legendre et al. (2006)
through the experiments (e_dry = 1: this ball does not touch the wall, theirs do).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._base import new_figure, save_png

__all__ = ["plot_restitution"]


def plot_restitution(rows: list[dict], png_path: str | Path, correlation=None,
                     title: str = "") -> Path | None:
    """e(St) of the rows that have a Stokes number and a restitution; None if none does.

    ``correlation``: e(St) of the experiments, drawn as a curve
    (:func:`dragkit.fsi.control.regime.legendre_restitution`; the plotting layer imports no
    model code).
    """
    rows = [r for r in rows if r.get("stokes") and (r.get("impact_restitution") is not None
                                                    or r.get("restitution") is not None)]
    if not rows:
        return None
    fig, ((ax,),) = new_figure(6.4, 4.4)
    St = np.array([r["stokes"] for r in rows], dtype=float)
    dims = sorted({r.get("dim") for r in rows}, key=lambda d: (d is None, d))
    for key, label, marker, colour, once in (
            ("impact_restitution", "full model, at h = 0.1 R", "o", "C0", False),
            ("restitution", "full model, at the initial gap", "s", "C1", False),
            ("reduced_restitution", "reduced model, at the initial gap", "^", "C2", True)):
        values = np.array([np.nan if r.get(key) is None else r[key] for r in rows], float)
        errors = np.nan_to_num(np.array([r.get(f"{key}_error") or 0.0 for r in rows], float))
        series = _series_by_dim(rows, St, values, dims, once)
        for dim, mine in series:  # N = 2 filled, N = 3 open markers
            name = label if len(series) == 1 or dim is None else f"{label}, N = {dim}"
            ax.errorbar(St[mine], values[mine], yerr=errors[mine], fmt=marker, ms=5,
                        capsize=3, color=colour, mfc="none" if dim == 3 else colour,
                        label=name)
    if correlation is not None:
        grid = np.geomspace(min(St.min(), 10.0), max(St.max(), 1e4), 200)
        ax.plot(grid, correlation(grid), "k--", lw=1.0,
                label="experiments: exp(-35/St) (Legendre et al. 2006)")
    ax.set_xscale("log")
    ax.set_xlabel(r"Stokes number $St = \rho_s U (2R) / (9 \mu)$ (dimensionless)")
    ax.set_ylabel("restitution $e$ (dimensionless)")
    ax.set_ylim(0.0, 1.05)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title or "restitution against the Stokes number", fontsize=9)
    return save_png(fig, png_path)


def _series_by_dim(rows, St, values, dims, once: bool) -> list[tuple]:
    """[(dim, mask)]: one series per dimension; with ``once``, without the points that an
    earlier dimension already drew at the same (St, e). Both sweep scenes name one reduced
    scene, whose e does not depend on the full model's N: drawn once, not twice on top."""
    drawn, series = set(), []
    for dim in dims:
        mine = np.array([r.get("dim") == dim and not np.isnan(v)
                         and not (once and (s, v) in drawn)
                         for r, s, v in zip(rows, St, values)])
        if mine.any():
            drawn |= set(zip(St[mine], values[mine]))
            series.append((dim, mine))
    return series

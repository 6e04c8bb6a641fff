"""The restitution against the Stokes number: the full model, the reduced model, experiments.

Reads the rows of a viscosity sweep (dicts with ``stokes``, ``impact_restitution``,
``restitution`` and their ``_error``; ``reduced_restitution`` where the reduced model ran)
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
    for key, label, marker in (("impact_restitution", "full model, at h = 0.1 R", "o"),
                               ("restitution", "full model, at the initial gap", "s"),
                               ("reduced_restitution", "reduced model, at the initial gap",
                                "^")):
        values = np.array([np.nan if r.get(key) is None else r[key] for r in rows], float)
        if np.all(np.isnan(values)):
            continue
        errors = np.array([np.nan if r.get(f"{key}_error") is None else r[f"{key}_error"]
                           for r in rows], float)
        ax.errorbar(St, values, yerr=np.where(np.isnan(errors), 0.0, errors), fmt=marker,
                    ms=5, capsize=3, label=label)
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

r"""Plots of reduced-model runs: h(t) and the paper's Fig. fig:giovanni (§4.1).

Plotting only: these functions read RunResults (their accepted steps and dense
output) and draw; they compute nothing physical. Reference curves such as the
hit-and-stick limit are passed in by the caller (:mod:`dragkit.ode.exact`).
matplotlib is imported lazily, through the Agg canvas of ``_base``; files are
written atomically.

Regenerate scenes/figures/fig6-rebound.png (from the repository root)::

    import numpy as np
    from dragkit.ode import simulate
    from dragkit.ode.exact import hit_and_stick
    from dragkit.plots.rebound import figure_rebound
    from dragkit.scenes import load_scene
    t = np.linspace(0.0, 2.0, 2001)
    figure_rebound(simulate(load_scene("scenes/paper-rigid.toml")),
                   simulate(load_scene("scenes/paper-deformable.toml")),
                   "scenes/figures/fig6-rebound.png",
                   references={r"$H(t) = \max(0, h_0 + \dot h_0 t)$":
                               (t, hit_and_stick(t, 0.3, -0.5))})
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ._base import new_figure, save_png

__all__ = ["figure_rebound", "plot_runs"]

_SAMPLES = 1500  # dense-output samples per curve on the full interval
_DPI = 110  # ~150 KB for the 2 x 2 figure


def _curve(result, t_lo: float, t_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """h on a uniform grid of [t_lo, t_hi] merged with the accepted steps inside it."""
    steps = result.t[(result.t >= t_lo) & (result.t <= t_hi)]
    times = np.union1d(np.linspace(t_lo, min(t_hi, result.t[-1]), _SAMPLES), steps)
    return times, result.sample(times)["h"]


def _colors(n: int):
    from matplotlib import colormaps

    return colormaps["plasma"](np.linspace(0.05, 0.85, max(n, 1)))


def _zoom_window(results) -> tuple[float, float]:
    rebounds = [r.t_rebound for r in results if r.t_rebound is not None]
    centre = float(np.median(rebounds)) if rebounds else 0.5 * results[0].t[-1]
    return max(0.0, centre - 0.2), centre + 0.25


def _draw(ax, results, t_lo, t_hi, references=None, h_top=None):
    for result, color in zip(results, _colors(len(results))):
        if result.sol is None:
            continue
        times, h = _curve(result, t_lo, t_hi)
        ax.plot(times, h, color=color, lw=1.2, label=rf"$\mu$ = {result.mu:.0e}")
    for label, (times, values) in (references or {}).items():
        keep = (times >= t_lo) & (times <= t_hi)
        ax.plot(times[keep], values[keep], "k--", lw=0.9, label=label)
    ax.set_xlim(t_lo, t_hi)
    ax.set_ylim(bottom=0.0, top=h_top)
    ax.set_xlabel("$t$")
    ax.set_ylabel("$h$")
    ax.grid(alpha=0.3)


def plot_runs(results: Sequence, path, title: str | None = None, references=None,
              zoom_top: float | None = None) -> Path:
    """h(t) of every run (left) and a zoom near the rebound instant (right); returns the path."""
    fig, ((full, zoom),) = new_figure(11, 4, 1, 2)
    t_end = max(r.t[-1] for r in results)
    _draw(full, results, 0.0, t_end, references)
    t_lo, t_hi = _zoom_window(results)
    top = zoom_top if zoom_top is not None else 0.1 * max(r.problem.h0 for r in results)
    _draw(zoom, results, t_lo, t_hi, references, h_top=top)
    full.legend(fontsize=8)
    full.set_title(title or "h(t)")
    zoom.set_title("near the rebound")
    return save_png(fig, path, dpi=_DPI)


def figure_rebound(rigid: Sequence, deformable: Sequence, path, references=None,
                   zoom_top: float = 0.03) -> Path:
    """The paper's 2 x 2 figure: rigid (left), deformable (right); full (top), zoom (bottom).

    ``references`` maps a label to (t, h) arrays drawn dashed in the rigid panels
    (e.g. the hit-and-stick limit H(t) of Theorem 3.2).
    """
    fig, axes = new_figure(11, 7.5, 2, 2)
    t_end = max(r.t[-1] for r in list(rigid) + list(deformable))
    t_lo, t_hi = _zoom_window(list(rigid) + list(deformable))
    for column, (results, name) in enumerate([(rigid, "rigid shell (c2 = 0)"),
                                              (deformable, "deformable shell (c2 = 20)")]):
        extra = references if column == 0 else None
        _draw(axes[0, column], results, 0.0, t_end, extra)
        _draw(axes[1, column], results, t_lo, t_hi, extra, h_top=zoom_top)
        axes[0, column].set_title(name)
        axes[1, column].set_title("close-up near the rebound instant")
        axes[0, column].legend(fontsize=8, loc="upper left")
    return save_png(fig, path, dpi=_DPI)

"""The paper's Fig. 2 (fig:miracle) extended: per viscosity, h(t) of the three models.

Reads only the curves written by :mod:`dragkit.calibrate` (``OUT/curves/MODEL_muMU.csv``,
columns t, h): the full model (solid), the reduced models derived from its ball with the
drag table of the mode shapes (dashed) and of the full model's own interfaces
(dash-dotted), and the paper's hand-picked reduced model (dotted); one panel per
viscosity, log h. A run that reached the wall is drawn down to the panel's floor and
its end marked there.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..fileio import read_csv_table
from ._base import new_figure, save_png

__all__ = ["MODELS", "plot_three_models"]

MODELS = {"fsi": ("full model (FSI)", "-", "k"),
          "derived": ("reduced, derived (mode shapes)", "--", "tab:blue"),
          "derived-shapes": ("reduced, derived (FSI shapes)", "-.", "tab:green"),
          "paper": ("reduced, paper §4.1", ":", "tab:red")}
WALL_H = 1e-200  # a curve ending below this reached the wall (the ODE stops at h < 1e-300)
FLOOR_BELOW = 30.0  # the panel's floor: the lowest gap of the curves that did not, / this
_NAME = re.compile(r"^(?P<model>[a-z-]+)_mu(?P<mu>[-+.0-9e]+)\.csv$")


def curve_files(folder: str | Path) -> dict[float, dict[str, Path]]:
    """mu -> {model: CSV path} for the curves in ``folder``."""
    found: dict[float, dict[str, Path]] = {}
    for path in sorted(Path(folder).glob("*_mu*.csv")):
        match = _NAME.match(path.name)
        if match and match["model"] in MODELS:
            found.setdefault(float(match["mu"]), {})[match["model"]] = path
    return found


def plot_three_models(folder: str | Path, png_path: str | Path, title: str = "") -> Path:
    """One panel per viscosity (largest first): h(t) of every model found in ``folder``."""
    curves = curve_files(folder)
    if not curves:
        raise ValueError(f"no curves MODEL_muMU.csv in {folder}")
    mus = sorted(curves, reverse=True)
    fig, axes = new_figure(max(3.6 * len(mus), 5.6), 3.4, 1, len(mus))  # one panel: the legend
    for ax, mu in zip(axes[0], mus):
        ends, lows, highs, walls = [], [], [], []
        for model, (label, style, color) in MODELS.items():
            if model in curves[mu]:
                data, meta = read_csv_table(curves[mu][model])
                last = float(data["h"][-1])
                failed = meta.get("outcome") == "failed"
                reaches = failed or last < WALL_H
                note = (" (reaches the wall)" if last < WALL_H or meta.get("stop") == "wall" else
                        f" (solver gave up, h = {last:.0e})" if failed else "")
                ax.semilogy(data["t"], data["h"], style, color=color, lw=1.3, label=label + note)
                highs.append(float(data["h"].max()))
                if reaches:  # a run stopped near the wall: drawn to the floor, its end marked
                    walls.append((float(data["t"][-1]), color))
                else:
                    lows.append(float(data["h"].min()))
                    ends.append((model != "paper", float(data["t"][-1])))
        # the full model's (or the derived scene's) t_end; the paper scene's if none else
        ax.set_xlim(0.0, max(ends)[1] if ends else max(t for t, _ in walls))
        if lows:
            floor = min(lows) / FLOOR_BELOW
            ax.set_ylim(floor, 3.0 * max(highs))
            for t_wall, color in walls:
                ax.plot([t_wall], [floor], "v", color=color, ms=6, clip_on=False)
        ax.set_title(rf"$\mu$ = {mu:g}")
        ax.set_xlabel("t (s)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("h, the gap (m)")
    axes[0][0].legend(fontsize=8, loc="lower left")
    if title:
        fig.suptitle(title, fontsize=9, wrap=True)  # one panel is narrow: wrap, do not clip
    return save_png(fig, png_path)

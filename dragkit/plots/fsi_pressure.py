"""The paper's Fig. 8 (fig_pressure): the fluid pressure at rebound, and along the wall.

Left: the pressure in the fluid at the frame nearest t_min, in the region near the
wall where it is not uniform (|x| <= ZOOM R, z <= ZOOM R / 2, the meridian half
mirrored; the ball in grey, its interface in black). Right: the pressure on the wall
z = 0 against x over the same |x|, the lubrication spike that stops the ball. Axes
are in SI units, as the shipped scenes are (m, Pa).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._base import new_figure, save_png
from ._fields import gap_at, pick_frames, read_field, read_frames, read_interface, read_series

__all__ = ["plot_pressure"]

ZOOM = 0.6  # the left panel shows |x| <= ZOOM R, 0 <= z <= ZOOM R / 2


def plot_pressure(run_dir: str | Path, png_path: str | Path) -> Path | None:
    """Fig. 8 of a run; None if it wrote no frames, or has no fluid (a vacuum run)."""
    run_dir = Path(run_dir)
    series = read_series(run_dir)
    chosen = pick_frames(read_frames(run_dir), series)
    middle = [name for name in chosen if name not in ("moving down", "moving up")]
    if not middle:
        return None
    frame = chosen[middle[0]]
    if frame["fluid"] is None:
        return None
    fluid, solid = read_field(run_dir / frame["fluid"]), read_field(run_dir / frame["solid"])
    p = fluid.data["pressure"]
    fig, ((field, wall),) = new_figure(11, 3.6, 1, 2)
    image = field.tripcolor(fluid.x, fluid.z, fluid.triangles, p, shading="gouraud",
                            cmap="inferno")
    field.tripcolor(solid.x, solid.z, solid.triangles, np.zeros(solid.x.size),
                    cmap="Greys", vmin=-1.0, vmax=4.0)
    x, z = read_interface(run_dir / frame["interface"])
    field.plot(x, z, color="black", lw=0.8)
    field.plot(-x, z, color="black", lw=0.8)
    half = ZOOM * float(np.max(np.abs(x)))  # the ball's radius: its widest interface node
    field.set_xlim(-half, half)
    field.set_ylim(0.0, half / 2)
    field.set_aspect("equal")
    field.set_xlabel("$x$ (m)")
    field.set_ylabel("$z$ (m)")
    field.set_title(f"pressure near the wall, {middle[0]}: t = {frame['t']:.4g} s, "
                    f"h = {gap_at(series, frame['t']):.3g} m", fontsize=9)
    fig.colorbar(image, ax=field, label="$p$ (Pa)", shrink=0.6)
    on_wall = fluid.z <= 1e-12 * max(float(fluid.z.max()), 1.0)
    order = np.argsort(fluid.x[on_wall])
    wall.plot(fluid.x[on_wall][order], p[on_wall][order], color="C3", lw=1.2)
    wall.set_xlim(-half, half)
    wall.set_xlabel("$x$ on the wall $z = 0$ (m)")
    wall.set_ylabel("$p$ on the wall (Pa)")
    wall.grid(alpha=0.3)
    wall.set_title("pressure on the wall", fontsize=9)
    return save_png(fig, png_path)

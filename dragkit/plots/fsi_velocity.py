"""The paper's Fig. 7 (fig_velocity): velocity magnitude and interface, down, rebound, up.

Reads the run folder written by ``dragkit simulate --out`` (series.csv,
frames.json, the VTU frames); draws the fluid and the solid in one colour scale,
the interface in white, the whole ball (the meridian half mirrored). SI units, as in
the shipped scenes (m, m/s).
"""

from __future__ import annotations

from pathlib import Path

from ._base import new_figure, save_png
from ._fields import gap_at, pick_frames, read_field, read_frames, read_interface, read_series

__all__ = ["plot_velocity"]


def plot_velocity(run_dir: str | Path, png_path: str | Path) -> Path | None:
    """Fig. 7 of a run: |v| at the frames moving down, at rebound, moving up; None if no frames."""
    run_dir = Path(run_dir)
    series = read_series(run_dir)
    chosen = pick_frames(read_frames(run_dir), series)
    if not chosen:
        return None
    fields = {name: [read_field(run_dir / f[kind]) for kind in ("fluid", "solid")
                     if f[kind] is not None]  # no fluid in a vacuum run
              for name, f in chosen.items()}
    top = max(part.magnitude("velocity").max() for parts in fields.values()
              for part in parts) or 1.0
    fig, axes = new_figure(4.2 * len(chosen), 4.4, 1, len(chosen))
    image = None
    for ax, (name, frame) in zip(axes[0], chosen.items()):
        for part in fields[name]:
            image = ax.tripcolor(part.x, part.z, part.triangles, part.magnitude("velocity"),
                                 shading="gouraud", cmap="viridis", vmin=0.0, vmax=top)
        x, z = read_interface(run_dir / frame["interface"])
        ax.plot(x, z, color="white", lw=1.0)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: t = {frame['t']:.4g} s, h = "
                     f"{gap_at(series, frame['t']):.3g} m", fontsize=9)
        ax.set_xlabel("$x$ (m)")
    axes[0, 0].set_ylabel("$z$ (m)")
    fig.colorbar(image, ax=axes[0].tolist(), label=r"$|\mathbf{v}|$ (m/s)", shrink=0.8)
    return save_png(fig, png_path)

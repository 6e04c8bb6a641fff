"""What the full model can do, checked before any work: its ball mesh and its run.

The ball mesh's sizes (its largest edge, the edge at the bottom point and its growth, an
upper bound on its surface edges before meshing) and the run's bounds (the integrator's
damping, the step rule's gap fraction, the geometry iteration's tolerance, t_end in
shear-wave times). Here, beside :mod:`dragkit.limits` (the drag solver's), and not in
:mod:`dragkit.meshing.ball` or :mod:`dragkit.fsi`, so that the solid, the mesher and the
scene validation share them without gmsh.
"""

from __future__ import annotations

import math

from .errors import InputError

__all__ = ["BALL_GROWTH", "BALL_SIZE_BOTTOM", "BALL_SIZE_MAX", "MAX_BALL_EDGES",
           "MAX_DAMPING", "MAX_GAP_FRACTION", "MAX_GEOMETRY_TOL", "T_END_UNITS",
           "ball_size_max", "ball_surface_edges", "check_fsi_time"]

BALL_SIZE_MAX = 1.0 / 8.0  # the full model's ball mesh: largest edge, in units of R (resolution 1)


def ball_size_max(radius: float, resolution: int) -> float:
    """The largest edge of the full model's ball mesh, R/8 2^(1 - resolution).

    A scene's ``run.surface_size`` (the edge at the bottom point) may not exceed it; here,
    not in :mod:`dragkit.meshing.ball`, so that scene validation stays free of gmsh.
    """
    return BALL_SIZE_MAX * 2.0 ** (1 - int(resolution)) * radius


BALL_SIZE_BOTTOM = 2e-3  # the ball's surface edge at the bottom point, in units of R (res. 1)
BALL_GROWTH = 0.1  # growth of the surface edge with the distance from the bottom point (res. 1)
# surface edges of a ball mesh: the finest shipped scene has 799 (predicted 1 076); a bottom
# edge of 1e-7 growing at 1e-9 asked for ~6e6 and took 7.6 GB before gmsh gave up
MAX_BALL_EDGES = 20_000


def ball_surface_edges(radius: float, resolution: int, size_bottom: float | None = None,
                       growth: float | None = None) -> float:
    """An upper bound on the surface edges of the full model's ball mesh (before meshing).

    The edge at arc length s from the bottom point is min(s0 + g d, s_max), d the chord,
    d >= 2 s / pi on the half circle: so at most the integral of ds / min(s0 + 2 g s / pi,
    s_max) over the half circumference pi R (within a factor 1.5 of the meshes).
    """
    factor = 2.0 ** (1 - int(resolution))
    s0 = BALL_SIZE_BOTTOM * factor * radius if size_bottom is None else size_bottom
    rate = 2.0 / math.pi * (BALL_GROWTH * factor if growth is None else growth)
    s_max, length = ball_size_max(radius, resolution), math.pi * radius
    graded = min(length, max(s_max - s0, 0.0) / rate)  # where the edges reach s_max
    return math.log1p(rate * graded / s0) / rate + (length - graded) / s_max


# the full model's integrator: the high-frequency damping alpha of the damped midpoint rule
# (dragkit.solid.solid), stable for variable steps up to here (tests/test_solid_damping.py)
MAX_DAMPING = 0.25
# the largest gap fraction f of the full model's step rule |dh| <= f h (run.gap_fraction)
MAX_GAP_FRACTION = 0.5
# the largest tolerance of the full model's geometry iteration: the midpoint interface the fluid
# was meshed on may differ from the one found by this fraction of the local gap (run.geometry_tol)
MAX_GEOMETRY_TOL = 0.05
# the full model's run time t_end, in units of the ball's shear-wave time R sqrt(rho_s / G)
# (the paper's run: 42 of them; the rigid limit G = 1e8 to t = 1: ~1600): t_end = 1e-300
# underflowed dt^2 (a ZeroDivisionError), and 1e300 made every step "too small"
T_END_UNITS = (1e-6, 1e9)


def check_fsi_time(t_end: float, radius: float, rho_s: float, G: float) -> None:
    """Refuse a full-model t_end outside T_END_UNITS shear-wave times of its ball."""
    unit = radius * math.sqrt(rho_s / G)
    low, high = (bound * unit for bound in T_END_UNITS)
    if not low <= t_end <= high:
        raise InputError(
            f"`t_end` = {t_end:g} must lie in [{low:.3g}, {high:.3g}]: "
            f"{T_END_UNITS[0]:g} to {T_END_UNITS[1]:g} times the ball's shear-wave time "
            f"R sqrt(rho_s / G) = {unit:.3g}, on which its steps are taken (the paper's run "
            "lasts 42 of them).")

"""D(h) by the boundary-integral method to a requested rtol: the ladder driver.

Levels of increasing panel density (:mod:`dragkit.bem.ladder`) until the
estimate -- the ladder's tail, plus the floor of :func:`dragkit.limits.bem_floor`,
plus a profile's sampling error, plus JOINT_SHARE rtol |D| where the joints of
the outline are graded more coarsely than the finest grading for a loose rtol
(:func:`dragkit.bem.curve.joint_scale`) -- is below rtol |D|, at least MIN_LEVELS
levels, or the next level would exceed MAX_NODES (then ``converged`` is False and
the message says why). The fields returned are those of
:class:`dragkit.drag_solver.DragResult`, with the BEM's meanings: ``dofs`` counts
the unknowns of the finest level (2 per node), ``D_check`` is the previous
level's D (so ``check_gap`` is the last step of the ladder), ``levels`` is empty
(the BEM's are in ``bem_levels``: nodes, panels, D, seconds; levels solved together,
:func:`_next_levels`, share their seconds equally), ``L`` is None (no
truncated domain), ``solver`` names the dense LU and the null-vector treatment.
"""

from __future__ import annotations

import time

from ..limits import bem_floor
from .curve import JOINT_SCALE, floor_length, joint_scale, pieces_of
from .ladder import LOOSE_RTOL, PLATEAU, RATIO, first_density, ladder_estimate
from .panels import Grading
from .solve import solve_levels

__all__ = ["MAX_NODES", "MIN_LEVELS", "bem_drag_record"]

MIN_LEVELS = 3  # the contraction needs three levels
SMOOTH_KINDS = ("sphere", "spheroid")  # analytic outlines: no plateau guard (ladder.PLATEAU)
# the bodies whose ladder starts coarser at a loose rtol (ladder.first_density), where that
# was verified (benchmarks/bench_bem_power.py, the 60 table points); the others start at
# DENSITY_0 whatever the rtol (a sphere's coarser levels are not yet asymptotic)
LOOSE_START_KINDS = ("power",)
MAX_NODES = 3000  # the finest level allowed (a dense 6000^2 system: ~0.3 GB, ~10 s)
# the error allowed for the joints' coarser grading at a loose rtol, times rtol |D|: their
# error was measured below 1.5e-4 rtol |D| (curve.JOINT_SCALE_MAX), but a ladder of three
# levels does not see all of it (power bodies at rtol 1e-5: 3.2e-10 against a tail of 9e-11)
JOINT_SHARE = 1e-2


def bem_drag_record(body, h: float, dim: int, rtol: float, null: str = "constraint") -> dict:
    """The ladder for (body, h, dim, rtol); a dict of DragResult fields (no h, dim, body)."""
    start = time.perf_counter()
    floor = bem_floor(h / floor_length(body), dim)
    coarse_joints = len(pieces_of(body)) > 1 and joint_scale(rtol) > JOINT_SCALE
    joint = JOINT_SHARE * rtol if coarse_joints else 0.0
    levels, values, queue = [], [], []
    smooth = body.kind in SMOOTH_KINDS
    loose = body.kind in LOOSE_START_KINDS
    density = first_density(h / body.scale, rtol if loose else LOOSE_RTOL)
    grading = Grading(body, h, rtol)  # every level's panels: its samples refined level by level
    while True:
        if not queue:
            queue, density = _next_levels(body, h, dim, rtol, null, grading, density, levels)
        level = queue.pop(0)
        levels.append(level)
        values.append(level.D)
        if len(values) >= 2:
            estimate = ladder_estimate(values, 0.0 if smooth else PLATEAU)
            D = estimate.value
            sampling = body.sampling_error(h, dim) * abs(D)
            total = estimate.error + (floor + joint) * abs(D) + sampling
            converged = len(values) >= MIN_LEVELS and total <= rtol * abs(D)
            next_nodes = round(level.nodes * RATIO)
            if converged or next_nodes > MAX_NODES or sampling > rtol * abs(D):
                break
    message = _message(converged, total / abs(D), rtol, len(levels), sampling / abs(D),
                       next_nodes)
    return dict(
        D=D, D_check=levels[-2].D, error_estimate=total, dofs=2 * level.nodes,
        seconds=time.perf_counter() - start, converged=converged, message=message,
        D_finest=level.D, discretization_error=estimate.error, truncation_error=0.0,
        observed_order=estimate.contraction, method="bem-ladder", L=None,
        solver=f"lapack dense LU ({null})", seconds_mesh=0.0, levels=[],
        sampling_error=sampling, discretization="bem",
        bem_levels=[(lv.nodes, lv.panels, lv.D, lv.seconds) for lv in levels],
    )


def _next_levels(body, h, dim, rtol, null, grading, density, levels):
    """The next levels of the ladder, solved together (:func:`solve_levels`): up to
    MIN_LEVELS at first, then one at a time; none that :func:`bem_drag_record` would not
    reach (it stops after a level whose successor would exceed MAX_NODES, or once the
    sampling error alone exceeds rtol). Returns them and the next density."""
    start = time.perf_counter()
    count = max(MIN_LEVELS - len(levels), 1)
    previous = levels[-1].nodes if levels else None
    stop = body.sampling_error(h, dim) > rtol
    planned, densities = [], []
    while len(planned) < count:
        panels = grading.panels(density)
        nodes = panels.count * panels.nodes
        if nodes == previous:  # the same panels (counts round up): an equal D would fake
            density *= RATIO  # convergence; refine instead
            continue
        planned.append(panels)
        densities.append(density)
        density *= RATIO
        previous = nodes
        if len(levels) + len(planned) >= 2 and (round(nodes * RATIO) > MAX_NODES or stop):
            break
    return solve_levels(planned, densities, dim, null, start=start), density


def _message(converged, relative, rtol, count, sampling, next_nodes) -> str:
    if converged:
        return (f"converged (BEM): estimated relative error {relative:.1e} <= rtol {rtol:g} "
                f"with {count} levels")
    if sampling > rtol:
        return (f"not converged (BEM): the profile's sampling error alone, estimated "
                f"{sampling:.1e} relative, exceeds rtol {rtol:g}; give more points or loosen "
                "rtol")
    return (f"not converged (BEM): estimated relative error {relative:.1e} > rtol {rtol:g}; "
            f"the next level would need {next_nodes} nodes (at most {MAX_NODES}); use "
            "method=\"fem\" or loosen rtol")

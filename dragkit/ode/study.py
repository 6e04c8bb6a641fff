"""Accuracy against cost: the tolerance ladder of a scene (issue 6).

For every run (one per viscosity) the problem is solved at each rtol of the
ladder; the tightest rung is the reference. A row reports the wall time, the
work, the relative error of h_min, the error of the rebound instant and the
run's own energy-identity residual (which needs no reference).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from ..errors import InputError
from .diagnostics import RunResult
from .model import RTOL_RANGE, Problem
from .run import check_drag, solve

__all__ = ["DEFAULT_RTOLS", "tolerance_ladder"]

DEFAULT_RTOLS = (1e-4, 1e-6, 1e-8, 1e-10, 1e-12)  # the ladder; 1e-12 is the reference


def tolerance_ladder(scene, rtols: Sequence[float] = DEFAULT_RTOLS,
                     method: str | None = None) -> list[dict]:
    """Rows {mu, rtol, seconds, nfev, njev, h_min, h_min_error, t_rebound_error, ...}.

    Parameters
    ----------
    scene : Scene, Problem or sequence of Problems
        Anything :func:`dragkit.ode.simulate` accepts; its own rtol is ignored.
    rtols : sequence of float
        The ladder; the smallest value is the reference (its errors are 0).
    method : str, optional
        Override the scene's integration strategy.

    Errors are ``|h_min - h_min_ref| / h_min_ref`` and ``|t_rebound - t_rebound_ref|``
    (None when a run has no rebound instant or failed).
    """
    problems = _problems(scene)
    ladder = sorted({float(r) for r in rtols})
    if not ladder or ladder[0] < RTOL_RANGE[0] or ladder[-1] > RTOL_RANGE[1]:
        raise InputError(f"`rtols` must be non-empty values in [{RTOL_RANGE[0]:g}, "
                         f"{RTOL_RANGE[1]:g}]; got {list(rtols)!r}.")
    rows = []
    for problem in problems:
        check_drag(problem)
        changes = {} if method is None else {"method": method}
        runs = {rtol: solve(dataclasses.replace(problem, rtol=rtol, **changes), check_law=False)
                for rtol in ladder}
        reference = runs[ladder[0]]
        rows.extend(_row(runs[rtol], reference) for rtol in sorted(ladder, reverse=True))
    return rows


def _problems(scene) -> list[Problem]:
    if isinstance(scene, Problem):
        return [scene]
    problems = list(getattr(scene, "problems", scene))
    if not problems or not all(isinstance(p, Problem) for p in problems):
        raise InputError(f"`scene` must be a scene, a Problem or Problems; got {scene!r}.")
    return problems


def _row(run: RunResult, reference: RunResult) -> dict:
    def error(value, exact, relative):
        if value is None or exact is None:
            return None
        return abs(value - exact) / (abs(exact) if relative else 1.0)

    return {
        "label": run.problem.label, "mu": run.mu, "rtol": run.problem.rtol,
        "method": run.work["method"], "status": run.status, "seconds": run.seconds,
        "nfev": run.work["nfev"], "njev": run.work["njev"], "h_min": run.h_min,
        "h_min_error": error(run.h_min, reference.h_min, relative=True),
        "t_rebound": run.t_rebound,
        "t_rebound_error": error(run.t_rebound, reference.t_rebound, relative=False),
        "energy_residual": run.energy_residual,
        "log10_h_min_error": (None if not run.h_min or run.h_min == reference.h_min
                              else math.log10(abs(run.h_min / reference.h_min - 1.0))),
    }

"""What accuracy costs: refinement ladders and tolerance studies of the drag solver.

* :func:`refinement_ladder` solves one body on K nested levels and reports per
  level the unknowns, the seconds (mesh, assembly, solve), D, its error and the
  observed order log2(e_(k-1) / e_k). The error is measured against the exact
  drag for the sphere and the cylinder (dragkit.reference), and otherwise
  against the Richardson value of the finest three levels; ``reference`` says
  which. The domain is sized so that its truncation error is below 1e-3 of the
  finest level's expected error, so the ladder shows the discretisation alone.
* :func:`rtol_study` calls the full solver for a list of requested tolerances
  and reports the seconds and the true error reached (against the exact drag,
  or against a run at rtol/100 for other bodies).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..drag_solver import drag, drag_guess
from ..errors import InputError, check_interval
from ..estimates import extrapolate, truncation_radius
from ..geometry import Body, Sphere
from ..limits import MAX_BASE_SIZE, check_dim, check_gap, check_integer, check_mesh_request
from ..meshing import MeshSizing, build_meshes, refine, symmetry_name
from ..reference import reference_drag
from ..stokes import solve_stokes, to_skfem
from .rows import result_summary, row_columns

MAX_LEVELS = 7  # a 7-level ladder reaches ~1e7 unknowns at the finest level


@dataclass(frozen=True)
class LadderRow:
    level: int
    unknowns: int
    seconds_mesh: float
    seconds_assembly: float
    seconds_solve: float
    seconds: float
    D: float
    D_check: float
    error: float  # |D - reference| / reference
    observed_order: float  # log2 of the error ratio to the previous level (nan on level 0)


@dataclass(frozen=True)
class Ladder:
    body: dict
    dim: int
    h: float
    L: float
    c: float
    reference: str  # "exact (Brenner 1961)", "exact (Jeffrey & Onishi 1981)" or "richardson"
    reference_value: float
    rows: list[LadderRow]

    def columns(self) -> dict[str, np.ndarray]:
        return row_columns(self.rows, LadderRow)

    def summary(self) -> dict:
        return result_summary(self)


def _exact(body: Body, dim: int, h: float) -> tuple[str, float] | None:
    if isinstance(body, Sphere):
        name = "exact (Brenner 1961)" if dim == 3 else "exact (Jeffrey & Onishi 1981)"
        return name, reference_drag(dim, h, body.radius)
    return None


def refinement_ladder(body: Body, dim: int, h: float, levels: int = 5, *, c: float = 0.5,
                      solver: str = "auto") -> Ladder:
    """Solve on ``levels`` nested meshes from level-0 size ``c`` (see the module docstring)."""
    dim = check_dim(dim)
    h = check_gap(h, body.scale, dim)
    levels = check_integer("levels", levels, 2, MAX_LEVELS)
    if levels < 3 and not isinstance(body, Sphere):  # see _exact
        raise InputError(f"`levels` = {levels}: a body without an exact drag is measured "
                         "against the Richardson value of the finest three levels; give at "
                         "least 3 (the sphere, with its exact drag, may have 2).")
    c = check_interval("c", c, 0.0, MAX_BASE_SIZE, closed_low=False, closed_high=True,
                       hint="c is the level-0 size factor (--base-size; default 0.5).")
    check_mesh_request(h / body.scale, c, levels)  # before any meshing: bounded memory
    finest_error = 1e-6 * (c / 0.5) ** 4 * 16.0 ** -(levels - 3)  # a generous guess
    L = truncation_radius(body, h, dim, 1e-3 * finest_error * drag_guess(body, h, dim))
    symmetry = symmetry_name(dim)
    t0 = time.perf_counter()
    meshes = build_meshes(body, h, L, sizing=MeshSizing(c=c), levels=1, symmetry_name=symmetry)
    mesh_seconds = [time.perf_counter() - t0]
    for _ in range(levels - 1):
        t0 = time.perf_counter()
        meshes.append(refine(meshes[-1]))
        mesh_seconds.append(time.perf_counter() - t0)
    solve_stokes(to_skfem(meshes[0]), dim, solver)  # warm-up: MKL start-up is not a level's cost
    solutions = [solve_stokes(to_skfem(raw), dim, solver) for raw in meshes]
    exact = _exact(body, dim, h)
    if exact is None:  # (at least three levels: checked before the solves)
        name, value = "richardson", extrapolate([s.D for s in solutions]).value
    else:
        name, value = exact
    rows, previous = [], math.nan
    for level, (solution, seconds_mesh) in enumerate(zip(solutions, mesh_seconds)):
        error = abs(solution.D - value) / abs(value)
        order = math.log2(previous / error) if previous > 0 and error > 0 else math.nan
        assembly, solve = solution.seconds["assembly"], solution.seconds["solve"]
        rows.append(LadderRow(level, int(solution.unknowns), seconds_mesh, assembly, solve,
                              seconds_mesh + assembly + solve, solution.D, solution.D_check,
                              error, order))
        previous = error
    return Ladder(body=body.params(), dim=dim, h=h, L=L, c=c, reference=name,
                  reference_value=value, rows=rows)


@dataclass(frozen=True)
class RtolRow:
    rtol: float
    seconds: float
    unknowns: int
    levels: int
    D: float
    error_estimate: float  # relative
    true_error: float  # relative, against the reference
    converged: bool


def rtol_study(body: Body, dim: int, h: float,
               rtols=(1e-3, 1e-4, 1e-5, 1e-6, 1e-7), **drag_options) -> tuple[str, list[RtolRow]]:
    """Solver runs at each requested rtol; returns (reference name, rows)."""
    exact = _exact(body, dim, h)
    if exact is None:
        tight = drag(body, h, dim=dim, rtol=min(rtols) / 100, **drag_options)
        name = f"drag at rtol {min(rtols) / 100:g} (estimate {tight.relative_error_estimate:.1e})"
        exact = (name, tight.D)
    name, value = exact
    drag(body, h, dim=dim, rtol=max(rtols), **drag_options)  # warm-up: imports, MKL threads
    rows = []
    for rtol in rtols:
        result = drag(body, h, dim=dim, rtol=rtol, **drag_options)
        rows.append(RtolRow(rtol, result.seconds, result.dofs, len(result.levels), result.D,
                            result.relative_error_estimate, abs(result.D - value) / abs(value),
                            result.converged))
    return name, rows

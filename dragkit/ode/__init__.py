"""The reduced rebound model (paper §2.2.2, §3.1, §4.1): laws, effects, integrator, diagnostics.

No FEM here: nothing in this package imports skfem, gmsh or the Stokes solver.

Notation: the table of the package docstring (:mod:`dragkit`; the README has the
same). D is the drag coefficient per unit viscosity of the whole package (the
paper's 𝒟; the system (gf) writes D for 𝒟/M); the state is named, not counted
(:data:`dragkit.ode.system.STATE_LAYOUTS`: s = log h, v = hdot, xi, u = hdot - xidot,
E the dissipation).

Layers: ``laws`` (drag sources) -> ``model`` (Problem, Effects) -> ``assembly``
(terms, right-hand side, Jacobian, energy) -> ``integrate`` (solve_ivp
driver, events) -> ``diagnostics`` (RunResult) -> ``run`` (solve, simulate)
-> ``study`` (tolerance ladder). ``exact`` holds closed-form solutions for tests.

>>> from dragkit.ode import paper_problem, solve
>>> r = solve(paper_problem(1e-2, c2=0.0, rtol=1e-6))  # the rigid shell: no rebound
>>> r.rebound, r.h_min < 1e-5
(False, True)
"""

from .diagnostics import RunResult
from .integrate import METHODS, Crossing
from .laws import LAWS, CallableLaw, DragLaw, PaperLaw, make_law
from .model import Effects, Problem, paper_problem
from .run import check_drag, simulate, simulate_rebound, solve

__all__ = [
    "LAWS", "METHODS", "CallableLaw", "Crossing", "DragLaw", "Effects", "PaperLaw", "Problem",
    "RunResult", "check_drag", "make_law", "paper_problem", "simulate", "simulate_rebound",
    "solve",
]

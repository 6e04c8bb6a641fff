"""The reduced rebound model (paper §2.2.2, §3.1, §4.1): laws, effects, integrator, diagnostics.

No FEM here: nothing in this package imports skfem, gmsh or the Stokes solver.

Notation
--------
=========  ==========================================================  ==============
symbol     meaning                                                     paper
=========  ==========================================================  ==============
h          gap between the shell and the wall, h > 0                   §2.2, (gf)
xi         elongation of the internal spring (> 0: inner mass lower)    §2.2.2
u          inner-mass velocity hdot - xidot                            (gf), first eq.
M, m, k    shell mass, inner mass, spring stiffness                    (red-model2)
a, b(xi)   M/m and k xi / M                                            (choices-red)
mu         viscosity                                                   (gf)
𝒟, D       drag coefficient per unit viscosity; D = 𝒟 / M              (red-model2)
c1, c2, c3 the §4.1 law c1 h^(-c2 xi - 3/2) + c3                       §4.1
F, E       F = (hd - xid)^2 + a hd^2 + 2 a B(xi); E the dissipation     (EE)
s          log h, the integration variable                             -
=========  ==========================================================  ==============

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

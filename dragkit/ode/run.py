"""Run problems: probe the drag law, assemble, integrate, diagnose.

``solve(problem)`` runs one Problem. ``simulate(x)`` runs a list of them, or
anything with a ``problems`` attribute (a :class:`dragkit.scenes.Scene`;
this module does not import the scene layer). ``simulate_rebound(mu, ...)``
takes plain arguments, with the paper's §4.1 values as defaults.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from ..errors import InputError
from .diagnostics import RunResult, diagnose, run_events
from .integrate import integrate
from .laws import CallableLaw, DragLaw, make_law, probe_law
from .model import Effects, Problem
from .system import System, assemble

__all__ = ["check_drag", "simulate", "simulate_rebound", "solve"]

_PROBE_H_MIN = 1e-16  # smallest gap probed: the mu = 1e-6 rigid run reaches 5e-16
_PROBE_PER_DECADE = 4  # probe points per decade of h
_PROBE_XI = 9  # probe points in xi across the energy bound |xi| <= sqrt(F m / k)


def check_drag(problem: Problem, system: System | None = None) -> None:
    """Probe the drag that will run on a grid of (h, xi); raise InputError if it is bad.

    h covers [min(1e-16, h0), 10 max(h0, stop_height)] log-uniformly; xi covers the
    bound |xi| <= sqrt(F_avail m / k) given by the energy identity (EE) when
    the drag depends on xi, else xi = 0. ``system``: ``assemble(problem)``, if
    already at hand.
    """
    system = assemble(problem) if system is None else system
    top = 10.0 * max(problem.h0, problem.stop_height or 0.0)
    low = min(_PROBE_H_MIN, problem.h0)  # a run that starts below 1e-16 is probed from h0
    decades = math.log10(top / low)
    h = np.logspace(math.log10(low), math.log10(top), int(decades * _PROBE_PER_DECADE) + 1)
    xi_bound = system.scale[system.layout.index("xi")] if system.spring else 0.0
    coupled = any(law.depends_on_xi for law in problem.drag_sources())
    xi = np.union1d(np.linspace(-xi_bound, xi_bound, _PROBE_XI), [0.0]) if coupled else [0.0]
    for law in problem.drag_sources():
        probe_law(law, h, xi)


def solve(problem: Problem, *, check_law: bool = True) -> RunResult:
    """Integrate one problem and measure it. Bad input raises; solver failure is data.

    Parameters
    ----------
    problem : Problem
        The run.
    check_law : bool
        Probe the drag law on a grid first (:func:`check_drag`). Without the
        probe, a bad law still gives a failed RunResult, never NaN.
    """
    if not isinstance(problem, Problem):
        raise InputError(f"`problem` must be a dragkit.ode.Problem; got {problem!r}.")
    start = time.perf_counter()
    system = assemble(problem)
    if check_law:
        check_drag(problem, system)
    events = run_events(system)
    trajectory = integrate(system, problem.t_end, problem.rtol, problem.method,
                           events=list(events.values()),
                           max_evaluations=problem.max_evaluations)
    result = diagnose(system, trajectory, events)
    result.seconds = time.perf_counter() - start
    result.work["integration_seconds"] = trajectory.seconds
    return result


def simulate(runs, *, check_law: bool = True) -> list[RunResult]:
    """Solve a Problem, a sequence of Problems, or a scene (anything with ``problems``)."""
    if isinstance(runs, Problem):
        problems: Iterable = [runs]
    else:
        problems = getattr(runs, "problems", runs)
    problems = list(problems) if isinstance(problems, Iterable) else []
    if not problems or not all(isinstance(p, Problem) for p in problems):
        raise InputError("`runs` must be a Problem, a non-empty sequence of Problems or a scene; "
                         f"got {runs!r}. Load a scene file with dragkit.load_scene(path).")
    return [solve(p, check_law=check_law) for p in problems]


def simulate_rebound(
    mu: float | Sequence[float], *, law: str | DragLaw | Callable = "paper",
    law_params: dict | None = None, M: float = 1.0, m: float = 8.2, k: float = 1e4,
    c3: float = 7.4, h0: float = 0.3, hdot0: float = -0.5, xi0: float = 0.0,
    xidot0: float = 0.0, t_end: float = 2.0, rtol: float = 1e-8, spring: bool = True,
    shape_coupling: bool | None = None, farfield: bool = True, body_force: float = 0.0,
    method: str = "LSODA", h_ref: float | None = None, stop_height: float | None = None,
) -> list[RunResult]:
    """Run the reduced model from plain arguments, one run per viscosity.

    The defaults are the paper's §4.1 deformable shell (``law_params`` default
    to c1 = 0.1, c2 = 20 for ``law="paper"``; ``shape_coupling`` follows ``spring``,
    see :class:`~dragkit.ode.model.Effects`). ``law`` is a registered name
    (:data:`dragkit.ode.laws.LAWS`), a DragLaw, or any callable D(h, xi).

    >>> [r] = simulate_rebound(1e-2, rtol=1e-6)
    >>> r.rebound, f"{r.h_min:.3g}", round(r.restitution_cm, 2)
    (True, '2.41e-06', 0.77)
    """
    if isinstance(law, str):
        params = dict(c1=0.1, c2=20.0) if law == "paper" and law_params is None else law_params
        drag = make_law(law, **(params or {}))
    elif isinstance(law, DragLaw):
        drag = law
    else:
        drag = CallableLaw(law)
    effects = Effects(spring=spring, shape_coupling=shape_coupling, farfield=farfield,
                      body_force=body_force)
    mus = [mu] if np.ndim(mu) == 0 else list(mu)
    problems = [Problem(law=drag, mu=value, M=M, m=m, k=k, c3=c3, h0=h0, hdot0=hdot0, xi0=xi0,
                        xidot0=xidot0, t_end=t_end, rtol=rtol, effects=effects, method=method,
                        h_ref=h_ref, stop_height=stop_height) for value in mus]
    return simulate(problems)

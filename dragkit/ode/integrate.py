"""The driver: one solve_ivp call over a registry of strategies, events, failure as data.

The strategies (:data:`dragkit.ode.model.METHODS`) are scipy methods with a
safety factor on the tolerance; see there for the measurements.

Events are callables ``event(t, y)`` with ``terminal`` and ``direction``
attributes (solve_ivp's protocol). Terminal events go to solve_ivp. The
others are located after the run, with the same sign-change rule, on the
accepted steps and the dense output: solve_ivp's per-step event check costs
~18 µs a step, more than half of a paper run with LSODA, while the vectorised
search costs a fraction of a millisecond.

A run that reaches the wall keeps its accepted steps (:func:`_until_contact`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..errors import check_choice
from .model import MAX_EVALUATIONS, METHODS
from .system import CONTACT_S, ContactError, RunError, System, contact_message

__all__ = ["METHODS", "Crossing", "Trajectory", "integrate", "locate"]

_EPS = np.finfo(float).eps  # machine epsilon: brentq's tolerances on event times
COUNTERS = ("nfev", "njev", "nlu")  # solve_ivp's work counters, kept by every run


class Crossing:
    """Event: component ``index`` of the state crosses ``level`` (vectorised over states).

    >>> e = Crossing("minimum gap", 1, 0.0, direction=1)
    >>> e(0.0, np.array([0.0, -0.5])), e.terminal, e.direction
    (np.float64(-0.5), False, 1)
    """

    def __init__(self, name: str, index: int, level: float, direction: int = 0,
                 terminal: bool = False):
        self.name, self.index, self.level = name, index, float(level)
        self.direction, self.terminal = direction, terminal

    def __call__(self, t, y):
        return y[self.index] - self.level

    def __repr__(self):
        return f"Crossing({self.name!r}, y[{self.index}] = {self.level:g}, {self.direction:+d})"


@dataclass
class Trajectory:
    """What one integration produced: accepted steps, dense output, status, work counters.

    status: 0 reached t_end, 1 stopped by a terminal event, -1 failed (see ``message``).
    ``counts``: solve_ivp's nfev, njev and nlu; ``terminal``: the located terminal events.
    """

    t: np.ndarray  # accepted steps
    y: np.ndarray  # states at the steps, one column each
    sol: object | None  # dense output (None if the run failed at the start)
    status: int
    message: str
    method: str
    solver_rtol: float
    seconds: float
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(COUNTERS, 0))
    terminal: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status >= 0


def integrate(system: System, t_end: float, rtol: float, method: str = "LSODA",
              events=(), max_evaluations: int = MAX_EVALUATIONS) -> Trajectory:
    """Integrate ``system`` on (0, t_end) with the strategy ``method``; never raises on failure.

    A drag law that goes negative, non-finite or overflows, or a solver that
    gives up, returns a Trajectory with status -1 and a message saying where.
    """
    check_choice("method", method, METHODS)
    strategy = METHODS[method]
    solver_rtol = strategy.solver_rtol(rtol)
    terminal = [event for event in events if getattr(event, "terminal", False)]
    start = time.perf_counter()
    fun = _budgeted(system.fun, t_end, max_evaluations)
    try:
        out = solve_ivp(fun, (0.0, t_end), system.y0, method=strategy.method,
                        rtol=solver_rtol, atol=solver_rtol * system.scale, jac=system.jac,
                        dense_output=True, events=terminal or None)
    except (RunError, OverflowError, ZeroDivisionError) as problem:
        message = str(problem) if isinstance(problem, RunError) else (
            f"{type(problem).__name__} in the right-hand side or the drag law: {problem}")
        kept = _until_contact(system, t_end, strategy, solver_rtol) \
            if isinstance(problem, ContactError) else None
        seconds = time.perf_counter() - start
        if kept is None:
            return Trajectory(t=np.array([0.0]), y=system.y0[:, None], sol=None, status=-1,
                              message=f"integration stopped: {message}", method=method,
                              solver_rtol=solver_rtol, seconds=seconds)
        t, y, sol, counts = kept
        last = float(np.exp(y[system.layout.index("s"), -1]))  # the raise came at a trial point
        return Trajectory(t=t, y=y, sol=sol, status=-1, message=f"integration stopped: "
                          f"{message}; last accepted step: t = {t[-1]:.6g}, h = {last:.3g}",
                          method=method, solver_rtol=solver_rtol, seconds=seconds,
                          counts=counts)
    seconds = time.perf_counter() - start
    status, message = out.status, out.message
    if not np.all(np.isfinite(out.y)):
        status, message = -1, "the state became non-finite"
    if status < 0:
        message = _failure_message(message, out, system, method)
    n = system.y0.size  # solve_ivp gives events as rows; ``locate`` as columns, like ``y``
    found = {event.name: (np.asarray(out.t_events[i]),
                          np.asarray(out.y_events[i]).reshape(-1, n).T)
             for i, event in enumerate(terminal)}
    return Trajectory(t=out.t, y=out.y, sol=out.sol, status=status, message=message,
                      method=method, solver_rtol=solver_rtol, seconds=seconds,
                      counts={name: int(getattr(out, name)) for name in COUNTERS},
                      terminal=found)


class BudgetError(RunError):
    """A run used its right-hand-side evaluations (``max_evaluations``) before t_end."""


def _budgeted(fun, t_end: float, budget: int):
    """``fun``, raising BudgetError at its (budget + 1)-th call."""
    calls = 0

    def counted(t, y):
        nonlocal calls
        calls += 1
        if calls > budget:
            raise BudgetError(
                f"the solver used {budget:.0e} right-hand-side evaluations and reached "
                f"t = {t:.6g} of t_end = {t_end:g} (the shipped scenes need at most ~1e4): "
                "the run is much stiffer or longer than the reduced model's; check the "
                "masses, the spring and t_end, or raise run.max_evaluations for a long run")
        return fun(t, y)

    return counted


def _until_contact(system: System, t_end: float, strategy, solver_rtol: float):
    """The accepted steps of a run that reached the wall, up to its last one.

    solve_ivp keeps nothing of a run whose right-hand side raises; this replays it with
    the same solver stepped by hand (solve_ivp's own loop, without events: the same
    steps) and keeps the accepted steps and their dense output. Only a run that has
    reached the wall pays for it, its integration twice. None if no step was accepted.
    """
    import scipy.integrate as si

    solver = getattr(si, strategy.method)(system.fun, 0.0, system.y0, t_end, rtol=solver_rtol,
                                          atol=solver_rtol * system.scale, jac=system.jac)
    times, states, pieces = [0.0], [system.y0.copy()], []
    while solver.status == "running":
        try:
            solver.step()
        except (RunError, OverflowError, ZeroDivisionError):
            break
        if solver.status == "failed" or not np.all(np.isfinite(solver.y)):
            break
        if solver.t <= times[-1]:  # LSODA can report a step of zero length
            continue
        times.append(solver.t)
        states.append(solver.y.copy())
        pieces.append(solver.dense_output())
    if not pieces:
        return None
    counts = {name: int(getattr(solver, name, 0)) for name in COUNTERS}
    return np.array(times), np.array(states).T, si.OdeSolution(times, pieces), counts


def _failure_message(message: str, out, system: System, method: str) -> str:
    """Where the solver gave up, and (short of contact) what may get further."""
    s = out.y[system.layout.index("s"), -1]
    where = f"the solver gave up: {message} (at t = {out.t[-1]:.6g}, h = {np.exp(s):.3g})"
    if s < CONTACT_S:
        return f"{where}; {contact_message(np.exp(s))}"
    others = ", ".join(f'"{name}"' for name in METHODS if name != method)
    return f"{where}; another run.method ({others}) or a looser run.rtol may get further"


def locate(trajectory: Trajectory, event) -> tuple[np.ndarray, np.ndarray]:
    """Times and states where ``event`` changes sign between accepted steps.

    The sign-change rule is solve_ivp's (``direction`` > 0: from negative to
    non-negative, < 0: the reverse, 0: both), except that a zero at the first
    step counts only once the sign becomes strict. Roots are polished with
    brentq on the step's dense-output polynomial to 4 eps.
    """
    t, Y, sol = trajectory.t, trajectory.y, trajectory.sol
    if sol is None or t.size < 2:
        return np.empty(0), np.empty((Y.shape[0], 0))
    g = np.asarray(event(t, Y), float)
    before, after = g[:-1], g[1:]
    up, down = (before < 0) & (after >= 0), (before > 0) & (after <= 0)
    direction = getattr(event, "direction", 0)
    mask = up if direction > 0 else down if direction < 0 else up | down
    times = [_root(event, sol.interpolants[j], t[j], t[j + 1]) for j in np.flatnonzero(mask)]
    if not times:
        return np.empty(0), np.empty((Y.shape[0], 0))
    return np.array(times), np.column_stack([sol(time_) for time_ in times])


def _root(event, segment, a: float, b: float) -> float:
    def f(time_):
        return float(event(time_, segment(time_)))

    fa, fb = f(a), f(b)
    if fa == 0.0 or fb == 0.0 or fa * fb > 0.0:  # the polynomial's ends round differently
        return a if abs(fa) <= abs(fb) else b
    return brentq(f, a, b, xtol=4 * _EPS * max(1.0, abs(b)), rtol=4 * _EPS)

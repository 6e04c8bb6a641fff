"""What a run measured: minimum gap, rebound, restitution, energy split, energy identity.

Definitions (all at the accepted steps or at located events, never on a
resampled grid):

minimum gap      h_min over the run, at t_min; the candidates are the local
                 minima (hdot crossing 0 upwards, located on the dense output)
                 and both ends of the run.
rebound instant  t_rebound: the first local minimum of h that is resolved, i.e.
                 h rises afterwards by more than a factor 1 + 100 rtol (a stiff
                 solver's overshoot of hdot = 0 makes unresolved min-max pairs).
rebound          the shell comes back up through h_ref (default h0) after
                 t_rebound, before the run ends.
restitution      e = hdot_out / |hdot_in|, the shell speeds when it crosses h_ref
                 going out and coming in (hdot0 itself if h_ref = h0). The shell
                 carries the spring's oscillation, so e depends on its phase;
                 ``restitution_cm`` uses the centre-of-mass velocity
                 (M hdot + m u)/(M + m) at the same two crossings instead.
h_max_after      the highest gap after t_rebound (at a located maximum or the end).
kinetic energy   shell M hdot^2 / 2 and inner mass m u^2 / 2 (u = hdot - xidot),
                 at the outgoing crossing of h_ref (``ke_out``) and at the end of
                 the run (``ke_end``).
dissipation      ``dissipated_fraction`` = E(t_end) / F(0): the share of the
                 initial energy the drag has taken (-> M / (M + m) as mu -> 0, §4.1).
energy identity  F(t) + E(t) = F(0) with F and E as in
                 :mod:`dragkit.ode.system` (paper (EE), with the body-force
                 potential); ``energy_residual`` is the largest
                 |F + E - F(0)| over the accepted steps, over the largest
                 energy scale of the run, max_t of the sum of |parts| (F(0) for
                 the paper's runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .integrate import Crossing, Trajectory, locate
from .model import Problem
from .system import System

__all__ = ["OUTCOMES", "RunResult", "diagnose", "run_events"]

_RISE = 100.0  # a minimum is resolved if log h then rises by more than _RISE * rtol
# status -> outcome: 0 the run reached t_end, 1 a terminal event (stop_height) ended it,
# -1 it failed (the message says why)
OUTCOMES = {0: "done", 1: "stopped", -1: "failed"}


@dataclass
class RunResult:
    """One run of the reduced model and its diagnostics (None where not defined)."""

    problem: Problem
    status: int
    message: str
    t: np.ndarray
    y: np.ndarray
    sol: object | None
    layout: tuple[str, ...]
    h_min: float | None = None
    t_min: float | None = None
    t_rebound: float | None = None
    n_minima: int = 0
    rebound: bool = False
    h_ref: float | None = None
    t_in: float | None = None
    v_in: float | None = None
    t_out: float | None = None
    v_out: float | None = None
    restitution: float | None = None
    restitution_cm: float | None = None
    h_max_after: float | None = None
    ke_out: tuple[float, float] | None = None
    ke_end: tuple[float, float] | None = None
    dissipated_fraction: float | None = None
    energy_residual: float | None = None
    seconds: float = 0.0
    work: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status >= 0

    @property
    def outcome(self) -> str:
        """The status in a word: "done" (reached t_end), "stopped" (stop event), "failed"."""
        return OUTCOMES.get(self.status, "failed")

    @property
    def mu(self) -> float:
        return self.problem.mu

    def sample(self, times) -> dict[str, np.ndarray]:
        """t, h, hdot, xi, xidot on ``times`` from the dense output (inside the run)."""
        if self.sol is None:
            raise ValueError("this run has no dense output (it failed at the start)")
        times = np.clip(np.asarray(times, float), self.t[0], self.t[-1])
        return self._columns(times, np.atleast_2d(self.sol(times)).reshape(len(self.layout), -1))

    def steps(self) -> dict[str, np.ndarray]:
        """t, h, hdot, xi, xidot at the solver's accepted steps."""
        return self._columns(self.t, self.y)

    def _columns(self, t, Y) -> dict[str, np.ndarray]:
        at = {name: Y[i] for i, name in enumerate(self.layout)}
        xi = at["xi"] if "xi" in at else np.zeros_like(t)
        xidot = at["v"] - at["u"] if "u" in at else np.zeros_like(t)
        return {"t": t, "h": np.exp(at["s"]), "hdot": at["v"], "xi": xi, "xidot": xidot}

    def as_row(self) -> dict:
        """The JSON/table row: plain floats, None where undefined."""
        ke_out = self.ke_out or (None, None)
        ke_end = self.ke_end or (None, None)
        return {
            "label": self.problem.label, "mu": self.mu, "status": self.status,
            "outcome": self.outcome, "message": self.message, "h_min": self.h_min,
            "t_min": self.t_min,
            "t_rebound": self.t_rebound, "n_minima": self.n_minima, "rebound": self.rebound,
            "h_ref": self.h_ref, "v_in": self.v_in, "v_out": self.v_out,
            "restitution": self.restitution, "restitution_cm": self.restitution_cm,
            "h_max_after": self.h_max_after,
            "ke_shell_out": ke_out[0], "ke_inner_out": ke_out[1],
            "ke_shell_end": ke_end[0], "ke_inner_end": ke_end[1],
            "dissipated_fraction": self.dissipated_fraction,
            "energy_residual": self.energy_residual, "seconds": self.seconds, **self.work,
        }


def run_events(system: System) -> dict[str, Crossing]:
    """The events the diagnostics need (plus the terminal stop, if the problem asks)."""
    p = system.problem
    level = math.log(p.reference_height)
    s, v = system.layout.index("s"), system.layout.index("v")
    events = {
        "minimum": Crossing("minimum", v, 0.0, direction=1),
        "maximum": Crossing("maximum", v, 0.0, direction=-1),
        "in": Crossing("in", s, level, direction=-1),
        "out": Crossing("out", s, level, direction=1),
    }
    if p.stop_height is not None:
        events["stop"] = Crossing("stop", s, math.log(p.stop_height), direction=1, terminal=True)
    return events


def diagnose(system: System, trajectory: Trajectory, events: dict[str, Crossing]) -> RunResult:
    """Measure a finished trajectory (a failed one gets only its status and message)."""
    p = system.problem
    work = {"method": trajectory.method, "rtol": p.rtol, "solver_rtol": trajectory.solver_rtol,
            **trajectory.counts,
            "n_steps": int(trajectory.t.size - 1)}
    result = RunResult(problem=p, status=trajectory.status, message=trajectory.message,
                       t=trajectory.t, y=trajectory.y, sol=trajectory.sol, layout=system.layout,
                       h_ref=p.reference_height, work=work)
    if not trajectory.success:
        return result
    found = {name: locate(trajectory, event) for name, event in events.items()
             if not event.terminal}
    found.update(trajectory.terminal)
    _minimum_gap(result, system, trajectory, found["minimum"], found["maximum"])
    _restitution(result, system, found)
    _energy(result, system, trajectory)
    if result.t_rebound is not None:
        t_max, y_max = found["maximum"]
        s_after = [s for time_, s in zip(t_max, system.component(y_max, "s"))
                   if time_ > result.t_rebound]
        result.h_max_after = math.exp(max(s_after + [_s(system, trajectory)[-1]]))
    return result


def _s(system: System, trajectory: Trajectory) -> np.ndarray:
    """s = log h at the accepted steps."""
    return system.component(trajectory.y, "s")


def _minimum_gap(result: RunResult, system: System, trajectory: Trajectory, minima,
                 maxima) -> None:
    t_m, y_m = minima
    s_steps = _s(system, trajectory)
    times = np.concatenate([[trajectory.t[0]], t_m, [trajectory.t[-1]]])
    s = np.concatenate([[s_steps[0]], system.component(y_m, "s"), [s_steps[-1]]])
    best = int(np.argmin(s))
    result.h_min, result.t_min = math.exp(s[best]), float(times[best])
    resolved = _resolved_minima(t_m, system.component(y_m, "s"), maxima, system, s_steps[-1],
                                _RISE * result.problem.rtol)
    result.n_minima = len(resolved)
    result.t_rebound = resolved[0] if resolved else None


def _resolved_minima(t_m, s_m, maxima, system: System, s_end: float, rise: float) -> list[float]:
    """Times of the minima after which s = log h rises by more than ``rise``."""
    t_M, y_M = maxima
    s_M = system.component(y_M, "s")
    kept = []
    for time_, s in zip(t_m, s_m):
        later = np.flatnonzero(t_M > time_)
        top = s_M[later[0]] if later.size else s_end
        if top - s > rise:
            kept.append(float(time_))
    return kept


def _restitution(result: RunResult, system: System, found) -> None:
    p = system.problem
    t_in, y_in = found["in"]
    t_out, y_out = found["out"]
    if "stop" in found and p.stop_height == p.reference_height:
        t_out = np.concatenate([t_out, found["stop"][0]])
        y_out = np.column_stack([y_out, found["stop"][1]]) if y_out.size else found["stop"][1]
    first_min = result.t_rebound if result.t_rebound is not None else math.inf
    if p.reference_height == p.h0 and p.hdot0 < 0:
        incoming = (0.0, system.y0)
    else:
        before = [(time_, y) for time_, y in zip(t_in, y_in.T) if time_ < first_min]
        incoming = before[-1] if before else None
    after = [(time_, y) for time_, y in zip(t_out, y_out.T) if time_ > first_min]
    if incoming is not None:
        result.t_in, result.v_in = float(incoming[0]), float(system.component(incoming[1], "v"))
    if not after or result.t_rebound is None:
        return
    time_, y = after[0]
    result.rebound = True
    result.t_out, result.v_out = float(time_), float(system.component(y, "v"))
    result.ke_out = _kinetic(system, y)
    if incoming is not None and result.v_in < 0:
        result.restitution = result.v_out / abs(result.v_in)
        cm_in = _centre_of_mass_velocity(system, incoming[1])
        if cm_in < 0:
            result.restitution_cm = _centre_of_mass_velocity(system, y) / abs(cm_in)


def _centre_of_mass_velocity(system: System, y) -> float:
    p = system.problem
    v, u = system.component(y, "v"), system.component(y, "u")
    return float((p.M * v + p.m * u) / (p.M + p.m))


def _kinetic(system: System, y) -> tuple[float, float]:
    p = system.problem
    v, u = system.component(y, "v"), system.component(y, "u")
    return 0.5 * p.M * float(v) ** 2, 0.5 * p.m * float(u) ** 2


def _energy(result: RunResult, system: System, trajectory: Trajectory) -> None:
    parts = system.energy_parts(trajectory.y)
    F = parts["shell"] + parts["inner"] + parts["spring"] + parts["potential"]
    total = F + parts["dissipated"]
    size = np.max(sum(np.abs(part) for part in parts.values()))
    result.energy_residual = float(np.max(np.abs(total - total[0])) / size) if size > 0 else 0.0
    result.dissipated_fraction = float(parts["dissipated"][-1] / F[0]) if F[0] > 0 else None
    result.ke_end = _kinetic(system, trajectory.y[:, -1])

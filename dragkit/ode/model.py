"""The reduced rebound model as plain data: the body, the fluid, the drag law, the effects.

Physical form (paper §2.2.2, eqs. (red-model2)-(red-model1)), shell of mass M
at height h, inner mass m on a spring of stiffness k and elongation xi:

    M  hdd        = -k xi - mu D(h, xi) hd - M g,
    m (hdd - xid) =  k xi                   - m g,

which is the system (gf) of §3.1 with b(xi) = k xi / M, a = M / m; D is the
drag coefficient per unit viscosity of the laws (the paper's 𝒟, which (gf)
divides by M). The body force is optional: g = F / (M + m), where F is the net
force towards the wall (gravity minus buoyancy, F > 0 for a heavy body) and
acts on shell and inner mass alike; it does not load the spring.

Without the spring the body is rigid: 2 states, total mass M + m (the model of
Lemma 2.2 (pde-ode)): (M + m) hdd = -mu D(h, 0) hd - F.

Nothing is integrated here; :mod:`dragkit.ode.system` turns a ``Problem``
into a right-hand side and :func:`dragkit.ode.solve` runs it.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

from ..errors import (
    InputError,
    check_choice,
    check_finite,
    check_interval,
    check_nonnegative,
    check_positive,
)
from ..limits import check_integer
from .laws import ConstantLaw, DragLaw, FrozenShape, PaperLaw

__all__ = ["METHODS", "RTOL_RANGE", "Effects", "Problem", "Strategy", "paper_problem"]

RTOL_RANGE = (1e-13, 1e-3)  # requested rtol: the solver runs at most 10x tighter (>= 100 eps)
# Right-hand-side evaluations a run may use (Problem.max_evaluations, run.max_evaluations): the
# shipped scenes need at most 1.1e4, the hard cases of the tests 6.9e4 at rtol 1e-13; a run
# that needs far more (a shell of mass 1e-300, whose spring mode is 1e152 times faster than
# the approach, or t_end = 1e300) would run for hours. A long run may raise it.
MAX_EVALUATIONS = 1_000_000
EVALUATIONS_RANGE = (1_000, 1_000_000_000)
_RTOL_FLOOR = 100 * sys.float_info.epsilon  # solve_ivp raises smaller tolerances to this


@dataclass(frozen=True)
class Strategy:
    """A scipy method and the safety factor: solver rtol = safety * requested rtol."""

    method: str
    safety: float
    note: str

    def solver_rtol(self, rtol: float) -> float:
        """The tolerance handed to solve_ivp for a requested ``rtol``."""
        return max(self.safety * rtol, _RTOL_FLOOR)


# The safety factors make the errors of the paper's runs (in h_min, in the rebound instant,
# and the energy residual) come out at about 1-50 x the requested rtol whatever the method.
# Measured on the §4.1 runs (mu = 0.1 and 1e-3, both shells, against an rtol 1e-12 reference):
# LSODA's global error is 10-300 x its local tolerance over the ~30 spring periods of a run
# (energy residual 2e-6 at solver rtol 1e-8): safety 0.1. scipy's Radau estimate is
# conservative (residual 1.5e-9 at rtol 1e-8): safety 10; it then matches LSODA's accuracy
# at 3-10 x its cost. scipy's BDF needs 0.01 and is slower still.
METHODS = {
    "LSODA": Strategy("LSODA", 0.1, "Adams/BDF switching (ODEPACK), analytic Jacobian; default: "
                                    "3-10x faster than Radau at equal accuracy"),
    "Radau": Strategy("Radau", 10.0, "implicit Runge-Kutta of order 5; its error estimate is "
                                     "~100x conservative here"),
    "BDF": Strategy("BDF", 0.01, "scipy's variable-order BDF; the slowest here, fails at "
                                 "mu = 1e-6"),
}


@dataclass(frozen=True)
class Effects:
    """Which physical terms are assembled into the right-hand side.

    Attributes
    ----------
    spring : bool
        The internal spring (4 states). Off: a rigid body of mass M + m (2 states).
    shape_coupling : bool, optional
        Drag depends on xi (the paper's c2). Off: the drag is evaluated at xi = 0.
        It needs the spring (xi is the spring's elongation): the default follows
        ``spring``, and ``shape_coupling=True`` with ``spring=False`` is refused.
    farfield : bool
        Add the constant far-field Stokes drag c3 to the wall drag.
    body_force : float
        Net force F towards the wall (gravity minus buoyancy), in the units of
        k xi; 0 switches the term off.
    """

    spring: bool = True
    shape_coupling: bool | None = None
    farfield: bool = True
    body_force: float = 0.0

    def __post_init__(self):
        if self.shape_coupling is None:
            object.__setattr__(self, "shape_coupling", self.spring)
        for name in ("spring", "shape_coupling", "farfield"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"`{name}` must be true or false; got {getattr(self, name)!r}.")
        if self.shape_coupling and not self.spring:
            raise InputError("`shape_coupling` = true needs the spring: xi is the spring's "
                             "elongation, and a rigid body has none; set spring = true, or "
                             "shape_coupling = false.")
        object.__setattr__(self, "body_force", check_finite("body_force", self.body_force))


@dataclass(frozen=True)
class Problem:
    """One run of the reduced model: parameters, drag law, effects, initial state, tolerance.

    Parameters
    ----------
    law : DragLaw
        The wall drag 𝒟(h, xi) per unit viscosity (see :mod:`dragkit.ode.laws`).
    mu : float
        Viscosity, mu > 0.
    M, m, k : float
        Shell mass, inner mass, spring stiffness (k unused without the spring).
    c3 : float
        Far-field drag coefficient (used when ``effects.farfield``).
    h0, hdot0, xi0, xidot0 : float
        Initial gap h0 > 0, shell velocity (< 0 towards the wall), spring state.
    t_end : float
        End of the time interval (0, t_end).
    rtol : float
        Requested relative accuracy, in ``RTOL_RANGE``.
    method : str
        Integration strategy: "LSODA" (default), "Radau" or "BDF".
    h_ref : float, optional
        Height at which incoming and outgoing shell speeds are compared for the
        coefficient of restitution, 0 < h_ref <= h0; default h0.
    stop_height : float, optional
        Stop the run when the shell rises through this height after its first
        minimum gap (a terminal event).
    label : str
        Free text carried into the results.
    max_evaluations : int
        Right-hand-side evaluations the run may use before it stops with its reason
        (default ``MAX_EVALUATIONS``, 1e6: 15x the tightest hard cases at rtol 1e-13).
    """

    law: DragLaw
    mu: float
    M: float
    m: float
    k: float
    h0: float
    hdot0: float
    t_end: float
    c3: float = 0.0
    xi0: float = 0.0
    xidot0: float = 0.0
    effects: Effects = field(default_factory=Effects)
    rtol: float = 1e-8
    method: str = "LSODA"
    h_ref: float | None = None
    stop_height: float | None = None
    label: str = ""
    max_evaluations: int = MAX_EVALUATIONS

    def __post_init__(self):
        if not isinstance(self.law, DragLaw):
            raise InputError(f"`law` must be a dragkit.ode.laws.DragLaw; got {self.law!r}.")
        if not isinstance(self.effects, Effects):
            raise InputError(f"`effects` must be an Effects; got {self.effects!r}.")
        fix = {
            "mu": check_positive("mu", self.mu, "The viscosity must be > 0 (Prop. 3.1)."),
            "M": check_positive("M", self.M, "The shell mass must be > 0."),
            "m": check_positive("m", self.m, "The inner mass must be > 0."),
            "h0": check_positive("h0", self.h0, "The initial gap must be > 0."),
            "t_end": check_positive("t_end", self.t_end),
            "hdot0": check_finite("hdot0", self.hdot0),
            "xi0": check_finite("xi0", self.xi0),
            "xidot0": check_finite("xidot0", self.xidot0),
            "c3": check_nonnegative("c3", self.c3),
            "rtol": check_interval("rtol", self.rtol, *RTOL_RANGE, closed_low=True,
                                   closed_high=True),
        }
        fix["k"] = (check_positive("k", self.k, "The spring stiffness must be > 0.")
                    if self.effects.spring else check_nonnegative("k", self.k))
        for name, value in fix.items():
            object.__setattr__(self, name, value)
        check_choice("method", self.method, METHODS)
        object.__setattr__(self, "max_evaluations", check_integer(
            "max_evaluations", self.max_evaluations, *EVALUATIONS_RANGE))
        self._check_heights()
        self.energy_scale()
        if not self.effects.spring and (self.xi0 != 0.0 or self.xidot0 != 0.0):
            raise InputError("`xi0` and `xidot0` must be 0 without the spring (a rigid body "
                             f"has no xi); got {self.xi0!r}, {self.xidot0!r}.")

    def energy_scale(self) -> float:
        """F_avail: the energy available to the run, per unit inner mass (F units).

        It bounds (1 + a) v^2, u^2 and (k/m) xi^2 by the identity (EE); the body force
        g = F/(M+m) can add at most 2 |g| ((1 + a) h0 + |xi0|); a body at rest gets the
        geometric scale (1 + a) (h0 / t_end)^2. The solver's absolute tolerances follow
        from it (:mod:`dragkit.ode.system`). InputError if it is not a finite double.
        """
        a, g = self.a, self.effects.body_force / (self.M + self.m)
        try:
            if self.effects.spring:
                F = (self.hdot0 - self.xidot0) ** 2 + a * self.hdot0**2 \
                    + self.k / self.m * self.xi0**2
            else:
                F = (1.0 + a) * self.hdot0**2
            F += 2.0 * abs(g) * ((1.0 + a) * self.h0 + abs(self.xi0))
            F = max(F, (1.0 + a) * (self.h0 / self.t_end) ** 2)
        except OverflowError:
            F = math.inf
        if not (math.isfinite(F) and F > 0.0):
            raise InputError(
                f"the energy available to the run, F = (hdot0 - xidot0)^2 + a hdot0^2 + "
                f"(k/m) xi0^2 (+ the body force's work, or (1 + a) (h0/t_end)^2 at rest), is "
                f"{F!r}: not a positive double for M = {self.M:g}, m = {self.m:g}, k = "
                f"{self.k:g}, h0 = {self.h0:g}, hdot0 = {self.hdot0:g}, xi0 = {self.xi0:g}, "
                f"xidot0 = {self.xidot0:g}, t_end = {self.t_end:g}; give values of moderate "
                "size (or rescale the units).")
        return F

    def _check_heights(self):
        if self.h_ref is not None:
            h_ref = check_positive("h_ref", self.h_ref)
            if h_ref > self.h0:
                raise InputError(f"`h_ref` must lie in (0, h0] = (0, {self.h0:g}]; got {h_ref!r}.")
            object.__setattr__(self, "h_ref", h_ref)
        if self.stop_height is not None:
            object.__setattr__(self, "stop_height", check_positive("stop_height",
                                                                    self.stop_height))

    @property
    def a(self) -> float:
        """Mass ratio a = M / m of system (gf)."""
        return self.M / self.m

    @property
    def reference_height(self) -> float:
        """The height of the restitution measurement: ``h_ref``, or h0."""
        return self.h0 if self.h_ref is None else self.h_ref

    @property
    def coupled(self) -> bool:
        """Whether the drag sees xi: the shape coupling is on and the law depends on xi."""
        return self.effects.shape_coupling and self.law.depends_on_xi

    def coupling_detail(self) -> str:
        """Why the shape coupling runs or not (for ``--explain``)."""
        if self.coupled:
            return "the drag D(h, xi) follows the spring's elongation xi"
        if not self.law.depends_on_xi:
            return "the drag law does not depend on xi"
        return "the drag is evaluated at xi = 0"

    @property
    def farfield_on(self) -> bool:
        """Whether the far-field constant c3 is added to the wall drag."""
        return self.effects.farfield and self.c3 > 0.0

    def drag_sources(self) -> list[DragLaw]:
        """The drag terms that run: the wall law (frozen at xi = 0 without coupling), c3."""
        law = self.law if self.coupled or not self.law.depends_on_xi else FrozenShape(self.law)
        return [law, ConstantLaw(self.c3)] if self.farfield_on else [law]


def paper_problem(mu: float, c2: float = 20.0, **changes) -> Problem:
    """The §4.1 run (Fig. fig:giovanni): k = 1e4, c1 = 0.1, c3 = 7.4, M = 1, m = 8.2.

    h0 = 0.3 and hdot0 = -0.5 (towards the wall; the paper's text prints +0.5),
    xi0 = xidot0 = 0, t in (0, 2). ``c2 = 0`` is the rigid shell. Any other
    field of :class:`Problem` can be overridden by keyword.

    >>> p = paper_problem(1e-3, c2=0.0)
    >>> round(p.a, 6), p.law.describe()
    (0.121951, 'paper: c1 h^(-c2 xi - 3/2), c1 = 0.1, c2 = 0')
    """
    values = dict(law=PaperLaw(c1=0.1, c2=c2), mu=mu, M=1.0, m=8.2, k=1e4, c3=7.4,
                  h0=0.3, hdot0=-0.5, t_end=2.0)
    values.update(changes)
    return Problem(**values)

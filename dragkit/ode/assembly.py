"""Assemble a Problem into a right-hand side, its Jacobian and its energy.

State (integrated in s = log h, so that h = exp(s) > 0 always):

    with the spring   y = (s, v, xi, u, E)     v = hd, u = hd - xid (inner-mass velocity)
    rigid body        y = (s, v, E)

and E = 2 a mu int_0^t D hd^2 dt is the dissipation of the energy identity
(EE) in the proof of Prop. 3.1. In these variables (a = M/m, g = F/(M+m)):

    s'  = v / h                                   (kinematics)
    xi' = v - u                                   (kinematics, spring only)
    v'  = -(k/M) xi - (mu/M_d) 𝒟 v - g            (spring, drag, body force)
    u'  =  (k/m) xi                - g            (spring, body force)
    E'  = (2 mu/m) 𝒟 v^2                          (drag)

with M_d = M (spring) or M + m (rigid). The inner-mass velocity u is used
instead of xid because the drag does not enter its equation: the stiff term
sits in v' alone and F is a sum of squares,

    F = u^2 + a v^2 + (k/m) xi^2 + 2 g ((1 + a) h - xi),     F + E = F(0),

(rigid: F = (1 + a) v^2 + 2 g (1 + a) h). F is twice the mechanical energy over m.

Each effect is a small term object adding its part to the right-hand side and
to the Jacobian; only the terms of the declared effects are assembled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .laws import ConstantLaw, DragLaw
from .model import Problem

__all__ = ["ContactError", "DragLawError", "RunError", "System", "assemble"]

SPRING_LAYOUT = ("s", "v", "xi", "u", "E")  # state with the spring: log h, hd, xi, hd - xid, E
RIGID_LAYOUT = ("s", "v", "E")  # rigid body: log h, hd, E


class RunError(ArithmeticError):
    """A run cannot go on (the driver turns it into a failed run with this message)."""


class DragLawError(RunError):
    """The drag law gave a negative or non-finite value during a run."""


class ContactError(RunError):
    """h fell below what a double can hold in s = log h: the body reaches the wall."""


_S_FLOOR = math.log(1e-300)  # below this exp(-s) is close to overflow (at s = -709.8)


class Term:
    """One effect: adds to the right-hand side ``out`` and the Jacobian ``J`` at state ``q``."""

    name = "term"

    def add_rhs(self, q: list, out: list) -> None:
        raise NotImplementedError

    def add_jac(self, q: list, J: np.ndarray) -> None:
        raise NotImplementedError

    def describe(self) -> str:
        return self.name


class Kinematics(Term):
    """s' = v / h and, with the spring, xi' = v - u."""

    name = "kinematics"

    def __init__(self, spring: bool):
        self.spring = spring

    def add_rhs(self, q, out):
        if q[0] < _S_FLOOR:
            raise ContactError(
                f"h = {math.exp(q[0]):.3g} < 1e-300: the body reaches the wall; the drag law does "
                "not prevent contact (Prop. 3.1 needs D >= c h^-alpha with alpha >= 1)")
        out[0] = q[1] * math.exp(-q[0])
        if self.spring:
            out[2] = q[1] - q[3]

    def add_jac(self, q, J):
        inv_h = math.exp(-q[0])
        J[0, 0] += -q[1] * inv_h
        J[0, 1] += inv_h
        if self.spring:
            J[2, 1] += 1.0
            J[2, 3] -= 1.0

    def describe(self):
        return "s' = hdot/h" + (", xi' = hdot - u" if self.spring else "")


class Spring(Term):
    """Shell v' -= (k/M) xi, inner mass u' += (k/m) xi: b(xi) = k xi / M, a b = k xi / m."""

    name = "spring"

    def __init__(self, k: float, M: float, m: float):
        self.k, self.k_M, self.k_m = k, k / M, k / m

    def add_rhs(self, q, out):
        out[1] -= self.k_M * q[2]
        out[3] += self.k_m * q[2]

    def add_jac(self, q, J):
        J[1, 2] -= self.k_M
        J[3, 2] += self.k_m

    def describe(self):
        return f"internal spring k = {self.k:g}: shell -k xi/M, inner mass +k xi/m"


class Drag(Term):
    """v' -= (mu/M_d) 𝒟 v and E' += (2 mu/m) 𝒟 v^2, 𝒟 the sum of the drag sources."""

    name = "drag"

    def __init__(self, sources: list[DragLaw], mu: float, mass: float, m: float, spring: bool):
        self.sources = tuple(sources)
        self.mu = mu
        self.c_force = mu / mass
        self.c_diss = 2.0 * mu / m
        self.xi_index = 2 if spring else None
        self.diss_index = 4 if spring else 2
        # constant sources (the far field) are summed once; one law is called directly
        self.constant = sum(law.c3 for law in sources if isinstance(law, ConstantLaw))
        laws = [law for law in sources if not isinstance(law, ConstantLaw)]
        self._laws = tuple(laws)
        self._partials = laws[0].partials if len(laws) == 1 else self._sum

    def _sum(self, s, xi):
        D = D_s = D_xi = 0.0
        for law in self._laws:
            d, d_s, d_xi = law.partials(s, xi)
            D += d
            D_s += d_s
            D_xi += d_xi
        return D, D_s, D_xi

    def evaluate(self, q) -> tuple[float, float, float]:
        s = q[0]
        xi = q[self.xi_index] if self.xi_index is not None else 0.0
        D, D_s, D_xi = self._partials(s, xi)
        D += self.constant
        if not 0.0 <= D < math.inf:  # also catches NaN
            names = " + ".join(law.name for law in self.sources)
            raise DragLawError(f"drag law `{names}` returned D = {D!r} at h = {math.exp(s):.6g}, "
                              f"xi = {xi:.6g}; a drag coefficient must be finite and >= 0.")
        return D, D_s, D_xi

    def add_rhs(self, q, out):
        D = self.evaluate(q)[0]
        v = q[1]
        out[1] -= self.c_force * D * v
        out[self.diss_index] += self.c_diss * D * v * v

    def add_jac(self, q, J):
        D, D_s, D_xi = self.evaluate(q)
        if not (math.isfinite(D_s) and math.isfinite(D_xi)):
            raise DragLawError(f"drag partials are not finite ({D_s!r}, {D_xi!r}) at "
                              f"h = {math.exp(q[0]):.6g}.")
        v, f, e, i = q[1], self.c_force, self.c_diss, self.diss_index
        J[1, 0] -= f * D_s * v
        J[1, 1] -= f * D
        J[i, 0] += e * D_s * v * v
        J[i, 1] += 2.0 * e * D * v
        if self.xi_index is not None:
            J[1, 2] -= f * D_xi * v
            J[i, 2] += e * D_xi * v * v

    def describe(self):
        return "; ".join(law.describe() for law in self.sources)


class BodyForce(Term):
    """A uniform acceleration -g = -F/(M+m) of shell and inner mass (F > 0 towards the wall)."""

    name = "body force"

    def __init__(self, F: float, M: float, m: float, spring: bool):
        self.F, self.g, self.spring = F, F / (M + m), spring

    def add_rhs(self, q, out):
        out[1] -= self.g
        if self.spring:
            out[3] -= self.g

    def add_jac(self, q, J):
        return None  # constant

    def describe(self):
        return f"body force F = {self.F:g} towards the wall (g = F/(M+m) = {self.g:g})"


@dataclass
class System:
    """The assembled right-hand side of one Problem, with what the diagnostics need."""

    problem: Problem
    layout: tuple[str, ...]
    terms: tuple[Term, ...]
    y0: np.ndarray
    scale: np.ndarray  # typical size of each component: atol = solver_rtol * scale
    g: float  # body acceleration F/(M+m) towards the wall

    def __post_init__(self):
        terms, n = self.terms, len(self.layout)

        def fun(t, y):
            q, out = y.tolist(), [0.0] * n
            try:
                for term in terms:
                    term.add_rhs(q, out)
            except RunError as problem:
                raise type(problem)(f"{problem} (at t = {t:.6g})") from None
            return out

        def jac(t, y):
            q, J = y.tolist(), np.zeros((n, n))
            for term in terms:
                term.add_jac(q, J)
            return J

        self.fun, self.jac = fun, jac

    @property
    def spring(self) -> bool:
        return len(self.layout) == len(SPRING_LAYOUT)

    def energy_parts(self, Y: np.ndarray) -> dict[str, np.ndarray]:
        """The parts of F (paper units, F = 2 E_mech / m) for states Y of shape (n, ...)."""
        p, g = self.problem, self.g
        a = p.a
        h = np.exp(Y[0])
        if self.spring:
            xi = Y[2]
            return {"shell": a * Y[1] ** 2, "inner": Y[3] ** 2, "spring": p.k / p.m * xi**2,
                    "potential": 2.0 * g * ((1.0 + a) * h - xi), "dissipated": Y[4]}
        zero = np.zeros_like(h)
        return {"shell": a * Y[1] ** 2, "inner": Y[1] ** 2, "spring": zero,
                "potential": 2.0 * g * (1.0 + a) * h, "dissipated": Y[2]}

    def explain(self) -> list[tuple[str, str]]:
        """(term, description) for every term that runs."""
        return [(term.name, term.describe()) for term in self.terms]


def assemble(problem: Problem) -> System:
    """Build the right-hand side, Jacobian, initial state and scales of ``problem``."""
    p, fx = problem, problem.effects
    spring = fx.spring
    terms: list[Term] = [Kinematics(spring)]
    if spring:
        terms.append(Spring(p.k, p.M, p.m))
    mass = p.M if spring else p.M + p.m
    terms.append(Drag(p.drag_sources(), p.mu, mass, p.m, spring))
    if fx.body_force != 0.0:
        terms.append(BodyForce(fx.body_force, p.M, p.m, spring))
    g = fx.body_force / (p.M + p.m)
    s0 = math.log(p.h0)
    if spring:
        y0 = np.array([s0, p.hdot0, p.xi0, p.hdot0 - p.xidot0, 0.0])
    else:
        y0 = np.array([s0, p.hdot0, 0.0])
    return System(problem=p, layout=SPRING_LAYOUT if spring else RIGID_LAYOUT,
                  terms=tuple(terms), y0=y0, scale=_scales(p, spring, g), g=g)


def _scales(p: Problem, spring: bool, g: float) -> np.ndarray:
    """Component scales from the energy available to the run (F units).

    F_avail bounds (1 + a) v^2, u^2 and (k/m) xi^2 by the identity (EE); the
    body force can add at most 2 |g| ((1 + a) h0 + |xi0|). So v and u scale
    like V = sqrt(F_avail / (1 + a)), xi like sqrt(F_avail m / k), s like 1
    (an error in s is a relative error in h).
    """
    a = p.a
    if spring:
        F = (p.hdot0 - p.xidot0) ** 2 + a * p.hdot0**2 + p.k / p.m * p.xi0**2
    else:
        F = (1.0 + a) * p.hdot0**2
    F += 2.0 * abs(g) * ((1.0 + a) * p.h0 + abs(p.xi0))
    F = max(F, (1.0 + a) * (p.h0 / p.t_end) ** 2)  # a body at rest: a geometric scale
    V = math.sqrt(F / (1.0 + a))
    if spring:
        return np.array([1.0, V, math.sqrt(F * p.m / p.k), V, F])
    return np.array([1.0, V, F])

"""Assemble a Problem into a right-hand side, its Jacobian and its energy.

State (integrated in s = log h, so that h = exp(s) > 0 always):

    with the spring   y = (s, v, xi, u, E)     v = hd, u = hd - xid (inner-mass velocity)
    rigid body        y = (s, v, E)

and E = 2 a mu int_0^t D hd^2 dt is the dissipation of the energy identity
(EE) in the proof of Prop. 3.1. In these variables (a = M/m, g = F/(M+m)):

    s'  = v / h                                   (kinematics)
    xi' = v - u                                   (kinematics, spring only)
    v'  = -(k/M) xi - (mu/M_d) D v - g            (spring, drag, body force)
    u'  =  (k/m) xi                - g            (spring, body force)
    E'  = (2 mu/m) D v^2                          (drag)

with M_d = M (spring) or M + m (rigid), and D the drag coefficient of the laws
(the paper's 𝒟; its (gf) writes D for 𝒟/M, the factor 1/M_d here). The
inner-mass velocity u is used instead of xid because the drag does not enter
its equation: the stiff term sits in v' alone and F is a sum of squares,

    F = u^2 + a v^2 + (k/m) xi^2 + 2 g ((1 + a) h - xi),     F + E = F(0),

(rigid: F = (1 + a) v^2 + 2 g (1 + a) h). F is twice the mechanical energy over m.

Each effect is a small term object adding its part to the right-hand side and
to the Jacobian; only the terms of the declared effects are assembled. Terms
find their components by name in the layout (``STATE_LAYOUTS``), never by
number, and :func:`assemble` records for every effect whether it runs and why
(``System.effects``), so that nothing downstream decides it again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .laws import ConstantLaw, DragLaw
from .model import Problem

__all__ = ["CONTACT_H", "ContactError", "DragLawError", "EffectState", "RunError",
           "STATE_LAYOUTS", "REACHES_THE_WALL", "System", "assemble",
           "contact_message"]

SPRING_LAYOUT = ("s", "v", "xi", "u", "E")  # state with the spring: log h, hd, xi, hd - xid, E
RIGID_LAYOUT = ("s", "v", "E")  # rigid body: log h, hd, E
STATE_LAYOUTS = {True: SPRING_LAYOUT, False: RIGID_LAYOUT}  # with the spring? -> layout
CONTACT_H = 1e-300  # a gap below this is contact: exp(-s) nears overflow (at s = -709.8)
CONTACT_S = math.log(CONTACT_H)


class RunError(ArithmeticError):
    """A run cannot go on (the driver turns it into a failed run with this message)."""


class DragLawError(RunError):
    """The drag law gave a negative or non-finite value during a run."""


class ContactError(RunError):
    """h fell below CONTACT_H: the body reaches the wall."""


REACHES_THE_WALL = "the body reaches the wall"  # in the message of every run that does


def contact_message(h: float) -> str:
    """What a run that reaches the wall says (the right-hand side and the driver)."""
    return (f"h = {h:.3g} < {CONTACT_H:g}: {REACHES_THE_WALL}; the drag law does not "
            "prevent contact (Prop. 3.1 needs D >= c h^-alpha with alpha >= 1)")


@dataclass(frozen=True)
class EffectState:
    """Whether an effect (a field of :class:`~dragkit.ode.model.Effects`) runs, and why."""

    effect: str  # spring, shape_coupling, farfield, body_force
    term: str  # the name shown to a reader
    on: bool
    detail: str


class Term:
    """One term: adds to the right-hand side ``out`` and the Jacobian ``J`` at state ``q``.

    ``effect`` names the field of :class:`~dragkit.ode.model.Effects` that switches
    the term on (None for the terms every run has: kinematics, drag).
    """

    name = "term"
    effect: str | None = None

    def add_rhs(self, q: list, out: list) -> None:
        raise NotImplementedError

    def add_jac(self, q: list, J: np.ndarray) -> None:
        raise NotImplementedError

    def describe(self) -> str:
        return self.name


class Kinematics(Term):
    """s' = v / h and, with the spring, xi' = v - u."""

    name = "kinematics"

    def __init__(self, layout: tuple[str, ...]):
        self.s, self.v = layout.index("s"), layout.index("v")
        self.spring = "xi" in layout
        if self.spring:
            self.xi, self.u = layout.index("xi"), layout.index("u")

    def add_rhs(self, q, out):
        s, v = q[self.s], q[self.v]
        if s < CONTACT_S:
            raise ContactError(contact_message(math.exp(s)))
        out[self.s] = v * math.exp(-s)
        if self.spring:
            out[self.xi] = v - q[self.u]

    def add_jac(self, q, J):
        inv_h = math.exp(-q[self.s])
        J[self.s, self.s] += -q[self.v] * inv_h
        J[self.s, self.v] += inv_h
        if self.spring:
            J[self.xi, self.v] += 1.0
            J[self.xi, self.u] -= 1.0

    def describe(self):
        return "s' = hdot/h" + (", xi' = hdot - u" if self.spring else "")


class Spring(Term):
    """Shell v' -= (k/M) xi, inner mass u' += (k/m) xi: b(xi) = k xi / M, a b = k xi / m."""

    name = "spring"
    effect = "spring"

    def __init__(self, k: float, M: float, m: float, layout: tuple[str, ...]):
        self.k, self.k_M, self.k_m = k, k / M, k / m
        self.v, self.xi, self.u = (layout.index(name) for name in ("v", "xi", "u"))

    def add_rhs(self, q, out):
        out[self.v] -= self.k_M * q[self.xi]
        out[self.u] += self.k_m * q[self.xi]

    def add_jac(self, q, J):
        J[self.v, self.xi] -= self.k_M
        J[self.u, self.xi] += self.k_m

    def describe(self):
        return f"internal spring k = {self.k:g}: shell -k xi/M, inner mass +k xi/m"


class Drag(Term):
    """v' -= (mu/M_d) D v and E' += (2 mu/m) D v^2, D the sum of the drag sources."""

    name = "drag"

    def __init__(self, sources: list[DragLaw], mu: float, mass: float, m: float,
                 layout: tuple[str, ...]):
        self.sources = tuple(sources)
        self.mu = mu
        self.c_force = mu / mass
        self.c_diss = 2.0 * mu / m
        self.s, self.v, self.diss_index = (layout.index(name) for name in ("s", "v", "E"))
        self.xi_index = layout.index("xi") if "xi" in layout else None
        # constant sources (the far field) are summed once; one law is called directly
        self.constant = sum(law.c3 for law in sources if isinstance(law, ConstantLaw))
        laws = [law for law in sources if not isinstance(law, ConstantLaw)]
        self._laws = tuple(laws)
        self._partials = laws[0].log_partials if len(laws) == 1 else self._sum

    def _sum(self, s, xi):
        D = D_s = D_xi = 0.0
        for law in self._laws:
            d, d_s, d_xi = law.log_partials(s, xi)
            D += d
            D_s += d_s
            D_xi += d_xi
        return D, D_s, D_xi

    def evaluate(self, q) -> tuple[float, float, float]:
        s = q[self.s]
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
        v = q[self.v]
        out[self.v] -= self.c_force * D * v
        out[self.diss_index] += self.c_diss * D * v * v

    def add_jac(self, q, J):
        D, D_s, D_xi = self.evaluate(q)
        if not (math.isfinite(D_s) and math.isfinite(D_xi)):
            raise DragLawError(f"drag partials are not finite ({D_s!r}, {D_xi!r}) at "
                              f"h = {math.exp(q[self.s]):.6g}.")
        s, v, x, i = self.s, self.v, self.xi_index, self.diss_index
        f, e, hd = self.c_force, self.c_diss, q[self.v]
        J[v, s] -= f * D_s * hd
        J[v, v] -= f * D
        J[i, s] += e * D_s * hd * hd
        J[i, v] += 2.0 * e * D * hd
        if x is not None:
            J[v, x] -= f * D_xi * hd
            J[i, x] += e * D_xi * hd * hd

    def describe(self):
        return "; ".join(law.describe() for law in self.sources)


class BodyForce(Term):
    """A uniform acceleration -g = -F/(M+m) of shell and inner mass (F > 0 towards the wall)."""

    name = "body force"
    effect = "body_force"

    def __init__(self, F: float, M: float, m: float, layout: tuple[str, ...]):
        self.F, self.g = F, F / (M + m)
        self.accelerated = tuple(layout.index(name) for name in ("v", "u") if name in layout)

    def add_rhs(self, q, out):
        for i in self.accelerated:
            out[i] -= self.g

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
    effects: tuple[EffectState, ...] = ()  # every effect: on or off, and why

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
        return "xi" in self.layout

    def component(self, Y: np.ndarray, name: str) -> np.ndarray:
        """The named component of states Y (n, ...): s, v, xi, u, E; u = v and xi = 0 if rigid."""
        if name in self.layout:
            return Y[self.layout.index(name)]
        # a rigid body moves as one: the inner mass has the shell's velocity, xi = 0
        return {"u": Y[self.layout.index("v")], "xi": np.zeros_like(Y[0])}[name]

    def energy_parts(self, Y: np.ndarray) -> dict[str, np.ndarray]:
        """The parts of F (paper units, F = 2 E_mech / m) for states Y of shape (n, ...)."""
        p, g = self.problem, self.g
        a = p.a
        h, v, xi, u = (self.component(Y, name) for name in ("s", "v", "xi", "u"))
        h = np.exp(h)
        return {"shell": a * v**2, "inner": u**2, "spring": p.k / p.m * xi**2,
                "potential": 2.0 * g * ((1.0 + a) * h - xi),
                "dissipated": self.component(Y, "E")}

    def explain(self) -> list[dict]:
        """Rows {term, state, detail, effect}: the terms every run has, then every effect.

        The terms describe themselves; an effect that is off says why (recorded by
        :func:`assemble`, where it was decided).
        """
        rows = [{"term": term.name, "state": "on", "detail": term.describe(), "effect": None}
                for term in self.terms if term.effect is None]
        return rows + [{"term": fx.term, "state": "on" if fx.on else "off", "detail": fx.detail,
                        "effect": fx.effect} for fx in self.effects]


def assemble(problem: Problem) -> System:
    """Build the right-hand side, Jacobian, initial state and scales of ``problem``."""
    p, fx = problem, problem.effects
    layout = STATE_LAYOUTS[fx.spring]
    terms: list[Term] = [Kinematics(layout)]
    effects = []
    spring = Spring(p.k, p.M, p.m, layout) if fx.spring else None
    effects.append(_state("spring", "spring", spring,
                          "rigid body of mass M + m (2 states; Lemma 2.2)"))
    terms += [spring] if spring else []
    mass = p.M if fx.spring else p.M + p.m
    terms.append(Drag(p.drag_sources(), p.mu, mass, p.m, layout))
    effects.append(EffectState("shape_coupling", "shape coupling", p.coupled,
                               p.coupling_detail()))
    effects.append(EffectState("farfield", "far field", p.farfield_on,
                               f"c3 = {p.c3:g} " + ("added to the wall drag" if p.farfield_on
                                                    else "not added")))
    force = BodyForce(fx.body_force, p.M, p.m, layout) if fx.body_force != 0.0 else None
    effects.append(_state("body_force", "body force", force, "effects.body_force = 0"))
    terms += [force] if force else []
    g = fx.body_force / (p.M + p.m)
    start = {"s": math.log(p.h0), "v": p.hdot0, "xi": p.xi0, "u": p.hdot0 - p.xidot0, "E": 0.0}
    y0 = np.array([start[name] for name in layout])
    scale = _scales(p)
    return System(problem=p, layout=layout, terms=tuple(terms), y0=y0,
                  scale=np.array([scale[name] for name in layout]), g=g, effects=tuple(effects))


def _state(effect: str, name: str, term: Term | None, off: str) -> EffectState:
    return EffectState(effect, name, term is not None, term.describe() if term else off)


def _scales(p: Problem) -> dict[str, float]:
    """Component scales from the energy available to the run (F units), by name.

    F_avail (:meth:`Problem.energy_scale`) bounds (1 + a) v^2, u^2 and (k/m) xi^2 by the
    identity (EE). So v and u scale like V = sqrt(F_avail / (1 + a)), xi like
    sqrt(F_avail m / k), s like 1 (an error in s is a relative error in h).
    """
    a = p.a
    F = p.energy_scale()
    V = math.sqrt(F / (1.0 + a))
    xi = math.sqrt(F * p.m / p.k) if p.effects.spring else 0.0
    return {"s": 1.0, "v": V, "xi": xi, "u": V, "E": F}

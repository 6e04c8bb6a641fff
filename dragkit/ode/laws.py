"""Drag sources: the laws D(h, xi) the reduced model can run with.

Every law returns D, the drag coefficient per unit viscosity: the fluid force
on the shell is -mu D(h, xi) hdot. This is the D of the whole package (the FEM
drag, the tables) and the 𝒟 of the paper's §2.2.2; the system (gf) of §3.1
writes D for 𝒟/M, and :mod:`dragkit.ode.system` divides by the mass itself.

Two evaluations, in plain floats at one point:

    law.log_partials(s, xi) -> (D, dD/ds, dD/dxi)    s = log h: the integrator's hot path
    law.partials(h, xi)     -> (D, dD/dh, dD/dxi)    the convention of the tables

and ``law(h, xi)`` evaluates D on numpy arrays (for probes and plots).

Laws (registry ``LAWS``: name -> :class:`LawEntry`)
---------------------------------------------------
paper        c1 h^(-c2 xi - 3/2)              §4.1 (the far-field c3 is a separate term)
d1           h^(-c xi - 3/2)                   Remark 3.4, eq. (drag_exponent_xi)
d2           h^(-max(xi, 0) - 1)              Remark 3.4; kinked at xi = 0, see D2Law
power        prefactor h^exponent             any power law
lubrication  the Reynolds power law of g = h + gamma r^(1+alpha), from dragkit.lubrication
table        a drag table object (protocol below), extrapolated outside its range
callable     any Python function D(h, xi), optionally with a ``partials`` method
constant     c3 (the far-field Stokes drag)

Each entry names the parameters a scene file gives the law and their kinds,
and the parameters that act only through the shape coupling (c2, c): the
scene layer builds its validation from the entries, nothing is listed twice.

Overflow shows up as OverflowError from ``math.exp``; the driver turns it,
and a negative or non-finite value, into a failed run with a message.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..errors import InputError, check_choice, check_finite, check_nonnegative, check_positive

__all__ = [
    "LAWS", "CallableLaw", "ConstantLaw", "D1Law", "D2Law", "DragLaw", "FrozenShape",
    "LawEntry", "LubricationLaw", "PaperLaw", "PowerLaw", "TableLaw", "lubrication_law",
    "make_law", "probe_law",
]

_FD_STEP_S = 1e-6  # finite-difference step in s = log h for callables without partials
_FD_STEP_XI = 1e-7  # finite-difference step in xi (|xi| ~ 1e-2 in the paper's runs)


class DragLaw:
    """Base class: a drag coefficient 𝒟(h, xi) >= 0 per unit viscosity."""

    name = "drag"
    depends_on_xi = True

    def log_partials(self, s: float, xi: float) -> tuple[float, float, float]:
        """(D, dD/ds, dD/dxi) at h = exp(s), in floats: the integrator's hot path."""
        raise NotImplementedError

    def partials(self, h: float, xi: float) -> tuple[float, float, float]:
        """(D, dD/dh, dD/dxi) at (h, xi), in floats: the convention of the tables."""
        D, D_s, D_xi = self.log_partials(math.log(h), xi)
        return D, D_s / h, D_xi

    def __call__(self, h, xi):
        """D on arrays (broadcast), through ``partials`` unless a subclass vectorises it."""
        h, xi = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        flat = [self.log_partials(math.log(a), b)[0] for a, b in zip(h.ravel(), xi.ravel())]
        return np.reshape(flat, h.shape)

    def describe(self) -> str:
        return self.name


class PaperLaw(DragLaw):
    """𝒟 = c1 h^(-c2 xi - 3/2) (paper §4.1, without the far-field c3).

    c2 > 0 couples the shape to the drag: a compressed shell (xi > 0) is flatter
    and feels a stronger drag near the wall. c2 = 0 is the rigid shell.

    >>> law = PaperLaw(c1=0.1, c2=20.0)
    >>> [round(v, 12) for v in law.log_partials(0.0, 0.01)]  # at h = 1: D = c1, dD/ds = -1.7 c1
    [0.1, -0.17, -0.0]
    """

    name = "paper"

    def __init__(self, c1: float, c2: float):
        self.c1 = check_nonnegative("c1", c1)
        self.c2 = check_nonnegative("c2", c2, "c2 >= 0 keeps D non-decreasing in xi (D.4).")
        self.depends_on_xi = self.c2 != 0.0

    def log_partials(self, s, xi):
        p = -self.c2 * xi - 1.5
        D = self.c1 * math.exp(p * s)
        return D, p * D, -self.c2 * s * D

    def __call__(self, h, xi):
        return self.c1 * np.asarray(h, float) ** (-self.c2 * np.asarray(xi, float) - 1.5)

    def describe(self):
        return f"paper: c1 h^(-c2 xi - 3/2), c1 = {self.c1:g}, c2 = {self.c2:g}"


class D1Law(PaperLaw):
    """d1 = h^(-c xi - 3/2) of Remark 3.4 (the paper law with c1 = 1)."""

    name = "d1"

    def __init__(self, c: float):
        super().__init__(c1=1.0, c2=c)
        self.c = self.c2

    def describe(self):
        return f"d1: h^(-c xi - 3/2), c = {self.c:g}"


class D2Law(DragLaw):
    """d2 = h^(-max(xi, 0) - 1) of Remark 3.4.

    d2 is Lipschitz but not differentiable at xi = 0. The Jacobian uses the
    one-sided derivative from xi <= 0 there (dD/dxi = 0 at xi = 0 exactly,
    -log(h) D for xi > 0). Newton's method only needs an approximate Jacobian,
    and each side's derivative is exact on its side; the step-size control
    absorbs the loss of smoothness at the crossings (tests/test_ode_laws.py).
    """

    name = "d2"

    def log_partials(self, s, xi):
        if xi > 0.0:
            p = -xi - 1.0
            D = math.exp(p * s)
            return D, p * D, -s * D
        D = math.exp(-s)
        return D, -D, 0.0

    def __call__(self, h, xi):
        return np.asarray(h, float) ** (-np.maximum(np.asarray(xi, float), 0.0) - 1.0)

    def describe(self):
        return "d2: h^(-max(xi, 0) - 1) (one-sided xi-derivative at the kink xi = 0)"


class PowerLaw(DragLaw):
    """𝒟 = prefactor h^exponent, independent of xi.

    >>> PowerLaw(2.0, -1.0).log_partials(0.0, 0.3)
    (2.0, -2.0, 0.0)
    """

    name = "power"
    depends_on_xi = False

    def __init__(self, prefactor: float, exponent: float, label: str = "power"):
        self.prefactor = check_positive("prefactor", prefactor)
        self.exponent = check_finite("exponent", exponent)
        self.name = label

    def log_partials(self, s, xi):
        D = self.prefactor * math.exp(self.exponent * s)
        return D, self.exponent * D, 0.0

    def __call__(self, h, xi):
        h, _ = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        return self.prefactor * h**self.exponent

    def describe(self):
        return f"{self.name}: {self.prefactor:.6g} h^({self.exponent:.6g})"


class ConstantLaw(PowerLaw):
    """𝒟 = c3: the far-field Stokes drag of the body (paper §4.1)."""

    def __init__(self, c3: float):
        super().__init__(prefactor=c3, exponent=0.0, label="far field")
        self.c3 = self.prefactor

    def log_partials(self, s, xi):
        return self.c3, 0.0, 0.0

    def describe(self):
        return f"far field: c3 = {self.c3:g}"


class LubricationLaw(PowerLaw):
    """The Reynolds drag D_lub = prefactor h^exponent of g = h + gamma r^(1+alpha) (§2.3.2).

    The closed form comes from ``dragkit.lubrication``, imported here so that the
    reduced model does not need it unless this law is used (tests/test_ode_laws.py
    checks it against 6 pi R^2/h and 3 sqrt(2) pi (R/h)^(3/2), eq. (eq:drag2)).
    """

    def __init__(self, alpha: float, gamma: float, dim: int):
        from .. import lubrication  # lazy: only this law needs it

        check_choice("dim", str(dim), {"2", "3"})
        self.alpha, self.gamma, self.dim = alpha, gamma, int(dim)
        super().__init__(lubrication.power_law_prefactor(alpha, gamma, self.dim),
                         lubrication.lubrication_exponent(alpha, self.dim), label="lubrication")


def lubrication_law(alpha: float, gamma: float, dim: int) -> LubricationLaw:
    """The Reynolds drag of g = h + gamma r^(1+alpha) as a law (see :class:`LubricationLaw`)."""
    return LubricationLaw(alpha, gamma, dim)


class DragTable(Protocol):
    """What ``TableLaw`` needs from a table (``dragkit.tables.load_table`` returns one)."""

    h_range: tuple[float, float]
    xi_range: tuple[float, float]

    def __call__(self, h, xi): ...

    def partials(self, h, xi): ...


class TableLaw(DragLaw):
    """A tabulated drag D(h, xi), extended outside the table's range.

    Inside ``h_range`` x ``xi_range`` the table's own interpolant is used.
    Outside, by design (near contact h leaves every FEM table):

    * xi is clamped to ``xi_range`` (dD/dxi = 0 outside);
    * below h_lo the drag continues as the power law with the local log-log
      slope of the table at h_lo: D = D(h_lo) (h/h_lo)^p, p = h_lo D_h / D;
    * above h_hi the drag is held at D(h_hi) (the far field is constant).

    D is continuous across every edge. Below h_lo its partials are continuous
    too (the power law takes the table's slope and xi-derivative at h_lo); above
    h_hi dD/ds jumps to 0 (D is held), and outside the xi range dD/dxi jumps to
    0 (xi is clamped). The integrator's step control absorbs these kinks, as it
    does d2's (tests/test_ode_laws.py).
    """

    name = "table"

    def __init__(self, table: DragTable, source: str = "table"):
        self.table = table
        self.source = source
        h_lo, h_hi = (float(v) for v in table.h_range)
        xi_lo, xi_hi = (float(v) for v in table.xi_range)
        if not 0.0 < h_lo < h_hi:
            raise InputError(f"table {source}: `h_range` must be 0 < low < high; "
                             f"got {table.h_range}.")
        if not xi_lo <= xi_hi:
            raise InputError(f"table {source}: `xi_range` must be low <= high; "
                             f"got {table.xi_range}.")
        self.h_range, self.xi_range = (h_lo, h_hi), (xi_lo, xi_hi)
        self._s_lo, self._s_hi = math.log(h_lo), math.log(h_hi)

    def _inside(self, h, xi) -> tuple[float, float, float]:
        D, D_h, D_xi = self.table.partials(h, xi)
        return float(D), float(D_h) * h, float(D_xi)

    def log_partials(self, s, xi):
        xi_lo, xi_hi = self.xi_range
        clamped = min(max(xi, xi_lo), xi_hi)
        outside_xi = clamped != xi
        if s < self._s_lo:
            return self._below(s, clamped, outside_xi)
        if s > self._s_hi:
            D, _, Dx = self._inside(self.h_range[1], clamped)
            return D, 0.0, 0.0 if outside_xi else Dx
        D, Ds, Dx = self._inside(math.exp(s), clamped)
        return D, Ds, 0.0 if outside_xi else Dx

    def _slope(self, xi: float) -> tuple[float, float, float, float]:
        """(D, dD/ds, dD/dxi, p) at h_lo, p = dlogD/dlogh the log-log slope there."""
        D0, Ds0, Dx0 = self._inside(self.h_range[0], xi)
        return D0, Ds0, Dx0, (Ds0 / D0 if D0 > 0.0 else 0.0)

    def _below(self, s: float, xi: float, outside_xi: bool) -> tuple[float, float, float]:
        D0, _, Dx0, p = self._slope(xi)
        scale = math.exp(p * (s - self._s_lo))
        D = D0 * scale
        if outside_xi:
            return D, p * D, 0.0
        # dD/dxi = D0'(xi) scale + D (s - s_lo) p'(xi); p' by a central difference at h_lo.
        xi_lo, xi_hi = self.xi_range
        up, down = min(xi + _FD_STEP_XI, xi_hi), max(xi - _FD_STEP_XI, xi_lo)
        dp = (self._slope(up)[3] - self._slope(down)[3]) / (up - down) if up > down else 0.0
        return D, p * D, Dx0 * scale + D * (s - self._s_lo) * dp

    def describe(self):
        (h_lo, h_hi), (x_lo, x_hi) = self.h_range, self.xi_range
        return (f"table {self.source}: h in [{h_lo:g}, {h_hi:g}], xi in [{x_lo:g}, {x_hi:g}] "
                "(power-law below, constant above, xi clamped)")


class CallableLaw(DragLaw):
    """Any Python function D(h, xi) >= 0.

    If the function has a ``partials(h, xi) -> (D, dD/dh, dD/dxi)`` method it
    is used for the Jacobian; otherwise central differences in (s, xi) are.
    """

    def __init__(self, function: Callable, name: str | None = None, depends_on_xi: bool = True):
        if not callable(function):
            raise InputError(f"`drag` must be callable as D(h, xi); got {function!r}.")
        self.function = function
        self.name = name or getattr(function, "__name__", "callable")
        self.depends_on_xi = depends_on_xi
        self._partials = getattr(function, "partials", None)

    def log_partials(self, s, xi):
        h = math.exp(s)
        if self._partials is not None:
            D, D_h, D_xi = self._partials(h, xi)
            return float(D), float(D_h) * h, float(D_xi)
        f = self.function
        D = float(f(h, xi))
        ds, dx = _FD_STEP_S, _FD_STEP_XI
        D_s = (float(f(math.exp(s + ds), xi)) - float(f(math.exp(s - ds), xi))) / (2 * ds)
        D_xi = 0.0
        if self.depends_on_xi:
            D_xi = (float(f(h, xi + dx)) - float(f(h, xi - dx))) / (2 * dx)
        return D, D_s, D_xi

    def __call__(self, h, xi):
        h, xi = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        return np.reshape([float(self.function(a, b)) for a, b in zip(h.ravel(), xi.ravel())],
                          h.shape)

    def describe(self):
        how = "analytic partials" if self._partials is not None else "finite-difference Jacobian"
        return f"callable {self.name} ({how})"


class FrozenShape(DragLaw):
    """A law evaluated at xi = 0: the shape-drag coupling switched off (rigid shell)."""

    depends_on_xi = False

    def __init__(self, law: DragLaw):
        self.law = law
        self.name = law.name

    def log_partials(self, s, xi):
        D, D_s, _ = self.law.log_partials(s, 0.0)
        return D, D_s, 0.0

    def __call__(self, h, xi):
        h, _ = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        return self.law(h, np.zeros_like(h))

    def describe(self):
        return f"{self.law.describe()} at xi = 0 (shape coupling off)"


@dataclass(frozen=True)
class LawEntry:
    """A registered law: its factory, and what a scene file gives it.

    ``parameters`` maps each scene key to its kind: "number", "positive",
    "nonnegative", "dim" (2 or 3) or "table" (a table file, loaded by the scene
    layer into the factory's ``table`` and ``source``). ``coupling`` lists the
    parameters that act only through the shape coupling (the xi dependence).
    ``scene`` is False for laws a scene file cannot name (a Python callable; the
    constant, which scenes give as ``drag.c3`` with the far-field effect).
    """

    factory: Callable[..., DragLaw]
    summary: str
    parameters: Mapping[str, str] = field(default_factory=dict)
    coupling: tuple[str, ...] = ()
    scene: bool = True


LAWS: dict[str, LawEntry] = {
    "paper": LawEntry(PaperLaw, "c1 h^(-c2 xi - 3/2) (+ c3), paper §4.1",
                      {"c1": "nonnegative", "c2": "nonnegative"}, coupling=("c2",)),
    "d1": LawEntry(D1Law, "h^(-c xi - 3/2), Remark 3.4", {"c": "nonnegative"},
                   coupling=("c",)),
    "d2": LawEntry(D2Law, "h^(-max(xi, 0) - 1), Remark 3.4"),
    "power": LawEntry(PowerLaw, "prefactor h^exponent",
                      {"prefactor": "positive", "exponent": "number"}),
    "lubrication": LawEntry(LubricationLaw, "Reynolds drag of g = h + gamma r^(1+alpha)",
                            {"alpha": "positive", "gamma": "positive", "dim": "dim"}),
    "table": LawEntry(TableLaw, "a drag table file (path relative to the scene file)",
                      {"file": "table"}),
    "callable": LawEntry(CallableLaw, "any Python function D(h, xi)", scene=False),
    "constant": LawEntry(ConstantLaw, "the far-field constant c3", scene=False),
}


def make_law(name: str, **params) -> DragLaw:
    """Build a registered law by name, e.g. ``make_law("paper", c1=0.1, c2=20)``."""
    check_choice("law", name, LAWS)
    return LAWS[name].factory(**params)


def probe_law(law: DragLaw, h_values, xi_values) -> None:
    """Raise InputError at the first grid point where 𝒟 or a partial is negative or not finite.

    This runs the scalar code path that the integrator runs. The message names
    the law, the point and the value.
    """
    for h in np.asarray(h_values, float).ravel():
        for xi in np.asarray(xi_values, float).ravel():
            try:
                D, D_s, D_xi = law.log_partials(math.log(h), float(xi))
            except (OverflowError, ZeroDivisionError, ValueError) as problem:
                raise InputError(
                    f"drag law `{law.name}` failed at h = {h:.3g}, xi = {xi:.3g}: {problem}."
                ) from None
            if not (math.isfinite(D) and D >= 0.0):
                raise InputError(
                    f"drag law `{law.name}` returned D = {D!r} at h = {h:.3g}, xi = {xi:.3g}; "
                    "a drag coefficient must be finite and >= 0."
                )
            if not (math.isfinite(D_s) and math.isfinite(D_xi)):
                raise InputError(
                    f"drag law `{law.name}` has non-finite partials ({D_s!r}, {D_xi!r}) at "
                    f"h = {h:.3g}, xi = {xi:.3g}."
                )

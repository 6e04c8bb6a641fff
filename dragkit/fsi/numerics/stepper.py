"""One time step of the full model: predictor, conforming fluid mesh, monolithic Newton.

The integrator is the solid's energy-conserving implicit midpoint rule with a discrete
gradient (:mod:`dragkit.solid.solid`): it dissipates nothing itself, so the energy the
run loses is the fluid's, 2 mu int |D v|^2 over time (:mod:`.coupled`). With the solid's
``damping`` > 0 it is the damped rule of that module, whose own loss of each step is
computed exactly and accumulated apart (``State.damped``). The fluid is
quasi-static Stokes on a mesh that conforms to the interface at the step's midpoint
configuration X + (u_n + u_(n+1))/2 (second order in dt, like the rule itself):

1. predict u_(n+1) by the quadratic through the last three accepted displacements,
   u_n + dt w_n + dt (dt + dt_(n-1)) a_n / 2 (w_n the mean velocity of the last step, a_n
   the second divided difference; the first step uses v_0). Not u_n + dt v_n +
   dt^2 a_n / 2: the midpoint rule's end-of-step velocity zigzags in the undamped stiff
   modes, and that predictor amplified them by (omega dt)^2 into interfaces too wiggly to
   mesh (measured at resolution 1: 770 rejected steps, 80 % of them inverted curved cells on
   a predicted interface whose edges had sagitta 0.3-1.3 of their length, the accepted
   ones 0.015);
2. mesh the fluid around the predicted midpoint interface (:mod:`dragkit.meshing.interface`:
   a new gmsh mesh when the driver asks for one (``fresh``, after each checkpoint), else
   the chain's last new mesh moved there, unless the interface has moved too far from it; a
   quasi-static fluid carries no state between meshes) and solve the coupled step by Newton
   (the plain pass);
3. if the midpoint interface so found differs from the meshed one by more than
   ``geometry_tol`` of the local gap (the driver's rule per resolution), take a Newton step
   of the geometry iteration on the same mesh: the coupled solve with the fluid's force
   continued to first order from the meshed interface to the step's own, by the film
   pressure's follower stiffness (:mod:`.follower`); move the mesh onto its result
   (:func:`~dragkit.meshing.interface.moved_mesh`: the same cells, so the same sparsity
   patterns; a new gmsh mesh if the move is too large or inverts a cell) and repeat, ending
   always with a plain pass within the tolerance. A step after one that needed the Newton
   step begins with it, from that step's film pressure (``State.surface_pressure``).
   Why Newton and not the fixed point relaxed by Aitken's method (Irons & Tuck 1969): near
   contact that map has eigenvalues well below -1 in the film trapped at the axis (the
   pressure on a moving surface), so relaxation needs many passes and small steps, where
   the Newton step converges in one or two. The mismatch left is a force error from
   node to node, which the undamped stiff modes of the surface carry on: the tolerance must
   be tight (driver.GEOMETRY_TOL).

The energy identity holds exactly on whichever mesh is used (the interface velocity is
the solid's), so the geometry iteration only decides accuracy, never energy; the Newton
step's first-order force is no part of an accepted step, which is always a plain pass. Each pass
starts the fluid's unknowns from zero: they enter linearly, so Newton's first iteration
finds them whatever the start (measured: carrying the last pass's fluid over, as a guess,
left the Newton iterations and factorizations of 12 near-contact steps unchanged, 355
and 153). With fluid_inertia the fluid's velocity at t_n is part of the state,
carried onto every new mesh; with fluid_convection it is also the advecting velocity of the
step's convective term (:mod:`.convection`: w = 0, the carried field is Eulerian).
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, fields

import numpy as np
import scipy.sparse as sp

from ...errors import InputError, SolverError, UnresolvedGapError
from ...meshing import MeshSizing, symmetry_name
from ...meshing.interface import MOVE_LIMIT, Container, fluid_mesh, moved_mesh
from .convection import advecting_field, convection_matrix
from .coupled import Coupling, StepError, solve_step
from .fluid import FluidBlocks, assemble_fluid
from .follower import follower_stiffness
from .transfer import FluidField, evaluate

MAX_GEOMETRY_PASSES = 6
NEWTON_CHECK = 0.1  # a geometric Newton step that moved the interface by less (of the gap)
#                     is checked by the plain pass on the next mesh
# A step begun on the chain's mesh moves it only while no interface node has left its place in
# that mesh by more than this fraction of its gap (the sizes then stay near the gap rule's).
# Measured on the N = 2 run at mu = 1e-3 (a ball mesh refined by hand at the rim, surface growth
# 0.015, before run.adapt), against a new mesh at every step (h_min 2.17742e-5): 0.25, 0.1, 0.05
# gave h_min +0.51 %, +0.19 %, +0.04 % with 363, 642 and 1065 new meshes in ~2300 steps; the
# restitution agreed to 1e-6 throughout.
CARRY_LIMIT = 0.05


@dataclass
class State:
    """The solid's state after an accepted step (meridian energies)."""

    t: float
    y: np.ndarray  # [u, p_s]
    v: np.ndarray  # velocity (displacement dofs)
    a: np.ndarray  # acceleration of the quadratic through the last displacements (predictor)
    dissipated: float  # int_0^t mu v^T A v dt (meridian)
    w: np.ndarray | None = None  # mean velocity (u_n - u_(n-1)) / dt of the last step
    last_dt: float = 0.0  # that step's size
    fluid: FluidField | None = None  # fluid_inertia: the fluid velocity at t (None: at rest)
    fluid_kinetic: float = 0.0  # its kinetic energy (meridian)
    transfer: float = 0.0  # sum of the kinetic-energy defects of carrying it between meshes
    numerical: float = 0.0  # backward Euler's dissipation of the fluid's kinetic energy
    convected: float = 0.0  # fluid_convection: kinetic energy carried out through the interface
    dv: np.ndarray | None = None  # v_n - v_(n-1), the damped rule's lag (solid damping > 0)
    damped: float = 0.0  # the damped rule's own dissipation so far (meridian)
    # the fluid's pressure at the interface vertices after a step whose geometry needed the
    # Newton correction (None: the next step begins with the plain pass; see CoupledStepper)
    surface_pressure: np.ndarray | None = None
    # the energy the transfers of the solid's state onto finer meshes changed, summed
    # (meridian; :mod:`.solid_transfer`): a term of the budget, as the fluid's transfer is
    solid_transfer: float = 0.0

    def lag(self, dt: float) -> np.ndarray | None:
        """dv_n dt / dt_n, the damped rule's lag for a step of size dt (None: the first)."""
        if self.dv is None or not self.last_dt:
            return None
        return self.dv * (dt / self.last_dt)

    def predict(self, dt: float, n: int) -> np.ndarray:
        """The predicted displacement dt after t (quadratic extrapolation, see module)."""
        u = self.y[:n]
        if self.w is None:
            return u + dt * self.v + 0.5 * dt * dt * self.a
        return u + dt * self.w + 0.5 * dt * (dt + self.last_dt) * self.a

    def advanced(self, dt: float, y: np.ndarray, v: np.ndarray, dissipation: float,
                 damped: float | None = None, surface_pressure: np.ndarray | None = None,
                 **fluid) -> State:
        """The state after an accepted step of size dt to displacement y[:n].

        ``damped``: the step's numerical dissipation (the damped rule; then dv is kept;
        None without damping).
        ``fluid``: the new ``fluid``, ``fluid_kinetic``, ``transfer`` and ``numerical``
        (fluid_inertia), and ``convected`` (fluid_convection).
        """
        n = v.size
        w = (y[:n] - self.y[:n]) / dt
        a = 2.0 * (w - (self.v if self.w is None else self.w)) / (dt + self.last_dt)
        kept = {} if damped is None else {"dv": v - self.v, "damped": self.damped + damped}
        return State(t=self.t + dt, y=y, v=v, a=a, dissipated=self.dissipated + dissipation,
                     w=w, last_dt=dt, surface_pressure=surface_pressure,
                     solid_transfer=self.solid_transfer, **kept, **fluid)


@dataclass
class StepCost:
    """The wall seconds a step spent, by phase (the run's ``cost`` sums them)."""

    mesh: float = 0.0  # gmsh, or moving the last mesh
    assembly: float = 0.0  # the fluid's blocks
    solve: float = 0.0  # Newton on the coupled system

    @contextmanager
    def timing(self, phase: str):
        """Add the wall time of the ``with`` block to ``phase``."""
        start = time.perf_counter()
        try:
            yield
        finally:
            setattr(self, phase, getattr(self, phase) + time.perf_counter() - start)

    def items(self):
        """(phase, seconds) pairs."""
        return ((f.name, getattr(self, f.name)) for f in fields(self))


@dataclass
class _Settled:
    """The end of a step's geometry iteration: the solution, on the coupling it settled on."""

    y: np.ndarray
    coupling: Coupling
    result: object  # the last pass's NewtonResult
    passes: int
    meshes: int


@dataclass
class StepInfo:
    """What one step cost and found."""

    unknowns: int
    newton: int
    passes: int
    meshes: int  # fluid meshes gmsh generated (the other passes moved the last one)
    predictor_shape: float  # mass-weighted RMS of u_(n+1) - u_pred over the solid, / R
    cost: StepCost
    fluid: FluidBlocks | None = None
    velocity: np.ndarray | None = None
    pressure: np.ndarray | None = None


class CoupledStepper:
    """Steps of an elastic body in a quasi-static Stokes fluid (or in vacuum, mu = 0)."""

    def __init__(self, solid, mu: float, container: Container, *, radius: float,
                 geometry_tol: float, sizing: MeshSizing | None = None, rho_f: float = 0.0,
                 convection: bool = False):
        self.solid, self.mu, self.container, self.radius = solid, float(mu), container, radius
        self.rho_f = float(rho_f)  # > 0: the unsteady term rho_f dv/dt (fluid_inertia)
        self.convection = convection  # and rho_f (v_n . grad) v (fluid_convection; rho_f > 0)
        self.geometry_tol = geometry_tol
        self.sizing = MeshSizing() if sizing is None else sizing
        self.symmetry = symmetry_name(solid.dim)
        self.n = solid.n_displacement
        self.iface = solid.interface_dofs  # (2, 2k+1)
        self.reference_interface = solid.reference_points[:, solid.geometry.interface_nodes]
        ones = np.zeros(self.n)
        ones[self.n // 2:] = 1.0
        self.total_mass = float(ones @ (solid.mass @ ones))
        # the fluid on the last new gmsh mesh; a step begun on it moves that mesh (so
        # CARRY_LIMIT bounds the interface's move since the mesh was made, not since a step)
        self.chain: FluidBlocks | None = None
        self.cost = StepCost()  # the current step's (renewed by each step)

    def interface(self, y: np.ndarray) -> np.ndarray:
        """The interface nodes (2, 2k+1) in the configuration with displacement y."""
        return self.reference_interface + np.asarray(y)[self.iface]

    def local_gap(self, points: np.ndarray) -> np.ndarray:
        """Distance of every interface node to the nearest container wall."""
        return np.maximum(self.container.wall_distance(points[0], points[1]), 0.0)

    def step(self, state: State, dt: float, fresh: bool = True) -> tuple[State, StepInfo]:
        """Advance ``state`` by dt; raise StepError (retry smaller) or UnresolvedGapError.

        ``fresh``: begin on a new gmsh mesh; else on the current chain's mesh moved to the
        predicted interface, if it can be (a new gmsh mesh if not), keeping its cells, its
        sparsity pattern and PARDISO's analysis of it.
        """
        self.cost = StepCost()
        u_n = state.y[: self.n]
        predicted = state.predict(dt, self.n)
        lag = state.lag(dt)  # None without damping: no dv is kept then
        settled = self._settle(state, dt, predicted, lag, fresh)
        y, coupling, result = settled.y, settled.coupling, settled.result
        u_new = y[: self.n]
        v_new = self.solid.velocity_after(u_n, state.v, u_new, dt, lag)
        info = StepInfo(
            unknowns=self.solid.n_unknowns - len(self.solid.fixed_dofs)
            + (coupling.fluid.unknowns if coupling.fluid else 0),
            newton=result.iterations, passes=settled.passes, meshes=settled.meshes,
            predictor_shape=self.rms(u_new - predicted) / self.radius, cost=self.cost,
            fluid=coupling.fluid, velocity=result.velocity, pressure=result.pressure)
        new = state.advanced(dt, y, v_new, dt * result.dissipation,
                             self.solid.numerical_dissipation(state.v, v_new, lag)
                             if self.solid.damping else None,
                             surface_pressure=None if coupling.fluid is None
                             or settled.passes == 1
                             else self._surface_pressure(coupling, result),
                             **self._fluid_state(state, coupling, result.velocity, dt))
        return new, info

    def _settle(self, state: State, dt: float, predicted: np.ndarray,
                lag: np.ndarray | None, fresh: bool) -> _Settled:
        """The geometry iteration of a step: solve on a fluid mesh of a guessed midpoint
        interface until the solution's midpoint interface is the guess within geometry_tol.

        Each pass meshes the guess (the first on the chain's mesh unless ``fresh``, later
        ones on the last mesh moved) and then solves either the plain system, the step's
        own (its result is exact in energy: a step ends only on it), or one Newton step of
        the geometry iteration (the pressure's follower stiffness, :mod:`.follower`). A
        step that needed the Newton pass begins the next with it (``surface_pressure``).
        """
        u_n = state.y[: self.n]
        y = state.y.copy()
        y[: self.n] = predicted
        guess = predicted
        passes, meshes, coupling, result, mismatch = 0, 0, None, None, math.inf
        pressure = state.surface_pressure
        checking = pressure is None  # begin with the plain pass: the step's own system
        while True:
            if passes == MAX_GEOMETRY_PASSES:
                raise StepError(f"the midpoint geometry did not settle in {passes} meshes "
                                f"(mismatch {mismatch:.2g} of the local gap)", "geometry")
            passes += 1
            first = coupling is None  # the first pass: the chain's mesh, or a new one
            base = (None if fresh else self.chain) if first else coupling.fluid
            coupling = self._coupling(0.5 * (u_n + guess), state, dt, base=base,
                                      limit=CARRY_LIMIT if first else MOVE_LIMIT)
            if first and not coupling.moved:
                self.chain = coupling.fluid
            meshes += coupling.fluid is not None and not coupling.moved
            if checking:
                with self.cost.timing("solve"):
                    result = solve_step(self.solid, coupling, u_n, state.v, y, dt, self.radius,
                                        reuse_analysis=coupling.moved, lag=lag)
                y = result.y
                mismatch = self._mismatch(0.5 * (u_n + guess), 0.5 * (u_n + y[: self.n]))
                if coupling.fluid is None or mismatch <= self.geometry_tol:
                    return _Settled(y, coupling, result, passes, meshes)
                pressure = self._surface_pressure(coupling, result)
            # a Newton step of the geometry iteration on this mesh (:mod:`.follower`)
            target = y.copy()
            target[: self.n] = guess
            with self.cost.timing("solve"):
                result = solve_step(self.solid, coupling, u_n, state.v, y, dt, self.radius,
                                    reuse_analysis=coupling.moved or checking, lag=lag,
                                    follower=(self._follower(u_n, guess, pressure), target))
            y = result.y
            pressure = self._surface_pressure(coupling, result)
            mismatch = self._mismatch(0.5 * (u_n + guess), 0.5 * (u_n + y[: self.n]))
            guess = y[: self.n].copy()
            # it converges quadratically (measured near contact: 1.7e-2, 8e-6, 1e-9 of the
            # gap), so the new guess is checked by the plain pass on its own mesh unless the
            # Newton step was large
            checking = mismatch <= NEWTON_CHECK

    def _surface_pressure(self, coupling: Coupling, result) -> np.ndarray:
        """The fluid's pressure at the interface's vertices (v0, v1, ...)."""
        return result.pressure[coupling.fluid.interface[0][0::2]]

    def _follower(self, u_n: np.ndarray, guess: np.ndarray, pressure: np.ndarray):
        """K_G / 2 of the midpoint interface of ``guess`` in the solid's numbering."""
        K = follower_stiffness(self.interface(0.5 * (u_n + guess)), pressure,
                               self.solid.dim).tocoo()
        flat = self.iface.ravel()  # [x of every interface node, then z]: K's order
        size = self.solid.n_unknowns
        return sp.csr_matrix((0.5 * K.data, (flat[K.row], flat[K.col])), shape=(size, size))

    def rms(self, u: np.ndarray) -> float:
        """The mass-weighted RMS sqrt(u.M u / m) of a displacement field.

        Unlike a max norm it is not dominated by the undamped high-frequency modes of a
        few nodes (the midpoint rule neither damps nor needs to resolve them).
        """
        return float(np.sqrt(max(u @ (self.solid.mass @ u), 0.0) / self.total_mass))

    def _fluid_state(self, state: State, coupling: Coupling, velocity, dt: float) -> dict:
        """fluid_inertia: the fluid at t_(n+1), its kinetic energy and the transfer defect
        (fluid_convection: and the energy convected out through the interface)."""
        if not coupling.inertia:
            return {}
        convected = {} if coupling.convection is None else \
            {"convected": state.convected + dt * coupling.convected(velocity)}
        fluid, previous = coupling.fluid, coupling.previous
        M = fluid.mass()
        carried = 0.5 * self.rho_f * float(previous @ (M @ previous))
        jump = velocity - previous
        mesh = fluid.mesh
        return {"fluid": FluidField(points=mesh.doflocs, cells=mesh.dofs.element_dofs,
                                    velocity=velocity.reshape(2, -1)),
                "fluid_kinetic": 0.5 * self.rho_f * float(velocity @ (M @ velocity)),
                "transfer": state.transfer + carried - state.fluid_kinetic,
                "numerical": state.numerical + 0.5 * self.rho_f * float(jump @ (M @ jump)),
                **convected}

    def _carried(self, state: State, fluid: FluidBlocks) -> np.ndarray:
        """The fluid velocity at t_n on the new mesh (:mod:`.transfer`).

        The interface nodes are the solid's own: there the fluid's velocity of the last
        step is exactly (u_n - u_(n-1)) / dt (the initial velocity before the first step).
        """
        points = fluid.mesh.doflocs
        values = (np.zeros_like(points) if state.fluid is None
                  else evaluate(state.fluid, points))
        values[:, fluid.interface[0]] = (state.v if state.w is None else state.w)[self.iface]
        return values.ravel()

    def _coupling(self, u_mid: np.ndarray, state: State | None = None,
                  dt: float = 0.0, base: FluidBlocks | None = None,
                  limit: float = MOVE_LIMIT) -> Coupling:
        """The fluid on a mesh of the midpoint interface of ``u_mid``: ``base``'s mesh moved
        there if it can be (:func:`~dragkit.meshing.interface.moved_mesh`: a later pass of
        the step; the cells and the sparsity pattern stay), else a new gmsh mesh."""
        if self.mu == 0.0:
            return Coupling(fluid=None, mu=0.0, solid_interface=self.iface)
        points = self.interface(u_mid)
        fluid = self._moved(base, points, limit) if base is not None else None
        moved = fluid is not None
        if not moved:
            with self.cost.timing("mesh"):
                imesh = self._meshing(lambda: fluid_mesh(points, self.container, self.symmetry,
                                                         sizing=self.sizing, scale=self.radius))
            try:
                with self.cost.timing("assembly"):
                    fluid = assemble_fluid(imesh, self.solid.dim,
                                           pin_pressure=self.solid.incompressible)
            except SolverError as error:  # inverted curved cells
                raise StepError(f"the fluid mesh is invalid: {error}", "mesh") from None
        if not self.rho_f:
            return Coupling(fluid=fluid, mu=self.mu, solid_interface=self.iface, moved=moved)
        previous = self._carried(state, fluid)
        convection = convection_matrix(fluid, advecting_field(fluid, previous), self.rho_f) \
            if self.convection else None
        return Coupling(fluid=fluid, mu=self.mu, solid_interface=self.iface, moved=moved,
                        inertia=self.rho_f / dt, previous=previous, convection=convection)

    def _moved(self, base: FluidBlocks, points: np.ndarray,
               limit: float = MOVE_LIMIT) -> FluidBlocks | None:
        """``base`` on its mesh moved to the interface ``points``; None if the move is too
        large for it (``limit``, :func:`~dragkit.meshing.interface.moved_mesh`) or inverts a
        cell (then gmsh meshes afresh)."""
        with self.cost.timing("mesh"):
            imesh = self._meshing(lambda: moved_mesh(base.imesh, points, self.container,
                                                     self.symmetry, limit))
        if imesh is None:
            return None
        try:
            with self.cost.timing("assembly"):
                fluid = assemble_fluid(imesh, self.solid.dim,
                                       pin_pressure=self.solid.incompressible,
                                       pattern=base.pattern)
        except SolverError:  # an inverted curved cell: a new mesh instead
            fluid = None
        return fluid

    @staticmethod
    def _meshing(make):
        """``make()``, its errors as the step's: an unresolved gap, or a failed (retried) step."""
        try:
            return make()
        except UnresolvedGapError:
            raise
        except SolverError as error:
            raise StepError(f"meshing failed: {error}", "mesh") from None
        except InputError as error:  # a predicted midpoint interface that is no valid curve
            # (e.g. a node pushed across the axis by the extrapolated guess near contact) is a
            # failed step, retried smaller, not bad input: measured at t = 0.745, resolution 1
            raise StepError(f"meshing failed on the predicted interface: {error}",
                            "mesh") from None

    def _mismatch(self, meshed: np.ndarray, actual: np.ndarray) -> float:
        """max |interface(actual) - interface(meshed)| / local gap, over the interface."""
        a, b = self.interface(meshed), self.interface(actual)
        gap = np.minimum(self.local_gap(a), self.local_gap(b))
        return float(np.max(np.abs(a - b).max(axis=0) / np.maximum(gap, 1e-300)))


def initial_state(solid, lift: float, velocity: float) -> State:
    """The undeformed body translated up by ``lift``, moving vertically at ``velocity``."""
    n = solid.n_displacement
    y = np.zeros(solid.n_unknowns)
    y[n // 2: n] = lift
    v = np.zeros(n)
    v[n // 2:] = velocity
    return State(t=0.0, y=y, v=v, a=np.zeros(n), dissipated=0.0)


__all__ = ["UnresolvedGapError", "CoupledStepper", "State", "StepError", "StepInfo",
           "initial_state"]

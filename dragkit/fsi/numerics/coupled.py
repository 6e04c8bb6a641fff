"""The monolithic solid-fluid system of one time step, and its Newton solve (paper §2.1).

Unknowns z = [y, v_free, p_f / sigma]: the solid's y = [u_(n+1), p_s] (:mod:`dragkit.solid`),
the fluid's interior velocity and its (kept) pressures over the fluid's scale sigma ~ mu,
whose rows are solved divided by sigma (:attr:`Coupling.row_scale`). On the interface the
fluid velocity IS the solid's mean velocity over the step,

    v_Gamma = (u_(n+1) - u_n) / dt     at the solid's interface dofs,

(``interaction_conditions``: continuity of velocity), and the fluid's momentum rows there
are added to the solid's rows: the consistent reaction, which is the continuity of
traction in weak form. With R_f = mu A v + B^T p (:mod:`.fluid`) the equations are

    r_s(y) + S R_f = 0,      R_f[free] = 0,      (B v)[kept] = 0,

S scattering the fluid's interface rows onto the solid's. Taking the solid's rows against
u_(n+1) - u_n = dt v_Gamma gives the discrete energy identity of the step,

    Delta(E_kin + E_el + E_pot) = -dt v . R_f = -dt mu v^T A v = -dt 2 mu int |D v|^2,

exactly up to the Newton tolerance (the free rows vanish, B v vanishes on every kept
pressure, and a pinned pressure is zero): the integrator itself dissipates nothing. With
the declared effect fluid_inertia R_f gains rho_f M (v - v_n) / dt (backward Euler; see
:meth:`Coupling.fluid_residual`) and the identity gains the change of the fluid's kinetic
energy and backward Euler's own loss, both accounted by the stepper; with fluid_convection
also rho_f C(b) v (:mod:`.convection`), whose v . rho_f C(b) v is the kinetic energy carried
out through the moving interface, accounted too (:meth:`Coupling.convected`).

The solid's residual must be a force (its rows are tested with displacements), so that
the fluid's reaction adds to it as it is; its nonlinearity is solved by Newton's method
with the exact Jacobian and a sparse direct solve of the whole coupled system.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ...errors import SolverError
from .fluid import FluidBlocks
from .linear import factorize

NEWTON_TOL = 1e-10  # last displacement increment, relative to the body's radius
MAX_NEWTON = 30
REFACTOR = 0.2  # refactorize the Jacobian when an increment shrank by less than this factor


class StepError(SolverError):
    """One step cannot be taken with this dt (Newton diverged, a cell inverted, ...).

    ``cause`` names the failure for the run's count of rejected steps by cause: "newton"
    (diverged or not converged), "solve" (the linear solve), "geometry" (the midpoint
    geometry did not settle), "mesh" (the fluid mesh failed or is invalid).
    """

    CAUSES = ("newton", "solve", "geometry", "mesh")

    def __init__(self, message: str, cause: str = "newton"):
        super().__init__(message)
        if cause not in self.CAUSES:
            raise ValueError(f"`cause` must be one of {', '.join(self.CAUSES)}; got {cause!r}.")
        self.cause = cause


@dataclass(frozen=True)
class JacobianBlocks:
    """The fluid's blocks of the coupled Jacobian, by (row, column) group: the solid's kept
    unknowns, the fluid's free velocities, the kept pressures (:meth:`Coupling.jacobian_blocks`).
    The blocks that take the interface velocity are times dt."""

    solid: sp.csr_matrix
    solid_free: sp.spmatrix
    solid_pressure: sp.spmatrix
    free_solid: sp.spmatrix
    free_free: sp.spmatrix
    free_pressure: sp.spmatrix
    pressure_solid: sp.spmatrix
    pressure_free: sp.spmatrix


@dataclass
class Coupling:
    """The fluid's blocks on the current mesh and how they attach to the solid."""

    fluid: FluidBlocks | None  # None: vacuum
    mu: float
    solid_interface: np.ndarray  # (2, 2k+1) solid dofs matching fluid.interface
    inertia: float = 0.0  # rho_f / dt with fluid_inertia (0: quasi-static Stokes)
    previous: np.ndarray | None = None  # (2n,) the fluid velocity at t_n on this mesh
    # fluid_convection: rho_f C(b), the convective term linearised about the carried velocity
    # (:mod:`.convection`; None: without it)
    convection: sp.csr_matrix | None = None
    moved: bool = False  # the mesh is the last pass's, moved: its cells, its pattern
    _blocks: JacobianBlocks | None = field(default=None, repr=False, compare=False)

    def velocity_matrix(self) -> sp.csr_matrix:
        """mu A (+ rho_f / dt M with fluid_inertia, + rho_f C(b) with fluid_convection): the
        fluid's velocity block."""
        A = self.mu * self.fluid.A
        A = A + self.inertia * self.fluid.mass() if self.inertia else A
        return A if self.convection is None else A + self.convection

    def fluid_residual(self, v: np.ndarray, p: np.ndarray) -> np.ndarray:
        """R_f = mu A v + B^T p (+ rho_f / dt M (v - v_n)), v the step's fluid velocity.

        fluid_inertia is integrated by backward Euler, v the velocity at t_(n+1): then
        v . rho_f M (v - v_n) / dt = [E_f(v) - E_f(v_n) + rho_f |v - v_n|_M^2 / 2] / dt,
        the change of the fluid's kinetic energy plus a numerical dissipation, which the
        stepper accounts separately (``State.numerical``). Not the midpoint rule of the
        solid: it leaves the fluid's stiff viscous modes (rho_f dx^2 / mu << dt) undamped;
        after the impulsive start the end-of-step fluid kinetic energy alternated between
        5.9e-2 and 3.5e-3 for ever (the paper's run, resolution 0).
        """
        R = self.mu * (self.fluid.A @ v) + self.fluid.B.T @ p
        if self.inertia:
            R = R + self.inertia * (self.fluid.mass() @ (v - self.previous))
        if self.convection is not None:  # Oseen: linear in v (:mod:`.convection`)
            R = R + self.convection @ v
        return R

    def convected(self, v: np.ndarray) -> float:
        """v . rho_f C(b) v: the power the convective term carries out through the moving
        interface, rho_f/2 int_Gamma (b . n) |v|^2 (:mod:`.convection`; 0 without it)."""
        return 0.0 if self.convection is None else float(v @ (self.convection @ v))

    @functools.cached_property
    def row_scale(self) -> float:
        """sigma, the size of the velocity block relative to A: mu (+ the inertia's share).

        The fluid's rows are solved divided by sigma, for the pressure unknown p / sigma:
        [mu A, B^T; B, 0] becomes [A, B^T; B, 0], whatever mu. Unscaled, the viscous block
        sank below the round-off of B's at mu <= 1e-17 and rose above the solid's at
        mu >= 1e10 (G = 5e0 ... 5e8 alike): the direct solve reached backward errors ~1 and
        the run stopped at its first step. The convective block is left out: it is mu A
        times the cells' Reynolds numbers rho_f |b| size / mu, a conditioning question only
        where they are large, and leaving it out keeps the unsteady-only runs as they were.
        """
        if not self.inertia:
            return self.mu
        mass, stiffness = self.fluid.mass().diagonal(), self.fluid.A.diagonal()
        return self.mu + self.inertia * float(np.max(mass) / np.max(stiffness))

    def scatter(self, n_solid: int) -> sp.csr_matrix:
        """S (n_solid x 2 n_fluid): fluid interface rows onto the solid's interface rows."""
        rows = self.solid_interface.ravel()
        cols = self.fluid.interface.ravel()
        return sp.csr_matrix((np.ones(rows.size), (rows, cols)),
                             shape=(n_solid, self.fluid.A.shape[0]))

    def jacobian_blocks(self, S: sp.csr_matrix, keep: np.ndarray) -> JacobianBlocks:
        """The fluid's parts of the coupled Jacobian (times dt where they take v_Gamma).

        They depend on the mesh and mu only, so they are built once per coupling and
        reused by every Newton iteration (and refactorization) on it.
        """
        if self._blocks is None:
            sigma = self.row_scale
            A, B = self.velocity_matrix(), self.fluid.B
            free, kept = self.fluid.free, self.fluid.pressures
            St = S.T.tocsr()[:, keep]  # d v / d y (times dt)
            Sk = S[keep]
            A_free, B_kept = A[free], B[kept]
            self._blocks = JacobianBlocks(  # the free rows over sigma, the pressure p / sigma
                solid=(Sk @ A @ St).tocsr(), solid_free=Sk @ A[:, free],
                solid_pressure=sigma * (Sk @ B_kept.T),
                free_solid=(A_free @ St) / sigma, free_free=A_free[:, free] / sigma,
                free_pressure=B_kept[:, free].T, pressure_solid=B_kept @ St,
                pressure_free=B_kept[:, free])
        return self._blocks


@dataclass
class NewtonResult:
    y: np.ndarray  # the solid's [u_(n+1), p_s]
    velocity: np.ndarray | None  # (2 n_fluid,) fluid velocity at the P2 nodes
    pressure: np.ndarray | None  # (m,) fluid pressure at the vertices
    iterations: int
    dissipation: float  # mu v^T A v (meridian): the power the fluid dissipates


def solve_step(solid, coupling: Coupling, u_n: np.ndarray, v_n: np.ndarray, y0: np.ndarray,
               dt: float, scale: float, reuse_analysis: bool = False,
               lag: np.ndarray | None = None,
               follower: tuple[sp.spmatrix, np.ndarray] | None = None) -> NewtonResult:
    """Newton's method on the coupled system of one step, from the guess ``y0``.

    A chord method: the factors of the Jacobian are reused while the increments shrink by
    at least REFACTOR per iteration, and renewed otherwise (the solid's tangent changes
    little within a step; the fluid is linear). A renewal keeps PARDISO's analysis of the
    first factorization (one mesh, one sparsity pattern; :func:`.linear.factorize`), and
    with ``reuse_analysis`` the first one may keep the last solve's (the coupling's mesh is
    the last solve's, moved). The fluid's unknowns start at zero (they enter linearly).
    ``lag``: the damped rule's last velocity increment, scaled
    (:meth:`dragkit.solid.Solid.step_system`). ``follower``: (K, g), the pressure's follower
    stiffness K = K_G / 2 in the solid's numbering
    (:mod:`.follower`) and the guess g (the solid's unknowns) the mesh was made for: the
    solid's rows gain -K (y - g), the first-order change of the fluid's force from the
    meshed midpoint interface to the step's own, so that the solution is one Newton step of
    the geometry iteration (not exact in energy: the stepper ends every step without it).
    """
    n_s = solid.n_unknowns
    keep = np.setdiff1d(np.arange(n_s), np.asarray(solid.fixed_dofs, dtype=np.int64))
    fluid = coupling.fluid
    S = None if fluid is None else coupling.scatter(n_s)
    y = np.asarray(y0, dtype=float).copy()

    def system(z: np.ndarray, jacobian: bool):
        y[keep] = z[: keep.size]
        return _system(solid, coupling, S, u_n, v_n, y, z[keep.size:], dt, keep,
                       jacobian=jacobian, lag=lag, follower=follower)

    z = np.concatenate([y[keep], np.zeros(0 if fluid is None else fluid.unknowns)])
    moving = np.flatnonzero(keep < solid.n_displacement)  # displacements among the unknowns
    z, iteration = _chord_newton(system, z, moving, scale, reuse_analysis)
    y[keep] = z[: keep.size]
    if fluid is None:
        return NewtonResult(y=y, velocity=None, pressure=None, iterations=iteration,
                            dissipation=0.0)
    v, p = _fluid_fields(coupling, u_n, y, z[keep.size:], dt)
    return NewtonResult(y=y, velocity=v, pressure=p, iterations=iteration,
                        dissipation=coupling.mu * float(v @ (fluid.A @ v)))


def _chord_newton(system, z: np.ndarray, moving: np.ndarray, scale: float,
                  factored: bool) -> tuple[np.ndarray, int]:
    """The chord iteration of :func:`solve_step` from ``z``: the solution and the iterations.

    ``system(z, jacobian)`` is the residual and, when asked, the Jacobian at ``z``; the
    increments of the ``moving`` unknowns, against ``scale``, decide convergence, and
    ``factored`` lets the first factorization keep the last solve's analysis.
    """
    solve, previous = None, math.inf
    for iteration in range(1, MAX_NEWTON + 1):
        r, K = system(z, jacobian=solve is None)
        if not np.all(np.isfinite(r)):
            raise StepError("the coupled residual is not finite")
        try:
            if solve is None:  # a refactorization keeps the first one's analysis (one mesh)
                solve = factorize(K, reuse_analysis=factored)
                factored = True
            dz = solve(-r)
        except StepError:
            raise
        except SolverError as problem:  # an unsolvable system: retry the step smaller
            raise StepError(f"the linear solve failed: {problem}", "solve") from problem
        step = float(np.max(np.abs(dz[moving]), initial=0.0))
        z += dz
        if step > REFACTOR * previous:
            solve = None
        previous = step
        if not np.isfinite(step) or step > 10.0 * scale:
            raise StepError(f"Newton diverged (increment {step:.2g})")
        if step <= NEWTON_TOL * scale:
            return z, iteration
    raise StepError(f"Newton did not converge in {MAX_NEWTON} iterations "
                    f"(last increment {step:.2g} of the radius {scale:.2g})")


def _fluid_fields(coupling: Coupling, u_n, y, zf, dt):
    """The fluid velocity on all P2 unknowns and the pressure on all vertices."""
    fluid = coupling.fluid
    v = np.zeros(fluid.A.shape[0])
    iface = coupling.solid_interface
    v[fluid.interface.ravel()] = (y[iface.ravel()] - u_n[iface.ravel()]) / dt
    v[fluid.free] = zf[: fluid.free.size]
    p = np.zeros(fluid.B.shape[0])
    p[fluid.pressures] = coupling.row_scale * zf[fluid.free.size:]  # the unknown is p / sigma
    return v, p


def _system(solid, coupling: Coupling, S, u_n, v_n, y, zf, dt, keep, jacobian=True,
            lag=None, follower=None):
    """The condensed residual and (if ``jacobian``) Jacobian at (y, fluid unknowns zf)."""
    r_s, J_s = solid.step_system(u_n, v_n, y, dt, jacobian=jacobian, lag=lag)
    r_s = np.asarray(r_s, dtype=float)
    if follower is not None:
        K_follow, g = follower
        r_s = r_s - K_follow @ (y - g)
        if jacobian:
            J_s = _sum_keeping_pattern(sp.coo_matrix(J_s), -K_follow).tocsr()
    fluid = coupling.fluid
    if fluid is None:
        return r_s[keep], (sp.csr_matrix(J_s)[keep][:, keep].tocsc() if jacobian else None)
    v, p = _fluid_fields(coupling, u_n, y, zf, dt)
    R_f = coupling.fluid_residual(v, p)
    # the solid's residual rows are forces, so the fluid's reaction adds to them as it is
    residual = np.concatenate([(r_s + S @ R_f)[keep],
                               R_f[fluid.free] / coupling.row_scale,
                               (fluid.B @ v)[fluid.pressures]])
    if not jacobian:
        return residual, None
    f = coupling.jacobian_blocks(S, keep)
    K = sp.bmat([
        [_sum_keeping_pattern(sp.csr_matrix(J_s)[keep][:, keep], f.solid / dt),
         f.solid_free, f.solid_pressure],
        [f.free_solid / dt, f.free_free, f.free_pressure],
        [f.pressure_solid / dt, f.pressure_free, None],
    ], format="csc")
    return residual, K


def _sum_keeping_pattern(A: sp.spmatrix, B: sp.spmatrix) -> sp.coo_matrix:
    """A + B with every position of either pattern kept, zero or not.

    scipy's sum drops the entries that cancel exactly, and solid and fluid terms of ~1e-15
    did at one position or another from one Newton iteration to the next (N = 3 near
    contact): a changed pattern costs PARDISO a fresh analysis (:mod:`.linear`).
    """
    A, B = A.tocoo(), B.tocoo()
    return sp.coo_matrix((np.concatenate([A.data, B.data]),
                          (np.concatenate([A.row, B.row]), np.concatenate([A.col, B.col]))),
                         shape=A.shape)



"""Newton's method on the condensed step, free motion in vacuum, and static equilibria.

The coupled fluid-solid step lives in :mod:`dragkit.fsi`; these drivers run the solid
alone (vacuum tests, the Turek-Hron CSM benchmarks).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from ..errors import SolverError
from .solid import Solid

NEWTON_RTOL = 1e-12  # stop when |du| <= NEWTON_RTOL max(|u|, u_scale) (max norms) ...
PRESSURE_RTOL = 1e-8  # ... and |dp| <= PRESSURE_RTOL max(|p|, p_scale): the saddle-point
#                       solve leaves ~1e-10 relative rounding in p, far below any effect on u
NEWTON_MAXITER = 25


def newton(system, y0: np.ndarray, free: np.ndarray, *, u_scale: float, n_displacement=None,
           p_scale: float = 0.0, rtol: float = NEWTON_RTOL,
           maxiter: int = NEWTON_MAXITER) -> tuple[np.ndarray, int]:
    """Solve system(y) = (r, J) for r[free] = 0, y fixed elsewhere; return (y, iterations).

    y = [u, p] with u = y[:n_displacement] (default: all of y). Converged when the next
    correction of u, estimated as the last one times the last contraction ratio
    |du_k| / |du_(k-1)| (an upper bound once Newton converges superlinearly), or the last
    correction itself, is at most rtol max(|u|, u_scale), and the last correction of p at
    most PRESSURE_RTOL max(|p|, p_scale). The estimate saves the confirming solve.
    """
    y = np.array(y0, dtype=float)
    n = len(y) if n_displacement is None else n_displacement
    previous = (np.inf, np.inf)
    for iteration in range(1, maxiter + 1):
        r, J = system(y)
        dy = np.zeros_like(y)
        dy[free] = sla.splu(J[free][:, free].tocsc(), permc_spec="COLAMD").solve(-r[free])
        if not np.all(np.isfinite(dy)):
            raise SolverError("Newton's method met a singular or non-finite Jacobian")
        y += dy
        du, dp = np.abs(dy[:n]).max(), np.abs(dy[n:]).max(initial=0.0)
        u_next, p_next = _next_correction(du, previous[0]), _next_correction(dp, previous[1])
        previous = (du, dp)
        u_done = u_next <= rtol * max(np.abs(y[:n]).max(), u_scale)
        p_done = p_next <= PRESSURE_RTOL * max(np.abs(y[n:]).max(initial=0.0), p_scale)
        if u_done and p_done:
            return y, iteration
    raise SolverError(f"Newton's method did not converge in {maxiter} iterations "
                      f"(last correction {np.abs(dy).max():.1e}); take a smaller step")


def _next_correction(last: float, before: float) -> float:
    """The next Newton correction, bounded by the last one times the last contraction ratio."""
    if not np.isfinite(before) or before == 0.0:
        return last
    return min(last, last * last / before)


@dataclass
class Motion:
    """Samples of a free motion of the solid: times, energies (meridian), the tracked dofs
    (not the reduced model's :class:`dragkit.ode.integrate.Trajectory`)."""

    t: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    tracked: np.ndarray  # (steps + 1, len(track))
    iterations: np.ndarray
    u: np.ndarray  # final displacement (with pressures for incompressible laws)
    v: np.ndarray  # final velocity
    damped: np.ndarray  # the damped rule's own dissipation so far (zeros without damping)


def integrate(solid: Solid, u0: np.ndarray, v0: np.ndarray, dt: float, steps: int, *,
              track=(), u_scale: float | None = None) -> Motion:
    """``steps`` midpoint steps of the solid alone (body force only) from (u0, v0).

    ``u0`` may be a displacement or a full y (then its pressures start Newton).
    ``u_scale``: the displacement scale of Newton's stopping test (default: 1e-3 of the
    body's extent). With ``solid.damping`` the steps are the damped rule's (lag = the last
    velocity increment; none before the first step), and energy + damped is conserved.
    """
    n = solid.n_displacement
    y = np.zeros(solid.n_unknowns)
    y[: len(u0)] = u0
    v = np.array(v0, dtype=float)
    track = np.asarray(track, dtype=np.int64)
    rows = [_sample(solid, y, v, track)]
    iterations, damped, lag = [], [0.0], None
    for _ in range(steps):
        u_n = y[:n].copy()
        y[:n] += dt * v  # predictor: the constant-velocity guess
        y, its = newton(lambda z, u_n=u_n, v_n=v, lag=lag: solid.step_system(
            u_n, v_n, z, dt, lag=lag), y, solid.free_dofs, **_scales(solid, u_scale))
        v_new = solid.velocity_after(u_n, v, y, dt, lag)
        damped.append(damped[-1] + solid.numerical_dissipation(v, v_new, lag))
        lag = v_new - v if solid.damping else None
        v = v_new
        rows.append(_sample(solid, y, v, track))
        iterations.append(its)
    data = np.array([r[:3] for r in rows])
    return Motion(t=dt * np.arange(steps + 1), energy=data.sum(axis=1),
                      kinetic=data[:, 0], elastic=data[:, 1],
                      tracked=np.array([r[3] for r in rows]), iterations=np.array(iterations),
                      u=y, v=v, damped=np.array(damped))


def _scales(solid: Solid, u_scale: float | None) -> dict:
    """Newton's scales: u_scale (default 1e-3 of the body's extent), p_scale = 1e-6 G."""
    if u_scale is None:
        u_scale = 1e-3 * float(np.ptp(solid.reference_points))
    return {"u_scale": u_scale, "n_displacement": solid.n_displacement,
            "p_scale": 1e-6 * solid.material.shear_modulus}


def _sample(solid: Solid, y, v, track):
    return (solid.kinetic_energy(v), solid.elastic_energy(y), solid.potential_energy(y),
            y[track].copy())


def solve_static(solid: Solid, *, load_steps: int = 1, y0: np.ndarray | None = None,
                 u_scale: float | None = None) -> tuple[np.ndarray, list[int]]:
    """The equilibrium under the body force, reached in ``load_steps`` equal load increments.

    Returns y and the Newton iterations per increment.
    """
    y = np.zeros(solid.n_unknowns) if y0 is None else np.array(y0, dtype=float)
    iterations = []
    for k in range(1, load_steps + 1):
        y, its = newton(lambda z, load=k / load_steps: solid.static_system(z, load), y,
                        solid.free_dofs, **_scales(solid, u_scale))
        iterations.append(its)
    return y, iterations


def satisfy_constraint(solid: Solid, u_guess: np.ndarray, *, rtol: float = NEWTON_RTOL,
                       maxiter: int = NEWTON_MAXITER) -> np.ndarray:
    """The displacement nearest to ``u_guess`` (in the mass norm) that satisfies J = 1 weakly.

    A pre-deformed initial state for the incompressible law, e.g. a scaled mode shape,
    whose constraint holds only to first order: Gauss-Newton on
    min (1/2) |u - u_guess|_M^2 subject to int q (J(u) - 1) [r] = 0, fixed dofs kept.
    Returns y = [u, 0] (zero pressures); compressible laws get u_guess back unchanged.
    """
    n = solid.n_displacement
    y = np.zeros(solid.n_unknowns)
    y[:n] = u_guess
    if not solid.incompressible:
        return y
    free_u = solid.free_dofs[solid.free_dofs < n]
    scale = max(np.abs(u_guess).max(), 1e-3 * float(np.ptp(solid.reference_points)))
    M = solid.mass[free_u][:, free_u]
    for _ in range(maxiter):
        r, J = solid.static_system(y)
        C = J[n:][:, free_u]
        K = sp.bmat([[M, C.T], [C, None]], format="csc")
        rhs = np.concatenate([-(M @ (y[free_u] - u_guess[free_u])), -r[n:]])
        step = sla.splu(K, permc_spec="COLAMD").solve(rhs)[: free_u.size]
        y[free_u] += step
        if np.abs(step).max() <= rtol * scale:
            return y
    raise SolverError("the constraint projection did not converge; the guess is too far "
                      "from an incompressible state")

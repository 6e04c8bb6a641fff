"""Linear solvers for the condensed saddle-point system, found by name in ``SOLVERS``.

    superlu   scipy's SuperLU (COLAMD ordering); works everywhere.
    pardiso   MKL PARDISO through pypardiso (x86 only; the optional extra ``fast``).
    minres    MINRES preconditioned by an AMG V-cycle on the velocity block and the
              lumped pressure mass matrix (pyamg); for systems too large to factor.
    auto      pardiso when importable, else superlu.

Every direct solve is checked: its componentwise backward error must be below
1e-12 after at most three steps of iterative refinement, or SolverError is raised.

PARDISO is optional: asked for but not installed, or failing on a system (an error, or
a backward error above the bound), it is replaced by SuperLU with a one-line
:class:`SolverFallbackWarning`, and :func:`solve_reporting` names the solver that
produced the numbers (e.g. ``"superlu (fallback: pardiso failed)"``), which the drag
result records in its ``solver`` field.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import InputError, SolverError

RESIDUAL_TOL = 1e-12  # backward error a direct solve must reach (measured ~1e-16)
REFINEMENT_STEPS = 3  # iterative refinement steps allowed to get there
KRYLOV_RTOL = 1e-13  # MINRES stopping tolerance (D is quadratic in the error: ~1e-12 in D)
PARDISO_IPARM = {
    1: 1,  # use the values below instead of the defaults
    2: 0,  # minimum-degree ordering: faster than METIS on these 2D systems at 1e4-1e5
    #        unknowns (measured: 0.14 s against 0.19 s at 4e4)
    8: 2,  # at most two steps of iterative refinement
    10: 8,  # pivot perturbation 1e-8 (the default for symmetric indefinite matrices)
    11: 1,  # symmetric scaling and
    13: 1,  # weighted matching: without both, the zero pressure block gave wrong solutions
}


OPTIONAL = ("pardiso",)  # solvers that may be missing or fail; superlu replaces them
FALLBACK = "superlu"


class SolverFallbackWarning(UserWarning):
    """An optional linear solver was missing or failed; SuperLU solved the system instead."""


@dataclass(frozen=True)
class SaddleSystem:
    """K x = b with K = [[A, B^T], [B, 0]] restricted to the free unknowns."""

    K: sp.csr_matrix
    b: np.ndarray
    n_velocity: int  # the first n_velocity unknowns are velocities, the rest pressures
    pressure_mass: Callable[[], sp.csr_matrix]  # weighted P1 mass matrix, free pressures
    symmetric: bool = False  # K == K.T exactly: its CSR arrays serve as CSC arrays


def _csc(system: SaddleSystem) -> sp.csc_matrix:
    """K in CSC; for an exactly symmetric K its CSR arrays, without a conversion."""
    K = system.K
    if system.symmetric and sp.isspmatrix_csr(K):
        return sp.csc_matrix((K.data, K.indices, K.indptr), shape=K.shape)
    return K.tocsc()


def _residual(system: SaddleSystem, x: np.ndarray, abs_K: sp.csr_matrix | None = None) -> float:
    """Componentwise backward error max_i |K x - b|_i / (|K| |x| + |b|)_i (Oettli-Prager).

    Scale-invariant: the element sizes span up to eight decades here, so ||K x - b|| / ||b||
    has a rounding floor far above machine precision (measured 2.5e-10 at h = 1e-5, for
    PARDISO and SuperLU alike) while the backward error stays near 1e-16.
    """
    abs_K = abs(system.K) if abs_K is None else abs_K
    residual = np.abs(system.K @ x - system.b)
    scale = abs_K @ np.abs(x) + np.abs(system.b)
    nonzero = scale > 0
    return float(np.max(residual[nonzero] / scale[nonzero], initial=0.0))


def _refine(system: SaddleSystem, x: np.ndarray, solve: Callable[[np.ndarray], np.ndarray],
            steps: int = REFINEMENT_STEPS) -> tuple[np.ndarray, float]:
    """Up to ``steps`` steps of iterative refinement; returns (x, backward error)."""
    abs_K = abs(system.K)
    residual = _residual(system, x, abs_K)
    for _ in range(steps):
        if residual <= RESIDUAL_TOL:
            break
        x = x + solve(system.b - system.K @ x)
        residual = _residual(system, x, abs_K)
    return x, residual


def refined_solve(system: SaddleSystem, solve: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """``solve(system.b)`` refined until its backward error is <= RESIDUAL_TOL, or SolverError.

    ``solve`` applies a factorization of ``system.K`` (any direct solver's); the full
    model's coupled systems are checked by the same rule (:mod:`dragkit.fsi.numerics.linear`).
    """
    return _checked(*_refine(system, solve(system.b), solve))


def _checked(x: np.ndarray, residual: float) -> np.ndarray:
    if residual > RESIDUAL_TOL:
        raise SolverError(
            f"the direct solve reached a backward error of {residual:.1e} only "
            f"(needed {RESIDUAL_TOL:.0e}); the mesh may be degenerate, or the system scaled "
            "beyond what a double resolves (parameters many decades apart)"
        )
    return x


# SuperLU configurations, tried in turn until refinement reaches RESIDUAL_TOL:
SUPERLU_ATTEMPTS = (
    # symmetric mode, diagonal pivots preferred: 20 % less fill and time than the default on
    # 2e4-2e5 unknowns, one or two refinement steps to 3e-16 where the default started at
    # 1e-1 (h/R = 1e-7) and gained 1e-3 per step; but it can pick a tiny diagonal pivot
    # (seen once, on a 1e3-unknown system: backward error 1), hence the fallback:
    ({"diag_pivot_thresh": 0.0, "options": {"SymmetricMode": True}}, REFINEMENT_STEPS),
    ({}, 8),  # SuperLU's default threshold pivoting, with more refinement
)


def solve_superlu(system: SaddleSystem) -> np.ndarray:
    K = _csc(system)
    for options, steps in SUPERLU_ATTEMPTS:
        lu = spla.splu(K, permc_spec="COLAMD", **options)
        x, residual = _refine(system, lu.solve(system.b), lu.solve, steps)
        if residual <= RESIDUAL_TOL:
            return x
    return _checked(x, residual)


def pardiso_available() -> bool:
    try:
        import pypardiso  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


@functools.cache
def _pardiso_solver():
    """One solver per process: creating one searches the file system for MKL (0.15 s)."""
    import pypardiso

    # real symmetric indefinite, on the upper triangle: half the work of the unsymmetric
    # mode 11 (measured 0.14 s against 0.26 s at 4e4 unknowns, same solution to 1e-10).
    solver = pypardiso.PyPardisoSolver(mtype=-2)
    # pypardiso numbers iparm from 1, as the PARDISO manual does.
    for index, value in PARDISO_IPARM.items():
        solver.set_iparm(index, value)
    return solver


def _upper_with_diagonal(K: sp.csr_matrix) -> sp.csr_matrix:
    """The upper triangle of K, with explicit zeros on the diagonal (PARDISO needs them)."""
    upper = sp.triu(K, format="coo")
    n = K.shape[0]
    diagonal = np.arange(n)
    U = sp.csr_matrix(
        (np.concatenate([upper.data, np.zeros(n)]),
         (np.concatenate([upper.row, diagonal]), np.concatenate([upper.col, diagonal]))),
        shape=K.shape,
    )
    U.sort_indices()  # the constructor summed the duplicates and kept the explicit zeros
    return U


def solve_pardiso(system: SaddleSystem) -> np.ndarray:
    solver = _pardiso_solver()
    U = _upper_with_diagonal(system.K)
    try:
        solver.factorize(U)
        solve = lambda r: solver.solve(U, np.asarray(r, dtype=float))  # noqa: E731
        return refined_solve(system, solve)
    finally:
        solver.free_memory()  # the factors; MKL keeps its own buffers for the next solve


def solve_minres(system: SaddleSystem) -> np.ndarray:
    import pyamg

    n = system.n_velocity
    A = system.K[:n, :n].tocsr()
    amg = pyamg.smoothed_aggregation_solver(A, symmetry="symmetric", max_coarse=500)
    velocity = amg.aspreconditioner(cycle="V")
    lumped = np.asarray(system.pressure_mass().sum(axis=1)).ravel()

    def apply(r):
        return np.concatenate([velocity @ r[:n], r[n:] / lumped])

    M = spla.LinearOperator(system.K.shape, matvec=apply, dtype=float)
    maxiter = 20 * system.K.shape[0]

    def solve(r):
        x, info = spla.minres(system.K, r, M=M, rtol=KRYLOV_RTOL, maxiter=maxiter)
        if info != 0:
            raise SolverError(f"MINRES did not converge (info={info}); use a direct solver")
        return x

    # MINRES stops on the preconditioned residual; a correction solve on the true residual
    # (as for the direct solvers) brings the divergence rows, and so the flux balance that
    # dragkit.stokes.solve checks, to the backward error of the direct solvers
    x = solve(system.b)
    return x + solve(system.b - system.K @ x)


SOLVERS: dict[str, Callable[[SaddleSystem], np.ndarray]] = {
    "superlu": solve_superlu,
    "pardiso": solve_pardiso,
    "minres": solve_minres,
}


def resolve(method: str) -> str:
    """Map ``"auto"`` to a concrete solver name that can run here.

    An explicitly requested optional solver that is not installed becomes ``superlu``
    with a :class:`SolverFallbackWarning`; an unknown name is an InputError.
    """
    if method == "auto":
        return "pardiso" if pardiso_available() else FALLBACK
    if not isinstance(method, str) or method not in SOLVERS:
        raise InputError(
            f"`solver` must be one of auto, {', '.join(SOLVERS)}; got {method!r}."
        )
    if method == "pardiso" and not pardiso_available():
        _note("pardiso is not installed (pip install 'dragkit[fast]', x86 only); "
              "using superlu")
        return FALLBACK
    return method


def solve_reporting(system: SaddleSystem, method: str = "auto") -> tuple[np.ndarray, str]:
    """Solve the condensed system; return the solution and the solver that produced it.

    The name is the resolved method, or ``"superlu (fallback: <method> failed)"`` when
    an optional solver raised or missed the backward-error bound (a one-line
    :class:`SolverFallbackWarning` says why).
    """
    name = resolve(method)
    if name not in OPTIONAL:
        return SOLVERS[name](system), name
    try:
        return SOLVERS[name](system), name
    except Exception as problem:  # noqa: BLE001 - any failure of an optional solver
        note_fallback(name, system.K.shape[0], problem)
        return SOLVERS[FALLBACK](system), f"{FALLBACK} (fallback: {name} failed)"


def solve_saddle(system: SaddleSystem, method: str = "auto") -> np.ndarray:
    """Solve the condensed system with the named method (see the module docstring)."""
    return solve_reporting(system, method)[0]


def note_fallback(name: str, unknowns: int, problem: BaseException) -> None:
    """The one-line SolverFallbackWarning of an optional solver that failed on a system."""
    reason = str(problem).splitlines()[0] if str(problem) else type(problem).__name__
    _note(f"{name} failed on a system of {unknowns} unknowns ({reason}); "
          f"solved it with {FALLBACK}", stacklevel=4)


def _note(message: str, stacklevel: int = 3) -> None:
    warnings.warn(SolverFallbackWarning(message), stacklevel=stacklevel)

"""Sparse direct solves of the (unsymmetric) coupled Newton systems.

The coupled Jacobian is not symmetric (the solid's discrete-gradient tangent is not, and
the interface rows carry 1/dt factors). Small systems go to SuperLU (COLAMD, threshold
pivoting), larger ones to PARDISO in its real unsymmetric mode 11 when pypardiso is
installed: measured under load on 2 cores, SuperLU took 0.034 s against PARDISO's 0.096 s
at 1.7e3 unknowns, 0.08 s against 0.41 s at 3.7e3, and 0.45 s against 0.33 s at 7.9e3.
Every solve is checked as the drag solver's are (:mod:`dragkit.stokes.linear`):
componentwise backward error <= 1e-12 after at most three steps of iterative refinement;
a PARDISO solve that misses it is redone with SuperLU, and a SuperLU one that misses it
is a :class:`~dragkit.errors.SolverError` (a retried step in :mod:`dragkit.fsi.coupled`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError
from ..stokes.linear import SaddleSystem, note_fallback, pardiso_available, refined_solve

PARDISO_ABOVE = 6000  # unknowns from which PARDISO is used (when installed)


PARDISO_IPARM = {
    1: 1,  # use the values below instead of the defaults
    2: 3,  # nested dissection (METIS): 0.33 s against 0.88 s for minimum degree at 8e3
    #        coupled unknowns (and SuperLU/COLAMD 0.45 s), measured under load
    8: 2,  # at most two steps of iterative refinement
    10: 13,  # pivot perturbation 1e-13 (the default for unsymmetric matrices)
    11: 1,  # scaling and
    13: 1,  # weighted matching (the zero pressure blocks)
}


@functools.cache
def _pardiso_unsymmetric():
    """One solver per process (creating one searches the file system for MKL)."""
    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=11)
    for index, value in PARDISO_IPARM.items():
        solver.set_iparm(index, value)
    return solver


@functools.cache
def _have_pardiso() -> bool:
    return pardiso_available()


_FACTORED = []  # the matrix whose PARDISO factors are held (one solver per process)


def _pardiso_factors(A: sp.csr_matrix):
    """PARDISO's solve for A, or None (with a SolverFallbackWarning) when it fails.

    The previous factors are freed first, but only when there are some: PARDISO's release
    phase on a solver that never factorized fails (error -1), which stopped the first
    resolution-2 run of the convergence study.
    """
    solver = _pardiso_unsymmetric()
    try:
        if _FACTORED:
            _FACTORED.clear()
            solver.free_memory()
        solver.factorize(A)
        _FACTORED.append(A.shape)
    except Exception as problem:  # noqa: BLE001 - any failure of the optional solver
        note_fallback("pardiso", A.shape[0], problem)
        return None

    def solve(r):
        return solver.solve(A, np.asarray(r, dtype=float))

    return solve


def factorize(K: sp.spmatrix) -> Callable[[np.ndarray], np.ndarray]:
    """Factorize K once; return solve(b). The first solve is checked (backward error).

    The chord iterations of :func:`dragkit.fsi.coupled.solve_step` reuse the factors
    for several right-hand sides; their convergence is watched there. A PARDISO solve
    that refinement cannot bring to the backward error is redone with SuperLU (one note):
    near contact at resolution 2 PARDISO's perturbed pivots stalled at 6e-9 and stopped
    the run; SuperLU's threshold pivoting is the fallback. A SuperLU failure is raised.
    """
    A = sp.csr_matrix(K)
    A.sort_indices()
    raw = None
    if A.shape[0] >= PARDISO_ABOVE and _have_pardiso():
        raw = _pardiso_factors(A)
    pardiso = raw is not None
    if not pardiso:
        raw = _superlu(A)

    checked = False

    def solve(b: np.ndarray) -> np.ndarray:
        nonlocal checked, raw
        if checked:
            return raw(b)
        system = SaddleSystem(K=A, b=np.asarray(b, dtype=float), n_velocity=A.shape[0],
                              pressure_mass=lambda: None)
        try:
            x = refined_solve(system, raw)
        except SolverError as problem:
            if not pardiso:
                raise
            note_fallback("pardiso", A.shape[0], problem)
            raw = _superlu(A)
            x = refined_solve(system, raw)
        checked = True
        return x

    return solve


def _superlu(A: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    return spla.splu(A.tocsc(), permc_spec="COLAMD").solve


def solve_sparse(K: sp.spmatrix, b: np.ndarray) -> np.ndarray:
    """Solve K x = b (checked backward error); PARDISO when available, else SuperLU."""
    return factorize(K)(b)

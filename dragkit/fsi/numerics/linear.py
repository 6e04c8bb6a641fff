"""Sparse direct solves of the (unsymmetric) coupled Newton systems.

The coupled Jacobian is not symmetric (the solid's discrete-gradient tangent is not, and
the interface rows carry 1/dt factors). Small systems go to SuperLU (COLAMD, threshold
pivoting), the others to PARDISO in its real unsymmetric mode 11 when pypardiso is
installed. PARDISO keeps its analysis for a refactorization of the same pattern (within a
Newton solve, and from step to step on a moved mesh), which costs about a quarter of
SuperLU's factorization at every size the runs meet; a fresh analysis costs about as much
as SuperLU (``PARDISO_ABOVE``; ``benchmarks/bench_fsi_linear.py``).
Every solve is checked as the drag solver's are (:mod:`dragkit.stokes.linear`):
componentwise backward error <= 1e-12 after at most three steps of iterative refinement;
a PARDISO solve that misses it is redone with SuperLU, and a SuperLU one that misses it
is a :class:`~dragkit.errors.SolverError` (a retried step in :mod:`dragkit.fsi.numerics.coupled`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...errors import SolverError
from ...stokes.linear import SaddleSystem, note_fallback, pardiso_available, refined_solve

# Unknowns from which PARDISO is used (when installed). On the coupled Jacobians of the level-0
# runs at mu = 1e-3 (1.4e3-6.8e3 unknowns, N = 2 and 3; benchmarks/results/fsi_linear.json) a
# refactorization on a held analysis took 0.22-0.24 of SuperLU's time and a fresh one
# 0.86-0.92, so that PARDISO from 1.5e3 on halved their factorization time against the
# earlier 6e3 (set before the analysis was kept). Smaller systems (the coarse test scenes)
# were not measured and stay with SuperLU.
PARDISO_ABOVE = 1500


PARDISO_IPARM = {
    1: 1,  # use the values below instead of the defaults
    2: 3,  # nested dissection (METIS); minimum degree below MMD_BELOW unknowns (_ordering)
    8: 0,  # iterative refinement only where pivots were perturbed (MKL then does two steps):
    #        two steps always doubled a solve (6.4 against 2.9 ms at 1.1e4 unknowns, N = 3)
    #        for backward errors of 4e-16 instead of 6e-14, and the check asks for 1e-12
    10: 13,  # pivot perturbation 1e-13 (the default for unsymmetric matrices)
    11: 1,  # scaling and
    13: 1,  # weighted matching (the zero pressure blocks)
}

# The fill-reducing ordering of a fresh analysis (iparm 2): minimum degree (0) below MMD_BELOW
# unknowns, METIS's nested dissection above. Measured on coupled Jacobians near contact (one
# thread, the machine shared with one run; analysis / numerical factorization, medians of 3-4):
# N = 2 at 1.06e4 unknowns 0.077 / 0.034 s against METIS's 0.11-0.12 / 0.037 s; N = 3 at 2.04e4
# 0.18-0.22 / 0.07-0.08 s against 0.25-0.29 / 0.07-0.08 s; over 25 steps of the N = 3 run at
# mu = 3e-3 a fresh factorization took 0.24-0.27 s against 0.32-0.33 s. Most of the analysis is
# the weighted matching (0.09 s of 0.39 s without it, at 2e4; it cannot go: the zero blocks
# then leave backward errors of 0.1). On Stokes systems of 1.5e5 and 6.1e5 unknowns minimum
# degree still analyses faster (1.1 against 1.7 s; 5.5-6.1 against 8.2-9.2 s) but factorizes
# 20-40 % slower, and a Newton solve refactorizes two or three times per analysis.
MMD_BELOW = 50_000


def _ordering(unknowns: int) -> int:
    return 0 if unknowns < MMD_BELOW else PARDISO_IPARM[2]


class _Phases:
    """PyPardiso's solver driven phase by phase.

    pypardiso's own factorize() always redoes the analysis, and its solve() compares A with
    the factorized matrix on every call. Here the analysis (phase 11: the ordering,
    the weighted matching and the scaling, ~0.2 s of a fresh 0.25 s factorization at 1.1e4
    coupled unknowns, N = 3 near contact) is kept for a refactorization of the same
    sparsity pattern, which redoes only the numerical factorization (phase 22, ~0.05 s);
    the matching and scaling then come from the analysed matrix's values, and the solve's
    backward-error check (:func:`factorize`) stands guard. Uses pypardiso's
    ``_check_A``/``_call_pardiso`` (0.4.x): any failure there is a failure of the optional
    solver, and SuperLU takes over with a note.
    """

    def __init__(self, solver):
        self.solver = solver
        self.pattern = None  # (indptr, indices) of the analysed matrix; None: nothing held
        self.held = None  # the matrix whose factors PARDISO holds

    def factor(self, A: sp.csr_matrix, reuse_analysis: bool) -> bool:
        """Factorize A; reuse the held analysis if asked and A has its pattern. Returns
        whether it was reused."""
        self.held = None
        self.solver._check_A(A)
        reuse = reuse_analysis and self.pattern is not None and _same_pattern(self.pattern, A)
        if not reuse and self.pattern is not None:
            # free the previous factors, but only when there are some: PARDISO's release
            # phase on a solver that never factorized fails (error -1), which stopped the
            # first resolution-2 run of the convergence study
            self.pattern = None
            self._call(0, A)
        if not reuse:
            self.solver.set_iparm(2, _ordering(A.shape[0]))
        self._call(22 if reuse else 12, A)
        self.pattern, self.held = (A.indptr.copy(), A.indices.copy()), A
        return reuse

    def solve(self, A: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
        """A^-1 b with A's factors: refactorized first if the one solver has moved on to
        another matrix since (an older solve function stays correct, as pypardiso's was)."""
        if self.held is not A:
            self.factor(A, reuse_analysis=True)
        return self._call(33, A, b)

    def _call(self, phase: int, A: sp.csr_matrix, b: np.ndarray | None = None) -> np.ndarray:
        self.solver.set_phase(phase)
        rhs = np.zeros(A.shape[0]) if b is None else np.asfortranarray(b, dtype=float)
        return self.solver._call_pardiso(A, rhs)


def _same_pattern(pattern: tuple[np.ndarray, np.ndarray], A: sp.csr_matrix) -> bool:
    indptr, indices = pattern
    return np.array_equal(indptr, A.indptr) and np.array_equal(indices, A.indices)


@functools.cache
def _pardiso_unsymmetric() -> _Phases:
    """One solver per process (creating one searches the file system for MKL)."""
    import pypardiso

    solver = pypardiso.PyPardisoSolver(mtype=11)
    for index, value in PARDISO_IPARM.items():
        solver.set_iparm(index, value)
    return _Phases(solver)


@functools.cache
def _have_pardiso() -> bool:
    return pardiso_available()


def _pardiso_factors(A: sp.csr_matrix, reuse_analysis: bool):
    """(PARDISO's solve for A, whether the analysis was reused), or (None, False) with a
    SolverFallbackWarning when PARDISO fails."""
    phases = _pardiso_unsymmetric()
    try:
        reused = phases.factor(A, reuse_analysis)
    except Exception as problem:  # noqa: BLE001 - any failure of the optional solver
        phases.pattern = None  # hold nothing that a later refactorization could trust
        note_fallback("pardiso", A.shape[0], problem)
        return None, False
    return (lambda r: phases.solve(A, np.asarray(r, dtype=float))), reused


def factorize(K: sp.spmatrix, reuse_analysis: bool = False) -> Callable[[np.ndarray], np.ndarray]:
    """Factorize K once; return solve(b). The first solve is checked (backward error).

    The chord iterations of :func:`dragkit.fsi.numerics.coupled.solve_step` reuse the factors
    for several right-hand sides; their convergence is watched there. ``reuse_analysis``:
    K is a refactorization within one Newton solve (the same mesh, so the same pattern as
    the solve's previous matrix), and PARDISO may keep its analysis (:class:`_Phases`);
    only within one solve, so that a step's numbers depend on that step alone (a resumed
    run stays bit-identical). A PARDISO solve that refinement cannot bring to the backward
    error is redone after a fresh analysis if the analysis was reused, and then with
    SuperLU (one note): near contact at resolution 2 PARDISO's perturbed pivots stalled at
    6e-9 and stopped the run; SuperLU's threshold pivoting is the fallback. A SuperLU
    failure is raised.
    """
    A = sp.csr_matrix(K)
    A.sort_indices()
    raw, reused = None, False
    if A.shape[0] >= PARDISO_ABOVE and _have_pardiso():
        raw, reused = _pardiso_factors(A, reuse_analysis)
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
            raw, x = _redo(system, A, reused, problem)
        checked = True
        return x

    return solve


def _redo(system: SaddleSystem, A: sp.csr_matrix, reused: bool, problem: SolverError):
    """(solve, x) after an inaccurate PARDISO solve: with a fresh analysis if the held one
    was reused (its matching and scaling came from other values), else with SuperLU."""
    if reused:
        fresh, _ = _pardiso_factors(A, reuse_analysis=False)
        if fresh is None:  # PARDISO failed outright (noted): SuperLU
            raw = _superlu(A)
            return raw, refined_solve(system, raw)
        try:
            return fresh, refined_solve(system, fresh)
        except SolverError as again:
            problem = again
    note_fallback("pardiso", A.shape[0], problem)
    raw = _superlu(A)
    return raw, refined_solve(system, raw)


def _superlu(A: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    return spla.splu(A.tocsc(), permc_spec="COLAMD").solve


def solve_sparse(K: sp.spmatrix, b: np.ndarray) -> np.ndarray:
    """Solve K x = b (checked backward error); PARDISO when available, else SuperLU."""
    return factorize(K)(b)

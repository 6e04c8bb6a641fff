"""The coupled Newton systems' sparse direct solves (dragkit.fsi.numerics.linear)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from dragkit.fsi.numerics import linear
from dragkit.stokes.linear import SolverFallbackWarning, pardiso_available


def saddle(n=400, m=60, seed=0):
    """An unsymmetric saddle-point matrix like the coupled Jacobian (zero pressure block)."""
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=0.02, random_state=rng) + 10 * sp.identity(n)
    B = sp.random(m, n, density=0.05, random_state=rng) + sp.eye(m, n)
    return sp.bmat([[A, B.T], [B, None]], format="csr")


def with_values(K, seed):
    """K's sparsity pattern with other values (a refactorization on the same mesh)."""
    K = sp.csr_matrix(K, copy=True)
    K.data *= 1 + 0.1 * np.random.default_rng(seed).random(K.nnz)
    return K


@pytest.fixture
def real_pardiso(monkeypatch):
    if not pardiso_available():
        pytest.skip("pypardiso is not installed")
    monkeypatch.setattr(linear, "PARDISO_ABOVE", 100)
    linear._pardiso_unsymmetric.cache_clear()
    yield linear._pardiso_unsymmetric()
    linear._pardiso_unsymmetric.cache_clear()


def test_pardiso_factorizes_on_a_fresh_solver_and_again(real_pardiso):
    # The release of previous factors on a solver that never factorized failed (PARDISO
    # error -1) and stopped the first resolution-2 run; now the first and the next work.
    K = saddle()
    b = np.arange(K.shape[0], dtype=float)
    for _ in range(2):
        x = linear.factorize(K)(b)
        assert np.abs(K @ x - b).max() <= 1e-10 * np.abs(b).max()


def test_a_refactorization_keeps_the_analysis_of_the_same_pattern(real_pardiso, monkeypatch):
    reused = []
    factor = real_pardiso.factor
    monkeypatch.setattr(real_pardiso, "factor",
                        lambda A, reuse: reused.append(factor(A, reuse)) or reused[-1])
    K = saddle(seed=3)
    b = np.ones(K.shape[0])
    linear.factorize(K)(b)
    for seed, reuse_analysis in [(1, True), (2, False), (3, True)]:
        K2 = with_values(K, seed)
        x = linear.factorize(K2, reuse_analysis=reuse_analysis)(b)
        assert np.abs(K2 @ x - b).max() <= 1e-10
    other = saddle(seed=4)  # another pattern: analysed afresh even when reuse is asked for
    x = linear.factorize(other, reuse_analysis=True)(b)
    assert np.abs(other @ x - b).max() <= 1e-10
    assert reused == [False, True, False, True, False]


def test_a_fresh_analysis_orders_by_minimum_degree_below_the_threshold(real_pardiso, monkeypatch):
    # minimum degree analyses the coupled systems of the runs (1e4-3e4 unknowns) faster than
    # METIS; above MMD_BELOW METIS's smaller fill wins (measured: dragkit/fsi/linear.py)
    K = saddle(seed=5)
    b = np.ones(K.shape[0])
    orderings = []
    for threshold in (K.shape[0] + 1, K.shape[0]):
        monkeypatch.setattr(linear, "MMD_BELOW", threshold)
        x = linear.factorize(K)(b)
        orderings.append(int(real_pardiso.solver.iparm[1]))  # iparm 2, 0-based
        assert np.abs(K @ x - b).max() <= 1e-10
        refactored = with_values(K, 1)  # a refactorization keeps the analysis and its order
        linear.factorize(refactored, reuse_analysis=True)(b)
        assert int(real_pardiso.solver.iparm[1]) == orderings[-1]
    assert orderings == [0, linear.PARDISO_IPARM[2]]


class Fake:
    """Stands in for linear._Phases: PARDISO factors that are wrong (``perturb``) after a
    fresh analysis, after a reused one, or never."""

    def __init__(self, K, wrong_when=()):
        self.exact = sp.linalg.splu(K.tocsc()).solve
        self.wrong_when, self.pattern, self.last = wrong_when, None, None

    def factor(self, A, reuse_analysis):
        reused = reuse_analysis and self.pattern is not None
        self.pattern, self.last = "held", ("reused" if reused else "fresh")
        return reused

    def solve(self, A, r):
        x = self.exact(r)
        return x * (1 + 0.7 * np.cos(np.arange(r.size))) if self.last in self.wrong_when else x


def use_fake(monkeypatch, fake):
    monkeypatch.setattr(linear, "PARDISO_ABOVE", 100)
    monkeypatch.setattr(linear, "_have_pardiso", lambda: True)
    monkeypatch.setattr(linear, "_pardiso_unsymmetric", lambda: fake)


def test_a_failing_pardiso_falls_back_to_superlu_with_a_note(monkeypatch):
    class Broken:
        pattern = None

        def factor(self, A, reuse_analysis):
            raise RuntimeError("The Pardiso solver failed with error code -1.")

    use_fake(monkeypatch, Broken())
    K = saddle(seed=1)
    b = np.ones(K.shape[0])
    with pytest.warns(SolverFallbackWarning, match="pardiso failed.*superlu"):
        x = linear.factorize(K)(b)
    assert np.abs(K @ x - b).max() <= 1e-10


def test_an_inaccurate_pardiso_solve_is_redone_with_superlu(monkeypatch):
    # near contact at resolution 2 PARDISO's perturbed pivots stalled at a backward error of
    # 6e-9 (needed 1e-12) and stopped the run; now SuperLU redoes that system, with a note
    K = saddle(seed=2)
    use_fake(monkeypatch, Fake(K, wrong_when=("fresh", "reused")))
    b = np.ones(K.shape[0])
    with pytest.warns(SolverFallbackWarning, match="pardiso failed.*backward error"):
        solve = linear.factorize(K)
        x = solve(b)
    assert np.abs(K @ x - b).max() <= 1e-10
    np.testing.assert_allclose(solve(2 * b), 2 * x, rtol=1e-12)  # the chord solves: SuperLU's


def test_an_inaccurate_solve_on_a_reused_analysis_is_redone_after_a_fresh_one(monkeypatch):
    # the held matching and scaling come from another matrix's values: if they spoil a
    # solve, PARDISO analyses this matrix afresh, silently; SuperLU is not needed
    import warnings

    K = saddle(seed=5)
    fake = Fake(K, wrong_when=("reused",))
    use_fake(monkeypatch, fake)
    b = np.ones(K.shape[0])
    linear.factorize(K)(b)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SolverFallbackWarning)
        x = linear.factorize(K, reuse_analysis=True)(b)
    assert fake.last == "fresh"
    assert np.abs(K @ x - b).max() <= 1e-10


def test_a_failed_linear_solve_is_a_retried_step(monkeypatch):
    from dragkit.errors import SolverError
    from dragkit.fsi.numerics import coupled

    def failing(K, reuse_analysis=False):
        raise SolverError("the direct solve reached a backward error of 6.2e-09 only")

    monkeypatch.setattr(coupled, "factorize", failing)

    class Solid:  # the least solve_step needs before its first linear solve
        n_unknowns, n_displacement, fixed_dofs = 2, 2, []

        def step_system(self, u_n, v_n, y, dt, jacobian=True, lag=None):
            return np.ones(2), sp.identity(2, format="csr")

    with pytest.raises(coupled.StepError, match="linear solve failed.*6.2e-09"):
        coupled.solve_step(Solid(), coupled.Coupling(None, 0.0, np.empty((2, 0))), np.zeros(2),
                           np.zeros(2), np.zeros(2), 1e-3, 1.0)


def test_the_follower_term_enters_the_residual_and_the_jacobian_alike():
    # solve_step(follower=(K, g)) solves r(y) - K (y - g) = 0: for a linear r = A y - b that
    # is (A - K) y = b - K g, reached in one Newton iteration (an exact Jacobian); without
    # the term, A y = b
    from dragkit.fsi.numerics import coupled

    A = np.array([[4.0, 1.0], [1.0, 3.0]])
    b = np.array([1.0, 2.0])
    K = sp.csr_matrix(np.array([[0.5, -0.2], [0.3, 0.1]]))
    g = np.array([0.2, -0.1])

    class Solid:  # a linear residual A y - b
        n_unknowns, n_displacement, fixed_dofs = 2, 2, []

        def step_system(self, u_n, v_n, y, dt, jacobian=True, lag=None):
            return A @ y - b, sp.csr_matrix(A) if jacobian else None

    def step(follower=None):
        return coupled.solve_step(Solid(), coupled.Coupling(None, 0.0, np.empty((2, 0))),
                                  np.zeros(2), np.zeros(2), np.zeros(2), 1e-3, 1.0,
                                  follower=follower)

    plain, followed = step(), step((K, g))
    np.testing.assert_allclose(plain.y, np.linalg.solve(A, b), rtol=1e-12)
    np.testing.assert_allclose(followed.y, np.linalg.solve(A - K.toarray(), b - K @ g),
                               rtol=1e-12)
    assert followed.iterations == plain.iterations == 2  # one step, one to see it converged


def test_an_older_solve_refactorizes_once_the_solver_has_moved_on(real_pardiso):
    # one PARDISO solver per process holds one matrix's factors: a solve function of an
    # earlier matrix must not use a later matrix's factors
    K, L = saddle(seed=6), saddle(seed=7)
    b = np.ones(K.shape[0])
    solve_K = linear.factorize(K)
    solve_K(b)  # the checked first solve
    linear.factorize(L)(b)
    x = solve_K(b)
    assert np.abs(K @ x - b).max() <= 1e-10

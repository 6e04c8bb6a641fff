"""The coupled Newton systems' sparse direct solves (dragkit.fsi.linear)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from dragkit.fsi import linear
from dragkit.stokes.linear import SolverFallbackWarning, pardiso_available


def saddle(n=400, m=60, seed=0):
    """An unsymmetric saddle-point matrix like the coupled Jacobian (zero pressure block)."""
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=0.02, random_state=rng) + 10 * sp.identity(n)
    B = sp.random(m, n, density=0.05, random_state=rng) + sp.eye(m, n)
    return sp.bmat([[A, B.T], [B, None]], format="csr")


@pytest.mark.skipif(not pardiso_available(), reason="pypardiso is not installed")
def test_pardiso_factorizes_on_a_fresh_solver_and_again(monkeypatch):
    # The release of previous factors on a solver that never factorized failed (PARDISO
    # error -1) and stopped the first resolution-2 run; now the first and the next work.
    monkeypatch.setattr(linear, "PARDISO_ABOVE", 100)
    linear._pardiso_unsymmetric.cache_clear()
    monkeypatch.setattr(linear, "_FACTORED", [])
    K = saddle()
    b = np.arange(K.shape[0], dtype=float)
    for _ in range(2):
        x = linear.factorize(K)(b)
        assert np.abs(K @ x - b).max() <= 1e-10 * np.abs(b).max()


def test_a_failing_pardiso_falls_back_to_superlu_with_a_note(monkeypatch):
    class Broken:
        def factorize(self, A):
            raise RuntimeError("The Pardiso solver failed with error code -1.")

        def free_memory(self):
            pass

    monkeypatch.setattr(linear, "PARDISO_ABOVE", 100)
    monkeypatch.setattr(linear, "_have_pardiso", lambda: True)
    monkeypatch.setattr(linear, "_pardiso_unsymmetric", lambda: Broken())
    K = saddle(seed=1)
    b = np.ones(K.shape[0])
    with pytest.warns(SolverFallbackWarning, match="pardiso failed.*superlu"):
        x = linear.factorize(K)(b)
    assert np.abs(K @ x - b).max() <= 1e-10


def test_an_inaccurate_pardiso_solve_is_redone_with_superlu(monkeypatch):
    # near contact at resolution 2 PARDISO's perturbed pivots stalled at a backward error of
    # 6e-9 (needed 1e-12) and stopped the run; now SuperLU redoes that system, with a note
    K = saddle(seed=2)
    exact = sp.linalg.splu(K.tocsc()).solve

    class Perturbed:  # factors so wrong that three refinement steps cannot fix them
        def factorize(self, A):
            pass

        def free_memory(self):
            pass

        def solve(self, A, r):
            return exact(r) * (1 + 0.7 * np.cos(np.arange(r.size)))

    monkeypatch.setattr(linear, "PARDISO_ABOVE", 100)
    monkeypatch.setattr(linear, "_have_pardiso", lambda: True)
    monkeypatch.setattr(linear, "_pardiso_unsymmetric", lambda: Perturbed())
    monkeypatch.setattr(linear, "_FACTORED", [])
    b = np.ones(K.shape[0])
    with pytest.warns(SolverFallbackWarning, match="pardiso failed.*backward error"):
        solve = linear.factorize(K)
        x = solve(b)
    assert np.abs(K @ x - b).max() <= 1e-10
    np.testing.assert_allclose(solve(2 * b), 2 * x, rtol=1e-12)  # the chord solves: SuperLU's


def test_a_failed_linear_solve_is_a_retried_step(monkeypatch):
    from dragkit.errors import SolverError
    from dragkit.fsi import coupled

    def failing(K):
        raise SolverError("the direct solve reached a backward error of 6.2e-09 only")

    monkeypatch.setattr(coupled, "factorize", failing)

    class Solid:  # the least solve_step needs before its first linear solve
        n_unknowns, n_displacement, fixed_dofs = 2, 2, []

        def step_system(self, u_n, v_n, y, dt, jacobian=True):
            return np.ones(2), sp.identity(2, format="csr")

    with pytest.raises(coupled.StepError, match="linear solve failed.*6.2e-09"):
        coupled.solve_step(Solid(), coupled.Coupling(None, 0.0, np.empty((2, 0))), np.zeros(2),
                           np.zeros(2), np.zeros(2), 1e-3, 1.0)

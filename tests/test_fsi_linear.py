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

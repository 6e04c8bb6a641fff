"""The Stokes solve on one mesh: linear solvers, D and D_check (dragkit.stokes)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.errors import InputError
from dragkit.geometry import Sphere
from dragkit.meshing import MeshSizing, build_meshes
from dragkit.reference import reference_drag
from dragkit.stokes import pardiso_available, solve_stokes, to_skfem
from dragkit.stokes.linear import resolve


@pytest.fixture(scope="module")
def ladder():
    return [to_skfem(r) for r in build_meshes(Sphere(), 0.05, 40.0, sizing=MeshSizing(c=0.6),
                                               levels=3)]


@pytest.mark.parametrize("dim", [2, 3])
def test_direct_and_iterative_solvers_agree(ladder, dim):
    solvers = ["superlu", "minres"] + (["pardiso"] if pardiso_available() else [])
    values = [solve_stokes(ladder[0], dim, s).D for s in solvers]
    # Direct solves reach a relative residual of 1e-10 (checked inside); MINRES stops at
    # 1e-13, and D is quadratic in the velocity error, so all agree to far below 1e-9.
    assert_allclose(values, values[0], rtol=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
def test_dissipation_converges_at_order_four(ladder, dim):
    exact = reference_drag(dim, 0.05)
    errors = [abs(solve_stokes(m, dim).D - exact) / exact for m in ladder]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # Taylor-Hood P2/P1 on P2-curved cells: energy error O(size^2), D error O(size^4);
    # measured 3.7-4.1 on these levels.
    assert np.all(rates > 3.3), f"observed orders {rates}"


@pytest.mark.parametrize("dim", [2, 3])
def test_traction_converges_to_the_dissipation(ladder, dim):
    solutions = [solve_stokes(m, dim) for m in ladder]
    gaps = np.array([abs(s.D_check - s.D) / s.D for s in solutions])
    # The traction uses gradients on the boundary: O(size^2), measured rate 1.7-2.1.
    rates = np.log2(gaps[:-1] / gaps[1:])
    assert np.all(rates > 1.5), f"gaps {gaps}, rates {rates}"
    # measured on this ladder (h/R = 0.05, 4e4 unknowns on the finest level): 6.4e-4 (N = 3)
    assert gaps[-1] < 1e-3


def test_unknown_solver_is_refused():
    with pytest.raises(InputError, match="`solver`"):
        resolve("cholesky")

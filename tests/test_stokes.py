"""The Stokes solve on one mesh: linear solvers, D and D_check (dragkit.stokes)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit import drag
from dragkit.errors import InputError, SolverError
from dragkit.geometry import Sphere
from dragkit.meshing import MeshSizing, build_meshes
from dragkit.reference import reference_drag
from dragkit.stokes import linear, pardiso_available, solve_stokes, to_skfem
from dragkit.stokes.linear import SolverFallbackWarning, resolve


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
    for name in ("cholesky", ["superlu"], None):  # a list was a TypeError (unhashable)
        with pytest.raises(InputError, match="`solver`"):
            resolve(name)


def _fail_like_a_broken_pardiso(system):
    raise SolverError("the direct solve reached a backward error of 3.0e-02 only")


def test_a_failing_optional_solver_falls_back_to_superlu(ladder, monkeypatch):
    monkeypatch.setattr(linear, "pardiso_available", lambda: True)
    monkeypatch.setitem(linear.SOLVERS, "pardiso", _fail_like_a_broken_pardiso)
    with pytest.warns(SolverFallbackWarning, match="pardiso failed .* solved it with superlu"
                      ) as caught:
        solution = solve_stokes(ladder[0], 3, "pardiso")
    assert len(caught) == 1 and "\n" not in str(caught[0].message)  # a one-line note
    assert solution.solver == "superlu (fallback: pardiso failed)"
    reference = solve_stokes(ladder[0], 3, "superlu")
    assert reference.solver == "superlu"
    assert solution.D == reference.D  # the same solver on the same system


def test_a_missing_optional_solver_falls_back_to_superlu(monkeypatch):
    monkeypatch.setattr(linear, "pardiso_available", lambda: False)
    assert resolve("auto") == "superlu"  # the default install: SuperLU, no note
    with pytest.warns(SolverFallbackWarning, match="pardiso is not installed"):
        result = drag("sphere", 0.5, dim=3, rtol=1e-3, solver="pardiso", method="fem")
    assert result.solver == "superlu" and result.converged


def test_the_cli_shows_a_fallback_as_one_line(monkeypatch, capsys):
    from dragkit.cli import main

    monkeypatch.setattr(linear, "pardiso_available", lambda: False)
    code = main(["drag", "--dim", "2", "--h", "0.5", "--rtol", "1e-3", "--solver", "pardiso",
                 "--json"])
    out = capsys.readouterr()
    assert code == 0
    notes = [line for line in out.err.splitlines() if line]
    assert notes == ["dragkit: note: pardiso is not installed (pip install 'dragkit[fast]', "
                     "x86 only); using superlu"]
    assert '"solver": "superlu"' in out.out

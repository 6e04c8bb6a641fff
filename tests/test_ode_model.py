"""The model as data (Problem, Effects) and its assembly (terms, Jacobian, energy)."""

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.errors import InputError
from dragkit.ode import Effects, Problem, paper_problem
from dragkit.ode.laws import D2Law
from dragkit.ode.system import assemble

STATES = {  # (s, v, xi, u, E) near contact, in flight, and with xi < 0
    "contact": [math.log(1e-7), -1e-3, 0.01, -0.4, 0.1],
    "flight": [math.log(0.2), 0.3, -0.004, 0.45, 0.2],
}


def numerical_jacobian(fun, y, step=1e-7):
    columns = []
    for j in range(y.size):
        dy = np.zeros_like(y)
        dy[j] = step * max(1.0, abs(y[j]))
        columns.append((np.asarray(fun(0.0, y + dy)) - np.asarray(fun(0.0, y - dy))) / (2 * dy[j]))
    return np.column_stack(columns)


@pytest.mark.parametrize("effects", [
    Effects(), Effects(shape_coupling=False), Effects(farfield=False, body_force=3.0),
    Effects(spring=False), Effects(spring=False, body_force=-1.0),
], ids=["all", "no-coupling", "body-force", "rigid", "rigid-buoyant"])
@pytest.mark.parametrize("state", STATES)
def test_analytic_jacobian_matches_central_differences(effects, state):
    system = assemble(paper_problem(1e-2, effects=effects))
    y = np.array(STATES[state])
    y = y if effects.spring else y[[0, 1, 4]]
    J = system.jac(0.0, y)
    # central differences, step 1e-7 relative: truncation + rounding ~1e-7 of the largest entry
    assert_allclose(J, numerical_jacobian(system.fun, y), rtol=1e-6, atol=1e-7 * np.abs(J).max())


@pytest.mark.parametrize("effects", [Effects(), Effects(body_force=2.5), Effects(spring=False),
                                     Effects(spring=False, body_force=2.5)],
                         ids=["spring", "spring+force", "rigid", "rigid+force"])
def test_energy_identity_holds_for_the_right_hand_side(effects):
    """d/dt (F + E) = grad(F + E) . f(y) = 0 exactly, at any state (the identity (EE))."""
    system = assemble(paper_problem(3e-2, effects=effects))
    for state in STATES.values():
        y = np.array(state) if effects.spring else np.array(state)[[0, 1, 4]]

        def total(y_):
            return sum(part for part in system.energy_parts(y_[:, None]).values())[0]

        gradient = [(total(y + e) - total(y - e)) / (2e-7) for e in 1e-7 * np.eye(y.size)]
        rate = float(np.dot(gradient, system.fun(0.0, y)))
        scale = max(abs(g * f) for g, f in zip(gradient, system.fun(0.0, y)))
        assert abs(rate) < 1e-6 * scale  # central differences on a quadratic: ~1e-9 relative


def test_only_the_declared_effects_are_assembled():
    names = [t.name for t in assemble(paper_problem(1e-2)).terms]
    assert names == ["kinematics", "spring", "drag"]
    names = [t.name for t in assemble(paper_problem(
        1e-2, effects=Effects(spring=False, body_force=1.0))).terms]
    assert names == ["kinematics", "drag", "body force"]
    drag = assemble(paper_problem(1e-2, effects=Effects(farfield=False))).terms[-1]
    assert [law.name for law in drag.sources] == ["paper"]
    assert assemble(paper_problem(1e-2, effects=Effects(spring=False))).layout == ("s", "v", "E")


def test_shape_coupling_off_evaluates_the_drag_at_xi_zero():
    coupled = assemble(paper_problem(1e-2, c2=20.0))
    frozen = assemble(paper_problem(1e-2, c2=20.0, effects=Effects(shape_coupling=False)))
    rigid_shell = assemble(paper_problem(1e-2, c2=0.0))
    y = np.array(STATES["contact"])
    assert_allclose(frozen.fun(0.0, y), rigid_shell.fun(0.0, y), rtol=1e-14)
    assert not np.allclose(coupled.fun(0.0, y), frozen.fun(0.0, y))


def test_body_force_does_not_load_the_spring():
    """A uniform acceleration moves shell and inner mass together: xi'' is unchanged."""
    free = assemble(paper_problem(1e-2, effects=Effects(farfield=False)))
    loaded = assemble(paper_problem(1e-2, effects=Effects(farfield=False, body_force=9.2)))
    y = np.array(STATES["flight"])
    difference = np.asarray(loaded.fun(0.0, y)) - np.asarray(free.fun(0.0, y))
    assert_allclose(difference, [0.0, -1.0, 0.0, -1.0, 0.0], atol=1e-12)  # g = 9.2 / 9.2


def test_scales_follow_the_energy_bound():
    system = assemble(paper_problem(1e-2))
    # F(0) = (1 + a) hdot0^2: V = |hdot0|, |xi| <= sqrt(F m / k) (footnote of §4.1: ~1e-2)
    assert_allclose(system.scale[1], 0.5, rtol=1e-14)
    assert_allclose(system.scale[2], math.sqrt((1 + 1 / 8.2) * 0.25 * 8.2 / 1e4), rtol=1e-14)


@pytest.mark.parametrize("change, name", [
    ({"M": -1.0}, "`M`"), ({"m": 0.0}, "`m`"), ({"k": -5.0}, "`k`"), ({"t_end": 0.0}, "`t_end`"),
    ({"h0": 0.0}, "`h0`"), ({"rtol": 1e-20}, "`rtol`"), ({"method": "Euler"}, "`method`"),
    ({"h_ref": 0.5}, "`h_ref`"), ({"hdot0": math.nan}, "`hdot0`"), ({"c3": -1.0}, "`c3`"),
    ({"law": "paper"}, "`law`"),
])
def test_problem_validation_names_the_argument(change, name):
    with pytest.raises(InputError, match=name):
        paper_problem(1e-2, **change)


@pytest.mark.parametrize("mu", [-0.1, 0.0, math.inf])
def test_viscosity_must_be_positive(mu):
    with pytest.raises(InputError, match="`mu`"):
        paper_problem(mu)


def test_rigid_body_has_no_xi_and_needs_no_stiffness():
    problem = paper_problem(1e-2, k=0.0, effects=Effects(spring=False))
    assert problem.k == 0.0
    with pytest.raises(InputError, match="`xi0`"):
        paper_problem(1e-2, xi0=0.01, effects=Effects(spring=False))
    with pytest.raises(InputError, match="`spring`"):
        Effects(spring="yes")
    with pytest.raises(InputError, match="`effects`"):
        Problem(law=D2Law(), mu=1.0, M=1.0, m=1.0, k=1.0, h0=1.0, hdot0=-1.0, t_end=1.0,
                effects={"spring": True})


def test_problems_are_frozen_and_replaceable():
    problem = paper_problem(1e-2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        problem.mu = 1.0
    assert dataclasses.replace(problem, mu=1e-3).mu == 1e-3


def test_the_reduced_model_never_imports_the_fem_stack():
    """A full scene run through the CLI, in a fresh interpreter, loads no FEM module."""
    import subprocess
    import sys
    from pathlib import Path

    scene = Path(__file__).resolve().parents[1] / "scenes" / "sphere-settling.toml"
    code = (
        "import sys\n"
        "from dragkit.cli import main\n"
        f"assert main(['simulate', {str(scene)!r}, '--json']) == 0\n"
        "banned = [m for m in sys.modules if m.split('.')[0] in ('skfem', 'gmsh') or m in\n"
        "          ('dragkit.stokes', 'dragkit.meshing', 'dragkit.drag')]\n"
        "assert not banned, banned\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr

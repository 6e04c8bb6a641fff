"""The solid's fast assembly against the scikit-fem reference forms, and its Jacobian.

Random states of a few 1e-3 strain on the coarse ball (both N) and the CSM beam: the
fast residual must equal the reference residual (tests/oracles/solid_reference.py) to
rounding, and the Jacobian must match central differences of the residual to the
differences' own truncation error (about 1e-8 relative at these step sizes).
"""

import numpy as np
import pytest
from oracles import solid_reference as ref

from dragkit.solid import (
    IncompressibleNeoHooke,
    NeoHooke,
    SaintVenantKirchhoff,
    Solid,
    ball,
    beam,
)


@pytest.fixture(scope="module", params=[2, 3])
def ball_mesh(request):
    return ball(0.2, request.param, resolution=0)


def random_state(solid, seed=0, strain=1e-3):
    rng = np.random.default_rng(seed)
    n = solid.n_displacement
    size = 1e-3 * 0.2  # the coarse ball's smallest cells are ~1e-3 R; keep J > 0
    y = np.zeros(solid.n_unknowns)
    y[:n] = strain * size * rng.standard_normal(n)
    y[n:] = 10.0 * rng.standard_normal(solid.n_unknowns - n)
    y[solid.fixed_dofs] = 0.0
    u_a = strain * size * rng.standard_normal(n)
    u_a[solid.fixed_dofs[solid.fixed_dofs < n]] = 0.0
    return u_a, rng.standard_normal(n), y


@pytest.mark.parametrize("material", [IncompressibleNeoHooke(5e4), SaintVenantKirchhoff(5e4, 0.3)])
def test_fast_residual_equals_the_reference_forms(ball_mesh, material):
    solid = Solid(ball_mesh, material, 1001.0, body_force=(0.0, -9.81))
    u_a, v_a, y = random_state(solid)
    fast, _ = solid.step_system(u_a, v_a, y, 1e-3)
    slow = ref.step_residual(solid, u_a, v_a, y, 1e-3)
    assert np.abs(fast - slow).max() <= 1e-11 * np.abs(slow).max()
    energy = ref.elastic_energy(solid, y)
    assert solid.elastic_energy(y) == pytest.approx(energy, rel=1e-9)


@pytest.mark.parametrize("material", [IncompressibleNeoHooke(5e4), NeoHooke(5e4, 0.45),
                                      SaintVenantKirchhoff(5e4, 0.3)])
def test_jacobians_match_central_differences(ball_mesh, material):
    solid = Solid(ball_mesh, material, 1001.0)
    u_a, v_a, y = random_state(solid, seed=1)
    rng = np.random.default_rng(2)
    d = rng.standard_normal(solid.n_unknowns) * np.where(
        np.arange(solid.n_unknowns) < solid.n_displacement, np.abs(y[:solid.n_displacement]).max(),
        10.0)
    for system in (lambda z: solid.step_system(u_a, v_a, z, 1e-3), solid.static_system):
        _, J = system(y)
        eps = 1e-4
        fd = (system(y + eps * d)[0] - system(y - eps * d)[0]) / (2 * eps)
        assert np.abs(fd - J @ d).max() <= 1e-7 * np.abs(fd).max()


def test_mass_and_body_force_integrate_the_density():
    # sum of M over u_z rows = rho * meridian area [x r]; f_ext sums to rho * b * that.
    mesh = beam(0.01)
    solid = Solid(mesh, SaintVenantKirchhoff(5e5, 0.4), 1000.0, body_force=(0.0, -2.0))
    n = solid.n_nodes
    area = float(np.sum(solid.basis.dx))
    ones = np.r_[np.zeros(n), np.ones(n)]
    assert ones @ (solid.mass @ ones) == pytest.approx(1000.0 * area, rel=1e-12)
    assert solid.f_ext.sum() == pytest.approx(-2.0 * 1000.0 * area, rel=1e-12)
    # the bar's area, 0.02 x 0.4 minus the circular segment x < 0.2 + sqrt(R^2 - s^2),
    # int_{-a}^{a} sqrt(R^2 - s^2) ds = a sqrt(R^2 - a^2) + R^2 arcsin(a/R), a = 0.01, R = 0.05;
    # the P2 arc differs from the circle by ~(size/R)^4 ~ 1e-5 of the segment
    segment = 0.01 * np.sqrt(0.05**2 - 0.01**2) + 0.05**2 * np.arcsin(0.2)
    assert area == pytest.approx(0.02 * 0.4 - segment, rel=1e-7)


def test_min_jacobian_flags_an_inverted_state(ball_mesh):
    solid = Solid(ball_mesh, IncompressibleNeoHooke(5e4), 1001.0)
    assert solid.min_jacobian(np.zeros(solid.n_displacement)) == 1.0
    squash = np.zeros(solid.n_displacement)
    x, z = solid.reference_points
    squash[solid.n_nodes:] = -1.5 * (z + 0.2)  # u_z = -1.5 (z + R): the ball flips over
    assert solid.min_jacobian(squash) < 0
    with pytest.raises(ValueError):
        solid.step_system(squash, squash, np.zeros(solid.n_unknowns), 0.0)

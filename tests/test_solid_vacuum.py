"""The solid alone: a free ball in vacuum conserves energy and rings at its modal frequency.

The paper's ball (§4.2: R = 0.2, rho_s = 1001, G = 5e4), incompressible neo-Hookean, on
the coarse mesh (resolution 0). It starts undeformed with the velocity of its lowest mode
that moves the bottom point (amplitude 1e-4 R), so that u_0 satisfies the constraint J = 1.
"""

import numpy as np
import pytest
from conftest import RHO, G, R  # the paper's §4.2 ball

from dragkit.solid import (
    IncompressibleNeoHooke,
    NeoHooke,
    SaintVenantKirchhoff,
    Solid,
    ball,
    bottom_mode,
    integrate,
    modes,
    satisfy_constraint,
)


@pytest.fixture(scope="module", params=[2, 3])
def ringing(request):
    mesh = ball(R, request.param, resolution=0)
    solid = Solid(mesh, IncompressibleNeoHooke(G), RHO)
    omega, shapes = modes(solid, 3)
    j, phi = bottom_mode(solid, omega, shapes)
    steps_per_period, periods = 10, 10
    dt = 2 * np.pi / omega[j] / steps_per_period
    bottom = solid.node_dofs(mesh.interface_nodes[:1])[1, 0]
    run = integrate(solid, np.zeros(solid.n_displacement), 1e-4 * R * omega[j] * phi, dt,
                    steps_per_period * periods, track=[bottom])
    return omega[j], dt, run


def test_energy_is_conserved_in_vacuum(ringing):
    # The discrete gradient makes the step exactly conservative: only Newton's tolerance
    # (1e-12 of the displacement) and rounding remain; the issue asks <= 1e-6 over 10 periods.
    _, _, run = ringing
    drift = np.abs(run.energy - run.energy[0]) / run.energy[0]
    assert drift.max() < 1e-10, drift.max()
    assert np.all(run.elastic[1:] > 0) and run.kinetic[0] > 0


def test_the_bottom_point_rings_at_the_modal_frequency(ringing):
    # The midpoint rule turns a linear oscillator of frequency omega by exactly
    # theta = 2 arctan(omega dt / 2) per step, so the samples obey
    # x_(n+1) + x_(n-1) = 2 cos(theta) x_n; theta is fitted by least squares and mapped back,
    # omega = (2/dt) tan(theta / 2). This must equal the eigenvalue computed by `modes`
    # (same mesh, mass and stiffness); what is left is the amplitude's nonlinearity
    # (~(1e-4)^2) and Newton's tolerance.
    omega, dt, run = ringing
    x = run.tracked[:, 0]
    cos_theta = x[1:-1] @ (x[2:] + x[:-2]) / (2 * x[1:-1] @ x[1:-1])
    measured = 2.0 / dt * np.tan(np.arccos(cos_theta) / 2)
    assert measured == pytest.approx(omega, rel=1e-6)


@pytest.mark.parametrize(("dim", "material"), [
    (2, IncompressibleNeoHooke(G)), (3, IncompressibleNeoHooke(G)), (3, NeoHooke(G, 0.45)),
    (3, SaintVenantKirchhoff(G, 0.3))])
def test_large_strains_conserve_energy_too(dim, material):
    # The discrete gradients are exact for any strain, not only in the linear regime:
    # a kick of ~5 % strain (bottom velocity 0.05 R omega) for a few coarse steps.
    mesh = ball(R, dim, resolution=0)
    solid = Solid(mesh, material, RHO, body_force=(0.0, -9.81))
    omega, shapes = modes(solid, 1)
    dt = 2 * np.pi / omega[0] / 8
    phi = shapes[:, 0] / np.abs(shapes[:, 0]).max()
    run = integrate(solid, np.zeros(solid.n_displacement), 0.05 * R * omega[0] * phi, dt, 6)
    strain = np.abs(run.u[: solid.n_displacement]).max() / R
    assert strain > 0.005
    assert np.abs(run.energy - run.energy[0]).max() <= 1e-10 * run.kinetic[0]


@pytest.mark.parametrize("dim", [2, 3])
def test_a_pre_deformed_ball_rings_with_constant_energy(dim):
    # The vacuum check: pre-deformed (1 % of R in the lowest shape mode, projected
    # onto J = 1 weakly), released from rest.
    mesh = ball(R, dim, resolution=0)
    solid = Solid(mesh, IncompressibleNeoHooke(G), RHO)
    omega, shapes = modes(solid, 1)
    phi = shapes[:, 0] / np.abs(shapes[:, 0]).max()
    y0 = satisfy_constraint(solid, 1e-2 * R * phi)
    n = solid.n_displacement
    r, _ = solid.static_system(y0)
    assert np.abs(r[n:]).max() <= 1e-12 * G * R**2  # the constraint rows hold
    assert np.abs(y0[:n] - 1e-2 * R * phi).max() <= 1e-2 * 1e-2 * R  # a second-order change
    dt = 2 * np.pi / omega[0] / 10
    run = integrate(solid, y0, np.zeros(n), dt, 20)
    assert run.elastic[0] > 0 and run.kinetic.max() > 0.5 * run.elastic[0]
    assert np.abs(run.energy - run.energy[0]).max() <= 1e-10 * run.energy[0]

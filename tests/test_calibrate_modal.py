"""The reduced model's M, m, k from the ball's lowest bottom-moving mode (issue 14.1).

The paper's ball (§4.2: R = 0.2, rho_s = 1001, G = 5e4), incompressible neo-Hookean, on
the coarse reference mesh (resolution 0). The independent check is a free run of the
solid alone in vacuum with its own energy-conserving midpoint stepper
(dragkit.solid.integrate): its ringing frequency and its energy per squared amplitude of
xi_b (the bottom's approach to the centre of mass, measured on the run) give omega and
k_b = 2E / A^2 without the eigenvectors' normalisation; m_b = k_b / omega^2.
"""

import math

import numpy as np
import pytest
from conftest import RHO, G, R  # the paper's §4.2 ball

from dragkit.calibrate import ball_mode, reduce_mode
from dragkit.errors import InputError


@pytest.fixture(scope="module", params=[2, 3])
def mode(request):
    return ball_mode(request.param, R, RHO, G, resolution=0)


def _free_run(dim, omega):
    """The free ringing of the solid alone; returns (t, xi_b(t), energy, dt) (full body)."""
    from dragkit.solid import IncompressibleNeoHooke, Solid, ball, bottom_mode, integrate, modes
    from dragkit.stokes.solve import geometry_factor

    mesh = ball(R, dim, resolution=0)
    solid = Solid(mesh, IncompressibleNeoHooke(G), RHO)
    freqs, shapes = modes(solid, 3)
    j, phi = bottom_mode(solid, freqs, shapes)
    dt = 2 * math.pi / omega / 16
    bottom = solid.node_dofs(mesh.interface_nodes[:1])[1, 0]
    vertical = solid.node_dofs(np.arange(solid.n_displacement // 2))[1]
    run = integrate(solid, np.zeros(solid.n_displacement), 1e-4 * R * omega * phi, dt, 16 * 4,
                    track=np.r_[bottom, vertical])
    weights = solid.mass @ np.isin(np.arange(solid.n_displacement), vertical).astype(float)
    z_c = run.tracked[:, 1:] @ weights[vertical] / weights[vertical].sum()  # centre of mass
    xi_b = run.tracked[:, 0] - z_c
    return run.t, xi_b, geometry_factor(dim) * run.energy[0], dt


def test_modal_mass_and_stiffness_match_a_free_run_in_vacuum(mode):
    t, xi_b, energy, dt = _free_run(mode.dim, mode.omega)
    # The midpoint rule rings at omega_h with tan(omega_h dt / 2) = omega dt / 2 and keeps
    # the invariant E = (1/2) k A^2 exactly for a linear oscillator (A the amplitude of the
    # discrete sinusoid); what is left is the amplitude's nonlinearity (~1e-4) and Newton's
    # tolerance. The issue asks 1e-3.
    i = np.flatnonzero(np.sign(xi_b[1:]) != np.sign(xi_b[:-1]))[1:]
    zeros = t[i] - xi_b[i] * (t[i + 1] - t[i]) / (xi_b[i + 1] - xi_b[i])
    omega_h = math.pi * (len(zeros) - 1) / (zeros[-1] - zeros[0])
    omega = 2.0 / dt * math.tan(omega_h * dt / 2)
    basis = np.column_stack([np.sin(omega_h * t), np.cos(omega_h * t)])
    coefficients = np.linalg.lstsq(basis, xi_b, rcond=None)[0]
    k_b = 2.0 * energy / float(coefficients @ coefficients)
    assert omega == pytest.approx(mode.omega, rel=1e-3)
    assert k_b == pytest.approx(mode.k_b, rel=1e-3)
    assert k_b / omega**2 == pytest.approx(mode.m_b, rel=1e-3)


def test_mode_and_masses_are_those_of_the_ball(mode):
    # Total mass: rho pi R^2 (N = 2, per unit length) or rho (4/3) pi R^3 (N = 3), to the
    # area of the coarse curved P2 mesh (measured 3.8e-6 short for N = 2 at resolution 0).
    exact = RHO * math.pi * R**2 if mode.dim == 2 else RHO * 4 / 3 * math.pi * R**3
    assert mode.M_total == pytest.approx(exact, rel=1e-5)
    assert 0.0 < mode.m_b < mode.M_total and mode.index == 0
    # the elliptic (N = 2) / l = 2 (N = 3) mode: the top moves down as the bottom moves up
    assert mode.shape[1, 0] == 1.0 and mode.shape[1, -1] == pytest.approx(-1.0, rel=1e-2)


def test_driving_point_reduction_is_the_balls_rigid_plus_mode_truncation(mode):
    r = reduce_mode(mode)
    assert r.M + r.m == pytest.approx(mode.M_total, rel=1e-12)
    assert r.omega == pytest.approx(mode.omega, rel=1e-12)  # the vacuum ringing is kept
    rng = np.random.default_rng(14)
    for h_dot, xi_dot, xi in rng.normal(size=(5, 3)):
        xi_b_dot, xi_b = xi_dot / r.xi_per_xi_b, xi / r.xi_per_xi_b
        ball_kinetic = 0.5 * mode.M_total * (h_dot - xi_b_dot) ** 2 + 0.5 * mode.m_b * xi_b_dot**2
        reduced_kinetic = 0.5 * r.M * h_dot**2 + 0.5 * r.m * (h_dot - xi_dot) ** 2
        assert reduced_kinetic == pytest.approx(ball_kinetic, rel=1e-12)
        assert 0.5 * r.k * xi**2 == pytest.approx(0.5 * mode.k_b * xi_b**2, rel=1e-12)


def test_modal_reduction_keeps_the_mode_but_not_the_frequency(mode):
    r = reduce_mode(mode, "modal")
    assert (r.m, r.k, r.xi_per_xi_b) == (mode.m_b, mode.k_b, 1.0)
    assert r.M == pytest.approx(mode.M_total - mode.m_b)
    assert r.omega > 1.2 * mode.omega  # its shell rings too: sqrt(k (1/M + 1/m)) > omega


def test_mode_profiles_flatten_as_the_bottom_approaches_the_centre(mode):
    from dragkit.geometry import Profile

    gamma = {}
    for xi_b in (-0.01 * R, 0.0, 0.01 * R):
        x, z = mode.profile(xi_b)
        gamma[xi_b] = Profile(x=tuple(x), z=tuple(z)).local_law[1]
    # undeformed: the circle's psi ~ x^2 / (2R), to the spline through the mesh nodes
    assert gamma[0.0] == pytest.approx(1 / (2 * R), rel=1e-3)
    assert gamma[0.01 * R] < gamma[0.0] < gamma[-0.01 * R]


def test_bad_mapping_and_a_mode_that_does_not_move_the_bottom():
    with pytest.raises(InputError, match="`mapping` must be one of"):
        reduce_mode(ball_mode(2, R, RHO, G, resolution=0), "lumped")
    from dragkit.calibrate import modal

    class Still:  # a solid whose modes leave the bottom point at rest
        geometry = type("geometry", (), {"interface_nodes": [0]})

        def node_dofs(self, nodes):
            return np.array([[0], [1]])

    shapes = np.zeros((4, 2))
    shapes[2:, :] = 1.0
    with pytest.raises(InputError, match="moves its bottom point"):
        modal._bottom_mode(Still(), shapes)


def test_the_mode_is_lambs_lowest_shape_mode(mode):
    # Lamb (1882): the exact n = 2 (N = 2) / l = 2 (N = 3) frequency of the incompressible
    # disk/ball, dragkit.testing.solid_analytic; the coarse mesh is measured 2.9e-5 (N = 2) high.
    from dragkit.testing.solid_analytic import incompressible_frequencies

    exact = incompressible_frequencies(mode.dim, 2)[0] * math.sqrt(G / RHO) / R
    assert mode.omega == pytest.approx(exact, rel=1e-4)


def test_the_mode_is_taken_on_the_fsi_scene_s_own_ball_mesh(mode):
    # run.surface_size / run.surface_growth of an FSI scene reach the modal analysis: a
    # finer bottom changes the mesh (more surface nodes, its first edge) and, a little,
    # the mode; the frequency stays the same to the discretisation error
    finer = ball_mode(mode.dim, R, RHO, G, resolution=0, size_bottom=2e-4, growth=0.05)
    first = np.hypot(*(finer.surface[:, 2] - finer.surface[:, 0]))
    assert first == pytest.approx(2e-4, rel=0.2)
    assert finer.surface.shape[1] > 2 * mode.surface.shape[1]
    assert (finer.size_bottom, finer.growth) == (2e-4, 0.05)
    assert finer.omega == pytest.approx(mode.omega, rel=1e-2)

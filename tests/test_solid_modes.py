"""Free vibrations of the linearised ball against the exact frequencies (Lamb 1882).

The exact values of omega R / c_s come from :mod:`dragkit.testing.solid_analytic` (traction-free
incompressible disk and ball). On the coarse mesh (resolution 0, 960 unknowns) the lowest
mode is within 3e-5 (measured; 1e-7 at resolution 2): N = 2, 2.35389 (exact 2.353888);
N = 3, 2.66562 (exact 2.665622), in units of c_s / R.
"""

import numpy as np
import pytest
from conftest import RHO, G, R  # the paper's §4.2 ball

from dragkit.solid import (
    IncompressibleNeoHooke,
    NeoHooke,
    Solid,
    ball,
    bottom_mode,
    modal_mass_and_stiffness,
    modes,
)
from dragkit.stokes.solve import geometry_factor
from dragkit.testing.solid_analytic import incompressible_frequencies

C_S = np.sqrt(G / RHO)


@pytest.fixture(scope="module", params=[2, 3])
def solid(request):
    return Solid(ball(R, request.param, resolution=0), IncompressibleNeoHooke(G), RHO)


def test_lowest_frequencies_match_the_exact_ones(solid):
    omega, shapes = modes(solid, 4)
    exact_2 = incompressible_frequencies(solid.dim, 2)[0]
    exact_3 = incompressible_frequencies(solid.dim, 3)[0]
    assert omega[0] * R / C_S == pytest.approx(exact_2, rel=1e-4)
    # the n = 3 (l = 3) mode has more structure: measured 2.3e-4 (N = 2), 1.8e-4 (N = 3)
    assert np.min(np.abs(omega * R / C_S - exact_3)) <= 5e-4 * exact_3
    gram = shapes.T @ (solid.mass @ shapes)
    assert np.allclose(gram, np.eye(4), atol=1e-10)  # mass-normalised, no rigid mode left
    assert np.all(np.abs(shapes[solid.fixed_dofs]) == 0)


def test_bottom_mode_and_its_modal_mass(solid):
    omega, shapes = modes(solid, 4)
    j, phi = bottom_mode(solid, omega, shapes)
    assert j == 0  # the n = 2 mode flattens the bottom
    bottom = solid.node_dofs(solid.geometry.interface_nodes[:1])[1, 0]
    assert phi[bottom] == 1.0
    m, k = modal_mass_and_stiffness(solid, omega[j], phi)
    # mass-normalised shapes: phi = shapes[:, j] / shapes[bottom, j], so m = factor / s_b^2
    assert m == pytest.approx(geometry_factor(solid.dim) / shapes[bottom, j] ** 2, rel=1e-12)
    assert k == pytest.approx(m * omega[j] ** 2, rel=1e-14)
    # k is also twice the stored energy of the shape (B phi = 0, so phi^T K phi =
    # omega^2 phi^T M phi): W'(eps phi) = eps^2 phi^T K phi / 2 + O(eps^3)
    eps = 1e-6 * R
    stored = 2 * geometry_factor(solid.dim) * solid.elastic_energy(eps * phi) / eps**2
    assert stored == pytest.approx(k, rel=1e-4)


def test_nearly_incompressible_law_approaches_the_incompressible_one():
    # the compressible NeoHooke at nu = 0.499 differs by O(1 - 2 nu) from the constrained law
    mesh = ball(R, 2, resolution=0)
    constrained = modes(Solid(mesh, IncompressibleNeoHooke(G), RHO), 1)[0][0]
    nearly = modes(Solid(mesh, NeoHooke(G, 0.499), RHO), 1)[0][0]
    assert nearly == pytest.approx(constrained, rel=1e-2)
    assert nearly != pytest.approx(constrained, rel=1e-6)


def test_the_modes_are_the_same_bits_every_time(solid):
    # ARPACK starts from a random vector unless told otherwise: the frequencies then
    # scattered by ~1e-10 from call to call, the full model's first step (a fraction of the
    # period) with them, and two runs of one scene ended 1 % apart in h_min
    first, again = modes(solid, 4), modes(solid, 4)
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])


def test_purified_modes_are_smooth_at_the_axis():
    # N = 3, ball meshes of 8e-4 and 4e-4 at the axis: the bare Lanczos vectors were off by
    # 0.15 % and 0.2 % at the node next to the bottom point and their modal masses by 0.5 %
    # and 0.8 % (10.920, 10.894; the mesh of 2e-4, where Lanczos was right, gives 10.9801).
    # Purified with a diagonally scaled solve: measured 10.98022, 10.97999 against 10.98013,
    # and the mode flat over the first element to 1e-5 (unscaled, its values there moved by
    # up to 5e-4 with rounding).
    from dragkit.calibrate import ball_mode

    fine = ball_mode(3, 0.2, 1001.0, 5e4, resolution=0, size_bottom=2e-4, growth=0.015)
    for size in (8e-4, 4e-4):
        coarse = ball_mode(3, 0.2, 1001.0, 5e4, resolution=0, size_bottom=size, growth=0.015)
        assert coarse.m_b == pytest.approx(fine.m_b, rel=3e-5)
        assert np.abs(coarse.shape[1][:3] - 1.0).max() < 2e-5


@pytest.mark.parametrize("G_, rho", [(1e-200, 1e100), (1e250, 1e-40)])
def test_frequencies_scale_with_the_wave_speed_at_any_magnitude(solid, G_, rho):
    """omega = sqrt(G / rho) f(mesh): the eigenproblem is solved without units (before, a
    density of 1e-300 or a modulus of 1e300 stopped ARPACK with a zero start vector)."""
    other = Solid(solid.geometry, IncompressibleNeoHooke(G_), rho)
    omega, _ = modes(other, 2)
    reference, _ = modes(solid, 2)
    assert omega / np.sqrt(G_ / rho) == pytest.approx(reference / C_S, rel=1e-9)

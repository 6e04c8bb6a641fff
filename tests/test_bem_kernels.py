"""The wall Green's functions of dragkit.bem.kernels: Blake's image system, point and ring.

Checks of the point kernels by their defining properties (no slip on the wall,
symmetry G_ij(x, y) = G_ji(y, x), zero divergence), and of the ring kernel
against the slow reference: the point kernel integrated over the azimuth by
the trapezoidal rule (exponentially accurate for a periodic integrand away
from the ring).
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.bem.kernels import (
    TRAPEZOID_P,
    _point_kernel,
    point_kernel_2d,
    point_kernel_3d,
    ring_kernel,
)

RNG = np.random.default_rng(30)


def _points(N, n=8):
    return RNG.uniform(0.1, 1.0, (N, n)), RNG.uniform(0.1, 1.0, (N, n))


@pytest.mark.parametrize("N, kernel", [(2, point_kernel_2d), (3, point_kernel_3d)])
def test_point_kernel_vanishes_on_the_wall_and_is_symmetric(N, kernel):
    x, y = _points(N)
    on_wall = x.copy()
    on_wall[-1] = 0.0
    assert np.abs(kernel(on_wall, y)).max() < 1e-14  # rounding of O(1) terms
    assert_allclose(kernel(x, y), np.swapaxes(kernel(y, x), 0, 1), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("N, kernel", [(2, point_kernel_2d), (3, point_kernel_3d)])
def test_point_kernel_is_divergence_free(N, kernel):
    x, y = _points(N)
    step, divergence = 3e-4, 0.0
    for i in range(N):
        shift = np.zeros((N, 1))
        shift[i] = step
        f = [kernel(x + k * shift, y)[i] for k in (-2, -1, 1, 2)]
        divergence = divergence + (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * step)
    # fourth-order differences: error ~ step^4 |d^5 G| (measured 1e-10 here; x16 per step x2)
    assert np.abs(divergence).max() < 1e-8


def test_planar_kernel_matches_the_generic_image_system():
    """The hand-cancelled planar form equals Blake's terms summed plainly (O(1) distances)."""
    x, y = _points(2)
    assert_allclose(point_kernel_2d(x, y), _point_kernel(x, y, 2), rtol=1e-12, atol=1e-14)


def _ring_by_trapezoid(r, zt, s, zs, n):
    phi = (np.arange(n) + 0.5) * 2 * np.pi / n
    x = np.array([[r], [0.0], [zt]]) * np.ones(n)
    y = np.array([s * np.cos(phi), s * np.sin(phi), np.full(n, zs)])
    G = point_kernel_3d(x, y)
    radial = np.array([np.cos(phi), np.sin(phi), 0 * phi])
    ex, ez = np.eye(3)[0][:, None] * np.ones(n), np.eye(3)[2][:, None] * np.ones(n)
    return np.array([[np.einsum("in,ijn,jn->", u, G, v) * 2 * np.pi / n for v in (radial, ez)]
                     for u in (ex, ez)])


@pytest.mark.parametrize("r, zt, s, zs", [
    (0.5, 1.0, 0.7, 1.3),  # far: the trapezoidal branch
    (0.5, 0.1, 0.52, 0.12),  # near: the elliptic branch
    (0.01, 0.2, 0.9, 0.3),  # near the axis
    (1.0, 0.001, 1.05, 0.0012),  # both in a thin gap
    (0.3, 0.5, 0.3001, 0.5002),  # nearly coincident
])
def test_ring_kernel_against_azimuthal_quadrature(r, zt, s, zs):
    n = 400_000 if abs(r - s) < 0.01 else 20_000  # resolves the near-singular azimuth
    reference = _ring_by_trapezoid(r, zt, s, zs, n)
    M = ring_kernel(np.array([r]), np.array([zt]), np.array([s]), np.array([zs]))[:, :, 0]
    # the reference's own error ~1e-13 for the nearest case (brute-force resolution)
    assert_allclose(M, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())


def test_ring_kernel_is_reciprocal_and_exact_on_both_sides_of_its_branch_switch():
    r, zt, zs = 0.4, 0.3, 0.35
    s = np.geomspace(0.002, 10.0, 401)
    M = ring_kernel(np.full_like(s, r), np.full_like(s, zt), s, np.full_like(s, zs))
    back = ring_kernel(s, np.full_like(s, zs), np.full_like(s, r), np.full_like(s, zt))
    assert_allclose(M, np.swapaxes(back, 0, 1), rtol=1e-12, atol=1e-14)
    # p = ((r - s)^2 + dz^2) / ((r + s)^2 + dz^2) = TRAPEZOID_P at s = r (1 - t)/(1 + t) (dz ~ 0)
    for side in (1 - 1e-9, 1 + 1e-9):
        p = TRAPEZOID_P * side
        root = np.sqrt(p)
        for s_switch in (r * (1 - root) / (1 + root), r * (1 + root) / (1 - root)):
            dz = zt - zs
            # solve p exactly for s with the dz term by two fixed-point steps
            for _ in range(50):
                lhs = ((r - s_switch) ** 2 + dz * dz) / ((r + s_switch) ** 2 + dz * dz)
                s_switch *= (lhs / p) ** (0.5 if s_switch > r else -0.5)
            value = ring_kernel(np.array([r]), np.array([zt]), np.array([s_switch]),
                                np.array([zs]))[:, :, 0]
            reference = _ring_by_trapezoid(r, zt, s_switch, zs, 4000)
            # atol: the wall cancels the far field to ~1e-2 of the largest component here
            assert_allclose(value, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())

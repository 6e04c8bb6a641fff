"""The film pressure's follower stiffness (fsi.numerics.follower): exact, and the right sign.

Its use is measured, not tested here: near contact at N = 3, mu = 1e-3 it reproduced the
finite-difference Jacobian of the geometry iteration to 8.5e-4 (module docstring).
"""

import numpy as np
import pytest

from dragkit.fsi.numerics.follower import follower_stiffness, pressure_force


def _chain(k=7, R=0.2, wiggle=0.01, seed=0):
    """A P2 interface chain from (0, -R) to (0, R), its nodes jittered (not a circle)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(-np.pi / 2, np.pi / 2, 2 * k + 1)
    points = np.vstack([R * np.cos(t), R * np.sin(t)])
    points[:, 1:-1] += wiggle * R * rng.standard_normal((2, 2 * k - 1))
    return points, 1e4 * (1 + rng.random(k + 1))


@pytest.mark.parametrize("dim", [2, 3])
def test_the_stiffness_is_the_derivative_of_the_pressure_force(dim):
    points, pressure = _chain()
    K = follower_stiffness(points, pressure, dim).toarray()
    m = points.shape[1]
    step = 1e-7
    difference = np.empty_like(K)
    for j in range(2 * m):
        d = np.zeros(2 * m)
        d[j] = step
        d = d.reshape(2, m)
        difference[:, j] = (pressure_force(points + d, pressure, dim)
                            - pressure_force(points - d, pressure, dim)) / (2 * step)
    # G is a polynomial of degree 3 in the nodes: central differences are exact to round-off
    np.testing.assert_allclose(K, difference, rtol=0, atol=1e-8 * np.abs(K).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_a_uniform_pressure_pushes_the_half_body_towards_the_axis_only(dim):
    # The meridian of a closed body, axis to axis: a uniform pressure gives no net vertical
    # force, and pushes the half towards the axis by p times int x^(N-2) dz over the
    # meridian: 2 R p (N = 2), p pi R^2 / 2 (N = 3, per radian: the half-disc's area).
    R, p = 0.2, 3.0e4
    t = np.linspace(-np.pi / 2, np.pi / 2, 161)
    points = np.vstack([R * np.cos(t), R * np.sin(t)])
    G = pressure_force(points, np.full(81, p), dim).reshape(2, -1)
    assert abs(G[1].sum()) < 1e-12 * p * R ** (dim - 1)
    expected = -2 * R * p if dim == 2 else -p * np.pi * R ** 2 / 2
    assert G[0].sum() == pytest.approx(expected, rel=1e-6)

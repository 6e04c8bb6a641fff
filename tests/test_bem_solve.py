"""One BEM level: the null vector's treatment, and the quadrature against a brute-force one."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.bem.operator import assemble, source_kernel
from dragkit.bem.panels import Grading, build_panels
from dragkit.bem.solve import solve_density
from dragkit.geometry import FlatBody, PowerBody, Sphere, Spheroid


@pytest.mark.parametrize("body", [Sphere(), PowerBody(alpha=1.5, gamma=0.5, width=0.5),
                                  FlatBody(a=0.5, r_edge=0.1)])
@pytest.mark.parametrize("h", [1e-5, 1e-2, 1.0])
def test_a_grading_reused_across_densities_builds_the_panels_of_a_fresh_start(body, h):
    """The samples kept between densities (a ladder's levels) change no breakpoint, for a
    density above the kept one (refined further) or below it (sampled anew)."""
    grading = Grading(body, h, 1e-5)
    for density in (0.18, 0.25, 0.35, 0.5, 0.3, 1.0):
        reused, fresh = grading.panels(density), build_panels(body, h, density, rtol=1e-5)
        for name in ("piece", "u_a", "u_b"):
            assert np.array_equal(getattr(reused, name), getattr(fresh, name))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("body, h", [(Sphere(), 0.1), (Spheroid(a=1.0, b=0.5), 0.01)])
def test_drag_does_not_depend_on_how_the_null_vector_is_fixed(dim, body, h):
    """int n_z dS = 0: fixing int f.n dS to another value, or by deflation, leaves D."""
    D = {}
    for null in ("constraint", "deflation"):
        for moment in (0.0, 5.0):
            level = solve_density(body, h, dim, 0.5, null=null, normal_moment=moment)
            D[null, moment] = level.D
            if moment:
                shifted = level
            else:
                plain = level
        # the densities differ by a multiple of the normal (5 / area), D does not
        assert not np.allclose(plain.fz, shifted.fz, rtol=1e-6)
    # the same discretisation; D moves only by the moment times the panels' int n_z dS,
    # zero to the quadrature error of the curve (~1e-15 of its area): 1e-11 of D measured
    values = list(D.values())
    assert max(values) - min(values) <= 1e-10 * abs(values[0]), D


def test_unknown_null_treatment_is_refused():
    with pytest.raises(ValueError, match="`null` must be"):
        solve_density(Sphere(), 0.1, 3, 0.25, null="pinv")


def _brute_force(dim, panels, target, f):
    """int K(t, Q) f(Q) dl on the sphere by Gauss rules on a geometric grid about t."""
    nodes = panels.node_data
    xt, zt, h = nodes["x"][target], nodes["z"][target], panels.h  # zt: above z = h
    angle_t = math.atan2(zt - 1.0, xt)
    offsets = np.geomspace(1e-14, 4.0, 600)
    cuts = np.unique(np.clip(np.concatenate([angle_t - offsets, angle_t + offsets,
                                             [-math.pi / 2, math.pi / 2]]),
                             -math.pi / 2, math.pi / 2))
    g, w = np.polynomial.legendre.leggauss(20)
    a, b = cuts[:-1, None], cuts[1:, None]
    theta = (0.5 * (a + b) + 0.5 * (b - a) * g).ravel()
    weight = (0.5 * (b - a) * w).ravel()
    xs, zs = np.cos(theta), 2.0 * np.sin(0.5 * theta + 0.25 * math.pi) ** 2
    K = source_kernel(dim, np.full_like(xs, xt), np.full_like(xs, zt), xs, zs, h)
    return np.einsum("ijn,jn,n->i", K, np.array(f(xs, h + zs)), weight)


@pytest.mark.parametrize("dim", [2, 3])
def test_near_and_self_quadrature_against_brute_force(dim):
    """The matrix applied to a smooth density = the integral by ~20 000 Gauss points.

    Across a gap h/R = 1e-5 the force density is ~1e10; the matrix must be exact
    to ~1e-16 absolute for a unit density (the log rule once left 2e-15 there).
    """
    panels = build_panels(Sphere(), 1e-5, 0.5)
    A = assemble(panels, dim)
    nodes = panels.node_data
    def density(x, z):
        return x * z, 1.0 + x * x
    f = np.empty(2 * len(nodes["x"]))
    f[0::2], f[1::2] = density(nodes["x"], nodes["z"] + panels.h)
    u = A @ f
    for target in (0, 3, 11, 30, 100):  # in the gap, at its edge, and beyond
        expected = _brute_force(dim, panels, target, density)
        # 1e-15: the brute force resolves the logarithm to ~1e-17 (first interval 1e-14),
        # the ring kernel's far field carries ~1e-15 of rounding;
        # 1e-12 |u|: the matrix integrates the density's interpolant on large panels
        atol = 1e-15 + 1e-12 * np.abs(expected).max()
        assert_allclose(u[2 * target:2 * target + 2], expected, rtol=1e-12, atol=atol)

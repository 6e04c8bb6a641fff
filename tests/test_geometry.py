"""Bodies, profiles and outlines (dragkit.geometry)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.errors import InputError
from dragkit.geometry import Arc, Graph, PowerBody, Sphere, make_body


def test_sphere_profile_is_exact_and_cancellation_free():
    s = Sphere(2.0)
    x = np.array([1e-9, 1e-4, 0.5, 1.9])
    # Source: psi = R - sqrt(R^2 - x^2) = x^2/(R + sqrt(R^2 - x^2)); the second form keeps
    # full precision near the axis, where the first loses it.
    assert_allclose(s.profile(x), x**2 / (2 + np.sqrt(4 - x**2)), rtol=1e-15)
    assert_allclose(s.profile(1e-9), 1e-18 / 4, rtol=1e-15)
    assert s.local_law == (1.0, 0.25)


def test_power_body_outline_is_c1_at_the_joint():
    b = PowerBody(alpha=2.0, gamma=0.7, width=0.6)
    graph, arc = b.outline
    assert isinstance(graph, Graph) and isinstance(arc, Arc)
    joint = arc.point(arc.start)
    assert_allclose(joint, (0.6, 0.7 * 0.6**3), rtol=1e-13)
    # the arc is tangent to the graph at the joint (its normal there points at the centre)
    slope_graph = 0.7 * 3 * 0.6**2
    slope_arc = -1.0 / math.tan(arc.start)
    assert_allclose(slope_arc, slope_graph, rtol=1e-12)
    assert_allclose(arc.point(arc.stop), (0.0, b.height), atol=1e-14)
    # the profile is continuous across the joint
    eps = 1e-9
    assert_allclose(b.profile(0.6 - eps), b.profile(0.6 + eps), rtol=1e-7)


def test_power_body_profile_matches_paper_graph():
    b = PowerBody(alpha=0.5, gamma=2.0, width=0.3)
    x = np.linspace(0, 0.3, 7)
    assert_allclose(b.profile(x), 2.0 * x**1.5, rtol=1e-15, atol=0)
    assert_allclose(b.gap(x, 0.01), 0.01 + 2.0 * x**1.5, rtol=1e-15)


@pytest.mark.parametrize("kwargs, name", [
    (dict(alpha=0.0), "alpha"), (dict(alpha=-1.0), "alpha"), (dict(alpha=1, gamma=0), "gamma"),
    (dict(alpha=1, width=-1), "width"), (dict(alpha=float("nan")), "alpha"),
])
def test_power_body_refuses_bad_parameters(kwargs, name):
    with pytest.raises(InputError, match=f"`{name}`"):
        PowerBody(**kwargs)


def test_degenerately_flat_body_is_refused():
    # slope gamma (1+alpha) w^alpha ~ 1e-12 at the joint: the closing arc would be ~1e12 long
    with pytest.raises(InputError, match="so flat"):
        PowerBody(alpha=40.0, gamma=0.5, width=0.5)


def test_make_body():
    assert make_body("sphere", radius=3.0) == Sphere(3.0)
    assert make_body("power", alpha=2.0, gamma=None) == PowerBody(alpha=2.0)
    with pytest.raises(InputError, match="`body`"):
        make_body("cube")
    with pytest.raises(InputError, match="takes"):
        make_body("sphere", alpha=2.0)


def test_distances():
    s = Sphere(1.0)
    # exact for the sphere: distance from (0, 0) to the body at height h is h
    assert_allclose(s.distance(0.0, 0.0, 0.25), 0.25, rtol=1e-15)
    assert_allclose(s.distance(3.0, 1.25, 0.25), 2.0, rtol=1e-15)
    b = PowerBody(alpha=1.0, gamma=0.5, width=0.5)
    # below the flat part of the graph the distance is the vertical one, up to the slope
    assert_allclose(b.distance(0.0, 0.0, 0.1), 0.1, rtol=1e-14)


def test_projections_land_on_the_outline():
    b = PowerBody(alpha=3.0, gamma=1.0, width=0.5)
    graph, arc = b.outline
    x = np.linspace(0, 0.5, 11)
    gx, gz = graph.project(x, graph.psi(x) + 1e-6)
    assert_allclose(gz, x**4, rtol=1e-15, atol=1e-300)
    ax, az = arc.project(np.array([0.3, 0.1]), np.array([b.arc_centre + 0.1, b.arc_centre]))
    assert_allclose(np.hypot(ax, az - b.arc_centre), b.arc_radius, rtol=1e-15)
    mx, mz = graph.midpoint(np.array([[0.1], [0.1**4]]), np.array([[0.3], [0.3**4]]))
    assert_allclose((mx, mz), ([0.2], [0.2**4]), rtol=1e-15)

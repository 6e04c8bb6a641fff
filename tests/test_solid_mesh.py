"""The solid's reference meshes: the ball's half disc and the Turek-Hron bar."""

import math

import numpy as np
import pytest
from skfem.quadrature import get_quadrature

from dragkit.errors import InputError
from dragkit.full_model_limits import BALL_GROWTH, BALL_SIZE_BOTTOM, BALL_SIZE_MAX
from dragkit.meshing.ball import ball_mesh
from dragkit.solid import IncompressibleNeoHooke, Solid, ball, beam

R = 0.2  # the paper's radius (§4.2)


@pytest.fixture(scope="module", params=[(2, 0), (3, 1)])
def mesh(request):
    dim, resolution = request.param
    return ball(R, dim, resolution=resolution), resolution


def test_surface_nodes_lie_exactly_on_the_circle_in_order(mesh):
    solid_mesh, _ = mesh
    x, z = solid_mesh.mesh.doflocs[:, solid_mesh.interface_nodes]
    assert np.abs(np.hypot(x, z) - R).max() <= 4 * np.finfo(float).eps * R
    assert np.all(x >= 0)
    angle = np.arctan2(z, x)
    assert np.all(np.diff(angle) > 0)  # bottom (0, -R) to top (0, R), midpoints in between
    assert angle[0] == pytest.approx(-math.pi / 2) and angle[-1] == pytest.approx(math.pi / 2)
    start, end, middle = solid_mesh.interface_edges
    assert np.array_equal(solid_mesh.interface_nodes[1::2], middle)
    assert np.array_equal(start[1:], end[:-1])
    # every midpoint halfway in angle between its ends (the drag solver's convention)
    ends = np.arctan2(*solid_mesh.mesh.doflocs[::-1][:, [start, end]], )
    assert np.allclose(angle[1::2], ends.mean(axis=0), rtol=0, atol=1e-14)


def test_no_cell_is_inverted(mesh):
    solid_mesh, _ = mesh
    points, _ = get_quadrature(solid_mesh.mesh.refdom, 6)
    det = solid_mesh.mesh._mapping().detDF(points)
    assert det.min() > 0
    assert (det.min(axis=1) / det.max(axis=1)).min() > 0.2  # no badly distorted curved cell


def test_surface_edges_are_graded_from_the_bottom_point(mesh):
    # the brief: ~size_bottom at the bottom point, growing ~linearly with the distance d
    solid_mesh, resolution = mesh
    factor = 2.0 ** (1 - resolution)
    s0, rate = BALL_SIZE_BOTTOM * factor * R, BALL_GROWTH * factor
    cap = BALL_SIZE_MAX * factor * R
    start, end, _ = solid_mesh.interface_edges
    p = solid_mesh.mesh.doflocs
    length = np.hypot(*(p[:, end] - p[:, start]))
    d = np.hypot(p[0, start], p[1, start] + R)
    assert length[0] == pytest.approx(s0, rel=0.3)
    target = np.minimum(s0 + rate * d, cap)
    assert np.all(length <= 1.5 * target) and np.all(length >= 0.5 * target)


def test_axis_nodes_are_fixed_in_x_only(mesh):
    solid_mesh, _ = mesh
    assert np.all(solid_mesh.mesh.doflocs[0, solid_mesh.axis_nodes] == 0.0)
    solid = Solid(solid_mesh, IncompressibleNeoHooke(5e4), 1001.0)
    assert np.array_equal(solid.fixed_dofs, np.sort(solid_mesh.axis_nodes))
    assert solid.interface_dofs.shape == (2, len(solid_mesh.interface_nodes))


def test_finer_resolution_refines_the_bottom():
    coarse, fine = (ball_mesh(R, 2, resolution=k) for k in (1, 2))
    assert fine.triangles.shape[1] > 2 * coarse.triangles.shape[1]
    custom = ball(R, 2, resolution=0, size_bottom=1e-4 * R)
    start, end, _ = custom.interface_edges
    p = custom.mesh.doflocs
    assert np.hypot(*(p[:, end[0]] - p[:, start[0]])) == pytest.approx(1e-4 * R, rel=0.3)


@pytest.mark.parametrize("kwargs", [{"radius": -1.0}, {"dim": 4}, {"resolution": -1},
                                    {"resolution": 1.5}, {"size_bottom": 1.0}])
def test_bad_ball_input_is_refused(kwargs):
    args = {"radius": R, "dim": 2} | kwargs
    with pytest.raises(InputError):
        ball(args.pop("radius"), args.pop("dim"), **args)


def test_the_beam_has_point_a_and_a_clamp_on_the_cylinder():
    bar = beam(0.01)
    p = bar.mesh.doflocs
    assert np.min(np.hypot(p[0] - 0.6, p[1] - 0.2)) == 0.0  # point A is a node
    clamp = bar.boundary_nodes("clamp")
    assert np.abs(np.hypot(p[0, clamp] - 0.2, p[1, clamp] - 0.2) - 0.05).max() < 1e-15
    assert bar.fixed == {"clamp": "xz"}

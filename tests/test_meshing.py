"""Gmsh meshes and their scikit-fem form: exact boundaries, tags, nesting, gap sizing."""

import math

import meshio
import numpy as np
import pytest
from conftest import smallest_jacobian_ratio
from numpy.testing import assert_allclose
from skfem import Basis, ElementTriP2

from dragkit.errors import SolverError
from dragkit.geometry import PowerBody, Profile, Sphere
from dragkit.meshing import MeshSizing, build_meshes
from dragkit.meshing.gap import COLUMNS, plan_gap_block
from dragkit.solid.mesh import ball
from dragkit.stokes import to_skfem
from dragkit.stokes.output import write_mesh


def boundary_nodes(mesh, name):
    """Coordinates of all P2 nodes (vertices and edge midpoints) on a named boundary."""
    dofs = Basis(mesh, ElementTriP2()).get_dofs(name).all()
    return mesh.doflocs[:, dofs]


@pytest.fixture(scope="module")
def sphere_meshes():
    return [to_skfem(r) for r in build_meshes(Sphere(1.0), 1e-3, 30.0, levels=2)]


def test_named_boundaries_cover_the_boundary_exactly(sphere_meshes):
    for mesh in sphere_meshes:
        assert set(mesh.boundaries) == {"wall", "body", "axis", "outer"}
        tagged = np.concatenate(list(mesh.boundaries.values()))
        assert np.array_equal(np.sort(tagged), np.sort(mesh.boundary_facets()))


def test_boundary_nodes_lie_exactly_on_their_curves(sphere_meshes):
    h, L = 1e-3, 30.0
    for mesh in sphere_meshes:
        x, z = boundary_nodes(mesh, "body")
        # on the circle to rounding, relative to the local gap (the quantity D depends on)
        assert np.max(np.abs(np.hypot(x, z - 1 - h) - 1) / z) < 1e-11
        assert np.all(boundary_nodes(mesh, "wall")[1] == 0.0)
        assert np.all(boundary_nodes(mesh, "axis")[0] == 0.0)
        x, z = boundary_nodes(mesh, "outer")
        assert np.max(np.abs(np.hypot(x, z) / L - 1)) < 1e-13


@pytest.mark.parametrize("alpha", [0.5, 3.0])
def test_power_body_nodes_lie_on_the_exact_outline(alpha):
    body, h = PowerBody(alpha=alpha, gamma=0.5, width=0.5), 1e-2
    mesh = to_skfem(build_meshes(body, h, 40.0, levels=2)[1])  # a refined level
    x, z = boundary_nodes(mesh, "body")
    on_graph = z - h <= body.gamma * body.width ** (1 + alpha) * (1 + 1e-12)
    assert np.max(np.abs(z[on_graph] - h - 0.5 * x[on_graph] ** (1 + alpha)) / z[on_graph]) < 1e-12
    radius = np.hypot(x[~on_graph], z[~on_graph] - h - body.arc_centre)
    assert np.max(np.abs(radius / body.arc_radius - 1)) < 1e-13


@pytest.mark.parametrize("body", [Sphere(1.0), PowerBody(alpha=0.5)])
def test_levels_are_nested_and_quadruple(body):
    raws = build_meshes(body, 0.05, 20.0, levels=3)
    cells = [r.triangles.shape[1] for r in raws]
    assert cells[1] == 4 * cells[0] and cells[2] == 4 * cells[1]
    # exactly nested: the nodes of level k are the first nodes of level k+1, unchanged
    for coarse, fine in zip(raws, raws[1:]):
        n = coarse.points.shape[1]
        assert np.array_equal(fine.points[:, :n], coarse.points)


@pytest.mark.parametrize("h", [1e-3, 1e-5])
def test_isotropic_mesh_size_follows_the_gap(h):
    # Requested: about c * g(x) in the gap. The shortest edges touching the wall under
    # the contact point must be ~ c h (within the factor 2 that a Delaunay mesher leaves).
    c = 0.5
    raws = build_meshes(Sphere(1.0), h, 20.0, sizing=MeshSizing(c=c), levels=1, gap_block=False)
    mesh = to_skfem(raws[0])
    p = mesh.doflocs[:, : mesh.nvertices]
    edges = mesh.facets
    length = np.linalg.norm(p[:, edges[0]] - p[:, edges[1]], axis=0)
    mid_x = 0.5 * (p[0, edges[0]] + p[0, edges[1]])
    under = mid_x < 0.2 * math.sqrt(2 * h)  # where the gap is within 2 % of h
    assert c * h / 2 < np.median(length[under]) < 2 * c * h


def test_both_symmetry_names():
    for name in ["axis", "symmetry"]:
        mesh = to_skfem(build_meshes(Sphere(), 0.1, 20.0, levels=1, symmetry_name=name)[0])
        assert name in mesh.boundaries


def test_domain_must_contain_the_body():
    with pytest.raises(SolverError, match="truncation radius"):
        build_meshes(Sphere(1.0), 0.1, 2.0)


@pytest.mark.parametrize("suffix", [".msh", ".vtu"])
def test_mesh_file_keeps_named_boundaries(tmp_path, suffix):
    mesh = to_skfem(build_meshes(Sphere(), 0.1, 20.0, levels=1)[0])
    path = tmp_path / f"mesh{suffix}"
    write_mesh(mesh, path)
    back = meshio.read(path)
    lines = back.cells_dict["line3"]
    assert len(lines) == sum(len(f) for f in mesh.boundaries.values())
    assert back.cells_dict["triangle6"].shape == (mesh.nelements, 6)
    if suffix == ".msh":
        assert {"wall", "body", "axis", "outer", "fluid"} <= set(back.field_data)


def test_gap_block_follows_the_lubrication_scales():
    h, c, body = 1e-5, 0.5, Sphere(1.0)
    block = plan_gap_block(body, h, c)
    assert block.layers == 2 and block.x_end == pytest.approx(math.sqrt(0.19), rel=1e-3)
    # columns: steps of COLUMNS c max(x, x_h), x_h = psi^-1(h) ~ sqrt(2 h R)
    steps = np.diff(block.columns)[:-1]
    x_h = math.sqrt(2 * h)
    expected = COLUMNS * c * np.maximum(block.columns[:-2], x_h)
    assert_allclose(steps, expected, rtol=2e-3)
    # the block's cells under the contact are h / layers tall: the first wall-to-body
    # column of nodes on the axis is 0, h/4, h/2, 3h/4, h (vertices and midpoints)
    raw = build_meshes(body, h, 20.0, sizing=MeshSizing(c=c), levels=1)[0]
    axis = np.unique(raw.lines["axis"])
    low = np.sort(raw.points[1, axis][raw.points[1, axis] <= h * (1 + 1e-12)])
    assert_allclose(low, np.linspace(0, h, 5), atol=1e-18)


def test_gap_block_cost_barely_grows_as_the_gap_closes():
    # From h = 1e-5 to 1e-7 isotropic cells would need ~10x more (the sphere's h^(-1/2));
    # the block's columns grow like log(1/h).
    sizes = [build_meshes(Sphere(), h, 20.0, levels=1)[0].triangles.shape[1]
             for h in (1e-5, 1e-7)]
    assert sizes[1] < 3 * sizes[0], sizes


def test_gap_block_joins_conformingly():
    raw = build_meshes(PowerBody(alpha=2.0), 1e-4, 20.0, levels=2)[1]
    mesh = to_skfem(raw)  # every boundary facet named exactly once, no inverted cell
    assert set(mesh.boundaries) == {"wall", "body", "axis", "outer"}
    # interior facets have two cells: an unmatched interface would leave boundary facets
    # that belong to no group, which to_skfem refuses


def test_meshing_keeps_sigpipe_ignored():
    # gmsh.initialize() resets SIGPIPE to its default, which turns a write to a closed pipe
    # into a silent kill of the process; dragkit restores Python's "ignore" right after.
    import subprocess
    import sys

    code = ("import os; from dragkit.geometry import Sphere; from dragkit.meshing import "
            "build_meshes; build_meshes(Sphere(), 0.1, 20.0, levels=1); r, w = os.pipe(); "
            "os.close(r)\ntry:\n    os.write(w, b'x')\nexcept BrokenPipeError:\n    "
            "print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", (out.returncode, out.stderr)


@pytest.mark.parametrize("h", [0.45, 0.18, 0.07])
def test_a_node_scale_kink_of_a_profile_does_not_leave_slivers(h):
    # The N = 3 ball's surface (R = 0.2, edges of 1e-4 at the axis, a mesh refined by hand
    # for mu = 3e-3 before run.adapt) with its first node off the axis raised by 3e-7: a
    # kink of curvature radius ~3e-3 at x = 5e-5, like those of the mode shapes that made 4
    # of 7 members of that mesh's calibration table fail. The size field near it was a thin
    # wedge that the body's edges did not see; a sliver between a 0.02 body edge and the
    # finely cut axis inverted. The feature size is now 1-Lipschitz (Profile.feature_size).
    R = 0.2
    solid = ball(R, 3, resolution=0, size_bottom=1e-4, growth=0.01)
    x, z = solid.mesh.doflocs[:, solid.interface_nodes] + np.array([[0.0], [R]])
    z[1] += 3e-7
    (raw,) = build_meshes(Profile(x=tuple(x), z=tuple(z)), h, 3.0, levels=1)
    assert smallest_jacobian_ratio(to_skfem(raw)) > 0  # no curved cell inverted

"""Interface-conforming fluid meshes (dragkit.meshing.interface): conformity, sizing, drag.

The rigid drag of a circle's P2 interface at several gaps is compared with the exact
drags of dragkit.reference (Jeffrey & Onishi's cylinder, N = 2; Brenner's sphere, N = 3),
scaled to R. Tolerances: measured errors at these (coarse) resolutions, 60 interface
edges graded like s^2 in angle and c = 0.5, were 3e-4 ... 2.5e-3 (L = 60 R truncation
included); the tests allow 4e-3. At c = 0.25 and 240 edges the error fell to 3e-6 (h/R =
5e-4, N = 2): the mesh converges to the exact drag.
"""

import numpy as np
import pytest
from conftest import smallest_jacobian_ratio

from dragkit.errors import InputError, SolverError, UnresolvedGapError
from dragkit.fsi.numerics.fluid import assemble_fluid
from dragkit.meshing import symmetry_name
from dragkit.meshing.interface import Container, fluid_mesh
from dragkit.reference import reference_drag
from dragkit.solid.mesh import ball
from dragkit.stokes import solve_stokes, to_skfem

R = 0.2


def circle(h, edges=60):
    """P2 nodes of the circle of radius R with its lowest point at (0, h), graded at the bottom."""
    s = np.linspace(0.0, 1.0, 2 * edges + 1)
    angle = -np.pi / 2 + np.pi * s**2
    nodes = np.vstack([R * np.cos(angle), h + R + R * np.sin(angle)])
    nodes[0, [0, -1]] = 0.0
    return nodes


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("gap", [0.5, 0.05, 5e-4])
def test_circle_interface_gives_the_exact_rigid_drag(dim, gap):
    mesh = fluid_mesh(circle(gap * R), Container("half-space", L=60 * R), symmetry_name(dim),
                      scale=R)
    assert (mesh.block_columns > 0) == (gap < 0.01)  # the structured block for thin gaps
    D = solve_stokes(to_skfem(mesh.raw), dim).D
    assert abs(D / reference_drag(dim, gap * R, R) - 1) < 4e-3


def test_body_edges_are_exactly_the_interface():
    nodes = circle(1e-3)
    nodes[:, 1::2] += 1e-4 * np.array([[1.0], [0.5]])  # midpoints off the chords: kept as given
    mesh = fluid_mesh(nodes, Container("box", width=0.8, height=0.8), "symmetry", scale=R)
    raw = mesh.raw
    assert np.array_equal(raw.points[:, mesh.interface_nodes], nodes)
    body = raw.lines["body"]
    chain = mesh.interface_nodes
    expected = {(chain[i], chain[i + 2], chain[i + 1]) for i in range(0, chain.size - 2, 2)}
    found = {tuple(sorted(e[:2])) + (e[2],) for e in body.T}
    assert found == {tuple(sorted(e[:2])) + (e[2],) for e in expected}
    fluid = assemble_fluid(mesh, 2, pin_pressure=True)
    assert np.array_equal(fluid.mesh.doflocs[:, fluid.interface[0]], nodes)
    assert set(fluid.mesh.boundaries) == {"wall", "outer", "symmetry", "body"}


def test_reaction_rows_sum_to_the_drag():
    # The fluid's interface rows under a rigid unit motion: their sum is the force, which
    # equals the dissipation D = v^T A v (the identity the coupled step's energy rests on).
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    fluid = assemble_fluid(fluid_mesh(circle(0.01), Container("box", width=0.8, height=0.8),
                                      "axis", scale=R), 3, pin_pressure=True)
    v = np.zeros(fluid.A.shape[0])
    v[fluid.interface[1]] = 1.0
    f, q = fluid.free, fluid.pressures
    K = sp.bmat([[fluid.A[f][:, f], fluid.B[q][:, f].T], [fluid.B[q][:, f], None]], "csc")
    x = spla.spsolve(K, -np.concatenate([fluid.A[f] @ v, fluid.B[q] @ v]))
    v[f] = x[: f.size]
    p = np.zeros(fluid.B.shape[0])
    p[q] = x[f.size:]
    force = (fluid.A @ v + fluid.B.T @ p)[fluid.interface[1]].sum()
    assert force == pytest.approx(float(v @ fluid.A @ v), rel=1e-9)


def test_too_coarse_an_interface_for_the_gap_is_unresolved():
    with pytest.raises(SolverError, match="unresolved.*columns"):
        fluid_mesh(circle(1e-5 * R), Container("half-space", L=60 * R), "axis", scale=R)


def test_an_edge_that_sags_into_its_gap_is_unresolved():
    # The rim of a flattened ball on a coarse solid mesh (seen at N = 3, resolution 0):
    # an edge whose P2 midpoint dips towards the wall by more than half the gap under it
    # leaves no room for a valid curved cell; it is unresolved, not a failed step.
    nodes = circle(1e-3)
    box = Container("box", width=0.8, height=0.8)
    fluid_mesh(nodes, box, "axis", scale=R)  # the smooth circle meshes
    k = 5  # the midpoint of the sixth edge, lowered by 0.6 of the gap under it
    gap = min(nodes[1, 2 * k], nodes[1, 2 * k + 2])
    nodes[1, 2 * k + 1] = 0.5 * (nodes[1, 2 * k] + nodes[1, 2 * k + 2]) - 0.6 * gap
    with pytest.raises(SolverError, match="unresolved.*bends"):
        fluid_mesh(nodes, box, "axis", scale=R)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dimple", [3e-7, 1e-6])
def test_a_finely_graded_interface_far_from_the_wall_meshes_without_slivers(dim, dimple):
    # A ball mesh refined by hand for the N = 3 run at mu = 1e-3 before run.adapt (edges of
    # 4e-5 at the bottom point) 0.255 above the wall, its bottom point lowered by a dimple
    # (the run's was 1e-7, at t = 0.09): with the fluid's cells at the body R/4 wide, gmsh
    # bridged the three lowest interface vertices with one sliver whose curved cell
    # inverted; the cells near small interface edges are now kept within EDGE_RATIO of
    # their length.
    solid = ball(R, dim, resolution=0, size_bottom=4e-5, growth=0.006)
    nodes = solid.mesh.doflocs[:, solid.interface_nodes] + np.array([[0.0], [R + 0.255]])
    nodes[1, 0] -= dimple
    mesh = fluid_mesh(nodes, Container("box", width=0.8, height=0.8), symmetry_name(dim),
                      scale=R)
    assert smallest_jacobian_ratio(to_skfem(mesh.raw)) > 0  # no curved cell inverted


def test_interface_through_the_wall_is_unresolved_and_bad_shapes_are_refused():
    nodes = circle(0.01)
    nodes[1] -= 0.02
    with pytest.raises(UnresolvedGapError, match="unresolved"):
        fluid_mesh(nodes, Container("box", width=0.8, height=0.8), "axis")
    with pytest.raises(InputError, match="axis"):
        fluid_mesh(circle(0.01) + [[0.01], [0.0]], Container("box", width=0.8, height=0.8),
                   "axis")
    with pytest.raises(InputError, match="box"):
        Container("box", width=0.8)


def test_curve_points_sample_the_p2_interface_curve_and_keep_its_nodes():
    from dragkit.fsi.control.diagnostics import curve_points

    # two edges of the quadratic curve x(t), z(t) in the edge parameter: exact
    t = np.linspace(0.0, 2.0, 5)  # v0, m0, v1, m1, v2 at t = 0, 1/2, 1, 3/2, 2
    nodes = np.vstack([t, 0.3 * t**2 - t])
    points = curve_points(nodes, per_edge=4)
    s = np.linspace(0.0, 2.0, 9)
    np.testing.assert_allclose(points, np.vstack([s, 0.3 * s**2 - s]), atol=1e-15)
    np.testing.assert_array_equal(points[:, ::2], nodes)
    with pytest.raises(ValueError, match=r"\(2, 2k\+1\)"):
        curve_points(nodes[:, :4])
    with pytest.raises(ValueError, match="even integer"):
        curve_points(nodes, per_edge=3)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_moved_mesh_keeps_its_cells_and_gives_the_exact_drag_at_the_new_gap(dim):
    # A later geometry pass of a step moves the last pass's mesh (moves between passes were
    # <= 0.1 of the local gap, N = 3 near contact): here the circle at h = 5e-4 R sinks by
    # 10 % of its gap and tilts its surface a little. Same cells, the new interface exactly,
    # and the exact drag at the new gap within the fresh mesh's tolerance (4e-3, above).
    from dragkit.meshing.interface import moved_mesh

    container = Container("half-space", L=60 * R)
    symmetry = symmetry_name(dim)
    h = 5e-4 * R
    base = fluid_mesh(circle(h), container, symmetry, scale=R)
    target = circle(0.9 * h)
    target[0, 1:-1] *= 1 + 1e-5 * np.sin(np.arange(1, target.shape[1] - 1))  # not a translation
    moved = moved_mesh(base, target, container, symmetry)
    assert np.array_equal(moved.raw.triangles, base.raw.triangles)
    np.testing.assert_array_equal(moved.raw.points[:, moved.interface_nodes], target)
    moved_points = moved.raw.points[:, np.unique(moved.raw.lines[symmetry])]
    np.testing.assert_array_equal(moved_points[0], 0.0)  # the axis nodes stay on the axis
    fluid = assemble_fluid(moved, dim, pin_pressure=False)
    again = assemble_fluid(moved, dim, pin_pressure=False,
                           pattern=assemble_fluid(base, dim, pin_pressure=False).pattern)
    assert (again.A != fluid.A).nnz == 0  # the old pattern serves the moved cells
    D = solve_stokes(to_skfem(moved.raw), dim).D
    assert abs(D / reference_drag(dim, 0.9 * h, R) - 1) < 4e-3


def test_a_move_too_large_for_the_mesh_asks_for_a_new_one_and_unresolved_stays_so():
    from dragkit.meshing.interface import MOVE_LIMIT, moved_mesh

    box = Container("box", width=0.8, height=0.8)
    base = fluid_mesh(circle(1e-3), box, "axis", scale=R)
    assert moved_mesh(base, circle(1e-3 * (1 - 0.5 * MOVE_LIMIT)), box, "axis") is not None
    assert moved_mesh(base, circle(1e-3 * (1 - 2 * MOVE_LIMIT)), box, "axis") is None
    through = circle(1e-3)
    through[1] -= 2e-3
    with pytest.raises(UnresolvedGapError, match="unresolved"):
        moved_mesh(base, through, box, "axis")

"""Meshes of the fluid domain around a body near the wall. The only module that imports gmsh.

Domain (meridian half-plane, both N = 2 and N = 3): the quarter disc
{x >= 0, z >= 0, x^2 + z^2 <= L^2} minus the body placed at height h.
Physical groups (named, 1D):

    wall    z = 0                      no slip
    body    the body outline           rigid motion e_N
    axis    x = 0 outside the body     N = 3: axis of rotation; N = 2: symmetry line
    outer   x^2 + z^2 = L^2            truncation "at infinity"

Mesh size (isotropic, second-order curved triangles):

    size(x, z) = min(c * lam, c_body * c * ell + c_far * c * d_body),   lam = z + d_body,

where d_body is the distance to the body and ell the body scale. In the
gap, lam equals the local gap height g(x) (up to the slope), so the mesh
follows the gap: about 1/c cells across it at every x. Away from the gap the
size grows linearly with the distance from the body, so the cost of a large
truncation radius L is logarithmic.

gmsh makes the level-0 mesh. The nodes of the curved boundaries (body and
outer circle) are then put exactly on their curves: vertices are projected
(vertically onto graph pieces, radially onto arcs) and the midpoint of each
edge is placed halfway between its ends (in x on a graph, in angle on an
arc). gmsh's own midpoints on a spline sit at the spline's parametric
middle, far from the geometric middle where the control points are
clustered: that produced inverted curved cells.

Finer levels come from :func:`refine`, an isoparametric uniform refinement in
numpy: every curved triangle is split into four at its six nodes, the new
midpoints are the parent's quadratic map at the child edges' midpoints, and
the new midpoints on curved boundaries are again placed exactly on their
curves. The levels are therefore exactly nested (gmsh's own refinement
re-places boundary vertices at spline parameters and broke the nesting by up
to a cell size), and no spline approximation survives in any level.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .errors import SolverError
from .geometry import Arc, Body, Graph

__all__ = ["MeshSizing", "RawMesh", "build_meshes", "refine"]

_TRIANGLE6 = 9  # gmsh element type: 6-node second-order triangle
_LINE3 = 8  # gmsh element type: 3-node second-order line


@dataclass(frozen=True)
class MeshSizing:
    """Mesh-size parameters, relative to the local length scales (see the module docstring)."""

    # Defaults measured on the sphere (N = 2, 3; 1e-2 <= h/R <= 10): halving `body` and
    # `far` from (1, 2) cut the three-level error estimate 10x at h/R = 1 and 10 for 40 %
    # more unknowns, and changed nothing at h/R = 0.01, where the gap dominates.
    c: float = 0.5  # level-0 cells per local gap height ~ 1/c
    body: float = 0.5  # size on the body away from the gap, in units of c * ell
    far: float = 1.0  # growth rate of the size with the distance from the body, in units of c


@dataclass(frozen=True)
class RawMesh:
    """A second-order triangle mesh in plain arrays (gmsh node order).

    points: (2, n) coordinates; triangles: (6, nt) node indices, vertices
    first, then the midpoints of edges (0,1), (1,2), (2,0); lines: physical
    group name -> (3, nl) boundary edges (two end nodes, then the midpoint);
    curves: group name -> (pieces, index of the piece of each edge) for the
    curved groups, in absolute coordinates.
    """

    points: np.ndarray
    triangles: np.ndarray
    lines: dict[str, np.ndarray]
    curves: dict[str, tuple[tuple[Arc | Graph, ...], np.ndarray]]


@contextmanager
def _gmsh_session() -> Iterator[object]:
    import gmsh

    started = not gmsh.isInitialized()
    if started:
        # interruptible=False: leave SIGINT to Python, so Ctrl-C stops sweeps cleanly.
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    # Sizes are integrated along curves to place 1D nodes; 1e-4 gives the same meshes as the
    # default 1e-9 here at a tenth of the cost (measured: 0.27 s -> 0.09 s for a sphere).
    gmsh.option.setNumber("Mesh.LcIntegrationPrecision", 1e-4)
    gmsh.model.add("dragkit")
    try:
        yield gmsh
    finally:
        gmsh.model.mesh.removeSizeCallback()
        gmsh.model.remove()
        if started:
            gmsh.finalize()


def build_meshes(
    body: Body, h: float, L: float, *, sizing: MeshSizing = MeshSizing(), levels: int = 3,
    symmetry_name: str = "axis",
) -> list[RawMesh]:
    """Mesh the fluid domain and return ``levels`` nested meshes, coarsest first.

    Parameters
    ----------
    body, h
        The body and its height above the wall (lowest point at (0, h)).
    L
        Truncation radius, measured from the origin; must exceed the body's reach.
    sizing
        Level-0 mesh-size parameters; level k halves every size k times.
    levels
        How many nested levels to return (>= 1).
    symmetry_name
        Name of the physical group on x = 0 ("axis" for N = 3, "symmetry" for N = 2).
    """
    reach = math.hypot(body.half_width, h + body.height)
    if L <= 1.2 * reach:
        raise SolverError(f"truncation radius L={L:g} must exceed 1.2x the body's reach {reach:g}")
    with _gmsh_session() as gmsh:
        curve_pieces = _add_geometry(gmsh, body, h, L, symmetry_name)
        gmsh.model.mesh.setSizeCallback(_size_callback(body, h, L, sizing))
        for name, value in [
            ("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
            ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.Algorithm", 6),
            ("Mesh.ElementOrder", 1),
        ]:
            gmsh.option.setNumber(name, value)
        gmsh.model.mesh.generate(2)
        gmsh.model.mesh.setOrder(2)
        meshes = [_extract(gmsh, curve_pieces)]
    while len(meshes) < levels:
        meshes.append(refine(meshes[-1]))
    return meshes


def _add_geometry(gmsh, body: Body, h: float, L: float, symmetry_name: str):
    """Create the curves and physical groups.

    Returns {group name: {curve tag: piece}} for the curved groups (body, outer).
    """
    geo = gmsh.model.geo
    origin = geo.addPoint(0, 0, 0)
    corner_wall = geo.addPoint(L, 0, 0)
    corner_axis = geo.addPoint(0, L, 0)
    wall = geo.addLine(origin, corner_wall)
    outer = geo.addCircleArc(corner_wall, origin, corner_axis)
    body_curves: dict[int, Arc | Graph] = {}
    # The outline runs from the lowest point up to the top; the loop needs top -> bottom.
    start = geo.addPoint(0, h, 0)
    bottom, chain = start, []
    for piece in body.placed(h):
        for curve, end in _add_piece(geo, piece, h, start):
            body_curves[curve] = piece
            chain.append(curve)
            start = end
    top = start
    axis_upper = geo.addLine(corner_axis, top)
    axis_lower = geo.addLine(bottom, origin)
    loop = geo.addCurveLoop([wall, outer, axis_upper, *[-c for c in reversed(chain)], axis_lower])
    surface = geo.addPlaneSurface([loop])
    geo.synchronize()
    for name, tags in [
        ("wall", [wall]), ("outer", [outer]), (symmetry_name, [axis_upper, axis_lower]),
        ("body", list(body_curves)),
    ]:
        gmsh.model.addPhysicalGroup(1, tags, name=name)
    gmsh.model.addPhysicalGroup(2, [surface], name="fluid")
    circle = Arc(centre=0.0, radius=L, start=0.0, stop=math.pi / 2)
    return {"body": body_curves, "outer": {outer: circle}}


def _add_piece(geo, piece, h: float, start: int):
    """Add one placed outline piece from point tag ``start``; yield (curve, end point) pairs."""
    if isinstance(piece, Arc):
        centre = geo.addPoint(0, piece.centre, 0)
        # gmsh arcs must span less than pi: split at the widest point when needed.
        angles = [piece.start, piece.stop]
        if piece.stop - piece.start > 0.9 * math.pi:
            angles.insert(1, 0.5 * (piece.start + piece.stop))
        for angle in angles[1:]:
            x, z = piece.point(angle)
            x = 0.0 if abs(x) < 1e-12 * piece.radius else x  # the top lies on the axis
            end = geo.addPoint(x, z, 0)
            yield geo.addCircleArc(start, centre, end), end
            start = end
        return
    if isinstance(piece, Graph):
        xs = _graph_samples(piece, h)
        zs = np.asarray(piece.psi(xs))
        tags = [start] + [geo.addPoint(float(x), float(z), 0) for x, z in zip(xs[1:], zs[1:])]
        yield geo.addSpline(tags), tags[-1]
        return
    raise TypeError(f"unknown outline piece {piece!r}")  # pragma: no cover


def _graph_samples(piece: Graph, h: float) -> np.ndarray:
    """Abscissae for the spline through a graph piece, clustered where the gap is small.

    The spacing starts at 1/8 of the gap scale x_h (where the profile has risen
    by h), grows by at most 15 % per point and is capped at 1/40 of the piece:
    a smooth progression, because a Catmull-Rom spline through irregularly
    spaced points can loop (gmsh then finds its 1D mesh self-intersecting and
    never finishes). The spline only guides gmsh; the nodes are put on the exact
    graph afterwards.
    """
    x0, x1 = piece.x0, piece.x1
    rise = lambda x: float(piece.psi(x)) - piece.z0  # noqa: E731 - the profile above its base
    lo, hi = x0, x1  # bisection for x_h on the monotone profile
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rise(mid) < h else (lo, mid)
    first = max(hi - x0, 1e-12 * (x1 - x0)) / 8
    widest = (x1 - x0) / 40
    xs, step = [x0], first
    while xs[-1] + step < x1 - 0.5 * step:
        xs.append(xs[-1] + step)
        step = min(1.15 * step, widest)
    xs.append(x1)
    return np.array(xs)


def _size_callback(body: Body, h: float, L: float, sizing: MeshSizing):
    c = sizing.c
    body_size = sizing.body * c * body.scale
    growth = sizing.far * c
    cap = L / 8

    def size(dim, tag, x, z, _y, _lc):
        d_body = max(body.distance(x, z, h), 0.0)
        return min(c * (z + d_body), body_size + growth * d_body, cap)

    return size


def _extract(gmsh, curve_pieces: dict[str, dict[int, Arc | Graph]]) -> RawMesh:
    """Read the current mesh from gmsh; put the nodes of curved groups exactly on their curves."""
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    tags = tags.astype(np.int64)
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(len(tags))
    points = xyz.reshape(-1, 3)[:, :2].T.copy()
    lines, curves = {}, {}
    for dim, group in gmsh.model.getPhysicalGroups(1):
        name = gmsh.model.getPhysicalName(dim, group)
        pieces_by_curve = curve_pieces.get(name, {})
        pieces = tuple(dict.fromkeys(pieces_by_curve.values()))
        blocks, owner = [], []
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, group):
            _, line_nodes = gmsh.model.mesh.getElementsByType(_LINE3, entity)
            edges = index[line_nodes.astype(np.int64)].reshape(-1, 3).T
            blocks.append(edges)
            if entity in pieces_by_curve:
                piece = pieces_by_curve[entity]
                _place_on_curve(points, edges, piece, project_vertices=True)
                owner.append(np.full(edges.shape[1], pieces.index(piece)))
        lines[name] = np.hstack(blocks)
        if pieces:
            curves[name] = (pieces, np.concatenate(owner))
    _, element_nodes = gmsh.model.mesh.getElementsByType(_TRIANGLE6)
    triangles = index[element_nodes.astype(np.int64)].reshape(-1, 6).T
    # gmsh keeps a node for every geometry point (arc centres, too): keep only cell nodes.
    used, renumber = np.unique(triangles, return_inverse=True)
    triangles = renumber.reshape(triangles.shape)
    lines = {name: np.searchsorted(used, edge) for name, edge in lines.items()}
    return RawMesh(points=points[:, used], triangles=triangles, lines=lines, curves=curves)


def _place_on_curve(points: np.ndarray, edges: np.ndarray, piece, project_vertices: bool):
    """Move edge nodes onto ``piece`` in place: vertices projected, midpoints halfway."""
    ends, middle = edges[:2], edges[2]
    if project_vertices:
        vertices = np.unique(ends)
        points[:, vertices] = np.vstack(piece.project(*points[:, vertices]))
    points[:, middle] = np.vstack(piece.midpoint(points[:, ends[0]], points[:, ends[1]]))


# Reference coordinates (xi, eta) of the nine new midpoints of a split P2 triangle, keyed
# by the pair of parent nodes (0-2 vertices, 3 = mid 01, 4 = mid 12, 5 = mid 20) they join.
_NEW_MIDPOINTS = {
    (0, 3): (0.25, 0.0), (3, 1): (0.75, 0.0), (1, 4): (0.75, 0.25), (4, 2): (0.25, 0.75),
    (2, 5): (0.0, 0.75), (5, 0): (0.0, 0.25),
    (3, 4): (0.5, 0.25), (4, 5): (0.25, 0.5), (5, 3): (0.25, 0.25),
}
# The four children as parent-node triples (counter-clockwise, like the parent).
_CHILDREN = ((0, 3, 5), (3, 1, 4), (5, 4, 2), (3, 4, 5))


def _p2_shape(xi: float, eta: float) -> np.ndarray:
    """Values of the six P2 shape functions (gmsh node order) at a reference point."""
    l0, l1, l2 = 1.0 - xi - eta, xi, eta
    return np.array([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                     4 * l0 * l1, 4 * l1 * l2, 4 * l2 * l0])


def refine(mesh: RawMesh) -> RawMesh:
    """Split every curved triangle into four; the result is exactly nested in ``mesh``.

    The nodes of ``mesh`` keep their numbers; new midpoints follow the parent's
    quadratic map, and those on curved groups are put exactly on their curves.
    """
    t = mesh.triangles
    n = mesh.points.shape[1]
    pairs = list(_NEW_MIDPOINTS)
    ends = np.sort(np.stack([t[list(pair), :] for pair in pairs]), axis=1)  # (9, 2, nt)
    keys = ends[:, 0, :].astype(np.int64) * n + ends[:, 1, :]
    unique_keys, first, inverse = np.unique(keys.ravel(), return_index=True,
                                            return_inverse=True)
    new_node = dict(zip(pairs, n + inverse.reshape(keys.shape)))  # pair -> (nt,) node numbers
    shape = np.stack([_p2_shape(*_NEW_MIDPOINTS[pair]) for pair in pairs])  # (9, 6)
    positions = np.einsum("kj,djt->dkt", shape, mesh.points[:, t]).reshape(2, -1)
    points = np.hstack([mesh.points, positions[:, first]])

    def mid(a: int, b: int) -> np.ndarray:
        return new_node[(a, b)] if (a, b) in new_node else new_node[(b, a)]

    triangles = np.hstack([np.vstack([t[a], t[b], t[c], mid(a, b), mid(b, c), mid(c, a)])
                           for a, b, c in _CHILDREN])

    def midpoint_node(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        wanted = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
        return n + np.searchsorted(unique_keys, wanted)

    lines, curves = {}, {}
    for name, (a, b, m) in mesh.lines.items():
        lines[name] = np.hstack([np.vstack([a, m, midpoint_node(a, m)]),
                                 np.vstack([m, b, midpoint_node(m, b)])])
    for name, (pieces, owner) in mesh.curves.items():
        owner = np.concatenate([owner, owner])
        for k, piece in enumerate(pieces):
            _place_on_curve(points, lines[name][:, owner == k], piece, project_vertices=False)
        curves[name] = (pieces, owner)
    return RawMesh(points=points, triangles=triangles, lines=lines, curves=curves)

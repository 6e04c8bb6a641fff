"""Gmsh meshes of the fluid domain around a body near the wall. The only module that imports gmsh.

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

Nested levels come from gmsh's uniform refinement of the level-0 mesh. On
every level the body vertices are moved exactly onto the body outline
(vertically onto graph pieces, radially onto arcs) and the midpoint of each
body edge is placed on the outline halfway between its ends (in x on a graph,
in angle on an arc). gmsh's own midpoints on a spline sit at the spline's
parametric middle, which is far from the geometric middle where the control
points are clustered: that produced inverted curved cells. No spline
approximation of the body survives in the returned meshes.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from .errors import SolverError
from .geometry import Arc, Body, Graph

__all__ = ["MeshSizing", "RawMesh", "build_meshes"]

_TRIANGLE6 = 9  # gmsh element type: 6-node second-order triangle
_LINE3 = 8  # gmsh element type: 3-node second-order line


@dataclass(frozen=True)
class MeshSizing:
    """Mesh-size parameters, relative to the local length scales (see the module docstring)."""

    c: float = 0.4  # cells per local gap height ~ 1/c at level 0
    body: float = 1.0  # size on the body away from the gap, in units of c * ell
    far: float = 2.0  # growth rate of the size with the distance from the body, in units of c


@dataclass(frozen=True)
class RawMesh:
    """A second-order triangle mesh in plain arrays (gmsh node order).

    points: (2, n) coordinates; triangles: (6, nt) node indices, vertices
    first, then the midpoints of edges (0,1), (1,2), (2,0); lines: physical
    group name -> (3, nl) boundary edges (two end nodes, then the midpoint).
    """

    points: np.ndarray
    triangles: np.ndarray
    lines: dict[str, np.ndarray]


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
        pieces = _add_geometry(gmsh, body, h, L, symmetry_name)
        gmsh.model.mesh.setSizeCallback(_size_callback(body, h, L, sizing))
        for name, value in [
            ("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
            ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.Algorithm", 6),
            ("Mesh.ElementOrder", 1),
        ]:
            gmsh.option.setNumber(name, value)
        gmsh.model.mesh.generate(2)
        meshes = []
        for level in range(levels):
            if level:
                gmsh.model.mesh.refine()  # splits the linear mesh (resets the order to 1)
            gmsh.model.mesh.setOrder(2)
            meshes.append(_extract(gmsh, pieces, h))
    return meshes


def _add_geometry(gmsh, body: Body, h: float, L: float, symmetry_name: str) -> dict[int, object]:
    """Create the curves and physical groups; return {curve tag: outline piece} for the body."""
    geo = gmsh.model.geo
    origin = geo.addPoint(0, 0, 0)
    corner_wall = geo.addPoint(L, 0, 0)
    corner_axis = geo.addPoint(0, L, 0)
    wall = geo.addLine(origin, corner_wall)
    outer = geo.addCircleArc(corner_wall, origin, corner_axis)
    body_curves: dict[int, object] = {}
    # The outline runs from the lowest point up to the top; the loop needs top -> bottom.
    start = geo.addPoint(0, h, 0)
    bottom, chain = start, []
    for piece in body.outline:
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
    return body_curves


def _add_piece(geo, piece, h: float, start: int):
    """Add one outline piece starting at point tag ``start``; yield (curve, end point) pairs."""
    if isinstance(piece, Arc):
        centre = geo.addPoint(0, piece.centre + h, 0)
        # gmsh arcs must span less than pi: split at the widest point when needed.
        angles = [piece.start, piece.stop]
        if piece.stop - piece.start > 0.9 * math.pi:
            angles.insert(1, 0.5 * (piece.start + piece.stop))
        for angle in angles[1:]:
            x, z = piece.point(angle)
            x = 0.0 if abs(x) < 1e-12 * piece.radius else x  # the top lies on the axis
            end = geo.addPoint(x, z + h, 0)
            yield geo.addCircleArc(start, centre, end), end
            start = end
        return
    if isinstance(piece, Graph):
        xs = _graph_samples(piece, h)
        zs = np.asarray(piece.psi(xs)) + h
        tags = [start] + [geo.addPoint(float(x), float(z), 0) for x, z in zip(xs[1:], zs[1:])]
        yield geo.addSpline(tags), tags[-1]
        return
    raise TypeError(f"unknown outline piece {piece!r}")  # pragma: no cover


def _graph_samples(piece: Graph, h: float) -> np.ndarray:
    """Abscissae for the spline through a graph piece, clustered where the gap is small.

    Spacing is about 1/8 of the local gap scale x_h = psi^-1(h) near the axis and
    grows geometrically (ratio 1.15) outwards; the spline only guides gmsh, the
    nodes are projected onto the exact graph afterwards.
    """
    x0, x1 = piece.x0, piece.x1
    # lubrication radius: where psi(x) ~ h, found by bisection on the monotone profile
    lo, hi = x0, x1
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(piece.psi(mid)) < h else (lo, mid)
    x_h = max(hi, 1e-12 * (x1 - x0))
    first = x_h / 8
    n_geo = max(int(math.ceil(math.log((x1 - x0) / first) / math.log(1.15))), 1)
    xs = np.concatenate([[x0], x0 + first * 1.15 ** np.arange(n_geo), np.linspace(x0, x1, 41)])
    xs = np.unique(np.clip(xs, x0, x1))
    # drop points closer than 1e-3 of the local spacing to a neighbour (spline stability)
    keep = np.concatenate([[True], np.diff(xs) > 1e-3 * np.maximum(xs[1:], first)])
    xs = xs[keep]
    xs[-1] = x1
    return xs


def _size_callback(body: Body, h: float, L: float, sizing: MeshSizing):
    c = sizing.c
    body_size = sizing.body * c * body.scale
    growth = sizing.far * c
    cap = L / 8

    def size(dim, tag, x, z, _y, _lc):
        d_body = max(body.distance(x, z, h), 0.0)
        return min(c * (z + d_body), body_size + growth * d_body, cap)

    return size


def _extract(gmsh, pieces: dict[int, object], h: float) -> RawMesh:
    """Read the current mesh from gmsh; put the body nodes exactly on the outline."""
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    tags = tags.astype(np.int64)
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(len(tags))
    points = xyz.reshape(-1, 3)[:, :2].T.copy()
    shift = np.array([[0.0], [h]])
    for curve, piece in pieces.items():
        _, line_nodes = gmsh.model.mesh.getElementsByType(_LINE3, curve)
        ends, middle = np.split(index[line_nodes.astype(np.int64)].reshape(-1, 3).T, [2])
        vertices = np.unique(ends)
        x, z = piece.project(points[0, vertices], points[1, vertices] - h)
        points[:, vertices] = np.vstack([x, z]) + shift
        x, z = piece.midpoint(points[:, ends[0]] - shift, points[:, ends[1]] - shift)
        points[:, middle[0]] = np.vstack([x, z]) + shift
    _, element_nodes = gmsh.model.mesh.getElementsByType(_TRIANGLE6)
    triangles = index[element_nodes.astype(np.int64)].reshape(-1, 6).T
    lines = {}
    for dim, group in gmsh.model.getPhysicalGroups(1):
        name = gmsh.model.getPhysicalName(dim, group)
        blocks = []
        for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, group):
            _, line_nodes = gmsh.model.mesh.getElementsByType(_LINE3, entity)
            blocks.append(index[line_nodes.astype(np.int64)].reshape(-1, 3).T)
        lines[name] = np.hstack(blocks)
    # gmsh keeps a node for every geometry point (arc centres, too): keep only cell nodes.
    used, renumber = np.unique(triangles, return_inverse=True)
    triangles = renumber.reshape(triangles.shape)
    lines = {name: np.searchsorted(used, edge) for name, edge in lines.items()}
    return RawMesh(points=points[:, used], triangles=triangles, lines=lines)

"""Level-0 meshes from gmsh. The only module that imports gmsh.

gmsh meshes the isotropic part of the domain with the size callback of the
package docstring; the nodes of the curved boundaries (body and outer circle)
are then put exactly on their curves: vertices are projected (vertically onto
graph pieces, radially onto arcs) and the midpoint of each edge is placed
halfway between its ends (in x on a graph, in angle on an arc). gmsh's own
midpoints on a spline sit at the spline's parametric middle, far from the
geometric middle where the control points are clustered: that produced
inverted curved cells.
"""

from __future__ import annotations

import ctypes
import math
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from ..geometry import Arc, Body, EllipseArc, Graph, Segment, SplineCurve
from .gap import last_true
from .refine import place_on_curve
from .types import MeshSizing, RawMesh

_TRIANGLE6 = 9  # gmsh element type: 6-node second-order triangle
_LINE3 = 8  # gmsh element type: 3-node second-order line


def _restore_sigpipe() -> None:
    """Ignore SIGPIPE again, as Python does: gmsh.initialize() resets it to the default.

    With the default disposition a write to a closed pipe kills the whole process instead
    of raising BrokenPipeError (seen: pytest killed when a table sweep tore down its
    worker pool after a solve had run in the same process).
    """
    if not hasattr(signal, "SIGPIPE"):  # Windows
        return
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)
    else:  # signal.signal works in the main thread only; the disposition is process-wide
        ctypes.CDLL(None).signal(int(signal.SIGPIPE), ctypes.c_void_p(1))  # 1 = SIG_IGN


@contextmanager
def _gmsh_session() -> Iterator[object]:
    import gmsh

    started = not gmsh.isInitialized()
    if started:
        # interruptible=False: leave SIGINT to Python, so Ctrl-C stops sweeps cleanly.
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        _restore_sigpipe()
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


def mesh_level0(body: Body, h: float, L: float, sizing: MeshSizing, symmetry_name: str,
                gap_end: tuple[float, int] | None = None) -> RawMesh:
    """The level-0 mesh of the isotropic part of the domain.

    ``gap_end = (X, layers)``: leave out the gap block 0 <= x <= X under the body;
    the vertical line x = X, 0 <= z <= g(X) becomes the boundary group
    ``interface`` with ``layers`` uniform segments, to be joined to the block.
    """
    with _gmsh_session() as gmsh:
        curve_pieces = _add_geometry(gmsh, body, h, L, symmetry_name, gap_end)
        return generate_p2(gmsh, _size_callback(body, h, L, sizing), curve_pieces)


def generate_p2(gmsh, size, curve_pieces: dict[str, dict]) -> RawMesh:
    """Mesh the current model by the size callback alone, in P2; read it (:func:`_extract`).

    ``size=None``: the sizes come from the background field the caller has set.
    """
    if size is not None:
        gmsh.model.mesh.setSizeCallback(size)
    for name, value in [
        ("Mesh.MeshSizeFromPoints", 0), ("Mesh.MeshSizeFromCurvature", 0),
        ("Mesh.MeshSizeExtendFromBoundary", 0), ("Mesh.Algorithm", 6),
        ("Mesh.ElementOrder", 1),
    ]:
        gmsh.option.setNumber(name, value)
    gmsh.model.mesh.generate(2)
    gmsh.model.mesh.setOrder(2)
    return _extract(gmsh, curve_pieces)


def _add_geometry(gmsh, body: Body, h: float, L: float, symmetry_name: str, gap_end):
    """Create the curves and physical groups.

    Returns {group name: {curve tag: piece}} for the curved groups (body, outer).
    """
    geo = gmsh.model.geo
    origin = geo.addPoint(0, 0, 0)
    corner_wall = geo.addPoint(L, 0, 0)
    corner_axis = geo.addPoint(0, L, 0)
    outer = geo.addCircleArc(corner_wall, origin, corner_axis)
    if gap_end is None:
        bottom_z = h + float(body.profile(0.0))  # h but for a dimple
        wall_start, start, pieces = origin, geo.addPoint(0, bottom_z, 0), body.placed(h)
    else:
        x_end, layers = gap_end
        wall_start = geo.addPoint(x_end, 0, 0)
        start = geo.addPoint(x_end, h + float(body.profile(x_end)), 0)
        pieces = body.placed_from(h, x_end)
    wall = geo.addLine(wall_start, corner_wall)
    body_curves: dict = {}
    # The outline runs from the lowest point up to the top; the loop needs top -> bottom.
    bottom, chain = start, []
    for piece in pieces:
        for curve, end in _add_piece(geo, piece, h, start):
            body_curves[curve] = piece
            chain.append(curve)
            start = end
    top = start
    axis_upper = geo.addLine(corner_axis, top)
    closing = geo.addLine(bottom, wall_start if gap_end else origin)  # axis, or the interface
    loop = geo.addCurveLoop([wall, outer, axis_upper, *[-c for c in reversed(chain)], closing])
    surface = geo.addPlaneSurface([loop])
    if gap_end is not None:
        geo.mesh.setTransfiniteCurve(closing, layers + 1)
    geo.synchronize()
    axis = [axis_upper] if gap_end else [axis_upper, closing]
    groups = [("wall", [wall]), ("outer", [outer]), (symmetry_name, axis),
              ("body", list(body_curves))]
    if gap_end is not None:
        groups.append(("interface", [closing]))
    for name, tags in groups:
        gmsh.model.addPhysicalGroup(1, tags, name=name)
    gmsh.model.addPhysicalGroup(2, [surface], name="fluid")
    circle = Arc(centre=0.0, radius=L, start=0.0, stop=math.pi / 2)
    return {"body": body_curves, "outer": {outer: circle}}


def _add_piece(geo, piece, h: float, start: int):
    """Add one placed outline piece from point tag ``start``; yield (curve, end point) pairs."""
    if isinstance(piece, Arc | EllipseArc):
        yield from _add_arc(geo, piece, start)
        return
    if isinstance(piece, Segment):
        end = geo.addPoint(piece.x1, piece.z0, 0)
        yield geo.addLine(start, end), end
        return
    if isinstance(piece, Graph):
        xs = _graph_samples(piece, h)
        zs = np.asarray(piece.psi(xs))
        tags = [start] + [geo.addPoint(float(x), float(z), 0) for x, z in zip(xs[1:], zs[1:])]
        yield geo.addSpline(tags), tags[-1]
        return
    if isinstance(piece, SplineCurve):
        # The guide's first step: an eighth of the gap scale where the curve starts (h
        # above the lowest point at the axis; the piece's own start next to the gap block),
        # or about a dimple's lowest point when the piece holds it.
        first = h / 8 if piece.t0 == 0.0 else (piece.t1 - piece.t0) / 400
        xs, zs = piece.guide_points(first, around=piece.lowest_parameter())
        tags = [start] + [geo.addPoint(float(x), float(z), 0) for x, z in zip(xs[1:], zs[1:])]
        yield geo.addSpline(tags), tags[-1]
        return
    raise TypeError(f"unknown outline piece {piece!r}")  # pragma: no cover


def _add_arc(geo, piece, start: int):
    """A circular or elliptic arc; gmsh arcs must span less than pi: split when needed."""
    x_centre = getattr(piece, "x_centre", 0.0)
    centre = geo.addPoint(x_centre, piece.centre, 0)
    major = None
    if isinstance(piece, EllipseArc):  # a point on the major axis
        major = (geo.addPoint(piece.a, piece.centre, 0) if piece.a >= piece.b
                 else geo.addPoint(0, piece.centre + piece.b, 0))
    angles = [piece.start, piece.stop]
    if piece.stop - piece.start > 0.9 * math.pi:
        angles.insert(1, 0.5 * (piece.start + piece.stop))
    size = getattr(piece, "radius", None) or max(piece.a, piece.b)
    for angle in angles[1:]:
        x, z = (float(v) for v in piece.point(angle))
        if x_centre == 0.0 and abs(x) < 1e-12 * size:
            x = 0.0  # the top lies on the axis
        end = geo.addPoint(x, z, 0)
        if major is None:
            yield geo.addCircleArc(start, centre, end), end
        else:
            yield geo.addEllipseArc(start, centre, major, end), end
        start = end


def _graph_samples(piece: Graph, h: float) -> np.ndarray:
    """Abscissae for the spline through a graph piece, clustered where the gap is small.

    The spacing starts at 1/8 of the gap scale x_h (where the profile has risen
    by h; a piece that starts past x_h, next to the gap block, is spaced evenly),
    grows by at most 15 % per point and is capped at 1/40 of the piece:
    a smooth progression, because a Catmull-Rom spline through irregularly
    spaced points can loop (gmsh then finds its 1D mesh self-intersecting and
    never finishes). The spline only guides gmsh; the nodes are put on the exact
    graph afterwards.
    """
    x0, x1 = piece.x0, piece.x1
    x_h = last_true(lambda x: float(piece.psi(x)) - piece.z0 < h, x0, x1)  # psi - z0 = profile
    widest = (x1 - x0) / 40
    first = max(x_h - x0, 1e-12 * (x1 - x0)) / 8 if x_h > x0 else widest
    xs, step = [x0], first
    while xs[-1] + step < x1 - 0.5 * step:
        xs.append(xs[-1] + step)
        step = min(1.15 * step, widest)
    xs.append(x1)
    return np.array(xs)


def _size_callback(body: Body, h: float, L: float, sizing: MeshSizing):
    c = sizing.c
    body_size = sizing.body * c  # times the body's feature size (its scale, or a curvature)
    growth = sizing.far * c
    cap = L / 8

    def size(dim, tag, x, z, _y, _lc):
        d_body = max(body.distance(x, z, h), 0.0)
        feature = body.feature_size(x, z - h)
        return min(c * (z + d_body), body_size * feature + growth * d_body, cap)

    return size


def _extract(gmsh, curve_pieces: dict[str, dict]) -> RawMesh:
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
                place_on_curve(points, edges, piece, project_vertices=True)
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

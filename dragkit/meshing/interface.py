"""Fluid meshes that conform to a given P2 interface (the full model's current ball surface).

The interface is a chain of P2 nodes v0, m0, v1, ..., vk in the meridian half-plane,
from the bottom point v0 on the axis to the top point vk on the axis (the solid's surface
in the current configuration, paper §2.1). The fluid mesh returned has, as its ``body``
group, exactly the k interface edges: the same vertices and, as edge midpoints, the
interface's own midpoints, so that the P2 traces of fluid and solid coincide node by node.

Containers (:class:`Container`):

    box         0 <= x <= width/2, 0 <= z <= height, no slip on every side (N = 3: a
                cylinder of radius width/2); groups wall (z = 0), outer (the other walls)
    half-space  the quarter disc x^2 + z^2 <= L^2, as the drag solver truncates it;
                groups wall, outer (the arc)

plus the symmetry group on x = 0 (``symmetry_name(dim)``). The sizing is the drag
solver's (:mod:`dragkit.meshing`): about 1/c cells across the local gap, growing linearly
with the distance from the body; near small interface edges at most EDGE_RATIO times
their length (a solid mesh graded far finer than the fluid needs would otherwise get
slivers). A thin gap gets the structured block of :mod:`.gap`, its
columns placed at the interface vertices under the body (the solid's mesh is graded
there). An interface too coarse for the gap (columns wider than RESOLUTION times the
lubrication scale max(x, x_h), x_h where the surface has risen by h above its lowest
point) raises :class:`~dragkit.errors.UnresolvedGapError`: the run reports the gap as
unresolved instead of resolving it badly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SolverError, UnresolvedGapError
from ._gmsh import _gmsh_session, generate_p2
from .gap import (
    CROSSOVER,
    ISO_CELLS,
    MIN_LAYERS,
    RISE,
    SLOPE,
    THIN,
    join,
    lattice_edges,
    lattice_triangles,
)
from .types import MeshSizing, RawMesh

MOVE_LIMIT = 0.25  # largest interface move of moved_mesh, relative to the local gap
RESOLUTION = 0.5  # largest interface column width in the gap, relative to max(x, x_h)
BEND = 0.5  # largest bend of an interface edge towards the wall, relative to the gap under it
SAMPLES = 8  # points per interface edge for the distance function of the mesh size
EDGE_RATIO = 30  # fluid cells at the interface at most ~this many times its local edge


@dataclass(frozen=True)
class Container:
    """The fluid's container: ``box`` (width, height) or ``half-space`` (radius L)."""

    kind: str
    width: float | None = None
    height: float | None = None
    L: float | None = None

    def __post_init__(self):
        if self.kind == "box":
            if not (self.width and self.width > 0 and self.height and self.height > 0):
                raise InputError(f"a box needs a positive width and height; got {self!r}.")
        elif self.kind == "half-space":
            if not (self.L and self.L > 0):
                raise InputError(f"a half-space needs a truncation radius L > 0; got {self!r}.")
        else:
            raise InputError(f"container kind must be 'box' or 'half-space'; got {self.kind!r}.")

    def wall_distance(self, x, z):
        """Distance to the nearest no-slip container wall (the bottom wall included)."""
        if self.kind == "box":
            return np.minimum(np.minimum(z, self.height - z), 0.5 * self.width - x)
        return np.minimum(z, self.L - np.hypot(x, z))


@dataclass(frozen=True)
class InterfaceMesh:
    """A fluid mesh and where the interface nodes are in it.

    ``raw`` is the P2 mesh (groups wall, outer, body, axis|symmetry); ``interface_nodes``
    (2k+1,) are the indices in ``raw.points`` of the interface nodes, in their given order;
    ``block_columns`` the number of interface vertices in the structured gap block (0: none).
    """

    raw: RawMesh
    interface_nodes: np.ndarray
    block_columns: int
    _extension: _Extension | None = field(default=None, repr=False, compare=False)


def fluid_mesh(interface: np.ndarray, container: Container, symmetry: str, *,
               sizing: MeshSizing | None = None, scale: float | None = None,
               gap_block: bool = True) -> InterfaceMesh:
    """Mesh the fluid between ``container`` and the P2 ``interface`` (2, 2k+1).

    Parameters
    ----------
    interface
        Interface nodes v0, m0, v1, ..., vk (vertices at even, midpoints at odd
        positions), bottom point v0 and top point vk on the axis x = 0.
    container
        The :class:`Container`.
    symmetry
        Name of the group on x = 0 (``symmetry_name(dim)``).
    sizing
        Mesh-size parameters (default ``MeshSizing()``).
    scale
        The body's length scale (its radius); default half its height.
    gap_block
        Mesh a thin gap with a structured block whose columns are the interface vertices.
    """
    nodes = _resolvable(interface, container)
    sizing = MeshSizing() if sizing is None else sizing
    scale = 0.5 * float(np.ptp(nodes[1])) if scale is None else float(scale)
    vertices = nodes[:, 0::2]
    columns = _block_columns(vertices, scale, sizing.c) if gap_block else 0
    layers = max(MIN_LAYERS, math.ceil(1.0 / sizing.c))
    start = max(columns - 1, 0)  # the interface vertex where the gmsh part begins
    outer, chain = _gmsh_part(nodes, container, symmetry, sizing, scale, start,
                              layers if columns else 0)
    if columns:
        block = _block(nodes[:, : 2 * columns - 1], layers, symmetry)
        mesh = join(outer, block)
        n_outer = outer.points.shape[1]
        own = np.setdiff1d(np.arange(block.points.shape[1]), _join_nodes(block))
        renumber = np.full(block.points.shape[1], -1)
        renumber[own] = n_outer + np.arange(own.size)
        renumber[_join_nodes(block)] = _join_nodes(outer)
        top = renumber[block.lines["body"]]  # (3, columns - 1), left to right
        lower = np.empty(2 * columns - 1, dtype=np.int64)
        lower[0::2] = np.append(top[0], top[1, -1])
        lower[1::2] = top[2]
        interface_nodes = np.concatenate([lower[:-1], chain])
    else:
        mesh, interface_nodes = outer, chain
    return InterfaceMesh(raw=mesh, interface_nodes=interface_nodes, block_columns=columns)


def moved_mesh(imesh: InterfaceMesh, interface: np.ndarray, container: Container,
               symmetry: str, limit: float = MOVE_LIMIT) -> InterfaceMesh | None:
    """``imesh`` with its interface nodes at ``interface``: the same cells, other nodes moved.

    The other nodes follow a discrete harmonic extension of the interface nodes'
    displacement (the graph Laplacian of the P2 cells; zero on the walls, v_x = 0 and v_z
    free on the axis), so that the layers of a thin gap shrink or grow with it. Meant for
    small moves: between the geometry passes of one time step (measured near contact, N = 3:
    at most 0.1 of the local gap), and from step to step between the full model's new meshes
    (:data:`dragkit.fsi.numerics.stepper.CARRY_LIMIT`): the mesh keeps its cells, and the Stokes
    matrix its sparsity pattern, which a new gmsh mesh would not. Returns None when a node moves by
    more than ``limit`` (default MOVE_LIMIT) of its gap to the walls (mesh afresh). The
    interface is checked as :func:`fluid_mesh` checks it (UnresolvedGapError); the caller
    checks the cells.
    """
    nodes = _resolvable(interface, container)
    if nodes.shape != (2, imesh.interface_nodes.size):
        raise InputError(f"the interface must have the mesh's {imesh.interface_nodes.size} "
                         f"nodes; got {nodes.shape[1]}.")
    points = imesh.raw.points
    move = nodes - points[:, imesh.interface_nodes]
    gap = np.minimum(container.wall_distance(*nodes),
                     container.wall_distance(*points[:, imesh.interface_nodes]))
    if np.any(np.hypot(*move) > limit * gap):
        return None
    extension = imesh._extension or _Extension(imesh.raw, imesh.interface_nodes, symmetry)
    moved = points + extension(move)
    moved[:, imesh.interface_nodes] = nodes  # exactly the solid's nodes
    raw = RawMesh(points=moved, triangles=imesh.raw.triangles, lines=imesh.raw.lines,
                  curves={})
    return InterfaceMesh(raw=raw, interface_nodes=imesh.interface_nodes,
                         block_columns=imesh.block_columns, _extension=extension)


class _Extension:
    """The harmonic extension of interface displacements into a mesh (factorized once)."""

    def __init__(self, raw: RawMesh, interface_nodes: np.ndarray, symmetry: str):
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        n = raw.points.shape[1]
        i, j = np.triu_indices(6, 1)
        rows = raw.triangles[np.r_[i, j]].ravel()
        cols = raw.triangles[np.r_[j, i]].ravel()
        W = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n, n))
        W.data[:] = 1.0  # a neighbour counts once, however many cells share the edge
        L = (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()
        walls = np.unique(np.concatenate([raw.lines[g].ravel() for g in raw.lines
                                          if g not in ("body", symmetry)]))
        axis = np.unique(raw.lines[symmetry]) if symmetry in raw.lines else np.empty(0, int)
        self.interface, self.n = interface_nodes, n
        self.parts = []
        for held in (np.union1d(walls, axis), walls):  # x: zero on the axis; z: free there
            fixed = np.union1d(held, interface_nodes)
            free = np.setdiff1d(np.arange(n), fixed)
            self.parts.append((free, L[free][:, interface_nodes].tocsc(),
                               spla.splu(L[free][:, free].tocsc())))

    def __call__(self, move: np.ndarray) -> np.ndarray:
        """(2, n) displacements of all nodes for the interface nodes' ``move`` (2, 2k+1)."""
        out = np.zeros((2, self.n))
        for c, (free, coupling, lu) in enumerate(self.parts):
            out[c, self.interface] = move[c]
            out[c, free] = lu.solve(-(coupling @ move[c]))
        return out


def _resolvable(interface, container: Container) -> np.ndarray:
    """The interface as (2, 2k+1) nodes, fine enough for its gap (else SolverError: contact)."""
    nodes = _checked_interface(interface, container)
    check_resolution(nodes[:, 0::2])
    check_bend(nodes, container)
    return nodes


def _checked_interface(interface, container: Container) -> np.ndarray:
    nodes = np.asarray(interface, dtype=float)
    if nodes.ndim != 2 or nodes.shape[0] != 2 or nodes.shape[1] < 5 or nodes.shape[1] % 2 == 0:
        raise InputError(f"the interface must be (2, 2k+1) P2 nodes, k >= 2; got {nodes.shape}.")
    if abs(nodes[0, 0]) > 0 or abs(nodes[0, -1]) > 0:
        raise InputError("the interface must start and end on the axis x = 0.")
    if np.any(nodes[0] < 0):
        raise InputError("the interface must lie in the half-plane x >= 0.")
    inside = container.wall_distance(nodes[0], nodes[1])
    if np.any(inside <= 0):
        i = int(np.argmin(inside))
        raise UnresolvedGapError(
            f"unresolved: the interface touches or crosses the container at "
            f"({nodes[0, i]:.3g}, {nodes[1, i]:.3g}) (a step too long for the gap); take "
            "smaller steps (run.gap_fraction) or refine the solid's mesh at the bottom")
    return nodes


def lubrication_radius(vertices: np.ndarray) -> float:
    """x_h: the abscissa where the lower surface has risen by h above its lowest point."""
    x, z = vertices
    low = int(np.argmin(z))
    h = z[low]
    # the lower surface: from the axis while x grows
    end = int(np.argmax(np.diff(x) <= 0)) if np.any(np.diff(x) <= 0) else x.size - 1
    rise = z[: end + 1] - h
    beyond = np.flatnonzero((rise >= h) & (np.arange(end + 1) > low))
    return float(x[beyond[0]] if beyond.size else x[end])


def check_resolution(vertices: np.ndarray) -> None:
    """Refuse an interface whose columns are too wide for its gap (UnresolvedGapError).

    Every edge of the lower surface that starts at x < 4 x_h must be at most RESOLUTION
    max(x, x_h) wide: about 1/RESOLUTION columns across the lubrication radius.
    """
    x, z = vertices
    h = float(z.min())
    x_h = lubrication_radius(vertices)
    near = np.flatnonzero(x[:-1] < 4.0 * x_h)
    near = near[np.diff(x)[near] > 0]
    width = np.diff(x)[near]
    allowed = RESOLUTION * np.maximum(x[near], x_h)
    bad = near[width > allowed]
    if bad.size:
        i = int(bad[0])
        raise UnresolvedGapError(
            f"unresolved: the gap h={h:.3g} needs interface columns of at most "
            f"{RESOLUTION:g} max(x, x_h) (x_h={x_h:.3g}), but the edge at x={x[i]:.3g} is "
            f"{width[bad[0] == near][0]:.3g} wide; refine the solid's mesh at the bottom")


def check_bend(nodes: np.ndarray, container: Container) -> None:
    """Refuse a P2 interface edge that bends towards a wall by more than BEND of its gap.

    Such an edge leaves no room for straight-sided cells under it: its curved cell would
    invert (seen at the rim of a flattened ball, where a coarse solid edge sags into the
    neck of the gap, and on wiggly predicted interfaces). UnresolvedGapError.
    """
    a, m, b = nodes[:, 0:-2:2], nodes[:, 1::2], nodes[:, 2::2]
    chord = 0.5 * (a + b)
    gap = np.minimum(container.wall_distance(*a), container.wall_distance(*b))
    bend = np.maximum(container.wall_distance(*chord) - container.wall_distance(*m), 0.0)
    bad = np.flatnonzero(bend > BEND * gap)
    if bad.size:
        i = int(bad[np.argmax(bend[bad] / gap[bad])])
        raise UnresolvedGapError(
            f"unresolved: the interface edge at x={a[0, i]:.3g} bends by {bend[i]:.3g} "
            f"towards the wall, more than {BEND:g} of the gap {gap[i]:.3g} under it; refine "
            "the solid's mesh there")


def _block_columns(vertices: np.ndarray, scale: float, c: float) -> int:
    """How many interface vertices (from the axis) the gap block spans; 0 for no block."""
    x, z = vertices
    h = float(z.min())
    dx, dz = np.diff(x), np.diff(z)
    rise = z - z[0]
    ok = (dx > 0) & (rise[1:] <= RISE * scale) & (np.abs(dz) <= SLOPE * np.maximum(dx, 0))
    n = int(np.argmin(ok)) if not ok.all() else ok.size  # first failing edge
    if n < 2 or rise[n] + z[0] - h < THIN * h:
        return 0
    gap = z[: n + 1]
    inverse = float(np.sum(0.5 * (1 / gap[1:] + 1 / gap[:-1]) * dx[:n]))
    layers = max(MIN_LAYERS, math.ceil(1.0 / c))
    if ISO_CELLS * inverse / c**2 < CROSSOVER * 2 * layers * n:
        return 0
    return n + 1


def _block(nodes: np.ndarray, layers: int, symmetry: str) -> RawMesh:
    """The structured block under the interface nodes (2, 2n+1), bottom v0 on the axis.

    Vertex columns are vertical (x_i, eta z_i); a midpoint column blends linearly from the
    wall midpoint ((x_i + x_(i+1))/2, 0) to the interface midpoint.
    """
    x, z = nodes
    foot = x.copy()
    foot[1::2] = 0.5 * (x[0:-2:2] + x[2::2])
    eta = np.linspace(0.0, 1.0, 2 * layers + 1)
    px = foot[:, None] + eta[None, :] * (x - foot)[:, None]
    pz = eta[None, :] * z[:, None]
    points = np.vstack([px.ravel(), pz.ravel()])
    node = np.arange(points.shape[1]).reshape(x.size, eta.size)
    triangles = lattice_triangles(node)
    edges = lattice_edges
    return RawMesh(points=points, triangles=triangles,
                   lines={"wall": edges(node[:, 0]), "body": edges(node[:, -1]),
                          symmetry: edges(node[0, :]), "interface": edges(node[-1, :])},
                   curves={})


def _join_nodes(mesh: RawMesh) -> np.ndarray:
    nodes = np.unique(mesh.lines["interface"])
    return nodes[np.argsort(mesh.points[1, nodes])]


def _gmsh_part(nodes, container, symmetry, sizing, scale, start, layers):
    """gmsh's mesh of the fluid outside the block; returns (mesh, interface node indices).

    The interface from vertex ``start`` to the top is one straight gmsh line per edge
    (one segment each, transfinite); :func:`_conform` then moves the P2 midpoints to the
    interface's midpoints.
    ``layers`` > 0: the block's side x = x_start is the group ``interface``.
    """
    with _gmsh_session() as gmsh:
        geo = gmsh.model.geo
        vertex_tags = [geo.addPoint(float(x), float(z), 0) for x, z in nodes[:, 2 * start::2].T]
        body_lines = [geo.addLine(a, b) for a, b in zip(vertex_tags[:-1], vertex_tags[1:])]
        bottom, top = vertex_tags[0], vertex_tags[-1]
        foot = geo.addPoint(float(nodes[0, 2 * start]), 0, 0)
        if container.kind == "box":
            w, H = 0.5 * container.width, container.height
            corners = [geo.addPoint(w, 0, 0), geo.addPoint(w, H, 0), geo.addPoint(0, H, 0)]
            wall = [geo.addLine(foot, corners[0])]
            outer = [geo.addLine(corners[0], corners[1]), geo.addLine(corners[1], corners[2])]
            axis_top = corners[2]
        else:
            L = container.L
            origin = foot if layers == 0 else geo.addPoint(0, 0, 0)
            ends = [geo.addPoint(L, 0, 0), geo.addPoint(0, L, 0)]
            wall = [geo.addLine(foot, ends[0])]
            outer = [geo.addCircleArc(ends[0], origin, ends[1])]
            axis_top = ends[1]
        axis = [geo.addLine(axis_top, top)]
        closing = geo.addLine(bottom, foot)  # the lower axis, or the block's side
        loop = geo.addCurveLoop([*wall, *outer, axis[0], *[-c for c in reversed(body_lines)],
                                 closing])
        surface = geo.addPlaneSurface([loop])
        for line in body_lines:
            geo.mesh.setTransfiniteCurve(line, 2)
        if layers:
            geo.mesh.setTransfiniteCurve(closing, layers + 1)
        else:
            axis.append(closing)
        geo.synchronize()
        groups = [("wall", wall), ("outer", outer), (symmetry, axis), ("body", body_lines)]
        if layers:
            groups.append(("interface", [closing]))
        for name, tags in groups:
            gmsh.model.addPhysicalGroup(1, tags, name=name)
        gmsh.model.addPhysicalGroup(2, [surface], name="fluid")
        _size_field(gmsh, nodes, container, sizing, scale)
        raw = generate_p2(gmsh, None, {})
    return _conform(raw, nodes[:, 2 * start:])


def _size_field(gmsh, nodes, container: Container, sizing: MeshSizing, scale: float) -> None:
    """size = min(c (wall distance + body distance), body size + growth * body distance, cap).

    Set as gmsh's background field, evaluated in gmsh itself: a Distance field to the
    P2 interface curves (SAMPLES points per edge, free geometry points that mesh nothing)
    and MathEval terms under a Min. The same sizes as a Python size callback gives the
    same meshes at half the cost (measured: 15 ms against 30 ms for the paper's disk
    near the wall, the callback's per-point Python calls being the difference).
    """
    t = np.linspace(0.0, 1.0, SAMPLES, endpoint=False)
    # the P2 curve of each edge sampled (quadratic through vertex, midpoint, vertex)
    a, m, b = nodes[:, 0:-2:2], nodes[:, 1::2], nodes[:, 2::2]
    shape = [(1 - t) * (1 - 2 * t), 4 * t * (1 - t), t * (2 * t - 1)]
    curve = sum(s[None, None, :] * p[:, :, None] for s, p in zip(shape, (a, m, b)))
    samples = np.vstack([curve.reshape(2, -1).T, nodes[:, -1]])
    geo, field = gmsh.model.geo, gmsh.model.mesh.field
    tags = [geo.addPoint(float(x), float(z), 0) for x, z in samples]
    geo.synchronize()
    distance = field.add("Distance")
    field.setNumbers(distance, "PointsList", tags)
    c = sizing.c
    body_size = sizing.body * c * scale
    growth = sizing.far * c
    if container.kind == "box":  # gmsh's (x, y) are the meridian's (x, z)
        walls = ["y", f"{container.height!r} - y", f"{0.5 * container.width!r} - x"]
        cap = min(container.width, container.height) / 8
    else:
        walls = ["y", f"{container.L!r} - Sqrt(x * x + y * y)"]
        cap = container.L / 8
    terms = [f"{c!r} * ({wall} + F{distance})" for wall in walls]
    terms += [f"{body_size!r} + {growth!r} * F{distance}", f"{cap!r}"]
    terms += [f"{size!r} + {growth!r} * F{field_id}"
              for size, field_id in _edge_fields(gmsh, nodes, body_size)]
    ids = []
    for term in terms:
        ids.append(field.add("MathEval"))
        field.setString(ids[-1], "F", term)
    smallest = field.add("Min")
    field.setNumbers(smallest, "FieldsList", ids)
    field.setAsBackgroundMesh(smallest)


def _edge_fields(gmsh, nodes: np.ndarray, body_size: float) -> list[tuple[float, int]]:
    """(size, Distance field) pairs that keep the fluid's cells near small interface edges
    within EDGE_RATIO of their length: one field per octave of edge length below
    body_size / EDGE_RATIO, the size EDGE_RATIO times the octave's longest edge.

    Without them a far-away wall leaves body_size (R/4 by default) at an interface whose solid mesh
    is graded to 4e-5 at its bottom point: gmsh then bridges three nearly collinear
    interface vertices with one sliver (its circumradius below the target size, so never
    refined), and a 1e-7 dimple of the solid inverts the sliver's curved cell (measured:
    N = 3, edges of 4e-5 at the bottom, gap 0.255).
    """
    vertices = nodes[:, 0::2]
    lengths = np.hypot(*np.diff(vertices, axis=1))
    octave = np.floor(np.log2(lengths)).astype(int)
    small = EDGE_RATIO * 2.0 ** (octave + 1) < body_size
    geo, field = gmsh.model.geo, gmsh.model.mesh.field
    octaves = np.unique(octave[small])
    tags = []
    for k in octaves:
        edges = np.flatnonzero(small & (octave == k))
        points = nodes[:, np.unique(np.concatenate([2 * edges, 2 * edges + 1, 2 * edges + 2]))]
        tags.append([geo.addPoint(float(x), float(z), 0) for x, z in points.T])
    geo.synchronize()  # once: its cost grows with the model
    pairs = []
    for k, points in zip(octaves, tags):
        distance = field.add("Distance")
        field.setNumbers(distance, "PointsList", points)
        pairs.append((float(EDGE_RATIO * 2.0 ** (k + 1)), distance))
    return pairs


def _conform(raw: RawMesh, chain: np.ndarray) -> tuple[RawMesh, np.ndarray]:
    """Find the interface chain's nodes in gmsh's mesh; give its midpoints their places.

    gmsh keeps the geometry points (the interface vertices) exactly; its P2 midpoints on
    the straight interface lines are replaced by the interface's own midpoints.
    """
    vertex_of = {(float(x), float(z)): k for k, (x, z) in enumerate(chain[:, 0::2].T)}
    body = raw.lines["body"]
    found = [(vertex_of.get(tuple(map(float, raw.points[:, a]))),
              vertex_of.get(tuple(map(float, raw.points[:, b]))), a, b, m) for a, b, m in body.T]
    if any(i is None or j is None or abs(i - j) != 1 for i, j, *_ in found) or \
            len(found) != chain.shape[1] // 2:
        raise SolverError("gmsh moved the interface vertices (the mesh does not conform)")
    nodes = np.empty(chain.shape[1], dtype=np.int64)
    for i, j, a, b, m in found:
        nodes[2 * i], nodes[2 * j], nodes[i + j] = a, b, m
    points = raw.points.copy()
    points[:, nodes] = chain  # the interface's own midpoints (vertices are unchanged)
    return RawMesh(points=points, triangles=raw.triangles, lines=raw.lines, curves={}), nodes

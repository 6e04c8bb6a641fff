"""The structured, anisotropic mesh of a thin gap, and its join to the isotropic mesh.

Under a body close to the wall the flow is lubrication-like: across the gap
the velocity is nearly parabolic (which P2 represents exactly), along it the
solution varies on the scale max(x, x_h), x_h = psi^-1(h) being the
lubrication radius. Isotropic cells of size c g(x) over-resolve x by
sqrt(R/h) and their number grows like h^(-alpha/(1+alpha)); this block
instead maps a lattice of the rectangle [0, X] x [0, 1] by (x, eta) ->
(x, eta g(x)):

    columns   x_0 = 0, x_(i+1) = x_i + c_x max(x_i, x_h), up to X   (c_x = COLUMNS c)
              (a dimpled profile, lowest at x_m: max(|x_i - x_m|, x_h), the body's
              ``column_scale``)
    layers    eta uniform, max(2, ceil(1/c)) layers

so the number of cells grows only like log(X/x_h). The P2 nodes are images of
the lattice's P2 nodes, so the top edges lie exactly on the body (z = g(x)).
Measured for the sphere (N = 2, 3; h/R = 1e-2 ... 1e-6, c = 0.5, three
levels): about 4e4 unknowns at every gap, Richardson values within 1e-7 of
the exact drags; c_x = 0.3 c was pre-asymptotic (errors of 1e-4 changing
sign), and so was 0.06 c at h/R <= 1e-5 when c = 1 (the first level overshot);
0.05 and below converged at order 4 from level 0.

The block ends at X, where the lower surface has risen by RISE times the
body scale or its slope reaches SLOPE. It is used where it is cheaper than
isotropic cells (estimated from int dx/g; for the sphere below h/R ~ 5e-5,
earlier for flatter bodies, whose isotropic cost grows like h^(-alpha/(1+alpha))).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..geometry import Body
from .types import RawMesh

RISE = 0.1  # the block ends where the lower surface has risen by RISE * body scale ...
SLOPE = 0.5  # ... or where its slope reaches SLOPE, whichever comes first
THIN = 5.0  # a gap block is only considered when psi(X) >= THIN * h ...
ISO_CELLS = 2.3  # ... and when the isotropic mesh would have ISO_CELLS int dx/g / c^2 triangles
CROSSOVER = 2.0  # in the gap, more than CROSSOVER times the block's (measured break-even:
#                  the sphere between h/R = 1e-4 and 1e-5, where the two meshes' unknowns cross)
COLUMNS = 0.06  # column spacing c_x = COLUMNS * min(c, 0.5), relative to max(x, x_h)
MIN_LAYERS = 2  # layers across the gap at level 0


@dataclass(frozen=True)
class GapBlock:
    """Where the block ends, its columns and its number of layers (level 0)."""

    x_end: float
    columns: np.ndarray
    layers: int


def last_true(predicate, lo: float, hi: float) -> float:
    """The largest x in [lo, hi] with predicate(x) true, for a predicate true then false."""
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if predicate(mid) else (lo, mid)
    return lo


def plan_gap_block(body: Body, h: float, c: float) -> GapBlock | None:
    """The gap block for a body at height h and level-0 size c, or None if the gap is wide."""
    def inside(x: float) -> bool:
        return (float(body.profile(x)) <= RISE * body.scale
                and float(body.slope(x)) <= SLOPE)

    x_0 = body.lowest_x  # the lowest point: 0 (the axis) but for a dimple, whose inner part
    if x_0 > 0.0:  # [0, x_0] the block must span too (its columns start on the axis)
        inner = np.linspace(0.0, x_0, 101)
        if (np.any(body.profile(inner) > RISE * body.scale)
                or np.any(np.abs(body.slope(inner)) > SLOPE)):
            return None
    x_end = last_true(inside, x_0, body.lower_extent)
    if float(body.profile(x_end)) < THIN * h:
        return None
    x_h = last_true(lambda x: float(body.profile(x)) <= h, x_0, x_end) - x_0
    block = _columns(body, h, x_end, x_h, c)
    # The block pays off where isotropic cells would be many: about ISO_CELLS int dx/g / c^2
    # triangles in the gap against 2 layers (columns - 1) for the block (both at level 0).
    if ISO_CELLS * _inverse_gap_integral(body, h, x_end, x_h) / c**2 < CROSSOVER * (
            2 * block.layers * (len(block.columns) - 1)):
        return None
    return block


def _inverse_gap_integral(body: Body, h: float, x_end: float, x_h: float) -> float:
    """int_0^X dx / g(x) by the trapezoid rule on a grid graded like the block's columns."""
    x_0 = body.lowest_x
    x = np.concatenate([np.linspace(0.0, x_h, 50), np.geomspace(x_h, x_end - x_0, 200)[1:]])
    if x_0 > 0.0:  # a dimple: graded about its lowest point, both ways
        x = np.unique(np.clip(np.concatenate([x_0 - x, x_0 + x, np.linspace(0.0, x_end, 50)]),
                              0.0, x_end))
    return float(np.trapezoid(1.0 / (h + body.profile(x)), x))


def _columns(body: Body, h: float, x_end: float, x_h: float, c: float) -> GapBlock:
    spacing = COLUMNS * min(c, 0.5)
    # where the lower surface changes from one outline piece to the next: a column there, so
    # that no edge straddles two pieces (its midpoint rule would put it off the surface)
    joints = sorted(x for x in body.lower_joints if 0 < x < x_end)
    columns = [0.0]
    for stop in [*joints, x_end]:
        while True:
            step = spacing * float(body.column_scale(columns[-1], x_h, h))
            if columns[-1] + 1.5 * step >= stop:
                break
            columns.append(columns[-1] + step)
        columns.append(stop)
    return GapBlock(x_end, np.array(columns), max(MIN_LAYERS, math.ceil(1.0 / c)))


def block_mesh(body: Body, h: float, block: GapBlock, symmetry_name: str) -> RawMesh:
    """The block's P2 mesh; its right side x = X is the boundary group ``interface``."""
    x = np.empty(2 * len(block.columns) - 1)  # lattice of vertices and midpoints
    x[0::2] = block.columns
    x[1::2] = 0.5 * (block.columns[:-1] + block.columns[1:])
    eta = np.linspace(0.0, 1.0, 2 * block.layers + 1)
    gap = h + np.asarray(body.profile(x))
    points = np.vstack([np.repeat(x, eta.size), (eta[None, :] * gap[:, None]).ravel()])
    node = np.arange(points.shape[1]).reshape(x.size, eta.size)
    triangles = lattice_triangles(node)
    edges = lattice_edges
    top = edges(node[:, -1])
    middle_x = points[0, top[2]]
    pieces = body.placed(h)
    return RawMesh(
        points=points, triangles=triangles,
        lines={"wall": edges(node[:, 0]), "body": top, symmetry_name: edges(node[0, :]),
               "interface": edges(node[-1, :])},
        curves={"body": (pieces, body.piece_index(middle_x))},
    )


def lattice_triangles(node: np.ndarray) -> np.ndarray:
    """(6, nt) P2 triangles of a (2a+1, 2b+1) lattice of node numbers: two per cell."""
    i, j = np.meshgrid(np.arange(0, node.shape[0] - 1, 2), np.arange(0, node.shape[1] - 1, 2),
                       indexing="ij")
    i, j = i.ravel(), j.ravel()
    corner = [node[i, j], node[i + 2, j], node[i + 2, j + 2], node[i, j + 2]]
    diagonal = node[i + 1, j + 1]
    lower = [corner[0], corner[1], corner[2], node[i + 1, j], node[i + 2, j + 1], diagonal]
    upper = [corner[0], corner[2], corner[3], diagonal, node[i + 1, j + 2], node[i, j + 1]]
    return np.hstack([np.vstack(lower), np.vstack(upper)])


def lattice_edges(side: np.ndarray) -> np.ndarray:
    """A lattice line of 2n+1 node numbers as (3, n) P2 boundary edges (ends, midpoint)."""
    return np.vstack([side[0:-1:2], side[2::2], side[1::2]])


def join(outer: RawMesh, block: RawMesh) -> RawMesh:
    """Glue two meshes along their ``interface`` groups (which disappear)."""
    shared_outer = _interface_nodes(outer)
    shared_block = _interface_nodes(block)
    if len(shared_outer) != len(shared_block):
        raise SolverError("the gap block and the gmsh mesh disagree on the interface nodes")
    scale = max(float(np.abs(outer.points).max()), 1.0)
    mismatch = np.abs(outer.points[:, shared_outer] - block.points[:, shared_block]).max()
    if mismatch > 1e-12 * scale:
        raise SolverError(f"the gap block's interface is off by {mismatch:.1e}")
    n_outer, n_block = outer.points.shape[1], block.points.shape[1]
    own = np.setdiff1d(np.arange(n_block), shared_block)
    number = np.empty(n_block, dtype=np.int64)
    number[shared_block] = shared_outer
    number[own] = n_outer + np.arange(own.size)
    lines = {}
    for name in (set(outer.lines) | set(block.lines)) - {"interface"}:
        parts = [outer.lines.get(name, np.empty((3, 0), int)),
                 number[block.lines.get(name, np.empty((3, 0), int))]]
        lines[name] = np.hstack(parts)
    curves = {}
    for name in set(outer.curves) | set(block.curves):
        pieces_a, owner_a = outer.curves.get(name, ((), np.empty(0, int)))
        pieces_b, owner_b = block.curves.get(name, ((), np.empty(0, int)))
        curves[name] = (pieces_a + pieces_b, np.concatenate([owner_a, owner_b + len(pieces_a)]))
    return RawMesh(
        points=np.hstack([outer.points, block.points[:, own]]),
        triangles=np.hstack([outer.triangles, number[block.triangles]]),
        lines=lines, curves=curves,
    )


def _interface_nodes(mesh: RawMesh) -> np.ndarray:
    """Nodes of the interface group, bottom to top."""
    nodes = np.unique(mesh.lines["interface"])
    return nodes[np.argsort(mesh.points[1, nodes])]

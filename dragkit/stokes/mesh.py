"""Turn a :class:`~dragkit.meshing.RawMesh` into a scikit-fem ``MeshTri2`` with named boundaries.

The boundary names come straight from gmsh's physical groups (read through
the gmsh API, never through a .msh file and meshio, where second-order
meshes can lose their tags: scikit-fem issues 1179 and 1203). Each tagged
boundary edge is matched to the scikit-fem facet with the same two
vertices; an edge that matches no boundary facet is an error.
"""

from __future__ import annotations

import numpy as np
from skfem import MeshTri2
from skfem.quadrature import get_quadrature

from ..errors import SolverError
from ..meshing import RawMesh


def to_skfem(raw: RawMesh) -> MeshTri2:
    """Build the curved P2 mesh and attach the physical groups as ``mesh.boundaries``."""
    mesh = MeshTri2(raw.points, raw.triangles)
    _check_jacobians(mesh)
    # MeshTri2 renumbers the vertices (those in t[:3]) in increasing order of their old index.
    old_vertices = np.unique(raw.triangles[:3])
    n = mesh.nvertices
    facet_keys = _edge_keys(mesh.facets, n)
    order = np.argsort(facet_keys)
    sorted_keys = facet_keys[order]
    boundary = np.zeros(mesh.facets.shape[1], dtype=bool)
    boundary[mesh.boundary_facets()] = True
    named = {}
    for name, lines in raw.lines.items():
        ends = np.searchsorted(old_vertices, lines[:2])
        keys = _edge_keys(ends, n)
        pos = np.searchsorted(sorted_keys, keys)
        pos = np.minimum(pos, len(sorted_keys) - 1)
        facets = order[pos]
        if not (np.all(sorted_keys[pos] == keys) and np.all(boundary[facets])):
            raise SolverError(f"boundary group {name!r} does not match the mesh's boundary facets")
        named[name] = np.sort(facets)
    tagged = np.concatenate(list(named.values()))
    if len(np.unique(tagged)) != len(tagged) or len(tagged) != boundary.sum():
        raise SolverError("the named boundaries must cover every boundary facet exactly once")
    return mesh.with_boundaries(named)


def _check_jacobians(mesh: MeshTri2) -> None:
    """Every curved cell must map one-to-one: det J > 0 at the points of a rich quadrature."""
    points, _ = get_quadrature(mesh.refdom, 6)
    det = mesh._mapping().detDF(points)
    ratio = det.min(axis=1) / det.max(axis=1)
    bad = np.flatnonzero(ratio <= 0.0)
    if bad.size:
        where = mesh.doflocs[:, mesh.t[:3, bad[0]]].mean(axis=1)
        raise SolverError(
            f"{bad.size} curved cells are inverted (first near x={where[0]:.3g}, "
            f"z={where[1]:.3g}); the body outline is too coarsely resolved there"
        )


def _edge_keys(ends: np.ndarray, n: int) -> np.ndarray:
    lo, hi = np.minimum(ends[0], ends[1]), np.maximum(ends[0], ends[1])
    return lo.astype(np.int64) * n + hi

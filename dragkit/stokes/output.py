"""Write meshes and Stokes solutions for inspection (meshio; imported only when asked for).

Files (written atomically): ``.vtu`` (VTK XML; ParaView reads the curved cells),
or ``.msh`` for meshes (Gmsh MSH 2.2 with named
physical groups). Cells are 6-node curved triangles; boundary edges are
3-node lines carrying the physical group as an integer (``gmsh:physical``):
wall = 1, body = 2, axis (N = 3) or symmetry (N = 2) = 3, outer = 4, fluid = 10.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from skfem import MeshTri2

from ..errors import InputError
from ..fileio import atomic_path

BOUNDARY_IDS = {"wall": 1, "body": 2, "axis": 3, "symmetry": 3, "outer": 4}
FLUID_ID = 10
# XDMF is not offered: meshio's XDMF writer needs h5py even for inline data.
SUFFIXES = {"mesh": (".msh", ".vtu"), "solution": (".vtu",)}


def check_suffix(path: str | os.PathLike | None, kind: str) -> None:
    """Refuse an output file name whose suffix cannot hold a ``kind`` ("mesh" or "solution")."""
    if path is not None and Path(path).suffix.lower() not in SUFFIXES[kind]:
        raise InputError(
            f"cannot write the {kind} to {path}: the file name must end in "
            f"{' or '.join(SUFFIXES[kind])}."
        )


def _meshio_mesh(mesh: MeshTri2, point_data: dict | None = None):
    import meshio

    points = np.vstack([mesh.doflocs, np.zeros(mesh.doflocs.shape[1])]).T
    cells = [("triangle6", mesh.dofs.element_dofs.T.copy())]
    physical = [np.full(mesh.nelements, FLUID_ID)]
    for name, facets in (mesh.boundaries or {}).items():
        # P2 node numbering: vertices first, then one node per facet (nvertices + facet)
        nodes = np.vstack([mesh.facets[:, facets], mesh.nvertices + facets]).T
        cells.append(("line3", nodes))
        physical.append(np.full(len(facets), BOUNDARY_IDS.get(name, 0)))
    field_data = {name: np.array([BOUNDARY_IDS[name], 1]) for name in (mesh.boundaries or {})}
    field_data["fluid"] = np.array([FLUID_ID, 2])
    return meshio.Mesh(
        points, cells, point_data=point_data or {},
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": physical},
        field_data=field_data,
    )


def _write(data, path: str | os.PathLike) -> None:
    path = Path(path)
    suffix = path.suffix.lower()
    with atomic_path(path) as tmp:
        data.write(tmp, file_format="gmsh22" if suffix == ".msh" else None)


def write_mesh(mesh: MeshTri2, path: str | os.PathLike) -> None:
    """Write the curved mesh with its named boundaries (.msh or .vtu)."""
    check_suffix(path, "mesh")
    _write(_meshio_mesh(mesh), path)


def write_solution(solution, path: str | os.PathLike) -> None:
    """Write velocity (s_x, s_z, 0) and pressure on the P2 nodes (.vtu).

    The P1 pressure is evaluated at the edge midpoints as the mean of the two
    vertex values (exact for P1).
    """
    check_suffix(path, "solution")
    mesh = solution.mesh
    n = mesh.doflocs.shape[1]
    velocity = np.vstack([solution.velocity, np.zeros(n)]).T
    pressure = np.empty(n)
    pressure[: mesh.nvertices] = solution.pressure
    pressure[mesh.nvertices :] = solution.pressure[mesh.facets].mean(axis=0)
    _write(_meshio_mesh(mesh, {"velocity": velocity, "pressure": pressure}), path)

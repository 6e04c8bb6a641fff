"""The quasi-static Stokes blocks on an interface-conforming fluid mesh (paper §2.1).

For a fluid mesh from :func:`dragkit.meshing.interface.fluid_mesh` this assembles, with
the drag solver's forms (:mod:`dragkit.stokes.forms`; Taylor-Hood P2/P1, meridian
integrals with weight r and the hoop term for N = 3), the unit-viscosity blocks

    A  (2n x 2n)   a(v, w) = 2 int D v : D w        (v = [v_x; v_z] on the P2 nodes)
    B  (m x 2n)    b(v, q) = -int div v q

and sorts the velocity unknowns into the interface (prescribed by the solid), the fixed
zeros (no slip on wall and container, v_x = 0 on the axis) and the free interior ones.
The fluid's residual for viscosity mu is R(v, p) = mu A v + B^T p; its rows on the
interface are the force the fluid needs from the solid, so the solid feels -R there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from skfem import MeshTri2

from ...meshing.interface import InterfaceMesh
from ...stokes import to_skfem
from ...stokes.assembly import StokesPattern, assemble_stokes
from ...stokes.solve import SYMMETRY_NAMES, boundary_nodes, pressure_pin


@dataclass
class FluidBlocks:
    """The assembled Stokes blocks and the classification of the fluid's unknowns."""

    mesh: MeshTri2
    dim: int
    A: sp.csr_matrix  # (2n, 2n) unit-viscosity velocity block
    B: sp.csr_matrix  # (m, 2n) divergence block
    interface: np.ndarray  # (2, 2k+1) velocity unknowns (x, z) of the interface nodes
    free: np.ndarray  # free (interior) velocity unknowns
    pressures: np.ndarray  # pressure unknowns kept (all, or all but the pinned one)
    imesh: InterfaceMesh | None = field(default=None, repr=False)  # the mesh it came from
    pattern: StokesPattern | None = field(default=None, repr=False)  # K's CSR structure
    _mass: sp.csr_matrix | None = field(default=None, repr=False)

    def mass(self) -> sp.csr_matrix:
        """M (2n x 2n): int v . w (weight r for N = 3), for the unsteady term (built once)."""
        if self._mass is None:
            from skfem import Basis, BilinearForm, ElementTriP2

            from ...stokes.assembly import INTORDER

            @BilinearForm
            def mass(u, v, w):
                return u * v * (w.x[0] if self.dim == 3 else 1.0)

            M = mass.assemble(Basis(self.mesh, ElementTriP2(), intorder=INTORDER))
            self._mass = sp.block_diag([M, M], format="csr")
        return self._mass

    @property
    def n_nodes(self) -> int:
        return self.A.shape[0] // 2

    @property
    def unknowns(self) -> int:
        return self.free.size + self.pressures.size


def assemble_fluid(imesh: InterfaceMesh, dim: int, *, pin_pressure: bool,
                   pattern: StokesPattern | None = None) -> FluidBlocks:
    """Assemble the blocks on ``imesh`` (N = ``dim``); ``pattern``: an earlier mesh's CSR
    structure, reused if ``imesh`` has the same cells (a moved mesh).

    ``pin_pressure``: drop one pressure (at the outer vertex nearest 45 degrees, as the
    drag solver does). Needed when the solid is incompressible: its own volume constraint
    and the fluid's total flux through the closed container are then the same condition,
    and one of the two constant pressures must go. The pinned pressure is zero, so it does
    no work and the energy identity is unaffected.
    """
    mesh = to_skfem(imesh.raw)
    stokes = assemble_stokes(mesh, dim, pattern)  # the drag solver's vectorised assembly
    n = stokes.n
    A = stokes.K[: 2 * n, : 2 * n].tocsr()
    B = stokes.K[2 * n :, : 2 * n].tocsr()
    nodes = node_dofs(imesh, mesh)
    interface = np.vstack([nodes, n + nodes])
    symmetry = [s for s in SYMMETRY_NAMES if s in mesh.boundaries]
    no_slip = boundary_nodes(mesh, ["wall", "outer"])
    axis = boundary_nodes(mesh, symmetry)
    fixed = np.unique(np.concatenate([no_slip, n + no_slip, axis, interface.ravel()]))
    free = np.setdiff1d(np.arange(2 * n), fixed)
    pressures = np.arange(stokes.m)
    if pin_pressure:
        pressures = np.delete(pressures, pressure_pin(mesh))
    return FluidBlocks(mesh=mesh, dim=dim, A=A, B=B, interface=interface, free=free,
                       pressures=pressures, imesh=imesh, pattern=stokes.pattern)


def node_dofs(imesh: InterfaceMesh, mesh: MeshTri2) -> np.ndarray:
    """The P2 dofs of scikit-fem's ``mesh`` at the raw mesh's interface nodes.

    MeshTri2 numbers the vertices in increasing order of their raw index, and the edge
    midpoints as nvertices + facet; the midpoints are found through their edge's ends.
    """
    raw = imesh.raw
    old_vertices = np.unique(raw.triangles[:3])
    chain = imesh.interface_nodes
    vertices = np.searchsorted(old_vertices, chain[0::2])
    ends = np.sort(np.vstack([vertices[:-1], vertices[1:]]), axis=0)
    facets = np.sort(mesh.facets, axis=0)
    n = mesh.nvertices
    keys = facets[0].astype(np.int64) * n + facets[1]
    order = np.argsort(keys)
    position = order[np.searchsorted(keys[order], ends[0].astype(np.int64) * n + ends[1])]
    dofs = np.empty(chain.size, dtype=np.int64)
    dofs[0::2] = vertices
    dofs[1::2] = n + position
    return dofs


def nodal_pressure(mesh: MeshTri2, pressure: np.ndarray) -> np.ndarray:
    """The P1 pressure at every P2 node (midpoints: the mean of the edge's two vertices)."""
    values = np.empty(mesh.doflocs.shape[1])
    values[: mesh.nvertices] = pressure
    values[mesh.nvertices:] = pressure[mesh.facets].mean(axis=0)
    return values

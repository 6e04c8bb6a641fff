"""Assemble and solve the Stokes problem for s_h on one mesh; evaluate D and D_check.

Taylor-Hood P2/P1 on curved (isoparametric P2) triangles. Boundary conditions
(paper Lemma 2.1): s = e_N on the body, s = 0 on the wall and on the outer
boundary, s_x = 0 on x = 0 (axis of rotation for N = 3, symmetry line for
N = 2, with zero tangential traction). The pressure is fixed to 0 at one
outer-boundary vertex; the compatibility of the data is then checked on the
dropped divergence row.

    D       = 2 int_F |D s_h|^2           (the dissipation; the drag force for mu = 1)
    D_check = int_dB (2 D s_h - pi I) n . e_N   (the traction, n into the body)

For N = 3 the integrals carry the weight 2 pi r; for N = 2 the half domain
counts twice, so D is per unit length of the full cylinder.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from skfem import Basis, CellBasis, ElementTriP1, ElementTriP2, MeshTri2
from skfem.utils import condense

from ..errors import SolverError
from .forms import divergence_blocks, pressure_mass, velocity_blocks
from .linear import SaddleSystem, solve_saddle

INTORDER = 4  # exact for the divergence rows on P2-curved cells (degree 3); see tests
COMPATIBILITY_TOL = 1e-10  # |dropped divergence row| relative to the domain's flux scale
SYMMETRY_NAMES = ("axis", "symmetry")


@dataclass
class StokesSolution:
    """s_h and pi_h on one mesh, with the two drag values and the cost."""

    mesh: MeshTri2
    dim: int
    velocity: np.ndarray  # (2, n) P2 coefficients of (s_x, s_z)
    pressure: np.ndarray  # (m,) P1 coefficients of pi_h
    D: float
    D_check: float
    unknowns: int
    seconds: dict[str, float] = field(default_factory=dict)


def geometry_factor(dim: int) -> float:
    """Meridian integrals times this give full-body values: 2 pi (N = 3) or 2 halves (N = 2)."""
    return 2.0 * math.pi if dim == 3 else 2.0


def solve_stokes(mesh: MeshTri2, dim: int, solver: str = "auto") -> StokesSolution:
    """Solve for s_h on ``mesh`` (named boundaries wall, body, outer, axis|symmetry)."""
    t0 = time.perf_counter()
    basis = Basis(mesh, ElementTriP2(), intorder=INTORDER)
    pbasis = basis.with_element(ElementTriP1())
    a = {name: form.assemble(basis) for name, form in velocity_blocks(dim).items()}
    b = {name: form.assemble(basis, pbasis) for name, form in divergence_blocks(dim).items()}
    K = sp.bmat([[a["a11"], a["a12"], b["b1"].T],
                 [a["a12"].T, a["a22"], b["b2"].T],
                 [b["b1"], b["b2"], None]], format="csr")
    n, m = basis.N, pbasis.N
    x, fixed, pin = _dirichlet_data(mesh, basis, n)
    Kc, bc, _, free = condense(K, np.zeros(K.shape[0]), x=x, D=fixed)
    free_p = free[free >= 2 * n] - 2 * n

    def mass():  # only the iterative solver needs it
        return pressure_mass(dim).assemble(pbasis)[free_p][:, free_p].tocsr()

    system = SaddleSystem(K=Kc.tocsr(), b=bc, n_velocity=int(np.count_nonzero(free < 2 * n)),
                          pressure_mass=mass)
    t1 = time.perf_counter()
    x[free] = solve_saddle(system, solver)
    t2 = time.perf_counter()
    velocity = x[: 2 * n].reshape(2, n)
    ux, uz = velocity
    _check_compatibility(b["b1"], b["b2"], ux, uz, pin)
    factor = geometry_factor(dim)
    D = factor * float(ux @ (a["a11"] @ ux + 2.0 * (a["a12"] @ uz)) + uz @ (a["a22"] @ uz))
    pressure = x[2 * n :]
    D_check = factor * _traction(mesh, dim, velocity, pressure)
    t3 = time.perf_counter()
    return StokesSolution(
        mesh=mesh, dim=dim, velocity=velocity, pressure=pressure, D=D, D_check=D_check,
        unknowns=2 * n + m,
        seconds={"assembly": t1 - t0 + (t3 - t2), "solve": t2 - t1},
    )


def _dirichlet_data(mesh: MeshTri2, basis, n: int):
    """Lifting vector x, fixed unknowns, and the pinned pressure vertex."""
    names = set(mesh.boundaries)
    symmetry = [s for s in SYMMETRY_NAMES if s in names]
    missing = {"wall", "body", "outer"} - names
    if missing or len(symmetry) != 1:
        raise SolverError(f"the mesh lacks the boundaries {sorted(missing) or symmetry}")
    no_slip = basis.get_dofs(["wall", "outer", "body"]).all()
    body = basis.get_dofs("body").all()
    axis = basis.get_dofs(symmetry).all()
    pin = _pressure_pin(mesh)
    x = np.zeros(2 * n + mesh.nvertices)
    x[n + body] = 1.0  # s = e_N on the body
    fixed = np.unique(np.concatenate([no_slip, axis, n + no_slip, [2 * n + pin]]))
    return x, fixed, pin


def _pressure_pin(mesh: MeshTri2) -> int:
    """The outer-boundary vertex closest to the 45-degree direction.

    Not a corner and not near the body: pinning the pressure at a vertex whose
    cells have almost all velocity unknowns fixed (the wall-axis corner under
    the gap) leaves the constant pressure mode in the system; measured, that
    cost 5e-4 in D at h/R = 1e-4.
    """
    facets = mesh.boundaries["outer"]
    vertices = np.unique(mesh.facets[:, facets])
    x, z = mesh.doflocs[:, vertices]
    return int(vertices[np.argmin(np.abs(np.arctan2(z, x) - math.pi / 4))])


def _check_compatibility(b1, b2, ux: np.ndarray, uz: np.ndarray, pin: int) -> None:
    """The dropped divergence row must vanish: the body neither gains nor loses fluid."""
    # relative to the flux scale of the whole domain, sum_i sum_j |B_ij u_j|: an iterative
    # solve leaves small residuals in every row, and all of them add up in the pinned one
    scale = float(np.sum(abs(b1) @ np.abs(ux) + abs(b2) @ np.abs(uz))) or 1.0
    defect = abs(float((b1.getrow(pin) @ ux + b2.getrow(pin) @ uz)[0])) / scale
    if defect > COMPATIBILITY_TOL:
        raise SolverError(f"the discrete flux balance fails by {defect:.1e} (relative)")


# The body facets' quadrature, placed directly on the reference edges of the adjacent cells:
# scikit-fem's FacetBasis inverts the curved cell map by a Newton iteration with an absolute
# tolerance of 1e-12, which rounding cannot reach for the 1e-6-sized cells of tiny gaps.
_EDGE_GAUSS = 6  # Gauss-Legendre points per edge (exact to degree 11)
_EDGE_START = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])  # reference edges (0,1), (1,2), (0,2)
_EDGE_DIRECTION = np.array([[1.0, -1.0, 0.0], [0.0, 1.0, 1.0]])
_EDGE_NORMAL = np.array([[0.0, 1.0, -1.0], [-1.0, 1.0, 0.0]])  # outward, unnormalised


def _traction(mesh: MeshTri2, dim: int, velocity: np.ndarray, pressure: np.ndarray) -> float:
    """int over the body of ((2 D s - pi I) n)_z (n out of the fluid), meridian plane."""
    facets = mesh.boundaries["body"]
    cells = mesh.f2t[0, facets]
    local_edge = np.argmax(mesh.t2f[:, cells] == facets, axis=0)
    points, weights = np.polynomial.legendre.leggauss(_EDGE_GAUSS)
    points, weights = 0.5 * (points + 1.0), 0.5 * weights
    total = 0.0
    for edge in range(3):
        chosen = cells[local_edge == edge]
        if chosen.size == 0:
            continue
        X = _EDGE_START[:, [edge]] + _EDGE_DIRECTION[:, [edge]] * points
        basis = CellBasis(mesh, ElementTriP2(), quadrature=(X, weights), elements=chosen)
        ux, uz = basis.interpolate(velocity[0]), basis.interpolate(velocity[1])
        p = basis.with_element(ElementTriP1()).interpolate(pressure)
        # n ~ J^-T n_ref (normalised); the arc length element is |J t_ref| ds
        inverse = basis.mapping.invDF(X, tind=chosen)
        normal = np.einsum("jikl,j->ikl", inverse, _EDGE_NORMAL[:, edge])
        normal /= np.linalg.norm(normal, axis=0)
        tangent = np.einsum("ijkl,j->ikl", basis.mapping.DF(X, tind=chosen),
                            _EDGE_DIRECTION[:, edge])
        length = np.linalg.norm(tangent, axis=0)
        shear = ux.grad[1] + uz.grad[0]  # 2 D_xz
        traction = shear * normal[0] + (2.0 * uz.grad[1] - p) * normal[1]
        weight = basis.mapping.F(X, tind=chosen)[0] if dim == 3 else 1.0
        total += float(np.sum(traction * weight * length * weights))
    return total

"""A second drag solver: boundary integrals with the wall's Green's function (numpy, scipy).

For a rigid body translating normal to a plane no-slip wall, the velocity on
the body is the single layer of the force density f with Blake's wall
Green's function, so the unknowns live on the meridian curve alone and the
half-space needs no mesh. D = int f_z dS, the drag for mu = 1 at unit speed,
the same D = 2 int |D s_h|^2 as the FEM's dissipation (paper Lemma 2.2).

Pipeline (one module per stage):

    curve       the body's outline pieces in their parameters; the grading foci
    panels      graded Gauss-Legendre panels (density scales the whole mesh)
    kernels     Blake's image system: point (N = 2) and ring (N = 3, elliptic K, E)
    quadrature  adaptive product rules for self and near panels
    operator    the collocation matrix
    solve       the null vector (constraint or deflation), equilibration, LU, D
    ladder      the error estimate from the density ladder
    drag        the rtol-driven driver (DragResult fields)

Never imports gmsh, scikit-fem or the FEM stack (import-linter contract).
"""

from .drag import bem_drag_record
from .solve import BemSolution, solve_density

__all__ = ["BemSolution", "bem_drag_record", "solve_density"]

"""The finite-element layer: scikit-fem meshes, weak forms, linear solvers, the Stokes solve."""

from .linear import SOLVERS, pardiso_available
from .mesh import to_skfem
from .solve import StokesSolution, solve_stokes

__all__ = ["SOLVERS", "StokesSolution", "pardiso_available", "solve_stokes", "to_skfem"]

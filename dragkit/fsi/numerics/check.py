"""A check that can fail: the fluid's dissipation rate on the run's mesh against a finer one.

The energy identity of the scheme is algebraic (the dissipation is mu v^T A v of the very
velocity the step solved for), so it cannot reveal a discretisation error. This check can:
at a given state, the fluid is solved with the solid's interface velocity as its boundary
data on two meshes of the same interface, one of the run's size factor c (about 1/c cells
across the local gap) and one FINER times that, and their dissipation rates are compared.
Their relative difference estimates the fluid's discretisation error of the force that
decides the rebound, at that state; it shrinks with the mesh, and a gap the fluid mesh does
not resolve shows as a large one.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...meshing.interface import fluid_mesh
from ...stokes.solve import geometry_factor
from .fluid import FluidBlocks, assemble_fluid

__all__ = ["FINER", "dissipation_check", "dissipation_rate"]

FINER = 0.5  # the finer mesh's size factor, relative to the run's: twice the cells per gap


def dissipation_rate(fluid: FluidBlocks, interface_velocity: np.ndarray, mu: float) -> float:
    """mu v^T A v (meridian) of the Stokes flow on ``fluid`` with the interface velocity
    (2, 2k+1) as its boundary data, no slip on the walls, symmetry on the axis; ``fluid``
    assembled with one pressure pinned (the constant of a closed container)."""
    n_dofs = fluid.A.shape[0]
    v = np.zeros(n_dofs)
    v[fluid.interface.ravel()] = np.asarray(interface_velocity, dtype=float).ravel()
    free = fluid.free
    fixed = np.setdiff1d(np.arange(n_dofs), free)
    A, B = fluid.A, fluid.B[fluid.pressures]
    K = sp.bmat([[A[free][:, free], B[:, free].T], [B[:, free], None]], format="csc")
    rhs = -np.concatenate([A[free][:, fixed] @ v[fixed], B[:, fixed] @ v[fixed]])
    solution = spla.spsolve(K, rhs)
    v[free] = solution[: free.size]
    return float(mu * v @ (A @ v))


def dissipation_check(stepper, y: np.ndarray, v: np.ndarray) -> dict:
    """The check at the solid's state (y, v) of ``stepper`` (:class:`.stepper.CoupledStepper`):
    full-body rates on the run's mesh and on the FINER one, their relative difference."""
    start = time.perf_counter()
    points = stepper.interface(y)
    velocity = np.asarray(v)[stepper.iface]
    factor = geometry_factor(stepper.solid.dim)
    rates, unknowns = [], []
    for c in (stepper.sizing.c, FINER * stepper.sizing.c):
        sizing = dataclasses.replace(stepper.sizing, c=c)
        imesh = fluid_mesh(points, stepper.container, stepper.symmetry, sizing=sizing,
                           scale=stepper.radius)
        fluid = assemble_fluid(imesh, stepper.solid.dim, pin_pressure=True)
        rates.append(factor * dissipation_rate(fluid, velocity, stepper.mu))
        unknowns.append(int(fluid.unknowns))
    coarse, fine = rates
    return {"rate": coarse, "rate_finer": fine,
            "relative_difference": abs(coarse - fine) / abs(fine) if fine else None,
            "size_factors": [stepper.sizing.c, FINER * stepper.sizing.c],
            "unknowns": unknowns, "seconds": time.perf_counter() - start}

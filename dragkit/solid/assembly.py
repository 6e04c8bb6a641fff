"""Vectorised assembly on a fixed sparsity pattern (the fast path of :class:`.Solid`).

Per cell e and quadrature point q, the matrix B[e, q] (5 x 12) maps the cell's twelve
displacement coefficients (u_x at its six P2 nodes, then u_z) to the five stored
components of grad u (see :mod:`.materials`):

    dF11 = d u_x/dX,  dF12 = d u_x/dZ,  dF21 = d u_z/dX,  dF22 = d u_z/dZ,
    dF33 = u_x / X  (N = 3; zero for N = 2).

Cell vectors B^T T and matrices B^T C B are summed over q with the weights dx [X]
(the weight r = X for N = 3, as in :mod:`dragkit.stokes.forms`) and scattered into a
CSR pattern computed once. ``Pattern`` holds the global numbers and the scatter map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, ElementTriP2, MeshTri2

INTORDER = 4  # as the Stokes forms: exact for the divergence rows on P2-curved cells


@dataclass(frozen=True)
class Quadrature:
    """B (nt, nq, 5, 12), weights (nt, nq), P1 values psi (nt, nq, 3), local-to-global maps."""

    B: np.ndarray
    weights: np.ndarray
    psi: np.ndarray
    u_dofs: np.ndarray  # (nt, 12) global displacement numbers: u_x = node, u_z = n + node
    p_dofs: np.ndarray  # (nt, 3) P1 numbers (vertices), before the 2 n offset


def quadrature(mesh: MeshTri2, dim: int) -> tuple[Basis, Quadrature]:
    """The scalar P2 basis and the per-point data of the fast path."""
    basis = Basis(mesh, ElementTriP2(), intorder=INTORDER)
    pbasis = basis.with_element(ElementTriP1())
    nt, nq = basis.dx.shape
    r = np.asarray(basis.global_coordinates())[0]
    weights = basis.dx * (r if dim == 3 else 1.0)
    B = np.zeros((nt, nq, 5, 12))
    for a in range(6):
        field = basis.basis[a][0]
        B[:, :, 0, a] = field.grad[0]
        B[:, :, 1, a] = field.grad[1]
        B[:, :, 2, 6 + a] = field.grad[0]
        B[:, :, 3, 6 + a] = field.grad[1]
        if dim == 3:
            B[:, :, 4, a] = np.asarray(field) / r
    psi = np.stack([np.asarray(pbasis.basis[k][0]) for k in range(3)], axis=-1)
    n = basis.N
    u_dofs = np.hstack([basis.element_dofs.T, n + basis.element_dofs.T])
    return basis, Quadrature(B=B, weights=weights, psi=psi, u_dofs=u_dofs,
                             p_dofs=pbasis.element_dofs.T.copy())


class Pattern:
    """A CSR pattern for cell matrices on the given (nt, m) global numbers, and its scatter."""

    def __init__(self, dofs: np.ndarray, size: int):
        m = dofs.shape[1]
        rows = np.repeat(dofs, m, axis=1).ravel()
        cols = np.tile(dofs, (1, m)).ravel()
        keys = rows.astype(np.int64) * size + cols
        unique, self.scatter = np.unique(keys, return_inverse=True)
        self.indices = (unique % size).astype(np.int32)
        self.indptr = np.searchsorted(unique // size, np.arange(size + 1)).astype(np.int32)
        self.size = size
        self.nnz = len(unique)

    def matrix(self, cells: np.ndarray) -> sp.csr_matrix:
        """Sum the (nt, m, m) cell matrices into the CSR matrix."""
        data = np.bincount(self.scatter, weights=cells.ravel(), minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.size, self.size))


def gradients(q: Quadrature, u: np.ndarray) -> np.ndarray:
    """H = B u (grad u, five components) at every point, as (5, nt, nq)."""
    return np.einsum("eqcj,ej->ceq", q.B, u[q.u_dofs])


def cell_vectors(q: Quadrature, T: np.ndarray) -> np.ndarray:
    """sum_q w B^T T, as (nt, 12); T is (5, nt, nq).

    As one matrix product per cell over the (q, c) pairs: 6x faster than the einsum
    with its three operands (measured, 2e3 cells).
    """
    nt = q.B.shape[0]
    return np.matmul(_weighted(q, T).reshape(nt, 1, -1),
                     q.B.reshape(nt, -1, q.B.shape[-1]))[:, 0, :]


def point_rows(q: Quadrature, T: np.ndarray) -> np.ndarray:
    """w B^T T at every point, as (nt, nq, 12); T is (5, nt, nq)."""
    return np.matmul(_weighted(q, T)[:, :, None, :], q.B)[:, :, 0, :]


def _weighted(q: Quadrature, T: np.ndarray) -> np.ndarray:
    """w T with the components last, as (nt, nq, 5)."""
    return np.moveaxis(T, 0, 2) * q.weights[:, :, None]


def cell_matrices(q: Quadrature, C: np.ndarray) -> np.ndarray:
    """sum_q w B^T C B, as (nt, 12, 12); C is (5, 5, nt, nq)."""
    CB = np.matmul(np.moveaxis(C, (0, 1), (2, 3)), q.B)  # (nt, nq, 5, 12)
    CB *= q.weights[:, :, None, None]
    return np.einsum("eqcj,eqck->ejk", q.B, CB, optimize=True)


def scatter_vector(dofs: np.ndarray, cells: np.ndarray, size: int) -> np.ndarray:
    """Sum (nt, m) cell vectors into a global vector of length ``size``."""
    return np.bincount(dofs.ravel(), weights=cells.ravel(), minlength=size)

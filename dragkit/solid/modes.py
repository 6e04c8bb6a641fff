"""Free vibrations of the linearised solid about its reference configuration.

    [K  B^T] [phi]            [M  0] [phi]
    [B   0 ] [pi ] = omega^2  [0  0] [pi ]

K is the Hessian of the stored energy at u = 0 (for the incompressible law with the
rest multiplier p~ = G, i.e. the Hessian of W - G (J - 1)), B = -int q dJ(I) : grad phi [r]
the linearised constraint (absent for compressible laws), M the consistent mass; the
fixed dofs are removed. Solved by shift-invert Lanczos (scipy ``eigsh``) at a small
negative shift, where the singular M is allowed. Rigid modes (the vertical translation
of the free ball; rotations are excluded by the symmetry line) have omega^2 below
RIGID * G / (rho L^2), L^2 the meridian area, and are dropped.

The Ritz vectors are then purified: one application of a shift-invert operator
(A - sigma M)^-1 M to all of them, and a Rayleigh-Ritz step on that subspace (the
standard remedy for a singular M, Nour-Omid, Parlett, Ericsson & Jensen 1987).
Lanczos converges in the M-norm, which hardly weighs the dofs next to the axis of an
axisymmetric ball (the mass carries the factor r): there the bare vectors of
``eigsh`` were off by 0.4 % of the mode over the first element at the bottom point
(N = 3, ball meshes of 4e-4 and 8e-4 at the axis), which the normalisation u_z = 1
there turned into 0.8 % in the modal mass. The purifying solve is diagonally scaled
(S K S, S = |diag K|^-1/2): unscaled, the values next to the axis, whose rows are small
by the factor r, moved with rounding by up to 5e-4 of the mode (one more purification
step, or a change of the assembly's summation order, moved the slope d log D / d xi of
the calibration's mode table by 1.5 %); scaled, repeated steps agree to 3e-6 there.
One step, at a shift far from the rigid mode. Measured (the paper's ball, N = 3):
m_b = 10.894 -> 10.97999 (4e-4 at the axis) and 10.920 -> 10.98022 (8e-4), against
10.98013 and 10.98056 on the meshes where Lanczos had been right (2e-4; the default,
resolution 1), which purification leaves as they were (to 4e-8).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from ..errors import InputError, SolverError
from .solid import Solid

RIGID = 1e-8  # omega^2 below RIGID * G / (rho L^2) counts as a rigid mode
SHIFT = 1e-3  # shift-invert at -SHIFT * G / (rho L^2)
PURIFY_SHIFT = 1.0  # the purification's shift, -PURIFY_SHIFT * G / (rho L^2): farther from the
#                     rigid mode (omega = 0) than SHIFT, so that its solve loses fewer digits


def modes(solid: Solid, k: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """The lowest k eigenfrequencies omega (rad per unit time) and mass-normalised shapes.

    Returns
    -------
    omega : (k,) ascending.
    shapes : (n_displacement, k) displacement vectors with phi^T M phi = 1 (meridian
        mass; zero on the fixed dofs).
    """
    if not (isinstance(k, int | np.integer) and 1 <= k):
        raise InputError(f"`k` must be a positive integer; got {k!r}.")
    n = solid.n_displacement
    G, rho = solid.material.shear_modulus, solid.rho
    _, A = solid.static_system(np.zeros(solid.n_unknowns))
    # Solved without units: A / G and M / rho, so that no modulus or density (1e-300 or
    # 1e300 Pa alike) under- or overflows the shifts; omega^2 = (G / rho) lambda. The
    # constraint rows carry the factor G: scaled by 1/G they make A symmetric, and with
    # the multiplier in units of G (p = G p') its columns keep their size.
    A = A / G
    if solid.incompressible:
        A = A @ sp.diags(np.r_[np.ones(n), np.full(solid.n_unknowns - n, G)])
    free = solid.free_dofs
    A = A[free][:, free].tocsc()
    M = sp.block_diag([solid.mass / rho, sp.csr_matrix((solid.n_unknowns - n,) * 2)]).tocsr()
    M = M[free][:, free].tocsc()
    unit = 1.0 / float(np.sum(solid.basis.dx))  # 1 / L^2: lambda's scale
    extra = 3
    # a fixed start vector: ARPACK's default is random, and its ~1e-10 scatter in the
    # frequencies made the full model's first step (0.05 of the period) and so every run
    # differ from process to process
    start = np.random.default_rng(0).standard_normal(A.shape[0])
    try:
        values, vectors = sla.eigsh(A, k=k + extra, M=M, sigma=-SHIFT * unit, which="LM",
                                    v0=start)
    except (sla.ArpackError, RuntimeError) as error:  # e.g. no convergence
        raise SolverError(f"the modal analysis of the ball failed ({error})") from None
    values, vectors = _purified(A, M, -PURIFY_SHIFT * unit, vectors)
    elastic = values > RIGID * unit
    if np.count_nonzero(elastic) < k:
        raise SolverError(f"found only {np.count_nonzero(elastic)} elastic modes of {k}")
    shapes = np.zeros((solid.n_unknowns, k))
    shapes[free] = vectors[:, elastic][:, :k]
    shapes = shapes[:n]
    shapes /= np.sqrt(np.einsum("ik,ik->k", shapes, solid.mass @ shapes))
    return np.sqrt(G / rho * values[elastic][:k]), shapes


def _purified(A, M, sigma: float, vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayleigh-Ritz on (A - sigma M)^-1 M V: eigenvalues ascending, M-orthonormal vectors."""
    import scipy.linalg as la

    K = (A - sigma * M).tocsc()
    diagonal = np.abs(K.diagonal())
    d = np.ones_like(diagonal)  # symmetric diagonal scaling: the axis rows carry the factor r
    d[diagonal > 0] = 1.0 / np.sqrt(diagonal[diagonal > 0])  # (pressure rows: zero, kept)
    S = sp.diags(d)
    W = S @ sla.splu((S @ K @ S).tocsc()).solve(S @ np.asarray(M @ vectors))
    reduced_A, reduced_M = W.T @ (A @ W), W.T @ (M @ W)
    values, C = la.eigh(0.5 * (reduced_A + reduced_A.T), 0.5 * (reduced_M + reduced_M.T))
    return values, W @ C


def bottom_mode(solid: Solid, omega: np.ndarray, shapes: np.ndarray, *, threshold: float = 0.1):
    """The lowest mode that moves the ball's bottom point: (index, shape scaled to u_z = +1 there).

    A mode qualifies when the bottom point's u_z is at least ``threshold`` times the
    largest nodal displacement of the shape. The sign makes the bottom move up, towards
    the centre (the flattening of paper §4.2 has the bottom pushed up).
    """
    bottom = solid.node_dofs(solid.geometry.interface_nodes[:1])[1, 0]
    for j in range(shapes.shape[1]):
        largest = np.abs(shapes[:, j]).max()
        if abs(shapes[bottom, j]) >= threshold * largest:
            return j, shapes[:, j] / shapes[bottom, j]
    raise SolverError("none of the computed modes moves the bottom point; ask for more modes")


def modal_mass_and_stiffness(solid: Solid, omega: float, shape: np.ndarray) -> tuple[float, float]:
    """Full-body modal mass m = phi^T M phi and stiffness k = m omega^2 (issue 14).

    ``shape`` is normalised as the caller wants (e.g. u_z = 1 at the bottom point,
    :func:`bottom_mode`); meridian integrals times geometry_factor(N) (2 pi, or 2 halves).
    """
    from ..stokes.solve import geometry_factor

    m = geometry_factor(solid.dim) * float(shape @ (solid.mass @ shape))
    return m, m * omega**2

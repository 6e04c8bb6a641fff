"""The pressure's follower stiffness on the interface: how the fluid's push turns with it.

The geometry iteration of a step (:mod:`.stepper`) solves the coupled system on a fluid mesh
made around a guess g of the midpoint interface, so the fluid's force on the solid depends
on g as well as on the step's own u_(n+1). Near contact that dependence is the film's
pressure p acting on a surface that moves: with p held, the pressure force on the
interface node a,

    G_a(X) = int_Gamma p N_a n_f w ds      (n_f the fluid's outward normal, w = x for N = 3),

turns and stretches with the interface nodes X. Its derivative K_G = dG/dX is what makes
the plain fixed point g -> u(g) unstable: measured at N = 3, mu = 1e-3 near contact (the
entrapped film at the axis, p = 3.8e4 Pa, surface nodes 2e-5 apart; dt = 3.6e-6), the
Jacobian du/dg on the 24 interface nodes nearest the axis had eigenvalues -2.89, -2.35,
-1.76, -1.27, ... by finite differences, and K^(-1) K_G / 2 (K the step's coupled Jacobian)
reproduced that Jacobian to 8.5e-4 relative; at dt = 1.9e-6 the largest was -0.52.
The steps' size had been held down by it (the step rules allowed 20-200 times more).

On the P2 interface edges x(xi) = sum_b X_b N_b(xi), the fluid's normal times the length
element is n_f ds = (-z'(xi), x'(xi)) dxi (the interface runs from the bottom of the axis
to its top, the fluid on its right), and p is linear between the edge's vertices (the P1
fluid pressure). G is a polynomial in X, differentiated exactly with Gauss' rule.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

_POINTS, _WEIGHTS = np.polynomial.legendre.leggauss(4)  # exact to degree 7 (here 6)
_XI = 0.5 * (_POINTS + 1.0)
_W = 0.5 * _WEIGHTS
_N = np.stack([(1 - _XI) * (1 - 2 * _XI), 4 * _XI * (1 - _XI), _XI * (2 * _XI - 1)])
_DN = np.stack([4 * _XI - 3, 4 - 8 * _XI, 4 * _XI - 1])  # d N / d xi


def follower_stiffness(points: np.ndarray, pressure: np.ndarray, dim: int) -> sp.coo_matrix:
    """K_G = dG/dX (2m x 2m, rows and columns [x_0..x_(m-1), z_0..z_(m-1)]) for the chain
    of m = 2k+1 interface nodes ``points`` (2, m) (v0, m0, v1, ...) under the pressure
    ``pressure`` (k+1,) at its vertices, held fixed."""
    m = points.shape[1]
    nodes, p, x, dx, dz = _edges(points, pressure)
    k = nodes.shape[0]
    weight, slope = (x, 1.0) if dim == 3 else (np.ones_like(x), 0.0)  # w and dw/dx
    pw = p * _W  # the quadrature weights times p
    # (k, 3, 3) blocks: d G_x,a / d Z_b, d G_x,a / d X_b, d G_z,a / d X_b
    gx_z = -np.einsum("eq,aq,bq->eab", pw * weight, _N, _DN)
    gx_x = -np.einsum("eq,aq,bq->eab", pw * dz * slope, _N, _N)
    gz_x = np.einsum("eq,aq,bq->eab", pw * weight, _N, _DN) \
        + np.einsum("eq,aq,bq->eab", pw * dx * slope, _N, _N)
    rows = np.broadcast_to(nodes[:, :, None], (k, 3, 3))
    cols = np.broadcast_to(nodes[:, None, :], (k, 3, 3))
    data = np.concatenate([gx_z.ravel(), gx_x.ravel(), gz_x.ravel()])
    r = np.concatenate([rows.ravel(), rows.ravel(), m + rows.ravel()])
    c = np.concatenate([m + cols.ravel(), cols.ravel(), cols.ravel()])
    return sp.coo_matrix((data, (r, c)), shape=(2 * m, 2 * m))


def pressure_force(points: np.ndarray, pressure: np.ndarray, dim: int) -> np.ndarray:
    """G (2m,): the pressure force on the interface nodes, [G_x..., G_z...] (for checks)."""
    m = points.shape[1]
    nodes, p, x, dx, dz = _edges(points, pressure)
    weight = x if dim == 3 else np.ones_like(x)
    G = np.zeros(2 * m)
    np.add.at(G, nodes, np.einsum("eq,aq->ea", -p * dz * weight * _W, _N))
    np.add.at(G, m + nodes, np.einsum("eq,aq->ea", p * dx * weight * _W, _N))
    return G


def _edges(points: np.ndarray, pressure: np.ndarray):
    """Per edge of the chain and Gauss point: its nodes (k, 3) (v, m, v), p, x, x' and z'."""
    k = (points.shape[1] - 1) // 2
    nodes = 2 * np.arange(k)[:, None] + np.arange(3)[None, :]
    X, Z = points[0, nodes], points[1, nodes]  # (k, 3)
    p = np.outer(pressure[:-1], 1 - _XI) + np.outer(pressure[1:], _XI)  # (k, q)
    return nodes, p, X @ _N, X @ _DN, Z @ _DN

"""The discrete single-layer operator of the wall-bounded Stokeslet on the panels.

Unknowns: the force density f = (f_x, f_z) that the body exerts on the fluid, at
the panels' nodes (Nystrom collocation at the same nodes). For a target t,

    N = 3:  u(t) = 1/(8 pi) int M(t; Q) f(Q) x_Q dl_Q          (ring kernel M)
    N = 2:  u(t) = 1/(4 pi) int [G(t; Q) + G(t; Q') diag(-1, 1)] f(Q) dl_Q,

Q' = (-x_Q, z_Q) the mirror image across the plane of symmetry, the integral
over the half curve x >= 0. Far panels use their nodes' Gauss weights; near
and self panels the adaptive product rule of :mod:`dragkit.bem.quadrature`.
"""

from __future__ import annotations

import math

import numpy as np

from .kernels import point_kernel_2d, ring_kernel
from .quadrature import near_pairs, near_rules

__all__ = ["assemble", "source_kernel"]

_CHUNK = 40_000  # quadrature points per batch of the near-field accumulation


def source_kernel(dim: int, xt, zt, xs, zs) -> np.ndarray:
    """The velocity at targets per unit force density and unit arc length at sources (2, 2, n)."""
    if dim == 3:
        return ring_kernel(xt, zt, xs, zs) * (xs / (8.0 * math.pi))
    xt, zt, xs, zs = np.broadcast_arrays(xt, zt, xs, zs)
    shape = xt.shape
    t = np.array([xt.ravel(), zt.ravel()])
    direct = point_kernel_2d(t, np.array([xs.ravel(), zs.ravel()]))
    mirror = point_kernel_2d(t, np.array([-xs.ravel(), zs.ravel()]))
    mirror[:, 0] *= -1.0
    return ((direct + mirror) / (4.0 * math.pi)).reshape(2, 2, *shape)


def assemble(panels, dim: int) -> np.ndarray:
    """The (2 n, 2 n) collocation matrix, rows (target, component), columns (node, component)."""
    nodes = panels.node_data
    x, z, wj = nodes["x"], nodes["z"], nodes["wj"]
    n = len(x)
    with np.errstate(divide="ignore", invalid="ignore"):  # the diagonal: replaced below
        K = source_kernel(dim, x[:, None], z[:, None], x[None, :], z[None, :]) * wj[None, :]
    target, panel = near_pairs(panels, x, z)
    blocks = _near_blocks(panels, dim, x, z, target, panel)
    m = panels.nodes
    columns = panel[:, None] * m + np.arange(m)[None, :]
    K[:, :, target[:, None], columns] = np.moveaxis(blocks, 0, -2).reshape(2, 2, -1, m)
    return K.transpose(2, 0, 3, 1).reshape(2 * n, 2 * n)


def _near_blocks(panels, dim, x, z, target, panel) -> np.ndarray:
    """(pairs, 2, 2, m): the kernel integrated against each node's Lagrange basis."""
    m = panels.nodes
    own = panels.node_data["panel"][target] == panel
    self_sigma = np.where(own, panels.node_data["sigma"][target], np.nan)
    pair, sigma, weight = near_rules(panels, x, z, target, panel, self_sigma)
    order = np.argsort(pair, kind="stable")
    pair, sigma, weight = pair[order], sigma[order], weight[order]
    blocks = np.zeros((len(target), 2, 2, m))
    nodes_sigma = panels.rule[0]
    bary = _barycentric_weights(nodes_sigma)
    for start in range(0, len(pair), _CHUNK):
        p, s, w = (v[start:start + _CHUNK] for v in (pair, sigma, weight))
        xs, zs, dx, dz = panels.evaluate(panel[p], s)
        K = source_kernel(dim, x[target[p]], z[target[p]], xs, zs) * (w * np.hypot(dx, dz))
        L = _lagrange(nodes_sigma, bary, s)  # (points, m)
        contribution = K.transpose(2, 0, 1)[:, :, :, None] * L[:, None, None, :]
        np.add.at(blocks, p, contribution)
    return blocks


def _barycentric_weights(nodes: np.ndarray) -> np.ndarray:
    diff = nodes[:, None] - nodes[None, :]
    np.fill_diagonal(diff, 1.0)
    return 1.0 / np.prod(diff, axis=1)


def _lagrange(nodes, bary, s) -> np.ndarray:
    """L_j(s) for every point s (points, m), by the barycentric formula."""
    diff = s[:, None] - nodes[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    terms = bary[None, :] / diff
    L = terms / terms.sum(axis=1, keepdims=True)
    hit = exact.any(axis=1)
    L[hit] = exact[hit].astype(float)
    return L

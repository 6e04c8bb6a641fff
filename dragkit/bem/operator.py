"""The discrete single-layer operator of the wall-bounded Stokeslet on the panels.

Unknowns: the force density f = (f_x, f_z) that the body exerts on the fluid, at
the panels' nodes (Nystrom collocation at the same nodes). For a target t,

    N = 3:  u(t) = 1/(8 pi) int M(t; Q) f(Q) x_Q dl_Q          (ring kernel M)
    N = 2:  u(t) = 1/(4 pi) int [G(t; Q) + G(t; Q') diag(-1, 1)] f(Q) dl_Q,

Q' = (-x_Q, z_Q) the mirror image across the plane of symmetry, the integral
over the half curve x >= 0. Far panels use their nodes' Gauss weights; near
and self panels the panel rule or the adaptive product rule of
:mod:`dragkit.bem.quadrature`, for N = 3 by parts of the ring kernel (its free
and image parts, or the whole kernel on gap panels: KERNEL_PARTS, COVERED).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse

from .kernels import point_kernel_2d, ring_kernel
from .panels import gauss_rule, merge_panels
from .quadrature import ADAPTIVE, FAR_FIELD, PANEL_NODES, PANEL_RULE, near_pairs, near_rules

__all__ = ["assemble", "assemble_levels", "source_kernel"]

_BLOCK = 4096  # points per block of the Lagrange basis
# the parts of the kernel integrated each by its own rule (a near pair's block is their sum,
# each part adaptive where its own copies of the target are near, else the far field's
# entries): N = 3 the ring kernel's free and image parts; N = 2 the whole kernel, whose
# point form cancels its free and image terms by hand across a thin gap
KERNEL_PARTS = {2: ("both",), 3: ("free", "image")}
# N = 3: where the image part needs the adaptive rule (its copies within 3/4 of a panel
# length: a gap panel) the whole kernel takes the four copies' rule ("gap",
# dragkit.bem.quadrature.PART_COPIES) and the free and image parts are COVERED by it: across
# a gap g at distance d the two parts cancel to ~ (g / d)^2 of each, and two rules' errors
# of each part do not cancel (split there too, the ladders at h/R = 1e-5 stalled: alpha 4,
# rtol 1e-6, an estimate of 1.9e-6 where it had been 9.4e-7)
COVERED = -1
RULE_KERNEL = {"gap": "both"}  # the kernel part a rule integrates, where its name is not it


def source_kernel(dim: int, xt, zt, xs, zs, h: float = 0.0, part: str = "both") -> np.ndarray:
    """The velocity at targets per unit force density and unit arc length at sources (2, 2, n).

    Heights zt, zs are above the plane z = h (absolute heights zt + h, zs + h). ``part``
    (N = 3 only): the ring kernel's free or image part (:func:`ring_kernel`), or both.
    """
    if dim == 3:
        return ring_kernel(xt, zt, xs, zs, part, h) * (xs / (8.0 * math.pi))
    xt, zt, xs, zs = np.broadcast_arrays(xt, zt, xs, zs)
    shape = xt.shape
    t = np.array([xt.ravel(), zt.ravel()])
    direct = point_kernel_2d(t, np.array([xs.ravel(), zs.ravel()]), h)
    mirror = point_kernel_2d(t, np.array([-xs.ravel(), zs.ravel()]), h)
    mirror[:, 0] *= -1.0
    return ((direct + mirror) / (4.0 * math.pi)).reshape(2, 2, *shape)


def assemble(panels, dim: int) -> np.ndarray:
    """The (2 n, 2 n) collocation matrix, rows (target, component), columns (node, component)."""
    return assemble_levels([panels], dim)[0]


def assemble_levels(levels, dim: int) -> list[np.ndarray]:
    """:func:`assemble` for several panel sets of one body and gap (a ladder's levels) in
    one pass: the near field's quadrature, its kernel and the dense kernel each in one
    evaluation for all of them (the per-call costs of numpy, ~1/2 of a coarse level's
    time, shared). The matrices are those of :func:`assemble` level by level.

    A near pair's block is the sum over the parts of the kernel (KERNEL_PARTS), each by
    the adaptive rule where its own copies of the target are near
    (:func:`dragkit.bem.quadrature.near_pairs`), else by the panel's nodes."""
    panels = merge_panels(levels) if len(levels) > 1 else levels[0]
    nodes = panels.node_data
    x, z, wj = nodes["x"], nodes["z"], nodes["wj"]
    rules = near_pairs(panels, x, z + panels.h, KERNEL_PARTS[dim])
    if dim == 3:  # where the image needs the adaptive rule, the whole kernel takes it
        gap = rules["image"] == ADAPTIVE
        rules = {"gap": np.where(gap, ADAPTIVE, COVERED).astype(np.int8),
                 **{part: np.where(gap, COVERED, rule).astype(np.int8)
                    for part, rule in rules.items()}}
    near = np.logical_or.reduce([(rule == PANEL_RULE) | (rule == ADAPTIVE)
                                 for rule in rules.values()])
    target, panel = np.nonzero(near)  # (target, panel) pairs
    far = ~near  # every part takes the far field's entries
    blocks = 0.0
    for part, rule in rules.items():
        blocks = blocks + _near_blocks(panels, dim, x, z, target, panel, part,
                                       rule[target, panel])
    sizes = [level.count * level.nodes for level in levels]
    starts = np.concatenate([[0], np.cumsum(sizes)])
    panel_starts = np.concatenate([[0], np.cumsum([level.count for level in levels])])
    with np.errstate(divide="ignore", invalid="ignore"):  # the diagonals: replaced below
        out = _dense_matrices(dim, x, z, wj, panels.h, far[:, nodes["panel"]], starts)
    m = panels.nodes
    for k, A in enumerate(out):
        mine = (target >= starts[k]) & (target < starts[k + 1])
        columns = (panel[mine] - panel_starts[k])[:, None] * m + np.arange(m)[None, :]
        rows = np.broadcast_to((target[mine] - starts[k])[:, None], columns.shape)
        _put_blocks(A, rows.ravel(), columns.ravel(),
                    np.moveaxis(blocks[mine], 0, -2).reshape(2, 2, -1))
    return out


def _put_blocks(A, rows, columns, values) -> None:
    """A[2 rows + i, 2 columns + j] = values[i, j] for the collocation matrix A (rows
    (target, component), columns (node, component)); values (2, 2, entries).

    The entries are written in A's own layout, component by component through one flat
    index each (a plain one-dimensional scatter): a (2, 2, n, n) kernel indexed by two
    index arrays, then transposed into A, walked every entry's 2 x 2 block on its own and
    copied the whole matrix twice more."""
    flat = A.reshape(-1)  # a view: A is contiguous
    size = A.shape[1]
    base = 2 * rows * size + 2 * columns
    for i in (0, 1):
        for j in (0, 1):
            flat[base + (i * size + j)] = values[i, j]


def _dense_matrices(dim: int, x, z, wj, h: float, far, starts) -> list[np.ndarray]:
    """The collocation matrix (2 n_k, 2 n_k) of each set [starts[k], starts[k + 1]) with
    the far field's entries: source_kernel at every (target, node) pair times the node's
    weight.

    N = 3: the ring kernel is reciprocal, M(t; s) = M(s; t)^T (tests/test_bem_kernels.py),
    so it is evaluated on the pairs t <= s only (half the work) and mirrored; and only where
    ``far`` (n, n) says that (t, s) or (s, t) takes the far field's entry (the near pairs'
    entries are overwritten: on the coarse levels of a ladder, with a few long panels, half
    of them). The others are left zero.
    """
    ranges = list(zip(starts[:-1], starts[1:], strict=True))
    if dim != 3:
        out = []
        for a, b in ranges:
            K = source_kernel(dim, x[a:b, None], z[a:b, None], x[None, a:b], z[None, a:b], h)
            K *= wj[None, a:b]
            out.append(K.transpose(2, 0, 3, 1).reshape(2 * (b - a), 2 * (b - a)))
        return out
    pairs = []
    for a, b in ranges:
        t, s = np.triu_indices(b - a)
        keep = far[a + t, a + s] | far[a + s, a + t]
        pairs.append((t[keep], s[keep]))
    t = np.concatenate([a + tk for (a, _), (tk, _) in zip(ranges, pairs, strict=True)])
    s = np.concatenate([a + sk for (a, _), (_, sk) in zip(ranges, pairs, strict=True)])
    upper = ring_kernel(x[t], z[t], x[s], z[s], h=h)
    out, start = [], 0
    for (a, b), (tk, sk) in zip(ranges, pairs, strict=True):
        values = upper[:, :, start:start + tk.size]
        start += tk.size
        scale = x[a:b] / (8.0 * math.pi)  # source_kernel's factor, then the node's weight
        weight = wj[a:b]
        A = np.zeros((2 * (b - a), 2 * (b - a)))
        _put_blocks(A, tk, sk, values * scale[sk] * weight[sk])
        _put_blocks(A, sk, tk, values.swapaxes(0, 1) * scale[tk] * weight[tk])
        out.append(A)
    return out


def _near_blocks(panels, dim, x, z, target, panel, part, rule) -> np.ndarray:
    """(pairs, 2, 2, m): the kernel's ``part`` integrated against each node's Lagrange
    basis, by each pair's ``rule`` (:func:`dragkit.bem.quadrature.near_pairs`): the panel's
    Gauss nodes (the far field's entries), the panel rule or the adaptive rule."""
    m = panels.nodes
    blocks = np.zeros((len(target), 2, 2, m))  # zero where the part is COVERED
    plain = np.flatnonzero(rule == FAR_FIELD)
    if plain.size:  # the far field's entries: the kernel at the nodes times their weights
        columns = (panel[plain, None] * m + np.arange(m)[None, :]).ravel()
        rows = np.repeat(target[plain], m)
        K = source_kernel(dim, x[rows], z[rows], x[columns], z[columns], panels.h, part)
        K *= panels.node_data["wj"][columns]
        blocks[plain] = np.moveaxis(K.reshape(2, 2, plain.size, m), 2, 0)
    whole = np.flatnonzero(rule == PANEL_RULE)
    if whole.size:
        blocks[whole] = _panel_rule_blocks(panels, dim, x, z, target[whole], panel[whole],
                                           part)
    chosen = np.flatnonzero(rule == ADAPTIVE)
    if chosen.size:
        blocks[chosen] = _adaptive_blocks(panels, dim, x, z, target[chosen], panel[chosen],
                                          part)
    return blocks


def _panel_rule_blocks(panels, dim, x, z, target, panel, part) -> np.ndarray:
    """(pairs, 2, 2, m) by the panel rule: PANEL_NODES Gauss points on the whole panel, the
    same for every target (their geometry formed once per panel, the basis once), and
    the sum over them one matrix product."""
    m = panels.nodes
    sigma, weight = gauss_rule(PANEL_NODES)
    count = len(sigma)
    used, inverse = np.unique(panel, return_inverse=True)
    xs, zs, dx, dz = panels.evaluate(np.repeat(used, count), np.tile(sigma, used.size))
    wjac = np.tile(weight, used.size) * np.hypot(dx, dz)
    columns = (inverse[:, None] * count + np.arange(count)[None, :]).ravel()
    rows = np.repeat(target, count)
    K = source_kernel(dim, x[rows], z[rows], xs[columns], zs[columns], panels.h, part)
    K *= wjac[columns]
    nodes_sigma = panels.rule[0]
    L = _lagrange(nodes_sigma, _barycentric_weights(nodes_sigma), sigma)  # (count, m)
    blocks = K.reshape(4 * len(target), count) @ L
    return np.ascontiguousarray(blocks.reshape(2, 2, len(target), m).transpose(2, 0, 1, 3))


def _adaptive_blocks(panels, dim, x, z, target, panel, part) -> np.ndarray:
    """(pairs, 2, 2, m): the kernel's ``part`` integrated against each node's Lagrange
    basis by the adaptive rule of :mod:`dragkit.bem.quadrature`."""
    m = panels.nodes
    own = panels.node_data["panel"][target] == panel
    self_sigma = np.where(own, panels.node_data["sigma"][target], np.nan)
    pair, sigma, weight, log, log_pair, log_length, log_sign, patterns = near_rules(
        panels, x, z + panels.h, target, panel, self_sigma, part)
    jac_t = panels.node_data["jac"][target]
    xs, zs, dx, dz = panels.evaluate(panel[pair], sigma)
    K = source_kernel(dim, x[target[pair]], z[target[pair]], xs, zs, panels.h,
                      RULE_KERNEL.get(part, part))
    # the innermost intervals: the logarithm subtracted (added back exactly below)
    inner = np.flatnonzero(log)
    with np.errstate(divide="ignore"):
        subtract = np.log(jac_t[pair[inner]] * np.abs(
            sigma[inner] - self_sigma[pair[inner]])) / (4.0 * math.pi)
    K[0, 0, inner] += subtract
    K[1, 1, inner] += subtract
    K *= weight * np.hypot(dx, dz)
    nodes_sigma = panels.rule[0]
    bary = _barycentric_weights(nodes_sigma)
    table, rows = _pattern_lagrange(nodes_sigma, bary, patterns)
    # one sparse matrix for the four components: rows (component, pair), columns the rows
    # of the basis table (its product with the table sums K L_j over each pair's points;
    # the basis is never formed point by point). The points grouped by pair: a stable
    # radix sort where the pairs fit in 16 bits
    pairs, points = len(target), len(pair)
    order = np.argsort(pair.astype(np.uint16 if pairs < 2**16 else np.int64), kind="stable")
    indptr = np.concatenate([[0], np.cumsum(np.bincount(pair, minlength=pairs))])
    indptr = np.concatenate([indptr[:-1] + c * points for c in range(4)] + [[4 * points]])
    S = scipy.sparse.csr_matrix((K.reshape(4, points).take(order, axis=1).ravel(),
                                 np.tile(rows[order], 4), indptr),
                                shape=(4 * pairs, len(table)))
    blocks = np.ascontiguousarray((S @ table).reshape(2, 2, pairs, m).transpose(2, 0, 1, 3))
    exact = _log_moments(panels, target[log_pair], panel[log_pair], log_length, log_sign, bary)
    for axis in (0, 1):
        np.add.at(blocks[:, axis, axis], log_pair, exact)
    return blocks


def _log_moments(panels, target, panel, eps, sign, bary) -> np.ndarray:
    """-1/(4 pi) int_0^eps ln(J_t u) L_j(s_t + sign u) J(s_t + sign u) du, per basis j.

    L_j J is replaced by its first two Taylor terms at the target (the next is
    ~ eps^3 ln(eps) L_j'' ~ 1e-16 of the panel for eps = 1e-7).
    """
    nodes_sigma = panels.rule[0]
    s_t = panels.node_data["sigma"][target]
    own = np.searchsorted(nodes_sigma, s_t - 1e-12)
    J = panels.node_data["jac"][target]
    step = 1e-4  # the Jacobian's derivative by central differences (J is smooth on panels)
    _, _, dx1, dz1 = panels.evaluate(panel, s_t + step)
    _, _, dx0, dz0 = panels.evaluate(panel, s_t - step)
    dJ = (np.hypot(dx1, dz1) - np.hypot(dx0, dz0)) / (2.0 * step)
    diff = _differentiation_row(nodes_sigma, bary, own)  # L_j'(s_t), (pairs, m)
    g0 = np.zeros_like(diff)
    g0[np.arange(len(own)), own] = J
    g1 = sign[:, None] * (diff * J[:, None] + (g0 / J[:, None]) * dJ[:, None])
    log_end = np.log(J * eps)[:, None]
    eps = eps[:, None]
    return -(g0 * eps * (log_end - 1.0) + g1 * 0.5 * eps**2 * (log_end - 0.5)) / (4.0 * math.pi)


def _differentiation_row(nodes, bary, own) -> np.ndarray:
    """L_j'(nodes[own]) for every j (the rows ``own`` of the differentiation matrix)."""
    diff = nodes[own][:, None] - nodes[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    row = (bary[None, :] / bary[own][:, None]) / diff
    row[exact] = 0.0
    row[np.arange(len(own)), own] = -row.sum(axis=1)
    return row


def _barycentric_weights(nodes: np.ndarray) -> np.ndarray:
    diff = nodes[:, None] - nodes[None, :]
    np.fill_diagonal(diff, 1.0)
    return 1.0 / np.prod(diff, axis=1)


def _pattern_lagrange(nodes, bary, patterns):
    """L_j at the points of ``patterns`` (:func:`dragkit.bem.quadrature._points`: per group
    of intervals, sigma = centre + scale * template) as a table of distinct rows and each
    point's row in it: formed once per distinct (centre, scale) (the intervals of the
    halving and of the self panels' rules recur over the targets of a panel and over the
    panels: on the table's levels 15 times each), the table small enough to gather from
    the cache."""
    points, rows, offset = [], [], 0
    for centre, scale, template in patterns:
        key = centre + 1j * scale  # exact: the real part is centre, the imaginary scale
        distinct, inverse = np.unique(key, return_inverse=True)
        points.append((distinct.real[:, None] + distinct.imag[:, None] * template).ravel())
        rows.append((offset + inverse[:, None] * template.size
                     + np.arange(template.size)[None, :]).ravel())
        offset += points[-1].size
    return _lagrange(nodes, bary, np.concatenate(points)), np.concatenate(rows)


def _lagrange(nodes, bary, s) -> np.ndarray:
    """L_j(s) for every point s (points, m), by the barycentric formula (in blocks of
    points: the temporaries stay in the cache)."""
    if s.size <= _BLOCK:
        return _lagrange_block(nodes, bary, s)
    out = np.empty((s.size, len(nodes)))
    for start in range(0, s.size, _BLOCK):
        out[start:start + _BLOCK] = _lagrange_block(nodes, bary, s[start:start + _BLOCK])
    return out


def _lagrange_block(nodes, bary, s) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.divide(bary, np.subtract.outer(s, nodes))
        total = terms @ np.ones(len(nodes))  # the row sums (a matrix-vector product: faster)
        terms /= total[:, None]
    on = np.flatnonzero(~np.isfinite(total))  # a point on a node: L_j = delta_ij
    terms[on] = s[on, None] == nodes[None, :]
    return terms

"""Quadrature of the single layer on one panel, for targets near it or on it.

A target t is *near* a panel when one of its four copies -- itself, its wall
image (x, -z), its axis mirror (-x, z) and the mirror's image -- lies within
NEAR_FACTOR panel lengths of the panel's centre: the kernel is then
singular (the self panel: ln|s - t|) or nearly singular (the wall image at
distance 2 g across a gap g, the axis mirror at 2 x) on that panel, and the
panel's own Gauss nodes do not integrate it. The panel is then split
adaptively, in its local coordinate sigma in [-1, 1]:

* an interval of length L is accepted when every copy of t is at least
  ACCEPT * L from its midpoint: a QUAD_NODES-point Gauss rule then integrates
  a singularity at that distance to ~ (2 + sqrt 3)^(-2 QUAD_NODES) ~ 1e-14;
* an interval that ends at t itself (the self panel is split at t), at least
  LOG_MIN long if t's image is near, and with t's other copies at least LOG_ACCEPT * L from
  its midpoint (a panel away from the wall and the axis: most of them), takes
  the one-sided rule of :mod:`dragkit.bem.log_rule` (32 nodes, exact for
  p(x) + q(x) ln x with p, q of degree < 16, x the distance from t). On a power
  body at h = 0.01 (156 nodes) the kernel evaluations fell from 93 000 to
  33 000 (the self panels had ~500 each: 85 % of the assembly); D moved by
  <= 3e-10 (sphere, power, spheroid; the flat film at h/a = 1e-4, at its floor,
  by 1e-6). The free part's intervals whose axis mirror is LOG_FAR lengths away
  take the far rule (20 nodes, degree < 10): on the table points of bench_bem
  11 500 of the 30 800 log-rule intervals, 139 000 points fewer.
* any other interval that ends at t is cut at
  a third of its length from t, geometrically, down to LOG_FRACTION of the
  panel. On that last interval the kernel's logarithm -ln|Q - t| / (4 pi)
  (the same for N = 2 and the ring, whose meridian looks planar up close) is
  subtracted and integrated exactly against the first two Taylor terms of the
  basis function times the Jacobian (:mod:`dragkit.bem.operator`); the
  bounded rest takes a Gauss rule. A rule u = L v^4 on the whole interval
  instead kept ~1e-9 of its share: across a gap, where the force density is
  ~ g^-2, that alone was a relative error of D of ~1e-6 at h/R = 1e-5.
* any other interval is halved.

A near pair whose copies of t are all at least PANEL_ACCEPT panel lengths from
the panel's midpoint (not a self pair, unless the part is bounded at t) takes
the panel rule instead: PANEL_NODES Gauss points on the whole panel, the same
for every target, so their geometry and basis are formed once per panel (on
the table's ladders 3/4 of the image part's adaptive pairs, 1/4 of the free
part's; the adaptive rule gave the image part 36 points a pair on average).

The result is the matrix of the integrals of the kernel against each
Lagrange basis function of the panel's nodes (product integration).

For N = 3 the ring kernel is integrated in parts (``part``, PART_COPIES). Where
the image's copies of t are near a panel only by PANEL_ACCEPT lengths or more
(away from the wall), the image part, two thirds of the kernel's cost and
bounded at t, takes the panel rule below or the panel's own nodes (at
PART_ACCEPT), and only the free part, singular at t and near-singular at its
axis mirror, the adaptive rule. On a gap panel, where the image is nearer, the
whole kernel takes the rule of all four copies ("gap"): the two parts cancel
there, and one rule for their sum keeps the cancellation out of the quadrature
error; its log rule keeps GAP_LOG_ACCEPT lengths from the images instead of
LOG_MIN's cuts. On the 60 table points of bench_bem the adaptive rule took
1.1e6 points of the free part (0.97e6 with LOG_FAR's rule) and 0.8e6 of the whole
kernel (2.9e6 of the whole kernel before), the panel rule 0.6e6, the nodes 0.3e6.
``part="both"`` (N = 2, whose point kernel cancels its free and image terms by
hand) is the whole kernel with the LOG_MIN guard.
"""

from __future__ import annotations

import math

import numpy as np

from . import log_rule
from .panels import gauss_rule

__all__ = ["near_pairs", "near_rules"]

NEAR_FACTOR = 1.5  # target copies within this many panel lengths of the centre are near
ACCEPT = 1.0  # accepted interval: all target copies at least this many lengths from its midpoint
PART_ACCEPT = {"image": NEAR_FACTOR}  # ACCEPT for the image part alone, where it takes the
# panel's own nodes: at ACCEPT a whole panel's 12 nodes integrated the image times a basis
# function of degree QUAD_NODES - 1 to ~1e-7 only (a self panel at h = 1.4e-3: the coarsest
# level's D moved by 1.8e-10); at NEAR_FACTOR, the far field's own distance (nearer, the
# panel rule)
QUAD_NODES = 12  # Gauss nodes per accepted interval
LOG_NODES = 8  # Gauss nodes of the innermost interval at a self target (the bounded rest)
LOG_FRACTION = 1e-7  # the innermost interval, as a fraction of the panel's parameter length
LOG_ACCEPT = 1.0  # an interval ending at t takes the log rule when t's other copies are
# this many lengths from its midpoint ...
LOG_MIN = 0.1  # ... and, when t's wall image is within a panel length, at least this long
# (sigma; the panel is 2): on shorter ones across a thin gap D at h/R = 1e-5 moved by 1e-6
# (the "both" rule; the "gap" rule keeps GAP_LOG_ACCEPT lengths from the images instead)
LOG_FAR = 3.0  # the free part's log rule is the far rule of dragkit.bem.log_rule (20 nodes,
# not 32) where t's axis mirror is this many lengths from the interval's midpoint (2.5 from
# its end): on the 60 table points and the sphere cases of bench_bem D moved by <= 1.0e-12
# (the whole kernel's "gap" rule too: the sphere at h/R = 1e-5 by 1.2e-7, its floor 3e-7)
PANEL_NODES = 20  # Gauss nodes of the panel rule: the whole panel, the same points for
PANEL_ACCEPT = 0.75  # every target, where the part's copies are this many panel lengths from
# the midpoint (and the pair is not a self pair of a part singular at t): it integrates the
# kernel times a basis function of degree QUAD_NODES - 1 exactly for a kernel of degree
# 2 PANEL_NODES - QUAD_NODES, ~ (1.5 + sqrt 3.25)^-28 ~ 3e-15 of it
FAR_FIELD, PANEL_RULE, ADAPTIVE = 0, 1, 2  # a pair's rule for one part (near_pairs)
GAP_LOG_ACCEPT = 3.0  # the "gap" rule (the whole kernel, where its image is near) takes the
# log rule on an interval ending at t when t's images are this many lengths from its
# midpoint, instead of LOG_MIN's guard (whose cuts down to LOG_FRACTION cost ~140 points a
# pair): at 2.0 the rtol-1e-5 ladder of alpha = 4 at h/R = 1e-5 estimated 9.8e-6, at 3.0
# 2.0e-6 (4.8e-6 with the guard), its true error 0.03 of that
MAX_DEPTH = 60  # splits per interval before it is accepted regardless (a guard)
LOOKAHEAD = 512  # intervals tested at once by one pass of the halving (:func:`_halve`)
CHAIN_FIRST = 3  # depths of the chains formed and tested at once (:func:`_singular_chains`:
# every chain's first ones, then as many again for the chains not done by then, and so on)


PART_COPIES = {  # the copies (in target_copies' order) where each part of the kernel is
    "both": (0, 1, 2, 3),  # singular: the whole kernel,
    "free": (0, 2),  # the free-space Stokeslet's ring: t and its axis mirror,
    "image": (1, 3),  # the wall image's: the image of t and the image's mirror
    "gap": (0, 1, 2, 3),  # the whole kernel on a gap panel (GAP_LOG_ACCEPT)
}


def target_copies(x, z, part: str = "both"):
    """The copies of targets (x, z) where ``part`` is singular (PART_COPIES): (copies, 2, n).

    The target itself, when present, is the first.
    """
    copies = np.array([[x, z], [x, -z], [-x, z], [-x, -z]])
    return copies[list(PART_COPIES[part])]


def near_pairs(panels, x, z, parts=("both",)) -> dict:
    """Per part of the kernel (PART_COPIES): a (targets, panels) int8 array of the rule
    that part takes for the pair, FAR_FIELD, PANEL_RULE or ADAPTIVE (z: absolute heights).

    A copy of the target within NEAR_FACTOR panel lengths of the centre makes the pair
    near, unless the whole panel passes :func:`_accepted`'s test (the pair then takes the
    panel's own Gauss rule, the far field's entries: a third of the pairs, 14 % of the
    near points, skipped; never a self pair); a near pair whose copies are PANEL_ACCEPT
    lengths away takes the panel rule. Distances are formed once for all parts.
    """
    cx, cz, length = _whole_panels(panels)
    copies = target_copies(x, z)
    distance = np.hypot(copies[:, 0, :, None] - cx, copies[:, 1, :, None] - cz)  # (4, t, p)
    within = distance < (NEAR_FACTOR * panels.lengths)[None, None, :]
    same = np.ones((len(x), panels.count), dtype=bool)
    if panels.level is not None:  # merged sets: a target sees its own set's panels only
        level = panels.level
        same = level[panels.node_data["panel"]][:, None] == level[None, :]
    other = panels.node_data["panel"][:, None] != np.arange(panels.count)[None, :]
    out = {}
    for part in parts:
        chosen = list(PART_COPIES[part])
        near = np.any(within[chosen], axis=0) & same
        rule = np.where(near, ADAPTIVE, FAR_FIELD).astype(np.int8)
        if QUAD_NODES == panels.nodes:
            nearest = np.min(distance[chosen], axis=0)
            bounded = other | (0 not in chosen)  # t is not a singularity of the pair
            rule[near & bounded & (nearest >= PANEL_ACCEPT * length)] = PANEL_RULE
            accept = PART_ACCEPT.get(part, ACCEPT)
            rule[near & other & (nearest >= accept * length)] = FAR_FIELD
        out[part] = rule
    return out


def _whole_panels(panels):
    """The midpoints (x, absolute z) and the lengths of :func:`_accepted` of the panels'
    whole intervals [-1, 1] (panels.centres' points)."""
    ones = np.ones(panels.count)
    return _intervals(panels, np.arange(panels.count), -ones, ones)


def _intervals(panels, panel, a, b):
    """The midpoint (x, absolute z) and the length of each interval [a, b] of its panel:
    the chord or, if longer, the tangent at the midpoint times the half-width (a curved
    interval's length from below, without a quadrature)."""
    n = len(a)  # the ends and the midpoint in one evaluation
    x, z, dx, dz = panels.evaluate(np.tile(panel, 3), np.concatenate([a, b, 0.5 * (a + b)]))
    xa, xb, xm = x[:n], x[n:2 * n], x[2 * n:]
    za, zb, zm = z[:n], z[n:2 * n], z[2 * n:] + panels.h
    length = np.maximum(np.hypot(xb - xa, zb - za),
                        0.5 * (b - a) * np.hypot(dx[2 * n:], dz[2 * n:]))
    return xm, zm, length


def near_rules(panels, x, z, target, panel, self_sigma, part: str = "both"):
    """Quadrature points of the adaptive rule for each pair (see :func:`_points`) for the
    ``part`` of the kernel (PART_COPIES).

    ``self_sigma`` is the target's own local coordinate where the pair is a self pair
    (its node lies on the panel), else nan; z are absolute heights. ``part`` is one whose
    copies include t ("both", "free", "gap": the image part takes no adaptive rule).
    """
    copies = target_copies(x[target], z[target], part)  # (copies, 2, pairs)
    own = np.flatnonzero(np.isfinite(self_sigma))
    ones = np.ones(own.size)
    # the self panels: an interval from the target to each end, cut down to the target first
    ruled, logs = [], []
    pair, a, b = _singular_chains(
        panels, panel, copies, np.concatenate([own, own]),
        np.concatenate([-ones, self_sigma[own]]), np.concatenate([self_sigma[own], ones]),
        np.concatenate([ones, -ones]), ruled, logs, part)  # end +1: singular at b, -1: at a
    free = np.flatnonzero(~np.isfinite(self_sigma))
    pair = np.concatenate([free, pair])
    a = np.concatenate([np.full(free.size, -1.0), a])
    b = np.concatenate([np.full(free.size, 1.0), b])
    regular, depth = [], 0
    while pair.size:  # the regular intervals: halved until accepted
        pair, a, b, depth = _halve(panels, panel, copies, pair, a, b, depth, regular, part)
    return _points(regular, ruled, logs)


def _halve(panels, panel, copies, pair, a, b, depth, regular, part):
    """One pass of the halving: the intervals and their descendants ``levels`` halvings down
    (as many as fit in LOOKAHEAD intervals: the last passes hold a few intervals near a
    singularity each, and one evaluation then does the work of several passes). Appends
    the accepted intervals whose ancestors were not accepted (what halving level by level
    gives) to ``regular``; returns the children of the others, and the new depth.
    """
    levels = min(max(int(math.log2(LOOKAHEAD / pair.size + 1.0)) - 1, 0),
                 MAX_DEPTH - 1 - depth)
    tree = [(pair, a, b)]
    for _ in range(levels):
        p, lo, hi = tree[-1]
        mid = 0.5 * (lo + hi)
        tree.append((np.concatenate([p, p]), np.concatenate([lo, mid]),
                     np.concatenate([mid, hi])))
    P, A, B = (np.concatenate(column) for column in zip(*tree, strict=True))
    ok = _accepted(panels, panel[P], A, B, copies[:, :, P], part)
    start, blocked, accepted = 0, np.zeros(pair.size, dtype=bool), None
    for j, (p, lo, hi) in enumerate(tree):
        if j:  # a child is blocked when its parent was accepted or blocked
            blocked = np.tile(blocked | accepted, 2)
        accepted = ok[start:start + p.size]
        if depth + j == MAX_DEPTH - 1:  # the guard: accepted regardless
            accepted = np.ones(p.size, dtype=bool)
        start += p.size
        emit = accepted & ~blocked
        regular.append((p[emit], lo[emit], hi[emit]))
    go = ~(blocked | accepted)
    p, lo, hi = tree[-1]
    mid = 0.5 * (lo[go] + hi[go])
    return (np.concatenate([p[go], p[go]]), np.concatenate([lo[go], mid]),
            np.concatenate([mid, hi[go]]), depth + levels + 1)


def _singular_chains(panels, panel, copies, pair, a, b, end, ruled, logs, part):
    """Cut each interval that ends at its target a third of the way from the target until
    it takes the log rule or is LOG_FRACTION short, CHAIN_FIRST depths at a time for the
    chains not done by then (:func:`_chain_depths`), each such block in one evaluation.
    Appends the last intervals to ``ruled`` (the log rule: pair, a, b, end, far) or
    ``logs`` (the subtracted logarithm); returns the regular intervals cut off on the way.
    """
    ok, small, far = _log_accepted(panels, panel[pair], a, b, copies[:, :, pair], part)
    ruled.append((pair[ok], a[ok], b[ok], end[ok], far[ok]))
    logs.append((pair[small & ~ok], a[small & ~ok], b[small & ~ok], end[small & ~ok]))
    go = ~(ok | small)
    pair, end = pair[go], end[go]
    if pair.size == 0:
        empty = np.empty(0)
        return empty.astype(int), empty, empty
    left = end == -1  # the target at a: the cuts keep a
    shape = (MAX_DEPTH - 1, pair.size)  # depths 1, 2, ...: a chain's past its end nan
    A, B = np.full(shape, np.nan), np.full(shape, np.nan)
    ok, small, far = (np.zeros(shape, dtype=bool) for _ in range(3))
    columns = np.arange(pair.size)  # the chains not done yet
    lo, hi, depth = a[go], b[go], 1
    while columns.size and depth < MAX_DEPTH:
        count = min(CHAIN_FIRST, MAX_DEPTH - depth)
        rows = slice(depth - 1, depth - 1 + count)
        lo, hi = _chain_depths(lo, hi, left[columns], count)
        A[rows, columns], B[rows, columns] = lo, hi
        tested = _log_accepted(panels, np.tile(panel[pair[columns]], count), lo.ravel(),
                               hi.ravel(), np.tile(copies[:, :, pair[columns]], count), part)
        for out, values in zip((ok, small, far), tested, strict=True):
            out[rows, columns] = values.reshape(count, columns.size)
        going = ~np.any(ok[rows, columns] | small[rows, columns], axis=0)
        columns, lo, hi, depth = columns[going], lo[-1, going], hi[-1, going], depth + count
    A, B, ok, small, far = (v[:depth - 1] for v in (A, B, ok, small, far))
    done = ok | small
    done[-1] = True  # the guard: MAX_DEPTH cuts
    stop = np.argmax(done, axis=0)  # the first depth that is done
    column = np.arange(pair.size)
    last_a, last_b, rule = A[stop, column], B[stop, column], ok[stop, column]
    ruled.append((pair[rule], last_a[rule], last_b[rule], end[rule], far[stop, column][rule]))
    logs.append((pair[~rule], last_a[~rule], last_b[~rule], end[~rule]))
    # the regular part cut off at each depth before the last: between the depths' intervals
    parent_a = np.vstack([a[go][None, :], A[:-1]])
    parent_b = np.vstack([b[go][None, :], B[:-1]])
    cut = np.arange(depth - 1)[:, None] <= stop[None, :]  # the parents of depths 1 ... stop
    reg_a = np.where(left, B, parent_a)[cut]
    reg_b = np.where(left, parent_b, A)[cut]
    return np.broadcast_to(pair, A.shape)[cut], reg_a, reg_b


def _chain_depths(lo, hi, left, count):
    """The next ``count`` depths of chains ending at [lo, hi]: each interval cut to the third
    next to its target (at lo where ``left``, else at hi); (count, chains) each."""
    A, B = [], []
    for _ in range(count):
        third = (hi - lo) / 3.0
        lo, hi = np.where(left, lo, hi - third), np.where(left, lo + third, hi)
        A.append(lo)
        B.append(hi)
    return np.array(A), np.array(B)


def _accepted(panels, panel, a, b, copies, part):
    """Per interval away from its target (the halving's): accepted when every copy of the
    target where ``part`` is singular is ACCEPT lengths from its midpoint (PART_ACCEPT for
    the image part), its QUAD_NODES-point rule then integrating the part."""
    distance, length = _distances(panels, panel, a, b, copies)
    return np.min(distance, axis=0) >= PART_ACCEPT.get(part, ACCEPT) * length


def _log_accepted(panels, panel, a, b, copies, part):
    """(ok, small, far) per interval ending at its target (the chains'): it takes the log
    rule (the target's other copies LOG_ACCEPT lengths away, and the guard of the part's
    images), it is LOG_FRACTION short (module docstring), and it takes the far log rule
    (the free part, its axis mirror LOG_FAR lengths away)."""
    distance, length = _distances(panels, panel, a, b, copies)
    if part == "both":  # LOG_MIN guards the log rule against a near image in its integrand
        wall = np.min(distance[1::2], axis=0) < panels.lengths[panel]  # the image is near
        guard = (b - a >= LOG_MIN) | ~wall
    elif part == "gap":
        guard = np.min(distance[1::2], axis=0) >= GAP_LOG_ACCEPT * length
    else:  # the free part has no image; the image part no interval ending at its target
        guard = True
    others = np.min(distance[1:], axis=0)
    ok = (others >= LOG_ACCEPT * length) & guard
    small = (b - a) <= 2.0 * LOG_FRACTION
    return ok, small, (others >= LOG_FAR * length) & (part == "free")


def _distances(panels, panel, a, b, copies):
    """The distances from each interval's midpoint to the copies of its target (copies,
    intervals), and the interval's length (:func:`_intervals`)."""
    xm, zm, length = _intervals(panels, panel, a, b)
    return np.hypot(copies[:, 0] - xm, copies[:, 1] - zm), length


def _points(regular, ruled, logs):
    """(pair, sigma, weight, log) of every point; ``log`` marks the innermost intervals,
    returned also as (pair, length) per interval for the exact logarithm. ``ruled``:
    intervals from the target that take the log rule. Last, the points' sigma as
    (centre, scale, template) per group of intervals, sigma = centre + scale * template
    interval by interval in the order of the points (the Lagrange basis is formed once
    per distinct interval, :func:`dragkit.bem.operator._pattern_lagrange`).

    The halving and the chains hand their intervals over in many small batches; each
    kind is joined first, so that its points are formed in one pass."""
    sigma_q, weight_q = gauss_rule(QUAD_NODES)
    v, wv = gauss_rule(LOG_NODES)
    v, wv = 0.5 * (v + 1.0), 0.5 * wv  # on [0, 1]
    groups = []  # (pair, centre, scale, template, weights) of each group of intervals
    if regular:
        pair, a, b = _joined(regular)
        half = 0.5 * (b - a)
        groups.append((pair, 0.5 * (a + b), half, sigma_q, weight_q))
    pair, a, b, end, far = _joined(ruled)
    start = np.where(end == -1, a, b)  # the target
    sign = np.where(end == -1, 1.0, -1.0)  # the direction away from it
    for rule, (x, w) in enumerate(((log_rule.X, log_rule.WEIGHTS),
                                   (log_rule.X_FAR, log_rule.WEIGHTS_FAR))):
        mine = far == rule
        groups.append((pair[mine], start[mine], sign[mine] * (b[mine] - a[mine]), x, w))
    log_pair, a, b, end = _joined(logs)
    log_length = b - a
    log_sign = np.where(end == -1, 1.0, -1.0)  # the direction away from the singular end
    groups.append((log_pair, np.where(end == -1, a, b), log_sign * log_length, v, wv))
    flags = [np.zeros(pair.size * template.size, dtype=bool)
             for pair, _, _, template, _ in groups[:-1]]
    flags.append(np.ones(log_pair.size * LOG_NODES, dtype=bool))
    return (np.concatenate([np.repeat(pair, template.size)
                            for pair, _, _, template, _ in groups]),
            np.concatenate([(centre[:, None] + scale[:, None] * template).ravel()
                            for _, centre, scale, template, _ in groups]),
            # the template's weights times |scale|, its interval's length per unit of it
            np.concatenate([(np.abs(scale)[:, None] * weights).ravel()
                            for _, _, scale, _, weights in groups]),
            np.concatenate(flags), log_pair, log_length, log_sign,
            [(centre, scale, template) for _, centre, scale, template, _ in groups])


def _joined(batches):
    """The columns of a list of batches of intervals, each joined over the batches."""
    return tuple(np.concatenate(column) for column in zip(*batches, strict=True))

"""The wall-bounded Stokeslet: Blake's image system, point (N = 2) and ring (N = 3) forms.

A point force F at y above the plane wall z = 0 (no slip) drives, in a fluid
of viscosity mu = 1, the velocity (Blake 1971; Pozrikidis 1992, sec. 2.5)

    u_i(x) = c_N G_ij(x, y) F_j,   c_3 = 1/(8 pi),  c_2 = 1/(4 pi),
    G_ij = S_ij(x - y) - S_ij(X) + 2 h T_ij(X),     X = x - y*,  y* = image of y,
    T_ij = (+Phi_ij for j horizontal, -Phi_ij for j = z),
    Phi_ik = d/dX_k [ h X_i / |X|^N  -  S_iz(X) ],  h = y_z,

with the free Stokeslet S_ij(d) = delta_ij / |d| + d_i d_j / |d|^3 (N = 3) or
-delta_ij ln|d| + d_i d_j / |d|^2 (N = 2). G vanishes on the wall and is
symmetric, G_ij(x, y) = G_ji(y, x) (tests/test_bem_kernels.py checks both).

For N = 3 and axisymmetric forces (radial and axial components on a ring of
radius s at height z_s), the azimuthal integrals reduce to

    H_n^m = int_0^{2 pi} e^m (delta^2 + b e)^(-n/2) dphi,   e = 1 - cos(phi),
    delta^2 = (r - s)^2 + dz^2,  b = 2 r s,

for n = 1, 3, 5 and m = 0, 1, 2, in complete elliptic integrals K, E of the
parameter 1 - p, p = delta^2 / ((r + s)^2 + dz^2). Written in e (not cos phi)
no O(1/delta^2) terms cancel as the ring meets the target. Where p is large
(far rings, or near the axis) the recurrences in e lose digits, and the
periodic trapezoidal rule, exponentially accurate there, is used instead.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipe, ellipkm1

__all__ = ["point_kernel_2d", "point_kernel_3d", "ring_integrals", "ring_kernel"]

TRAPEZOID_P = 0.8  # p above which the trapezoidal rule replaces the elliptic recurrences
# (below, each step of the recurrence in m loses a factor delta^2 / b = 2 p / (1 - p) <= 8)
TRAPEZOID_NODES = 16  # azimuths on [0, 2 pi) (8 by symmetry): error ~ exp(-2.9 * 16) at 0.8
# (every H_n^m at 0.8 < p < 1 within 1.1e-15 of a 40-node rule, as with 20 nodes; 14: 1e-14)
BLOCK = 4096  # points per block of the ring kernel: its ~40 temporaries then fit in the
# cache (29 000 near-field points at once took 20 ms, in blocks of 4096 11 ms)
FEW_FAR = 0.25  # up to this share of trapezoidal points the recurrences run on all points
COINCIDENT = 1e-13  # distances below this fraction of the coordinates count as this fraction


# --- N = 3: ring integrals ---------------------------------------------------------------

def ring_integrals(delta2: np.ndarray, b: np.ndarray, n_max: int = 5) -> dict:
    """H[n][m] for odd n <= n_max (3 or 5) and m in (0, 1, 2) (module docstring).

    H[1][2] is not formed (no kernel term needs it).
    """
    p = delta2 / (delta2 + 2.0 * b)  # 1 - k^2, with (r + s)^2 + dz^2 = delta^2 + 2 b
    orders = (1, 3, 5)[: (n_max + 1) // 2]
    far = np.flatnonzero(p > TRAPEZOID_P)
    if far.size == 0:
        return _elliptic(delta2, b, p, orders)
    if far.size == p.size:
        return _trapezoid(delta2, b, orders)
    if far.size <= FEW_FAR * p.size:  # the recurrences everywhere (no gather, no scatter of
        with np.errstate(all="ignore"):  # the many), the trapezoidal rule written over them
            H = _elliptic(delta2, b, p, orders)
        rule = _trapezoid(delta2[far], b[far], orders)
        for n in orders:
            for m in range(3 if n > 1 else 2):
                H[n][m][far] = rule[n][m]
        return H
    near = np.flatnonzero(p <= TRAPEZOID_P)
    H = {n: [np.empty_like(delta2) for _ in range(3 if n > 1 else 2)] for n in orders}
    for index, part in ((near, _elliptic(delta2[near], b[near], p[near], orders)),
                        (far, _trapezoid(delta2[far], b[far], orders))):
        for n in orders:
            for m in range(3 if n > 1 else 2):
                H[n][m][index] = part[n][m]
    return H


def _elliptic(delta2, b, p, orders) -> dict:
    total = delta2 + 2.0 * b  # (r + s)^2 + dz^2
    root = np.sqrt(total)
    K, E = ellipkm1(p), ellipe(1.0 - p)
    F = {1: 4.0 * K / root, 3: 4.0 * E / (delta2 * root), -1: 4.0 * root * E}
    # H_n^(m+1) = (H_(n-2)^m - delta^2 H_n^m) / b, with e = (w - delta^2) / b
    one = {1: (F[-1] - delta2 * F[1]) / b,
           3: 4.0 * (K - E) / (b * root)}  # (F_1 - delta^2 F_3) / b, without the difference
    if 5 in orders:
        a = delta2 + b  # r^2 + s^2 + dz^2
        F[5] = (2.0 * a * F[3] - 0.5 * F[1]) / (1.5 * delta2 * total)
        one[5] = (F[3] - delta2 * F[5]) / b
    return {n: [F[n], one[n]] + ([(one[n - 2] - delta2 * one[n]) / b] if n > 1 else [])
            for n in orders}


def _trapezoid(delta2, b, orders) -> dict:
    half = TRAPEZOID_NODES // 2  # the integrand is even in phi: the nodes in (0, pi)
    phi = (np.arange(half) + 0.5) * (2.0 * np.pi / TRAPEZOID_NODES)
    e = 1.0 - np.cos(phi)
    inverse = 1.0 / np.sqrt(delta2[None, :] + b[None, :] * e[:, None])
    weights = (4.0 * np.pi / TRAPEZOID_NODES) * np.array([np.ones(half), e, e * e])  # w e^m
    base = inverse
    square = inverse * inverse
    H = {}
    for n in orders:  # the sums over the azimuths of w e^m (delta^2 + b e)^(-n/2): a product
        H[n] = list(weights[: 3 if n > 1 else 2] @ base)
        base = base * square
    return H


def ring_kernel(r, zt, s, zs, part: str = "both", h: float = 0.0) -> np.ndarray:
    """M[alpha, beta] (alpha, beta in (radial, axial)): velocity at (r, zt) per ring force.

    u_alpha(target) = (1/(8 pi)) int M_alpha_beta f_beta s dl over the meridian, with f
    the force density (per area) on the ring at (s, zs). Shape (2, 2, n). Heights are
    above the plane z = h (absolute: zt + h, zs + h): their difference keeps its digits.
    ``part``: "both" (the wall-bounded kernel), "free" (the free-space Stokeslet's ring
    S(x - y)) or "image" (the wall's image system, -S(X) + 2 h T(X)); "free" plus "image"
    is "both" to rounding. Each part is reciprocal on its own.
    """
    r, zt, s, zs = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (r, zt, s, zs)))
    if r.size <= BLOCK:
        return _ring_kernel(r, zt, s, zs, part, h)
    shape = r.shape
    r, zt, s, zs = (v.ravel() for v in (r, zt, s, zs))
    M = np.empty((2, 2, r.size))
    for start in range(0, r.size, BLOCK):  # blocks: the temporaries stay in the cache
        block = slice(start, start + BLOCK)
        M[:, :, block] = _ring_kernel(r[block], zt[block], s[block], zs[block], part, h)
    return M.reshape(2, 2, *shape)


def _ring_kernel(r, zt, s, zs, part, h):
    """The ring kernel's ``part`` with the polynomials in e of :func:`ring_kernel`
    multiplied out: e_x.d = dr + s e, e_phi.d = dr - r e, e_x.e_phi = 1 - e, and their
    product dr^2 (1 - e) - r s e^2."""
    dr, b = r - s, 2.0 * r * s
    dr2, rs = dr * dr, 0.5 * b
    if part == "image":
        M = np.zeros((2, 2) + r.shape)
    else:
        d3 = zt - zs
        floor = (COINCIDENT * (r + s + np.abs(zt) + np.abs(zs))) ** 2  # a point at t
        H = ring_integrals(np.maximum(dr2 + d3 * d3, floor), b, 3)
        M = np.empty((2, 2) + r.shape)
        M[0, 0] = (H[1][0] - H[1][1]) + dr2 * (H[3][0] - H[3][1]) - rs * H[3][2]
        M[0, 1] = d3 * (dr * H[3][0] + s * H[3][1])
        M[1, 0] = d3 * (dr * H[3][0] - r * H[3][1])
        M[1, 1] = H[1][0] + d3 * d3 * H[3][0]
        if part == "free":
            return M
    Z = zt + zs + 2.0 * h
    zt, zs = zt + h, zs + h  # absolute heights from here on
    H = ring_integrals(dr2 + Z * Z, b)
    I3c = H[3][0] - H[3][1]
    I3A, I3B = dr * H[3][0] + s * H[3][1], dr * H[3][0] - r * H[3][1]
    I5A, I5B = dr * H[5][0] + s * H[5][1], dr * H[5][0] - r * H[5][1]
    I5AB = dr2 * (H[5][0] - H[5][1]) - rs * H[5][2]
    q = 3.0 * Z * (Z - zs)
    twice = 2.0 * zs
    M[0, 0] -= (H[1][0] - H[1][1]) + dr2 * I3c - rs * H[3][2]
    M[0, 0] += twice * (zt * (3.0 * I5AB - I3c))
    M[0, 1] -= Z * I3A + twice * (q * I5A - I3A)
    M[1, 0] -= Z * I3B - twice * (q * I5B + I3B)
    M[1, 1] -= H[1][0] + Z * Z * H[3][0] + twice * (zt * (3.0 * Z * Z * H[5][0] - H[3][0]))
    return M


# --- point kernels (N = 2, and N = 3 as the slow reference) ------------------------------

def point_kernel_3d(x, y) -> np.ndarray:
    """G_ij(x, y) of the module docstring for N = 3; x, y of shape (3, n). Shape (3, 3, n)."""
    return _point_kernel(np.asarray(x, float), np.asarray(y, float), 3)


def point_kernel_2d(x, y, h: float = 0.0) -> np.ndarray:
    """G_ij(x, y) for N = 2 (coordinates (x, z), wall z = 0); shape (2, 2, n).

    The heights of x and y are given above the plane z = h (absolute: + h).

    Written with the leading terms of S(x - y) - S(X) and 2 h T cancelled by hand:
    across a thin gap g, at a distance d >> g, each term is ~ g^2 / d^2 but their sum
    ~ g^4 / d^4 (zz) or g^3 / d^3 (xz, zx). |X|^2 - |x - y|^2 = 4 z_x z_y is exact.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    dx, d3 = x[0] - y[0], x[1] - y[1]
    zt, zs = x[1] + h, y[1] + h
    Z = zt + zs
    size = np.abs(x[0]) + np.abs(y[0]) + np.abs(x[1]) + np.abs(y[1])
    r2 = np.maximum(dx * dx + d3 * d3, (COINCIDENT * size) ** 2)
    R2 = dx * dx + Z * Z
    four = 4.0 * zt * zs
    q = four / r2
    both, R4 = r2 * R2, R2 * R2
    G = np.empty((2, 2) + dx.shape)
    log_term = 0.5 * np.log1p(q)
    G[0, 0] = log_term + four * dx * dx / both - 0.5 * four / R2 + four * dx * dx / R4
    G[0, 1] = four * dx * (d3 / both - Z / R4)
    G[1, 0] = four * dx * (d3 / both + Z / R4)
    far = q < 1.0  # the cancelled form; near the source its terms ~ q cancel instead
    qf = np.where(far, q, 0.0)
    G[1, 1] = np.where(
        far, _half_log1p_minus(qf) + 0.5 * four * (d3 * d3 + Z * Z) / both - four * Z * Z / R4,
        log_term - four * dx * dx / both + 0.5 * four / R2 - four * Z * Z / R4)
    return G


def _half_log1p_minus(q):
    """(ln(1 + q) - q) / 2 without cancellation for small q."""
    small = q < 0.1
    qs = np.where(small, q, 0.0)
    series = sum((-1.0) ** (k + 1) * qs**k / k for k in range(2, 18))  # 0.1^18: below eps
    return 0.5 * np.where(small, series, np.log1p(q) - q)


def _free(d, N, size):
    rho = np.maximum(np.sqrt(np.sum(d * d, axis=0)), COINCIDENT * size)
    eye = np.eye(N)[:, :, None]
    if N == 3:
        return eye / rho + d[:, None] * d[None, :] / rho**3
    return -eye * np.log(rho) + d[:, None] * d[None, :] / rho**2


def _point_kernel(x, y, N):
    image = y.copy()
    image[-1] = -y[-1]
    X = x - image
    h = y[-1]
    rho = np.sqrt(np.sum(X * X, axis=0))
    eye = np.eye(N)[:, :, None]
    vert = eye[-1]  # delta_iz as (N, 1)
    Xz = X[-1]
    # Phi_ik = d/dX_k [h X_i/|X|^N - S_iz(X)]
    phi = (h * (eye / rho**N - N * X[:, None] * X[None, :] / rho ** (N + 2))
           - (-(vert[:, None] * X[None, :]) / rho**N if N == 3 else
              -(vert[:, None] * X[None, :]) / rho**2)
           - (eye * Xz + X[:, None] * vert[None, :]) / rho**N
           + N * X[:, None] * Xz * X[None, :] / rho ** (N + 2))
    sign = np.ones(N)
    sign[-1] = -1.0
    size = np.sum(np.abs(x) + np.abs(y), axis=0)
    return _free(x - y, N, size) - _free(X, N, size) + 2.0 * h * phi * sign[None, :, None]

"""Closed-form solutions the integrator is tested against (slow and obvious on purpose).

hit_and_stick     the mu -> 0 limit of the rigid shell, H(t) = max(0, h0 + hdot0 t)
                  (Theorem 3.2 (i), (iii)).
free_oscillator   the limit of xi after t0 = -h0/hdot0 for b(xi) = k xi / M:
                  xi'' + a b(xi) = 0, xi(t0) = 0, xi'(t0) = -hdot0 (Theorem 3.2 (iii)),
                  i.e. xi = (-hdot0 / w) sin(w (t - t0)), w = sqrt(a k / M) = sqrt(k / m).
inverse_gap       the rigid body without spring or far field in the drag D = c / h:

    hdd = -(mu c) hd / h   =>   hd = hdot0 - mu c log(h / h0)

(integrate once: d(hd)/dt = -mu c d(log h)/dt). With q0 = -hdot0 / (mu c) > 0
and u = log(h / h0), dt = dh / hd gives, by the substitution q = q0 + u,

    t(h) = (h0 / (mu c)) exp(-q0) [Ei(q0) - Ei(q0 + log(h / h0))],

Ei the exponential integral. h decreases to h_inf = h0 exp(-q0) as t -> inf
(Ei(q) ~ log q as q -> 0+): the 1/h drag stops the body without contact.
Here mu c is the drag per unit total mass, mu 𝒟 / (M + m) = mu c / (M + m).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import expi

from ..errors import check_positive

__all__ = ["free_oscillator", "hit_and_stick", "inverse_gap", "inverse_gap_time"]


def hit_and_stick(t, h0: float, hdot0: float) -> np.ndarray:
    """H(t) = max(0, h0 + hdot0 t) (Theorem 3.2).

    >>> hit_and_stick([0.0, 0.3, 1.0], 0.3, -0.5).tolist()
    [0.3, 0.15, 0.0]
    """
    return np.maximum(0.0, h0 + hdot0 * np.asarray(t, float))


def free_oscillator(t, h0: float, hdot0: float, k: float, m: float) -> np.ndarray:
    """The limit xi(t) of Theorem 3.2 (iii) for b = k xi / M: 0 before t0, then a sine."""
    t = np.asarray(t, float)
    t0, w = -h0 / hdot0, math.sqrt(k / m)
    return np.where(t <= t0, 0.0, (-hdot0 / w) * np.sin(w * (t - t0)))


def inverse_gap_time(h, h0: float, hdot0: float, mu_c: float) -> np.ndarray:
    """t(h) for hdd = -mu_c hd / h (closed form above); needs hdot0 < 0, h in (h_inf, h0]."""
    mu_c = check_positive("mu_c", mu_c)
    q0 = -hdot0 / mu_c
    q = q0 + np.log(np.asarray(h, float) / h0)
    return (h0 / mu_c) * math.exp(-q0) * (expi(q0) - expi(q))


def inverse_gap(t, h0: float, hdot0: float, mu_c: float) -> np.ndarray:
    """h(t) for hdd = -mu_c hd / h, by inverting ``inverse_gap_time`` in log h with brentq.

    >>> h = inverse_gap([0.0, 1.0], 0.3, -0.5, 0.1)
    >>> bool(h[0] == 0.3), bool(0.3 * math.exp(-5) < h[1] < 0.3)
    (True, True)
    """
    q0 = -hdot0 / check_positive("mu_c", mu_c)
    u_inf = -q0  # log(h_inf / h0)
    out = []
    for time_ in np.atleast_1d(np.asarray(t, float)):
        if time_ <= 0.0:
            out.append(h0)
            continue

        def residual(u, time_=time_):
            return float(inverse_gap_time(h0 * math.exp(u), h0, hdot0, mu_c)) - time_

        low = u_inf * (1.0 - 1e-15)
        while residual(low) < 0.0:  # t(h) -> inf at h_inf: move towards it until past time_
            low = u_inf + (low - u_inf) * 1e-3
        u = brentq(residual, low, 0.0, xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=500)
        out.append(h0 * math.exp(u))
    return np.array(out)

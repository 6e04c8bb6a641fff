"""
A drag table and its fit
========================

A drag table holds :math:`D(h, \\xi)` of a family of bodies on a grid, one FEM solve per
point with its error estimate, a near-contact power-law fit per :math:`\\xi`, and a smooth
interpolant for simulations. dragkit ships three; :func:`dragkit.load_table` loads one by
name (or path) and checks it against the sha256 recorded beside it.

Here the shipped ``sphere`` table (:math:`N = 3`, :math:`R = 1`, a single :math:`\\xi = 0`)
is evaluated between its nodes and compared with Brenner's exact drag, and its fit
:math:`D \\approx C h^{-p}` is set against the theory exponent :math:`p = 1`.
"""

import matplotlib.pyplot as plt
import numpy as np

import dragkit

table = dragkit.load_table("sphere")
h_lo, h_hi = table.h_range
print(f"gaps {h_lo:g} ... {h_hi:g}, {len(table.grid_h)} nodes")

# %%
# The interpolant between the nodes against the exact drag, and the table's own relative
# error estimate (interpolation plus propagated FEM error).
h = np.logspace(np.log10(h_lo), np.log10(h_hi), 400)
D = np.array([table(x, 0.0) for x in h])
exact = np.array([dragkit.brenner_drag(x) for x in h])
error = np.abs(D / exact - 1)
estimate = np.array([table.error_estimate(x, 0.0) for x in h])  # relative
print(f"largest relative error {error.max():.1e}; the estimate covers it at "
      f"{np.mean(estimate >= error):.0%} of the points")

assert np.all(estimate >= error), "the table's estimate must bound its true error"

# %%
# The near-contact fit recorded with the table (``dragkit fit sphere`` prints the same).
[fit] = table.fits  # one fit per xi
print(f"fit on {fit['h_min']:g} <= h <= {fit['h_max']:.3g}: D = {fit['C']:.4f} h^-{fit['p']:.5f}"
      f" + {fit['c3']:.3g}  (theory: p = {fit['p_theory']:g}; p - theory = "
      f"{fit['p_minus_theory']:.1e})")

# %%
# Left: :math:`D h`, which tends to the lubrication constant :math:`6\pi` as
# :math:`h \to 0`. Right: the interpolation error against its estimate; the nodes are
# marked.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
left.semilogx(h, D * h, "-", label="table")
left.semilogx(table.grid_h, table.D_grid[:, 0] * table.grid_h, "o", ms=3, label="nodes")
window = h <= fit["h_max"]
left.semilogx(h[window], (fit["C"] * h[window] ** -fit["p"] + fit["c3"]) * h[window], "-",
              lw=3, alpha=0.5, label="near-contact fit (its window)")
left.axhline(6 * np.pi, color="k", ls=":", label=r"$6\pi$")
left.set(xlabel="h / R", ylabel="D h", title="the shipped sphere table")
left.legend()
right.loglog(h, error, "-", label="|table / Brenner - 1|")
right.loglog(h, estimate, "--", label="table.error_estimate")
right.set(xlabel="h / R", ylabel="relative error", title="interpolation")
right.legend()
plt.show()

"""
Brenner's sphere
================

The drag of a sphere approaching a plane wall has an exact series solution (Brenner 1961),
:func:`dragkit.brenner_drag`. Here the finite-element drag :func:`dragkit.drag` is computed
at a few gaps and compared with it: the true relative error must stay below the solver's own
error estimate, which must stay below the requested ``rtol``.

Units: unit viscosity, unit approach speed, sphere radius :math:`R = 1`; the drag
coefficient :math:`D(h)` is the force divided by :math:`\\mu \\dot h`.
"""

import matplotlib.pyplot as plt
import numpy as np

import dragkit

gaps = np.logspace(-4, 0, 5)  # h / R
rtol = 1e-5  # requested relative accuracy of D

# %%
# One FEM solve per gap (``method="fem"``: the default "auto" gives a sphere to the boundary
# integrals, :func:`dragkit.drag`). Each result carries the drag, its absolute error estimate
# and the number of unknowns of the finest mesh.
results = [dragkit.drag("sphere", h, dim=3, rtol=rtol, method="fem") for h in gaps]
exact = np.array([dragkit.brenner_drag(h) for h in gaps])
D = np.array([r.D for r in results])
estimate = np.array([r.error_estimate for r in results]) / D
true_error = np.abs(D - exact) / exact

for h, r, e in zip(gaps, results, true_error):
    print(f"h = {h:7.1e}  D = {r.D:12.6f}  estimate {r.error_estimate / r.D:.1e}  "
          f"true error {e:.1e}  unknowns {r.dofs}")
assert all(true_error <= estimate) and all(estimate <= rtol)

# %%
# The drag against the exact one (left) and the relative errors (right). Near the wall the
# drag grows like :math:`6\pi R^2/h`, the lubrication limit.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
fine = np.logspace(-4, 0, 200)
left.loglog(fine, [dragkit.brenner_drag(h) for h in fine], "k-", label="Brenner (exact)")
left.loglog(gaps, D, "o", label="dragkit.drag")
left.loglog(fine, 6 * np.pi / fine, "k:", label=r"$6\pi R^2/h$")
left.set(xlabel="h / R", ylabel="D", title="drag of a sphere")
left.legend()
right.loglog(gaps, true_error, "o-", label="true error")
right.loglog(gaps, estimate, "s--", label="error estimate")
right.axhline(rtol, color="k", ls=":", label="rtol")
right.set(xlabel="h / R", ylabel="relative error", title="the accuracy contract")
right.legend()
plt.show()

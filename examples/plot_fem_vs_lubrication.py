"""
FEM against lubrication theory
==============================

Near contact, the Stokes drag of a body is dominated by the thin film under it, and Reynolds'
lubrication approximation (paper §2.3.2) gives it without a finite-element solve. For the
power body, whose lower surface is :math:`h + \\gamma |x|^{1+\\alpha}`, the drag tends to a
power law :math:`D \\sim h^{-p}` with the exponent of Theorems 2.3-2.4,
:math:`(1 - 3\\alpha)/(1 + \\alpha)` for :math:`N = 3`.

:func:`dragkit.compare_drag` solves the FEM drag on a range of gaps and sets it against the
lubrication drag of the body's own gap, the closed form of its local power law, and the
theory exponent.
"""

import matplotlib.pyplot as plt
import numpy as np

import dragkit

alpha, gamma = 2.0, 0.5  # the shape psi(x) = gamma |x|^(1 + alpha)
body = dragkit.PowerBody(alpha=alpha, gamma=gamma)

# %%
# Seven gaps from 1e-5 to 1e-1, at rtol 1e-4 (plenty for a slope).
comparison = dragkit.compare_drag(body, 3, 1e-5, 1e-1, 7, rtol=1e-4)
rows = comparison.rows
h = np.array([r.h for r in rows])
print(f"theory exponent {comparison.theory_exponent:.6f}, "
      f"fitted slope {comparison.fitted_slope:.6f} +- {comparison.fitted_slope_error:.1e}")
for r in rows:
    print(f"h = {r.h:7.1e}  D = {r.D:12.6g}  D/D_lub = {r.D / r.D_lub:.5f}  "
          f"local slope {r.slope:.5f}")

# Theorems 2.3-2.4: near contact the local slope is the theory exponent (the tests assert
# 1e-3 for h <= 1e-5).
assert abs(rows[0].slope - comparison.theory_exponent) < 1e-3

# %%
# Left: the drags. Right: the local slope :math:`d \log D / d \log h` of the FEM drag, with
# its error bar, approaching the theory exponent as :math:`h \to 0`; at larger gaps the
# body's outer shape and the far field take over.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
left.loglog(h, [r.D for r in rows], "o", label="FEM")
left.loglog(h, [r.D_lub for r in rows], "-", label="lubrication, own gap")
left.loglog(h, [r.D_lub_power_law for r in rows], "--", label="lubrication, power law")
left.set(xlabel="h", ylabel="D", title=rf"power body, $\alpha$ = {alpha:g}, N = 3")
left.legend()
right.errorbar(h, [r.slope for r in rows], yerr=[r.slope_error for r in rows], fmt="o-",
               label="FEM local slope")
right.axhline(comparison.theory_exponent, color="k", ls="--", label="theory exponent")
right.set(xscale="log", xlabel="h", ylabel=r"d log D / d log h", title="the exponent")
right.legend()
plt.show()

"""
Fig. 6 of the paper: the reduced model
======================================

The reduced model of §2.2.2: a shell of mass :math:`M` at gap :math:`h` carries an inner
mass :math:`m` on a spring of stiffness :math:`k` and elongation :math:`\\xi`,

.. math::

   M \\ddot h = -k\\xi - \\mu D(h, \\xi)\\,\\dot h, \\qquad m(\\ddot h - \\ddot\\xi) = k\\xi,

with the paper's drag law :math:`D = c_1 h^{-c_2\\xi - 3/2} + c_3`. The two shipped scenes
are the paper's §4.1: ``scenes/paper-rigid.toml`` (:math:`c_2 = 0`, the drag does not see
the deformation) and ``scenes/paper-deformable.toml`` (:math:`c_2 = 20`), each at five
viscosities :math:`\\mu = 10^{-1} \\dots 10^{-5}`. No finite-element solve is involved.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import dragkit

# the repository's root: this script runs from it or from examples/
ROOT = next(p for p in [Path.cwd(), *Path.cwd().parents] if (p / "scenes").is_dir())

# %%
# Load and run both scenes. Each run reports its minimal gap, whether it rebounded, and the
# residual of the energy identity of Proposition 3.1.
scenes = {name: dragkit.load_scene(ROOT / "scenes" / f"paper-{name}.toml")
          for name in ("rigid", "deformable")}
runs = {name: dragkit.simulate(scene) for name, scene in scenes.items()}
for name, results in runs.items():
    for r in results:
        print(f"{name:10s} mu = {r.mu:7.0e}  h_min = {r.h_min:.3e} at t = {r.t_min:.4f}  "
              f"rebound {r.rebound}  energy residual {r.energy_residual:.1e}")

# Theorem 3.2: the rigid shell does not rebound; Theorem 3.3: the deformable one does, at
# every viscosity. The energy identity holds to the integrator's tolerance.
assert not any(r.rebound for r in runs["rigid"]) and all(r.rebound for r in runs["deformable"])
assert all(r.energy_residual < 1e-6 for results in runs.values() for r in results)

# %%
# :math:`h(t)` of every run. Left, the rigid shell: as :math:`\mu \to 0` it converges to the
# hit-and-stick limit :math:`H(t) = \max(0, h_0 + \dot h_0 t)` (dashed) and stays at the
# wall. Right, the deformable shell: it leaves the wall for every :math:`\mu`, a rebound that
# survives the vanishing-viscosity limit (Theorem 3.3).
t = np.linspace(0.0, 2.0, 2001)
fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True, layout="constrained")
for ax, (name, results) in zip(axes, runs.items()):
    for r in results:
        ax.plot(t, r.sample(t)["h"], label=rf"$\mu$ = {r.mu:g}")
    p = results[0].problem
    ax.plot(t, np.maximum(0.0, p.h0 + p.hdot0 * t), "k--", lw=1, label="hit and stick")
    ax.set(xlabel="t", title=f"{name} shell")
axes[0].set_ylabel("h")
axes[1].legend(fontsize="small")
plt.show()

"""
The paper's full model at coarse resolution
===========================================

The full model of the paper's §2.1 and §4.2: an elastic neo-Hookean disk (:math:`N = 2`,
radius 0.2, density 1001, shear modulus 5e4) falls at 0.5 towards the bottom of a 0.8 x 0.8
box of viscous fluid (:math:`\\mu = 0.1`) and rebounds without touching it (Figs. 7-9 of the
paper). dragkit resolves the gap with a sharp interface: the fluid is meshed around the
solid's surface at every step.

The shipped scene ``scenes/fsi-paper.toml`` runs at resolution 1; here it runs at resolution
0, the coarse level of the tests, through the command line (``dragkit simulate``), which
writes every output file. With ``DRAGKIT_DOCS_FAST=1`` the shorter ``scenes/fsi-coarse.toml``
runs instead (the approach only). The benchmark's stored run at resolution 1
(``benchmarks/results/bench_fsi.json``) is shown beside it.
"""

import json
import os
import re
import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from dragkit.cli import main

ROOT = next(p for p in [Path.cwd(), *Path.cwd().parents] if (p / "scenes").is_dir())
FAST = os.environ.get("DRAGKIT_DOCS_FAST", "0") not in ("", "0")

# %%
# The scene at resolution 0, written beside the reduced-model scene that its ``[compare]``
# section names, in a scratch folder.
work = Path(tempfile.mkdtemp(prefix="dragkit-fsi-"))
if FAST:
    scene = work / "fsi-coarse.toml"
    shutil.copy(ROOT / "scenes" / "fsi-coarse.toml", scene)
else:
    scene = work / "fsi-paper-coarse.toml"
    text = (ROOT / "scenes" / "fsi-paper.toml").read_text()
    scene.write_text(re.sub(r"(?m)^resolution\s*=.*$", "resolution = 0", text))
    shutil.copy(ROOT / "scenes" / "paper-deformable.toml", work)

code = main(["simulate", str(scene), "--out", str(work / "out")])
assert code == 0, f"dragkit simulate exited with {code}"

# %%
# Every run writes ``RUN/series.csv`` (one row per accepted step) and ``SCENE.json`` (the
# run's summary, the same object as ``--json``).
[run] = json.loads((work / "out" / f"{scene.stem}.json").read_text())["runs"]
lines = (work / "out" / run["label"] / "series.csv").read_text().splitlines()
series = np.genfromtxt([line for line in lines if not line.startswith("#")], delimiter=",",
                       names=True)
stored = json.loads((ROOT / "benchmarks" / "results" / "bench_fsi.json").read_text())
for name, r in (("this run", run), ("stored, resolution 1", stored)):
    print(f"{name:22s} h_min = {r['h_min']:.4e} at t = {r['t_min']:.4f}, "
          f"rebound {r['rebound']}, steps {r['steps']}, "
          f"energy residual {r['energy_residual']:.1e}")

# The solid's rule conserves energy, so the balance closes to Newton's tolerance; the
# paper's ball comes back up without touching the wall.
assert run["energy_residual"] < 1e-8 and not run["unresolved"]
assert FAST or run["rebound"]

# %%
# Left: the minimal gap :math:`h(t)`. Right: the energies. The solid's integrator conserves
# energy exactly, so what the ball loses is the fluid's dissipation.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
left.semilogy(series["t"], series["h"])
left.set(xlabel="t", ylabel="h", title="the minimal gap")
for key in ("kinetic", "elastic", "dissipated"):
    right.plot(series["t"], series[key], label=key)
right.plot(series["t"], series["kinetic"] + series["elastic"] + series["dissipated"], "k:",
           label="sum")
right.set(xlabel="t", ylabel="energy", title="the energy balance")
right.legend()

# %%
# The paper's Figs. 7-9 as the run drew them from its own frames and series: the velocity
# magnitude and the interface moving down, at the rebound and moving up (Fig. 7); the
# pressure at the rebound and along the wall (Fig. 8); the exponent :math:`a` of the bottom's
# shape :math:`d_1 + |x|^a / (2R)` against the gap (Fig. 9).
for name in ("fig7-velocity", "fig8-pressure", "fig9-exponent"):
    figure = work / "out" / run["label"] / f"{name}.png"
    fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    ax.imshow(plt.imread(figure))
    ax.set_axis_off()
plt.show()

shutil.rmtree(work)

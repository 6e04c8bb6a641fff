"""
The accuracy-cost ladder
========================

What does an accurate drag cost? ``dragkit convergence`` solves the sphere at
:math:`h/R = 0.01` on nested meshes (the refinement ladder) and with the full solver at a
range of requested tolerances (the rtol ladder), against Brenner's exact drag, and writes
both as CSV files. This example reads the stored ladders in ``benchmarks/figures/`` (written
by ``python benchmarks/make_figures.py``) instead of recomputing them; the numbers are the
ones recorded on the machine that ran them.

Taylor-Hood P2/P1 elements make the drag, an energy, converge at order 4 in the mesh size:
about :math:`n^{-2}` in the number of unknowns :math:`n` of a 2D mesh.
"""

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

ROOT = next(p for p in [Path.cwd(), *Path.cwd().parents] if (p / "scenes").is_dir())
FIGURES = ROOT / "benchmarks" / "figures"


def read(path):
    """A dragkit CSV: '# key: value' comment lines, then a header and numbers."""
    lines = path.read_text().splitlines()
    meta = dict(line[1:].split(":", 1) for line in lines if line.startswith("#") and ":" in line)
    data = np.genfromtxt([line for line in lines if not line.startswith("#")], delimiter=",",
                         names=True)
    return {k.strip(): v.strip() for k, v in meta.items()}, data


# %%
# The refinement ladders of the sphere (N = 3, against Brenner) and the cylinder (N = 2,
# against Jeffrey and Onishi), and the observed orders between levels.
ladders = {}
for dim in (3, 2):
    meta, ladders[dim] = read(FIGURES / f"convergence-sphere-radius1-N{dim}-h0.01-ladder.csv")
    print(f"N = {dim} ({meta['reference']}): observed orders "
          + ", ".join(f"{o:.2f}" for o in ladders[dim]["observed_order"][1:]))

# %%
# The rtol ladder: what the full solver (three nested levels, Richardson value and estimate)
# costs per requested tolerance, and how its estimate and its true error compare with it.
meta, study = read(FIGURES / "convergence-sphere-radius1-N3-h0.01-rtol.csv")
for row in study:
    print(f"rtol {row['rtol']:.0e}: {row['unknowns']:.0f} unknowns, {row['seconds']:.2f} s, "
          f"estimate {row['error_estimate']:.1e}, true error {row['true_error']:.1e}")

# %%
# Left: error against size, with the order-4 slope. Right: the accuracy contract, the
# seconds of each solve written beside it.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.8), layout="constrained")
for dim, ladder in ladders.items():
    left.loglog(ladder["unknowns"], ladder["error"], "o-", label=f"ladder, N = {dim}")
n = np.array([ladder["unknowns"][0], ladder["unknowns"][-1]])
left.loglog(n, ladder["error"][0] * (n / n[0]) ** -2.0, "k:", label="order 4 (n$^{-2}$)")
left.loglog(study["unknowns"], study["true_error"], "s--", label="solver at rtol, N = 3")
left.set(xlabel="unknowns", ylabel="relative error", title="error against size")
left.legend(fontsize="small")
right.loglog(study["rtol"], study["true_error"], "o-", label="true error")
right.loglog(study["rtol"], study["error_estimate"], "s--", label="estimate (relative)")
right.loglog(study["rtol"], study["rtol"], "k:", label="rtol")
for rtol, error, seconds in zip(study["rtol"], study["true_error"], study["seconds"]):
    right.annotate(f"{seconds:.2g} s", (rtol, error), textcoords="offset points",
                   xytext=(4, -10), fontsize="x-small")
right.set(xlabel="requested rtol", ylabel="relative error", title="the accuracy contract")
right.legend(fontsize="small")
plt.show()

# %%
# The speed benchmark (``python benchmarks/bench_speed.py``) records single solves of the
# same sphere in ``benchmarks/results/speed.json``, with the machine it ran on: the
# seconds of a warm call at each tolerance, and the solver used.
speed = json.loads((ROOT / "benchmarks" / "results" / "speed.json").read_text())
print("speed.json:", speed.get("machine", "machine not recorded"))
for row in speed.get("new", {}).values():
    if "rtol" in row:
        print(f"  rtol {row['rtol']:.0e}: {row['unknowns']} unknowns, true error "
              f"{row['rel_error']:.1e}, {row['warm_wall']:.2f} s warm ({row['solver']})")

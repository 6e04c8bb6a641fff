"""Regenerate every figure (and its CSV) that the README shows: one command.

    python -m studies.make_figures            # all of them (about two minutes)

Writes benchmarks/figures/ (accuracy and cost of the drag solver and of the
reduced model), tables/figures/ (FEM against lubrication theory, the paper's
Fig. 5) and scenes/figures/fig6-rebound.png (the paper's Fig. 6). The
accuracy-cost plots contain wall times, so run this on an otherwise idle
machine.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from dragkit.cli import main as dragkit

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> None:
    print("dragkit", " ".join(args), flush=True)
    code = dragkit(list(args))
    if code != 0:
        raise SystemExit(f"dragkit {' '.join(args)} failed with exit code {code}")


def main() -> int:
    bench = str(ROOT / "benchmarks" / "figures")
    for dim in ("3", "2"):
        run("convergence", "--dim", dim, "--body", "sphere", "--h", "0.01", "--levels", "5",
            "--out", bench)
    run("convergence", "--scene", str(ROOT / "scenes" / "paper-deformable.toml"), "--out", bench)
    tables = str(ROOT / "tables" / "figures")
    run("compare", "--dim", "3", "--body", "power", "--alpha", "2", "--h-min", "1e-6",
        "--h-max", "1e-1", "--n", "11", "--rtol", "1e-6", "--out", tables)
    run("compare", "--dim", "3", "--body", "sphere", "--h-min", "1e-4", "--h-max", "1",
        "--n", "9", "--rtol", "1e-6", "--out", tables)
    run("figure", "drag-exponents", "--out", tables)

    from dragkit.ode.exact import hit_and_stick
    from dragkit.plots.rebound import figure_rebound

    # the figure draws from the CSV files `dragkit simulate --out` writes (its data)
    data = ROOT / "scenes" / "figures" / "fig6-data"
    files = {}
    for name in ("paper-rigid", "paper-deformable"):
        run("simulate", str(ROOT / "scenes" / f"{name}.toml"), "--out", str(data))
        files[name] = sorted(data.glob(f"{name}_run*.csv"))
    t = np.linspace(0.0, 2.0, 2001)
    path = figure_rebound(files["paper-rigid"], files["paper-deformable"],
                          ROOT / "scenes" / "figures" / "fig6-rebound.png",
                          references={r"$H(t) = \max(0, h_0 + \dot h_0 t)$":
                                      (t, hit_and_stick(t, 0.3, -0.5))})
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

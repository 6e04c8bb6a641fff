"""Rigid limit of the full model: G = 1e8 in the half-space against M h'' = -mu D(h) h'.

Same code path as the elastic runs (the stiff ball is still the neo-Hookean solid).
The elastic deflection mu U R^(3/2) / (G h^(5/2)) stays below ~1e-4 here (mu = 3).
Writes benchmarks/results/fsi_rigid.json: per resolution, the largest relative
difference of h(t) from the rigid model over the run and at t_end, steps, CPU seconds.

    python benchmarks/bench_fsi_rigid.py [--resolutions 0 1] [--dim 2]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from dragkit.fileio import write_json
from dragkit.fsi.control.driver import run
from dragkit.fsi.control.records import FSIParameters
from dragkit.testing.rigid_limit import rigid_asymptote, rigid_gap

OUT = Path(__file__).parent / "results" / "fsi_rigid.json"


def parameters(dim: int, resolution: int) -> FSIParameters:
    return FSIParameters(dim=dim, radius=0.2, rho_s=1001.0, G=1e8, nu=None, mu=3.0, rho_f=1.0,
                         container="half-space", width=None, height=None, gap0=0.04,
                         velocity0=-0.5, t_end=0.15, resolution=resolution)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--dim", type=int, default=2)
    args = parser.parse_args()
    rows = []
    for resolution in args.resolutions:
        p = parameters(args.dim, resolution)
        cpu = time.process_time()
        result = run(p)
        cpu = time.process_time() - cpu
        t = np.array([s.t for s in result.samples])
        h = np.array([s.h for s in result.samples])
        ref = rigid_gap(p.dim, p.radius, p.rho_s, p.mu, p.gap0, p.velocity0, t)
        rows.append(dict(
            resolution=resolution, status=result.status, steps=result.steps,
            cpu_seconds=cpu, wall_seconds=result.seconds, h_end=float(h[-1]),
            h_end_rigid=float(ref[-1]), h_end_error=float(h[-1] / ref[-1] - 1),
            h_error_max=float(np.max(np.abs(h / ref - 1))),
            h_inf_rigid=rigid_asymptote(p.dim, p.radius, p.rho_s, p.mu, p.gap0, p.velocity0),
            energy_residual=result.energy_residual))
        print(rows[-1], flush=True)
    old = json.loads(OUT.read_text())["runs"] if OUT.exists() else []  # keep other levels
    done = {row["resolution"] for row in rows}
    rows = sorted([r for r in old if r["resolution"] not in done] + rows,
                  key=lambda r: r["resolution"])
    write_json(OUT, {"dim": args.dim, "runs": rows})


if __name__ == "__main__":
    main()

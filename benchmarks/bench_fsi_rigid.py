"""Rigid limit of the full model: G = 1e8 in the half-space against M h'' = -mu D(h) h'.

Same code path as the elastic runs (the stiff ball is still the neo-Hookean solid).
The elastic deflection mu U R^(3/2) / (G h^(5/2)) stays below ~1e-4 here (mu = 3).
Writes benchmarks/results/fsi_rigid.json: per resolution, the largest relative
difference of h(t) from the rigid model over the run and at t_end, steps, CPU seconds
(the run: dragkit.testing.rigid_limit.stiff_ball_parameters). --quick: resolution 0 to
t = 0.01.

    python -m benchmarks.bench_fsi_rigid [--resolutions 0 1] [--dim 2] [--quick]
"""

from __future__ import annotations

import json
import time

import numpy as np

from dragkit.fsi.control.driver import run as run_fsi
from dragkit.testing.rigid_limit import rigid_asymptote, rigid_gap, stiff_ball_parameters

from . import harness

QUICK_T_END = 0.01  # --quick: a few steps


def options():
    parser = harness.parser(__doc__, "fsi_rigid.json")
    parser.add_argument("--resolutions", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--dim", type=int, default=2)
    return parser


def run(args) -> dict:
    rows = []
    for resolution in [0] if args.quick else args.resolutions:
        p = stiff_ball_parameters(args.dim, resolution, QUICK_T_END if args.quick else 0.15)
        cpu = time.process_time()
        result = run_fsi(p)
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
    out = args.out
    old = json.loads(out.read_text())["runs"] if out.exists() else []  # keep other levels
    done = {row["resolution"] for row in rows}
    rows = sorted([r for r in old if r["resolution"] not in done] + rows,
                  key=lambda r: r["resolution"])
    result = {"dim": args.dim, "runs": rows}
    harness.write_result(out, result)
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

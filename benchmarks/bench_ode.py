"""Benchmark of the reduced rebound model: the paper's §4.1 runs at rtol 1e-8.

The 10 runs are scenes/paper-rigid.toml and scenes/paper-deformable.toml (mu = 1e-1 ... 1e-5).
Each is timed at rtol 1e-8 (best of ``--repeat`` passes, the whole solve: probe, assembly,
integration, events, diagnostics) and compared with an rtol 1e-12 run of the same problem
(untimed): relative error in h_min, absolute error in the rebound instant t_rebound.

--quick: the rigid scene's runs, one pass each. Writes benchmarks/results/bench_ode.json.

Usage: python -m benchmarks.bench_ode [--repeat 3] [--rtol 1e-8] [--quick] [--json]
"""

from __future__ import annotations

import dataclasses
import time

from dragkit.ode import solve
from dragkit.scenes import load_scene

from . import harness

SCENES = harness.ROOT / "scenes"
REFERENCE_RTOL = 1e-12


def best_time(problem, repeat: int):
    """The fastest of ``repeat`` solves, and the time of the first (cold) one."""
    best, first = None, None
    for _ in range(max(repeat, 1)):
        result = solve(problem)
        first = result.seconds if first is None else first
        if best is None or result.seconds < best.seconds:
            best = result
    return best, first


def options():
    parser = harness.parser(__doc__, "bench_ode.json")
    parser.add_argument("--repeat", type=int, default=3, help="passes per run; the best counts")
    parser.add_argument("--rtol", type=float, default=1e-8)
    return parser


def run(args) -> dict:
    if args.quick:
        args.repeat = 1
    rows = []
    wall = time.perf_counter()
    for name in ("paper-rigid",) if args.quick else ("paper-rigid", "paper-deformable"):
        for problem in load_scene(SCENES / f"{name}.toml").problems:
            problem = dataclasses.replace(problem, rtol=args.rtol)
            run, first = best_time(problem, args.repeat)
            reference = solve(dataclasses.replace(problem, rtol=REFERENCE_RTOL))
            rows.append((name, problem.mu, run, reference, first))
    wall = time.perf_counter() - wall
    print(f"bench_ode: {harness.machine()}")
    print(f"rtol {args.rtol:g} (LSODA, solver rtol {rows[0][2].work['solver_rtol']:g}) against "
          f"rtol {REFERENCE_RTOL:g}; seconds = best of {args.repeat}")
    header = (f"{'model':<17}{'mu':>8}{'seconds':>9}{'nfev':>7}{'njev':>6}{'h_min':>14}"
              f"{'err h_min':>11}{'t_rebound':>11}{'err t_reb':>11}{'energy res':>12}")
    print(header)
    total = sum(row[2].seconds for row in rows)
    first_pass = sum(row[4] for row in rows)
    for name, mu, run, ref, _ in rows:
        error_h = abs(run.h_min / ref.h_min - 1.0)
        error_t = abs(run.t_rebound - ref.t_rebound)
        print(f"{name:<17}{mu:>8.0e}{run.seconds:>9.3f}{run.work['nfev']:>7d}"
              f"{run.work['njev']:>6d}{run.h_min:>14.6e}{error_h:>11.1e}{run.t_rebound:>11.6f}"
              f"{error_t:>11.1e}{run.energy_residual:>12.1e}")
    print(f"total seconds ({len(rows)} runs): {total:.3f} (best of {args.repeat}); first pass "
          f"{first_pass:.3f}   [whole benchmark with references and repeats: {wall:.1f} s]")
    result = {"ode": {
        "runs": len(rows), "total_seconds": round(total, 3),
        "first_pass_seconds": round(first_pass, 3),
        "max_err_h_min": max(abs(run.h_min / ref.h_min - 1.0) for _, _, run, ref, _ in rows),
        "max_err_t_rebound": max(abs(run.t_rebound - ref.t_rebound) for _, _, run, ref, _ in rows),
        "max_energy_residual": max(run.energy_residual for _, _, run, _, _ in rows),
    }}
    harness.write_result(args.out, result)
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

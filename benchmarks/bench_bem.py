"""Benchmark the boundary-integral solver (dragkit.bem) against the targets of issue 30.

Cases (N = 3; mu = 1, unit approach speed; true errors against Brenner's series):

    sphere h/R = 0.01, rtol 1e-6    in-tool <= 0.1 s, true error within the estimate
    sphere h/R = 0.01, rtol 1e-8    in-tool <= 0.3 s
    sphere h/R = 1e-5, rtol 1e-6    in-tool <= 0.3 s
    whole process: dragkit drag --dim 3 --body sphere --h 0.01 --rtol 1e-6   <= 0.8 s
    the 60 points of bench_table.py (alpha = 1 + xi, xi = 0, 0.5, 1; gamma = w = 0.5;
    20 gaps 1e-3 ... 1; rtol 1e-5) by the BEM, one job, in-tool        <= 2 s
    (the ladder of each point alone, dragkit.bem.bem_drag_record: the table's own build,
    sweep and fit included, is bench_table.py --jobs 1)

Every figure also records the CPU time of this process (less sensitive to a busy machine
than the wall time; BLAS threads would count double, so run with OMP_NUM_THREADS=1).

In-tool times are the best of REPEATS calls after a warm-up; the whole process the best
of REPEATS runs. Each figure records the 1-minute load average before it: above 1 (two
shared cores) the times are inflated. --quick: one repeat, 3 table points.

Run (on an otherwise idle machine): python -m benchmarks.bench_bem
"""

import os
import subprocess
import sys
import time

import numpy as np

from . import harness

REPEATS = 5  # best-of repetitions of each timing
# the command line of the issue, run as python -m dragkit.cli from this tree (the `dragkit`
# script runs whichever dragkit is installed; PYTHONPATH and cwd pin this one)
PROCESS = ["drag", "--dim", "3", "--body", "sphere", "--h", "0.01", "--rtol", "1e-6"]
CASES = ((0.01, 1e-6, 0.1), (0.01, 1e-8, 0.3), (1e-5, 1e-6, 0.3))  # (h/R, rtol, target s)
PROCESS_TARGET = 0.8  # seconds, imports included
TABLE_TARGET = 2.0  # seconds for the 60 points, one job


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _best(call, repeats: int):
    call()  # warm-up: imports, caches
    best, value = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        value = call()
        best = min(best, time.perf_counter() - start)
    return best, value


def sphere_cases(repeats: int) -> list[dict]:
    from dragkit.bem import bem_drag_record
    from dragkit.geometry import Sphere
    from dragkit.reference import brenner_drag

    rows = []
    for h, rtol, target in CASES:
        load = _load()
        seconds, record = _best(lambda h=h, rtol=rtol: bem_drag_record(Sphere(), h, 3, rtol),
                                repeats)
        true = abs(record["D"] / brenner_drag(h) - 1.0)
        estimate = record["error_estimate"] / record["D"]
        rows.append({"h": h, "rtol": rtol, "seconds": round(seconds, 4), "target_seconds": target,
                     "met": bool(seconds <= target and true <= estimate <= rtol),
                     "true_error": true, "estimate": estimate, "converged": record["converged"],
                     "nodes": [level[0] for level in record["bem_levels"]],
                     "load_before": load})
    return rows


def whole_process(repeats: int) -> dict:
    load = _load()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "dragkit.cli", *PROCESS], check=True,
                              capture_output=True, text=True, cwd=harness.ROOT,
                              env=os.environ | {"PYTHONPATH": str(harness.ROOT)})
        times.append(time.perf_counter() - start)
    method = done.stdout.split()[-2]  # the table's "method" column of the one row
    return {"command": "dragkit " + " ".join(PROCESS), "method": method,
            "seconds": round(min(times), 3),
            "target_seconds": PROCESS_TARGET, "met": min(times) <= PROCESS_TARGET,
            "load_before": load}


def table_points(quick: bool) -> dict:
    from dragkit.bem import bem_drag_record
    from dragkit.geometry import PowerBody

    load = _load()
    xis, hs = ((0.0,), np.geomspace(1e-2, 1.0, 3)) if quick else \
        ((0.0, 0.5, 1.0), np.geomspace(1e-3, 1.0, 20))
    start, cpu = time.perf_counter(), time.process_time()
    converged, worst = 0, 0.0
    for xi in xis:
        body = PowerBody(alpha=1.0 + xi, gamma=0.5, width=0.5)
        for h in hs:
            record = bem_drag_record(body, float(h), 3, 1e-5)
            converged += record["converged"]
            worst = max(worst, record["error_estimate"] / record["D"])
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    points = len(xis) * len(hs)
    return {"points": points, "rtol": 1e-5, "seconds": round(seconds, 2),
            "cpu_seconds": round(cpu, 2), "per_point_seconds": round(seconds / points, 4),
            "target_seconds": TABLE_TARGET, "met": points == 60 and seconds <= TABLE_TARGET,
            "converged": converged, "worst_estimate": worst, "load_before": load}


def options():
    return harness.parser(__doc__, "bem.json")


def run(args) -> dict:
    repeats = 1 if args.quick else REPEATS
    # the BLAS threads this process ran with (the docstring: 1 for a CPU time that counts once)
    threads = {name: os.environ.get(name, "default") for name in ("OMP_NUM_THREADS",
                                                                  "MKL_NUM_THREADS")}
    result = {"sphere": sphere_cases(repeats), "whole_process": whole_process(repeats),
              "table": table_points(args.quick), "threads": threads}
    harness.write_result(args.out, result)
    print(harness.json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

"""Benchmark a drag-table sweep from scratch: 60 points (20 h x 3 xi), N = 3, rtol 1e-5.

The family is the spec example of issue 4 (linear: alpha = 1 + xi, gamma = 0.5,
w = 0.5) at xi = 0, 0.5, 1 and 20 log-spaced gaps 1e-3 <= h <= 1. The table is
built in a temporary directory with an empty cache, so every point is solved.
Prints the wall time, the mean per point, the jobs, the machine and its load
average before the run (a busy machine makes the numbers meaningless).

--quick builds 3 points (3 h x 1 xi). Writes benchmarks/results/bench_table.json (every
build, and the speed-up with --speed-up).

Run (on an otherwise idle machine):

    python -m benchmarks.bench_table                    # --jobs 2
    python -m benchmarks.bench_table --speed-up         # 1 job, then --jobs, and the speed-up
    python -m benchmarks.bench_table --default-threads  # workers keep MKL/OpenMP's threads
"""

import json
import os
import resource
import tempfile
import time
import tomllib

from . import harness

GRID = {"xi": [0.0, 0.5, 1.0], "h_min": 1e-3, "h_max": 1.0, "n": 20}
QUICK_GRID = {"xi": [0.0], "h_min": 1e-2, "h_max": 1.0, "n": 3}


def build(jobs: int, default_threads: bool, grid: dict) -> dict:
    from dragkit.tables import build_table, parse_spec
    from dragkit.tables.spec import EXAMPLE
    from dragkit.tables.worker import WORKER_ENVIRONMENT

    if default_threads:  # the pool passes this dict to its workers' initializer
        WORKER_ENVIRONMENT.clear()

    data = tomllib.loads(EXAMPLE)  # the spec example of issue 4, on a 20 x 3 grid
    data["name"] = "bench"
    data["grid"] = grid
    spec = parse_spec(data)
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as directory:
        start = time.perf_counter()
        built = build_table(spec, directory, jobs=jobs)
        wall = time.perf_counter() - start
        with open(built.json_path) as handle:
            meta = json.load(handle)
        with open(built.csv_path) as handle:
            seconds = [float(line.split(",")[6]) for line in list(handle)[1:]]
    points = len(seconds)
    expected = len(grid["xi"]) * grid["n"]
    assert built.report.computed == points == expected and not built.problems, built.problems
    return {"jobs": jobs, "threads": "default" if default_threads else 1, "points": points,
            "wall_seconds": round(wall, 2),
            "wall_per_point": round(wall / points, 3),
            "solve_seconds_mean": round(sum(seconds) / points, 3),
            "load_average_before": round(load, 2),
            "fit_p": [round(f["p"], 4) for f in meta["fit"]["columns"]]}


def options():
    parser = harness.parser(__doc__, "bench_table.json", jobs=2)
    parser.add_argument("--speed-up", action="store_true",
                        help="build with 1 job first, then with --jobs, and give the speed-up")
    parser.add_argument("--default-threads", action="store_true",
                        help="do not limit the workers to one MKL/OpenMP thread")
    return parser


def run(args) -> dict:
    print(f"# {harness.machine()}", flush=True)
    grid = QUICK_GRID if args.quick else GRID
    results = []
    for jobs in [1, args.jobs] if args.speed_up else [args.jobs]:
        results.append(build(jobs, args.default_threads, grid))
        print(json.dumps(results[-1]), flush=True)
    speed_up = None
    if len(results) > 1:
        base = results[0]["wall_seconds"]
        speed_up = {r["jobs"]: round(base / r["wall_seconds"], 2) for r in results}
        print(json.dumps({"speed_up": speed_up}))
    # the workers are child processes: their peak counts too
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    result = {"table": results[-1] | {"peak_rss_children_mb": round(children, 1)}}
    harness.write_result(args.out, result | {"builds": results, "speed_up": speed_up})
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

"""Benchmark of the drag solver: the sphere at h/R = 0.01, and the cost against the gap.

For the sphere (N = 3) at h/R = 1e-2 and rtol 1e-4, 1e-5, 1e-6 it prints the
unknowns of the finest level, the wall seconds of a warm call (best of
--repeat; imports and MKL start-up excluded, they cost ~1 s once per process)
and the relative error against Brenner's exact drag. With --gaps it also times
rtol 1e-6 at h/R = 1, 1e-2, 1e-4, 1e-6 (gap independence).

Target (issue 2): relative error 1e-6 in <= 0.5 s on the 2-core machine. --quick: rtol
1e-4 once. Writes benchmarks/results/bench_drag.json.

Usage: python -m benchmarks.bench_drag [--repeat 3] [--gaps] [--quick] [--json]
"""

from __future__ import annotations

import time

from dragkit import drag
from dragkit.reference import reference_drag

from . import harness


def best_of(repeat: int, **kwargs):
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = drag("sphere", **kwargs)
        seconds = time.perf_counter() - t0
        if best is None or seconds < best[1]:
            best = (result, seconds)
    return best


def options():
    parser = harness.parser(__doc__, "bench_drag.json")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--gaps", action="store_true", help="also time rtol 1e-6 against h")
    return parser


def run(args) -> dict:
    print(f"# {harness.machine()}")
    drag("sphere", 0.01, dim=3, rtol=1e-3)  # warm-up: imports, MKL threads
    rows = {}
    print(f"{'case':28s} {'unknowns':>9s} {'seconds':>8s} {'rel. error':>10s} {'estimate':>9s}")
    cases = [(f"sphere h=1e-2 rtol={rtol:g}", 0.01, rtol) for rtol in (1e-4, 1e-5, 1e-6)]
    repeat = args.repeat
    if args.quick:
        cases, repeat = cases[:1], 1
    elif args.gaps:
        cases += [(f"sphere h={h:g} rtol=1e-6", h, 1e-6) for h in (1.0, 1e-4, 1e-6)]
    for label, h, rtol in cases:
        result, seconds = best_of(repeat, h=h, dim=3, rtol=rtol)
        exact = reference_drag(3, h)
        error = abs(result.D - exact) / exact
        rows[label] = dict(unknowns=result.dofs, seconds=round(seconds, 3), rel_error=error,
                           estimate=result.relative_error_estimate)
        print(f"{label:28s} {result.dofs:9d} {seconds:8.3f} {error:10.1e} "
              f"{result.relative_error_estimate:9.1e}", flush=True)
    result = {"drag": rows}
    harness.write_result(args.out, result)
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

"""The benchmark suite: every benchmark in a fresh process, one table of figures.

    python benchmarks/run_all.py      # about 2 minutes on an idle 2-core machine

Runs bench_drag.py (the sphere at h/R = 1e-2 and rtol 1e-6, and the cost
against the gap), bench_table.py (a 60-point table from an empty cache) and
bench_ode.py (the paper's 10 runs), each in its own interpreter so that its
peak memory (resident set size) is its own, and prints one table with the
targets of the issues. Wall times of warm calls exclude the start-up of the
interpreter, the imports and MKL (about 1 s per process), which is listed
separately.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from _common import RESULT_PREFIX, machine  # noqa: E402


def run(script: str, *args: str) -> tuple[dict, float]:
    start = time.perf_counter()
    out = subprocess.run([sys.executable, str(HERE / script), *args], capture_output=True,
                         text=True, check=True)
    wall = time.perf_counter() - start
    line = next(line for line in out.stdout.splitlines() if line.startswith(RESULT_PREFIX))
    return json.loads(line[len(RESULT_PREFIX):]), wall


def startup_seconds() -> float:
    """A cold process: interpreter, imports and the first (smallest) drag solve."""
    code = "from dragkit import drag; drag('sphere', 0.5, dim=3, rtol=1e-2)"
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> int:
    print(f"# {machine()}\n", flush=True)
    drag, _ = run("bench_drag.py", "--gaps")
    table, table_wall = run("bench_table.py")
    ode, _ = run("bench_ode.py")
    cases = drag["drag"]
    single = cases["sphere h=1e-2 rtol=1e-06"]
    near, far = cases["sphere h=0.0001 rtol=1e-6"], cases["sphere h=1 rtol=1e-6"]
    rows = [
        ("sphere h/R=1e-2, rtol 1e-6 (warm)", f"{single['seconds']:.3f} s",
         f"rel. error {single['rel_error']:.1e}, {single['unknowns']} unknowns",
         "1e-6 in <= 0.5 s", drag["peak_rss_mb"]),
        ("gap independence, rtol 1e-6", f"{near['seconds']:.3f} s at 1e-4",
         f"{far['seconds']:.3f} s at h/R = 1 ({near['seconds'] / far['seconds']:.2f}x); "
         f"{cases['sphere h=1e-06 rtol=1e-6']['seconds']:.3f} s at 1e-6", "-",
         drag["peak_rss_mb"]),
        ("60-point table, rtol 1e-5, 2 jobs", f"{table['table']['wall_seconds']:.1f} s",
         f"{table['table']['wall_per_point']:.3f} s/point", "<= 30 s",
         max(table["peak_rss_mb"], table["table"]["peak_rss_children_mb"])),
        ("paper's 10 ODE runs, rtol 1e-8", f"{ode['ode']['total_seconds']:.3f} s",
         f"max err h_min {ode['ode']['max_err_h_min']:.1e}, energy res. "
         f"{ode['ode']['max_energy_residual']:.1e}", "<= 1 s", ode["peak_rss_mb"]),
        ("cold start: interpreter + imports + a solve", f"{startup_seconds():.2f} s", "-", "-",
         float("nan")),
    ]
    widths = [max(len(str(row[i])) for row in rows) for i in range(4)]
    header = ("benchmark", "time", "accuracy / detail", "target")
    print("  ".join(h.ljust(w) for h, w in zip(header, widths)) + "  peak RSS")
    for row in rows:
        memory = "-" if row[4] != row[4] else f"{row[4]:.0f} MB"
        print("  ".join(str(c).ljust(w) for c, w in zip(row[:4], widths)) + f"  {memory}")
    print(f"\n(the table benchmark took {table_wall:.1f} s of wall time including start-up)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

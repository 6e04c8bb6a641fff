"""The benchmark suite: every benchmark of benchmarks/ in a fresh process, one table.

    python benchmarks/run_all.py --list                        # the benchmarks, one line each
    python benchmarks/run_all.py                               # all of them (hours: FSI runs)
    python benchmarks/run_all.py bench_drag bench_table bench_ode   # the 2-minute suite
    python benchmarks/run_all.py --quick                       # every code path, in seconds

A benchmark is a module of this folder with ``options()`` and ``run(args) -> dict``
(benchmarks/harness.py); it is registered by being here. Each runs as
``python -m benchmarks.NAME --json`` in its own interpreter (so that its peak memory, the
resident set size, is its own), with --quick passed on; its output is shown as it comes, and
its result line (``BENCHMARK-RESULT {...}``) is read back. The table at the end gives each
benchmark's exit status, wall time (including the interpreter's start-up, the imports and
MKL, about 1 s per process) and peak memory, and for bench_drag, bench_table and bench_ode
the targets of the issues.
"""

from __future__ import annotations

import argparse
import ast
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
NOT_BENCHMARKS = {"__init__", "harness", "run_all"}  # and the private helpers, _*.py
EXTRA = {"bench_drag": ["--gaps"]}  # options of the full suite (the gap-independence rows)


def registry() -> dict[str, str | None]:
    """Every module of benchmarks/ by name: its docstring's first line, or None when it has
    no ``run`` and ``options`` yet (listed as pending). Read without importing anything."""
    found = {}
    for path in sorted(HERE.glob("*.py")):
        if path.stem in NOT_BENCHMARKS or path.stem.startswith("_"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        functions = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
        doc = (ast.get_docstring(tree) or "").strip().splitlines()
        found[path.stem] = (doc[0] if doc else "") if {"run", "options"} <= functions else None
    return found


def run_one(name: str, extra: list[str]) -> tuple[dict | None, float, int]:
    """Run benchmark ``name`` in a fresh interpreter: its result, wall seconds, exit status."""
    from .harness import RESULT_PREFIX

    command = [sys.executable, "-m", f"benchmarks.{name}", *extra, "--json"]
    print(f"\n## {' '.join(['python', *command[1:]])}", flush=True)
    start, result = time.perf_counter(), None
    with subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True) as child:
        for line in child.stdout:
            if line.startswith(RESULT_PREFIX):
                result = json.loads(line[len(RESULT_PREFIX):])
            else:
                print(line, end="", flush=True)
    return result, time.perf_counter() - start, child.returncode


def target_rows(results: dict) -> list[tuple]:
    """The targets of the issues, for the benchmarks of the 2-minute suite that ran in full."""
    rows = []
    try:
        cases = results["bench_drag"]["drag"]
        single = cases["sphere h=1e-2 rtol=1e-06"]
        near, far = cases["sphere h=0.0001 rtol=1e-6"], cases["sphere h=1 rtol=1e-6"]
        rows += [("sphere h/R=1e-2, rtol 1e-6 (warm)", f"{single['seconds']:.3f} s",
                  f"rel. error {single['rel_error']:.1e}, {single['unknowns']} unknowns",
                  "1e-6 in <= 0.5 s"),
                 ("gap independence, rtol 1e-6", f"{near['seconds']:.3f} s at 1e-4",
                  f"{far['seconds']:.3f} s at h/R = 1 ({near['seconds'] / far['seconds']:.2f}x);"
                  f" {cases['sphere h=1e-06 rtol=1e-6']['seconds']:.3f} s at 1e-6", "-")]
    except KeyError:
        pass
    if "bench_table" in results and results["bench_table"]["table"]["points"] == 60:
        table = results["bench_table"]["table"]
        rows.append(("60-point table, rtol 1e-5, 2 jobs", f"{table['wall_seconds']:.1f} s",
                     f"{table['wall_per_point']:.3f} s/point", "<= 30 s"))
    if "bench_ode" in results and results["bench_ode"]["ode"]["runs"] == 10:
        ode = results["bench_ode"]["ode"]
        rows.append(("paper's 10 ODE runs, rtol 1e-8", f"{ode['total_seconds']:.3f} s",
                     f"max err h_min {ode['max_err_h_min']:.1e}, energy res. "
                     f"{ode['max_energy_residual']:.1e}", "<= 1 s"))
    return rows


def print_table(header: tuple, rows: list[tuple]) -> None:
    widths = [max(len(str(row[i])) for row in [header, *rows]) for i in range(len(header))]
    for row in [header, *rows]:
        print("  ".join(str(cell).ljust(width) for cell, width in zip(row, widths)).rstrip())


def main(argv: list[str] | None = None) -> int:
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("names", nargs="*", metavar="NAME", help="benchmarks (default: all)")
    options.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    options.add_argument("--quick", action="store_true", help="each in its quickest mode")
    args = options.parse_args(argv)
    known = registry()
    if args.list:
        for name, line in known.items():
            print(f"{name:24s} {line if line is not None else '(pending: no run(args) yet)'}")
        return 0
    unknown = [name for name in args.names if name not in known]
    if unknown:
        options.error(f"unknown benchmark(s) {', '.join(unknown)}; known: {', '.join(known)}")
    pending = [name for name in args.names or known if known[name] is None]
    names = [name for name in args.names or known if known[name] is not None]
    from .harness import machine

    print(f"# {machine()}", flush=True)
    results, rows = {}, []
    for name in names:
        extra = ["--quick"] if args.quick else EXTRA.get(name, [])
        result, wall, status = run_one(name, extra)
        if result is not None:
            results[name] = result
        memory = result.get("peak_rss_mb") if result else None
        rows.append((name, status, f"{wall:.1f} s", "-" if memory is None else f"{memory:.0f} MB"))
    print()
    print_table(("benchmark", "exit", "wall", "peak RSS"), rows)
    for name in pending:
        print(f"{name}: pending (no run(args) yet), not run")
    targets = target_rows(results)
    if targets:
        print()
        print_table(("measure", "time", "accuracy / detail", "target"), targets)
    return 1 if any(row[1] != 0 for row in rows) else 0


if __name__ == "__main__":
    if not __package__:  # python benchmarks/run_all.py: run as the module, from the root
        raise SystemExit(subprocess.call([sys.executable, "-m", "benchmarks.run_all",
                                          *sys.argv[1:]], cwd=ROOT))
    raise SystemExit(main())

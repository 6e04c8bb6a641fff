"""The benchmark harness: one parser, one results record, one way to run a benchmark.

A benchmark is a module of this package that defines

    options() -> argparse.ArgumentParser   harness.parser(...) plus its own flags
    run(args) -> dict                      the measurement; returns its result

and ends with ``raise SystemExit(harness.main(run, options()))``. Run one from the repository
root with ``python -m benchmarks.NAME [--quick] [--out PATH] [--jobs N] [--json]``, or any
number with ``python benchmarks/run_all.py [NAME ...] [--quick]`` (``--list`` lists them).

Every options parser has the four common flags:

    --out PATH   the results file (or folder) to write; by default in benchmarks/results,
                 and with --quick in out/benchmarks-quick (a smoke run never overwrites the
                 published numbers)
    --quick      the quickest mode (seconds): the harness and the code path, not the numbers
    --jobs N     worker processes, for the benchmarks that have workers
    --json       print the result as one line ``BENCHMARK-RESULT {...}`` (run_all.py reads it)

Every results file written through :func:`write_result` starts with the same provenance keys
(:func:`provenance`): ``machine``, ``date``, ``versions`` and ``command``, which the
documentation's Verification and Performance pages show (docs/_ext/dragkit_results.py).
A benchmark whose result has ``"ok": False`` exits with status 1; one given input that
dragkit refuses (an :class:`~dragkit.errors.InputError`: a scene, a level, an option) prints
that one line on stderr and exits with status 2, as the CLI does.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import sys
import time
from pathlib import Path

from dragkit.fileio import write_json

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
QUICK = ROOT / "out" / "benchmarks-quick"  # where --quick writes unless --out says otherwise
RESULT_PREFIX = "BENCHMARK-RESULT "  # run_all.py reads the line that starts with this


def parser(doc: str, out: str, *, jobs: int = 1) -> argparse.ArgumentParser:
    """The common options; ``out`` is the default results file or folder under RESULTS."""
    options = argparse.ArgumentParser(description=doc.strip().splitlines()[0],
                                      epilog=f"default --out: benchmarks/results/{out}")
    options.set_defaults(default_out=out)
    options.add_argument("--out", type=Path, default=None,
                         help=f"results file or folder (default benchmarks/results/{out}; "
                              "with --quick out/benchmarks-quick/...)")
    options.add_argument("--quick", action="store_true",
                         help="the quickest mode: seconds, to check the code path")
    options.add_argument("--jobs", type=int, default=jobs,
                         help=f"worker processes (default {jobs})")
    options.add_argument("--json", action="store_true",
                         help=f"print the result as one line '{RESULT_PREFIX}{{...}}'")
    return options


def parse(options: argparse.ArgumentParser, argv: list[str] | None = None):
    """Parse ``argv`` and resolve ``--out`` (its default depends on ``--quick``)."""
    args = options.parse_args(argv)
    if args.out is None:
        args.out = (QUICK if args.quick else RESULTS) / args.default_out
    return args


def main(run, options: argparse.ArgumentParser, argv: list[str] | None = None) -> int:
    """Run one benchmark as a program: parse, ``run(args)``, report; the exit status."""
    from dragkit.errors import InputError

    args = parse(options, argv)
    try:
        result = run(args)
    except InputError as error:
        options.exit(2, f"{options.prog}: error: {error}\n")
    if args.json:
        emit(result)
    return 0 if result.get("ok", True) else 1


def machine() -> dict:
    """The platform, the CPU count, the processor (its model name) and the memory."""
    processor = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                processor = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return {"platform": platform.platform(), "cpu_count": os.cpu_count(),
            "processor": processor, "memory_gib": round(memory, 1)}


def versions() -> dict:
    """Python, dragkit, numpy, scipy, scikit-fem, gmsh, and the sparse solver's version."""
    from dragkit.tables.io import versions as installed  # package metadata: no imports

    found = installed()
    pardiso = found.get("pypardiso")
    keep = ("python", "dragkit", "numpy", "scipy", "scikit-fem", "gmsh")
    return {name: found.get(name) for name in keep} | {
        "sparse_solver": f"pypardiso {pardiso}" if pardiso else "superlu"}


def command() -> list[str]:
    """The argv of this process, as it was typed (``python -m benchmarks.NAME ...``)."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    if spec is not None and spec.name:
        return ["python", "-m", spec.name, *sys.argv[1:]]
    return ["python", *sys.argv]


def provenance() -> dict:
    """The keys every results file records first: machine, date (UTC), versions, command."""
    date = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    return {"machine": machine(), "date": date, "versions": versions(), "command": command()}


def write_result(path: Path, data: dict) -> Path:
    """Write a results file: the provenance keys of this run, then the rest of ``data``."""
    record = provenance()
    write_json(path, record | {key: value for key, value in data.items() if key not in record})
    return path


def provenance_lines() -> dict[str, str]:
    """The provenance keys as one line each, for the ``# key: value`` head of a CSV file."""
    lines = {}
    for key, value in provenance().items():
        if isinstance(value, dict):
            value = ", ".join(f"{name} {item}" for name, item in value.items())
        lines[key] = " ".join(value) if isinstance(value, list) else str(value)
    return lines


def best_seconds(call, repeats: int, clock=time.perf_counter) -> float:
    """The shortest of ``repeats`` timings of ``call()`` by ``clock`` (wall time by default;
    time.process_time for CPU time)."""
    best = float("inf")
    for _ in range(repeats):
        start = clock()
        call()
        best = min(best, clock() - start)
    return best


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far, in MB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def emit(result: dict) -> None:
    """Print the machine-readable result line (with the peak memory) for run_all.py."""
    print(RESULT_PREFIX + json.dumps(result | {"peak_rss_mb": round(peak_rss_mb(), 1)},
                                     default=str), flush=True)

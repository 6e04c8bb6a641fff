"""Benchmark of issue 12 (fast by default): every target, the new code against the old.

    python -m benchmarks.bench_speed [--repeat 5] [--solver superlu] [--baseline DIR]
                                     [--out DIR] [--peer [PYTHON]] [--quick]

Targets (the sphere, N = 3, h/R = 0.01; SuperLU, the solver of the default install):

    rtol 1e-6, in-tool              <= 0.3 s     (`seconds` of `dragkit drag`)
    rtol 1e-6, whole process        <= 0.8 s     (interpreter, imports, solve, exit)
    rtol 1e-5, in-tool              <= 0.12 s
    assembly of ~36k unknowns       <= 0.05 s    (the finest level of the rtol 1e-6 ladder)

Every measurement runs in a fresh interpreter: in-tool times cold (the first call of
a process, as the CLI sees it) and warm (best of --repeat in one process), wall and
CPU seconds (``time.process_time``: the honest measure on a shared machine), split
into meshing, assembly and solves; the whole process as wall and CPU (user + sys) of
the child; the assembly alone (the vectorised one with a new and with a reused
pattern, against the scikit-fem reference forms, in the same process); the direct
solvers on the finest system. With --baseline DIR (a checkout of the old code, e.g.
``git archive main | tar -x -C DIR``) the same in-tool and whole-process runs use the
old code in the same session, and the table gives the ratios. With --peer [PYTHON] (an
interpreter with NGSolve: the ``bench`` extra) peer_ngsolve.py runs too. Writes
speed.json and speed.csv to --out (default benchmarks/results). --quick: one pass of each.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

from . import harness

ROOT = harness.ROOT

CASE = dict(body="sphere", h=0.01, dim=3)
TARGETS = {"in_tool_1e-06": 0.3, "whole_process_1e-06": 0.8, "in_tool_1e-05": 0.12,
           "assembly_36k": 0.05}


# ---- children: each runs in its own interpreter, prints one RESULT line ------------------

def child_in_tool(rtol: float, repeat: int, solver: str) -> dict:
    """Cold (first call) and warm (best of ``repeat``) in-tool times of drag()."""
    from dragkit import drag

    def timed():
        wall, cpu = time.perf_counter(), time.process_time()
        result = drag(CASE["body"], CASE["h"], dim=CASE["dim"], rtol=rtol, solver=solver)
        return result, time.perf_counter() - wall, time.process_time() - cpu

    cold, cold_wall, cold_cpu = timed()
    runs = [timed() for _ in range(repeat)]
    best, wall, cpu = min(runs, key=lambda run: run[2])
    from dragkit.reference import reference_drag

    exact = reference_drag(CASE["dim"], CASE["h"])
    return {
        "rtol": rtol, "solver": best.solver, "unknowns": best.dofs,
        "levels": [level.unknowns for level in best.levels],
        "cold_wall": cold_wall, "cold_cpu": cold_cpu, "cold_in_tool": cold.seconds,
        "warm_wall": min(run[1] for run in runs), "warm_cpu": cpu,
        "warm_wall_median": statistics.median(run[1] for run in runs),
        "mesh": best.seconds_mesh,
        "assembly": sum(level.seconds_assembly for level in best.levels),
        "solve": sum(level.seconds_solve for level in best.levels),
        "rel_error": abs(best.D - exact) / exact,
        "estimate": best.error_estimate / abs(best.D),
    }


def _finest_mesh(rtol: float):
    """The finest mesh of the rtol ladder for CASE (as the controller builds it)."""
    from dragkit import drag

    result = drag(CASE["body"], CASE["h"], dim=CASE["dim"], rtol=rtol, solver="superlu",
                  keep_solution=True)
    return result.solution.mesh


def child_assembly(rtol: float, repeat: int) -> dict:
    """The assembly alone on the finest level: vectorised (new / reused pattern), reference."""
    import numpy as np
    import scipy.sparse as sp
    from skfem import Basis, ElementTriP1, ElementTriP2

    from dragkit.stokes.assembly import INTORDER, assemble_stokes
    from dragkit.stokes.forms import divergence_blocks, velocity_blocks

    mesh = _finest_mesh(rtol)
    dim = CASE["dim"]

    def reference():
        basis = Basis(mesh, ElementTriP2(), intorder=INTORDER)
        pbasis = basis.with_element(ElementTriP1())
        a = {k: f.assemble(basis) for k, f in velocity_blocks(dim).items()}
        b = {k: f.assemble(basis, pbasis) for k, f in divergence_blocks(dim).items()}
        return sp.bmat([[a["a11"], a["a12"], b["b1"].T], [a["a12"].T, a["a22"], b["b2"].T],
                        [b["b1"], b["b2"], None]], format="csr")

    pattern = assemble_stokes(mesh, dim).pattern
    timings = {}
    for name, work in (("fast", lambda: assemble_stokes(mesh, dim).K),
                       ("fast_reused_pattern", lambda: assemble_stokes(mesh, dim, pattern).K),
                       ("reference", reference)):
        walls, cpus = [], []
        for _ in range(repeat):
            wall, cpu = time.perf_counter(), time.process_time()
            K = work()
            walls.append(time.perf_counter() - wall)
            cpus.append(time.process_time() - cpu)
        timings[name] = {"wall": min(walls), "cpu": min(cpus), "K": K}
    K_ref = timings["reference"].pop("K")
    difference = max(abs(timings[name].pop("K") - K_ref).max() / abs(K_ref).max()
                     for name in ("fast", "fast_reused_pattern"))
    return {"unknowns": int(K_ref.shape[0]), "rel_difference": float(difference),
            **{name: value for name, value in timings.items()}, "nnz": int(K_ref.nnz),
            "cells": int(mesh.nelements), "numpy": np.__version__}


def child_solvers(rtol: float, repeat: int) -> dict:
    """Each available direct solver on the condensed system of the finest level."""
    from dragkit.stokes import linear
    from dragkit.stokes import solve as stokes_solve

    systems = []
    original = stokes_solve.solve_reporting

    def capture(system, method="auto"):
        systems.append(system)
        return original(system, method)

    stokes_solve.solve_reporting = capture
    _finest_mesh(rtol)
    stokes_solve.solve_reporting = original
    system = systems[-1]
    rows = {}
    names = ["superlu"] + (["pardiso"] if linear.pardiso_available() else [])
    for name in names:
        walls, cpus = [], []
        for _ in range(repeat):
            wall, cpu = time.perf_counter(), time.process_time()
            linear.SOLVERS[name](system)
            walls.append(time.perf_counter() - wall)
            cpus.append(time.process_time() - cpu)
        rows[name] = {"wall": min(walls), "cpu": min(cpus)}
    return {"unknowns": int(system.K.shape[0]), "nnz": int(system.K.nnz), **rows}


CHILDREN = {"in_tool": child_in_tool, "assembly": child_assembly, "solvers": child_solvers}


# ---- the parent --------------------------------------------------------------------------

def run_child(tree: Path, name: str, **kwargs) -> dict:
    """A child in a fresh interpreter: dragkit from ``tree`` (first on the path), this
    harness from ROOT (an older tree's benchmarks/ is no package)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tree), str(ROOT)]))
    out = subprocess.run([sys.executable, "-m", "benchmarks.bench_speed", "--child", name,
                          "--kwargs", json.dumps(kwargs), "--json"], env=env,
                         capture_output=True, text=True, check=True, cwd=tree).stdout
    line = next(line for line in out.splitlines() if line.startswith(harness.RESULT_PREFIX))
    return json.loads(line[len(harness.RESULT_PREFIX):])


def whole_process(tree: Path, rtol: float, repeat: int, solver: str) -> dict:
    """`dragkit drag` in a fresh process: wall and CPU (user + sys) of the child."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    # what the `dragkit` console script runs
    command = [sys.executable, "-c", "import sys; from dragkit.cli import main; "
               "sys.exit(main(sys.argv[1:]))", "drag", "--dim", "3", "--body", "sphere",
               "--h", str(CASE["h"]), "--rtol", str(rtol), "--solver", solver, "--json"]
    walls, cpus, in_tool = [], [], []
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        out = subprocess.run(command, env=env, capture_output=True, text=True, check=True,
                             cwd=tree).stdout
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        in_tool.append(json.loads(out)[0]["seconds"])
    return {"wall": min(walls), "wall_median": statistics.median(walls), "cpu": min(cpus),
            "in_tool_cold": min(in_tool)}


def measure(tree: Path, repeat: int, solver: str) -> dict:
    return {
        "in_tool_1e-06": run_child(tree, "in_tool", rtol=1e-6, repeat=repeat, solver=solver),
        "in_tool_1e-05": run_child(tree, "in_tool", rtol=1e-5, repeat=repeat, solver=solver),
        "whole_process_1e-06": whole_process(tree, 1e-6, repeat, solver),
    }


def rows_of(result: dict) -> list[dict]:
    """One row per target: measured (wall, CPU), the baseline and the ratios."""
    new, old = result["new"], result.get("baseline")
    rows = []
    for key, label in (("in_tool_1e-06", "rtol 1e-6, in-tool (warm)"),
                       ("in_tool_1e-05", "rtol 1e-5, in-tool (warm)")):
        row = {"measure": label, "target_s": TARGETS[key], "wall_s": new[key]["warm_wall"],
               "cpu_s": new[key]["warm_cpu"], "cold_in_tool_s": new[key]["cold_in_tool"],
               "rel_error": new[key]["rel_error"]}
        if old:
            row |= {"old_wall_s": old[key]["warm_wall"], "old_cpu_s": old[key]["warm_cpu"],
                    "cpu_ratio_old_new": old[key]["warm_cpu"] / new[key]["warm_cpu"]}
        rows.append(row)
    key = "whole_process_1e-06"
    row = {"measure": "rtol 1e-6, whole process", "target_s": TARGETS[key],
           "wall_s": new[key]["wall"], "cpu_s": new[key]["cpu"]}
    if old:
        row |= {"old_wall_s": old[key]["wall"], "old_cpu_s": old[key]["cpu"],
                "cpu_ratio_old_new": old[key]["cpu"] / new[key]["cpu"]}
    rows.append(row)
    assembly = result["assembly"]
    rows.append({"measure": f"assembly of {assembly['unknowns']} unknowns (new pattern)",
                 "target_s": TARGETS["assembly_36k"], "wall_s": assembly["fast"]["wall"],
                 "cpu_s": assembly["fast"]["cpu"], "old_wall_s": assembly["reference"]["wall"],
                 "old_cpu_s": assembly["reference"]["cpu"],
                 "cpu_ratio_old_new": assembly["reference"]["cpu"] / assembly["fast"]["cpu"]})
    rows.append({"measure": "  the same, pattern reused", "target_s": TARGETS["assembly_36k"],
                 "wall_s": assembly["fast_reused_pattern"]["wall"],
                 "cpu_s": assembly["fast_reused_pattern"]["cpu"]})
    return rows


def write_outputs(out: Path, result: dict, rows: list[dict]) -> None:
    from dragkit.fileio import write_text

    out.mkdir(parents=True, exist_ok=True)
    harness.write_result(out / "speed.json", result)
    columns = ["measure", "target_s", "wall_s", "cpu_s", "cold_in_tool_s", "old_wall_s",
               "old_cpu_s", "cpu_ratio_old_new", "rel_error"]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(out / "speed.csv", buffer.getvalue())


def print_table(result: dict, rows: list[dict]) -> None:
    def cell(value, digits=3):
        return "-" if value is None else (f"{value:.{digits}f}" if isinstance(value, float)
                                          else str(value))

    print(f"{'measure':44s} {'target':>7s} {'wall':>7s} {'CPU':>7s} {'old CPU':>8s} "
          f"{'old/new':>8s}")
    for row in rows:
        ratio = row.get("cpu_ratio_old_new")
        print(f"{row['measure']:44s} {cell(row['target_s'], 2):>7s} {cell(row['wall_s']):>7s} "
              f"{cell(row['cpu_s']):>7s} {cell(row.get('old_cpu_s')):>8s} "
              f"{f'{ratio:.2f}x' if ratio else '-':>8s}")
    for key in ("in_tool_1e-06", "in_tool_1e-05"):
        new = result["new"][key]
        print(f"  {key}: levels {new['levels']}, split mesh {new['mesh']:.3f} s, assembly "
              f"{new['assembly']:.3f} s, solves {new['solve']:.3f} s (wall); true error "
              f"{new['rel_error']:.1e}, estimate {new['estimate']:.1e}; cold in-tool "
              f"{new['cold_in_tool']:.3f} s")
    solvers = result["solvers"]
    print(f"  direct solvers on the finest system ({solvers['unknowns']} unknowns): " + ", ".join(
        f"{name} {solvers[name]['cpu']:.3f} s CPU / {solvers[name]['wall']:.3f} s wall"
        for name in ("superlu", "pardiso") if name in solvers))
    print(f"  assembly: fast and reference agree to {result['assembly']['rel_difference']:.1e}")


def options():
    parser = harness.parser(__doc__, "")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--solver", default="superlu",
                        help="superlu: the default install (no extras); or auto/pardiso")
    parser.add_argument("--baseline", type=Path, help="a checkout of the old code")
    parser.add_argument("--peer", nargs="?", const=sys.executable, metavar="PYTHON",
                        help="run peer_ngsolve.py too (with PYTHON, default this one: "
                             "pip install -e '.[bench]')")
    parser.add_argument("--child", choices=sorted(CHILDREN), help=argparse.SUPPRESS)
    parser.add_argument("--kwargs", default="{}", help=argparse.SUPPRESS)
    return parser


def run(args) -> dict:
    if args.child:
        return CHILDREN[args.child](**json.loads(args.kwargs))
    if args.quick:
        args.repeat = 1
    print(f"# {harness.machine()}")
    load = os.getloadavg()
    print(f"# load average at the start: {load[0]:.1f} (on {os.cpu_count()} cores)", flush=True)
    result = {"load_average_start": load[0], "solver": args.solver,
              "new": measure(ROOT, args.repeat, args.solver)}
    if args.baseline:
        result["baseline"] = measure(args.baseline.resolve(), args.repeat, args.solver)
    result["assembly"] = run_child(ROOT, "assembly", rtol=1e-6, repeat=args.repeat)
    result["solvers"] = run_child(ROOT, "solvers", rtol=1e-6, repeat=min(args.repeat, 3))
    if args.peer:
        peer_json = args.out / "peer_ngsolve.json"
        args.out.mkdir(parents=True, exist_ok=True)
        subprocess.run([args.peer, "-m", "benchmarks.peer_ngsolve", "--inverse", "pardiso",
                        "--out", str(peer_json)], check=True, cwd=ROOT,
                       env=dict(os.environ, MKL_NUM_THREADS="1", OMP_NUM_THREADS="1"))
        result["peer"] = json.loads(peer_json.read_text())
    result["load_average_end"] = os.getloadavg()[0]
    rows = rows_of(result)
    print_table(result, rows)
    write_outputs(args.out, result, rows)
    print(f"# load average at the end: {result['load_average_end']:.1f}; wrote "
          f"{args.out / 'speed.json'} and speed.csv")
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

"""The coupled Newton solves near contact: how often they fail, why, and whether scaling the
solid's pressure would help (issue 28, item 5).

An earlier design of the full model stalled near contact on the plain pass: its residual at
the rounding floor, its increments alternating at 1e-7 to 1e-6 of R at the axis nodes, through
a soft mode in the solid's pressure. Near contact dt is small, so the solid's inertia 2 M / dt^2
dominates its displacement block, while the pressure's columns are ~ the cell size h and the
constraint rows ~ G h: the constraint's Schur complement is then ~1e-16 of the block's entries.
The proposed lever was a scaling of the solid's pressure unknowns and its volume constraint.

Each case runs a shipped sweep scene (bench_fsi_adapt's case of that name: only fluid.mu and
run.resolution set) to T_END, through the minimum gap, twice:

* ``plain``: the scheme as it is;
* ``scaled``: the same, with every coupled Jacobian factorized after scaling the solid's
  pressure columns and constraint rows so that both off-diagonal blocks have the largest entry
  of the displacement block (:func:`scaled_factorize`, a patch of this benchmark only; the
  increments are the same up to rounding).

Per case: the Newton solves and iterations, the failed solves with their step size and
message, the rejected steps by cause (the run's cost.rejected_by), h_min and the seconds.
A case is stored as soon as it ends; a rerun skips the stored cases (--fresh runs them again).

Usage: python -m benchmarks.bench_fsi_newton [--cases NAME ...] [--fresh]
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import time

import numpy as np
import scipy.sparse as sp

from dragkit.fsi.control import driver
from dragkit.fsi.io.scene import load_scene
from dragkit.fsi.numerics import coupled, stepper

from . import harness
from .bench_fsi_adapt import derived_scene

WORK = harness.ROOT / "out" / "benchmarks" / "fsi_newton"
T_END = 0.75  # past the minimum gap of both cases (t_min 0.65-0.7), before the way back
CASES = {f"{case}-{variant}": (case, variant)
         for case in ("n2-mu1e-3-r0", "n3-mu1e-3-r0") for variant in ("plain", "scaled")}


class _Solves:
    """Counts of the Newton solves of one run (a wrapper of stepper.solve_step)."""

    def __init__(self, scaled: bool):
        self.scaled, self.solves, self.iterations, self.failures = scaled, 0, 0, []
        self.blocks = None  # (displacements, pressures) among the kept unknowns, for scaling

    def __call__(self, solid, coupling, u_n, v_n, y0, dt, *args, **kwargs):
        keep = np.setdiff1d(np.arange(solid.n_unknowns), solid.fixed_dofs)
        moving = int(np.count_nonzero(keep < solid.n_displacement))
        self.blocks = (moving, keep.size - moving)
        try:
            result = _REAL_SOLVE(solid, coupling, u_n, v_n, y0, dt, *args, **kwargs)
        except coupled.StepError as error:
            self.failures.append({"dt": dt, "cause": error.cause, "message": str(error)})
            raise
        self.solves += 1
        self.iterations += result.iterations
        return result

    def factorize(self, K, reuse_analysis: bool = False):
        """The scaled variant's factorization (the plain one is coupled.factorize itself)."""
        return scaled_factorize(K, *self.blocks, reuse_analysis=reuse_analysis)


_REAL_SOLVE = stepper.solve_step
_REAL_FACTORIZE = coupled.factorize


def scaled_factorize(K, displacements: int, pressures: int, reuse_analysis: bool = False):
    """Factorize K with the solid's pressure columns and constraint rows (the kept unknowns
    [displacements, displacements + pressures)) scaled to the displacement block's largest
    entry; the returned solve undoes the scaling."""
    K = sp.csc_matrix(K, copy=True)
    start, stop = displacements, displacements + pressures
    uu = abs(K[:start, :start]).max()
    up, pu = abs(K[:start, start:stop]).max(), abs(K[start:stop, :start]).max()
    rows, columns = np.ones(K.shape[0]), np.ones(K.shape[0])
    rows[start:stop] = uu / pu if pu else 1.0
    columns[start:stop] = uu / up if up else 1.0
    K.data *= rows[K.indices] * np.repeat(columns, np.diff(K.indptr))  # the pattern kept
    raw = _REAL_FACTORIZE(K, reuse_analysis=reuse_analysis)
    return lambda b: columns * raw(rows * b)


@contextlib.contextmanager
def _patched(counter: _Solves):
    stepper.solve_step = counter
    if counter.scaled:
        coupled.factorize = counter.factorize
    try:
        yield
    finally:
        stepper.solve_step, coupled.factorize = _REAL_SOLVE, _REAL_FACTORIZE


def run_case(name: str, quick: bool = False) -> dict:
    case, variant = CASES[name]
    work = harness.QUICK / "fsi_newton" if quick else WORK
    (params,) = load_scene(derived_scene(case, work)).parameters
    params = dataclasses.replace(params, t_end=0.02 if quick else T_END,
                                 stop_after_restitution=False)
    counter = _Solves(scaled=variant == "scaled")
    wall, cpu = time.perf_counter(), time.process_time()
    with _patched(counter):
        result = driver.run(params)
    row = {"case": name, "adapt_case": case, "variant": variant, "mu": params.mu,
           "dim": params.dim, "resolution": params.resolution, "t_end": params.t_end,
           "status": result.status, "h_min": result.h_min, "t_min": result.t_min,
           "steps": result.steps, "newton_solves": counter.solves,
           "newton_iterations": counter.iterations, "failed_solves": counter.failures,
           "rejected": result.cost.get("rejected"),
           "rejected_by": result.cost.get("rejected_by"),
           "wall_seconds": time.perf_counter() - wall, "cpu_seconds": time.process_time() - cpu,
           "date": harness.provenance()["date"], "command": harness.command()}
    print(f"{name}: {result.status}; h_min {result.h_min:.6e}, {counter.solves} solves, "
          f"{counter.iterations} iterations, {len(counter.failures)} failed, "
          f"{row['cpu_seconds']:.0f} s CPU", flush=True)
    return row


def options():
    options = harness.parser(__doc__, "fsi_newton.json")
    options.add_argument("--cases", nargs="+", choices=tuple(CASES), default=list(CASES))
    options.add_argument("--fresh", action="store_true", help="run stored cases again")
    return options


def run(args) -> dict:
    rows = _stored_rows(args.out)
    for name in args.cases[:1] if args.quick else args.cases:
        if name in rows and not (args.fresh or args.quick):
            continue
        rows = _stored_rows(args.out) | {name: run_case(name, args.quick)}
        harness.write_result(args.out, {"runs": [rows[k] for k in CASES if k in rows],
                                        "comparison": comparison(rows)})
    return {"benchmark": "fsi-newton", "cases": list(rows)}


def comparison(rows: dict) -> list[dict]:
    """Per case with both variants: the scaled one's changes against the plain one."""
    found = []
    for case in dict.fromkeys(case for case, _ in CASES.values()):
        plain, scaled = rows.get(f"{case}-plain"), rows.get(f"{case}-scaled")
        if plain and scaled:
            found.append({"case": case,
                          "h_min_change": scaled["h_min"] / plain["h_min"] - 1.0,
                          "iterations": [plain["newton_iterations"], scaled["newton_iterations"]],
                          "failed": [len(plain["failed_solves"]), len(scaled["failed_solves"])]})
    return found


def _stored_rows(path) -> dict:
    if not path.is_file():
        return {}
    return {row["case"]: row for row in json.loads(path.read_text()).get("runs", [])}


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

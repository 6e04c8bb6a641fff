"""SuperLU against PARDISO on the full model's coupled Jacobians: where PARDISO should begin.

:mod:`dragkit.fsi.numerics.linear` gives the coupled Newton systems to SuperLU below
``PARDISO_ABOVE`` unknowns and to PARDISO above. PARDISO keeps its analysis (ordering,
matching, scaling) for a refactorization of the same pattern: within one Newton solve, and
from one step to the next on a moved mesh. SuperLU has no such split and pays a full
factorization every time.

Each case runs a shipped sweep scene (bench_fsi_adapt's case of that name) to ``T_END``,
through the first part of the contact, and keeps every ``EVERY``-th Jacobian that a Newton
solve factorizes, with whether the solve asked to reuse the analysis. On each kept matrix,
one thread, best of ``REPEATS``:

* ``superlu``: scipy's splu with COLAMD, as the module calls it;
* ``pardiso_fresh``: PARDISO's analysis and factorization (phases 12), the ordering the
  module chooses for the size;
* ``pardiso_refactor``: the numerical factorization alone on the held analysis (phase 22);
* one solve with each.

The summary gives, per case, the factorization seconds that the kept calls would take with
each threshold in ``THRESHOLDS`` (a call that asked for reuse is costed as a refactorization
under PARDISO, as a full factorization under SuperLU), and the smallest size from which a
fresh PARDISO factorization is faster than SuperLU on every kept matrix.

Usage: python -m benchmarks.bench_fsi_linear [--cases NAME ...]
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from dragkit.fsi.control import driver
from dragkit.fsi.io.scene import load_scene
from dragkit.fsi.numerics import coupled, linear

from . import harness
from ._fsi import QUICK_T_END
from .bench_fsi_adapt import derived_scene

WORK = harness.ROOT / "out" / "benchmarks" / "fsi_linear"
T_END = 0.66  # the approach and the first 0.06 of the contact (t = 0.6 at the initial speed)
EVERY = 15  # keep every 15th factorization (70-80 matrices per case)
REPEATS = 3
CASES = ("n2-mu1e-3-r0", "n3-mu1e-3-r0")
THRESHOLDS = (0, 1000, 1500, 2000, 3000, 6000)  # 6000: the module's threshold before this study


def _best(call) -> float:
    return harness.best_seconds(call, REPEATS)


def _kept_jacobians(name: str, quick: bool) -> tuple[list[tuple[sp.csr_matrix, bool]], dict]:
    """Run the case with coupled.factorize wrapped; the kept (matrix, reuse asked) pairs."""
    work = harness.QUICK / "fsi_linear" if quick else WORK
    (params,) = load_scene(derived_scene(name, work)).parameters
    params = dataclasses.replace(params, t_end=QUICK_T_END if quick else T_END,
                                 stop_after_restitution=False)
    real, kept, calls = coupled.factorize, [], [0]

    def keeping(K, reuse_analysis=False):
        calls[0] += 1
        if calls[0] % (1 if quick else EVERY) == 0:
            kept.append((sp.csr_matrix(K, copy=True), reuse_analysis))
        return real(K, reuse_analysis=reuse_analysis)

    coupled.factorize = keeping
    try:
        result = driver.run(params)
    finally:
        coupled.factorize = real
    return kept, {"status": result.status, "steps": result.steps, "factorizations": calls[0],
                  "t_end": params.t_end, "dim": params.dim, "mu": params.mu,
                  "resolution": params.resolution}


def time_matrix(K: sp.csr_matrix) -> dict:
    """The four timings of one matrix (seconds, best of REPEATS)."""
    A = sp.csr_matrix(K)
    A.sort_indices()
    b = np.random.default_rng(0).standard_normal(A.shape[0])
    lu = spla.splu(A.tocsc(), permc_spec="COLAMD")
    row = {"unknowns": A.shape[0], "nonzeros": A.nnz,
           "superlu": _best(lambda: spla.splu(A.tocsc(), permc_spec="COLAMD")),
           "superlu_solve": _best(lambda: lu.solve(b))}
    if linear._have_pardiso():
        phases = linear._pardiso_unsymmetric()

        def fresh():
            phases.pattern = None
            phases.factor(A, reuse_analysis=False)

        row["pardiso_fresh"] = _best(fresh)
        row["pardiso_refactor"] = _best(lambda: phases.factor(A, reuse_analysis=True))
        row["pardiso_solve"] = _best(lambda: phases.solve(A, b))
    return row


def summary(rows: list[dict]) -> dict:
    """Per threshold: the kept calls' factorization seconds; and the fresh crossover."""
    if not rows or "pardiso_fresh" not in rows[0]:
        return {}

    def cost(row, threshold):
        if row["unknowns"] < threshold:
            return row["superlu"]
        return row["pardiso_refactor"] if row["reuse_asked"] else row["pardiso_fresh"]

    sizes = sorted(row["unknowns"] for row in rows
                   if row["pardiso_fresh"] >= row["superlu"])
    return {"seconds_by_threshold": {str(t): sum(cost(row, t) for row in rows)
                                     for t in THRESHOLDS},
            "fresh_slower_up_to": sizes[-1] if sizes else None,
            "refactor_over_superlu_median": float(np.median(
                [row["pardiso_refactor"] / row["superlu"] for row in rows])),
            "fresh_over_superlu_median": float(np.median(
                [row["pardiso_fresh"] / row["superlu"] for row in rows])),
            "reuse_asked": sum(row["reuse_asked"] for row in rows), "kept": len(rows)}


def run_case(name: str, quick: bool = False) -> dict:
    kept, run = _kept_jacobians(name, quick)
    rows = [time_matrix(K) | {"reuse_asked": bool(reuse)} for K, reuse in kept]
    found = {"case": name, "run": run, "summary": summary(rows), "matrices": rows}
    print(f"{name}: {len(rows)} matrices of {run['factorizations']} factorizations, "
          f"{min(r['unknowns'] for r in rows)}-{max(r['unknowns'] for r in rows)} unknowns; "
          f"{found['summary'].get('seconds_by_threshold')}", flush=True)
    return found


def options():
    options = harness.parser(__doc__, "fsi_linear.json")
    options.add_argument("--cases", nargs="+", choices=CASES, default=list(CASES))
    return options


def run(args) -> dict:
    cases = [run_case(name, args.quick) for name in (args.cases[:1] if args.quick
                                                      else args.cases)]
    result = {"benchmark": "fsi-linear", "pardiso_above": linear.PARDISO_ABOVE,
              "every": EVERY, "repeats": REPEATS, "cases": cases}
    harness.write_result(args.out, result)
    return {"benchmark": "fsi-linear", "cases": [case["case"] for case in cases]}


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

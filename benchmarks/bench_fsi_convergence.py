"""Convergence of the full model over three levels of mesh and time step (issue 9, check 5).

The paper's run (§4.2: N = 2, box 0.8 x 0.8, R = 0.2, centre at 0.5, w = -0.5, rho_s =
1001, G = 5e4, mu = 0.1) at resolutions 0, 1, 2. A level halves the solid's mesh sizes
and the gap fraction of the step control, quarters the local error tolerance and refines
the fluid's size factor c (0.7, 0.5, 0.35). For each quantity q (h_min, t_min, the
restitution, and w_c(t_end)/|w_0| when the restitution is not reached) it reports the
observed order p = log2((q0 - q1) / (q1 - q2)) (nominally 2) and the error estimate
|q2 - q1| / (2^p - 1) of the finest level (with p = 2 when the levels are not monotone:
then the spread max - min over the levels, also reported, is the honest bound). Times:
wall_seconds is the run's own, summed over the segments of a resumed run (checkpoints);
cpu_seconds_this_process counts only what this process computed (not a reused run).
Writes benchmarks/results/fsi_convergence.json and fsi_convergence.csv.

--restitution runs each level on to t = 2, stopping once the ball is back at the initial gap
moving up (as the sweep's scenes do), so that the restitution is measured at every level.
--within-level also runs the first two levels with other frame times (SNAPSHOT_SETS: they
change only where the steps land) and reports the spread of each quantity within a level:
an order observed across levels means something only if that spread is smaller.
--damping alpha runs the damped midpoint rule (``run.damping``; results in
fsi_convergence_damped<alpha>.{csv,json}, its energy "damped" in the rows); --gap-fraction f
fixes the step rule's gap fraction at every level (``run.gap_fraction``), so that only the
meshes, the local error tolerance and the fluid's size factor are refined (suffix _gap<f>);
--geometry-tol g fixes the geometry iteration's tolerance at every level (``run.geometry_tol``,
suffix _geom<g>).
--surface-ladder runs the middle level again with the ball's bottom surface mesh (its edge
at the bottom point and its growth) of SURFACE_LADDER, level 1's halved once and twice,
nothing else changed (suffix _surface<k> of the checkpoints; "surface_ladder" in the JSON).
--out is the folder of the files and the checkpoints (default benchmarks/results). --quick:
level 0 three times (one run, then its checkpoint) to t = 0.02.

    python -m benchmarks.bench_fsi_convergence [--t-end 1.2 | --restitution] [--within-level]
                                               [--mu 0.1] [--dim 2] [--damping 0.05]
                                               [--gap-fraction 0.05] [--surface-ladder]
                                               [--geometry-tol 1e-3] [--quick]
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

from dragkit.fileio import write_text
from dragkit.fsi.control.driver import geometry_tolerance
from dragkit.fsi.control.driver import run as run_fsi
from dragkit.fsi.control.records import LEGACY_GEOMETRY_TOL, FSIParameters

from . import harness

SNAPSHOT_SETS = ((0.3, 0.5, 0.65, 0.7), (0.25, 0.45, 0.61, 0.69, 0.73))
# the ball's bottom surface (edge at the bottom point, growth) halved once and twice from level
# 1's own (2e-3 R = 4e-4 and 0.1, R = 0.2; dragkit.meshing.ball): those of levels 2 and 3
SURFACE_LADDER = ((2e-4, 0.05), (1e-4, 0.025))
QUANTITIES = ("h_min", "t_min", "restitution", "w_end")


def paper(resolution: int, t_end: float, mu: float, dim: int,
          restitution: bool = False, snapshot_times: tuple = (),
          damping: float = 0.0, gap_fraction: float | None = None,
          geometry_tol: float | None = None) -> FSIParameters:
    return FSIParameters(dim=dim, radius=0.2, rho_s=1001.0, G=5e4, nu=None, mu=mu, rho_f=1.0,
                         container="box", width=0.8, height=0.8, gap0=0.3, velocity0=-0.5,
                         t_end=t_end, resolution=resolution,
                         stop_after_restitution=restitution, snapshot_times=snapshot_times,
                         damping=damping, gap_fraction=gap_fraction, geometry_tol=geometry_tol)


def study(args, level: int, snapshot_times: tuple = (), **mesh) -> FSIParameters:
    """The paper's run at ``level`` with the command line's options (``mesh``: the ball's
    surface_size and surface_growth)."""
    return dataclasses.replace(paper(level, args.t_end, args.mu, args.dim, args.restitution,
                                     snapshot_times, args.damping, args.gap_fraction,
                                     args.geometry_tol), **mesh)


def checkpoint(out: Path, params: FSIParameters, tag: str, run: str = "") -> Path:
    """The checkpoint of one run. Its name carries the level's geometry tolerance when that
    is not the one of the runs made before it was a rule (LEGACY_GEOMETRY_TOL, whose
    checkpoints keep their names), so that a changed rule never reuses an old run; a
    tolerance given on the command line is in ``tag`` already."""
    tol = geometry_tolerance(params)
    geometry = "" if tol == LEGACY_GEOMETRY_TOL or params.geometry_tol else f"_geom{tol:g}"
    return out / f"fsi_convergence_{params.resolution}{tag}{geometry}{run}.ckpt"


def measure(params: FSIParameters, checkpoint: Path) -> dict:
    """One (resumable) run and its row."""
    cpu = time.process_time()
    r = run_fsi(params, checkpoint=checkpoint, resume=True)
    return dict(resolution=params.resolution, status=r.status, h_min=r.h_min, t_min=r.t_min,
                restitution=r.restitution,
                w_end=None if r.restitution is not None else r.samples[-1].w_c / 0.5,
                energy_residual=r.energy_residual, steps=r.steps, rejected=r.cost.get("rejected"),
                damped=r.energy.get("damped", 0.0), dissipated=r.energy["dissipated"],
                geometry_tol=r.geometry_tol,
                unknowns=max(s.unknowns for s in r.samples),
                cpu_seconds_this_process=time.process_time() - cpu, wall_seconds=r.seconds)


def spreads(rows: list[dict]) -> dict:
    """max - min of each quantity over ``rows`` (None where one is missing)."""
    out = {}
    for key in QUANTITIES:
        values = [row[key] for row in rows]
        out[key] = None if any(v is None for v in values) else max(values) - min(values)
    return out


def order(q0: float, q1: float, q2: float) -> tuple[float, float]:
    """Observed order and the finest level's error estimate (p = 2 if not monotone)."""
    d01, d12 = q0 - q1, q1 - q2
    if d12 != 0 and d01 / d12 > 1:
        p = math.log2(d01 / d12)
    else:
        p = float("nan")
    nominal = p if math.isfinite(p) else 2.0
    return p, abs(d12) / (2.0**nominal - 1.0)


def surface_ladder(args, tag: str, first: dict) -> list[dict]:
    """The middle level with the ball's bottom surface mesh of SURFACE_LADDER (the edge at
    the bottom point and its growth; the level's own mesh is the run ``first``): what the
    bottom surface mesh alone does to h_min."""
    level = args.levels[1]
    rows = [first | {"surface_size": None, "surface_growth": None}]
    for k, (size, growth) in enumerate(SURFACE_LADDER, start=1):
        params = study(args, level, surface_size=size, surface_growth=growth)
        rows.append(measure(params, checkpoint(args.out, params, tag, f"_surface{k}"))
                    | {"surface_size": size, "surface_growth": growth})
        print(rows[-1], flush=True)
    return rows


def options():
    parser = harness.parser(__doc__, "")
    parser.add_argument("--t-end", type=float, default=1.2)
    parser.add_argument("--mu", type=float, default=0.1)
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--levels", type=int, nargs=3, default=[0, 1, 2])
    parser.add_argument("--restitution", action="store_true",
                        help="run to t = 2, stopping back at the initial gap (sets --t-end 2)")
    parser.add_argument("--within-level", action="store_true",
                        help="also run the first two levels with other frame times")
    parser.add_argument("--damping", type=float, default=0.0,
                        help="alpha of the damped midpoint rule (default 0: energy-conserving)")
    parser.add_argument("--gap-fraction", type=float, default=None,
                        help="the step rule's gap fraction at every level (default: the "
                             "levels' own, 0.2, 0.1, 0.05): the mesh refined at a fixed step rule")
    parser.add_argument("--geometry-tol", type=float, default=None,
                        help="the geometry iteration's tolerance at every level (default: the "
                             "levels' own)")
    parser.add_argument("--surface-ladder", action="store_true",
                        help="also run the middle level with its ball's bottom surface mesh "
                             "halved once and twice (edge at the bottom and growth)")
    return parser


def run(args) -> dict:
    if args.restitution:
        args.t_end = 2.0
    if args.quick:
        args.t_end, args.levels = 0.02, [0, 0, 0]
    variant = (f"_damped{args.damping:g}" if args.damping else "") + \
        (f"_gap{args.gap_fraction:g}" if args.gap_fraction else "") + \
        (f"_geom{args.geometry_tol:g}" if args.geometry_tol else "")
    tag = ("_restitution" if args.restitution else "") + variant
    name = "fsi_convergence" + variant
    runs = []
    for level in args.levels:
        params = study(args, level)
        runs.append(measure(params, checkpoint(args.out, params, tag)))
        print(runs[-1], flush=True)
    summary = {}
    for key in QUANTITIES:
        values = [run_[key] for run_ in runs]
        if any(v is None for v in values):
            continue
        p, error = order(*values)
        summary[key] = {"values": values, "order": p, "error_estimate": error,
                        "spread": max(values) - min(values)}
    within = {}
    for level, first in zip(args.levels[:2] if args.within_level else [], runs):
        rows = [first]
        for k, times in enumerate(SNAPSHOT_SETS):
            params = study(args, level, times)
            rows.append(measure(params, checkpoint(args.out, params, tag, f"_frames{k}"))
                        | {"snapshot_times": list(times)})
        within[str(level)] = {"runs": rows, "spread": spreads(rows)}
        print(f"within level {level}: {within[str(level)]['spread']}", flush=True)
    ladder = surface_ladder(args, tag, runs[1]) if args.surface_ladder else []
    options_used = {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()}
    result = {"args": options_used, "runs": runs, "summary": summary, "within_level": within,
              "surface_ladder": ladder}
    harness.write_result(args.out / f"{name}.json", result)
    header = list(runs[0])
    lines = [",".join(header)] + [",".join(str(r[k]) for k in header) for r in runs]
    write_text(args.out / f"{name}.csv", "\n".join(lines) + "\n")
    print(summary)
    return result


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

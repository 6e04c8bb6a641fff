"""Is the full model's error estimate honest? Its ladder against runs finer than the ladder.

The estimate of ``dragkit simulate --rtol`` (dragkit.fsi.io.ladder: levels 0, 1, 2, and
level 1 again on another time grid, its retimed run) on two cases with a better answer than
the ladder's finest level:

* paper: the paper's §4.2 run (scenes/fsi-paper.toml: N = 2, R = 0.2, mu = 0.1), on to
  the restitution (t_end 2, stopping back at the initial gap), frames at t = 0.6, 0.7;
  the reference is the same run at level 3 (the finest);
* rigid: the stiff ball (G = 1e8, mu = 3, N = 2, half-space) from gap 0.3, no rebound;
  the reference is exact, the rigid model M h'' = -mu D(h) h' with Jeffrey-Onishi's drag
  (dragkit.testing.rigid_limit), for h at t_end (the run's h_min, at its last sample).

The scenes run as shipped, so with the resolution that follows the gap (run.adapt, the
default); ``paper-fixed`` is the paper's run on the levels' fixed meshes (adapt off). The
rigid case runs on fixed meshes (the API's default), ``rigid-adapt`` with run.adapt.
``--stored-reference`` takes the paper's level-3 values stored in the results file by an
earlier run (its date is kept beside them) instead of running level 3 again: any converged
finer run is a reference, whatever its mesh design.

Per case and result: the finest level's value, the estimated error, the distance to the
reference and their ratio (<= 1: honest); the cost of the ladder against one run at level
1. Checkpoints and finished runs go to --out's folder (resumable). Writes
benchmarks/results/fsi_ladder.json. --quick: the rigid case to t = 0.01 only.

    python -m benchmarks.bench_fsi_ladder [--cases paper rigid paper-fixed rigid-adapt] [--jobs 2]
        [--stored-reference] [--quick]
"""

from __future__ import annotations

import dataclasses
import json

from dragkit.fsi.io.ladder import DEFAULT_LEVELS, ladder_rows, ladder_scene
from dragkit.fsi.io.runs import simulate
from dragkit.fsi.io.scene import load_scene
from dragkit.testing.rigid_limit import rigid_gap, stiff_ball_parameters

from . import harness

QUICK_T_END = 0.01
COMPARED = ("h_min", "t_min", "restitution", "energy_lost", "h_axis", "t_axis")


def options():
    parser = harness.parser(__doc__, "fsi_ladder.json", jobs=2)
    parser.add_argument("--cases", nargs="+", default=["paper", "rigid"],
                        choices=["paper", "rigid", "paper-fixed", "rigid-adapt"])
    parser.add_argument("--stored-reference", action="store_true",
                        help="the paper's level-3 reference from the results file")
    return parser


def paper_scene(adapt: bool = True):
    scene = load_scene(harness.ROOT / "scenes" / "fsi-paper.toml")
    runs = tuple(dataclasses.replace(p, t_end=2.0, stop_after_restitution=True,
                                     snapshot_times=(0.6, 0.7), adapt=adapt)
                 for p in scene.parameters)
    return dataclasses.replace(scene, name="ladder-paper" if adapt else "ladder-paper-fixed",
                               parameters=runs)


def rigid_scene(t_end: float, adapt: bool = False):
    scene = paper_scene()
    params = dataclasses.replace(stiff_ball_parameters(2, 1, t_end=t_end), gap0=0.3,
                                 snapshot_times=(), adapt=adapt)
    return dataclasses.replace(scene, name="ladder-rigid-adapt" if adapt else "ladder-rigid",
                               parameters=(params,))


def run(args) -> dict:
    folder = args.out.parent / "fsi_ladder_runs"
    cases = {}
    for case in ["rigid"] if args.quick else args.cases:
        scene = {"paper": paper_scene, "paper-fixed": lambda: paper_scene(False),
                 "rigid-adapt": lambda: rigid_scene(0.3, adapt=True)}.get(
            case, lambda: rigid_scene(QUICK_T_END if args.quick else 0.3))()
        levels = (0, 1) if args.quick else DEFAULT_LEVELS
        runs = simulate(ladder_scene(scene, levels), folder, jobs=args.jobs, resume=True)
        (row,) = ladder_rows(scene, runs)  # with the retimed level's change in its floor
        reference = _reference(case, scene, runs, folder, args)
        cost = {run.label.removeprefix(f"{scene.name}_mu{scene.parameters[0].mu:g}_"):
                run.result.seconds for run in runs}
        cases[case] = {"levels": list(levels), "status": [run.result.status for run in runs],
                       "adapt": runs[-1].result.parameters.adapt,
                       "seconds": cost, "noise_scale": row["retimed"].get("noise_scale"),
                       "retimed_changes": row["retimed"]["changes"],
                       "results": _compared(row, reference)}
        print(case, cases[case], flush=True)
    stored = {} if args.quick else _stored(args.out)
    cases = stored.get("cases", {}) | cases  # keep the cases not run now
    honest = all(entry["ratio"] is None or entry["ratio"] <= 1.0
                 for case in cases.values() for entry in case["results"].values())
    result = {"cases": cases, "references": stored.get("references", {}),
              "ok": honest or args.quick}
    harness.write_result(args.out, result)
    return result


def _reference(case: str, scene, runs, folder, args) -> dict:
    """The better answer: the level-3 run (paper) or the exact rigid model (rigid)."""
    if case.startswith("rigid"):
        p = runs[-1].result.parameters
        (h_end,) = rigid_gap(p.dim, p.radius, p.rho_s, p.mu, p.gap0, p.velocity0, [p.t_end])
        return {"h_min": float(h_end)}
    from dragkit.fsi.io.output import summary

    if args.stored_reference:
        reference = _stored(args.out).get("references", {}).get("paper")
        if reference is None:
            raise SystemExit(f"--stored-reference: {args.out} holds no paper reference")
        return reference
    (finest,) = simulate(ladder_scene(scene, (3,)), folder, jobs=1, resume=True)
    return summary(finest.result)


def _stored(path) -> dict:
    return _migrated(json.loads(path.read_text())) if path.is_file() else {}


def _migrated(stored: dict) -> dict:
    """A results file from before run.adapt: its paper case (no ``adapt`` key) ran on fixed
    meshes, so it is the paper-fixed case, and its level-3 values are the stored reference
    (with the file's date)."""
    cases = dict(stored.get("cases", {}))
    paper = cases.get("paper")
    if paper is None or "adapt" in paper:
        return stored
    cases["paper-fixed"] = cases.pop("paper") | {"adapt": False}
    reference = {key: value["reference"] for key, value in paper["results"].items()}
    return stored | {"cases": cases, "references": {"paper": reference | {
        "date": stored.get("date"), "source": "the paper's run at level 3, fixed meshes"}}}


def _compared(row: dict, reference: dict) -> dict:
    out = {}
    for key in COMPARED:
        if key not in reference or reference[key] is None or row.get(key) is None:
            continue
        distance = abs(row[key] - reference[key])
        error = row.get(f"{key}_error")
        out[key] = {"value": row[key], "error": error, "order": row.get(f"{key}_order"),
                    "reference": reference[key], "distance": distance,
                    "ratio": distance / error if error else None}
    return out


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

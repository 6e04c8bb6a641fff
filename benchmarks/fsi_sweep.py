"""The full model's viscosity sweep in N = 2 and N = 3, and how h_min scales with mu.

Runs scenes/fsi-sweep.toml (N = 2) and scenes/fsi-sweep-3d.toml (N = 3), mu = 0.1, 0.03,
0.01, 3e-3, 1e-3 (and 3e-4 for N = 2), as shipped, in local worker processes (--jobs,
default 2). Writes per run h_min,
t_min, the restitution, the energy lost (dissipated over the initial energy), the exponent
a of the bottom fit at h_min, whether the gap went unresolved at the bottom, steps, remeshes
and seconds to benchmarks/results/fsi_sweep.csv, and per N how the minima scale with mu,
mechanism by mechanism (h_min, the axis gap h_axis and the rim minimum h_rim: local slopes
with their uncertainties, see ``scaling``) to benchmarks/results/fsi_sweep.json: trends to
read against the theory of their regime (the run's ``regime``: Hertzian, isoviscous-elastic
here), never a target. The Fig. 2 comparison of each sweep with the reduced model and the
restitution against the Stokes number (fsi-restitution-stokes.png, with the experiments'
correlation exp(-35/St)) are drawn as well.

--finished-only reports the runs that have ended (a result or a run folder, in any process;
an ended run with a checkpoint, such as an unresolved stop, is resumed to its end in a few steps)
without starting the others: the sweeps can run as separate processes and be tabulated
together. The run folders are not kept in the repository, so a run that has not ended here
keeps its row from the previous benchmarks/results/fsi_sweep.json (marked "carried", with
the machine line it was measured on, and the legacy geometry tolerance 1e-2 if the row records
none): the table accumulates over sessions and machines. Every row and the scaling's runs
carry each run's geometry tolerance. --quick: the first run of scenes/fsi-sweep.toml at
resolution 0 to t = 0.02, its table in out/benchmarks-quick/fsi.

--levels 0 1 2: the shipped sweep scenes alone, as shipped (the resolution that follows the
gap, run.adapt), every viscosity a ladder of those levels, so every row has its error: the
overnight benchmark of issue 28 (N = 3: five viscosities, three levels each). The dimensions
not given to --dims keep their rows of the previous table, marked carried, so that the two
ladders can run in separate sessions (--dims 2, then --dims 3); with --finished-only it
tabulates the viscosities whose levels have all ended, in any process, and runs nothing.

Usage: python -m benchmarks.fsi_sweep [--jobs 2] [--dims 2 3] [--fresh] [--finished-only]
       [--levels 0 1 2]
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
from pathlib import Path

import numpy as np

from dragkit.fileio import read_csv_table, write_csv_table
from dragkit.fsi.control import history
from dragkit.fsi.control.records import LEGACY_GEOMETRY_TOL
from dragkit.fsi.control.regime import legendre_restitution
from dragkit.fsi.io.figures import write_figures
from dragkit.fsi.io.ladder import ladder_rows, ladder_scene, levels_for, run_ladder
from dragkit.fsi.io.reduced_comparison import reduced_runs
from dragkit.fsi.io.runs import checkpoint_dir, ended, run_label, simulate, stored
from dragkit.fsi.io.scene import load_scene
from dragkit.plots.fsi_restitution import plot_restitution

from . import harness
from ._fsi import SCENES, is_real, parser, publish, quick_scene, results_dir, row

SCENE_OF_DIM = {2: "fsi-sweep.toml", 3: "fsi-sweep-3d.toml"}  # the shipped sweep scenes
COLUMNS = ["dim", "mu", "h_min", "t_min", "restitution", "energy_lost", "a_at_h_min",
           "unresolved", "unresolved_at_bottom", "rebound", "steps", "remeshes", "seconds",
           "seconds_per_step", "geometry_tol", "carried",
           # the minima by mechanism and the impact restitution (None in older rows)
           "x_min", "h_axis", "t_axis", "h_rim", "t_rim", "x_rim", "impact_restitution",
           # the run's regime (its "regime") and its own counterparts (its "measured")
           "reynolds", "stokes", "elastic_gap", "drainage_gap", "turning_gap",
           "hertz_indentation",
           "hertz_contact_radius", "hertz_contact_time", "hertz_peak_pressure", "flat_radius",
           "time_near_wall", "peak_film_pressure",
           # when the minimum's position reached, and last left, its outermost, and how the
           # gap rings in between, and where in that span the ball turns, with the gap then
           # over the span's lowest (dragkit.fsi.control.history.neck_plateau)
           "neck_arrival", "neck_departure", "neck_dips", "neck_wiggle", "neck_trend_lowest",
           "neck_turn", "neck_at_turn",
           # the level run again on another time grid, whose changes enter the noise floor
           # (dragkit.fsi.io.ladder.retimed; nan: none, the calibrated shares alone)
           "retimed_level"]


def neck_plateau(series: Path) -> dict:
    """:func:`dragkit.fsi.control.history.neck_plateau` of a run's series.csv (empty without
    the file: a run folder not kept here)."""
    if series is None or not series.is_file():
        return {}
    columns, _ = read_csv_table(series)
    return history.neck_plateau(columns["t"], columns["h"], columns["x_min"], columns["w_c"])


def scaling(rows: list[dict]) -> dict:
    """How each minimum scales with mu, mechanism by mechanism (issue 29): for h_min, the
    axis gap h_axis (the dimple's centre) and the rim minimum h_rim, the local slopes
    d log h / d log mu between neighbouring viscosities with their uncertainty (from the
    rows' KEY_error where a ladder gave one), and each run's ratio to the gap laws of the
    regime. No exponent is fitted over the sweep: the axis and the rim follow different laws
    in this Hertzian regime, and h_min passes from one to the other (see the module
    dragkit.fsi.control.regime)."""
    passed = {r["mu"]: r for r in rows if r["passed_minimum"] and r["mu"] > 0}
    return {key: _slopes(sorted(passed.values(), key=lambda r: r["mu"]), key)
            for key in MECHANISMS}


MECHANISMS = ("h_min", "h_axis", "h_rim")


def _slopes(rows: list[dict], key: str) -> dict:
    good = [r for r in rows if r.get(key) is not None and r[key] > 0]
    slopes = []
    for a, b in zip(good, good[1:]):
        span = math.log(b["mu"] / a["mu"])
        relative = [(r.get(f"{key}_error") or 0.0) / r[key] for r in (a, b)]
        slopes.append({"mu": [a["mu"], b["mu"]], "slope": math.log(b[key] / a[key]) / span,
                       "slope_error": math.hypot(*relative) / abs(span)
                       if any(relative) else None})
    out = {"n": len(good), "local_slopes": slopes,
           "runs": [{"mu": r["mu"], "scene": r["scene"], key: r[key],
                     f"{key}_error": r.get(f"{key}_error"),
                     # against the elastic gap of the run's regime (DSH's for N = 3, its
                     # plane-strain analogue for N = 2): constant where the gap follows
                     # that law's scaling, mu^(2/5) or mu^(1/2)
                     "over_elastic_gap": _over_gap(r, key, "elastic_gap"),
                     # against Stefan's squeeze film of the Hertz contact under the
                     # impact's impulse: constant where the gap drains as that flat, mu^(1/2)
                     "over_drainage_gap": _over_gap(r, key, "drainage_gap"),
                     # against the neck's scale when the contact's edge turns: constant
                     # where the rim's gap is set there, mu^(3/4)
                     "over_turning_gap": _over_gap(r, key, "turning_gap"),
                     # when the minimum came within the neck's plateau (0 its arrival at
                     # the rim, 1 its departure): ~1/2 where it is set as the edge turns
                     "in_neck_plateau": _in_plateau(r, TIME_OF[key]),
                     "carried": bool(r.get("carried"))} for r in good]}
    return out


TIME_OF = {"h_min": "t_min", "h_axis": "t_axis", "h_rim": "t_rim"}


def _in_plateau(row: dict, time_key: str) -> float | None:
    start, end, t = row.get("neck_arrival"), row.get("neck_departure"), row.get(time_key)
    return (t - start) / (end - start) if None not in (start, end, t) and end > start else None


def _over_gap(row: dict, key: str, gap_name: str) -> float | None:
    gap = (row.get("regime") or {}).get(gap_name)
    return row[key] / gap if gap else None


def _previous_rows(path: Path) -> dict:
    """The rows of an earlier fsi_sweep.json by (scene, mu), each with its machine line."""
    if not path.is_file():
        return {}
    table = json.loads(path.read_text())
    # a row from before the runs recorded their geometry tolerance had the legacy one; rows
    # from before the status "unresolved" named it "contact"
    return {(r["scene"], r["mu"]): {"machine": table.get("machine"),
                                    "geometry_tol": LEGACY_GEOMETRY_TOL} | _renamed(r)
            for r in table.get("runs", [])}


LEGACY_KEYS = {"contact": "unresolved", "bottom_contact": "unresolved_at_bottom"}


def _cell(row: dict, name: str) -> float:
    """The row's value of a column: its own, or its regime's or measured's; nan if none."""
    value = row.get(name)
    for nested in ("regime", "measured"):
        if value is None:
            value = (row.get(nested) or {}).get(name)
    return np.nan if value is None else float(value)


def _renamed(row: dict) -> dict:
    row = {LEGACY_KEYS.get(key, key): value for key, value in row.items()}
    if row.get("status") == "contact":  # the status of an unresolved gap, before it was named
        row["status"] = "unresolved"
    return row


def _ended_only(scene, out: Path, dim: int, previous: dict):
    """The scene with the viscosities whose runs have ended here (None if none has), and the
    previous rows of the others by mu."""
    kept = ended(scene, out)
    carried = {p.mu: previous[(scene.name, p.mu)] | {"carried": True}
               for p in scene.parameters
               if p not in kept and (scene.name, p.mu) in previous}
    missing = [p.mu for p in scene.parameters if p not in kept and p.mu not in carried]
    if carried:
        print(f"N = {dim}, {scene.name}: carried from the previous table: mu = {list(carried)}")
    if missing:
        print(f"N = {dim}, {scene.name}: not ended (left out): mu = {missing}")
    return (dataclasses.replace(scene, parameters=kept) if kept else None), carried


def _ladder_rows(dim: int, args, previous: dict) -> list[dict]:
    """The shipped sweep scene of ``dim`` (SCENE_OF_DIM), every viscosity a
    ladder of ``args.levels`` (independent runs over --jobs, resumable): one row each, the
    finest level's summary with KEY_error beside every estimated result. With
    --finished-only, the viscosities whose levels have all finished (their stored results,
    read while another process may run the others); the others keep their ladder row of
    ``previous`` (carried) or are left out."""
    scene = load_scene(SCENES / SCENE_OF_DIM[dim])
    levels = levels_for(None, args.levels)
    carried = []
    if args.finished_only:  # read, not run: another process may hold the other runs
        runs = stored(ladder_scene(scene, levels), args.out)
        done = {run.result.parameters for run in runs}
        complete = tuple(p for p in scene.parameters
                         if all(dataclasses.replace(p, resolution=k) in done for k in levels))
        # only rows that a ladder made (with "levels"): a single run of an earlier design
        # would stand in a ladder's table without its error
        kept = {p.mu: previous[(scene.name, p.mu)] for p in scene.parameters
                if p not in complete and "levels" in previous.get((scene.name, p.mu), {})}
        carried = [row | {"carried": True} for row in kept.values()]
        missing = [p.mu for p in scene.parameters if p not in complete and p.mu not in kept]
        if missing:
            print(f"N = {dim}, {scene.name}: ladder not ended (left out): mu = {missing}")
        scene = dataclasses.replace(scene, parameters=complete)
        found = ladder_rows(scene, runs)  # the complete viscosities' runs
    else:
        if is_real(args) and not args.fresh:  # the real core's runs, not a stand-in's
            adopt_retimed(scene, levels, args.out)
        runs, found = run_ladder(scene, levels, args.out, jobs=args.jobs,
                                 resume=not args.fresh, driver=args.driver)
    finest = {run.result.parameters.mu: run for run in runs
              if run.result.parameters.resolution == levels[-1]}
    reduced = _reduced_restitution(scene)
    rows = [r | {"dim": dim, "scene": scene.name,
                 "passed_minimum": finest[r["mu"]].result.passed_minimum,
                 "seconds_per_step": r["seconds"] / max(r["steps"], 1),
                 "reduced_restitution": reduced.get(r["mu"]),
                 "retimed_level": r["retimed"]["resolution"] if r["retimed"]["changes"]
                 else None}
            | neck_plateau(_series(finest[r["mu"]])) for r in found]
    return rows + carried


def adopt_retimed(scene, levels, out: Path) -> list[str]:
    """The ladder's retimed runs (dragkit.fsi.io.ladder.retimed) that benchmarks.
    bench_fsi_adapt has made as its "-frames" cases, the same parameters: their checkpoints
    are copied into the sweep's store, where the ladder resumes them (to their end, in no
    step when they had finished) rather than running them twice. The labels adopted; a run
    the store has already is left as it is."""
    from dragkit.fileio import atomic_path

    from .bench_fsi_adapt import frames_checkpoints

    ladder = ladder_scene(scene, levels)
    store = checkpoint_dir(ladder, out)
    sources = frames_checkpoints()
    adopted = []
    for params in ladder.retimed:
        label = run_label(ladder, params)
        if any((store / f"{label}{end}").exists() for end in (".done", ".ckpt")):
            continue
        source = sources.get(params)
        if source is not None:
            store.mkdir(parents=True, exist_ok=True)
            with atomic_path(store / f"{label}.ckpt") as tmp:
                shutil.copyfile(source, tmp)
            adopted.append(label)
            print(f"{label}: the checkpoint of {source.name} (bench_fsi_adapt), resumed")
    return adopted


def _single_rows(dim: int, args, previous: dict) -> list[dict]:
    """The shipped sweep scene of ``dim`` (SCENE_OF_DIM), one run per viscosity at its
    resolution (--quick: the quick scene): one row each, in the scene's order. With
    --finished-only, the runs that have ended, the others' rows of ``previous`` (carried)."""
    scene = listed = load_scene(SCENES / SCENE_OF_DIM[dim])
    if args.quick:
        scene = listed = quick_scene(scene)
    by_mu = {}
    if args.finished_only:
        scene, by_mu = _ended_only(scene, args.out, dim, previous)
    if scene is not None:
        runs = simulate(scene, args.out, jobs=args.jobs, resume=not args.fresh,
                        driver=args.driver)
        write_figures(scene, runs, args.out)
        publish(args, args.out / f"{scene.name}-fig2-h.png", f"{scene.name}-fig2-h.png")
        by_mu |= {run.result.parameters.mu: row(run) | {
            "dim": dim, "scene": scene.name, "passed_minimum": run.result.passed_minimum}
            for run in runs}
    return [by_mu[p.mu] for p in listed.parameters if p.mu in by_mu]


def _series(run) -> Path | None:
    return None if run.run_dir is None else Path(run.run_dir) / "series.csv"


def _reduced_restitution(scene) -> dict:
    """{mu: e} of the reduced model of the scene's [compare] section (the paper's §4.1 model,
    seconds), its centre-of-mass restitution at its h_ref (the initial gap, as the full
    model's ``restitution``); {} without a [compare] section."""
    if scene.reduced_scene is None or not scene.parameters:
        return {}
    runs = reduced_runs(scene.reduced_scene, [p.mu for p in scene.parameters])
    return {run.mu: run.restitution_cm for run in runs}


def options():
    options = parser(__doc__, jobs=2)
    options.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    options.add_argument("--levels", type=int, nargs="+", default=None,
                         help="the shipped sweep scenes only (run.adapt, no hand-tuned "
                              "scene), every viscosity a ladder of these resolutions, e.g. "
                              "0 1 2: rows with KEY_error (the overnight benchmark)")
    options.add_argument("--finished-only", action="store_true",
                         help="tabulate the finished runs only; run nothing")
    return options


def run(args) -> dict:
    rows, fits = [], {}
    ladder = bool(args.levels) and not args.quick
    previous = _previous_rows(results_dir(args) / "fsi_sweep.json") \
        if args.finished_only or ladder else {}
    for dim in [2] if args.quick else args.dims:
        dim_rows = (_ladder_rows if ladder else _single_rows)(dim, args, previous)
        fits[dim] = scaling(dim_rows)
        rows += dim_rows
    if ladder:  # the dimensions not laddered this time keep their rows, marked carried,
        # from the table as it is now: a ladder of the other dimension running in another
        # process may have written it since this one began
        latest = _previous_rows(results_dir(args) / "fsi_sweep.json")
        for dim in sorted({2, 3} - set(args.dims)):
            kept = [r | {"carried": True} for r in latest.values() if r["dim"] == dim]
            if kept:
                print(f"N = {dim}: {len(kept)} rows carried from the previous table")
                fits[dim] = scaling(kept)
                rows += kept
    rows = sorted(({"carried": False} | r for r in rows), key=lambda r: (r["dim"], -r["mu"]))
    columns = {name: np.array([_cell(r, name) for r in rows]) for name in COLUMNS}
    write_csv_table(results_dir(args) / "fsi_sweep.csv", columns, harness.provenance_lines())
    harness.write_result(results_dir(args) / "fsi_sweep.json", {
        "runs": rows, "fits": {str(d): f for d, f in fits.items()}})
    drawn = plot_restitution([{**r, "stokes": (r.get("regime") or {}).get("stokes")}
                              for r in rows], results_dir(args) / "fsi-restitution-stokes.png",
                             correlation=legendre_restitution)
    if drawn is not None:
        publish(args, drawn, "fsi-restitution-stokes.png")
    print(f"fsi_sweep: {harness.machine()}")
    print(f"{'N':>2}{'mu':>8}{'status':>9}{'h_min':>12}{'e':>8}{'lost':>8}{'a':>7}"
          f"{'bottom':>8}{'steps':>7}{'s/step':>8}{'geom tol':>9}  scene")
    for r in rows:
        e = f"{r['restitution']:.3f}" if r["restitution"] is not None else "-"
        a = f"{r['a_at_h_min']:.2f}" if r["a_at_h_min"] is not None else "-"
        print(f"{r['dim']:>2}{r['mu']:>8.0e}{r['status']:>9}{r['h_min']:>12.4e}{e:>8}"
              f"{r['energy_lost']:>8.3f}{a:>7}{str(r['unresolved_at_bottom']):>8}{r['steps']:>7}"
              f"{r['seconds_per_step']:>8.3f}{r['geometry_tol'] or math.nan:>9.0e}  "
              f"{r['scene']}{' (carried)' if r['carried'] else ''}")
    for dim, by_key in fits.items():
        for key, fit in by_key.items():
            slopes = ", ".join(f"{s['slope']:.2f}" for s in fit["local_slopes"]) or "none"
            print(f"N = {dim}, {key}: local slopes d log h / d log mu {slopes} "
                  f"({fit['n']} viscosities)")
    return {"benchmark": "fsi-sweep", "fits": fits,
            "failed": sum(not r["passed_minimum"] for r in rows),
            "ok": args.quick or all(r["passed_minimum"] for r in rows)}  # quick: no verdict


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

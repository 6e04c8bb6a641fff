"""``calibrate(scene, out)``: the reduced model derived from the full model's ball, end to end.

Stages and files (OUT is the output folder)::

    modal        OUT/modal.json              M, m, k, omega, the mode (issue 14.1)
    fsi          OUT/fsi/RUN/...              the full-model runs (dragkit.fsi.io.runs.simulate)
    tables       OUT/tables/NAME-mode.toml    the table spec of each family (14.2): a list
                 OUT/tables/NAME-mode/*.csv   family of profile bodies, one CSV each
                 OUT/tables/NAME-mode.csv     D(h, xi) (+ .json; resumable store)
                 OUT/tables/NAME-snapshots.*  the same for the FSI's interfaces
    verdict      OUT/law.json                 fits of the paper's law, linearity (14.3)
    comparison   OUT/NAME-derived.toml        the derived reduced-model scene (14.4; mode table)
                 OUT/NAME-derived-shapes.toml  ... with the table of the FSI's interfaces
                 OUT/comparison.csv, .json    h_min, t_min, rebound, restitution, distance
                 OUT/curves/MODEL_muMU.csv    h(t) of every model, for the figure

Every stage reuses what an earlier call computed (the table store, the runs'
checkpoints), so an interrupted calibration continues where it stopped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, SolverError, SpecError
from ..fileio import jsonable, write_json
from .family import (
    Snapshot,
    energy_bound,
    h_grid,
    mode_family,
    snapshot_family,
    write_spec,
    xi_grid,
)
from .law import verdict
from .modal import Reduction, ball_mode, reduce_mode
from .model_comparison import COMPARISON_COLUMNS, compare_runs, derived_scene_text, write_scene

__all__ = ["Calibration", "calibrate", "measured_xi_b", "read_fsi_scene", "snapshots_of"]

H_LOW_FACTOR = 0.5  # the table reaches down to this fraction of the smallest h_min
H_HIGH_FACTOR = 1.5  # ... and up to this multiple of the initial gap
XI_PAD = 0.1  # the xi range is the visited one widened by this share on each side
DEFAULT_H_MIN = 1e-4  # relative to R: the table's smallest gap without full-model runs


@dataclass
class Calibration:
    """What a calibration produced: the reduction, the tables, the verdict, the comparison."""

    reduction: Reduction
    tables: dict[str, Path] = field(default_factory=dict)
    unconverged: dict[str, int] = field(default_factory=dict)
    verdicts: dict[str, dict] = field(default_factory=dict)
    scene: Path | None = None
    rows: list[dict] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def read_fsi_scene(path: str | Path):
    """The FSI scene at ``path``; InputError unless it is a full-model scene with a ball."""
    from ..fsi.io.scene import parse_scene
    from ..specfile import read_toml

    data, _ = read_toml(path, "scene file", "see scenes/fsi-paper.toml")
    if data.get("model") != "fsi":
        raise SpecError(path, "model", "calibrate derives the reduced model from a full-model "
                        f"scene (model = \"fsi\"); got model = {data.get('model', 'reduced')!r}.")
    shape = data.get("body", {}).get("shape") if isinstance(data.get("body"), dict) else None
    if shape != "circle":
        raise SpecError(path, "body.shape", "calibrate needs a ball (shape = \"circle\": the "
                        f"disk or sphere of radius R whose modes it takes); got {shape!r}.")
    return parse_scene(data, path)


def measured_xi_b(samples, t: float, radius: float) -> float:
    """xi_b = R - (z_c - h) at time t (linear in the samples): the bottom's approach."""
    times = np.array([s.t for s in samples])
    gap = np.array([s.z_c - s.h for s in samples])
    return float(radius - np.interp(t, times, gap))


def snapshots_of(runs, radius: float) -> list[Snapshot]:
    """Every interface the runs kept (snapshot times and h_min), labelled by measured xi_b."""
    from ..fsi.control.diagnostics import curve_points

    found = []
    for run in runs:
        result = run.result if hasattr(run, "result") else run
        if not result.samples:
            continue
        shapes = dict(result.profiles)
        if result.profile_at_h_min is not None:
            shapes.setdefault(result.t_min, result.profile_at_h_min)
        for t, xz in sorted(shapes.items()):
            x, z = curve_points(xz)  # the P2 curve the fluid saw, not a spline of its nodes
            found.append(Snapshot(mu=result.parameters.mu, t=float(t), x=x, z=z,
                                  xi_b=measured_xi_b(result.samples, float(t), radius)))
    return found


def calibrate(scene_path, out_dir, *, mapping: str = "driving-point", rtol: float = 1e-4,
              n_h: int = 12, n_xi: int = 7, h_min: float | None = None, jobs: int = 1,
              with_fsi: bool = True, driver: str | None = None, paper_scene=None,
              fsi_level: int | None = None, progress=None) -> Calibration:
    """Derive the reduced model from the ball of an FSI scene and compare (module docstring).

    ``progress(stage, done, total)`` reports the table sweeps. ``driver``: the
    full model's time driver ("module:function"; default dragkit.fsi.control.driver:run).
    ``fsi_level``: the full-model runs are the ladder's runs at that level (labels ``_rK``,
    those of ``benchmarks/fsi_sweep.py --levels``, reused where they ended), not the
    scene's single runs at its own resolution. The modal reduction stays on the scene's
    own ball mesh.
    Raises InputError/SpecError for bad input (exit 2), SolverError when the full
    model cannot run or no run finished (exit 1).
    """
    from ..fsi.io.ladder import is_level

    scene = read_fsi_scene(scene_path)
    if fsi_level is not None and not is_level(fsi_level):
        raise InputError(f"`fsi_level` must be a ladder level 0 ... 3, or None for the "
                         f"scene's own runs; got {fsi_level!r}.")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = scene.parameters[0]
    reduction = reduce_mode(ball_mode(base.dim, base.radius, base.rho_s, base.G,
                                      base.resolution, size_bottom=base.surface_size,
                                      growth=base.surface_growth), mapping)
    report = Calibration(reduction=reduction)
    write_json(out / "modal.json", reduction.as_dict())
    runs = _fsi_runs(scene, out, driver, jobs, fsi_level) if with_fsi else []
    h, xi = _grid(report, runs, base, h_min, n_h, n_xi)
    families = {"mode": mode_family(reduction, xi)}
    if with_fsi:
        families["snapshots"], dropped = snapshot_family(reduction,
                                                         snapshots_of(runs, base.radius))
        report.notes += dropped
    for kind, family in families.items():
        _table(report, scene, out, kind, family, h, rtol, jobs, progress)
    _compare(report, scene, out, runs, paper_scene)
    write_json(out / "law.json", jsonable(report.verdicts))
    return report


def _fsi_runs(scene, out: Path, driver: str | None, jobs: int, level: int | None) -> list:
    from ..fsi.io.ladder import ladder_scene
    from ..fsi.io.runs import simulate
    from ..fsi.io.worker import DRIVER, resolve_driver

    if level is not None:
        scene = ladder_scene(scene, [level])
    driver = driver or DRIVER
    try:
        resolve_driver(driver)
    except (ImportError, AttributeError) as problem:
        raise SolverError(f"the full model's driver {driver} is not available ({problem}); "
                          "calibrate with --without-fsi for the modal reduction and the "
                          "mode-shape table alone.") from None
    runs = simulate(scene, out / "fsi", jobs=jobs, resume=True, driver=driver)
    # a run that stopped at the lid of the box after its rebound (the restitution measured)
    # has passed the bottom's h_min: its approach and rebound are data here
    done = [run for run in runs if run.result.passed_minimum and run.result.parameters.mu > 0]
    if not done:
        reasons = "; ".join(f"{run.label}: {run.result.message}" for run in runs)
        raise SolverError(f"no full-model run with a fluid finished ({reasons}).")
    return done


def _grid(report: Calibration, runs, base, h_min, n_h: int, n_xi: int):
    """The (h, xi) range the full model visits (or the energy bound, without runs)."""
    scale = report.reduction.xi_per_xi_b
    bound = energy_bound(report.reduction, base.velocity0)
    if runs:
        samples = [s for run in runs for s in run.result.samples]
        xi_b = np.array([base.radius - (s.z_c - s.h) for s in samples])
        low, high = scale * xi_b.min(), scale * xi_b.max()
        pad = XI_PAD * (high - low)
        xi_lo, xi_hi = min(low - pad, 0.0), max(high + pad, 0.0)
        h_lo = H_LOW_FACTOR * min(run.result.h_min for run in runs)
        h_hi = H_HIGH_FACTOR * max(max(s.h for s in samples), base.gap0)
    else:
        xi_lo, xi_hi = -bound, bound
        h_lo, h_hi = (h_min or DEFAULT_H_MIN * base.radius), H_HIGH_FACTOR * base.gap0
        report.notes.append(f"no full-model runs: xi spans the energy bound +-{bound:.6g} and "
                            f"h starts at {h_lo:.3g}")
    if h_min is not None:
        h_lo = h_min
    return h_grid(h_lo, h_hi, n_h), xi_grid(xi_lo, xi_hi, n_xi)


def _table(report, scene, out: Path, kind: str, family, h, rtol, jobs, progress) -> None:
    from ..tables import build_table, read_table
    from ..tables.spec import load_spec

    name = f"{scene.name}-{kind}"
    notify = (lambda done, total: progress(name, done, total)) if progress else None
    while True:
        spec = load_spec(write_spec(out / "tables" / f"{name}.toml", name,
                                    scene.parameters[0].dim, family, h, rtol))
        built = build_table(spec, out / "tables", jobs=jobs, progress=notify)
        # a member with a failed point (no D at all) cannot be tabulated: drop it, say why,
        # and rebuild from the cache (a D(h, xi) table needs every point of its grid)
        failed = [p for p in built.problems if p.get("failed")]
        if not failed:
            break
        reasons = _failures_by_member(family, failed)
        kept = tuple(member for member in family if member[0] not in reasons)
        if not reasons or len(kept) < 2:
            raise SolverError(f"the {kind} table needs two members whose drags all succeed; "
                              f"failed: {'; '.join(sorted({p['message'] for p in failed}))}.")
        report.notes += [f"{kind} member {body.name} (xi = {value:.6g}) dropped: a drag failed "
                         f"({reasons[value]})" for value, body in family if value in reasons]
        family = kept
    report.tables[kind] = built.csv_path
    report.unconverged[kind] = len(built.problems)
    report.files += [built.csv_path, built.json_path]
    columns = read_table(built.csv_path)
    report.verdicts[kind] = verdict({k: columns[k] for k in ("h", "xi", "D", "error_estimate")})


def _failures_by_member(family, failed: list[dict]) -> dict[float, str]:
    """xi of each member with a failed point -> that (first) failure's message."""
    reasons: dict[float, str] = {}
    for problem in failed:
        for value, _ in family:
            if math.isclose(float(problem["xi"]), value, rel_tol=1e-9):
                reasons.setdefault(value, problem["message"])
    return reasons


def _compare(report: Calibration, scene, out: Path, runs, paper_scene) -> None:
    from ..fsi.io.reduced_comparison import reduced_curve, reduced_runs
    from ..ode import simulate
    from ..scenes import load_scene

    base = scene.parameters[0]
    mus = sorted({p.mu for p in scene.parameters if p.mu > 0}, reverse=True)
    if not mus:
        raise InputError(f"{scene.path}: every viscosity is 0 (vacuum); the comparison needs "
                         "runs with a fluid (fluid.mu > 0).")
    reduced = {}
    for kind, model in (("mode", "derived"), ("snapshots", "derived-shapes")):
        if kind not in report.tables:
            continue
        suffix = "" if kind == "mode" else "-shapes"
        text = derived_scene_text(report.reduction, str(report.tables[kind].relative_to(out)),
                                  base, mus, f"derived from {scene.name} "
                                  f"({report.reduction.mapping}, {kind} table)", base.body_force)
        path = write_scene(out / f"{scene.name}-derived{suffix}.toml", text)
        report.scene = report.scene or path
        reduced[model] = simulate(load_scene(path))
    paper = paper_scene or scene.reduced_scene
    if paper is not None:
        reduced["paper"] = reduced_runs(paper, mus)
    fsi = {run.result.parameters.mu: run.result for run in runs}
    report.rows = compare_runs(fsi, reduced, base.gap0)
    _write_curves(out / "curves", fsi, reduced, reduced_curve)
    _write_comparison(out, report.rows)
    report.notes += [f"{row['model']} at mu = {row['mu']:g}: {row['status']}"
                     for row in report.rows if row["status"] != "ok"]
    from ..plots.calibration import plot_three_models

    report.files.append(plot_three_models(
        out / "curves", out / f"{scene.name}-fig2-three-models.png",
        f"{scene.name}: full model, derived and paper reduced models"))


def _write_curves(folder: Path, fsi: dict, reduced: dict, reduced_curve) -> None:
    from ..fileio import write_csv_table
    from ..ode.system import REACHES_THE_WALL

    for mu, result in fsi.items():
        columns = {"t": np.array([s.t for s in result.samples]),
                   "h": np.array([s.h for s in result.samples])}
        write_csv_table(folder / f"fsi_mu{mu:g}.csv", columns, {"model": "fsi", "mu": repr(mu)})
    for model, results in reduced.items():
        for result in results:
            if result.sol is None:  # a run that failed at its start keeps no curve (one
                continue  # that reached the wall keeps its approach)
            meta = {"model": model, "mu": repr(result.mu), "outcome": result.outcome}
            if result.outcome == "failed":  # the figure says how: at the wall, or short of it
                meta["stop"] = "wall" if REACHES_THE_WALL in result.message else "solver"
            write_csv_table(folder / f"{model}_mu{result.mu:g}.csv", reduced_curve(result), meta)


def _write_comparison(out: Path, rows: list[dict]) -> None:
    from ..fileio import write_csv

    write_csv(out / "comparison.csv", COMPARISON_COLUMNS,
              [[row[c] for c in COMPARISON_COLUMNS] for row in rows])
    write_json(out / "comparison.json", jsonable(rows))

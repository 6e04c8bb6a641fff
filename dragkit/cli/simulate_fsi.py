"""``dragkit simulate`` for ``model = "fsi"`` scenes: the full model, per viscosity.

Prints a table (or ``--json``: one object per viscosity), writes the files of
:mod:`dragkit.fsi.io.output` and the figures with ``--out DIR``, shows a progress
bar over simulated time on a terminal, and exits 1 with the reason when a run
did not reach t_end (its last checkpoint kept for ``--resume``).
"""

from __future__ import annotations

from contextlib import closing
from pathlib import Path

import click

from .common import ProgressBar, echo_explain, echo_json, echo_table

COLUMNS = [  # the text table: (row key, header, format)
    ("mu", "mu", ".3g"), ("status", "status", "s"), ("h_min", "h_min", ".4e"),
    ("h_min_error", "+-", ".1e"),
    ("t_min", "t_min", ".4f"), ("rebound", "rebound", ""), ("unresolved", "unresolved", ""),
    ("restitution", "e", ".4f"), ("restitution_error", "+-", ".1e"),
    ("a_at_h_min", "a(h_min)", ".3f"),
    ("energy_residual", "energy_res", ".1e"), ("steps", "steps", "d"),
    ("remeshes", "remeshes", "d"), ("seconds", "seconds", ".1f"),
]
DRIVER: str | None = None  # None: dragkit.fsi.io.worker.DRIVER, the real core


def run_fsi(data: dict, scene_path: Path, *, as_json: bool, out_dir: Path | None,
            explain: bool, resume: bool, jobs: int, scheduler: str | None,
            force: bool = False, rtol: float | None = None,
            levels: tuple[int, ...] | None = None) -> int:
    """Validate, explain or run the full-model scene given as parsed TOML; return the exit code."""
    from ..fsi.io.ladder import levels_for, meets, run_ladder
    from ..fsi.io.runs import checkpoint_dir, simulate
    from ..fsi.io.scene import parse_scene
    from ..fsi.io.worker import DRIVER as REAL_DRIVER

    scene = parse_scene(data, scene_path)
    ladder = levels_for(rtol, levels) if rtol is not None or levels is not None else None
    if explain:
        echo_explain(scene, as_json)
        return 0
    _note_inertia(scene)
    store = checkpoint_dir(scene, out_dir)
    with closing(_Bars(enabled=not as_json)) as bars:
        try:
            options = dict(jobs=jobs, scheduler=scheduler, resume=resume,
                           driver=DRIVER or REAL_DRIVER, progress=bars, force=force)
            if ladder is None:
                runs = simulate(scene, out_dir, **options)
                rows = [{"label": run.label, **_summary(run)} for run in runs]
            else:
                runs, rows = run_ladder(scene, ladder, out_dir, **options)
        except KeyboardInterrupt:
            bars.close()
            click.echo(f"dragkit: interrupted; the finished runs and the last checkpoints are "
                       f"kept in {store}: rerun with --resume to continue.", err=True)
            raise
    written = _write_outputs(scene, runs, rows, out_dir) if out_dir is not None else []
    if as_json:
        echo_json(rows)
    else:
        click.echo(f"{scene.name}: {len(rows)} run(s) of the full model, N = {scene.spec.dim}")
        echo_table(rows, COLUMNS)
        for path in written:
            click.echo(f"wrote {path}")
    _note_old_tolerances(runs)
    _note_noise(rows)
    missed = [row for row in rows if rtol is not None and not meets(row, rtol)]
    for row in missed:
        floor = (row.get("noise_floor") or {}).get("h_min", 0.0) / abs(row["h_min"]) \
            if row.get("h_min") else 0.0
        remedy = (f"the runs' noise floor alone is {floor:.2g} of it, which no finer ladder "
                  f"lowers: ask for rtol >= {floor:.2g}") if floor >= rtol else \
            "a finer ladder (--levels 1,2,3) costs about 8x more"
        click.echo(f"dragkit: {row['label']}: the estimate of h_min is "
                   f"{row.get('h_min_error')!r}, more than rtol = {rtol:g} of h_min; {remedy}",
                   err=True)
    failed = [run for run in runs if not run.ok]
    for run in failed:
        status = run.result.status
        message = " ".join(run.result.message.split()).removeprefix(f"{status}: ")
        click.echo(f"dragkit: {run.label}: {status}: {message}; the last checkpoint is kept "
                   f"in {store}: rerun with --resume to continue", err=True)
    return 1 if failed or missed else 0


def _note_inertia(scene) -> None:
    """One line on stderr per run whose bulk Reynolds number exceeds 1 and whose fluid lacks
    its inertia (quasi-static Stokes) or the convective half of it."""
    from ..fsi.control.regime import reynolds

    for p in scene.parameters:
        Re = reynolds(p.rho_f, abs(p.velocity0), p.radius, p.mu)
        if not p.fluid_inertia and p.mu > 0 and Re > 1:
            click.echo(f"dragkit: note: mu = {p.mu:g}: the bulk Reynolds number rho_f U R / mu "
                       f"is {Re:.3g} > 1, and this run is quasi-static Stokes (the paper's "
                       "model); effects.fluid_inertia = true adds the fluid's inertia (and "
                       "effects.fluid_convection = true its convective term)",
                       err=True)
        elif p.fluid_inertia and not p.fluid_convection and Re > 1:
            click.echo(f"dragkit: note: mu = {p.mu:g}: the bulk Reynolds number rho_f U R / mu "
                       f"is {Re:.3g} > 1, and this run has the fluid's unsteady term only; "
                       "effects.fluid_convection = true adds its convective term", err=True)


def _note_noise(rows) -> None:
    """One line on stderr per ladder row whose retimed run showed it noisier than the
    ladders the noise floor was calibrated on (its noise_scale above 1)."""
    for row in rows:
        retimed = row.get("retimed") or {}
        scale = retimed.get("noise_scale") or 1.0
        if scale > 1.0:
            click.echo(f"dragkit: note: {row['label']}: another time grid "
                       f"({retimed['label']}) moved its results {scale:.3g} times as far as "
                       "on the calibrated ladders, and its noise floor is scaled by that "
                       "(typical of a ringing ball at low viscosity)", err=True)
        elif retimed.get("label") and retimed.get("changes") is None:
            click.echo(f"dragkit: note: {row['label']}: its retimed run "
                       f"{retimed['label']} did not finish ({retimed['status']}); the noise "
                       "floor is the calibrated one alone", err=True)


def _note_old_tolerances(runs) -> None:
    """One line per reused or resumed run whose geometry tolerance is not today's rule."""
    from ..fsi.control.driver import geometry_tolerance

    for run in runs:
        kept, rule = run.result.geometry_tol, geometry_tolerance(run.result.parameters)
        if (run.reused or run.resumed) and kept is not None and kept != rule:
            click.echo(f"dragkit: note: {run.label} was {'reused' if run.reused else 'resumed'} "
                       f"with the geometry tolerance it began with, {kept:g} of the local gap "
                       f"(the rule for its resolution is now {rule:g}); rerun it without "
                       f"--resume for the current rule", err=True)


def _summary(run) -> dict:
    from ..fsi.io.output import summary

    return {**summary(run.result), "resumed": run.resumed, "reused": run.reused}


def _write_outputs(scene, runs, rows, out_dir: Path) -> list[Path]:
    from ..fileio import write_json
    from ..fsi.io.figures import write_figures

    path = out_dir / f"{scene.name}.json"
    write_json(path, {"scene": str(scene.path), "title": scene.spec.title,
                      "spec": scene.spec.model_dump(mode="json"), "runs": rows})
    return [path, *(run.run_dir for run in runs if run.run_dir is not None),
            *write_figures(scene, runs, out_dir)]


class _Bars:
    """progress(label, t, t_end) -> one progress bar per run over simulated time."""

    def __init__(self, enabled: bool):
        self._enabled, self._bar, self._label = enabled, None, None

    def __call__(self, label: str, t: float, t_end: float) -> None:
        if label != self._label:
            self.close()
            self._label = label
            self._bar = ProgressBar(not self._enabled, label, unit="s", bar_format=(
                "{desc}: {percentage:3.0f}%|{bar}| t = {n:.4g}/{total:.4g} "
                "[{elapsed}<{remaining}]"))
        self._bar(t, t_end)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

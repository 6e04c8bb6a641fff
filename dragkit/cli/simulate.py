"""``dragkit simulate SCENE.toml``: run a scene, dispatched on its ``model`` key.

``model = "fsi"``: the full model (:mod:`dragkit.cli.simulate_fsi`); absent or
``"reduced"``: the reduced rebound model, integrated here.
"""

from __future__ import annotations

from pathlib import Path

import click

from .common import JSON, OUTPUT_DIR, Number, count, echo_explain, echo_json, echo_table
from .table import MAX_JOBS

COLUMNS = [  # the text table: (row key, header, format)
    ("mu", "mu", ".3g"), ("outcome", "outcome", ""), ("h_min", "h_min", ".6e"),
    ("t_min", "t_min", ".5f"), ("t_rebound", "t_turn", ".5f"), ("rebound", "rebound", ""),
    ("restitution", "e", ".4f"), ("restitution_cm", "e_cm", ".4f"),
    ("energy_residual", "energy_res", ".1e"), ("nfev", "nfev", "d"), ("seconds", "seconds", ".3f"),
]
LEGEND = ("outcome: done = reached t_end, stopped = ended by the stop_height event, "
          "failed = see the message below; t_turn: the first resolved minimum of h, where the "
          "shell turns (the JSON's t_rebound); rebound: it then comes back up through h0; e, "
          "e_cm: restitution of the shell, of the centre of mass")


@click.command(name="simulate")
@click.argument("scene", type=click.Path(dir_okay=False, path_type=Path))
@JSON
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              help="Write the runs' files into DIR. Reduced model: a CSV time series per run "
                   "(t, h, hdot, xi, xidot at the accepted steps) and one PNG of h(t). Full "
                   "model: a folder per run (series.csv, run.json, VTU frames with a .pvd, "
                   "profiles), the scene's JSON and figures, and DIR/checkpoints.")
@click.option("--explain", is_flag=True,
              help="List the terms that will run, and exit without integrating.")
@click.option("--resume", is_flag=True,
              help="Full model: reuse finished runs, continue interrupted ones from their "
                   "checkpoints (DIR/checkpoints, or SCENE.checkpoints beside the scene).")
@click.option("--jobs", "-j", type=count(1, MAX_JOBS), default=None,
              help=f"Full model: viscosities in parallel, in N local worker processes (at "
                   f"most {MAX_JOBS}).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Full model: run the viscosities on a Dask cluster, e.g. tcp://host:8786.")
@click.option("--rtol", type=Number(0.0, 1.0, low_open=True), default=None,
              help="Full model: estimate every result's error from a ladder of resolutions "
                   "0, 1, 2 and level 1 again on another time grid (four runs per "
                   "viscosity, 2-8x the CPU of one at level 1); the JSON gives KEY_error "
                   "beside h_min, t_min, restitution, ...")
@click.option("--levels", default=None, metavar="K,K,...",
              help="Full model: the ladder's resolutions, e.g. 0,1,2 (instead of --rtol).")
@click.option("--force", is_flag=True,
              help="Full model: replace stored runs of other parameters under the same names "
                   "(without it such a rerun is refused).")
def command(scene: Path, as_json: bool, out_dir: Path | None, explain: bool, resume: bool,
            jobs: int | None, scheduler: str | None, rtol: float | None, levels: str | None,
            force: bool) -> int:
    """Run SCENE (one run per viscosity) and report each run.

    SCENE is a TOML file or the name of a shipped scene (paper-deformable,
    paper-rigid, d1-table, sphere-settling, fsi-paper, fsi-sweep, ...). The scene's
    `model` picks the model: "fsi", the full model (an elastic ball in a viscous
    fluid, paper §4.2), or "reduced" (the default), the reduced rebound model. The
    text output and the JSON objects are labelled alike: the scene's title, or its
    file name without .toml. Exit code 0 if every run reached its end, 1 if a run
    failed (its outcome and message say why; a full-model run keeps its last
    checkpoint), 2 for a bad scene file.
    """
    from ..errors import SpecError
    from ..shipped import by_name
    from ..specfile import read_toml

    scene = by_name(scene, "scenes") or scene
    data, _ = read_toml(scene, "scene file", "see scenes/paper-deformable.toml")
    model = data.pop("model", "reduced")
    if model == "fsi":
        from .simulate_fsi import run_fsi

        return run_fsi({"model": model, **data}, scene, as_json=as_json, out_dir=out_dir,
                       explain=explain, resume=resume, jobs=jobs or 1, scheduler=scheduler,
                       force=force, rtol=rtol, levels=_levels(levels))
    if model != "reduced":
        raise SpecError(scene, "model", f"must be 'fsi' (the full model) or 'reduced' (the "
                        f"default); got {model!r}.")
    stray = [name for name, value in [("--resume", resume), ("--jobs", jobs),
                                      ("--scheduler", scheduler), ("--force", force),
                                      ("--rtol", rtol), ("--levels", levels)] if value]
    if stray:
        raise click.UsageError(f"{', '.join(stray)} applies to full-model scenes "
                               "(model = \"fsi\") only.")
    from ..ode import simulate
    from ..scenes import parse_scene

    loaded = parse_scene(data, scene)
    if explain:
        echo_explain(loaded, as_json)
        return 0
    results = simulate(loaded)
    rows = [result.as_row() for result in results]
    if as_json:
        echo_json(rows)  # RunResult.as_row: the same keys for every run
    else:
        click.echo(f"{loaded.label}: {len(rows)} run(s)")
        echo_table(rows, COLUMNS)
        click.echo(LEGEND)
        for row in rows:
            if row["status"] < 0:
                click.echo(f"mu = {row['mu']:g}: {row['message']}")
    if out_dir is not None:
        _write_outputs(loaded, results, out_dir, quiet=as_json)
    return 0 if all(result.success for result in results) else 1


def _levels(text: str | None) -> tuple[int, ...] | None:
    """--levels 0,1,2 as integers (a usage error otherwise)."""
    if text is None:
        return None
    try:
        return tuple(int(part) for part in text.split(","))
    except ValueError:
        raise click.BadParameter(f"expected resolutions separated by commas, e.g. 0,1,2; got "
                                 f"{text!r}.", param_hint="'--levels'") from None


def _write_outputs(scene, results, out_dir: Path, quiet: bool) -> None:
    from ..ode.output import write_runs
    from ..plots.rebound import plot_runs  # lazy: matplotlib only when asked

    written = write_runs(results, out_dir, scene.name, scene.label)
    if written:
        written.append(plot_runs(written, out_dir / f"{scene.name}_h.png", title=scene.label))
    if not quiet:
        for path in written:
            click.echo(f"wrote {path}")

"""dragkit calibrate: the reduced model derived from the ball of a full-model scene."""

from __future__ import annotations

from pathlib import Path

import click

from .common import JSON, OUTPUT_DIR, POSITIVE, Number, count, echo_json, echo_table
from .table import MAX_JOBS


@click.command("calibrate")
@click.argument("scene", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              required=True, help="Output folder (tables, derived scene, comparison, figure).")
@click.option("--mapping", type=click.Choice(["driving-point", "modal"]),
              default="driving-point", show_default=True,
              help="How the ball's mode becomes (M, m, k): the exact two-mass equivalent, "
                   "or the modal mass and stiffness as they stand.")
@click.option("--rtol", type=Number(1e-8, 1e-2), default=1e-4, show_default=True,
              help="Relative tolerance of every drag in the tables.")
@click.option("--n-h", type=count(2, 1000), default=12, show_default=True,
              help="Gaps of the tables (log-spaced over the range the full model visits).")
@click.option("--n-xi", type=count(1, 1000), default=7, show_default=True,
              help="Deformations of the mode-shape table.")
@click.option("--h-min", type=POSITIVE, default=None,
              help="Smallest gap of the tables (default: half the smallest h_min of the runs).")
@click.option("--paper-scene", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="The hand-picked reduced model to compare (default: the scene's [compare]).")
@click.option("--without-fsi", is_flag=True,
              help="Do not run the full model: modal reduction, mode-shape table, verdict and "
                   "the two reduced models only.")
@click.option("--jobs", "-j", type=count(1, MAX_JOBS), default=1, show_default=True,
              help="Local worker processes for the tables and the full-model runs.")
@click.option("--driver", default=None, hidden=True, help="module:function of the FSI driver.")
@JSON
def command(scene, out_dir, mapping, rtol, n_h, n_xi, h_min, paper_scene, without_fsi, jobs,
            driver, as_json):
    """Derive the reduced model (M, m, k and the drag table) from the ball of SCENE.

    \b
    1. the ball's lowest mode that moves its bottom point -> M, m, k;
    2. drag tables of the mode shape and of the full model's interfaces;
    3. fits of the paper's law c1 h^(-c2 xi - 3/2) + c3 (and N = 3's -1);
    4. the derived scene OUT/NAME-derived.toml run at the scene's viscosities,
       compared with the full model and the paper's reduced model.
    Exit 2 on bad input, 1 if a table point did not converge or a run failed.
    """
    from ..calibrate import calibrate

    report = calibrate(scene, out_dir, mapping=mapping, rtol=rtol, n_h=n_h, n_xi=n_xi,
                       h_min=h_min, jobs=jobs, with_fsi=not without_fsi, driver=driver,
                       paper_scene=paper_scene, progress=_progress)
    summary = {"reduction": report.reduction.as_dict(),
               "tables": {kind: str(path) for kind, path in report.tables.items()},
               "unconverged": report.unconverged, "scene": str(report.scene),
               "comparison": report.rows, "notes": report.notes,
               "fits": {kind: v["fits"] for kind, v in report.verdicts.items()}}
    if as_json:
        echo_json([summary])
    else:
        _print(report)
    return 1 if any(report.unconverged.values()) else 0


def _progress(name: str, done: int, total: int) -> None:
    click.echo(f"\r{name}: {done}/{total} points", err=True, nl=done == total)


def _print(report) -> None:
    r = report.reduction
    click.echo(f"mode {r.mode.index}: omega = {r.mode.omega:.6g}, m_b = {r.mode.m_b:.6g}, "
               f"k_b = {r.mode.k_b:.6g}, total mass {r.mode.M_total:.6g}")
    click.echo(f"{r.mapping}: M = {r.M:.6g}, m = {r.m:.6g}, k = {r.k:.6g}, "
               f"xi = {r.xi_per_xi_b:.6g} xi_b")
    for kind, verdict in report.verdicts.items():
        bad = report.unconverged.get(kind, 0)
        click.echo(f"table {kind}: {report.tables[kind]}" + (
            f" ({bad} points failed or did not reach rtol: see its .csv)" if bad else ""))
        echo_table(verdict["fits"], [("law", "law", "s"), ("p0", "p0", ".4f"),
                                     ("c1", "c1", ".4g"), ("c2", "c2", ".4g"),
                                     ("c3", "c3", ".4g"), ("rel_residual_max", "max.res", ".1e"),
                                     ("rel_residual_rms", "rms.res", ".1e")])
    click.echo(f"derived scene: {report.scene}")
    rows = [{**row, "rebound": "yes" if row["rebound"] else "no"} for row in report.rows]
    echo_table(rows, [("mu", "mu", ".3g"), ("model", "model", "s"),
                             ("h_min", "h_min", ".3e"), ("t_min", "t_min", ".4f"),
                             ("rebound", "rebound", "s"), ("restitution", "e", ".3f"),
                             ("sup_distance", "sup|dh|", ".3e")])
    for note in report.notes:
        click.echo(f"note: {note}")

"""``dragkit convergence``: what accuracy costs, for the drag solver or a scene's ODE runs."""

from __future__ import annotations

import math
from pathlib import Path

import click

from . import common
from .common import JSON, OUTPUT_DIR, POSITIVE, Number, count, echo_json, echo_table

LADDER_COLUMNS = [
    ("level", "level", "d"), ("unknowns", "unknowns", "d"), ("seconds_mesh", "mesh s", ".3f"),
    ("seconds_assembly", "assembly s", ".3f"), ("seconds_solve", "solve s", ".3f"),
    ("D", "D", ".12g"), ("error", "rel.error", ".2e"), ("observed_order", "order", ".2f"),
]
RTOL_COLUMNS = [
    ("rtol", "rtol", ".0e"), ("seconds", "seconds", ".3f"), ("unknowns", "unknowns", "d"),
    ("levels", "levels", "d"), ("error_estimate", "estimate", ".1e"),
    ("true_error", "true error", ".1e"),
]
ODE_COLUMNS = [
    ("mu", "mu", ".0e"), ("rtol", "rtol", ".0e"), ("seconds", "seconds", ".3f"),
    ("nfev", "nfev", "d"), ("h_min", "h_min", ".6e"), ("h_min_error", "err h_min", ".1e"),
    ("t_rebound_error", "err t_rebound", ".1e"), ("energy_residual", "energy res.", ".1e"),
]
ODE_NUMERIC = ["mu", "rtol", "seconds", "nfev", "njev", "h_min", "h_min_error",
               "t_rebound_error", "energy_residual"]


@click.command("convergence")
@click.option("--dim", type=click.Choice(["2", "3"]), default=None,
              help="2: planar; 3: axisymmetric (the drag solver's ladder).")
@common.body_options
@click.option("--h", "h", type=POSITIVE, default=None,
              help="The gap of the drag ladder (1e-7 <= h/R <= 1e4, N = 2: 10).")
@click.option("--levels", type=count(2, 7), default=5, show_default=True,
              help="Number of nested levels of the refinement ladder (2-7).")
@click.option("--base-size", type=Number(0.0, 2.0, low_open=True), default=0.5,
              show_default=True,
              help="Level-0 size factor c in (0, 2] (about 1/c cells across the gap); the "
                   "ladder is refused before meshing if its finest level would exceed 1e7 "
                   "unknowns.")
@click.option("--rtol-study/--no-rtol-study", default=True, show_default=True,
              help="Also run the solver at rtol 1e-3 ... 1e-7 and report the true error.")
@click.option("--scene", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Instead: the tolerance ladder (rtol 1e-4 ... 1e-12) of a scene's runs.")
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              default=None, help="Directory for the CSV files and the PNG plots.")
@JSON
def command(dim, body, h, levels, base_size, rtol_study, scene,
            out_dir, as_json):
    """Accuracy against cost: a refinement ladder of the drag solver, or a scene's ODE ladder.

    \b
    Drag: per level the unknowns, the seconds (mesh, assembly, solve), D, the
    relative error and the observed order. The error is measured against the
    exact drag for --body sphere (Brenner 1961 for N = 3, Jeffrey & Onishi 1981
    for N = 2) and against the Richardson value of the finest levels otherwise.
    With --rtol-study, the solver is also run at rtol 1e-3 ... 1e-7.
    Scene: every viscosity of the scene at rtol 1e-4 ... 1e-12; the errors of
    h_min and of the rebound instant against the tightest run, and the
    energy-identity residual of each run.

    \b
    Examples:
      dragkit convergence --dim 3 --body sphere --h 0.01 --levels 5 --out out/
      dragkit convergence --scene scenes/paper-deformable.toml --out out/
    """
    if scene is not None:
        if dim is not None or h is not None:
            raise click.UsageError("--scene runs the ODE ladder; leave out --dim and --h.")
        return _scene_ladder(scene, out_dir, as_json)
    if dim is None or h is None:
        raise click.UsageError("the drag ladder needs --dim and --h (or give --scene).")
    shape = body
    return _drag_ladder(shape, int(dim), h, levels, base_size, rtol_study, out_dir, as_json)


def _drag_ladder(shape, dim, h, levels, base_size, rtol_study, out_dir, as_json) -> int:
    from ..studies.convergence import refinement_ladder
    from ..studies.convergence import rtol_study as run_rtol_study

    ladder = refinement_ladder(shape, dim, h, levels, c=base_size)
    ladder_rows = [row.__dict__ for row in ladder.rows]
    reference, rtol_rows = (None, [])
    if rtol_study:
        reference, rows = run_rtol_study(shape, dim, h)
        rtol_rows = [row.__dict__ for row in rows]
    title = f"{shape.kind} {shape.label()}, N = {dim}, h = {h:g}"
    files = []
    if out_dir is not None:
        stem = f"convergence-{common.body_stem(shape)}-N{dim}-h{h:g}"
        files = _write_drag_outputs(out_dir, stem, title, ladder, reference, rtol_rows)
    if as_json:
        echo_json([ladder.summary() | {"rows": ladder_rows, "rtol_study": rtol_rows,
                                       "rtol_reference": reference, "files": files}])
        return 0
    click.echo(f"# {title}; L = {ladder.L:.3g}; error against {ladder.reference}")
    echo_table(ladder_rows, LADDER_COLUMNS)
    if rtol_rows:
        click.echo(f"\n# rtol study (true error against {reference}; seconds in a warm process)")
        echo_table(rtol_rows, RTOL_COLUMNS)
        missed = [row["rtol"] for row in rtol_rows if row["true_error"] > row["rtol"]]
        if missed:
            click.echo(f"warning: the true error exceeded rtol at {missed}", err=True)
            return 1
    for path in files:
        click.echo(f"wrote {path}")
    return 0


def _write_drag_outputs(out_dir, stem, title, ladder, reference, rtol_rows) -> list[str]:
    import numpy as np

    from ..fileio import write_csv_table
    from ..plots.convergence import plot_ladder, plot_rtol_study

    meta = {"title": title, "reference": ladder.reference, "L": f"{ladder.L:.6g}",
            "base_size": f"{ladder.c:g}", "source": "dragkit convergence"}
    ladder_csv = write_csv_table(out_dir / f"{stem}-ladder.csv", ladder.columns(), meta)
    files = [ladder_csv, plot_ladder(ladder_csv, out_dir / f"{stem}-ladder.png")]
    if rtol_rows:
        columns = {k: np.array([float(row[k]) for row in rtol_rows]) for k in rtol_rows[0]}
        meta = {"title": title, "reference": reference, "source": "dragkit convergence"}
        rtol_csv = write_csv_table(out_dir / f"{stem}-rtol.csv", columns, meta)
        files += [rtol_csv, plot_rtol_study(rtol_csv, out_dir / f"{stem}-rtol.png")]
    return [str(path) for path in files]


def _scene_ladder(scene_path: Path, out_dir, as_json) -> int:
    from ..ode.study import tolerance_ladder
    from ..scenes import Scene, load_scene
    from ..shipped import by_name

    scene_path = by_name(scene_path, "scenes") or scene_path
    scene = load_scene(scene_path)
    if not isinstance(scene, Scene):  # a full-model scene: its convergence is a benchmark
        raise click.UsageError(
            f"--scene takes a reduced-model scene; {scene_path} is a full-model scene (model = "
            '"fsi"), whose refinement study is benchmarks/bench_fsi_convergence.py (`python -m '
            'benchmarks.bench_fsi_convergence` from the repository root).')
    rows = tolerance_ladder(scene)
    files = []
    if out_dir is not None:
        import numpy as np

        from ..fileio import write_csv_table
        from ..plots.convergence import plot_ode_ladder

        columns = {k: np.array([math.nan if row[k] is None else float(row[k]) for row in rows])
                   for k in ODE_NUMERIC}
        meta = {"title": f"scene {scene_path.name}: tolerance ladder",
                "reference": "the rtol 1e-12 run of each viscosity",
                "source": "dragkit convergence --scene"}
        csv = write_csv_table(out_dir / f"convergence-{scene_path.stem}-ode.csv", columns, meta)
        files = [str(csv), str(plot_ode_ladder(csv, out_dir / f"convergence-{scene_path.stem}"
                                                         "-ode.png"))]
    if as_json:
        echo_json(rows)
        return 0
    click.echo(f"# {scene_path}: errors against the rtol 1e-12 run of each viscosity")
    echo_table(rows, ODE_COLUMNS)
    for path in files:
        click.echo(f"wrote {path}")
    return 0

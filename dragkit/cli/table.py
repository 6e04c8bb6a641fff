"""dragkit table: compute a drag table D(h, xi) from a TOML spec (resumable)."""

from __future__ import annotations

import os
from pathlib import Path

import click

from .common import JSON, OUTPUT_DIR, count, echo_json, echo_table
from .common import ProgressBar as _Bar

MAX_JOBS = 2 * (os.cpu_count() or 1)  # more workers than this only share the same cores

FIT_COLUMNS = [
    ("xi", "xi", ".6g"), ("p", "p", ".6f"), ("p_theory", "p_theory", ".6f"),
    ("p_minus_theory", "p-theory", "+.2e"), ("C", "C", ".6g"), ("c3", "c3", ".4g"),
    ("h_min", "h_min", ".3g"), ("h_max", "h_max", ".3g"), ("n", "n", "d"),
    ("rel_residual_max", "max.res", ".1e"), ("rel_residual_rms", "rms.res", ".1e"),
]


@click.command("table")
@click.argument("spec", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--jobs", "-j", type=count(1, MAX_JOBS), default=1, show_default=True,
              help=f"Local worker processes (one MKL/OpenMP thread each; at most {MAX_JOBS}, "
                   "twice the cores).")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run the points on an existing Dask cluster, e.g. tcp://host:8786.")
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              default=Path("tables"), show_default=True,
              help="Directory of NAME.csv, NAME.json, registry.txt and the result cache.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
@JSON
def command(spec, jobs, scheduler, out_dir, quiet, as_json):
    """Compute the drag table of SPEC (TOML): DIR/NAME.csv and DIR/NAME.json.

    One FEM solve per (h, xi) point of the grid, each stored as it finishes
    under DIR/.dragkit-cache, so an interrupted run (Ctrl-C, kill) resumes
    where it stopped. The JSON records the spec, versions, git commit, the
    sha256 of the CSV and the near-contact fits D ~ C h^-p (+ c3) per xi.
    Exit code 1 if a point failed or did not reach rtol (it is still recorded).

    \b
    Example spec:
      name = "powerlaw-demo"
      dim = 3
      rtol = 1e-5
      [family]
      kind = "linear"          # or "exponent" (p0, p1 or breakpoints), "list"
      alpha0 = 1.0
      alpha1 = 1.0
      [grid]
      xi = [0.0, 1.0]
      h = [0.01, 0.02]         # or h_min, h_max, n (log-spaced)
    """
    from ..tables.spec import load_spec
    from ..tables.sweep import build_table

    table_spec = load_spec(spec)
    with _Bar(quiet, table_spec.name) as progress:
        try:
            built = build_table(table_spec, out_dir, jobs=jobs, scheduler=scheduler,
                                progress=progress)
        except KeyboardInterrupt:
            progress.close()
            click.echo(f"dragkit: interrupted; the finished points are kept in "
                       f"{out_dir / '.dragkit-cache'}: rerun the same command to continue.",
                       err=True)
            raise
    _report(built, as_json)
    return 1 if built.problems else 0


def _report(built, as_json: bool) -> None:
    report = built.report
    fits = [fit.as_dict() for fit in built.fits if fit is not None]
    if report.damaged:
        click.echo(f"dragkit: warning: {len(report.damaged)} cache entries failed their "
                   f"integrity check (sha256) and were recomputed: "
                   f"{', '.join(report.damaged[:3])}{' ...' if len(report.damaged) > 3 else ''}",
                   err=True)
    for problem in built.problems[:5]:
        # a solver's own message already starts with "not converged: ..."
        what = "failed: " if problem["failed"] else ""
        click.echo(f"dragkit: xi={problem['xi']:g} h={problem['h']:g}: {what}"
                   f"{problem['message']}", err=True)
    if len(built.problems) > 5:
        click.echo(f"dragkit: ... and {len(built.problems) - 5} more (see "
                   f"{built.json_path} `sweep.problems`)", err=True)
    if as_json:
        echo_json([{"csv": str(built.csv_path), "json": str(built.json_path),
                    "sweep": report.as_dict(), "problems": built.problems, "fit": fits}])
        return
    damaged = f", {len(report.damaged)} of them damaged entries" if report.damaged else ""
    click.echo(f"wrote {built.csv_path} and {built.json_path}: {report.total} points "
               f"({report.computed} computed{damaged}, {report.reused} reused from the cache) "
               f"in {report.wall_seconds:.1f} s")
    if fits:
        click.echo("near-contact fits D ~ C h^-p (+ c3):")
        echo_table(fits, FIT_COLUMNS)

"""``dragkit compare``: FEM drag against lubrication theory and the theory exponent."""

from __future__ import annotations

import click

from . import common
from .common import (
    DIM,
    JSON,
    OUTPUT_DIR,
    POSITIVE,
    RTOL,
    RTOL_RANGE_HELP,
    count,
    echo_json,
    echo_table,
)

COLUMNS = [
    ("h", "h", ".4e"), ("D", "D (FEM)", ".8g"), ("error_estimate", "+-", ".1e"),
    ("D_lub", "D_lub", ".8g"), ("slope", "slope", ".5f"), ("slope_error", "+-", ".1e"),
    ("theory_exponent", "theory", ".5f"),
]


@click.command("compare")
@DIM
@common.body_options
@click.option("--h-min", type=POSITIVE, required=True,
              help="Smallest gap (h/R >= 1e-7).")
@click.option("--h-max", type=POSITIVE, required=True,
              help="Largest gap (h/R <= 1e4 for N = 3, 10 for N = 2).")
@click.option("--n", "n", type=count(3, 1000), default=7, show_default=True,
              help="Number of log-spaced gaps (3 to 1000).")
@click.option("--rtol", type=RTOL, default=None,
              help=f"Requested relative accuracy of each D, {RTOL_RANGE_HELP}.")
@click.option("--out", "out_dir", type=OUTPUT_DIR,
              required=True, help="Directory for the CSV and the PNG (created).")
@JSON
def command(dim, body, h_min, h_max, n, rtol, out_dir, as_json):
    """Compare FEM drags with lubrication theory and the exponents of Theorems 2.3-2.4.

    \b
    Writes OUT/compare-<body>-N<dim>.csv: h, D (FEM), error_estimate, D_lub (the
    body's own gap), D_lub_power_law (its local law h + gamma x^(1+alpha)), the local
    slope d log D / d log h of the FEM drag with its error, and the theory exponent;
    and a PNG: D(h) log-log with the lubrication curves and the slope fitted to
    the lowest third of the gaps, and the local slopes against the theory.

    Example: dragkit compare --dim 3 --body power --alpha 2 --h-min 1e-4 --h-max 1e-1 --out out/
    """
    from tqdm import tqdm

    from ..fileio import write_csv_table
    from ..limits import DEFAULT_RTOL
    from ..plots.compare import plot_comparison
    from ..studies.compare import compare_drag

    shape = body
    dim = int(dim)
    with tqdm(total=max(n, 0), desc="compare", unit="gap", disable=None, leave=False) as bar:
        result = compare_drag(shape, dim, h_min, h_max, n,
                              DEFAULT_RTOL if rtol is None else rtol,
                              progress=lambda _h: bar.update())
    stem = f"compare-{common.body_stem(shape)}-N{dim}"
    summary = result.summary()
    meta = {"title": f"{shape.kind} {shape.label()}, N = {dim}", "source": "dragkit compare"}
    meta |= {k: v for k, v in summary.items() if k != "body"}
    csv_path = write_csv_table(out_dir / f"{stem}.csv", result.columns(), meta)
    png_path = plot_comparison(csv_path, out_dir / f"{stem}.png")
    rows = [row.__dict__ for row in result.rows]
    if as_json:
        echo_json([summary | {"csv": str(csv_path), "png": str(png_path), "rows": rows}])
        return 0
    click.echo(f"# {meta['title']}; theory: D ~ h^{result.theory_exponent:.6g} "
               f"({result.theory_kind}); fitted slope {result.fitted_slope:.5f} "
               f"+- {result.fitted_slope_error:.1e} for h <= {result.fit_h_max:.3g}")
    echo_table(rows, COLUMNS)
    click.echo(f"wrote {csv_path} and {png_path}")
    return 0 if all(row.converged for row in result.rows) else 1

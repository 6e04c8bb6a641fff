"""dragkit fit: the near-contact power-law fits of a drag table."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import TableError
from .common import JSON, POSITIVE, echo_json, echo_table
from .table import FIT_COLUMNS


@click.command("fit")
@click.argument("table", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--h-max", type=POSITIVE, default=None,
              help="Refit on h <= H_MAX instead of showing the stored fit.")
@click.option("--far-field", type=click.Choice(["auto", "yes", "no"]), default=None,
              help="Refit with (yes), without (no) or by AICc (auto) the constant c3.")
@JSON
def command(table, h_max, far_field, as_json):
    """Show the fits D ~ C h^-p (+ c3) per xi of TABLE.csv, and p against theory.

    The table is checked against the sha256 in TABLE.json first. p_theory is
    the exponent of the body's near-contact shape (Theorems 2.3-2.4); the
    trend line p(xi) = p0 + p1 xi is fitted through the columns' p.

    TABLE is a CSV file or the name of a shipped table (sphere, cylinder, d1).
    Exit code 2 if the table holds no fit (fewer than 3 gaps per xi) or
    --h-max leaves fewer than 3 gaps in a column.

    Example: dragkit fit tables/d1.csv --h-max 1e-2
    """
    from ..tables.io import check_values, read_table

    data = read_table(table)
    check_values(data)  # a failed point is not silently left out of a fit
    stored = data.provenance.get("fit", {})
    if h_max is None and far_field is None:
        fits, trend = [f for f in stored.get("columns", []) if f], stored.get("trend")
    else:
        fits, trend = _refit(data, h_max, far_field or "auto")
    if not fits:
        raise TableError(_no_fit_reason(data))
    _note_above_window(data, fits)
    if as_json:
        echo_json([{"table": str(table), "fits": fits, "trend": trend}])
        return 0
    click.echo(f"# {table}: {data.provenance.get('name', '')}, N={_dim(data)}")
    echo_table(fits, FIT_COLUMNS)
    if trend:
        click.echo(f"p(xi) ~ {trend['p0']:.6f} + {trend['p1']:.6f} xi "
                   f"(max |residual| {trend['max_abs_residual']:.1e})")
    return 0


def _no_fit_reason(data) -> str:
    """Why a table has no fit: its columns' numbers of usable gaps."""
    import numpy as np

    from ..tables.fit import MIN_POINTS

    usable = np.isfinite(data["D"]) & (data["D"] > 0)
    counts = {float(xi): int(np.sum(usable & (data["xi"] == xi))) for xi in np.unique(data["xi"])}
    most = max(counts.values())
    return (f"{data.path}: no power-law fit: a fit needs {MIN_POINTS} gaps per xi, and the "
            f"columns hold at most {most} (of {len(data)} points); compute a table with more "
            "h values (`dragkit table SPEC`).")


def _dim(data) -> str:
    return str(data.provenance.get("spec", {}).get("dim", "?"))


def _family(data):
    """(the table's family, its N) from its provenance; TableError if they are not there."""
    from ..tables.families import make_family

    spec = data.provenance.get("spec") or {}
    try:
        family_params = dict(spec["family"])
        return make_family(family_params.pop("kind"), **family_params), int(spec["dim"])
    except (KeyError, TypeError, ValueError) as problem:
        raise TableError(f"{data.path.with_suffix('.json')}: key `spec.family` or `spec.dim` "
                         f"is missing or malformed ({problem}); cannot refit.") from None


def _note_above_window(data, fits) -> None:
    """One line on stderr per fit whose smallest gap lies above the near-contact window."""
    from ..tables.families import gap_scale
    from ..tables.fit import WINDOW_FACTOR

    family, _ = _family(data)
    for fit in fits:
        window = WINDOW_FACTOR * gap_scale(family(float(fit["xi"])))
        if fit["h_min"] > window:
            click.echo(f"dragkit: note: the fit at xi = {fit['xi']:g} spans h = "
                       f"{fit['h_min']:g} ... {fit['h_max']:g}, above the near-contact window "
                       f"h <= {window:g} ({WINDOW_FACTOR:g} x the body's gap scale): its p is "
                       "an effective slope there, not the near-contact exponent", err=True)


def _refit(data, h_max, far_field):
    from ..tables.fit import exponent_trend, fit_table

    family, dim = _family(data)
    fits = [f for f in fit_table(data["h"], data["xi"], data["D"], data["error_estimate"],
                                 family=family, dim=dim, h_max=h_max, far_field=far_field,
                                 strict=True) if f]
    return [f.as_dict() for f in fits], exponent_trend(fits)

"""``dragkit lubrication``: the Reynolds drag D_lub(h) and the theory exponents (no FEM)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from .common import (
    BODY_KINDS,
    DIM,
    JSON,
    POSITIVE,
    SHAPE_OPTIONS,
    body_from_options,
    echo_json,
    echo_table,
)

if TYPE_CHECKING:
    from .. import lubrication as lub
    from ..geometry import Body

HELP = """Lubrication (Reynolds) drag D_lub(h), paper §2.3.2, for mu = hdot = 1.

\b
Three kinds of gap, chosen by --body:
  (no --body)     the pure power law g = h + gamma r^(1+alpha) on (0, inf):
                  closed form D_lub = prefactor h^exponent (Beta functions).
                  Needs --alpha; --gamma defaults to 1.
  --body sphere   the exact gap h + R - sqrt(R^2 - r^2) of a sphere (N = 3) or
                  a cylinder (N = 2), integrated to r = R. Takes --radius.
  --body power    the PowerBody's own gap (power law up to --width, then the
                  closing arc), integrated to its half-width. Takes --alpha,
                  --gamma [default 0.5], --width [default 0.5].
  --body spheroid, flat, profile
                  the own gap of a spheroid (--a, --b), a flat-bottomed body
                  (--a, --r-edge) or a profile (--file), to the end of its lower
                  surface. A flat body's closed form is Stefan's squeeze film
                  (N = 3: 3 pi a^4/(2 h^3); N = 2: 8 a^3/h^3), exponent -3.

\b
For the bodies, exponent and prefactor are those of the closed form of the
local law (alpha, gamma) (the parabola gamma = 1/(2R) for the sphere), and
rel_diff = D_lub / closed form - 1 shows what the exact shape changes.
The theory columns (Theorems 2.3-2.4) give D ~ h^p: kind power, log (N = 3,
alpha = 1/3) or bounded (N = 3, alpha < 1/3), and whether int_0 D dh is
finite (the body reaches the wall in finite time).

\b
Examples:
  dragkit lubrication --dim 3 --alpha 1 --gamma 0.5 --h 1e-3 --h 1e-6
  dragkit lubrication --dim 3 --body sphere --radius 1 --h 1e-2 --json
"""

_COLUMNS = [
    ("h", "h", ".3e"), ("D_lub", "D_lub", ".10e"), ("error_estimate", "error", ".1e"),
]
_BODY_COLUMNS = [("D_closed_form", "closed form", ".10e"), ("rel_diff", "D_lub/closed-1", ".3e")]


@click.command(name="lubrication", help=HELP)
@DIM
@click.option("--h", "hs", type=POSITIVE, multiple=True, required=True,
              help="Gap h > 0 between the body and the wall; repeat for several.")
@click.option("--body", type=click.Choice(BODY_KINDS), default=None,
              help="Integrate a body's own gap [default: the pure power law on (0, inf)].")
@click.option("--radius", type=POSITIVE, default=None,
              help="--body sphere: radius R [default: 1].")
@click.option("--alpha", type=POSITIVE, default=None,
              help="Exponent alpha of gamma r^(1+alpha): > 0 (N = 2), > 1/3 (N = 3).")
@click.option("--gamma", type=POSITIVE, default=None,
              help="Prefactor gamma > 0 [default: 1 for the pure law, 0.5 for --body power].")
@click.option("--width", type=POSITIVE, default=None,
              help="--body power: half-width w of the graph part [default: 0.5].")
@click.option("--a", "a", type=POSITIVE, default=None, help=SHAPE_OPTIONS["a"][2])
@click.option("--b", "b", type=POSITIVE, default=None, help=SHAPE_OPTIONS["b"][2])
@click.option("--r-edge", "r_edge", type=POSITIVE, default=None, help=SHAPE_OPTIONS["r_edge"][2])
@click.option("--file", "file", type=click.Path(dir_okay=False), default=None,
              help=SHAPE_OPTIONS["file"][2])
@click.option("--quadrature", is_flag=True,
              help="Pure power law: integrate numerically instead (a check of the closed form).")
@JSON
def command(dim, hs, body, radius, alpha, gamma, width, a, b, r_edge, file, quadrature, as_json):
    dim = int(dim)
    hs = list(hs)  # each > 0 and finite (the POSITIVE option type)
    shape = dict(radius=radius, alpha=alpha, gamma=gamma, width=width, a=a, b=b, r_edge=r_edge,
                 file=file)
    if body is None:
        stray = [SHAPE_OPTIONS[k][0] for k in ("a", "b", "r_edge", "file") if shape[k] is not None]
        if stray:
            raise click.UsageError(f"{', '.join(stray)} need a --body (spheroid, flat, profile).")
        rows = _power_law_rows(dim, hs, alpha, gamma, radius, width, quadrature)
    else:
        if quadrature:
            raise click.UsageError("--quadrature applies to the pure power law (no --body); "
                                   "bodies are always integrated numerically.")
        rows = _body_rows(dim, hs, body_from_options(body, **shape))
    if as_json:
        echo_json(rows)
    else:
        _echo_readable(rows)


def _law_fields(dim: int, alpha: float, gamma: float) -> dict:
    """Fields shared by every h: the closed form's exponent and prefactor, and the theory."""
    from .. import lubrication as lub  # scipy: only when the command runs

    fields = {
        "dim": dim, "alpha": alpha, "gamma": gamma,
        "exponent": lub.lubrication_exponent(alpha, dim),  # raises if the integral diverges
        "prefactor": lub.power_law_prefactor(alpha, gamma, dim),
    }
    theory = lub.theory_exponent(alpha, dim)
    return fields | {
        "theory_kind": theory.kind, "theory_exponent": theory.exponent,
        "reaches_wall_in_finite_time": theory.reaches_wall_in_finite_time,
    }


def _power_law_rows(dim, hs, alpha, gamma, radius, width, quadrature) -> list[dict]:
    from .. import lubrication as lub  # scipy: only when the command runs

    if radius is not None:
        raise click.UsageError("--radius applies to --body sphere; without --body the gap is "
                               "the pure power law h + gamma r^(1+alpha).")
    if width is not None:
        raise click.UsageError("--width applies to --body power; without --body the power law "
                               "extends to r = inf.")
    if alpha is None:
        raise click.UsageError("The pure power law needs --alpha (or give --body sphere).")
    gamma = 1.0 if gamma is None else gamma
    shared = {"gap": "power law on (0, inf)", "body": None} | _law_fields(dim, alpha, gamma)
    rows = []
    for h in hs:
        closed = lub.power_law_lubrication(h, alpha, gamma, dim)
        row = {"h": h, "D_lub": closed.value, "error_estimate": closed.error,
               "method": "closed form"}
        if quadrature:
            result = lub.lubrication_drag(lambda r, h=h: h + gamma * r ** (1.0 + alpha), dim, h=h)
            row |= _quadrature_fields(result, closed.value)
        rows.append(row | shared)
    return rows


def _body_rows(dim: int, hs: list[float], body: Body) -> list[dict]:
    from .. import lubrication as lub  # scipy: only when the command runs

    shared = {"gap": f"{body.kind} ({body.label()}), to r = {body.lower_width:.6g}"}
    if body.contact_radius > 0:  # a flat bottom: Stefan's squeeze film of the disk
        shared |= _stefan_fields(dim, body.contact_radius)
    elif body.lowest_x > 0:  # a dimple: the ring law of its off-axis lowest point
        shared |= _ring_fields(dim, body.lowest_x, body.local_law[1])
    else:
        shared |= _law_fields(dim, *body.local_law)
    shared |= {"body": body.params()}
    rows = []
    for h in hs:
        result = lub.body_lubrication_drag(body, h, dim)
        rows.append({"h": h} | _quadrature_fields(result, lub.near_contact_drag(body, h, dim))
                    | shared)
    return rows


def _stefan_fields(dim: int, a: float) -> dict:
    from .. import lubrication as lub  # scipy: only when the command runs

    return {"dim": dim, "alpha": float("inf"), "gamma": 0.0, "exponent": -3.0,
            "prefactor": lub.stefan_drag(1.0, a, dim), "closed_form": "Stefan",
            "theory_kind": "power", "theory_exponent": -3.0,
            "reaches_wall_in_finite_time": False}


def _ring_fields(dim: int, x0: float, gamma: float) -> dict:
    from .. import lubrication as lub  # scipy: only when the command runs

    return {"dim": dim, "alpha": 1.0, "gamma": gamma, "x0": x0,
            "exponent": lub.RING_EXPONENT, "prefactor": lub.ring_drag(1.0, x0, gamma, dim),
            "closed_form": "ring", "theory_kind": "power",
            "theory_exponent": lub.RING_EXPONENT, "reaches_wall_in_finite_time": False}


def _quadrature_fields(result: lub.LubricationResult, closed_form: float) -> dict:
    return {
        "D_lub": result.value, "error_estimate": result.error, "method": "quadrature",
        "converged": result.converged, "D_closed_form": closed_form,
        "rel_diff": result.value / closed_form - 1.0,
    }


def _echo_readable(rows: list[dict]) -> None:
    first = rows[0]  # the law and the theory are the same for every h
    click.echo(f"N = {first['dim']}, gap: {first['gap']}; {first['method']}.")
    law = {"Stefan": "Stefan, flat bottom",
           "ring": f"ring: lowest point at x0 = {first.get('x0', 0):g}, "
                   f"gamma = {first['gamma']:g}"}.get(
        first.get("closed_form"), f"alpha = {first['alpha']:g}, gamma = {first['gamma']:g}")
    click.echo(f"Closed form ({law}): "
               f"D_lub = {first['prefactor']:.10g} h^{first['exponent']:.10g}")
    # kind is always "power" here: the log and bounded cases have no Reynolds drag (exit 2)
    theory = ("the ring law (the theorems take the lowest point on the axis)"
              if first.get("closed_form") == "ring" else "Theorems 2.3-2.4")
    click.echo(f"Theory ({theory}): D ~ h^{first['theory_exponent']:.6g} "
               f"({first['theory_kind']}); reaches the wall in finite "
               f"time: {'yes' if first['reaches_wall_in_finite_time'] else 'no'}.")
    columns = _COLUMNS + (_BODY_COLUMNS if "rel_diff" in first else [])
    echo_table(rows, columns)
    if not all(row.get("converged", True) for row in rows):
        click.echo("warning: the quadrature missed its tolerance for some h (see error).",
                   err=True)

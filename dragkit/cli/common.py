"""Options and output helpers shared by the subcommands."""

from __future__ import annotations

import functools
import json
import math
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import click

from .. import limits
from ..fileio import jsonable
from ..geometry import Body, make_body
from ..limits import MAX_UNKNOWNS, MIN_UNKNOWNS, RTOL_MAX, RTOL_MIN


class Number(click.ParamType):
    """A finite number (or an integer) within bounds, checked when the option is parsed.

    Every numeric option of every command uses it, so nan, inf, a wrong sign, a
    value far outside what the command can use or a word get the same one-line
    refusal, before any work: ``expected a finite number > 0; got 'nan'``.
    Integers may be written as 2e6; fractions are refused for them.
    """

    def __init__(self, low: float | None = None, high: float | None = None, *,
                 low_open: bool = False, integer: bool = False, unit: str = ""):
        self.low, self.high, self.low_open, self.integer = low, high, low_open, integer
        self.name = "integer" if integer else "number"
        self.unit = unit

    def describe(self) -> str:
        what = "an integer" if self.integer else "a finite number"
        bounds = []
        if self.low is not None:
            bounds.append(f"{'>' if self.low_open else '>='} {self.low:g}")
        if self.high is not None:
            bounds.append(f"<= {self.high:g}")
        return " ".join([what, " and ".join(bounds), self.unit]).strip()

    def convert(self, value, param, ctx):
        if isinstance(value, int | float) and not isinstance(value, bool):
            number = float(value)
        else:
            try:
                number = float(str(value).strip())
            except ValueError:
                self.fail(f"expected {self.describe()}; got {value!r}.", param, ctx)
        below = self.low is not None and (number <= self.low if self.low_open
                                          else number < self.low)
        above = self.high is not None and number > self.high
        if not math.isfinite(number) or below or above or (
                self.integer and number != math.floor(number)):
            self.fail(f"expected {self.describe()}; got {value!r}.", param, ctx)
        return int(number) if self.integer else number


class OutputDir(click.Path):
    """An output directory (``--out DIR``), refused (exit 2) when the option is parsed if
    it could not be made or written: unwritable, the commands used to fail at their first
    file, after the work, with an internal error. Nothing is created here (a refused
    command writes nothing); the nearest existing folder is tried with a temporary one."""

    def __init__(self):
        super().__init__(file_okay=False, path_type=Path)

    def convert(self, value, param, ctx):
        path = super().convert(value, param, ctx)
        existing = next(p for p in (path, *path.parents) if p.exists() or p == p.parent)
        try:
            if not existing.is_dir():
                raise NotADirectoryError(20, f"{str(existing)!r} is not a directory")
            tempfile.TemporaryDirectory(dir=existing).cleanup()  # os.access: yes to root
        except OSError as problem:
            where = "" if existing == path else f" (at {str(existing)!r})"
            self.fail(f"cannot write into the directory {str(path)!r}{where}: "
                      f"{problem.strerror or problem}; choose another path.", param, ctx)
        return path


OUTPUT_DIR = OutputDir()
POSITIVE = Number(0.0, low_open=True)  # lengths, gaps, shape parameters
RTOL = Number(RTOL_MIN, RTOL_MAX)  # the drag solver's requested accuracy (dragkit.limits)
MAX_UNKNOWNS_TYPE = Number(MIN_UNKNOWNS, MAX_UNKNOWNS, integer=True)


def count(low: int, high: int) -> Number:
    """An integer option in [low, high] (numbers of points, levels, jobs)."""
    return Number(low, high, integer=True)


# the supported ranges and defaults in help texts, from the constants that enforce them
def _short(x: float) -> str:
    """1e-07 -> 1e-7, 2000000 -> 2e6, 10.0 -> 10."""
    text = f"{x:g}" if x < 1e4 else f"{x:.0e}"
    mantissa, _, exponent = text.partition("e")
    return f"{mantissa}e{int(exponent)}" if exponent else mantissa


RTOL_RANGE_HELP = (f"in [{_short(limits.RTOL_MIN)}, {_short(limits.RTOL_MAX)}] "
                   f"[default: {_short(limits.DEFAULT_RTOL)}]")
H_RANGE_HELP = (f"{_short(limits.H_RATIO_MIN)} <= h/R <= {_short(limits.H_RATIO_MAX[3])} "
                f"(N = 3) or {_short(limits.H_RATIO_MAX[2])} (N = 2)")
UNKNOWNS_HELP = (f"{_short(limits.MIN_UNKNOWNS)} to {_short(limits.MAX_UNKNOWNS)} "
                 f"[default: {_short(limits.DEFAULT_MAX_UNKNOWNS)}]")

DIM = click.option(
    "--dim", type=click.Choice(["2", "3"]), required=True,
    help="2: planar (a cylinder, D per unit length); 3: axisymmetric.",
)
JSON = click.option("--json", "as_json", is_flag=True, help="Print one JSON array on stdout.")


# the shape options: keyword -> (flag, type, help, the body kinds it applies to)
SHAPE_OPTIONS = {
    "radius": ("--radius", POSITIVE, "Sphere radius R [default: 1].", ("sphere",)),
    "alpha": ("--alpha", POSITIVE, "Power body: exponent alpha > 0.", ("power",)),
    "gamma": ("--gamma", POSITIVE, "Power body: prefactor gamma > 0 [default: 0.5].", ("power",)),
    "width": ("--width", POSITIVE, "Power body: half-width w of the graph part [default: 0.5].",
              ("power",)),
    "a": ("--a", POSITIVE, "Spheroid: horizontal semi-axis a (required); flat: radius a of the "
          "flat bottom [default: 0.5].", ("spheroid", "flat")),
    "b": ("--b", POSITIVE, "Spheroid: vertical semi-axis b (required).", ("spheroid",)),
    "r_edge": ("--r-edge", POSITIVE, "Flat body: radius of the rounded edge [default: 0.1].",
               ("flat",)),
    "file": ("--file", click.Path(dir_okay=False), "Profile: CSV of the half outline, header "
             "x,z, from (0, 0) on the axis to the top point on the axis.", ("profile",)),
}
REQUIRED = {"power": ("alpha",), "spheroid": ("a", "b"), "profile": ("file",)}
BODY_KINDS = ("sphere", "power", "spheroid", "flat", "profile")
BODY_HELP = ("sphere: radius R; power: h + gamma|x|^(1+alpha); spheroid: semi-axes a, b; "
             "flat: flat bottom a, edge radius r_edge; profile: points from --file.")


def shape_options(function: Callable) -> Callable:
    """The shape parameters of every body kind as options (keyword arguments)."""
    for name, (flag, kind, text, _) in reversed(SHAPE_OPTIONS.items()):
        function = click.option(flag, name, type=kind, default=None, help=text)(function)
    return function


def body_options(function: Callable) -> Callable:
    """--body and its shape parameters; the command receives the built Body as ``body``."""
    @functools.wraps(function)
    def wrapper(*args, body: str, **kwargs):
        shape = {name: kwargs.pop(name) for name in SHAPE_OPTIONS}
        return function(*args, body=body_from_options(body, **shape), **kwargs)

    wrapper = shape_options(wrapper)
    return click.option("--body", type=click.Choice(BODY_KINDS), default="sphere",
                        show_default=True, help=BODY_HELP)(wrapper)


def body_from_options(body: str, **shape) -> Body:
    """Build the body, rejecting parameters that belong to another body kind."""
    given = {name: value for name, value in shape.items() if value is not None}
    stray = [SHAPE_OPTIONS[name][0] for name in given if body not in SHAPE_OPTIONS[name][3]]
    if stray:
        owners = sorted({kind for name in given if body not in SHAPE_OPTIONS[name][3]
                         for kind in SHAPE_OPTIONS[name][3]})
        verb = "applies" if len(stray) == 1 else "apply"
        raise click.UsageError(f"{', '.join(stray)} {verb} to --body {' or '.join(owners)}, "
                               f"not {body}.")
    missing = [SHAPE_OPTIONS[name][0] for name in REQUIRED.get(body, ()) if name not in given]
    if missing:
        raise click.UsageError(f"--body {body} needs {' and '.join(missing)}.")
    return make_body(body, **given)


def output_file(path: Path | None, option: str) -> Path | None:
    """Refuse an output file whose directory does not exist (nothing is created silently).

    Like most Unix tools, dragkit writes FILE only into an existing directory; the
    options that take a directory (--out) create it.
    """
    if path is not None and not path.parent.is_dir():
        raise click.BadParameter(
            f"the directory {str(path.parent)!r} of {str(path)!r} does not exist; create it "
            "first (mkdir -p) or choose another path.", param_hint=f"'{option}'")
    if path is not None:
        try:  # before the work, not after it (os.access says yes to root)
            tempfile.TemporaryFile(dir=path.parent).close()
        except OSError as problem:
            raise click.BadParameter(
                f"cannot write into {str(path.parent)!r}: {problem.strerror or problem}; "
                "choose another path.", param_hint=f"'{option}'") from None
    return path


def body_stem(body: Body) -> str:
    """The body in a file name: ``sphere-radius1``, ``power-alpha2-gamma0.5-width0.5``."""
    params = "-".join(f"{k}{v:g}" if isinstance(v, float | int) else f"{k}{v}"
                      for k, v in body.summary().items())
    return f"{body.kind}-{params}"


MODEL_NAMES = {"reduced": "the reduced model", "fsi": "the full model"}
DECLARED = {True: "declared", False: "not declared", None: ""}  # an explain row's `declared`


def echo_explain(scene, as_json: bool) -> None:
    """``--explain`` of any scene (a :class:`dragkit.scenes.SceneRecord`): its terms, each on
    or off and whether the scene declared it; as JSON, the rows themselves."""
    rows = scene.explain()
    if as_json:
        echo_json(rows)
        return
    model = MODEL_NAMES.get(scene.model, scene.model)
    click.echo(f"{scene.label}: {len(scene.runs)} run(s) of {model}; its terms (an effect the "
               "scene does not declare is off):")
    width = max(len(row["term"]) for row in rows)
    for row in rows:
        click.echo(f"  [{row['state']:>3}] {row['term']:<{width}}  "
                   f"{DECLARED[row['declared']]:<12}  {row['detail']}")


def echo_json(rows: Sequence[dict]) -> None:
    """Print rows as one JSON array; non-finite floats become null (JSON has no NaN)."""
    click.echo(json.dumps([jsonable(row) for row in rows], indent=2))


def echo_table(rows: Sequence[dict], columns: Sequence[tuple[str, str, str]]) -> None:
    """Print a readable table: columns are (key, header, format spec)."""
    cells = [[format(row[key], spec) if row.get(key) is not None else "-"
              for key, _, spec in columns] for row in rows]
    headers = [header for _, header, _ in columns]
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h)
              for i, h in enumerate(headers)]
    click.echo("  ".join(h.rjust(w) for h, w in zip(headers, widths)))
    for row in cells:
        click.echo("  ".join(c.rjust(w) for c, w in zip(row, widths)))


class TableStream:
    """A table printed a row at a time, as each row is computed (columns as echo_table's).

    The header goes out with the first row; each column is as wide as its header, that first
    row's cell, and SPARE more characters, so that later rows usually line up.
    """

    SPARE = 2

    def __init__(self, columns: Sequence[tuple[str, str, str]]):
        self.columns, self.widths = columns, None

    def __call__(self, row: dict) -> None:
        cells = [format(row[key], spec) if row.get(key) is not None else "-"
                 for key, _, spec in self.columns]
        if self.widths is None:
            headers = [header for _, header, _ in self.columns]
            self.widths = [max(len(h), len(c)) + self.SPARE for h, c in zip(headers, cells)]
            click.echo("  ".join(h.rjust(w) for h, w in zip(headers, self.widths)))
        click.echo("  ".join(c.rjust(w) for c, w in zip(cells, self.widths)))
        sys.stdout.flush()


class ProgressBar:
    """progress(done, total) -> a tqdm bar on stderr, only when stderr is a terminal (a log
    file or a pipe gets no bar); off when ``quiet``."""

    def __init__(self, quiet: bool, name: str, unit: str = "point", bar_format=None):
        self._quiet, self._name, self._bar = quiet, name, None
        self._unit, self._format = unit, bar_format
        self._disable = None  # tqdm: None = off unless stderr is a terminal

    def __call__(self, done, total) -> None:
        if self._quiet:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, desc=self._name, unit=self._unit,
                             file=sys.stderr, dynamic_ncols=True,
                             disable=self._disable, bar_format=self._format)
        self._bar.update(min(done, total) - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

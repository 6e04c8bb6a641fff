"""Table files: a tidy CSV (one row per point) and its JSON provenance, tied by sha256.

NAME.csv holds one row per (xi, h), xi-major then h ascending, with the
columns ``COLUMNS``; floats are written in Python's shortest round-trip form
(reading gives the same doubles), booleans as true/false. NAME.json holds the
spec, the versions, the date, the git commit, the sweep record, the fits and
``csv.sha256``; :func:`read_table` refuses a CSV whose bytes no longer match.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import platform
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

import numpy as np

from .. import fileio
from ..errors import InputError, TableError
from ..fileio import write_json
from ..shipped import resolve

__all__ = ["COLUMNS", "REQUIRED_COLUMNS", "TableData", "check_values", "provenance_path",
           "read_table", "sha256_file", "versions", "write_csv", "write_provenance"]

COLUMNS = ("h", "xi", "D", "D_check", "error_estimate", "dofs", "seconds", "converged",
           "alpha", "gamma", "p_theory", "L")
REQUIRED_COLUMNS = ("h", "xi", "D", "error_estimate")  # what the interpolant needs
_PACKAGES = ("dragkit", "scikit-fem", "gmsh", "numpy", "scipy", "pypardiso", "pydantic")


def provenance_path(csv_path: str | Path) -> Path:
    return Path(csv_path).with_suffix(".json")


def sha256_file(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_csv(path: str | Path, rows: list[dict]) -> str:
    """Write the rows (dicts with the keys COLUMNS) atomically; return the CSV's sha256."""
    return fileio.write_csv(path, COLUMNS, ([row.get(column) for column in COLUMNS]
                                            for row in rows))


def versions() -> dict:
    """Versions of Python and of the packages that produced the numbers (no imports)."""
    found = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def git_commit() -> dict | None:
    """{"commit", "dirty"} of the checkout dragkit runs from, or None outside git.

    ``dirty`` says whether the code (the package and pyproject.toml) differs from the
    commit; table files are left out, since a sweep rewrites them itself. Read-only:
    ``--no-optional-locks`` keeps ``git status`` from touching the index.
    """
    root = Path(__file__).resolve().parent.parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], check=True,
                                capture_output=True, text=True, timeout=10).stdout.strip()
        status = subprocess.run(["git", "--no-optional-locks", "-C", str(root), "status",
                                 "--porcelain", "--untracked-files=no", "--", "dragkit",
                                 "pyproject.toml"], check=True,
                                capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": commit, "dirty": bool(status.strip())}


def machine() -> dict:
    return {"platform": platform.platform(), "processor": platform.machine(),
            "python": sys.version.split()[0]}


def write_provenance(path: str | Path, data: dict) -> None:
    """Write the provenance JSON (non-finite floats become null), with the date."""
    stamped = {"created": datetime.now(UTC).isoformat(timespec="seconds"), **data}
    write_json(path, stamped)



class TableData:
    """The columns of a verified table (numpy arrays by name) and its provenance dict."""

    def __init__(self, path: Path, columns: dict[str, np.ndarray], provenance: dict):
        self.path = path
        self.columns = columns
        self.provenance = provenance

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["h"])


def read_table(path: str | Path) -> TableData:
    """Read NAME.csv after checking it against NAME.json; raise TableError if anything is off.

    ``path`` is a CSV file or the name of a shipped table ("sphere": see
    :mod:`dragkit.shipped`). Checked: the CSV exists and is a .csv file, the JSON
    exists, parses and records the CSV's sha256, the bytes match, the header has
    the required columns, every cell parses.
    """
    try:
        path = resolve(path, "tables", "a drag table")
    except InputError as problem:
        raise TableError(str(problem)) from None
    meta_path = provenance_path(path)
    provenance = _read_provenance(path, meta_path)
    try:
        raw = path.read_bytes()
    except OSError as problem:
        raise TableError(f"{path}: cannot read the table ({problem.strerror}).") from None
    expected = (provenance.get("csv") or {}).get("sha256")
    if not isinstance(expected, str):
        raise TableError(f"{meta_path}: key `csv.sha256` is missing; the provenance does not "
                         f"vouch for {path.name}. Regenerate it with `dragkit table SPEC`.")
    actual = hashlib.sha256(raw).hexdigest()
    if actual != expected:
        raise TableError(
            f"{path}: sha256 is {actual[:16]}..., but {meta_path.name} records "
            f"{expected[:16]}...: the CSV was modified, truncated or corrupted after it was "
            "written. Restore it (e.g. from git) or regenerate it with `dragkit table SPEC`."
        )
    return TableData(path, _parse(path, raw.decode("utf-8", errors="replace")), provenance)


def check_values(data: TableData) -> None:
    """Raise TableError naming the first point without a positive finite D (a failed solve):
    a table with one is used by nothing (interpolated or fitted) until it is recomputed."""
    D = data["D"]
    bad = ~(np.isfinite(D) & (D > 0))
    if bad.any():
        k = int(np.argmax(bad))
        raise TableError(f"{data.path}: the point h = {data['h'][k]:g}, xi = {data['xi'][k]:g} "
                         f"has no positive finite D (D = {float(D[k])!r}; it failed, see the "
                         "JSON's `sweep.problems`). Recompute it (`dragkit table SPEC` retries) "
                         "or change the grid.")


def _read_provenance(path: Path, meta_path: Path) -> dict:
    try:
        text = meta_path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TableError(f"{path}: its provenance {meta_path.name} is missing (expected beside "
                         "it); a table is only used with the JSON that records its sha256. "
                         "Restore the JSON or regenerate the table with `dragkit table SPEC`."
                         ) from None
    except OSError as problem:
        raise TableError(f"{meta_path}: cannot read ({problem.strerror}).") from None
    except UnicodeDecodeError as problem:
        raise TableError(f"{meta_path}: not UTF-8 text ({problem.reason} at byte "
                         f"{problem.start}); restore or regenerate it.") from None
    try:
        provenance = json.loads(text)
    except ValueError as problem:
        raise TableError(f"{meta_path}: not valid JSON ({problem}); restore or regenerate "
                         "it.") from None
    if not isinstance(provenance, dict):
        raise TableError(f"{meta_path}: expected a JSON object; got {type(provenance).__name__}.")
    return provenance


def _parse(path: Path, text: str) -> dict[str, np.ndarray]:
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None) or []
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise TableError(f"{path}: columns {', '.join(missing)} are missing; expected at least "
                         f"{', '.join(REQUIRED_COLUMNS)}, got {', '.join(header) or 'no header'}.")
    values: dict[str, list] = {name: [] for name in header}
    for line, row in enumerate(reader, start=2):
        if len(row) != len(header):
            raise TableError(f"{path}: line {line} has {len(row)} cells; the header has "
                             f"{len(header)}. The file is damaged; regenerate it.")
        for name, cell in zip(header, row):
            values[name].append(_value(path, line, name, cell))
    if not values["h"]:
        raise TableError(f"{path}: the table has a header but no rows.")
    return {name: np.array(column) for name, column in values.items()}


def _value(path: Path, line: int, name: str, cell: str):
    if cell in ("true", "false"):
        return cell == "true"
    if cell == "":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise TableError(f"{path}: line {line}, column `{name}`: expected a number; got "
                         f"{cell!r}. The file is damaged; regenerate it.") from None

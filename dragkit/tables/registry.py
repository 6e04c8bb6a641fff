"""The registry of the shipped tables: one ``name sha256`` line per file (pooch's format).

``tables/registry.txt`` lists the sha256 of every committed table file (CSV,
JSON, spec TOML), so that a changed or corrupted file is caught by
:func:`check_registry` (run by the tests), and the files can be fetched and
verified with ``pooch.create(..., registry=None).load_registry(path)``.
``dragkit table`` updates the lines of the files it writes.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import TableError
from ..fileio import write_text
from .io import sha256_file

__all__ = ["REGISTRY", "check_registry", "read_registry", "update_registry"]

REGISTRY = "registry.txt"
_HEADER = ("# sha256 of the drag tables in this directory (pooch registry format: name hash).\n"
           "# Updated by `dragkit table`; checked by tests/test_tables_shipped.py.\n")


def read_registry(path: str | Path) -> dict[str, str]:
    """{file name: sha256} from a registry file (comments and blank lines skipped)."""
    path = Path(path)
    entries = {}
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as problem:
        raise TableError(f"{path}: not UTF-8 text ({problem.reason} at byte {problem.start}); "
                         "restore it, or delete it to have it rebuilt.") from None
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) < 2 or len(parts[1]) != 64:
            raise TableError(f"{path}: line {number}: expected `name sha256`; got {line!r}.")
        entries[parts[0]] = parts[1]
    return entries


def update_registry(directory: str | Path, files: list[str | Path]) -> Path:
    """Set the registry lines of ``files`` (in ``directory``) to their current sha256."""
    directory = Path(directory)
    path = directory / REGISTRY
    entries = read_registry(path) if path.exists() else {}
    for file in files:
        file = Path(file)
        entries[file.name] = sha256_file(directory / file.name)
    lines = "".join(f"{name} {digest}\n" for name, digest in sorted(entries.items()))
    write_text(path, _HEADER + lines)
    return path


def check_registry(directory: str | Path) -> list[str]:
    """Problems found: files whose sha256 differs from the registry, or that are missing.

    Also lists table files in the directory (*.csv, *.json, *.toml) that the
    registry does not know. An empty list means everything matches.
    """
    directory = Path(directory)
    path = directory / REGISTRY
    if not path.exists():
        return [f"{path}: the registry is missing"]
    entries = read_registry(path)
    problems = []
    for name, digest in entries.items():
        file = directory / name
        if not file.exists():
            problems.append(f"{file}: listed in {REGISTRY} but missing")
        elif sha256_file(file) != digest:
            problems.append(f"{file}: sha256 {sha256_file(file)[:16]}... differs from "
                            f"{REGISTRY} ({digest[:16]}...)")
    for file in sorted(directory.glob("*")):
        if file.suffix in (".csv", ".json", ".toml") and file.name not in entries:
            problems.append(f"{file}: not listed in {REGISTRY}")
    return problems

"""Data files in one place: atomic writes, JSON, tidy CSV tables (written and read).

Nothing half-written is ever left under a final name: every writer goes
through :func:`atomic_path`. Every CSV of dragkit (the drag tables, the study
and figure data, the simulated time series) is written by :func:`write_csv` or
:func:`write_csv_table` with one cell format (:func:`csv_cell`): floats in
Python's shortest round-trip form (reading gives the same doubles), NaN as
``nan``, booleans as ``true``/``false``, None as an empty cell; optional
``# key: value`` lines above the header carry what the figure needs to know
(title, source, reference). :func:`read_csv_table` reads them back. Plots and
the computing code both use this layer; it imports neither.

Files that dragkit reads back as state (checkpoints, finished results) are plain data:
:func:`write_sealed` stores a JSON header and numeric arrays in one npz file, sealed by
the sha256 of its canonical content; :func:`read_sealed` loads it without pickle and
refuses it (:class:`~dragkit.errors.IntegrityError`, the file kept as it is) unless the
seal matches. Nothing dragkit did not write is trusted. :func:`read_limited` reads at
most a bound, whatever size the file claims (``/dev/zero`` included).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import tempfile
import zipfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import InputError, IntegrityError


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix); move it into place on success.

    The rename is atomic on POSIX file systems, so readers see either the old
    file or the complete new one, even if the writer is killed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp creates 0600; give the usual permissions
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_limited(path: str | os.PathLike, limit: int, what: str) -> bytes:
    """The bytes of ``path``, reading at most ``limit`` + 1 of them.

    Raises InputError if the file holds more than ``limit`` bytes (``what`` names the
    kind of file in the message); OSError as ``open`` raises it.
    """
    with open(path, "rb") as handle:
        data = handle.read(limit + 1)
    if len(data) > limit:
        raise InputError(f"{path}: more than {limit / 2**20:g} MiB, more than any {what} "
                         f"holds; give the path of a {what}.")
    return data


SEALED_LIMIT = 2**30  # bytes: the largest sealed record read back (checkpoints are < 50 MiB)


def seal(meta_text: str, arrays: Mapping[str, np.ndarray]) -> str:
    """sha256 of a sealed record's content: its JSON text, then each array by sorted name
    with its dtype, shape and bytes (C order)."""
    digest = hashlib.sha256(meta_text.encode("utf-8"))
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"\0{name}\0{array.dtype.str}\0{array.shape}\0".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def write_sealed(path: str | os.PathLike, meta: Mapping, arrays: Mapping[str, np.ndarray]
                 ) -> None:
    """Write ``meta`` (JSON, see :func:`jsonable`) and numeric ``arrays`` as one sealed npz,
    atomically. Raises TypeError for an array of Python objects (it would need pickle)."""
    arrays = {name: np.asarray(value) for name, value in arrays.items()}
    reserved = {"meta", "sha256"} & set(arrays)
    if reserved:
        raise TypeError(f"array names {sorted(reserved)} are the record's own")
    for name, array in arrays.items():
        if array.dtype.hasobject:
            raise TypeError(f"array `{name}` holds Python objects; a sealed record is numbers")
    text = json.dumps(jsonable(dict(meta)), sort_keys=True, separators=(",", ":"),
                      allow_nan=False)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, meta=np.array(text), sha256=np.array(seal(text, arrays)),
                     **arrays)
            handle.flush()
            os.fsync(handle.fileno())


def read_sealed(path: str | os.PathLike, what: str, *, limit: int = SEALED_LIMIT
                ) -> tuple[dict, dict[str, np.ndarray]]:
    """(meta, arrays) of a record written by :func:`write_sealed`.

    Raises IntegrityError naming the file when it is not such a record or fails its
    seal (it is left in place, never deleted and never used); OSError as ``open``.
    """
    raw = read_limited(path, limit, what)
    keep = ("it is kept as it is and not used: move it away or delete it to start afresh, "
            "or run without --resume")
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        meta_text, stored = str(arrays.pop("meta")), str(arrays.pop("sha256"))
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as problem:
        reason = str(problem).splitlines()[0] if str(problem) else type(problem).__name__
        raise IntegrityError(f"{path}: not a {what} written by dragkit ({reason}); "
                             f"{keep}.") from None
    actual = seal(meta_text, arrays)
    if actual != stored:
        raise IntegrityError(f"{path}: the {what} fails its sha256 check (content "
                             f"{actual[:12]}..., seal {stored[:12]}...): it was changed after "
                             f"dragkit wrote it; {keep}.")
    try:
        meta = json.loads(meta_text)
    except ValueError as problem:  # a seal over bad JSON: not written here
        raise IntegrityError(f"{path}: the {what}'s header is not JSON ({problem}); "
                             f"{keep}.") from None
    return meta, arrays


def json_digest(data) -> str:
    """sha256 of the canonical JSON of ``data`` (sorted keys, no spaces, see :func:`jsonable`):
    the content hash of dragkit's JSON records (the sweep cache's keys and records too)."""
    text = json.dumps(jsonable(data), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def write_sealed_json(path: str | os.PathLike, data) -> None:
    """Write ``{"data": data, "sha256": ...}`` as indented JSON, atomically: a small index
    that dragkit reads back, sealed by the sha256 of the canonical JSON of ``data``."""
    write_json(path, {"data": data, "sha256": json_digest(data)})


def read_sealed_json(path: str | os.PathLike, what: str, *, limit: int = 64 * 2**20):
    """The ``data`` of :func:`write_sealed_json`'s file; IntegrityError naming the file when
    it is not one or fails its seal (the file is kept); OSError as ``open`` raises it."""
    keep = "it is kept as it is and not used: delete it, or run without --resume"
    try:
        record = json.loads(read_limited(path, limit, what).decode("utf-8"))
        data, stored = record["data"], record["sha256"]
    except (ValueError, KeyError, TypeError) as problem:  # UnicodeDecodeError included
        raise IntegrityError(f"{path}: not a {what} written by dragkit ({problem}); "
                             f"{keep}.") from None
    if json_digest(data) != stored:
        raise IntegrityError(f"{path}: the {what} fails its sha256 check: it was changed "
                             f"after dragkit wrote it; {keep}.")
    return data


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (flushed to disk before the rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())


def jsonable(value):
    """``value`` with non-finite floats as None (JSON has no NaN) and numpy scalars as Python."""
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.floating | np.integer | np.bool_):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: str | os.PathLike, data) -> None:
    """Write ``data`` as indented JSON, atomically (see :func:`jsonable`)."""
    write_text(path, json.dumps(jsonable(data), indent=2, sort_keys=True) + "\n")


def csv_cell(value) -> str:
    """One CSV cell: round-trip floats, ``nan``, ``true``/``false``, "" for None.

    >>> [csv_cell(v) for v in (0.1, float("nan"), True, None, 3, np.float64(2.5))]
    ['0.1', 'nan', 'true', '', '3', '2.5']
    """
    if isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def write_csv(path: str | os.PathLike, header: Sequence[str], rows: Iterable[Sequence],
              meta: Mapping[str, str] | None = None) -> str:
    """Write the rows under ``header`` (after ``# key: value`` lines), atomically; its sha256."""
    buffer = io.StringIO()
    for key, value in (meta or {}).items():
        buffer.write(f"# {key}: {value}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([csv_cell(value) for value in row] for row in rows)
    text = buffer.getvalue()
    write_text(path, text)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def write_csv_table(path: str | os.PathLike, columns: Mapping[str, np.ndarray],
                    meta: Mapping[str, str] | None = None) -> Path:
    """Write equal-length columns as a CSV headed by ``# key: value`` lines; return the path."""
    names = list(columns)
    write_csv(path, names, zip(*(np.asarray(columns[name]).tolist() for name in names)), meta)
    return Path(path)


def read_csv_table(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """Read a numeric CSV written here: (columns as float arrays, the ``# key: value`` lines).

    ``true``/``false`` read as 1/0 and empty cells as NaN.
    """
    meta, header, rows = {}, None, []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            meta[key.strip()] = value.strip()
        elif header is None:
            header = line.split(",")
        elif line:
            rows.append([_number(cell) for cell in line.split(",")])
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    return {name: data[:, i] for i, name in enumerate(header)}, meta


_WORDS = {"true": 1.0, "false": 0.0, "": math.nan}  # the non-numeric cells of csv_cell


def _number(cell: str) -> float:
    return _WORDS[cell] if cell in _WORDS else float(cell)

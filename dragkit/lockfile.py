"""One writer per output: a lock file created with O_EXCL, naming its holder.

``fcntl`` locks do not hold on every shared file system that a Dask cluster's
workers use (NFS without a lock daemon, SMB); creating a file with ``O_CREAT |
O_EXCL`` is atomic on them. The lock file holds its holder's host and pid as JSON.

A lock is stale, and is taken over, when its holder was on this host and its
process is gone (a run killed with SIGKILL leaves its lock behind), or when it
is still empty after :data:`EMPTY_STALE` seconds (a holder killed between
creating it and writing it). A lock held from another host is never broken
here: the message names the holder, so that a user who knows it is gone can
delete the file.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path

from .errors import InputError

__all__ = ["LockError", "hold", "hold_all"]

EMPTY_STALE = 60.0  # seconds: an unreadable lock file older than this has no live holder


class LockError(InputError):
    """The output is being written by another process."""


@contextmanager
def hold(path: str | os.PathLike, what: str) -> Iterator[Path]:
    """Hold the lock ``path`` for the ``with`` block; LockError if another process does."""
    path = Path(path)
    _acquire(path, what)
    try:
        yield path
    finally:
        path.unlink(missing_ok=True)


@contextmanager
def hold_all(locks: dict[str, str | os.PathLike]) -> Iterator[None]:
    """Hold every lock of {what: path}, or none: the first one held elsewhere raises."""
    with ExitStack() as stack:
        for what, path in locks.items():
            stack.enter_context(hold(path, what))
        yield


def _acquire(path: Path, what: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    record = json.dumps({"host": platform.node(), "pid": os.getpid()})
    for _ in range(2):  # a second try after removing a stale lock
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            holder = _holder(path)
            if _stale(path, holder):
                path.unlink(missing_ok=True)
                continue
            raise LockError(_held_message(path, what, holder)) from None
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(record)
            handle.flush()
            os.fsync(handle.fileno())
        return
    raise LockError(_held_message(path, what, _holder(path)))


def _holder(path: Path) -> dict | None:
    """The lock's {host, pid}, or None if it cannot be read (yet)."""
    try:
        holder = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = isinstance(holder, dict) and isinstance(holder.get("pid"), int) \
        and isinstance(holder.get("host"), str)
    return holder if ok else None


def _stale(path: Path, holder: dict | None) -> bool:
    if holder is None:
        try:
            return time.time() - path.stat().st_mtime > EMPTY_STALE
        except OSError:  # removed meanwhile: free
            return True
    if holder["host"] != platform.node():
        return False
    try:
        os.kill(holder["pid"], 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # alive, another user's
        return False
    return False


def _held_message(path: Path, what: str, holder: dict | None) -> str:
    who = (f"process {holder['pid']} on {holder['host']}" if holder is not None
           else "another process")
    return (f"{what} is being written by {who} (lock {path}); wait until it ends, or, if that "
            f"process is gone, delete {path} and run again.")

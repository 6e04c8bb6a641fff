"""Exceptions raised by dragkit, and the validators that build their messages.

Every message says what was expected, what came, and what to do. Bad input
raises a subclass of :class:`InputError`, which is a :class:`ValueError`; the
command line turns it into one line on stderr and exit code 2. Numerical
failures that no input change can avoid raise :class:`SolverError` (exit
code 1).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path


class DragkitError(Exception):
    """Base class of every error dragkit raises on purpose."""


class InputError(DragkitError, ValueError):
    """An argument, a file or a key has a value dragkit cannot use."""


class SpecError(InputError):
    """A spec or scene file is malformed; the message names the file and key."""

    def __init__(self, path: str | Path | None, key: str | None, problem: str):
        where = f"{path}" if path is not None else "spec"
        if key:
            where += f": key `{key}`"
        super().__init__(f"{where}: {problem}")
        self.path = path
        self.key = key
        self.problem = problem


class IntegrityError(InputError):
    """A file dragkit wrote fails its content check (edited, truncated or not dragkit's).

    The file is kept as it is and never trusted; the message names it.
    """


class TableError(InputError):
    """A drag table is missing, corrupted, or does not cover a query."""


class OutOfRangeError(TableError):
    """A table was asked for a value outside the range it covers."""


class DivergentIntegralError(InputError):
    """The lubrication integral diverges for this shape (the drag is not gap-dominated)."""


class SolverError(DragkitError, RuntimeError):
    """A computation failed for numerical reasons (not because of bad input)."""


class UnresolvedGapError(SolverError):
    """The gap has closed below what the mesh resolves: a resolution failure, never contact
    (in the paper's model nothing touches); the message says what would resolve it."""


def check_finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise InputError if it is not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"`{name}` must be a number; got {value!r}.") from None
    if not math.isfinite(number):
        raise InputError(f"`{name}` must be finite; got {number!r}.")
    return number


def check_positive(name: str, value: float, hint: str = "") -> float:
    """Return ``value`` if it is a finite number > 0, else raise InputError.

    >>> check_positive("h", 0.5)
    0.5
    >>> check_positive("h", -1)
    Traceback (most recent call last):
    ...
    dragkit.errors.InputError: `h` must be a finite number > 0; got -1.0.
    """
    number = check_finite(name, value)
    if number <= 0:
        raise InputError(f"`{name}` must be a finite number > 0; got {number!r}.{_tail(hint)}")
    return number


def check_nonnegative(name: str, value: float, hint: str = "") -> float:
    """Return ``value`` if it is a finite number >= 0, else raise InputError."""
    number = check_finite(name, value)
    if number < 0:
        raise InputError(f"`{name}` must be a finite number >= 0; got {number!r}.{_tail(hint)}")
    return number


def check_interval(
    name: str, value: float, low: float, high: float, *, closed_low: bool, closed_high: bool,
    hint: str = "",
) -> float:
    """Return ``value`` if it lies in the interval, else raise InputError naming it.

    >>> check_interval("rtol", 1e-6, 0.0, 0.1, closed_low=False, closed_high=True)
    1e-06
    """
    number = check_finite(name, value)
    above = number >= low if closed_low else number > low
    below = number <= high if closed_high else number < high
    if not (above and below):
        interval = f"{'[' if closed_low else '('}{low:g}, {high:g}{']' if closed_high else ')'}"
        raise InputError(f"`{name}` must lie in {interval}; got {number!r}.{_tail(hint)}")
    return number


def check_choice(name: str, value: str, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise InputError listing them."""
    options = sorted(choices)
    if value not in options:
        raise InputError(f"`{name}` must be one of {', '.join(options)}; got {value!r}.")
    return value


def _tail(hint: str) -> str:
    return f" {hint}" if hint else ""

"""TOML input files (table specs, scenes): reading, pydantic validation, one SpecError.

Shared by :mod:`dragkit.tables.spec` and :mod:`dragkit.scenes`, so that the
same mistake gets the same message in either file. Every problem names the
file and the dotted key (``grid.h[2]``, ``drag.c1``; the tag of a tagged
union, such as the ``paper`` of ``drag.law = "paper"``, is not part of the
key) and says what was expected and what came. All the problems of a file
are reported at once: the first in full, the others after it.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal, NoReturn, TypeVar, get_args, get_origin

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import InputError, SpecError
from .fileio import read_limited

MAX_TOML_BYTES = 16 * 2**20  # a spec or scene is a few kB; more is not one (/dev/zero)
BOM = "\ufeff"  # a UTF-8 byte-order mark, which some editors write first; TOML has none

__all__ = ["NonNegative", "Number", "Positive", "Section", "number_list", "read_toml",
           "raise_problems", "validate"]

Message = Callable[[dict], str]  # a pydantic error item -> what to tell the user
Model = TypeVar("Model", bound=BaseModel)

# strict numbers of scene files (true and "1" are not numbers; integers are)
Number = Annotated[float, Field(strict=True)]
Positive = Annotated[float, Field(strict=True, gt=0)]
NonNegative = Annotated[float, Field(strict=True, ge=0)]


class Section(BaseModel):
    """A [section] of a scene: unknown keys refused, no inf or NaN, immutable."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


def number_list(value, what: str, *, allow_zero: bool = False,
                unique: bool = False) -> tuple[float, ...]:
    """A number or a non-empty list of finite numbers > 0 (>= 0 with ``allow_zero``).

    For a pydantic "before" validator: raises ValueError naming the entry; ``what``
    names one value in the message ("viscosity").
    """
    values = value if isinstance(value, list) else [value]
    if not values:
        raise ValueError("must be a number or a non-empty list of numbers")
    bound = ">= 0" if allow_zero else "> 0"
    for i, entry in enumerate(values):
        where = f"entry [{i}] = {entry!r}" if isinstance(value, list) else f"got {entry!r}"
        if isinstance(entry, bool) or not isinstance(entry, int | float):
            raise ValueError(f"{where}: every {what} must be a number")
        if not ((0.0 <= entry if allow_zero else 0.0 < entry) and entry < float("inf")):
            raise ValueError(f"{where}: every {what} must be a finite number {bound}"
                             + (" (0 = vacuum)" if allow_zero else ""))
        if unique and entry in values[:i]:
            raise ValueError(f"{where} repeats an earlier value; list each {what} once")
    return tuple(float(entry) for entry in values)


def read_toml(path: str | Path, what: str, example: str) -> tuple[dict, str]:
    """The parsed file and its text (as stored: no newline translation).

    ``what`` names the file in messages ("spec file", "scene file");
    ``example`` says where a valid one is shown.
    """
    if not isinstance(path, str | os.PathLike):
        raise InputError(f"the {what} must be given as a path (str or pathlib.Path); got "
                         f"{path!r}.")
    path = Path(path)
    try:
        text = read_limited(path, MAX_TOML_BYTES, what).decode("utf-8")
    except FileNotFoundError:
        raise SpecError(path, None, f"{what} not found; check the path.") from None
    except InputError as problem:  # larger than any such file (read_limited)
        raise SpecError(path, None, str(problem).removeprefix(f"{path}: ")) from None
    except OSError as problem:
        raise SpecError(path, None, f"cannot read the {what} ({problem.strerror}); "
                        f"give the path of a TOML {what}.") from None
    except UnicodeDecodeError as problem:
        raise SpecError(path, None, f"not UTF-8 text ({problem.reason} at byte "
                        f"{problem.start}); save the {what} as UTF-8.") from None
    try:
        return tomllib.loads(text.removeprefix(BOM)), text
    except tomllib.TOMLDecodeError as problem:
        raise SpecError(path, None, f"not valid TOML: {problem}. Fix the syntax "
                        f"({example}).") from None


def validate(model: type[Model], data: Any, path: str | Path | None,
             messages: dict[str, Message] | None = None) -> Model:
    """``model.model_validate(data)``, every problem turned into one SpecError.

    ``messages`` adds or overrides messages by pydantic error type.
    """
    try:
        return model.model_validate(data)
    except ValidationError as error:
        found = {**MESSAGES, **(messages or {})}
        raise_problems(path, [_describe(model, item, found) for item in error.errors()])


def raise_problems(path: str | Path | None, problems: list[tuple[str, str]]) -> NoReturn:
    """Raise one SpecError for (key, message) pairs: the first in full, then the others."""
    key, first = problems[0]
    rest = "; ".join(f"key `{k}`: {m}" for k, m in problems[1:])
    more = f" (and {len(problems) - 1} more: {rest})" if rest else ""
    raise SpecError(path, key, f"{first}.{more}")


def _got(item: dict) -> str:
    return f"; got {item.get('input')!r}"


def _tags(item: dict) -> str:
    return ", ".join(sorted(tag.strip(" '") for tag in item["ctx"]["expected_tags"].split(",")))


MESSAGES: dict[str, Message] = {
    "missing": lambda e: "is required",
    "greater_than": lambda e: f"must be > {e['ctx']['gt']:g}{_got(e)}",
    "greater_than_equal": lambda e: f"must be >= {e['ctx']['ge']:g}{_got(e)}",
    "less_than": lambda e: f"must be < {e['ctx']['lt']:g}{_got(e)}",
    "less_than_equal": lambda e: f"must be <= {e['ctx']['le']:g}{_got(e)}",
    "float_type": lambda e: f"must be a number{_got(e)}",
    "int_type": lambda e: f"must be an integer{_got(e)}",
    "finite_number": lambda e: f"must be a finite number{_got(e)}",
    "bool_type": lambda e: f"must be true or false{_got(e)}",
    "string_type": lambda e: f"must be a string{_got(e)}",
    "list_type": lambda e: f"must be a list [...]{_got(e)}",
    "literal_error": lambda e: f"must be {e['ctx']['expected']}{_got(e)}",
    "model_type": lambda e: f"must be a table ([section]){_got(e)}",
    "model_attributes_type": lambda e: f"must be a table ([section]){_got(e)}",
    "dict_type": lambda e: f"must be a table ([section]){_got(e)}",
    "union_tag_invalid": lambda e: f"must be one of {_tags(e)}; got {e['ctx']['tag']!r}",
    "value_error": lambda e: str(e["ctx"]["error"]),
    "assertion_error": lambda e: str(e["ctx"]["error"]),
}


def _describe(model: type[BaseModel], item: dict, messages: dict[str, Message]
              ) -> tuple[str, str]:
    """(dotted key, message) of one pydantic error item."""
    kind, loc = item["type"], tuple(item["loc"])
    parts, reached = _walk(model, loc)
    if kind.startswith("union_tag"):  # the tag field itself is wrong or missing
        tag = item["ctx"]["discriminator"].strip("'")
        parts.append(tag)
    if kind == "union_tag_not_found":
        choices = sorted(str(get_args(m.model_fields[tag].annotation)[0]) for m in reached)
        message = f"is required: one of {', '.join(choices)}"
    elif kind == "extra_forbidden":
        _, sections = _walk(model, loc[:-1])
        allowed = ", ".join(sections[0].model_fields) if len(sections) == 1 else ""
        message = f"unknown key; allowed here: {allowed}" if allowed else "unknown key"
    elif kind in messages:
        message = messages[kind](item)
    else:
        message = item["msg"].replace("Input should be", "must be") + _got(item)
    key = ""
    for part in parts:
        key += f"[{part}]" if isinstance(part, int) else (f".{part}" if key else str(part))
    return key or "(top level)", message


def _walk(model: type[BaseModel], loc: tuple) -> tuple[list, list[type[BaseModel]]]:
    """The key parts of a pydantic location (union tags dropped) and the models it reaches."""
    parts: list = []
    models: list[type[BaseModel]] = [model]
    rest = list(loc)
    while rest:
        part = rest.pop(0)
        parts.append(part)
        if isinstance(part, int) or len(models) != 1:
            continue
        field = models[0].model_fields.get(part)
        models = _models(field.annotation) if field is not None else []
        if len(models) > 1 and rest and isinstance(rest[0], str):
            tagged = [m for m in models if _has_tag(m, rest[0])]
            if tagged:  # pydantic puts the tag of a tagged union into the location
                models = tagged[:1]
                rest.pop(0)
    return parts, models


def _models(annotation) -> list[type[BaseModel]]:
    """The pydantic models inside an annotation (through Optional, list, Union, ...)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models(arg)]


def _has_tag(model: type[BaseModel], tag: str) -> bool:
    return any(get_origin(f.annotation) is Literal and tag in get_args(f.annotation)
               for f in model.model_fields.values())

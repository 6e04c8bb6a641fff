"""Sphinx extension: read dragkit's plain-text docstrings and click help as plain text.

dragkit's docstrings and command help write mathematics in plain text, such as
``2 int |D s_h|^2`` or ``|log h|``. In reStructuredText ``|word|`` is a substitution
reference, so Sphinx would warn ("Undefined substitution referenced") and drop the text.
This extension backslash-escapes every ``|`` outside inline literals, except on lines that
start with ``|`` or ``+`` (tables and line blocks; in click help, the text of a line block
is escaped after its ``|`` prefix), in the docstrings autodoc reads and in
the help texts sphinx-click renders. The source text is unchanged.
"""

from __future__ import annotations

import re

_LITERAL = re.compile(r"(``.+?``)")
CLICK_EVENTS = ("description", "usage", "options", "arguments", "envvars", "epilog")


def escape_bars(line: str) -> str:
    """``line`` with each ``|`` outside ``inline literals`` escaped for reStructuredText."""
    if line.lstrip().startswith(("|", "+")):
        return line
    parts = _LITERAL.split(line)
    return "".join(part if part.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", part)
                   for part in parts)


def _docstring(app, what, name, obj, options, lines):
    lines[:] = [escape_bars(line) for line in lines]


def _click(app, ctx, lines):
    # sphinx-click turns click's ``\b`` paragraphs into line blocks: "| " + the line
    lines[:] = ["| " + escape_bars(line[2:]) if line.startswith("| ") else escape_bars(line)
                for line in lines]


def setup(app):
    app.connect("autodoc-process-docstring", _docstring)
    app.setup_extension("sphinx_click")
    for event in CLICK_EVENTS:
        app.connect(f"sphinx-click-process-{event}", _click)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}

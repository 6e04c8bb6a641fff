"""Sphinx extension: the API reference page, written from ``dragkit.__all__``.

The public API is what ``dragkit/__init__.py`` exports (``_EXPORTS``), documented under its
top-level names (``dragkit.drag``, ``dragkit.load_table``, ...), never under the module
paths behind them, which may move. A name exported later appears on the page without an
edit here; ``GROUPS`` only orders the page, and an unlisted name lands under "More".
"""

from __future__ import annotations

import inspect
from pathlib import Path

GROUPS = (
    ("The drag of a body (FEM)", "The finite-element drag with its error estimate.",
     ("drag", "DragResult")),
    ("Bodies", "Rigid bodies above the wall; every function that takes a body takes one of "
     "these or its name.",
     ("make_body", "Sphere", "PowerBody", "Spheroid", "FlatBody", "Profile", "read_profile")),
    ("Exact references", "Literature results, for tests and checks (no FEM).",
     ("brenner_drag", "jeffrey_onishi_drag", "oberbeck_drag")),
    ("Lubrication theory", "Reynolds drags and the theory exponents (no FEM).",
     ("lubrication_drag", "body_lubrication_drag", "power_law_drag", "stefan_drag",
      "theory_exponent")),
    ("Studies", "FEM against theory; accuracy against cost.",
     ("compare_drag", "refinement_ladder", "rtol_study")),
    ("Drag tables", "Tables of D(h, xi) and their interpolant.", ("load_table",)),
    ("The reduced rebound model", "Scenes and runs of the ODE model (no FEM).",
     ("load_scene", "simulate", "simulate_rebound")),
)


def setup(app):
    app.connect("builder-inited", _write_page)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}


def _write_page(app) -> None:
    import dragkit

    names = list(dragkit.__all__)
    lines = ["API reference", "=============", "",
             "The public API is what ``import dragkit`` exports. Import nothing from the "
             "modules behind these names: they are internal and may move.", "",
             ".. code-block:: python", "", "   import dragkit", "",
             '   r = dragkit.drag("sphere", 0.01, dim=3, rtol=1e-6)', "",
             ".. currentmodule:: dragkit", ""]
    seen: set[str] = set()
    groups = list(GROUPS)
    rest = tuple(n for n in names if all(n not in g[2] for g in GROUPS))
    if rest:
        groups.append(("More", "Further exported names.", rest))
    for title, intro, members in groups:
        members = [m for m in members if m in names and m not in seen]
        if not members:
            continue
        seen.update(members)
        lines += [title, "-" * len(title), "", intro, "", ".. autosummary::", ""]
        lines += [f"   {m}" for m in members] + [""]
        for m in members:
            lines += _entry(dragkit, m)
    path = Path(app.srcdir) / "_generated" / "api.rst"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "\n".join(lines) + "\n"
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def _entry(dragkit, name: str) -> list[str]:
    obj = getattr(dragkit, name)
    if inspect.isclass(obj):
        return [f".. autoclass:: {name}", "   :members:", ""]
    return [f".. autofunction:: {name}", ""]

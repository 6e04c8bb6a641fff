"""Scene files: TOML descriptions of model runs, validated and composed into Problems.

A scene names the body, the fluid (one viscosity or a list to sweep), the drag
law, the initial state, the run settings and the effects; see
``scenes/paper-deformable.toml``. Every key is checked (unknown keys are
errors) and every error is a :class:`dragkit.errors.SpecError` naming the file
and the dotted key, e.g. ``scenes/x.toml: key `fluid.mu`: entry [1] = -0.1 ...``.
The drag law is probed on a grid of (h, xi) at load, so a law that goes
negative or non-finite is refused before anything runs.

Effects. Only the effects that ``[effects]`` declares run: an effect the scene
does not declare is off (``spring``, ``shape_coupling``, ``farfield``,
``body_force``). A parameter that only an undeclared effect would use is an
error (``drag.c3`` without ``farfield``, ``drag.c2`` without ``shape_coupling``,
``body.k`` without ``spring``), and so is a contradiction (``shape_coupling =
true`` without the spring). ``explain()`` says of every effect whether it runs
and whether the scene declared it.

Drag laws come from the registry :data:`dragkit.ode.laws.LAWS`: the section
``[drag]`` of each law is built from its entry (parameters and their kinds), so
a law is registered once. Scene kinds are registered in :data:`SCENE_MODELS`
(the top-level key ``model``, default "reduced"): another model plugs in by
adding its loader there.

>>> scene = parse_scene({
...     "body": {"M": 1.0, "m": 8.2, "k": 1e4}, "fluid": {"mu": [0.1, 0.01]},
...     "drag": {"law": "paper", "c1": 0.1, "c2": 20.0, "c3": 7.4},
...     "initial": {"h": 0.3, "hdot": -0.5}, "run": {"t_end": 2.0},
...     "effects": {"spring": True, "shape_coupling": True, "farfield": True}})
>>> [p.mu for p in scene.problems], scene.problems[0].effects.farfield
([0.1, 0.01], True)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path
from typing import Annotated, ClassVar, Literal, Protocol, Union

from pydantic import BaseModel, ConfigDict, Field, StrictBool, create_model, field_validator

from .errors import InputError, SpecError
from .ode.laws import LAWS, DragLaw, LawEntry
from .ode.model import EVALUATIONS_RANGE, MAX_EVALUATIONS, METHODS, RTOL_RANGE, Effects, Problem
from .ode.run import check_drag
from .ode.system import assemble
from .specfile import read_toml, validate

__all__ = ["SCENE_MODELS", "Scene", "SceneSpec", "load_scene", "parse_reduced_scene",
           "parse_scene", "register_scene_model"]

Number = Annotated[float, Field(strict=True)]
Positive = Annotated[float, Field(strict=True, gt=0)]
NonNegative = Annotated[float, Field(strict=True, ge=0)]

# the kinds of law parameters (dragkit.ode.laws.LawEntry.parameters) -> their TOML type
PARAMETER_TYPES = {"number": Number, "positive": Positive, "nonnegative": NonNegative,
                   "dim": Literal[2, 3], "table": str}

# scene kind (the top-level key `model`) -> "module:function" building it from (data, path);
# imported when a scene of that kind is loaded, so that no kind pulls in another's stack
SCENE_MODELS: dict[str, str] = {
    "reduced": "dragkit.scenes:parse_reduced_scene",  # the reduced model (§2.2.2, §3.1)
    "fsi": "dragkit.fsi.io.scene:parse_scene",  # the full model (§2.1, §4.2): dragkit.fsi
}


def register_scene_model(kind: str, loader: str) -> None:
    """Register a scene kind: ``loader`` is "module:function", called with (data, path)."""
    SCENE_MODELS[kind] = loader


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class BodySpec(_Section):
    """[body]: shell mass M, inner mass m, spring stiffness k (needed with the spring)."""

    M: Positive
    m: Positive
    k: Positive | None = None


class FluidSpec(_Section):
    """[fluid]: the viscosity mu > 0, one value or a list (one run each)."""

    mu: tuple[float, ...]

    @field_validator("mu", mode="before")
    @classmethod
    def _viscosities(cls, value):
        values = value if isinstance(value, list) else [value]
        if not values:
            raise ValueError("must be a number or a non-empty list of numbers")
        for i, entry in enumerate(values):
            where = f"entry [{i}] = {entry!r}" if isinstance(value, list) else f"got {entry!r}"
            if isinstance(entry, bool) or not isinstance(entry, int | float):
                raise ValueError(f"{where}: every viscosity must be a number")
            if not (0.0 < entry < float("inf")):
                raise ValueError(f"{where}: every viscosity must be a finite number > 0")
        return tuple(float(entry) for entry in values)


class _Drag(_Section):
    c3: NonNegative = 0.0  # far-field Stokes drag, used by the farfield effect


def _drag_section(name: str, entry: LawEntry) -> type[_Drag]:
    """The [drag] section of one registered law: ``law = name`` and its parameters."""
    fields = {key: (PARAMETER_TYPES[kind], ...) for key, kind in entry.parameters.items()}
    return create_model(f"Drag_{name}", __base__=_Drag, __doc__=f'law = "{name}": '
                        f"{entry.summary}.", law=(Literal[name], ...), **fields)


DRAG_SECTIONS = {name: _drag_section(name, entry) for name, entry in LAWS.items() if entry.scene}
DragSpec = Annotated[Union[tuple(DRAG_SECTIONS.values())], Field(discriminator="law")]  # noqa: UP007


class InitialSpec(_Section):
    """[initial]: h0 > 0, hdot0 (< 0 towards the wall), xi0, xidot0."""

    h: Positive
    hdot: Number
    xi: Number = 0.0
    xidot: Number = 0.0


class RunSpec(_Section):
    """[run]: time interval, tolerance, strategy, restitution height, optional stop height."""

    t_end: Positive
    rtol: Annotated[float, Field(strict=True, ge=RTOL_RANGE[0], le=RTOL_RANGE[1])] = 1e-8
    method: Literal[tuple(METHODS)] = "LSODA"
    h_ref: Positive | None = None
    stop_height: Positive | None = None
    max_evaluations: Annotated[int, Field(strict=True, ge=EVALUATIONS_RANGE[0],
                                          le=EVALUATIONS_RANGE[1])] = MAX_EVALUATIONS


class EffectsSpec(_Section):
    """[effects]: which terms run. An effect the scene does not declare is off."""

    spring: StrictBool | None = None
    shape_coupling: StrictBool | None = None
    farfield: StrictBool | None = None
    body_force: Number | None = None

    @property
    def declared(self) -> frozenset[str]:
        """The effects the scene names (true, false or a value)."""
        return frozenset(self.model_fields_set)

    def effects(self) -> Effects:
        """The Effects of the run: what is declared, everything else off."""
        return Effects(spring=bool(self.spring), shape_coupling=bool(self.shape_coupling),
                       farfield=bool(self.farfield), body_force=self.body_force or 0.0)


class SceneSpec(_Section):
    """A whole scene file of the reduced model."""

    model: Literal["reduced"] = "reduced"
    title: str = ""
    body: BodySpec
    fluid: FluidSpec
    drag: DragSpec
    initial: InitialSpec
    run: RunSpec
    effects: EffectsSpec = EffectsSpec()


class SceneRecord(Protocol):
    """The shape every scene kind shares (reduced here, the full model's in dragkit.fsi):
    what the CLI's --explain and its tables need, whatever the model."""

    name: str  # the file's stem: it names the output files

    @property
    def label(self) -> str:
        """What a reader sees: the scene's title, or its name."""

    @property
    def runs(self) -> tuple:
        """One run per viscosity (a Problem, an FSIParameters)."""

    @property
    def model(self) -> str:
        """The scene's ``model`` key: "reduced", "fsi"."""

    def explain(self) -> list[dict]:
        """Rows {term, state ("on"/"off"), declared (True, False, None: not an effect),
        detail}: what each run contains, and what not."""


class TitledScene:
    """What every scene record shares: its label, the title or else the file's stem."""

    @property
    def label(self) -> str:
        return self.spec.title or self.name


@dataclass(frozen=True)
class Scene(TitledScene):
    """A validated scene: its spec and one Problem per viscosity (a :class:`SceneRecord`).

    ``name`` is the file's stem (it names output files); ``label`` is what a reader
    sees in the text and JSON outputs: the title, or the file's stem.
    """

    path: Path | None
    name: str
    spec: SceneSpec
    problems: tuple[Problem, ...]

    model: ClassVar[str] = "reduced"

    @property
    def runs(self) -> tuple[Problem, ...]:
        return self.problems

    def explain(self) -> list[dict]:
        """Rows {term, state, detail, declared}: what runs, what is off and what was declared."""
        problem = self.problems[0]
        system = assemble(problem)
        declared = self.spec.effects.declared
        rows = [{"term": row["term"], "state": row["state"], "detail": row["detail"],
                 "declared": None if row["effect"] is None else row["effect"] in declared}
                for row in system.explain()]
        strategy = METHODS[problem.method]
        mus = ", ".join(f"{p:g}" for p in self.spec.fluid.mu)
        rows.append({"term": "integration", "state": "on", "declared": None, "detail": (
            f"{problem.method} ({strategy.note}); rtol {problem.rtol:g}, solver rtol "
            f"{strategy.solver_rtol(problem.rtol):g}; t in (0, {problem.t_end:g}); "
            f"state {', '.join(system.layout)} in s = log h; mu = {mus}")})
        events = ("minimum gap (hdot = 0 upwards); crossings of h_ref = "
                  f"{problem.reference_height:g}")
        if problem.stop_height is not None:
            events += f"; stop when h rises through {problem.stop_height:g}"
        rows.append({"term": "events", "state": "on", "declared": None, "detail": events})
        return rows


def load_scene(path: str | Path):
    """Read, validate and compose a scene file; SpecError names the file and key on failure."""
    data, _ = read_toml(path, "scene file", "see scenes/paper-deformable.toml")
    return parse_scene(data, path)


def parse_scene(data: dict, path: str | Path | None = None):
    """Validate a scene given as a dict (the parsed TOML), dispatched on its ``model`` key."""
    path = Path(path) if path is not None else None
    kind = data.get("model", "reduced") if isinstance(data, dict) else "reduced"
    if kind not in SCENE_MODELS:
        kinds = ", ".join(sorted(map(repr, SCENE_MODELS)))
        raise SpecError(path, "model", f"must be one of {kinds} (default 'reduced'); "
                        f"got {kind!r}.")
    module, _, function = SCENE_MODELS[kind].partition(":")
    return getattr(import_module(module), function)(data, path)


def parse_reduced_scene(data: dict, path: Path | None = None) -> Scene:
    """A scene of the reduced rebound model: validated, cross-checked, one Problem per mu."""
    spec = validate(SceneSpec, data, path)
    _cross_check(spec, path)
    law = _build_law(spec.drag, path)
    name = path.stem if path is not None else "scene"
    label = spec.title or name
    problems = tuple(_problem(spec, law, mu, path, label) for mu in spec.fluid.mu)
    try:
        check_drag(problems[0])  # the law does not depend on mu: probe once
    except InputError as problem:
        key = "drag.file" if "table" in LAWS[spec.drag.law].parameters.values() else "drag"
        raise SpecError(path, key, str(problem)) from None
    return Scene(path=path, name=name, spec=spec, problems=problems)


_UNDECLARED = "which [effects] does not declare (an undeclared effect is off)"


def _cross_check(spec: SceneSpec, path: Path | None) -> None:
    fx, declared = spec.effects, spec.effects.declared
    if fx.spring and spec.body.k is None:
        raise SpecError(path, "body.k", "is required when effects.spring = true.")
    if spec.body.k is not None and "spring" not in declared:
        raise SpecError(path, "body.k", f"is used only by the spring, {_UNDECLARED}; declare "
                        "effects.spring = true (or false), or remove body.k.")
    if fx.shape_coupling and not fx.spring:
        raise SpecError(path, "effects.shape_coupling", "= true needs the spring (xi is the "
                        "spring's elongation; a rigid body has none); set effects.spring = true, "
                        "or shape_coupling = false.")
    if not fx.spring and (spec.initial.xi != 0.0 or spec.initial.xidot != 0.0):
        raise SpecError(path, "initial.xi", "xi and xidot must be 0 without the spring (a rigid "
                        "body has no spring); declare effects.spring = true or set them to 0.")
    _check_drag_parameters(spec, path)
    if spec.run.h_ref is not None and spec.run.h_ref > spec.initial.h:
        raise SpecError(path, "run.h_ref", f"must be <= initial.h = {spec.initial.h:g}; "
                        f"got {spec.run.h_ref:g}.")


def _check_drag_parameters(spec: SceneSpec, path: Path | None) -> None:
    """Every drag parameter must feed an effect the scene declares."""
    drag, declared = spec.drag, spec.effects.declared
    for key in LAWS[drag.law].coupling:
        value = getattr(drag, key)
        if value != 0.0 and "shape_coupling" not in declared:
            raise SpecError(path, f"drag.{key}", f"= {value:g} acts only through the shape "
                            f"coupling, {_UNDECLARED}; declare effects.shape_coupling = true "
                            f"(or false), or set drag.{key} = 0.")
    if drag.c3 > 0.0 and "farfield" not in declared:
        raise SpecError(path, "drag.c3", f"= {drag.c3:g} is used only by the far field, "
                        f"{_UNDECLARED}; declare effects.farfield = true (or false), or remove "
                        "drag.c3.")
    if spec.effects.farfield and drag.c3 == 0.0:
        raise SpecError(path, "effects.farfield", "is true but drag.c3 is 0; set drag.c3 > 0 "
                        "or effects.farfield = false.")


def _build_law(drag: _Drag, path: Path | None) -> DragLaw:
    """The registered law of the [drag] section, its parameters loaded by kind."""
    entry = LAWS[drag.law]
    params: dict = {}
    for key, kind in entry.parameters.items():
        params.update(_PARAMETER_LOADERS.get(kind, _as_given)(key, getattr(drag, key), path))
    try:
        return entry.factory(**params)
    except InputError as problem:
        raise SpecError(path, "drag", str(problem)) from None


def _as_given(key: str, value, path: Path | None) -> dict:
    return {key: value}


def _load_table(key: str, value: str, path: Path | None) -> dict:
    """A table file (relative to the scene's folder) -> the TableLaw's table and source."""
    from .tables import load_table  # lazy: only a table law needs the table layer

    file = Path(value).expanduser()
    if not file.is_absolute():
        file = (path.parent if path is not None else Path.cwd()) / file
    if not file.is_file():
        raise SpecError(path, f"drag.{key}", f"table file {str(file)!r} does not exist (a "
                        "relative path is taken from the scene file's folder).")
    try:
        table = load_table(file)
    except InputError as problem:
        raise SpecError(path, f"drag.{key}", f"cannot load table {str(file)!r}: {problem}"
                        ) from None
    return {"table": table, "source": file.name}


# parameter kind -> loader (key, value, scene path) -> the factory's keyword arguments
_PARAMETER_LOADERS: dict[str, Callable[[str, object, Path | None], dict]] = {
    "table": _load_table}


def _problem(spec: SceneSpec, law: DragLaw, mu: float, path: Path | None,
             label: str) -> Problem:
    body, start, run = spec.body, spec.initial, spec.run
    try:
        return Problem(law=law, mu=mu, M=body.M, m=body.m, k=body.k or 0.0, c3=spec.drag.c3,
                       h0=start.h, hdot0=start.hdot, xi0=start.xi, xidot0=start.xidot,
                       t_end=run.t_end, rtol=run.rtol, method=run.method, h_ref=run.h_ref,
                       stop_height=run.stop_height, effects=spec.effects.effects(), label=label,
                       max_evaluations=run.max_evaluations)
    except InputError as problem:
        raise SpecError(path, None, str(problem)) from None

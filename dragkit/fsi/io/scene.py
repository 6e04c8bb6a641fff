"""Scene files of the full model (``model = "fsi"``): TOML, validated, one run per viscosity.

The format (paper §4.2; every key is checked, unknown keys and effects are errors)::

    model = "fsi"
    dim = 2                   # 2: planar disk (plane strain); 3: axisymmetric ball
    title = "paper 4.2"
    [body]
    shape = "circle"          # the undeformed ball of radius R
    radius = 0.2
    rho = 1001.0              # solid density rho_s > 0
    G = 5e4                   # shear modulus > 0
    # nu = 0.45               # optional: compressible neo-Hookean with Poisson ratio nu
    [fluid]
    mu = [0.1]                # one run per value; 0 = vacuum (no fluid)
    rho = 1.0                 # rho_f >= 0, used only with effects.fluid_inertia
    [container]
    kind = "box"              # no-slip walls all round (N = 3: a cylinder of radius width/2)
    width = 0.8               # or kind = "half-space" (no width, height)
    height = 0.8
    [initial]
    gap = 0.3                 # lowest point of the ball above the wall, > 0
    velocity = -0.5           # vertical velocity of the whole ball (negative: down)
    [run]
    t_end = 1.2
    resolution = 1            # 0 coarse (tests), 1 default, 2 fine, 3 finest
    frames = [0.2, 0.4]       # times of VTU frames and profiles (default: t_end k/8, k < 8)
    stop_after_restitution = false  # true: stop once the ball is back at the initial gap
    surface_growth = 0.1      # ball's surface edges: growth away from the bottom (resolution's)
    surface_size = 4e-4       # ball's surface edge at the bottom point, m (resolution's)
    damping = 0.0             # the integrator's high-frequency damping alpha in [0, 0.25]
    gap_fraction = 0.05       # step rule |Delta h| <= f h, 0 < f <= 0.5 (resolution's)
    geometry_tol = 1e-3       # geometry iteration: mismatch / local gap, <= 0.05 (resolution's)
    adapt = true              # refine the ball's mesh where the gap thins (default true)
    [effects]                 # undeclared effects are off
    fluid_inertia = false     # rho_f dv/dt in the fluid
    fluid_convection = false  # and rho_f (v . grad) v: Navier-Stokes (needs fluid_inertia)
    body_force = 0.0          # net force per unit mass towards the wall (gravity - buoyancy)
    [compare]                 # optional: the reduced model of paper §4.3 (Fig. 2)
    reduced = "paper-deformable.toml"

Every problem is one :class:`dragkit.errors.SpecError` naming the file and the
dotted key, with the same messages as the reduced-model scenes and the table
specs (:mod:`dragkit.specfile`). This module imports no FEM code: scenes are
checked and explained in milliseconds.

>>> scene = parse_scene({"model": "fsi", "dim": 2,
...     "body": {"shape": "circle", "radius": 0.2, "rho": 1001.0, "G": 5e4},
...     "fluid": {"mu": [0.1, 0.01]}, "container": {"kind": "half-space"},
...     "initial": {"gap": 0.3, "velocity": -0.5}, "run": {"t_end": 1.2}})
>>> [p.mu for p in scene.parameters], scene.parameters[0].fluid_inertia
([0.1, 0.01], False)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, ClassVar, Literal

from pydantic import Field, StrictBool, field_validator

from ...errors import SpecError
from ...full_model_limits import (
    MAX_BALL_EDGES,
    MAX_DAMPING,
    MAX_GAP_FRACTION,
    MAX_GEOMETRY_TOL,
    ball_size_max,
    ball_surface_edges,
)
from ...scenes import TitledScene
from ...specfile import NonNegative, Number, Positive, Section, number_list, read_toml, validate
from ..control.records import FSIParameters
from ..control.regime import regime
from ..control.validate import SCENE_KEYS, ParameterError, check_parameters

__all__ = ["RESOLUTIONS", "FSIScene", "SceneSpec", "default_frames", "load_scene", "parse",
           "parse_scene"]

EXAMPLE = "see scenes/fsi-paper.toml"
# what the resolution levels mean (the driver maps them to mesh sizes and step bounds)
RESOLUTIONS = {0: "coarse (tests, seconds)", 1: "default", 2: "fine", 3: "finest (convergence)"}
DEFAULT_FRAMES = 7  # frames at t_end k / 8, k = 1..7, when run.frames is not declared
# the longest scene name (its file's stem): run files add "_muMU.owner.json" (~30 bytes), and
# a file name holds 255 bytes
MAX_SCENE_NAME = 200

_Section = Section


class BodySpec(_Section):
    """[body]: the undeformed ball (radius R), its density rho_s, modulus G, Poisson ratio nu."""

    shape: Literal["circle"]
    radius: Positive
    rho: Positive
    G: Positive
    nu: Annotated[float, Field(strict=True, gt=-1.0, lt=0.5)] | None = None


class FluidSpec(_Section):
    """[fluid]: viscosity mu >= 0 (one value or a list; 0 = vacuum) and density rho_f >= 0."""

    mu: tuple[float, ...]
    rho: NonNegative = 0.0

    @field_validator("mu", mode="before")
    @classmethod
    def _viscosities(cls, value):
        return number_list(value, "viscosity", allow_zero=True, unique=True)


class BoxSpec(_Section):
    """kind = "box": no-slip walls all round; N = 3: a cylinder of diameter ``width``."""

    kind: Literal["box"]
    width: Positive
    height: Positive


class HalfSpaceSpec(_Section):
    """kind = "half-space": the wall z = 0 only, truncated as the drag solver truncates it."""

    kind: Literal["half-space"]


class InitialSpec(_Section):
    """[initial]: the gap h0 > 0 and the vertical velocity of the whole ball."""

    gap: Number
    velocity: Number

    @field_validator("gap")
    @classmethod
    def _above_the_wall(cls, value):
        if value <= 0:
            raise ValueError(f"must be > 0 (the lowest point of the body above the wall); got "
                             f"{value!r}: the body touches or overlaps the wall")
        return value


class RunSpec(_Section):
    """[run]: end time, resolution level 0..3, frame times in (0, t_end], early stop, the
    ball mesh's sizes and its adaptivity, the integrator's settings."""

    t_end: Positive
    resolution: Annotated[int, Field(strict=True, ge=0, le=3)] = 1
    frames: tuple[Positive, ...] = ()
    stop_after_restitution: StrictBool = False
    surface_growth: Annotated[float, Field(strict=False, gt=0, le=1)] | None = None
    surface_size: Annotated[float, Field(strict=False, gt=0)] | None = None
    damping: Annotated[float, Field(strict=False, ge=0, le=MAX_DAMPING)] = 0.0
    gap_fraction: Annotated[float, Field(strict=False, gt=0, le=MAX_GAP_FRACTION)] | None = None
    geometry_tol: Annotated[float, Field(strict=False, gt=0, le=MAX_GEOMETRY_TOL)] | None = None
    adapt: StrictBool = True


class EffectsSpec(_Section):
    """[effects]: declared effects; anything not declared is off."""

    fluid_inertia: StrictBool = False
    fluid_convection: StrictBool = False
    body_force: Number = 0.0


class CompareSpec(_Section):
    """[compare]: a reduced-model scene drawn against the runs in Fig. 2 (path from the scene)."""

    reduced: str


class SceneSpec(_Section):
    """A whole FSI scene file."""

    model: Literal["fsi"]
    dim: Literal[2, 3]
    title: str = ""
    body: BodySpec
    fluid: FluidSpec
    container: Annotated[BoxSpec | HalfSpaceSpec, Field(discriminator="kind")]
    initial: InitialSpec
    run: RunSpec
    effects: EffectsSpec = EffectsSpec()
    compare: CompareSpec | None = None


@dataclass(frozen=True)
class FSIScene(TitledScene):
    """A validated FSI scene: its spec, one FSIParameters per viscosity, what was declared
    (a :class:`dragkit.scenes.SceneRecord`, as the reduced model's scenes are)."""

    path: Path | None
    name: str
    spec: SceneSpec
    parameters: tuple[FSIParameters, ...]
    declared: frozenset[str]  # dotted keys present in the file ("effects.body_force", ...)
    ladder: bool = False  # the runs are the levels of a ladder of resolutions (.ladder)
    # of a ladder: the runs that repeat a level on another time grid (.ladder.retimed), for
    # the noise floor; labelled apart from the level they repeat
    retimed: tuple[FSIParameters, ...] = ()

    model: ClassVar[str] = "fsi"

    @property
    def runs(self) -> tuple[FSIParameters, ...]:
        return self.parameters

    @property
    def reduced_scene(self) -> Path | None:
        """The reduced-model scene of [compare], resolved from the scene's folder."""
        return _reduced_scene(self.spec, self.path)

    def explain(self) -> list[dict]:
        """Rows {term, state, declared, detail}: what each run contains, and what not."""
        return explain_terms(self)


def load_scene(path: str | Path) -> FSIScene:
    """Read and validate an FSI scene file; SpecError names the file and key on failure."""
    data, _ = read_toml(path, "scene file", EXAMPLE)
    return parse_scene(data, path)


def parse(data: dict, path: str | Path | None = None) -> list[FSIParameters]:
    """The runs of a scene given as a dict (the parsed TOML): one FSIParameters per mu."""
    return list(parse_scene(data, path).parameters)


def parse_scene(data: dict, path: str | Path | None = None) -> FSIScene:
    """Validate a scene dict and build its runs."""
    path = Path(path) if path is not None else None
    spec = validate(SceneSpec, data, path)
    base = _parameters(spec, spec.fluid.mu[0])
    runs = tuple(replace(base, mu=mu) for mu in spec.fluid.mu)
    for k, run in enumerate(runs):
        try:
            check_parameters(run)
        except ParameterError as problem:
            entry = f"fluid.mu entry [{k}] = {run.mu!r}: " if len(runs) > 1 else ""
            raise SpecError(path, SCENE_KEYS.get(problem.field), f"{entry}{problem}") from None
    _cross_check(spec, path)
    declared = frozenset(f"{section}.{key}" for section, table in data.items()
                         if isinstance(table, dict) for key in table)
    name = path.stem if path is not None else "scene"
    return FSIScene(path=path, name=name, spec=spec, parameters=runs, declared=declared)


def _cross_check(spec: SceneSpec, path: Path | None) -> None:
    _check_name(path)
    R, gap = spec.body.radius, spec.initial.gap
    box = spec.container
    if isinstance(box, BoxSpec):
        if box.width / 2 <= R:
            raise SpecError(path, "container.width", f"the ball (radius {R:g}, centred on the "
                            f"axis) does not fit: width {box.width:g} must be > 2 R = {2 * R:g}, "
                            "with clearance at the sides; widen the box or shrink the ball.")
        if gap + 2 * R >= box.height:
            raise SpecError(path, "container.height", f"the ball does not fit: its top "
                            f"(gap + 2 R = {gap + 2 * R:g}) must lie below the lid at height "
                            f"{box.height:g}; raise the box or lower initial.gap.")
    size, largest = spec.run.surface_size, ball_size_max(R, spec.run.resolution)
    edges = ball_surface_edges(R, spec.run.resolution, size if size is not None and
                               size <= largest else None, spec.run.surface_growth)
    if edges > MAX_BALL_EDGES:
        key = "run.surface_size" if size is not None else "run.surface_growth"
        raise SpecError(path, key, f"the ball mesh would have ~{edges:.2g} surface edges (at "
                        f"most {MAX_BALL_EDGES}; the finest shipped scene ~1e3): raise "
                        "run.surface_size or run.surface_growth.")
    if size is not None and size > largest:
        raise SpecError(path, "run.surface_size", f"must be at most the ball mesh's largest "
                        f"edge, R/8 2^(1 - resolution) = {largest:g}; got {size:g}; lower it "
                        "or leave it out for the resolution's (2e-3 R 2^(1 - resolution)).")
    bad = [t for t in spec.run.frames if t > spec.run.t_end]
    if bad:
        raise SpecError(path, "run.frames", f"frame time {bad[0]:g} is after run.t_end = "
                        f"{spec.run.t_end:g}; every frame time must lie in (0, t_end].")
    frames = spec.run.frames
    if any(b <= a for a, b in zip(frames, frames[1:])):
        raise SpecError(path, "run.frames", f"must be strictly increasing; got {list(frames)}.")
    _check_compare(spec, path)


def _check_name(path: Path | None) -> None:
    """The scene's name (its file name) names its run files: it must fit a file name."""
    if path is not None and len(path.stem.encode()) > MAX_SCENE_NAME:
        raise SpecError(path, None, f"the scene's name (its file name without .toml) has "
                        f"{len(path.stem.encode())} bytes; its runs' files add their "
                        f"viscosity to it, so at most {MAX_SCENE_NAME} fit a file name: "
                        "rename the file.")


def _reduced_scene(spec: SceneSpec, path: Path | None) -> Path | None:
    """[compare] reduced: a relative path is taken from the scene's folder, else from the
    shipped scenes (so that a copy of a shipped scene still finds its reduced model)."""
    from ...shipped import shipped_dir

    if spec.compare is None:
        return None
    file = Path(spec.compare.reduced).expanduser()
    if file.is_absolute():
        return file
    beside = path.parent / file if path is not None else file
    shipped = shipped_dir("scenes")
    if not beside.is_file() and shipped is not None and (shipped / file).is_file():
        return shipped / file
    return beside


def _check_compare(spec: SceneSpec, path: Path | None) -> None:
    file = _reduced_scene(spec, path)
    if file is not None and not file.is_file():
        raise SpecError(path, "compare.reduced", f"{file}: no such scene file (a relative "
                        "path is taken from the scene's folder, then from the shipped scenes); "
                        "give the reduced-model scene to compare with, or drop [compare].")


def _parameters(spec: SceneSpec, mu: float) -> FSIParameters:
    box = spec.container
    width, height = (box.width, box.height) if isinstance(box, BoxSpec) else (None, None)
    return FSIParameters(
        dim=spec.dim, radius=spec.body.radius, rho_s=spec.body.rho, G=spec.body.G,
        nu=spec.body.nu, mu=mu, rho_f=spec.fluid.rho, container=box.kind, width=width,
        height=height, gap0=spec.initial.gap, velocity0=spec.initial.velocity,
        t_end=spec.run.t_end, resolution=spec.run.resolution,
        fluid_inertia=spec.effects.fluid_inertia,
        fluid_convection=spec.effects.fluid_convection, body_force=spec.effects.body_force,
        snapshot_times=tuple(spec.run.frames) or default_frames(spec.run.t_end),
        stop_after_restitution=spec.run.stop_after_restitution,
        surface_growth=spec.run.surface_growth, surface_size=spec.run.surface_size,
        damping=spec.run.damping, gap_fraction=spec.run.gap_fraction,
        geometry_tol=spec.run.geometry_tol, adapt=spec.run.adapt)


def default_frames(t_end: float) -> tuple[float, ...]:
    """Frame times of a scene that declares none: t_end k / 8, k = 1..7 (t_end has its own)."""
    return tuple(t_end * k / (DEFAULT_FRAMES + 1) for k in range(1, DEFAULT_FRAMES + 1))


def explain_terms(scene: FSIScene) -> list[dict]:
    """Rows {term, state, declared, detail} of the full model's terms (paper §2.1)."""
    spec, p, declared = scene.spec, scene.parameters[0], scene.declared
    mus = ", ".join(f"{mu:g}" for mu in spec.fluid.mu)
    vacuum = all(mu == 0.0 for mu in spec.fluid.mu)
    law = ("incompressible neo-Hookean W = (G/2)(|F|^2 - N), J = 1 (stress-NeoHooke)"
           if p.nu is None else f"compressible neo-Hookean, Poisson ratio nu = {p.nu:g}")
    hoop = "; the hoop stretch 1 + u_r/r in F (axisymmetric)" if p.dim == 3 else \
        "; plane strain"
    container = (f"box {p.width:g} x {p.height:g}, no-slip on every side"
                 + (" (a cylinder of radius width/2)" if p.dim == 3 else "")
                 if p.container == "box" else "half-space, truncated as the drag solver does")
    rows = [
        ("solid inertia", True, "body.rho", f"rho_s = {p.rho_s:g}, Lagrangian on the "
         "reference mesh"),
        ("elasticity law", True, "body.G", f"{law}, G = {p.G:g}{hoop}"),
        ("fluid viscosity", not vacuum, "fluid.mu",
         f"quasi-static Stokes, mu = {mus}" + ("; 0 = vacuum" if 0.0 in spec.fluid.mu else "")),
        ("fluid inertia", p.fluid_inertia, "effects.fluid_inertia",
         f"rho_f dv/dt with rho_f = {p.rho_f:g}" if p.fluid_inertia
         else "off: quasi-static Stokes (rho_f dv/dt is effects.fluid_inertia)"),
        ("fluid convection", p.fluid_convection, "effects.fluid_convection",
         "rho_f (v . grad) v, skew-symmetric, linearised about the carried velocity "
         "(Eulerian: mesh velocity w = 0)" if p.fluid_convection
         else "off" + ("" if p.fluid_inertia else " (needs effects.fluid_inertia)")
         + ": no (v . grad) v (effects.fluid_convection)"),
        ("body force", p.body_force != 0.0, "effects.body_force",
         f"{p.body_force:g} per unit mass towards the wall" if p.body_force != 0.0
         else "off (effects.body_force = 0 or not declared)"),
        ("container", True, "container.kind", container),
        ("numerics", True, "run.resolution", "sharp interface: the fluid mesh conforms to the "
         "ball and is regenerated (gmsh, gap-graded); monolithic Newton; dt from the gap, "
         "the local error and the elastic period (dragkit.fsi.control.driver)"),
        ("integrator damping", p.damping > 0, "run.damping",
         f"alpha = {p.damping:g}: the damped midpoint rule, its own loss reported as "
         "'damped'" if p.damping else "off: the implicit midpoint rule with a discrete "
         "gradient (energy-conserving; run.damping > 0 damps the highest frequencies)"),
        ("run", True, "run.t_end", f"t in (0, {p.t_end:g}); resolution {p.resolution} = "
         f"{RESOLUTIONS[p.resolution]}; gap0 = {p.gap0:g}, velocity0 = {p.velocity0:g}; "
         f"frames at t = {', '.join(f'{t:g}' for t in p.snapshot_times)}, t_min and t_end"
         + ("; stops once back at gap0 moving up" if p.stop_after_restitution else "")
         + ("; the ball's mesh refined where the gap thins (run.adapt)" if p.adapt
            else "; the ball's mesh fixed (run.adapt = false)")
         + (f"; step rule |dh| <= {p.gap_fraction:g} h (run.gap_fraction)"
            if p.gap_fraction is not None else "")
         + (f"; geometry iteration to {p.geometry_tol:g} of the local gap (run.geometry_tol)"
            if p.geometry_tol is not None else "")),
    ]
    rows = [{"term": term, "state": "on" if on else "off", "declared": key in declared,
             "detail": detail} for term, on, key, detail in rows]
    return rows + [{"term": f"regime, mu = {run.mu:g}", "state": "on", "declared": None,
                    "detail": regime_line(run)} for run in scene.parameters]


def regime_line(p: FSIParameters) -> str:
    """The run's regime numbers in one line (:func:`dragkit.fsi.control.regime.regime`)."""
    numbers = regime(p)
    parts = [f"Re = {numbers['reynolds']:.3g}", f"St = {numbers['stokes']:.3g}"]
    if "elastic_gap" in numbers:
        parts += [f"elastic gap {numbers['elastic_gap']:.3g}" + (
            f" (DSH; epsilon {numbers['dsh_parameter']:.2g})" if p.dim == 3
            else " (plane strain, (4 mu U R / (pi E*))^(1/2))")]
    if numbers["hertz_indentation"] is not None:
        kind = "sphere" if p.dim == 3 else "line contact"
        parts += [f"Hertz ({kind}): indentation {numbers['hertz_indentation']:.3g} "
                  f"= {numbers['hertz_indentation'] / p.radius:.3g} R, contact radius "
                  f"{numbers['hertz_contact_radius'] / p.radius:.3g} R, time "
                  f"{numbers['hertz_contact_time']:.3g}, peak pressure "
                  f"{numbers['hertz_peak_pressure']:.3g}"]
    if "hertz_over_elastic_gap" in numbers:
        parts += [f"indentation / elastic gap = {numbers['hertz_over_elastic_gap']:.3g}",
                  f"drainage gap {numbers['drainage_gap']:.3g} (Stefan's squeeze film of "
                  "the Hertz flat under the impact's impulse 2mU)",
                  f"turning gap {numbers['turning_gap']:.3g} (the scale of the rim's neck "
                  "when the contact's edge turns)"]
    return "; ".join(parts)

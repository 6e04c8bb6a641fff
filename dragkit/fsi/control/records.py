"""Plain records of the full model: one run's parameters, its samples, frames and result.

These are the contract between the numerical core (``dragkit.fsi.control.driver.run``), the
scene loader (``dragkit.fsi.io.scene``), the writers and the CLI. Units are the scene's
(the paper's §4.2 uses SI). Energies and forces are full-body values: meridian
integrals times :func:`dragkit.stokes.solve.geometry_factor` (2 pi r-weighted for
N = 3, both halves for N = 2, per unit length).
"""

from __future__ import annotations

from dataclasses import MISSING, asdict, dataclass, field, fields

import numpy as np

from ...fileio import json_digest, jsonable

# The geometry iteration's tolerance of every run made before the driver had a rule for it
# (dragkit.fsi.control.driver.GEOMETRY_TOL): the value of a result or checkpoint that records none.
LEGACY_GEOMETRY_TOL = 0.01


@dataclass(frozen=True)
class FSIParameters:
    """Everything one run needs: the ball, the fluid (one mu), the container, the run."""

    dim: int  # 2: planar disk (plane strain); 3: axisymmetric ball
    radius: float  # R, the ball's radius in the reference configuration
    rho_s: float  # solid density (reference configuration)
    G: float  # shear modulus
    nu: float | None  # Poisson ratio of the compressible variant; None = incompressible
    mu: float  # fluid viscosity (0: vacuum, no fluid at all)
    rho_f: float  # fluid density (used only with fluid_inertia)
    container: str  # "box" (no-slip walls all round) or "half-space"
    width: float | None  # box width (N = 3: the cylinder's diameter); None for half-space
    height: float | None  # box height; None for half-space
    gap0: float  # initial gap: lowest point of the ball above the wall
    velocity0: float  # initial vertical velocity of the whole ball (negative: down)
    t_end: float
    resolution: int  # 0 coarse (tests) ... 3 fine
    fluid_inertia: bool = False  # the declared effect rho_f dv/dt
    # the declared effect rho_f (v . grad) v (ALE with w = 0; needs fluid_inertia)
    fluid_convection: bool = False
    body_force: float = 0.0  # declared effect: net force per unit mass towards the wall
    snapshot_times: tuple[float, ...] = ()  # extra times for frames and profiles
    stop_after_restitution: bool = False  # end the run once it is back at gap0 moving up
    # growth of the ball's surface edges with the distance from the bottom point (None: the
    # resolution's, 0.1 * 2^(1 - resolution)); smaller resolves the rim of a flattened
    # bottom, where the low viscosities stop as "unresolved" on the default mesh
    surface_growth: float | None = None
    # the ball's surface edge length at the bottom point (None: the resolution's,
    # 2e-3 R 2^(1 - resolution)); the N = 3 ball's flattened bottom needs it finer near the axis
    surface_size: float | None = None
    # alpha of the damped midpoint rule (dragkit.solid.solid): 0 conserves energy exactly;
    # > 0 damps the highest frequencies and reports its own loss as the energy "damped"
    damping: float = 0.0
    # the step rule's gap fraction f, |Delta h| <= f h (None: the resolution's, 0.2 ... 0.025)
    gap_fraction: float | None = None
    # the geometry iteration's tolerance: the midpoint interface the fluid is meshed on may
    # differ from the step's by this fraction of the local gap (None: the resolution's)
    geometry_tol: float | None = None
    # refine the ball's mesh where the gap thins, carrying the state over
    # (dragkit.fsi.control.adapt); False: the fixed mesh of the resolution (and of every
    # record written before adaptivity). A scene's run.adapt defaults to true.
    adapt: bool = False


def parameters_record(params: FSIParameters) -> dict:
    """The parameters as plain JSON data (non-finite floats as None)."""
    return jsonable(asdict(params))


# Fields added after the digest named runs, left out of it while off: every run without them
# keeps the identity (owner files, sweep keys) it had before they existed.
DIGEST_OMITS_WHEN_OFF = ("fluid_convection", "adapt")


def parameters_digest(params: FSIParameters) -> str:
    """sha256 of the parameters' canonical JSON: the identity of a run's physics and numerics
    (the fields of DIGEST_OMITS_WHEN_OFF count only when on)."""
    record = parameters_record(params)
    for name in DIGEST_OMITS_WHEN_OFF:
        if not record[name]:
            del record[name]
    return json_digest(record)


def same_parameters(stored: dict, params: FSIParameters) -> bool:
    """Whether ``stored`` (a :func:`parameters_record`, maybe older) describes ``params``:
    a parameter added after it was written had its default value then."""
    defaults = {f.name: f.default for f in fields(FSIParameters) if f.default is not MISSING}
    return {**jsonable(defaults), **stored} == parameters_record(params)


@dataclass(frozen=True)
class Sample:
    """One row of the time series (one accepted step)."""

    t: float
    h: float  # minimum gap between the interface and the wall
    z_c: float  # centre-of-mass height
    w_c: float  # centre-of-mass vertical velocity
    kinetic: float  # solid (+ fluid with fluid_inertia) kinetic energy
    elastic: float  # stored elastic energy
    dissipated: float  # int_0^t int 2 mu |D v|^2
    energy_residual: float  # |E(t) + dissipated - E(0)| / E(0)
    shape_a: float  # exponent a of the bottom fit y = d1 + d2 |x|^a, d2 = 1/(2R) (§4.2)
    shape_d1: float
    dt: float  # the step that led to t
    unknowns: int  # unknowns of the coupled system in that step
    # the damped rule's own dissipation so far (run.damping; 0 for the midpoint rule, and
    # in checkpoints written before the column existed)
    damped: float = 0.0
    # max - min of the fluid pressure over the step's fluid (the film's peak; 0 in vacuum)
    pressure_range: float = 0.0
    x_min: float = 0.0  # distance from the axis of the lowest point (the rim of a dimple)
    h_axis: float = float("nan")  # the gap on the axis (the dimple's centre)


@dataclass(frozen=True)
class Frame:
    """The fields at one time, for VTU output and pictures (meridian half, current config)."""

    t: float
    fluid_points: np.ndarray  # (2, n) P2 node coordinates
    fluid_cells: np.ndarray  # (6, nt) P2 triangles (vertices, then edge midpoints 01 12 20)
    velocity: np.ndarray  # (2, n) fluid velocity at the nodes
    pressure: np.ndarray  # (n,) fluid pressure at the nodes (P1 interpolated to P2 nodes)
    solid_points: np.ndarray  # (2, ns) current coordinates X + u of the solid's P2 nodes
    solid_cells: np.ndarray  # (6, nts)
    displacement: np.ndarray  # (2, ns)
    solid_velocity: np.ndarray  # (2, ns)
    interface: np.ndarray  # (2, k) interface nodes, bottom point on the axis to top point
    # its place in the run's sequence of frames (the driver's; -1: not numbered), so that a
    # resumed run numbers its frames as the uninterrupted one
    index: int = -1


@dataclass(frozen=True)
class EnergyBudget:
    """The energy balance at one moment, full body (J; the meridian's times the geometry
    factor). Conserved up to Newton's tolerance and the fluid's ``transfer`` defect:
    ``total`` = kinetic + elastic + potential + the sinks - the sources = the initial energy.

    ``optional`` names the terms the run's effects switch on (the others are 0 and are not
    reported): with fluid_inertia ``fluid_kinetic`` (part of ``kinetic``), ``numerical``
    (backward Euler's loss of the fluid's kinetic energy, a sink) and ``transfer`` (the
    kinetic energy the carrying of the fluid velocity between meshes added: the balance's one
    defect, so the energy residual is |transfer| / E0); with fluid_convection ``convected``
    (carried out through the moving interface, a sink); with run.damping ``damped`` (the
    integrator's own loss, a sink); with run.adapt ``solid_transfer`` (the energy the
    carrying of the solid's state onto finer meshes added, a source).
    """

    kinetic: float  # the solid's and (fluid_inertia) the fluid's
    elastic: float
    potential: float
    dissipated: float  # int mu |D v|^2 over the run so far
    fluid_kinetic: float = 0.0
    numerical: float = 0.0
    transfer: float = 0.0
    convected: float = 0.0
    damped: float = 0.0
    solid_transfer: float = 0.0
    optional: tuple[str, ...] = ()

    @property
    def total(self) -> float:
        """What the balance conserves (see the class)."""
        return (self.kinetic + self.elastic + self.potential + self.dissipated
                + self.numerical + self.damped + self.convected - self.solid_transfer)

    @property
    def mechanical(self) -> float:
        """kinetic + elastic + potential: the initial energy at t = 0."""
        return self.kinetic + self.elastic + self.potential

    def as_dict(self) -> dict[str, float]:
        """The four terms every run has and the optional terms switched on."""
        names = ("kinetic", "elastic", "potential", "dissipated") + self.optional
        return {name: getattr(self, name) for name in names}


@dataclass
class RunResult:
    """The outcome of one run; failure is data (status, message), as in scipy.integrate."""

    parameters: FSIParameters
    # "ok"; "unresolved": the gap closed below what the meshes resolve (a resolution failure,
    # never contact: nothing touches in this model; the message says what would resolve it);
    # "failed": a numerical failure (the message says which)
    status: str
    message: str
    h_min: float
    t_min: float
    rebound: bool  # the centre of mass moved up again after t_min
    unresolved: bool
    restitution: float | None  # outgoing / incoming centre-of-mass speed at the initial gap
    energy_residual: float  # relative, at the end
    energy: dict[str, float]  # kinetic, elastic, dissipated at the end
    steps: int
    remeshes: int
    seconds: float
    samples: list[Sample] = field(default_factory=list)
    profile_at_h_min: np.ndarray | None = None  # (2, k) interface (x, z), lowest point at x = 0
    profiles: dict[float, np.ndarray] = field(default_factory=dict)  # at snapshot_times
    # wall seconds spent in meshing, fluid assembly and the Newton solves (solid assembly
    # included), the number of rejected steps and, under "rejected_by", that number by cause
    # (History.rejected_by)
    cost: dict = field(default_factory=dict)
    # the geometry iteration's tolerance the run used (a resumed checkpoint keeps its own;
    # results stored before it was recorded had the legacy one; None: the run never started)
    geometry_tol: float | None = LEGACY_GEOMETRY_TOL
    # checks that can fail by discretisation: "dissipation_at_h_min" (dragkit.fsi.numerics.check)
    checks: dict = field(default_factory=dict)
    # run.adapt: one record per refinement of the ball's mesh (t, nodes before and after,
    # surface edges, the energy changes of carrying the state over, full-body; the
    # constraint's defect before and after its projection), in the order they happened
    refinements: list[dict] = field(default_factory=list)

    @property
    def success(self) -> bool:
        """True for status "ok" only, as scipy.integrate's results say it."""
        return self.status == "ok"

    @property
    def unresolved_at_bottom(self) -> bool:
        """Unresolved at the wall the ball fell towards: a stop before the ball came
        back up through the initial gap. A stop after that (the restitution measured) is the
        approach to the lid of a box, where the coarse top of the solid mesh cannot resolve
        the gap; the bottom's h_min and the restitution are measured by then."""
        return self.status == "unresolved" and self.restitution is None

    @property
    def passed_minimum(self) -> bool:
        """The run went through h_min and rebounded from the bottom without touching it."""
        return self.rebound and (self.status == "ok" or (self.status == "unresolved"
                                                         and not self.unresolved_at_bottom))

"""The time driver of the full model: adaptive steps, checkpoints, frames (paper §4.2).

``run(params)`` builds the ball (:func:`dragkit.solid.ball`, graded at the bottom), the
solid (incompressible neo-Hookean, or NeoHooke(G, nu)), the container and the stepper
(:class:`.stepper.CoupledStepper`), and marches to ``t_end``. The loop knows only the
stepper's interface (``step(state, dt) -> (state, info)``, raising StepError or
UnresolvedGapError), as scipy.integrate's solvers are driven.

Step size. After every accepted step the next dt is the smallest of

* the gap rule: every interface node moves by at most GAP_FRACTION of its distance to
  the nearest wall (for the lowest point: |Delta h| <= GAP_FRACTION h, the reduced
  model's control in log h);
* the local error rule: the corrector differs from the extrapolated predictor
  u_n + dt v_n + dt^2 a_n / 2 by at most SHAPE_TOL R in the mass-weighted RMS norm (both
  are O(dt^3): the difference estimates the midpoint rule's local error; a max norm was
  ruled by the undamped high modes of single nodes and cut dt 40-fold at resolution 0);
* t_end / 50 (the first step is also at most 1/20 of the lowest elastic period from
  ``dragkit.solid.modes``);

a step that exceeds twice a rule (growth < REJECT_BELOW) is retried with the dt the rules
give (but at least MIN_CUT dt); a step whose gap went unresolved is retried with
dt / UNRESOLVED_CUT, and one whose Newton, mesh or geometry iteration fails with
dt / FAILED_CUT, and dt then stays below CEILING_BELOW times the failed step, a ceiling
that rises by 2 % per accepted step (without it, the growth by 2 after each success met
the same failure every other step near contact);
below DT_MIN t_end the run stops with status "failed" (or "unresolved" when the meshes
could not resolve the gap: a resolution failure, never contact, whose message says what
would resolve it) and the reason. Steps also land exactly on the frame times.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ...errors import InputError, IntegrityError, SolverError, UnresolvedGapError
from ...estimates import truncation_radius
from ...geometry import Sphere
from ...meshing import MeshSizing
from ...meshing.interface import Container
from ...reference import reference_drag
from ...solid import IncompressibleNeoHooke, NeoHooke, Solid, ball, modes
from ...stokes.solve import geometry_factor
from ..numerics.check import dissipation_check
from ..numerics.fluid import nodal_pressure
from ..numerics.solid_transfer import SolidTransfer, carry
from ..numerics.stepper import CoupledStepper, State, StepError, initial_state
from . import adapt
from . import checkpoint as ckpt
from .diagnostics import centre_of_mass, lowest_point, profile, shape_fit
from .history import History
from .records import EnergyBudget, Frame, FSIParameters, RunResult, Sample
from .validate import check_parameters

# Per resolution 0 ... 3: the gap fraction, the local error tolerance (relative to R), the
# fluid's level-0 size factor c (about 1/c cells across the local gap) and the geometry
# iteration's tolerance (relative to the local gap; see the note below it).
GAP_FRACTION = (0.2, 0.1, 0.05, 0.025)
SHAPE_TOL = (4e-4, 1e-4, 2.5e-5, 6e-6)
SIZE_FACTOR = (0.7, 0.5, 0.35, 0.25)
GEOMETRY_TOL = (1e-3, 3e-4, 1e-4, 3e-5)
# The geometry iteration leaves the fluid's interface off the step's by up to this fraction of
# the local gap: a node-to-node error, which the undamped stiff modes of the bottom surface
# nodes carry on from step to step. At 1e-2 (the rule before, records.LEGACY_GEOMETRY_TOL) it
# put a node-scale wave of 1-5e-6 m rms (up to 1 % of the gap) on the bottom from h ~ 4e-3 on,
# which finer bottom meshes resolved ever better, so that h_min fell with every refinement of
# the bottom. Paper run, resolution 1, bottom edge 2e-4, damping 0.05, gap fraction 0.05, at
# 1e-2, 1e-3, 1e-4: h_min 4.1506e-4, 4.2151e-4, 4.2147e-4; the wave ~2e-6, ~2e-7, ~3e-8 rms;
# 1016, 688, 673 steps (the tighter iteration is no slower: the wave had cost steps).
DT_MIN = 1e-10  # relative to t_end
# After a failed step dt <= 0.8 dt_failed, rising by 2 % per accepted step: a faster rise (10 %)
# came back to the failed size within ~8 steps and failed again (paper run, resolution 1: 99 of
# 687 steps rejected, 331 s of CPU, against 34 of 785 and 265 s at 2 %; h_min within 0.35 %).
CEILING_BELOW, CEILING_RISE = 0.8, 1.02
UNRESOLVED_CUT = 4  # an unresolved gap: the step is retried four times shorter
FAILED_CUT = 2  # a failed Newton, mesh or geometry iteration: twice shorter
REJECT_BELOW = 0.5  # the rules' growth below which an accepted-looking step is retried ...
MIN_CUT = 0.1  # ... with the rules' dt, but at least this fraction of the step
MAX_GROWTH, GROWTH_MARGIN = 2.0, 0.9  # the next dt: at most 2x, and 0.9 of the rules' own
# A checkpoint every CHECKPOINT_STEPS accepted steps, and the step after it begins on a new
# gmsh mesh; the steps between begin on that mesh moved (CoupledStepper.step(fresh=False)),
# with its sparsity pattern and PARDISO's analysis, unless it cannot be moved there. The
# trajectory depends on the step count only, so a resumed run is the uninterrupted one. Measured
# at N = 3, mu = 1e-3 near contact (3.7e4 unknowns, one thread, 300 s from the same checkpoint,
# side by side): 144 accepted steps (12 new meshes) against 99 with a new mesh at every step.
CHECKPOINT_STEPS = 20
TRUNCATION_BUDGET = 1e-4  # half-space: truncation error of the initial drag, relative


class Setup:
    """The solid, the stepper and the step-size rules of one run.

    ``batches``: the refinement requests of the ball's mesh so far (``run.adapt``; one
    (3, m) array per refinement, :mod:`.adapt`): the solid is built on the mesh they give.
    """

    def __init__(self, params: FSIParameters, batches: tuple[np.ndarray, ...] = ()):
        check_parameters(params)
        self.params = params
        self.level = k = min(params.resolution, len(GAP_FRACTION) - 1)
        self.gap_fraction = GAP_FRACTION[k] if params.gap_fraction is None \
            else params.gap_fraction
        self.shape_tol = SHAPE_TOL[k]
        self.container = container(params)
        self.factor = geometry_factor(params.dim)
        self.batches = tuple(batches)
        self.solid = self._solid(self.batches)
        self.stepper = self._stepper(self.solid, geometry_tolerance(params))
        self._numbering()

    def _solid(self, batches: tuple[np.ndarray, ...]) -> Solid:
        p = self.params
        mesh = ball(p.radius, p.dim, resolution=p.resolution, growth=p.surface_growth,
                    size_bottom=p.surface_size,
                    refine=np.hstack(batches) if batches else None)
        material = (IncompressibleNeoHooke(p.G) if p.nu is None else NeoHooke(p.G, p.nu))
        return Solid(mesh, material, p.rho_s, body_force=(0.0, -p.body_force),
                     damping=p.damping)

    def _stepper(self, solid: Solid, geometry_tol: float) -> CoupledStepper:
        p = self.params
        return CoupledStepper(solid, p.mu, self.container, radius=p.radius,
                              geometry_tol=geometry_tol,
                              sizing=MeshSizing(c=SIZE_FACTOR[self.level]),
                              rho_f=p.rho_f if p.fluid_inertia else 0.0,
                              convection=p.fluid_convection)

    def _numbering(self) -> None:
        n = self.solid.n_nodes
        self.z_dofs = n + np.arange(n)
        self.reference_z = self.solid.reference_points[1]

    def stepper_at(self, batches: int) -> CoupledStepper:
        """A stepper on the mesh of the first ``batches`` refinements (this one's if all)."""
        if batches == len(self.batches):
            return self.stepper
        return self._stepper(self._solid(self.batches[:batches]), self.geometry_tol)

    def refine(self, state: State) -> tuple[State, SolidTransfer] | None:
        """With ``run.adapt``, when the gap needs it (:mod:`.adapt`): the ball meshed again
        with the new requests and ``state`` carried onto it (the solid and the stepper are
        this one's from then on), and the transfer's record; None while none is needed.

        UnresolvedGapError when the refined mesh would be too large (the gap is too thin
        for the mesh to follow)."""
        if not self.params.adapt:
            return None
        stepper = self.stepper
        found = adapt.refinement(stepper.interface(state.y), stepper.reference_interface,
                                 self.container, self.params.resolution, self.params.radius)
        if found is None:
            return None
        batches = (*self.batches, found)
        try:
            solid = self._solid(batches)
        except InputError as error:
            raise UnresolvedGapError(f"unresolved: the ball's mesh cannot be refined further "
                                     f"for the gap at t = {state.t:.6g} ({error})") from None
        carried, record = carry(self.solid, solid, state)
        self.batches, self.solid = batches, solid
        self.stepper = self._stepper(solid, self.geometry_tol)
        self._numbering()
        return carried, record

    def period(self) -> float:
        """The lowest elastic period of the ball (on the mesh of the run's start)."""
        omega, _ = modes(self._solid(()) if self.batches else self.solid, 1)
        return 2 * math.pi / float(omega[0])

    @property
    def geometry_tol(self) -> float:
        """The geometry iteration's tolerance in use (the stepper's)."""
        return self.stepper.geometry_tol

    def dt_max(self) -> float:
        return self.params.t_end / 50

    def first_dt(self) -> float:
        p = self.params
        speed = abs(p.velocity0) or 1.0
        return min(self.dt_max(), self.gap_fraction * p.gap0 / speed, 0.05 * self.period())

    def energy(self, state: State) -> EnergyBudget:
        """The full-body energy budget of ``state`` (:class:`.records.EnergyBudget`), with
        the optional terms of the run's effects."""
        s, f, p = self.solid, self.factor, self.params
        optional = (("fluid_kinetic", "numerical", "transfer") if p.fluid_inertia else ()) \
            + (("convected",) if p.fluid_convection else ()) \
            + (("damped",) if p.damping else ()) + (("solid_transfer",) if p.adapt else ())
        return EnergyBudget(
            kinetic=f * (s.kinetic_energy(state.v) + state.fluid_kinetic),
            elastic=f * s.elastic_energy(state.y), potential=f * s.potential_energy(state.y),
            dissipated=f * state.dissipated, fluid_kinetic=f * state.fluid_kinetic,
            numerical=f * state.numerical, transfer=f * state.transfer,
            convected=f * state.convected, damped=f * state.damped,
            solid_transfer=f * state.solid_transfer, optional=optional)

    def sample(self, state: State, dt: float, unknowns: int, energy0: float,
               pressure_range: float = 0.0) -> Sample:
        interface = self.stepper.interface(state.y)
        e = self.energy(state)
        z_c, w_c = centre_of_mass(self.solid.mass, self.reference_z, self.z_dofs, state.y,
                                  state.v)
        a, d1 = shape_fit(interface, self.params.radius)
        h, x_min = lowest_point(interface)
        return Sample(t=state.t, h=h, z_c=z_c, w_c=w_c, kinetic=e.kinetic,
                      elastic=e.elastic, dissipated=e.dissipated,
                      energy_residual=abs(e.total - energy0) / max(abs(energy0), 1e-300),
                      shape_a=a, shape_d1=d1, dt=dt, unknowns=int(unknowns),
                      pressure_range=pressure_range, x_min=x_min,
                      h_axis=float(interface[1, 0]),  # the bottom wall is z = 0
                      damped=e.damped)

    def frame(self, state: State, info) -> Frame:
        s = self.solid
        n = s.n_nodes
        points = s.current_points(state.y)
        cells = s.geometry.mesh.dofs.element_dofs
        if info is not None and info.fluid is not None:
            mesh = info.fluid.mesh
            fluid_points, fluid_cells = mesh.doflocs, mesh.dofs.element_dofs
            velocity = info.velocity.reshape(2, -1)
            pressure = nodal_pressure(mesh, info.pressure)
        else:
            fluid_points, fluid_cells = np.zeros((2, 0)), np.zeros((6, 0), dtype=np.int64)
            velocity, pressure = np.zeros((2, 0)), np.zeros(0)
        return Frame(t=state.t, fluid_points=fluid_points, fluid_cells=fluid_cells,
                     velocity=velocity, pressure=pressure, solid_points=points,
                     solid_cells=cells, displacement=state.y[: 2 * n].reshape(2, n),
                     solid_velocity=state.v.reshape(2, n),
                     interface=self.stepper.interface(state.y))


def geometry_tolerance(params: FSIParameters) -> float:
    """The geometry iteration's tolerance of a new run: ``params.geometry_tol``, else the
    level's GEOMETRY_TOL (a resumed run keeps its checkpoint's instead)."""
    if params.geometry_tol is not None:
        return params.geometry_tol
    return GEOMETRY_TOL[min(params.resolution, len(GEOMETRY_TOL) - 1)]


def container(params: FSIParameters) -> Container:
    """The fluid's container; the half-space truncated as the drag solver would for gap0."""
    if params.container == "box":
        return Container("box", width=params.width, height=params.height)
    if params.container == "half-space":
        body = Sphere(params.radius)
        budget = TRUNCATION_BUDGET * reference_drag(params.dim, params.gap0, params.radius)
        return Container("half-space", L=truncation_radius(body, params.gap0, params.dim,
                                                            budget))
    raise InputError(f"`container` must be 'box' or 'half-space'; got {params.container!r}.")


def run(params: FSIParameters, *, checkpoint: Path | None = None, resume: bool = False,
        progress=None, observer=None, frame_times=()) -> RunResult:
    """Simulate the elastic ball's approach and rebound; failure is data (``status``).

    Parameters
    ----------
    params
        The run (:class:`~.records.FSIParameters`).
    checkpoint
        File for checkpoints (every CHECKPOINT_STEPS accepted steps); kept
        when the run fails, left in place when it finishes (the caller may remove it).
    resume
        Continue from ``checkpoint`` if it exists (bit-identical to an uninterrupted run).
    progress
        ``progress(t)`` after every accepted step.
    observer
        ``observer(frame)`` with a :class:`~.records.Frame` at each of ``frame_times``
        (and ``params.snapshot_times``), then at t_min and at the end.
    """
    check_parameters(params)
    start = time.perf_counter()
    times = sorted({float(t) for t in (*frame_times, *params.snapshot_times)
                    if 0 < t < params.t_end})
    if resume and checkpoint is not None and Path(checkpoint).exists():
        saved = ckpt.load(checkpoint, params)
        setup = Setup(params, saved.batches)  # on the ball mesh the state is on
        _check_sizes(checkpoint, saved.state, setup.solid)
        # continue with the tolerance the run began with (bit-identical resumption)
        setup.stepper.geometry_tol = saved.geometry_tol
    else:
        setup = Setup(params)
        saved = _start(setup)
    loop = _Loop(setup, saved, times, checkpoint, progress, observer, start)
    status, message = loop.march()
    return loop.result(status, message)


def _start(setup: Setup) -> ckpt.Checkpoint:
    """The run's state at t = 0, as a checkpoint would hold it."""
    p = setup.params
    state = initial_state(setup.solid, p.gap0 + p.radius, p.velocity0)
    history = History(gap0=p.gap0, speed0=abs(p.velocity0),
                      energy0=setup.energy(state).mechanical)
    history.add(setup.sample(state, 0.0, 0, history.energy0),
                profile(setup.stepper.interface(state.y)))
    return ckpt.Checkpoint(parameters=p, state=state, dt=setup.first_dt(), history=history,
                           frames_done=0, geometry_tol=setup.geometry_tol)


def _check_sizes(path, state: State, solid: Solid) -> None:
    """A checkpoint's state has the sizes of this run's solid (else it is not this run's)."""
    if state.y.size != solid.n_unknowns or state.v.size != solid.n_displacement:
        raise IntegrityError(
            f"{path}: the checkpoint's state has {state.y.size} unknowns and "
            f"{state.v.size} velocities, this run's solid {solid.n_unknowns} and "
            f"{solid.n_displacement}; it is kept as it is: delete it to start the run afresh.")


class _Loop:
    """The accepted/rejected-step loop and its side effects (frames, checkpoints)."""

    def __init__(self, setup: Setup, saved: ckpt.Checkpoint, times: list[float],
                 checkpoint: Path | None, progress, observer, start: float):
        """Continue from ``saved`` (a checkpoint, or :func:`_start`'s state at t = 0)."""
        self.setup, self.history, self.state, self.dt = setup, saved.history, saved.state, \
            saved.dt
        self.frames_done, self.times = saved.frames_done, times
        self.checkpoint, self.progress, self.observer = checkpoint, progress, observer
        self.start, self.seconds0 = start, saved.history.seconds
        self.info = None
        self.frame_at_min = saved.frame_at_min
        self.state_at_min = saved.state_at_min  # (y, v) of the lowest sample (the check's)
        self.batches_at_min = saved.batches_at_min  # ... on the mesh of so many refinements
        self.ceiling = saved.ceiling  # below a failed step size, rising by 2 % per success

    def march(self) -> tuple[str, str]:
        setup, p = self.setup, self.setup.params
        t_end = p.t_end
        while self.state.t < t_end * (1 - 1e-12):
            dt = min(self.dt, setup.dt_max(), t_end - self.state.t)
            if self.frames_done < len(self.times):
                dt = min(dt, self.times[self.frames_done] - self.state.t)
            fresh = self.history.steps % CHECKPOINT_STEPS == 0
            try:
                new, info = setup.stepper.step(self.state, dt, fresh=fresh)
            except UnresolvedGapError as error:
                if dt / UNRESOLVED_CUT < DT_MIN * t_end:
                    return "unresolved", str(error)
                self._reject(dt / UNRESOLVED_CUT, "unresolved")
                continue
            except StepError as error:
                if dt / FAILED_CUT < DT_MIN * t_end:
                    return "failed", f"the step fell below {DT_MIN * t_end:.1e}: {error}"
                self.ceiling = CEILING_BELOW * dt
                self._reject(dt / FAILED_CUT, error.cause)
                continue
            moved = self._gap_ratio(self.state, new)
            growth = min(self.setup.gap_fraction / max(moved, 1e-300),
                         (setup.shape_tol / max(info.predictor_shape, 1e-300)) ** (1 / 3))
            self.history.remeshes += info.meshes
            if growth < REJECT_BELOW:
                if dt * growth / FAILED_CUT < DT_MIN * t_end:
                    return "failed", f"the step fell below {DT_MIN * t_end:.1e}"
                self._reject(dt * max(growth, MIN_CUT), "growth")
                continue
            self._accept(new, info, dt)
            try:
                self._refine()
            except UnresolvedGapError as error:
                return "unresolved", str(error)
            except SolverError as error:
                return "failed", f"the state could not be carried onto the refined mesh: {error}"
            if p.stop_after_restitution and self.history.restitution is not None:
                return "ok", "back at the initial gap moving up (the restitution is measured)"
            self.ceiling *= CEILING_RISE
            self.dt = min(dt * min(MAX_GROWTH, GROWTH_MARGIN * growth), self.ceiling)
            if self.checkpoint is not None and self.history.steps % CHECKPOINT_STEPS == 0:
                self._save()
        return "ok", "reached t_end"

    def _reject(self, dt: float, cause: str) -> None:
        history = self.history
        history.rejected += 1
        history.rejected_by[cause] = history.rejected_by.get(cause, 0) + 1
        self.dt = dt

    def _gap_ratio(self, old: State, new: State) -> float:
        """max over interface nodes of |change of the distance to the walls| / that distance.

        For the lowest point this is |Delta h| / h. Tangential motion of the Lagrangian
        nodes along the surface (the bottom spreads as it flattens) does not count.
        """
        stepper = self.setup.stepper
        a = stepper.local_gap(stepper.interface(old.y))
        b = stepper.local_gap(stepper.interface(new.y))
        return float(np.max(np.abs(b - a) / np.maximum(np.minimum(a, b), 1e-300)))

    def _accept(self, new: State, info, dt: float) -> None:
        setup, history = self.setup, self.history
        self.state, self.info = new, info
        history.steps += 1
        for key, value in info.cost.items():
            history.cost[key] = history.cost.get(key, 0.0) + value
        interface = setup.stepper.interface(new.y)
        pressure_range = float(np.ptp(info.pressure)) if info.pressure is not None \
            and info.pressure.size else 0.0
        lowest = history.add(setup.sample(new, dt, info.unknowns, history.energy0,
                                          pressure_range),
                             profile(interface))
        if lowest:
            self.state_at_min = (new.y, new.v)
            self.batches_at_min = len(setup.batches)
        if lowest and self.observer is not None:
            self.frame_at_min = setup.frame(new, info)
        if self.frames_done < len(self.times) and \
                new.t >= self.times[self.frames_done] * (1 - 1e-12):
            history.profiles[self.times[self.frames_done]] = profile(interface)
            if self.observer is not None:
                self.observer(replace(setup.frame(new, info), index=self.frames_done))
            self.frames_done += 1
        if self.progress is not None:
            self.progress(new.t)

    def _refine(self) -> None:
        """Refine the ball's mesh if the gap needs it (run.adapt) and record the transfer."""
        refined = self.setup.refine(self.state)
        if refined is None:
            return
        self.state, record = refined
        f, energy0 = self.setup.factor, self.history.energy0
        self.history.refinements.append({
            "t": record.t, "nodes_before": record.nodes_before,
            "nodes_after": record.nodes_after, "surface_edges": record.surface_edges,
            "energy_change": f * record.energy_change,
            "relative_energy_change": f * record.energy_change / energy0,
            "kinetic_change": f * record.kinetic_change,
            "elastic_change": f * record.elastic_change,
            "constraint_before": record.constraint_before,
            "constraint_after": record.constraint_after})

    def _save(self) -> None:
        self.history.seconds = self.seconds0 + time.perf_counter() - self.start
        ckpt.save(self.checkpoint, ckpt.Checkpoint(
            parameters=self.setup.params, state=self.state, dt=self.dt,
            history=self.history, frames_done=self.frames_done, ceiling=self.ceiling,
            geometry_tol=self.setup.geometry_tol, frame_at_min=self.frame_at_min,
            state_at_min=self.state_at_min, batches=self.setup.batches,
            batches_at_min=self.batches_at_min))

    def result(self, status: str, message: str) -> RunResult:
        setup, history = self.setup, self.history
        history.seconds = self.seconds0 + time.perf_counter() - self.start
        if status != "ok" and self.checkpoint is not None:
            self._save()
        if self.observer is not None:
            # numbered after the frame times delivered, as in an uninterrupted run
            index = self.frames_done
            if self.frame_at_min is not None:
                self.observer(replace(self.frame_at_min, index=index))
                index += 1
            # a resumed run that ends before accepting a step has no fluid fields of its own
            # to show: its last frame was written by the run it resumes
            if self.info is not None or setup.params.mu == 0.0:
                self.observer(replace(setup.frame(self.state, self.info), index=index))
        h_min, t_min = history.minimum()
        last = history.samples[-1]
        energy = setup.energy(self.state).as_dict()
        return RunResult(
            parameters=setup.params, status=status, message=message, h_min=h_min,
            t_min=t_min, rebound=history.rebound(), unresolved=status == "unresolved",
            restitution=history.restitution, energy_residual=last.energy_residual,
            energy=energy, steps=history.steps, remeshes=history.remeshes,
            seconds=history.seconds, samples=list(history.samples),
            profile_at_h_min=history.profile_at_h_min, profiles=dict(history.profiles),
            cost={**history.cost, "rejected": history.rejected,
                  "rejected_by": dict(history.rejected_by)},
            geometry_tol=setup.geometry_tol, checks=self._checks(),
            refinements=list(history.refinements))

    def _checks(self) -> dict:
        """The dissipation check at the lowest sample (:mod:`..numerics.check`); a failure
        to mesh or solve it is recorded, not raised (the run's own result stands)."""
        if self.setup.params.mu == 0.0 or self.state_at_min is None:
            return {}
        try:
            found = dissipation_check(self.setup.stepper_at(self.batches_at_min),
                                      *self.state_at_min)
        except (SolverError, InputError) as problem:
            found = {"error": f"{type(problem).__name__}: {problem}"}
        return {"dissipation_at_h_min": found}

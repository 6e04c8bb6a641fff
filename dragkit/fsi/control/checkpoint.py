"""Checkpoints of a full-model run: one versioned, sealed record in one npz, written atomically.

The file holds the arrays (the solid's state, the samples, the interface at h_min, the
profiles, the frame at the minimum so far) and a JSON header with the scalars, the
parameters and VERSION, sealed by the sha256 of the content (:func:`dragkit.fileio.
write_sealed`): no pickle, and a file changed after it was written is refused. The
driver continues from it exactly as it would have gone on (the fluid mesh is rebuilt
from the interface; the quasi-static fluid has no state of its own, and with fluid_inertia
the fluid velocity field at t is stored with its mesh), so a resumed run is bit-identical to
an uninterrupted one.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from ...errors import IntegrityError
from ...fileio import read_sealed, write_sealed
from ..numerics.stepper import State
from ..numerics.transfer import FluidField
from .history import History, samples_from
from .records import LEGACY_GEOMETRY_TOL, Frame, FSIParameters, same_parameters

VERSION = 6  # 3: a sealed record (its sha256) with the frame at the minimum so far;
#              4, 5: the samples' pressure_range, x_min and h_axis columns; the state at
#              the minimum (the dissipation check's); 6: the ball mesh's refinements
FRAME_ARRAYS = tuple(f.name for f in fields(Frame) if f.name not in ("t", "index"))


@dataclass
class Checkpoint:
    """The state after an accepted step, the next step size and the history so far."""

    parameters: FSIParameters
    state: State
    dt: float
    history: History
    frames_done: int  # how many of the requested frame times were delivered
    ceiling: float = math.inf  # the step-size ceiling after a failed step
    # the geometry iteration's tolerance the run uses (older checkpoints: the legacy one)
    geometry_tol: float = LEGACY_GEOMETRY_TOL
    frame_at_min: Frame | None = None  # the fields at the lowest sample so far (with frames)
    state_at_min: tuple | None = None  # (y, v) at the lowest sample so far (the check's)
    # run.adapt: the refinement requests of the ball's mesh, one (3, m) array per refinement
    # (the solid of the state is built from them), and how many the state at the minimum had
    batches: tuple = ()
    batches_at_min: int = 0
    version: int = VERSION


def save(path: str | Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically, as a sealed npz (:func:`.write_sealed`)."""
    history, state = checkpoint.history, checkpoint.state
    meta = {
        "version": checkpoint.version, "parameters": asdict(checkpoint.parameters),
        "t": state.t, "dissipated": state.dissipated, "dt": checkpoint.dt,
        "last_dt": state.last_dt, "fluid_kinetic": state.fluid_kinetic,
        "transfer": state.transfer, "numerical": state.numerical, "damped": state.damped,
        "convected": state.convected,
        "frames_done": checkpoint.frames_done,
        "ceiling": None if math.isinf(checkpoint.ceiling) else checkpoint.ceiling,
        "geometry_tol": checkpoint.geometry_tol,
        "history": {k: getattr(history, k) for k in (
            "gap0", "speed0", "energy0", "restitution", "steps", "remeshes", "rejected",
            "rejected_by", "seconds", "cost")},
        "profile_times": list(history.profiles),
        "frame_at_min_t": (None if checkpoint.frame_at_min is None
                           else checkpoint.frame_at_min.t),
        "solid_transfer": state.solid_transfer, "refinements": history.refinements,
        "batches": len(checkpoint.batches), "batches_at_min": checkpoint.batches_at_min,
    }
    arrays = {"y": state.y, "v": state.v, "a": state.a, "samples": history.table()}
    optional = {"w": state.w, "dv": state.dv, "surface_pressure": state.surface_pressure,
                "profile_at_h_min": history.profile_at_h_min}
    arrays |= {name: value for name, value in optional.items() if value is not None}
    if state.fluid is not None:
        arrays |= {"fluid_points": state.fluid.points, "fluid_cells": state.fluid.cells,
                   "fluid_velocity": state.fluid.velocity}
    for k, profile in enumerate(history.profiles.values()):
        arrays[f"profile_{k}"] = profile
    arrays |= {f"batch_{k}": batch for k, batch in enumerate(checkpoint.batches)}
    if checkpoint.state_at_min is not None:
        arrays |= dict(zip(("min_y", "min_v"), checkpoint.state_at_min))
    if checkpoint.frame_at_min is not None:
        arrays |= {f"frame_{name}": getattr(checkpoint.frame_at_min, name)
                   for name in FRAME_ARRAYS}
    write_sealed(path, meta, arrays)


def load(path: str | Path, parameters: FSIParameters) -> Checkpoint:
    """Read a checkpoint written by :func:`save` for these ``parameters``.

    IntegrityError (an InputError; the file is left as it is) when it is not one: not
    dragkit's, edited, truncated, of an older version or of other parameters.
    """
    meta, arrays = read_sealed(path, "checkpoint of the full model")
    try:
        return _read(path, parameters, meta, arrays)
    except IntegrityError:
        raise
    except (ValueError, KeyError, TypeError, IndexError) as problem:
        reason = str(problem).splitlines()[0] if str(problem) else type(problem).__name__
        raise IntegrityError(f"{path}: not a readable checkpoint of the full model ({reason}); "
                             "it is kept as it is: delete it, or run without --resume to start "
                             "afresh.") from None


def _read(path, parameters: FSIParameters, meta: dict, data: dict) -> Checkpoint:
    if meta.get("version") != VERSION:
        raise IntegrityError(f"{path}: checkpoint version {meta.get('version')} is not "
                             f"{VERSION}; delete it to start the run afresh.")
    if not same_parameters(meta["parameters"], parameters):
        raise IntegrityError(f"{path}: the checkpoint belongs to other parameters; delete "
                             "it or resume with the parameters it was written for.")
    h = meta["history"]
    history = History(gap0=h["gap0"], speed0=h["speed0"], energy0=h["energy0"],
                      samples=samples_from(data["samples"]),
                      profile_at_h_min=data.get("profile_at_h_min"),
                      profiles={float(t): data[f"profile_{k}"]
                                for k, t in enumerate(meta["profile_times"])},
                      restitution=h["restitution"], steps=h["steps"],
                      remeshes=h["remeshes"], rejected=h["rejected"],
                      rejected_by=dict(h.get("rejected_by", {})),  # older: not recorded
                      seconds=h["seconds"], cost=h["cost"],
                      refinements=list(meta["refinements"]))
    state = State(t=meta["t"], y=data["y"], v=data["v"], a=data["a"],
                  dissipated=meta["dissipated"], w=data.get("w"), last_dt=meta["last_dt"],
                  fluid=(FluidField(points=data["fluid_points"], cells=data["fluid_cells"],
                                    velocity=data["fluid_velocity"])
                         if "fluid_points" in data else None),
                  fluid_kinetic=meta["fluid_kinetic"], transfer=meta["transfer"],
                  numerical=meta["numerical"], dv=data.get("dv"), damped=meta["damped"],
                  convected=meta.get("convected", 0.0),  # 0 in checkpoints before the effect
                  surface_pressure=data.get("surface_pressure"),
                  solid_transfer=meta["solid_transfer"])
    frame = None
    if meta["frame_at_min_t"] is not None:
        frame = Frame(t=meta["frame_at_min_t"],
                      **{name: data[f"frame_{name}"] for name in FRAME_ARRAYS})
    checkpoint = Checkpoint(parameters=parameters, state=state, dt=meta["dt"],
                            history=history, frames_done=meta["frames_done"],
                            ceiling=math.inf if meta["ceiling"] is None else meta["ceiling"],
                            geometry_tol=meta["geometry_tol"], frame_at_min=frame,
                            state_at_min=((data["min_y"], data["min_v"]) if "min_y" in data
                                          else None),
                            batches=tuple(data[f"batch_{k}"] for k in range(meta["batches"])),
                            batches_at_min=int(meta["batches_at_min"]))
    _check_state(path, checkpoint)
    return checkpoint


def _check_state(path, checkpoint: Checkpoint) -> None:
    """Refuse a state no run can have written: non-finite numbers, velocity and acceleration
    of other shapes (the driver checks the sizes against its solid)."""
    state, history = checkpoint.state, checkpoint.history
    finite = all(np.all(np.isfinite(a)) for a in (state.y, state.v, state.a))
    scalars = (state.t, state.dissipated, checkpoint.dt, history.energy0, history.gap0)
    if not finite or not all(math.isfinite(x) for x in scalars) or not checkpoint.dt > 0:
        raise IntegrityError(f"{path}: the checkpoint's state is not finite (or its step not "
                             "positive) as a run's must be; it is kept as it is: delete it to "
                             "start the run afresh.")
    batches = checkpoint.batches
    if not all(b.ndim == 2 and b.shape[0] == 3 and np.all(np.isfinite(b)) for b in batches) \
            or not 0 <= checkpoint.batches_at_min <= len(batches):
        raise IntegrityError(f"{path}: the checkpoint's refinements of the ball's mesh are not "
                             "a run's; it is kept as it is: delete it to start the run afresh.")
    if state.a.shape != state.v.shape:
        raise IntegrityError(f"{path}: the checkpoint's arrays do not fit together; it is kept "
                             "as it is: delete it to start the run afresh.")

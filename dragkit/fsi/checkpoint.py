"""Checkpoints of a full-model run: one versioned record in one npz file, written atomically.

The file holds the arrays (the solid's state, the samples, the interface at h_min, the
profiles) and a JSON string ``meta`` with the scalars, the parameters and VERSION. The
driver continues from it exactly as it would have gone on (the fluid mesh is rebuilt
from the interface; the quasi-static fluid has no state of its own, and with fluid_inertia
the fluid velocity field at t is stored with its mesh), so a resumed run is bit-identical to
an uninterrupted one.
"""

from __future__ import annotations

import json
import math
import zipfile
from dataclasses import MISSING, asdict, dataclass, fields
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..fileio import atomic_path, jsonable
from .history import History
from .records import LEGACY_GEOMETRY_TOL, FSIParameters
from .stepper import State
from .transfer import FluidField

VERSION = 2  # 2: the predictor state (w, last_dt) and the fluid_inertia state (the damped
#              rule's dv and damped, added later, default to None and 0 when absent, and the
#              geometry tolerance to LEGACY_GEOMETRY_TOL)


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
    version: int = VERSION


def save(path: str | Path, checkpoint: Checkpoint) -> None:
    """Write ``checkpoint`` to ``path`` atomically (an npz file whatever the suffix)."""
    history, state = checkpoint.history, checkpoint.state
    meta = {
        "version": checkpoint.version, "parameters": asdict(checkpoint.parameters),
        "t": state.t, "dissipated": state.dissipated, "dt": checkpoint.dt,
        "last_dt": state.last_dt, "fluid_kinetic": state.fluid_kinetic,
        "transfer": state.transfer, "numerical": state.numerical, "damped": state.damped,
        "frames_done": checkpoint.frames_done,
        "ceiling": None if math.isinf(checkpoint.ceiling) else checkpoint.ceiling,
        "geometry_tol": checkpoint.geometry_tol,
        "history": {k: getattr(history, k) for k in (
            "gap0", "speed0", "energy0", "restitution", "steps", "remeshes", "rejected",
            "seconds", "cost")},
        "profile_times": list(history.profiles),
    }
    arrays = {"y": state.y, "v": state.v, "a": state.a, "samples": history.table()}
    if state.w is not None:
        arrays["w"] = state.w
    if state.dv is not None:
        arrays["dv"] = state.dv
    if state.surface_pressure is not None:
        arrays["surface_pressure"] = state.surface_pressure
    if state.fluid is not None:
        arrays |= {"fluid_points": state.fluid.points, "fluid_cells": state.fluid.cells,
                   "fluid_velocity": state.fluid.velocity}
    if history.profile_at_h_min is not None:
        arrays["profile_at_h_min"] = history.profile_at_h_min
    for k, profile in enumerate(history.profiles.values()):
        arrays[f"profile_{k}"] = profile
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez(handle, meta=np.array(json.dumps(jsonable(meta))), **arrays)


def load(path: str | Path, parameters: FSIParameters) -> Checkpoint:
    """Read a checkpoint written by :func:`save` for these ``parameters``.

    InputError (the file is left as it is) when it is not one: damaged, truncated, of an
    older version or of other parameters.
    """
    try:
        return _read(path, parameters)
    except InputError:
        raise
    except (OSError, EOFError, ValueError, KeyError, TypeError, zipfile.BadZipFile) as problem:
        reason = str(problem).splitlines()[0] if str(problem) else type(problem).__name__
        raise InputError(f"{path}: not a readable checkpoint of the full model ({reason}); "
                         "delete it, or run without --resume to start afresh.") from None


def _read(path: str | Path, parameters: FSIParameters) -> Checkpoint:
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        if meta.get("version") != VERSION:
            raise InputError(f"{path}: checkpoint version {meta.get('version')} is not "
                             f"{VERSION}; delete it to start the run afresh.")
        # a parameter added after the checkpoint was written had its default value then
        defaults = {f.name: f.default for f in fields(FSIParameters)
                    if f.default is not MISSING}
        if {**jsonable(defaults), **meta["parameters"]} != jsonable(asdict(parameters)):
            raise InputError(f"{path}: the checkpoint belongs to other parameters; delete "
                             f"it or resume with the parameters it was written for.")
        h = meta["history"]
        history = History(gap0=h["gap0"], speed0=h["speed0"], energy0=h["energy0"],
                          samples=History.samples_from(data["samples"]),
                          profile_at_h_min=(data["profile_at_h_min"].copy()
                                            if "profile_at_h_min" in data else None),
                          profiles={float(t): data[f"profile_{k}"].copy()
                                    for k, t in enumerate(meta["profile_times"])},
                          restitution=h["restitution"], steps=h["steps"],
                          remeshes=h["remeshes"], rejected=h["rejected"],
                          seconds=h["seconds"], cost=h["cost"])
        state = State(t=meta["t"], y=data["y"].copy(), v=data["v"].copy(),
                      a=data["a"].copy(), dissipated=meta["dissipated"],
                      w=data["w"].copy() if "w" in data else None,
                      last_dt=meta.get("last_dt", 0.0),
                      fluid=(FluidField(points=data["fluid_points"].copy(),
                                        cells=data["fluid_cells"].copy(),
                                        velocity=data["fluid_velocity"].copy())
                             if "fluid_points" in data else None),
                      fluid_kinetic=meta.get("fluid_kinetic", 0.0),
                      transfer=meta.get("transfer", 0.0), numerical=meta.get("numerical", 0.0),
                      dv=data["dv"].copy() if "dv" in data else None,
                      damped=meta.get("damped", 0.0),
                      surface_pressure=(data["surface_pressure"].copy()
                                        if "surface_pressure" in data else None))
    return Checkpoint(parameters=parameters, state=state, dt=meta["dt"], history=history,
                      frames_done=meta["frames_done"],
                      ceiling=math.inf if meta.get("ceiling") is None else meta["ceiling"],
                      geometry_tol=meta.get("geometry_tol", LEGACY_GEOMETRY_TOL))

"""One full-model run (one viscosity), as a task for this process, a local worker or Dask.

Only the standard library is imported at import time, so that a spawned worker
sets its thread environment (:func:`dragkit.executor.initialize_worker`)
before numpy and MKL load. The driver is named by its import path
("module:function", default :data:`DRIVER`), so that tests and other cores can
stand in for it in worker processes too.

A task is a :class:`RunTask`; the record returned is a dict {"key", "label",
"result" (:class:`~dragkit.fsi.control.records.RunResult`), "resumed", "reused", "worker"}.
"""

from __future__ import annotations

import importlib
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["DRIVER", "RunTask", "resolve_driver", "run_task"]

DRIVER = "dragkit.fsi.control.driver:run"


@dataclass(frozen=True)
class RunTask:
    """One run to compute: what (parameters, driver), where its files and checkpoints go."""

    key: str  # the run's label and a digest of its parameters and driver
    label: str  # the run's name in files and messages: SCENE_muMU
    parameters: object  # fsi.control.records.FSIParameters (not imported: stdlib only here)
    driver: str  # "module:function"
    run_dir: str | None  # the run's output folder; None: no files
    checkpoint: str  # the driver's checkpoint file
    done: str  # the finished result (a sealed record: .result_file), reused with resume
    resume: bool


def resolve_driver(name: str):
    """The callable named "module:function"."""
    module, _, attribute = name.partition(":")
    return getattr(importlib.import_module(module), attribute)


def run_task(task: RunTask, progress=None) -> dict:
    """Run (or resume, or reuse) one run; write its files; return its record.

    Failure is data: a driver that raises :class:`~dragkit.errors.DragkitError`
    gives a result with status "failed" and the message; the checkpoint is kept.
    An :class:`~dragkit.errors.InputError` (parameters the driver refuses) propagates.
    """
    from ...errors import DragkitError, InputError
    from ..control.result_file import load_result, save_result
    from .output import FrameWriter, write_run

    params = task.parameters
    done, checkpoint = Path(task.done), Path(task.checkpoint)
    run_dir = Path(task.run_dir) if task.run_dir is not None else None
    record = {"key": task.key, "label": task.label, "resumed": False, "reused": False,
              "worker": {"host": platform.node(), "pid": os.getpid()}}
    if task.resume and done.is_file():
        result = load_result(done, params)
        if result is not None:
            if run_dir is not None:
                write_run(run_dir, result, task.label)
            return {**record, "result": result, "reused": True}
    resume = task.resume and checkpoint.is_file()
    observer = FrameWriter(run_dir, task.label, resume=resume) if run_dir else None
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    try:
        result = resolve_driver(task.driver)(
            params, checkpoint=checkpoint, resume=resume, progress=progress, observer=observer,
            frame_times=params.snapshot_times)
    except InputError:
        raise
    except DragkitError as problem:
        result = _failed(params, f"{type(problem).__name__}: {problem}",
                         time.perf_counter() - start)
    if run_dir is not None:
        write_run(run_dir, result, task.label)
    if result.status == "ok":
        save_result(done, result)
        checkpoint.unlink(missing_ok=True)  # the finished result replaces it
    return {**record, "result": result, "resumed": resume}


def _failed(params, message: str, seconds: float):
    from ..control.records import RunResult

    nan = float("nan")
    return RunResult(parameters=params, status="failed", message=message, h_min=nan,
                     t_min=nan, rebound=False, unresolved=False, restitution=None,
                     energy_residual=nan, energy={}, steps=0, remeshes=0, seconds=seconds,
                     geometry_tol=None)


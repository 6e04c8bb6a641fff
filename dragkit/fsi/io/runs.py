"""Run a scene: one full-model run per viscosity, here or on the table sweeps' executors.

``simulate(scene)`` runs every viscosity of an :class:`~dragkit.fsi.io.scene.FSIScene`.
With ``jobs = 1`` and no scheduler the runs go one after the other in this
process (with a progress callback over simulated time); otherwise they go
through :func:`dragkit.executor.run_calls`, the local-process and Dask
machinery of the drag tables (one MKL thread per worker).

Every run checkpoints to ``CHECKPOINTS/RUN.ckpt`` (the driver's format), where
CHECKPOINTS is ``OUT/checkpoints`` with an output folder, else the folder
``SCENE.checkpoints`` beside the scene file. A finished run stores its result as
``RUN.done`` there (a sealed record, :mod:`.result_file`; and drops the checkpoint);
with ``resume`` a finished run is reused and an interrupted one continues from its
checkpoint. A failed run keeps its checkpoint. A shipped scene (one in dragkit's own
``scenes/`` folder) keeps its checkpoints in the working folder instead, never in the
installed package.

One writer per run: ``simulate`` holds ``CHECKPOINTS/RUN.lock`` (:mod:`dragkit.lockfile`)
for every run of the scene while it runs, and a second process that wants one of them
is refused, naming the holder. ``CHECKPOINTS/RUN.owner.json`` records the sha256 of the
run's parameters; a run of other parameters under the same name (another scene of the
same name, an edited scene) is refused unless ``force`` replaces the old one.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ...errors import InputError
from ...fileio import read_sealed_json, write_sealed_json
from ..control.records import RunResult, parameters_digest
from .scene import FSIScene
from .worker import DRIVER, RunTask, run_task

__all__ = ["RETIMED", "FSIRun", "checkpoint_dir", "ended", "make_tasks", "run_label", "simulate",
           "stored"]

Progress = Callable[[str, float, float], None]  # progress(label, t, t_end)


@dataclass
class FSIRun:
    """One run of a scene: its result, where its files are, how it was obtained."""

    label: str
    result: RunResult
    run_dir: Path | None
    resumed: bool = False  # continued from a checkpoint
    reused: bool = False  # the finished result of an earlier call

    @property
    def ok(self) -> bool:
        return self.result.success


RETIMED = "retimed"  # marks the label of a ladder's level run again on another time grid


def run_label(scene: FSIScene, params) -> str:
    """The run's name in files: ``SCENE_muMU``; ``SCENE_muMU_rLEVEL`` for a run of a ladder
    of resolutions (:mod:`.ladder`: each level is a run of its own), and
    ``SCENE_muMU_rLEVEL_retimed`` for the ladder's level repeated on another time grid
    (``scene.retimed``, :func:`.ladder.retimed`)."""
    label = f"{scene.name}_mu{params.mu:g}"
    if not scene.ladder:
        return label
    label = f"{label}_r{params.resolution}"
    return f"{label}_{RETIMED}" if params in scene.retimed else label


def checkpoint_dir(scene: FSIScene, out_dir: str | Path | None) -> Path:
    """OUT/checkpoints, or SCENE.checkpoints beside the scene file (or in the working folder)."""
    if out_dir is not None:
        return Path(out_dir) / "checkpoints"
    folder = scene.path.parent if scene.path is not None else Path.cwd()
    if _is_shipped(folder):
        folder = Path.cwd()
    return folder / f"{scene.name}.checkpoints"


def _is_shipped(folder: Path) -> bool:
    from ...shipped import shipped_dir

    shipped = shipped_dir("scenes")
    return shipped is not None and folder.resolve() == shipped.resolve()


def ended(scene: FSIScene, out_dir: str | Path) -> tuple:
    """The scene's parameters whose runs in ``out_dir`` have ended: a stored result, or a run
    folder with its run.json (a run that stopped with a checkpoint, such as an unresolved stop,
    has the latter; ``simulate(..., resume=True)`` takes it to its end again in a few steps)."""
    store = checkpoint_dir(scene, out_dir)

    def has_ended(p) -> bool:
        label = run_label(scene, p)
        return (store / f"{label}.done").exists() or (Path(out_dir) / label / "run.json").exists()

    return tuple(p for p in scene.parameters if has_ended(p))


def stored(scene: FSIScene, out_dir: str | Path) -> list[FSIRun]:
    """The scene's finished runs stored in ``out_dir`` (their RUN.done), read without running
    or locking anything: a finished result is sealed and written atomically, so another
    process may be running the scene's other runs meanwhile. In the scene's order; runs with
    no stored result (not finished, or stopped before the end) are left out."""
    from ..control.result_file import load_result

    found = []
    for task in make_tasks(scene, out_dir):
        result = load_result(task.done, task.parameters) if Path(task.done).is_file() else None
        if result is not None:
            found.append(FSIRun(label=task.label, result=result, run_dir=Path(task.run_dir),
                                reused=True))
    return found


def make_tasks(scene: FSIScene, out_dir: str | Path | None = None, *, resume: bool = False,
               driver: str = DRIVER) -> list[RunTask]:
    """One task per viscosity."""
    store = checkpoint_dir(scene, out_dir)
    tasks = []
    for params in scene.parameters:
        label = run_label(scene, params)
        # the run's identity: its parameters' canonical digest, and the driver that runs it
        digest = hashlib.sha256(f"{parameters_digest(params)}:{driver}".encode())
        tasks.append(RunTask(
            key=f"{label}-{digest.hexdigest()[:12]}", label=label, parameters=params,
            driver=driver, resume=resume,
            run_dir=str(Path(out_dir) / label) if out_dir is not None else None,
            checkpoint=str(store / f"{label}.ckpt"), done=str(store / f"{label}.done")))
    return tasks


def simulate(scene: FSIScene, out_dir: str | Path | None = None, *, jobs: int = 1,
             scheduler: str | None = None, resume: bool = False, driver: str = DRIVER,
             progress: Progress | None = None, force: bool = False) -> list[FSIRun]:
    """Run every viscosity of ``scene``; with ``out_dir`` write the files of every run.

    Parameters
    ----------
    scene : the validated scene (:func:`dragkit.fsi.io.scene.load_scene`).
    out_dir : folder of the run folders (:mod:`dragkit.fsi.io.output`); None: no files.
    jobs, scheduler : local worker processes, or the address of a Dask scheduler.
    resume : reuse finished runs and continue interrupted ones from their checkpoints.
    driver : "module:function" of the time driver (default ``dragkit.fsi.control.driver:run``).
    progress : ``progress(label, t, t_end)`` after each step (in this process) or after
        each finished run (workers).
    force : replace runs of other parameters stored under the same names (else refused).

    Returns the runs in the scene's order. Failure is data: see ``FSIRun.ok``. Raises
    LockError (an InputError) if another process is writing one of the runs, InputError
    if a run of other parameters is stored under one of their names (without ``force``).
    """
    from ...lockfile import hold_all

    if jobs < 1:
        raise InputError(f"`jobs` must be >= 1; got {jobs}.")
    tasks = make_tasks(scene, out_dir, resume=resume, driver=driver)
    _check_writable(checkpoint_dir(scene, out_dir))
    locks = {f"the run {task.label} in {Path(task.checkpoint).parent}":
             Path(task.checkpoint).with_suffix(".lock") for task in tasks}
    with hold_all(locks):
        for task in tasks:
            _claim(task, force)
        return _run_tasks(tasks, jobs, scheduler, progress)


def _check_writable(store: Path) -> None:
    """The checkpoint folder can be made and written, before any work."""
    import tempfile

    try:
        store.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=store).close()
    except OSError as problem:
        raise InputError(f"cannot write the checkpoints into {store}: "
                         f"{problem.strerror or problem}; give a writable folder with --out DIR."
                         ) from None


def _claim(task: RunTask, force: bool) -> None:
    """Record this task's parameters as its run's; refuse (or, with force, clear) another's."""
    import shutil

    owner = Path(task.checkpoint).with_suffix(".owner.json")
    digest = parameters_digest(task.parameters)
    stored = (read_sealed_json(owner, "record of the run's parameters").get("parameters_sha256")
              if owner.is_file() else None)
    if stored is None and task.run_dir is not None:  # a run written before owner files
        stored = _stored_digest(Path(task.run_dir) / "run.json", "parameters_sha256")
    if stored not in (None, digest):
        if not force:
            raise InputError(
                f"{owner.parent}: the run {task.label} there has other parameters (sha256 "
                f"{stored[:12]}..., this scene's {digest[:12]}...); give another --out or scene "
                f"name, or pass --force to replace it.")
        for stale in (Path(task.checkpoint), Path(task.done)):
            stale.unlink(missing_ok=True)
        if task.run_dir is not None:
            shutil.rmtree(task.run_dir, ignore_errors=True)
    if stored != digest:
        write_sealed_json(owner, {"run": task.label, "parameters_sha256": digest})


def _stored_digest(path: Path, key: str) -> str | None:
    import json

    try:
        value = json.loads(path.read_text(encoding="utf-8")).get(key)
    except (OSError, ValueError, AttributeError):
        return None
    return value if isinstance(value, str) else None


def _run_tasks(tasks: list[RunTask], jobs: int, scheduler: str | None,
               progress: Progress | None) -> list[FSIRun]:
    records: dict[str, dict] = {}
    if jobs == 1 and scheduler is None:
        for task in tasks:
            notify = _step_progress(progress, task)
            records[task.key] = run_task(task, progress=notify)
    else:
        from ...executor import run_calls

        def on_record(record: dict) -> None:
            records[record["key"]] = record
            if progress is not None:
                t_end = record["result"].parameters.t_end
                progress(record["label"], t_end, t_end)

        run_calls(run_task, tasks, on_record, jobs=jobs, scheduler=scheduler)
    return [FSIRun(label=task.label, result=records[task.key]["result"],
                   run_dir=Path(task.run_dir) if task.run_dir else None,
                   resumed=records[task.key]["resumed"], reused=records[task.key]["reused"])
            for task in tasks]


def _step_progress(progress: Progress | None, task: RunTask):
    if progress is None:
        return None
    label, t_end = task.label, task.parameters.t_end
    return lambda t: progress(label, float(t), t_end)

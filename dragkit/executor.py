"""Run independent tasks in spawned local worker processes or on a Dask cluster.

The machinery of the drag-table sweeps (:mod:`dragkit.tables.sweep`) and of the full
model's viscosity sweeps (:mod:`dragkit.fsi.io.runs`): a task is any picklable object
with a ``key`` and a ``label``; ``function(task)`` must be importable by the workers and
import its heavy modules lazily (this module imports the standard library only, so that
a spawned worker sets its thread environment before numpy and MKL load).

Local: a ``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` spawned workers, one
MKL/OpenMP thread each (:data:`WORKER_ENVIRONMENT`; the measurements are in
:mod:`dragkit.tables.worker`), at most ``jobs`` tasks in flight; a pass can end early at
a task's deadline (the table sweeps' timeout). Dask: ``scheduler`` is the address of a
cluster, whose workers must have dragkit installed.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from .errors import InputError, SolverError

__all__ = ["THREAD_VARIABLES", "WORKER_ENVIRONMENT", "initialize_worker", "pool_pass",
           "run_calls", "run_dask"]

WORKER_ENVIRONMENT = {
    "MKL_NUM_THREADS": "1",  # one thread per worker: the workers are the parallelism
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_CBWR": "COMPATIBLE",  # conditional numerical reproducibility across CPUs
}
THREAD_VARIABLES = tuple(WORKER_ENVIRONMENT)

_TERMINATE_WAIT = 5.0  # seconds to wait for a terminated worker to exit
_WATCHDOG_PERIOD = 1.0  # seconds between checks that the parent process is alive


def initialize_worker(environment: dict[str, str]) -> None:
    """Spawned-worker initializer: thread settings, Ctrl-C to the parent, exit with it.

    The parent catches KeyboardInterrupt and terminates the workers; a worker
    that also received SIGINT would print a traceback of its own. If the
    parent is killed (kill -9), the worker would wait for tasks forever (a
    multiprocessing queue gives it both ends of its pipe, so no EOF comes): a
    watchdog thread ends it when its parent is gone.
    """
    os.environ.update(environment)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True,
                     name="dragkit-parent-watchdog").start()


def _exit_with_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_WATCHDOG_PERIOD)
    os._exit(1)  # the parent is gone: nobody will read our results


def run_calls(function: Callable, tasks: list, on_record, *,
              jobs: int = 1, scheduler: str | None = None) -> dict:
    """Run ``function(task)`` for every task on the sweep's executors; returns their description.

    ``function`` must be importable by the workers and import its heavy modules lazily;
    each task needs a key and a label (a table point, :class:`dragkit.fsi.io.worker.RunTask`);
    ``on_record`` gets each returned record in the parent as it arrives. No timeout.
    """
    if scheduler is not None:
        run_dask(tasks, scheduler, on_record, function, key_prefix="dragkit-run")
        return {"kind": "dask", "scheduler": scheduler}
    jobs = max(1, int(jobs))
    queue = deque(tasks)
    while queue:  # no timeout: a pass ends only when the queue is empty
        pool_pass(queue, jobs, None, on_record, function)
    return {"kind": "processes", "jobs": jobs, "environment": WORKER_ENVIRONMENT}


def pool_pass(queue: deque, jobs: int, timeout: float | None, on_record,
              function: Callable) -> list:
    """Run tasks from ``queue`` in one pool until it is empty or a point times out.

    Returns the tasks that timed out (their pool is then torn down and the other
    points in flight are put back at the front of the queue).
    """
    before = set(multiprocessing.active_children())
    executor = ProcessPoolExecutor(
        max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
        initializer=initialize_worker, initargs=(WORKER_ENVIRONMENT,))
    running: dict = {}  # future -> (task, deadline)
    try:
        while queue or running:
            while queue and len(running) < jobs:
                task = queue.popleft()
                deadline = time.monotonic() + timeout if timeout else float("inf")
                running[executor.submit(function, task)] = (task, deadline)
            expired = _collect(running, on_record)
            if expired:
                queue.extendleft(reversed([task for task, _ in running.values()]))
                _terminate(executor, before)
                return expired
    except BrokenProcessPool as problem:
        _terminate(executor, before)
        lost = ", ".join(task.label for task, _ in running.values())
        raise SolverError(f"a worker process died while computing {lost} ({problem}); the "
                          "finished points are stored, rerun to retry the rest") from None
    except BaseException:  # KeyboardInterrupt included: stop the workers, keep the store
        _terminate(executor, before)
        raise
    executor.shutdown(wait=True)
    return []


def _collect(running: dict, on_record) -> list:
    """Wait for the first finished point (or deadline); return the tasks past their deadline."""
    next_deadline = min(deadline for _, deadline in running.values())
    wait_for = None if math.isinf(next_deadline) else max(0.0, next_deadline - time.monotonic())
    done, _ = wait(running, timeout=wait_for, return_when=FIRST_COMPLETED)
    for future in done:
        running.pop(future)
        on_record(future.result())
    now = time.monotonic()
    expired = [future for future, (_, deadline) in running.items() if deadline <= now]
    return [running.pop(future)[0] for future in expired]


def _terminate(executor: ProcessPoolExecutor, before: set) -> None:
    """Cancel what is queued and terminate the pool's worker processes (public APIs only)."""
    workers = set(multiprocessing.active_children()) - before
    executor.shutdown(wait=False, cancel_futures=True)
    for process in workers:
        process.terminate()
    for process in workers:
        process.join(_TERMINATE_WAIT)
    # join the pool's manager thread now that its workers are gone: left running, it was
    # still registered at interpreter exit, whose wakeup then wrote to a closed pipe (EBADF,
    # a traceback on stderr after Ctrl-C, one run in four with fast points)
    executor.shutdown(wait=True)


# --- Dask -------------------------------------------------------------------------------
def run_dask(tasks: list, scheduler: str, on_record, function: Callable, *,
             key_prefix: str) -> None:
    """Run ``function(task)`` on the Dask cluster at ``scheduler``; ``on_record`` in order of
    completion. InputError if dask.distributed is missing or the scheduler unreachable."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError("`--scheduler` needs dask.distributed; install it with "
                         "pip install 'dragkit[dask]'.") from None
    try:
        # the address first: a Client built on 'host' without a port raised at once but
        # then blocked the interpreter's exit for 40 s, printing a traceback
        from distributed.comm.addressing import get_address_host_port, parse_address

        if parse_address(scheduler)[0] != "inproc":
            get_address_host_port(scheduler)
        client = Client(scheduler, set_as_default=False, timeout="20s")
    except (OSError, TimeoutError, ValueError) as problem:
        raise InputError(f"cannot reach the Dask scheduler at {scheduler!r} ({problem}); "
                         "start one (`dask scheduler`) or check the address.") from None
    futures = []
    try:
        futures = client.map(function, tasks, key=[f"{key_prefix}-{t.key}" for t in tasks],
                             pure=False)
        with client.as_current():  # as_completed needs a current client
            for future in as_completed(futures):
                on_record(future.result())
    except BaseException:
        client.cancel(futures)
        raise
    finally:
        client.close()

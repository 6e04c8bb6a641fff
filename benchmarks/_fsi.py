"""Shared pieces of the full-model benchmarks: options, the run folder, the result rows."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

from dragkit.fsi.io.output import summary
from dragkit.fsi.io.worker import DRIVER

from . import harness

SCENES = harness.ROOT / "scenes"
FIGURES = harness.ROOT / "scenes" / "figures"


def parser(doc: str, *, jobs: int = 1):
    """The harness's options with --driver and --fresh; --out is the folder of the run
    folders (benchmarks/results/fsi, shared by the scripts: finished runs are reused)."""
    options = harness.parser(doc, "fsi", jobs=jobs)
    options.add_argument("--driver", default=DRIVER,
                         help="module:function of the time driver (default: the real core)")
    options.add_argument("--fresh", action="store_true",
                         help="run everything again instead of reusing finished runs")
    return options


def is_real(args) -> bool:
    """True with the real core and not --quick: only then are results and figures published."""
    return args.driver == DRIVER and not args.quick


def results_dir(args) -> Path:
    """benchmarks/results with the real core; the --out folder otherwise (a stand-in driver,
    or --quick)."""
    return harness.RESULTS if is_real(args) else args.out


def row(run) -> dict:
    """A benchmark row: the --json summary of a run plus its cost per step."""
    data = summary(run.result)
    steps = max(run.result.steps, 1)
    return {"label": run.label, **data, "seconds_per_step": run.result.seconds / steps}


def publish(args, source: Path, name: str) -> Path | None:
    """Copy a figure into scenes/figures (the README's figures), with the real core only."""
    if not is_real(args) or not source.is_file():
        return None
    FIGURES.mkdir(parents=True, exist_ok=True)
    target = FIGURES / name
    shutil.copyfile(source, target)
    return target


QUICK_T_END = 0.02  # --quick: the first run of a scene at resolution 0, to t = 0.02 (a few steps)


def quick_scene(scene):
    """The scene cut to its first run, at resolution 0 and t_end = QUICK_T_END."""
    first = dataclasses.replace(scene.parameters[0], resolution=0, t_end=QUICK_T_END,
                                snapshot_times=())
    return dataclasses.replace(scene, parameters=(first,))

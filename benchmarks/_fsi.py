"""Shared pieces of the full-model benchmarks: options, the run folder, the result rows."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from dragkit.fsi.io.output import summary
from dragkit.fsi.io.worker import DRIVER

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
RESULTS = ROOT / "benchmarks" / "results"
FIGURES = ROOT / "scenes" / "figures"
OUT = RESULTS / "fsi"  # the run folders (shared by the scripts: finished runs are reused)


def parser(description: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--driver", default=DRIVER,
                        help="module:function of the time driver (default: the real core)")
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the run folders")
    parser.add_argument("--fresh", action="store_true",
                        help="run everything again instead of reusing finished runs")
    return parser


def is_real(args) -> bool:
    """True with the real core: only then are results and figures published."""
    return args.driver == DRIVER


def results_dir(args) -> Path:
    """benchmarks/results with the real core; the --out folder with a stand-in driver."""
    return RESULTS if is_real(args) else args.out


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

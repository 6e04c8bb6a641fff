"""Issue 14: the reduced model derived from the paper's ball, against the paper's and the FSI.

Runs ``dragkit calibrate`` on scenes/fsi-sweep.toml (N = 2, the paper's disk, mu = 0.1 ...
1e-3) and scenes/fsi-sweep-3d.toml (N = 3): the modal reduction, the drag table of the
mode-shape family (rtol 1e-4, 13 gaps x 7 deformations), the fits of the paper's law,
the derived reduced-model scene and the comparison with the paper's §4.1 model (and,
with --with-fsi, with the full model through dragkit.fsi.control.driver; without it the
comparison has the two reduced models only). Outputs go to out/calibrate-N2 and
out/calibrate-N3 (resumable); the figures and the numbers are copied to
benchmarks/figures/ and benchmarks/results/.

With --with-fsi the full-model runs are those of benchmarks/fsi_sweep.py --levels (the folder
benchmarks/results/fsi is linked as OUT/fsi, so finished runs are reused): the ladder's runs
at --fsi-level (default 2, the finest level of the sweep's ladders; labels ``_rK``);
--finished-only then compares the viscosities whose run at that level has ended
(dragkit.fsi.io.runs.ended) and runs none (a filtered copy of the scene, under the same
name, goes to OUT). --scene FILE calibrates
another FSI scene of the one --dim (for example scenes/fsi-paper.toml; its modal reduction is
on that scene's ball mesh); outputs then go to
out/calibrate-STEM and benchmarks/results/calibrate-STEM.json.

Usage: python -m studies.calibrate_paper [--jobs 2] [--dim 2 3]
           [--with-fsi [--fsi-level K] [--finished-only]] [--scene FILE]
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import shutil
import sys
import time
from pathlib import Path

from benchmarks import harness
from dragkit.calibrate import calibrate
from dragkit.errors import InputError
from dragkit.fileio import jsonable
from dragkit.fsi.io.ladder import ladder_scene
from dragkit.fsi.io.runs import ended
from dragkit.fsi.io.scene import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = {2: ROOT / "scenes" / "fsi-sweep.toml", 3: ROOT / "scenes" / "fsi-sweep-3d.toml"}


def main(argv=None) -> int:
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("--jobs", type=int, default=2)
    options.add_argument("--dim", type=int, nargs="+", default=[2, 3])
    options.add_argument("--with-fsi", action="store_true",
                         help="also run the full model (5 viscosities at --fsi-level: hours)")
    options.add_argument("--fsi-level", type=int, default=2, choices=range(4),
                         help="with --with-fsi: the ladder level of the full-model runs")
    options.add_argument("--finished-only", action="store_true",
                         help="with --with-fsi: only the viscosities whose runs have finished")
    options.add_argument("--scene", type=Path,
                         help="another FSI scene of the one --dim (for example "
                              "scenes/fsi-paper.toml); its results are named after it")
    args = options.parse_args(argv)
    if args.scene is not None and len(args.dim) != 1:
        options.error("--scene needs exactly one --dim")
    with_fsi = args.with_fsi and importlib.util.find_spec("dragkit.fsi.control.driver") is not None
    results = ROOT / "benchmarks" / "results"
    figures = ROOT / "benchmarks" / "figures"
    results.mkdir(parents=True, exist_ok=True)
    for dim in args.dim:
        scene = SCENES[dim] if args.scene is None else args.scene.resolve()
        label = f"N{dim}" if args.scene is None else scene.stem
        out = ROOT / "out" / f"calibrate-{label}"
        start, cpu = time.perf_counter(), time.process_time()
        paper = ROOT / "scenes" / "paper-deformable.toml"
        name = scene.stem
        if with_fsi:
            scene = _share_fsi_runs(scene, out, args.finished_only, args.fsi_level)
        report = calibrate(scene, out, n_h=13, n_xi=7, rtol=1e-4, jobs=args.jobs,
                           with_fsi=with_fsi, paper_scene=paper,
                           fsi_level=args.fsi_level if with_fsi else None,
                           progress=lambda name, done, total: print(
                               f"\r{name}: {done}/{total}", end="", file=sys.stderr))
        seconds = time.perf_counter() - start
        shutil.copyfile(out / f"{name}-fig2-three-models.png",
                        figures / f"calibrate-{label}-fig2-three-models.png")
        record = {"dim": dim, "with_fsi": with_fsi,
                  "fsi_level": args.fsi_level if with_fsi else None,
                  "reduction": report.reduction.as_dict(),
                  "unconverged": report.unconverged, "verdicts": report.verdicts,
                  "comparison": report.rows, "notes": report.notes,
                  "seconds": seconds, "parent_cpu_seconds": time.process_time() - cpu}
        harness.write_result(results / f"calibrate-{label}.json", jsonable(record))
        print(f"calibrate-{label}: {seconds:.1f} s, unconverged {report.unconverged}")
    return 0


def _share_fsi_runs(scene: Path, out: Path, finished_only: bool, level: int) -> Path:
    """Link the sweep's run folder as OUT/fsi; with ``finished_only`` write the scene with
    the viscosities whose run at ladder ``level`` has finished only (same file name: the
    runs' labels stay the same)."""
    out.mkdir(parents=True, exist_ok=True)
    runs = ROOT / "benchmarks" / "results" / "fsi"
    runs.mkdir(parents=True, exist_ok=True)
    link = out / "fsi"
    if not link.exists():
        link.symlink_to(runs, target_is_directory=True)
    if not finished_only:
        return scene
    done = sorted((p.mu for p in ended(ladder_scene(load_scene(scene), [level]), runs)),
                  reverse=True)
    if not done:
        raise SystemExit(f"no finished run of {scene.name} in {runs}")
    text = scene.read_text()
    text = re.sub(r"^mu = \[.*\]", f"mu = {done}", text, count=1, flags=re.M)
    text = re.sub(r'^reduced = "(.+)"', lambda m: f'reduced = "{scene.parent / m.group(1)}"',
                  text, count=1, flags=re.M)
    copy = out / scene.name
    copy.write_text(text)
    return copy


if __name__ == "__main__":
    try:
        sys.exit(main())
    except InputError as problem:  # a scene or body the calibration refuses: one line
        sys.exit(f"calibrate_paper: {problem}")

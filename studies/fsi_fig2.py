"""The paper's Fig. 2 quantified: the distance in h(t) between the full and the reduced model.

Runs (or reuses, from the folder shared with fsi_sweep.py) scenes/fsi-sweep.toml, runs the
reduced model of §4.1 (scenes/paper-deformable.toml through dragkit.simulate, at the same
viscosities) and measures sup_t |h_fsi(t) - h_reduced(t)| on the full model's steps, its
time, the rms distance, and both models' h_min and t_min per mu
(dragkit.fsi.io.reduced_comparison). Writes benchmarks/results/fsi_fig2_distance.csv and the figure
scenes/figures/fsi-sweep-fig2-h.png.

The options are the full-model benchmarks' (benchmarks/_fsi.py); --quick: the first run at
resolution 0 to t = 0.02, everything in out/benchmarks-quick/fsi.

Usage: python -m studies.fsi_fig2 [--jobs 2] [--fresh] [--quick]
"""

from __future__ import annotations

import shutil

from benchmarks import harness
from benchmarks._fsi import SCENES, parser, publish, quick_scene, results_dir
from dragkit.fileio import read_csv_table
from dragkit.fsi.io.figures import write_figures
from dragkit.fsi.io.runs import simulate
from dragkit.fsi.io.scene import load_scene


def main(argv=None) -> int:
    args = harness.parse(parser(__doc__, jobs=2), argv)
    scene = load_scene(SCENES / "fsi-sweep.toml")
    if args.quick:
        scene = quick_scene(scene)
    runs = simulate(scene, args.out, jobs=args.jobs, resume=not args.fresh, driver=args.driver)
    write_figures(scene, runs, args.out)
    source = args.out / f"{scene.name}-fig2-distance.csv"
    target = results_dir(args) / "fsi_fig2_distance.csv"
    shutil.copyfile(source, target)
    publish(args, args.out / f"{scene.name}-fig2-h.png", f"{scene.name}-fig2-h.png")
    columns, _ = read_csv_table(target)
    print(f"fsi_fig2: {harness.machine()}")
    print(f"{'mu':>8}{'sup |dh|':>11}{'at t':>8}{'rms':>10}{'sup/h0':>8}{'h_min fsi':>12}"
          f"{'h_min red':>12}")
    for i, mu in enumerate(columns["mu"]):
        print(f"{mu:>8.0e}{columns['sup_distance'][i]:>11.4f}{columns['t_at_sup'][i]:>8.3f}"
              f"{columns['rms_distance'][i]:>10.4f}{columns['sup_over_gap0'][i]:>8.3f}"
              f"{columns['h_min_fsi'][i]:>12.3e}{columns['h_min_reduced'][i]:>12.3e}")
    return 0 if all(run.ok for run in runs) else 1


if __name__ == "__main__":
    raise SystemExit(main())

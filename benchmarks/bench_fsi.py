"""Benchmark of the full model: the paper's §4.2 run (scenes/fsi-paper.toml), target <= 2 min.

One run of the elastic disk (N = 2, mu = 0.1, the 0.8 x 0.8 box, t in (0, 1.2)) in this
process, with every output file (series, VTU frames, profiles, Figs. 7-9 and Fig. 2 against
the reduced model). Reports the wall and CPU seconds, the steps, the cost per step, the
remeshes, h_min, t_min, the restitution and the energy residual; writes
benchmarks/results/bench_fsi.json and copies the figures to scenes/figures/fsi-paper-*.png.

Timings on a machine shared with other jobs are inflated: the CPU time (process_time) is
the honest measure there, and the ratio of the two says how loaded the machine was.

With --fluid-inertia the same run with the declared effect rho_f dv/dt (the run folder goes
to OUT/inertia, the numbers to bench_fsi_inertia.json; figures are not published).

--quick: resolution 0 to t = 0.02, everything in out/benchmarks-quick/fsi (nothing published).

Usage: python -m benchmarks.bench_fsi [--resolution N] [--fluid-inertia] [--quick] (a fresh run)
"""

from __future__ import annotations

import dataclasses
import time

from dragkit.fsi.io.figures import write_figures
from dragkit.fsi.io.runs import simulate
from dragkit.fsi.io.scene import load_scene

from . import harness
from ._fsi import SCENES, parser, publish, quick_scene, results_dir, row

TARGET_SECONDS = 120.0  # issue 28: the paper's run at the default level in 2 min


def options():
    options = parser(__doc__)
    options.add_argument("--resolution", type=int, default=None, help="override run.resolution")
    options.add_argument("--fluid-inertia", action="store_true",
                         help="declare effects.fluid_inertia (rho_f dv/dt)")
    return options


def run(args) -> dict:
    scene = load_scene(SCENES / "fsi-paper.toml")
    if args.quick:
        scene = quick_scene(scene)
    changes = {} if args.resolution is None else {"resolution": args.resolution}
    if args.fluid_inertia:
        changes["fluid_inertia"] = True
        args.out = args.out / "inertia"
    scene = dataclasses.replace(scene, parameters=tuple(
        dataclasses.replace(p, **changes) for p in scene.parameters))
    wall, cpu = time.perf_counter(), time.process_time()
    (run,) = simulate(scene, args.out, driver=args.driver)  # always run: this is the timing
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    write_figures(scene, [run], args.out)
    result = row(run) | {"wall_seconds": wall, "cpu_seconds": cpu, "reused": run.reused,
                         "target_seconds": TARGET_SECONDS}
    name = "bench_fsi_inertia.json" if args.fluid_inertia else "bench_fsi.json"
    harness.write_result(results_dir(args) / name, result | {"energy": run.result.energy})
    for figure in ("fig7-velocity", "fig8-pressure", "fig9-exponent"):
        if not args.fluid_inertia:
            publish(args, run.run_dir / f"{figure}.png", f"fsi-paper-{figure}.png")
    print(f"bench_fsi: {harness.machine()}")
    print(f"{run.label}: status {run.result.status} ({run.result.message})")
    print(f"run seconds {run.result.seconds:.1f} (wall {wall:.1f}, CPU {cpu:.1f}; target "
          f"{TARGET_SECONDS:.0f}), steps {run.result.steps}, "
          f"{result['seconds_per_step']:.3f} s/step, remeshes {run.result.remeshes}")
    print(f"h_min {run.result.h_min:.4e} at t {run.result.t_min:.4f}, restitution "
          f"{run.result.restitution}, energy residual {run.result.energy_residual:.2e}")
    return {"benchmark": "fsi-paper", "seconds": run.result.seconds, "steps": run.result.steps,
            "status": run.result.status,
            "ok": run.ok and run.result.seconds <= TARGET_SECONDS}


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

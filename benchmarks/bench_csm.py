"""Turek & Hron's CSM1 and CSM3 with dragkit's solid (St. Venant-Kirchhoff, plane strain).

CSM1: the static displacement of point A on beam meshes of edge length 4, 2 and 1 mm
(Newton, 4 load increments), against the finest level of the benchmark's table.
CSM3: the undamped motion from rest over 10 s with the energy-conserving midpoint step
(dt = 0.02, 0.01, 0.005 on the 4 mm mesh; dt = 0.01 on the 2 mm mesh); mean, amplitude
and frequency of u_x(A) and u_z(A) against Turek & Hron (2006): over the whole run
(extremes of 0 <= t <= 10), for the last full period (the benchmark's definition), averaged
over all full periods, and the spread over the periods (the higher modes beat with the
first one and are not damped, so single periods differ by a few per cent in u_x). The time
series go to CSV files next to the JSON; the statistics are recomputed from them.

Each run is stored in the JSON file as soon as it is done; a rerun skips the stored ones
(``--fresh`` starts over). --quick: the 1 cm mesh, CSM3 to t = 2 (seconds).

Usage: python -m benchmarks.bench_csm [--out benchmarks/results/csm.json] [--quick]
       [--fresh] [--stored-only]
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from dragkit.fileio import jsonable, write_text
from dragkit.testing.turek_hron import (
    CSM1_REFERENCE,
    CSM3_REFERENCE,
    Oscillation,
    csm1,
    csm3,
    oscillation,
    periods,
)

from . import harness


def run_csm1(size: float) -> dict:
    start = time.process_time()
    u = csm1(size)
    return {"size": size, "u_x": float(u[0]), "u_z": float(u[1]),
            "rel_err_x": float(u[0] / CSM1_REFERENCE[0] - 1),
            "rel_err_z": float(u[1] / CSM1_REFERENCE[1] - 1),
            "cpu_seconds": time.process_time() - start}


def _errors(o, reference) -> dict:
    mean, amplitude, frequency = reference
    return {"mean": o.mean, "amplitude": o.amplitude, "frequency": o.frequency,
            "rel_err_mean": o.mean / mean - 1, "rel_err_amplitude": o.amplitude / amplitude - 1,
            "rel_err_frequency": o.frequency / frequency - 1}


def statistics(t: np.ndarray, u: np.ndarray) -> dict:
    """Point A's statistics against the reference: whole run, last period, period average."""
    out = {}
    for k, c in enumerate("xz"):
        every = periods(t, u[:, k])
        average = Oscillation(mean=float(np.mean([o.mean for o in every])),
                              amplitude=float(np.mean([o.amplitude for o in every])),
                              frequency=oscillation(t, u[:, k]).frequency)
        out[c] = {"whole_run": _errors(oscillation(t, u[:, k]), CSM3_REFERENCE[c]),
                  "last_period": _errors(every[-1], CSM3_REFERENCE[c]),
                  "period_average": _errors(average, CSM3_REFERENCE[c]),
                  "spread_mean": [min(o.mean for o in every), max(o.mean for o in every)],
                  "spread_amplitude": [min(o.amplitude for o in every),
                                       max(o.amplitude for o in every)],
                  "periods": len(every)}
    return out


def read_series(path: Path) -> tuple[np.ndarray, np.ndarray]:
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1:]


def run_csm3(size: float, dt: float, t_end: float, series: Path) -> dict:
    start = time.process_time()
    t, u, run = csm3(size, dt, t_end)
    out = {"size": size, "dt": dt, "t_end": t_end, "steps": len(t) - 1,
           "newton_mean": float(run.iterations.mean()),
           "energy_drift": float(np.abs(run.energy - run.energy[0]).max()
                                 / np.abs(run.elastic).max()),
           "cpu_seconds": time.process_time() - start, "series": series.name}
    rows = "\n".join(f"{a:.6g},{b:.10e},{c:.10e}" for a, b, c in zip(t, u[:, 0], u[:, 1]))
    write_text(series, "t,u_x,u_z\n" + rows + "\n")
    return out


def options():
    parser = harness.parser(__doc__, "csm.json")
    parser.add_argument("--fresh", action="store_true", help="ignore stored runs")
    parser.add_argument("--stored-only", action="store_true",
                        help="only report (and re-analyse) the runs already stored")
    return parser


def run(args) -> dict:
    store = {} if args.fresh or not args.out.exists() else json.loads(args.out.read_text())
    for key in harness.provenance():  # this run's, written with every run stored
        store.pop(key, None)
    csm1_sizes = (0.01,) if args.quick else (0.004, 0.002, 0.001)
    csm3_runs = [(0.01, 0.02, 2.0)] if args.quick else [
        (0.004, 0.02, 10.0), (0.004, 0.01, 10.0), (0.004, 0.005, 10.0), (0.002, 0.01, 10.0)]
    for size in csm1_sizes:
        key = f"csm1 size={size:g}"
        if key not in store and args.stored_only:
            continue
        if key not in store:
            store[key] = run_csm1(size)
            harness.write_result(args.out, store)
        r = store[key]
        print(f"{key}: u_A = ({r['u_x']:.5e}, {r['u_z']:.5e}), rel. err. "
              f"({r['rel_err_x']:+.2e}, {r['rel_err_z']:+.2e}), {r['cpu_seconds']:.1f} s CPU")
    for size, dt, t_end in csm3_runs:
        key = f"csm3 size={size:g} dt={dt:g} t_end={t_end:g}"
        if key not in store and args.stored_only:
            continue
        if key not in store:
            series = args.out.with_name(f"csm3-size{size:g}-dt{dt:g}.csv")
            store[key] = run_csm3(size, dt, t_end, series)
            harness.write_result(args.out, store)
        r = store[key]
        r.update(statistics(*read_series(args.out.with_name(r["series"]))))  # cheap: redo
        harness.write_result(args.out, store)
        print(f"{key}: {r['steps']} steps, {r['cpu_seconds']:.0f} s CPU, energy drift "
              f"{r['energy_drift']:.1e}")
        for c in "xz":
            for window in ("whole_run", "last_period", "period_average"):
                s = r[c][window]
                print(f"  u_{c}(A) {window:<14} = {s['mean']:.4e} +- {s['amplitude']:.4e} "
                      f"[{s['frequency']:.4f}]  rel. err. {s['rel_err_mean']:+.2e} "
                      f"{s['rel_err_amplitude']:+.2e} {s['rel_err_frequency']:+.2e}")
            low, high = r[c]["spread_mean"]
            print(f"  u_{c}(A) mean of single periods in [{low:.4e}, {high:.4e}] "
                  f"({r[c]['periods']} periods)")
    return jsonable({"benchmark": "csm", **store})


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

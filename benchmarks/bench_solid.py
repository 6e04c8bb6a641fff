"""The solid alone: cost of one step_system call, and the paper's ball ringing in vacuum.

Cost: CPU seconds (time.process_time, best of 20 calls) of Solid.step_system for the
paper's ball (R = 0.2, rho_s = 1001, G = 5e4, incompressible neo-Hookean; §4.2) at
resolutions 0-2, N = 2 and 3, and of one Newton iteration's sparse LU (SuperLU) of the
solid alone, for scale.

Vacuum: the ball starts undeformed with the velocity of its lowest mode that moves the
bottom point (bottom amplitude 1e-4 R) and rings for 10 periods at 20, 40 and 80 steps per
period (resolution 1). Reported: the energy drift; the frequency measured from the bottom
point's time series (interpolated zero crossings) against `modes` and against the exact
value (:mod:`dragkit.testing.solid_analytic`), raw and with the midpoint rule's known phase error
removed (omega = (2/dt) tan(omega_h dt / 2)); the raw error's observed order in dt.

--quick: N = 2 only, the cost at resolution 0 and 2 periods of ringing.

Usage: python -m benchmarks.bench_solid [--out benchmarks/results/solid.json] [--quick]
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse.linalg as sla

from dragkit.fileio import jsonable
from dragkit.solid import IncompressibleNeoHooke, Solid, ball, bottom_mode, integrate, modes
from dragkit.testing.solid_analytic import incompressible_frequencies

from . import harness

R, RHO, G = 0.2, 1001.0, 5e4  # the paper's §4.2


def cpu_best(call, repeat: int = 20) -> float:
    return harness.best_seconds(call, repeat, clock=time.process_time)


def cost(dim: int, resolution: int) -> dict:
    solid = Solid(ball(R, dim, resolution=resolution), IncompressibleNeoHooke(G), RHO)
    rng = np.random.default_rng(0)
    n = solid.n_displacement
    u, v, y = 1e-6 * rng.standard_normal(n), rng.standard_normal(n), np.zeros(solid.n_unknowns)
    r, J = solid.step_system(u, v, y, 1e-3)
    free = solid.free_dofs
    A = J[free][:, free].tocsc()
    return {"dim": dim, "resolution": resolution, "unknowns": solid.n_unknowns,
            "cells": int(solid.geometry.mesh.t.shape[1]),
            "step_system_cpu": cpu_best(lambda: solid.step_system(u, v, y, 1e-3)),
            "lu_cpu": cpu_best(lambda: sla.splu(A, permc_spec="COLAMD").solve(-r[free]), 5)}


def zero_crossing_frequency(t, x) -> float:
    i = np.flatnonzero(np.sign(x[1:]) != np.sign(x[:-1]))[1:]
    zeros = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return np.pi * (len(zeros) - 1) / (zeros[-1] - zeros[0])


def ringing(dim: int, steps_per_period: int, periods: int = 10) -> dict:
    mesh = ball(R, dim, resolution=1)
    solid = Solid(mesh, IncompressibleNeoHooke(G), RHO)
    omega, shapes = modes(solid, 3)
    j, phi = bottom_mode(solid, omega, shapes)
    dt = 2 * np.pi / omega[j] / steps_per_period
    bottom = solid.node_dofs(mesh.interface_nodes[:1])[1, 0]
    start = time.process_time()
    run = integrate(solid, np.zeros(solid.n_displacement), 1e-4 * R * omega[j] * phi, dt,
                    steps_per_period * periods, track=[bottom])
    seconds = time.process_time() - start
    raw = zero_crossing_frequency(run.t, run.tracked[:, 0])
    corrected = 2.0 / dt * np.tan(raw * dt / 2)
    exact = incompressible_frequencies(dim, 2)[0] * np.sqrt(G / RHO) / R
    return {"dim": dim, "steps_per_period": steps_per_period, "dt": dt,
            "omega_modes": float(omega[j]), "omega_exact": float(exact),
            "omega_measured": float(raw), "rel_err_raw": float(raw / omega[j] - 1),
            "rel_err_corrected": float(corrected / omega[j] - 1),
            "modes_vs_exact": float(omega[j] / exact - 1),
            "energy_drift": float(np.abs(run.energy - run.energy[0]).max() / run.energy[0]),
            "newton_mean": float(run.iterations.mean()), "cpu_seconds": seconds,
            "cpu_per_step": seconds / (len(run.t) - 1)}


def options():
    return harness.parser(__doc__, "solid.json")


def run(args) -> dict:
    out = {"cost": [], "vacuum": []}
    dims, resolutions, periods = ((2,), (0,), 2) if args.quick else ((2, 3), (0, 1, 2), 10)
    for dim in dims:
        for resolution in resolutions:
            row = cost(dim, resolution)
            out["cost"].append(row)
            print(f"N={dim} resolution {resolution}: {row['unknowns']} unknowns, "
                  f"{row['cells']} cells, step_system {1e3 * row['step_system_cpu']:.1f} ms, "
                  f"LU {1e3 * row['lu_cpu']:.1f} ms (CPU)")
    for dim in dims:
        rows = [ringing(dim, spp, periods) for spp in (20, 40, 80)]
        errors = [abs(r["rel_err_raw"]) for r in rows]
        order = float(np.polyfit(np.log([r["dt"] for r in rows]), np.log(errors), 1)[0])
        for r in rows:
            r["observed_order"] = order
            out["vacuum"].append(r)
            print(f"N={dim} {r['steps_per_period']:>3} steps/period: energy drift "
                  f"{r['energy_drift']:.1e}, omega {r['omega_measured']:.6f} (modes "
                  f"{r['omega_modes']:.6f}, exact {r['omega_exact']:.6f}): raw "
                  f"{r['rel_err_raw']:+.2e}, corrected {r['rel_err_corrected']:+.2e}; "
                  f"{1e3 * r['cpu_per_step']:.0f} ms/step")
        print(f"N={dim}: observed order of the raw frequency error {order:.2f}")
    harness.write_result(args.out, out)
    return jsonable({"benchmark": "solid", **out})


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

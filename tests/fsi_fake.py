"""A stand-in for ``dragkit.fsi.control.driver.run``: a tiny synthetic run with plausible records.

Not physics: the ball's gap follows a smooth bounce, incoming speed |velocity0|,
outgoing restitution E; the energies add up to E(0) up to a residual of 1e-7;
frames carry a small P2 fluid mesh of the box's half and a P2 half disk. It
checkpoints every CHECKPOINT_EVERY steps (a JSON file with the step number) and
resumes from it; ``FAIL_AT`` (module attribute) stops the run there with status
"failed", as the real driver does on a numerical failure; ``GEOMETRY_TOL`` (None:
the driver's rule for the resolution) is the geometry tolerance its results report.
"""

from __future__ import annotations

import json
import math

import numpy as np

from dragkit.fileio import write_text
from dragkit.fsi.control.driver import geometry_tolerance
from dragkit.fsi.control.records import Frame, RunResult, Sample

STEPS = 60
CHECKPOINT_EVERY = 10
E = 0.6  # restitution of the synthetic bounce
H_STAR = 1e-3  # gap at the bottom of the bounce
FAIL_AT: float | None = None
GEOMETRY_TOL: float | None = None
CALLS: list[dict] = []  # one entry per call: what the driver was asked to do


def _gap(t, p):
    speed = abs(p.velocity0)
    t_c = (p.gap0 - H_STAR) / speed
    s = t - t_c
    eps = 0.02
    rise = math.sqrt(s * s + eps * eps) - eps
    return H_STAR + speed * rise * (1.0 if s < 0 else E), t_c


def _sample(i, p):
    dt = p.t_end / STEPS
    t = i * dt
    h, t_c = _gap(t, p)
    h_next, _ = _gap(t + 1e-6, p)
    w = (h_next - h) / 1e-6
    mass = p.rho_s * math.pi * p.radius ** 2
    e0 = 0.5 * mass * p.velocity0 ** 2
    bump = math.exp(-(((t - t_c) / 0.03) ** 2))
    kinetic = 0.5 * mass * w * w
    elastic = 0.5 * (1 - E * E) * e0 * bump * 0.5
    dissipated = max(e0 - kinetic - elastic, 0.0) * (1 - 1e-7)
    residual = abs(kinetic + elastic + dissipated - e0) / e0
    return Sample(t=t, h=h, z_c=h + p.radius, w_c=w, kinetic=kinetic, elastic=elastic,
                  dissipated=dissipated, energy_residual=residual, shape_a=2.0 + 2.0 * bump,
                  shape_d1=0.0, dt=dt if i else 0.0, unknowns=900)


def _p2(points, triangles):
    """Add edge midpoints to a linear triangulation: (points, cells (6, nt))."""
    edges = {}
    pts = [tuple(c) for c in points.T]
    cells = []
    for a, b, c in triangles.T:
        mids = []
        for u, v in ((a, b), (b, c), (c, a)):
            key = (min(u, v), max(u, v))
            if key not in edges:
                edges[key] = len(pts)
                pts.append(tuple((points[:, u] + points[:, v]) / 2))
            mids.append(edges[key])
        cells.append([a, b, c, *mids])
    return np.array(pts).T, np.array(cells).T


def _grid(nx, nz, x1, z0, z1):
    x, z = np.meshgrid(np.linspace(0, x1, nx), np.linspace(z0, z1, nz))
    points = np.vstack([x.ravel(), z.ravel()])
    tris = []
    for j in range(nz - 1):
        for i in range(nx - 1):
            n = j * nx + i
            tris += [[n, n + 1, n + nx + 1], [n, n + nx + 1, n + nx]]
    return _p2(points, np.array(tris).T)


def _interface(p, h, k=17):
    theta = np.linspace(-math.pi / 2, math.pi / 2, k)
    x = p.radius * np.cos(theta)
    z = h + p.radius * (1 + np.sin(theta))
    return np.vstack([x, z])


def _frame(t, p, sample):
    width = p.width or 8 * p.radius
    height = p.height or 8 * p.radius
    fluid_points, fluid_cells = _grid(5, 7, width / 2, 0.0, height)
    solid_points, solid_cells = _grid(3, 5, p.radius * 0.7, sample.h, sample.h + 2 * p.radius)
    n, ns = fluid_points.shape[1], solid_points.shape[1]
    r2 = fluid_points[0] ** 2 + fluid_points[1] ** 2
    velocity = np.vstack([0.1 * fluid_points[0], np.full(n, sample.w_c)])
    return Frame(t=t, fluid_points=fluid_points, fluid_cells=fluid_cells, velocity=velocity,
                 pressure=np.exp(-r2 / 0.01), solid_points=solid_points,
                 solid_cells=solid_cells, displacement=np.zeros((2, ns)),
                 solid_velocity=np.vstack([np.zeros(ns), np.full(ns, sample.w_c)]),
                 interface=_interface(p, sample.h))


def _profile(p):
    x, z = _interface(p, 0.0)
    keep = x >= 0
    return np.vstack([x[keep] - x[0] + 0.0, z[keep] - z[0]]) * np.array([[1.0], [1.0]])


def run(params, *, checkpoint=None, resume=False, progress=None, observer=None,
        frame_times=()):
    first = 0
    if resume:
        first = json.loads(checkpoint.read_text())["step"]
    CALLS.append({"mu": params.mu, "resume": resume, "first": first,
                  "frame_times": tuple(frame_times)})
    samples = [_sample(i, params) for i in range(first + 1)]
    pending = sorted(t for t in frame_times if t > samples[-1].t)
    for i in range(first + 1, STEPS + 1):
        sample = _sample(i, params)
        samples.append(sample)
        while pending and pending[0] <= sample.t + 1e-12:
            if observer is not None:
                observer(_frame(pending.pop(0), params, sample))
            else:
                pending.pop(0)
        if progress is not None:
            progress(sample.t)
        if i % CHECKPOINT_EVERY == 0 and checkpoint is not None:
            write_text(checkpoint, json.dumps({"step": i}))
        if FAIL_AT is not None and sample.t >= FAIL_AT:
            return _result(params, samples, "failed",
                           f"the step at t = {sample.t:g} did not converge (fake)", first)
    low = min(samples, key=lambda s: s.h)
    if observer is not None:
        observer(_frame(low.t, params, low))
        observer(_frame(samples[-1].t, params, samples[-1]))
    return _result(params, samples, "ok", "reached t_end", first)


def _result(params, samples, status, message, first):
    low = min(samples, key=lambda s: s.h)
    end = samples[-1]
    profile = _profile(params)
    return RunResult(
        parameters=params, status=status, message=message + (f"; resumed at step {first}"
                                                             if first else ""),
        h_min=low.h, t_min=low.t, rebound=end.w_c > 0, unresolved=False,
        restitution=E if end.w_c > 0 else None, energy_residual=end.energy_residual,
        energy={"kinetic": end.kinetic, "elastic": end.elastic, "dissipated": end.dissipated},
        steps=len(samples) - 1, remeshes=3, seconds=0.01, samples=samples,
        profile_at_h_min=profile,
        profiles={t: profile for t in params.snapshot_times if t <= end.t},
        geometry_tol=GEOMETRY_TOL or geometry_tolerance(params))

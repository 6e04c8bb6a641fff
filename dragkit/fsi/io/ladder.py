"""An error estimate for the full model: a ladder of resolutions, as the drag solver has.

``run_ladder(scene, levels)`` runs every viscosity of a scene at each resolution level
(0 coarse ... 3 finest: a level halves the solid's mesh and the step rule's gap fraction,
quarters the local error tolerance and refines the fluid mesh; :mod:`dragkit.fsi.control.
driver`). Each level is a run of its own, labelled ``SCENE_muMU_rLEVEL``: the runs are
independent tasks (``jobs``, ``scheduler``), each resumes after a kill, and the one-writer
rule of :mod:`.runs` holds per level. The finest level but one runs a second time on another
time grid (:func:`retimed`, labelled ``SCENE_muMU_rLEVEL_retimed``): what that moves each
result by is the run's own measure of its noise, which enters the floor below.

For every estimated result q (:data:`dragkit.fsi.io.output.ESTIMATED`: h_min, t_min, the
restitution, ...), the ladder's values q_0, q_1, q_2 (coarsest first) give

* the observed order p = log2((q_1 - q_0) / (q_2 - q_1)) when the differences shrink
  with one sign, at least P_MIN (the levels refine several things at once, and no single
  nominal order applies), and the error of the finest value SAFETY |q_2 - q_1| / (2^p - 1),
  the geometric tail of the remaining differences;
* otherwise (differences of both signs or growing, two levels only, or an observed order
  above P_MAX: a last difference that small is the runs' noise, not convergence) the more
  pessimistic SAFETY max |q_k - q_(k-1)|;

plus the sampling uncertainty of the finest run (:func:`sampling_uncertainty`: where its
samples fall decides h_min, t_min and the restitution to within a step), plus the runs'
noise floor (:func:`noise_floor`): what another time grid moves the finest level by, which
three levels of one time grid need not show, a calibrated share scaled by how much noisier
the retimed run shows this run to be. The value reported is the finest level's: no
extrapolation, whose gain the noise would not carry. SAFETY is calibrated on runs finer
than their ladders (``python -m benchmarks.bench_fsi_ladder``, results in
benchmarks/results/fsi_ladder.json), the floor on ladders run on two time grids
(``python -m benchmarks.bench_fsi_adapt``, results in benchmarks/results/fsi_adapt.json).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

from ...errors import InputError
from ..control.history import RIM_X, neck_plateau
from ..control.records import FSIParameters
from .output import ESTIMATED, summary
from .runs import FSIRun, simulate
from .scene import FSIScene

__all__ = ["DEFAULT_LEVELS", "FINEST_LEVEL", "MIN_RTOL", "NOISE", "SAFETY", "Estimate",
           "estimate", "is_level", "ladder_scene", "ladder_rows", "levels_for", "meets",
           "noise_floor", "noise_scale", "noise_shares", "retimed", "retimed_changes",
           "run_ladder", "sampling_uncertainty"]

# the ladder of --rtol: 3 levels and level 1 again on another time grid, 3-8x the cost of
# level 1 (benchmarks/results/fsi_adapt.json, ladder_costs: levels 0-2 are 5x at N = 3)
DEFAULT_LEVELS = (0, 1, 2)
FINEST_LEVEL = 3  # run.resolution's finest level (0 coarse ... 3 finest)
# multiplies the ladder's error. Calibrated (benchmarks/results/fsi_ladder.json): the
# distance to the better answer over the estimate is at most 0.39 (the rigid limit's h, with
# its observed order 1.3, which takes no calibrated share, only its retimed run's change;
# 0.41 before the retimed run), 0.13 on the paper's run with run.adapt
# (the restitution, against level 3 on fixed meshes) and 0.09 on fixed meshes, for h_min,
# t_min, the restitution, the energy lost, h_axis, t_axis (0.15 and 0.13 before the floor;
# 0.95 before an observed order above P_MAX took the spread bound)
SAFETY = 2.0
P_MIN, P_MAX = 0.5, 3.0  # the observed order is clipped below at P_MIN; above P_MAX ...
# ... the last difference has fallen below the runs' noise, and neither it nor its tail bounds
# the error: the spread bound does. Measured (benchmarks/results/fsi_adapt.json, ladder_estimates):
# the N = 3 ladder at mu = 1e-2 had h_axis at levels 7.2326, 7.0456, 7.0376e-5 (order 4.6),
# and level 2 on another time grid (two more frame times) gave 7.1224e-5, 1.2 % away, where
# the tail at order 1 claimed 0.23 %; at order 3 the paper's energy lost (order 4.7) fell 6.6
# times short of its distance to level 3
# the smallest rtol a ladder of levels 0 ... 2 is known to reach on h_min: the paper's run,
# whose level 0 lies off the trend (the spread bound and the noise floor: 1.12e-5 of h_min =
# 4.2e-4, 2.7 %, with run.adapt; benchmarks/results/fsi_ladder.json)
MIN_RTOL = 3e-2
# The runs' noise, relative, per dimension: the largest |change| of levels 1 and 2 when two
# frame times are added before the contact (benchmarks/results/fsi_adapt.json,
# frame_sensitivity; N = 2 at mu = 0.1, 1e-2 and 1e-3, N = 3 at 0.1 and 1e-2; noise_check
# tests the floor on the other viscosities run so). Nothing else changes, and the runs agree
# to 1e-6 until the contact. Two events amplify the difference: the axis gap's minimum comes
# as the receding contact closes in on the axis (t_axis, after the contact), by 1-2 % in N = 3;
# the N = 2 rim at mu = 1e-3 moved 1.9 % (0.02 % at 1e-2): there the ringing ball's rim dips
# several times, and the rim's floor is the run's own wiggle (:func:`noise_floor`), so its
# share here is that of mu >= 1e-2. The ball's meshes are not the cause: with the
# refinements' sizes rounded (the "-rounded" cases, level 1), both grids built the same
# meshes up to t = 0.68, their axis gaps were 0.55 % apart by then, and h_axis moved 2.3 %.
# The floor is SAFETY times this, times the value; h_min, t_min and x_min take the noise of
# the mechanism their point belongs to (axis or rim, :data:`.history.RIM_X`). Where the run's
# own retimed level moved a result by more than its share, every share is scaled
# (:func:`noise_scale`): at mu <= 3e-3 the restitution, the energy lost and the N = 2 rim's
# position moved 2.9-5.4 times their shares (noise_check's change_over_shares), and no one
# share covers mu = 0.1 and 1e-3 alike.
NOISE = {
    2: {"h_axis": 3.0e-3, "t_axis": 2.8e-5, "h_rim": 2.4e-4, "t_rim": 1.1e-3, "x_rim": 1.2e-3,
        "restitution": 5.9e-5, "impact_restitution": 5.4e-5, "energy_lost": 1.1e-3},
    3: {"h_axis": 2.0e-2, "t_axis": 3.7e-5, "h_rim": 3.7e-3, "t_rim": 1.3e-3, "x_rim": 3.3e-3,
        "restitution": 3.7e-5, "impact_restitution": 4.5e-5, "energy_lost": 3.9e-4},
}


@dataclasses.dataclass(frozen=True)
class Estimate:
    """One result of a ladder: the finest level's value, its estimated error, how."""

    value: float | None
    error: float | None
    observed_order: float | None
    method: str  # "ladder" (converging levels), "spread" (not converging), "unknown"


def estimate(values: Sequence[float | None], noise: float = 0.0) -> Estimate:
    """The error of the finest of ``values`` (coarsest first), as in the module docstring."""
    if len(values) < 2 or any(v is None or not math.isfinite(v) for v in values):
        last = values[-1] if values else None
        return Estimate(last, None, None, "unknown")
    finest = float(values[-1])
    d = [b - a for a, b in zip(values[:-1], values[1:])]
    observed = math.log2(d[-2] / d[-1]) if len(d) >= 2 and d[-2] * d[-1] > 0 else -math.inf
    if 0.0 < observed <= P_MAX:  # the differences shrink with one sign, not suspiciously fast
        p = max(observed, P_MIN)
        return Estimate(finest, SAFETY * abs(d[-1]) / (2.0**p - 1.0) + noise, p, "ladder")
    return Estimate(finest, SAFETY * max(abs(x) for x in d) + noise, None, "spread")


def noise_floor(row: dict, dim: int, radius: float, neck: dict | None = None,
                changes: dict | None = None) -> dict:
    """SAFETY x share x |value| per ESTIMATED result of a run's summary ``row`` (0 where the
    value is missing). The share is the calibrated one (:func:`noise_shares`) times the
    run's :func:`noise_scale`; the rim's gap takes the run's own wiggle where that is larger
    (:func:`noise_shares`), and a result that the retimed run moved by more takes its own
    change (``changes``, :func:`retimed_changes`). h_min, t_min and x_min take the share of
    the lowest point's mechanism: the axis's within RIM_X ``radius`` of it, else the rim's."""
    shares, ringing = noise_shares(dim, neck)
    scale = noise_scale(row, dim, radius, neck, changes)
    mechanism = _mechanism(row, radius)
    out = {}
    for key in ESTIMATED:
        value, share = row.get(key), mechanism.get(key, key)
        relative = max(scale * shares.get(share, 0.0), ringing.get(share, 0.0),
                       (changes or {}).get(key, 0.0))
        out[key] = SAFETY * relative * abs(value) if value is not None else 0.0
    return out


def _mechanism(row: dict, radius: float) -> dict:
    """The results h_min, t_min and x_min stand for: the axis's or the rim's (x_min within
    RIM_X ``radius`` of the axis or beyond; on the axis x_min has no share)."""
    rim = (row.get("x_min") or 0.0) > RIM_X * radius
    return {"h_min": "h_rim" if rim else "h_axis", "t_min": "t_rim" if rim else "t_axis",
            "x_min": "x_rim" if rim else None}


# the results whose retimed change sets noise_scale, with the gap of the minimum's mechanism:
# values that vary with the run. The times and positions of the minima are samples, which
# another time grid moves by up to a step whatever the run's noise (the paper's run,
# retimed with a frame inside its contact, moved t_axis by 11 times its share, h_axis by 1.0
# times; benchmarks/results/fsi_ladder.json), and the other mechanism's gap is no minimum
SCALED_BY = ("restitution", "impact_restitution", "energy_lost")


def noise_shares(dim: int, neck: dict | None = None) -> tuple[dict, dict]:
    """NOISE[dim], the calibrated share of each result, and what the run's own ringing
    sets: ``neck``, the run's :func:`.history.neck_plateau` (None: not known, and every
    share applies). Where it is empty, the lowest point never left the axis: no contact
    closed in on it, and the axis takes no share (the rigid limit). The rim's gap takes the
    run's own wiggle (the second dict) where that is larger: at low viscosity the ringing
    ball's rim dips several times, and the dips' wiggle sets how far another time grid moves
    the deepest (benchmarks/results/fsi_adapt.json, noise_check's wiggles: at most 0.77 of
    it over the 24 pairs of levels 1 and 2, N = 2 and 3, mu = 0.1 ... 3e-4, on another time
    grid or rerun by an earlier version of the code; the N = 2 rim at 1e-3 moved 1.9 %, 0.55
    of its wiggle, where a share calibrated on mu >= 1e-2 alone fell 40-fold short). The
    wiggle is the run's own measure: no scale multiplies it."""
    shares = dict(NOISE[dim])
    if neck is not None and not neck:
        shares |= {"h_axis": 0.0, "t_axis": 0.0}
    wiggle = (neck or {}).get("neck_wiggle", 0.0)
    return shares, ({"h_rim": wiggle} if wiggle > shares["h_rim"] else {})


def noise_scale(row: dict, dim: int, radius: float, neck: dict | None = None,
                changes: dict | None = None) -> float:
    """How much noisier than the calibrated ladders the run of summary ``row`` is: the
    largest ratio of what its retimed run moved a result of SCALED_BY or its minimum's gap
    by (``changes``, :func:`retimed_changes`) to that result's share (:func:`noise_shares`,
    the rim's with its wiggle), at least 1 (1 without a retimed run). One draw of a result's
    noise is no bound on the next (at levels 1 and 2 of one viscosity the changes differed up
    to 200-fold), but the results move together: at mu = 1e-3 in N = 3 the restitution, the
    energy lost and the axis gap moved 5.4, 3.7 and 1.3 times their shares on another time
    grid and 3.0, 4.1 and 2.8 times in a rerun by an earlier version of the code
    (benchmarks/results/fsi_adapt.json, frame_ and rerun_sensitivity). So the largest ratio
    scales every calibrated share."""
    shares, ringing = noise_shares(dim, neck)
    effective = shares | ringing
    keys = (*SCALED_BY, _mechanism(row, radius)["h_min"])
    ratios = [changes[key] / effective[key] for key in keys
              if key in (changes or {}) and effective.get(key, 0.0) > 0]
    return max([1.0, *ratios])


def retimed(params: FSIParameters) -> FSIParameters:
    """The run on another time grid: the frame times (``snapshot_times``) and the midpoints
    of the two intervals after the first frame time (of 0, the frame times and t_end; to 12
    digits). A frame ends a step on its time, so every step after the first added frame lands
    elsewhere, while the physics, the meshes' rule and the tolerances stay the run's. The
    shipped sweeps' frames 0.2, 0.4, 0.5, ... take 0.3 and 0.45, before the contact at t ~ 0.6
    (the "-frames" cases of benchmarks/bench_fsi_adapt.py, which calibrated NOISE); frames
    only after the contact would leave it on the run's own grid."""
    times = sorted({0.0, *params.snapshot_times, params.t_end})
    intervals = list(zip(times, times[1:]))
    added = {float(f"{0.5 * (a + b):.12g}") for a, b in intervals[1:3] or intervals[:1]}
    return dataclasses.replace(
        params, snapshot_times=tuple(sorted({*params.snapshot_times, *added})))


def retimed_changes(level: dict, other: dict) -> dict:
    """|other / level - 1| per ESTIMATED result of two summaries (the level and its retimed
    run), where both have it and the level's is not 0."""
    out = {}
    for key in ESTIMATED:
        a, b = level.get(key), other.get(key)
        if a is not None and b is not None and math.isfinite(a) and math.isfinite(b) and a:
            out[key] = abs(b / a - 1.0)
    return out


def sampling_uncertainty(result) -> dict:
    """What the run's discrete samples leave open, per result (0 where nothing does):

    h_min        the vertex of the parabola through the lowest samples against the lowest
                 sample itself
    t_min        half the step at the lowest sample
    restitution  half the change of the centre's velocity over the step that crossed the
                 initial gap, over the incoming speed
    """
    samples = result.samples
    out = dict.fromkeys(ESTIMATED, 0.0)
    if len(samples) < 2:
        return out
    k = min(range(len(samples)), key=lambda i: samples[i].h)
    out["h_min"] = abs(result.h_min - samples[k].h) if math.isfinite(result.h_min) else 0.0
    steps = [samples[i].dt for i in (k, k + 1) if 0 < i < len(samples)]
    out["t_min"] = 0.5 * max(steps, default=0.0)
    p = result.parameters
    if result.restitution is not None and p.velocity0:
        crossing = next((i for i in range(1, len(samples)) if samples[i].t > result.t_min
                         and samples[i - 1].h < p.gap0 <= samples[i].h), None)
        if crossing is not None:
            jump = abs(samples[crossing].w_c - samples[crossing - 1].w_c)
            out["restitution"] = 0.5 * jump / abs(p.velocity0)
    return out


def is_level(k) -> bool:
    """Whether ``k`` is a resolution level, an int 0 ... FINEST_LEVEL (not a bool)."""
    return isinstance(k, int) and not isinstance(k, bool) and 0 <= k <= FINEST_LEVEL


def levels_for(rtol: float | None, levels: Sequence[int] | None) -> tuple[int, ...]:
    """The levels to run: ``levels`` as given, else DEFAULT_LEVELS for ``rtol``; InputError
    for an rtol below what the ladder reaches (MIN_RTOL) or levels that are no ladder."""
    if levels is None:
        if rtol is None:
            raise InputError("give the ladder's levels or an rtol.")
        if not (isinstance(rtol, int | float) and MIN_RTOL <= rtol < 1):
            raise InputError(f"`rtol` = {rtol!r}: the full model's ladder of levels "
                             f"{DEFAULT_LEVELS} reaches rtol >= {MIN_RTOL:g} on h_min (the "
                             "paper's run, benchmarks/results/fsi_ladder.json); ask for "
                             f"{MIN_RTOL:g} or more.")
        return DEFAULT_LEVELS
    levels = tuple(levels)
    if len(levels) < 2 or list(levels) != sorted(set(levels)) or \
            not all(is_level(k) for k in levels):
        raise InputError(f"`levels` must be two or more resolutions 0 ... 3 in increasing "
                         f"order; got {list(levels)}.")
    return levels


def ladder_scene(scene: FSIScene, levels: Sequence[int], retime: bool = True) -> FSIScene:
    """The scene's runs at every level, each a run of its own (labelled by its level), and
    with ``retime`` (and two levels or more) the finest level but one again on another time
    grid (:func:`retimed`)."""
    runs = tuple(dataclasses.replace(p, resolution=level) for p in scene.parameters
                 for level in levels)
    again = tuple(retimed(dataclasses.replace(p, resolution=levels[-2]))
                  for p in scene.parameters) if retime and len(levels) >= 2 else ()
    return dataclasses.replace(scene, parameters=runs + again, ladder=True, retimed=again)


def run_ladder(scene: FSIScene, levels: Sequence[int], out_dir=None, **options
               ) -> tuple[list[FSIRun], list[dict]]:
    """Run the ladder (``options`` as :func:`.runs.simulate` takes them): its runs, and one
    row per viscosity, the finest level's summary with every ESTIMATED result's error and
    the levels' own summaries under ``levels``."""
    runs = simulate(ladder_scene(scene, levels), out_dir, **options)
    return runs, ladder_rows(scene, runs)


def ladder_rows(scene: FSIScene, runs: Sequence[FSIRun]) -> list[dict]:
    """One :func:`ladder_row` per viscosity of ``scene`` from the ladder's ``runs`` (its
    levels, and its retimed run where there is one)."""
    by_parameters = {run.result.parameters: run for run in runs}
    levels = sorted({run.result.parameters.resolution for run in runs})
    rows = []
    for params in scene.parameters:
        mine = [by_parameters[p] for p in (dataclasses.replace(params, resolution=k)
                                           for k in levels) if p in by_parameters]
        again = [by_parameters[p] for p in (retimed(dataclasses.replace(params, resolution=k))
                                            for k in levels) if p in by_parameters]
        rows.append(ladder_row(mine, again[0] if again else None))
    return rows


def meets(row: dict, rtol: float) -> bool:
    """Whether a ladder row's h_min is estimated within ``rtol`` (the contract's measure)."""
    error, value = row.get("h_min_error"), row.get("h_min")
    return error is not None and value is not None and error <= rtol * abs(value)


def ladder_row(runs: Sequence[FSIRun], again: FSIRun | None = None) -> dict:
    """One viscosity's row from its runs (coarsest first) and ``again``, a level's retimed
    run (None: none, and the floor is the calibrated shares')."""
    summaries = [summary(run.result) for run in runs]
    finest = runs[-1].result
    p = finest.parameters
    samples = finest.samples
    neck = neck_plateau([s.t for s in samples], [s.h for s in samples],
                        [s.x_min for s in samples])
    repeated = _retimed_record(runs, summaries, again)
    repeated["noise_scale"] = noise_scale(summaries[-1], p.dim, p.radius, neck,
                                          repeated["changes"])
    floor = noise_floor(summaries[-1], p.dim, p.radius, neck, repeated["changes"])
    noise = {key: value + floor[key] for key, value in sampling_uncertainty(finest).items()}
    row = {"label": runs[-1].label, **summaries[-1], "levels": [
        {"resolution": run.result.parameters.resolution, "label": run.label, **s}
        for run, s in zip(runs, summaries)], "noise_floor": floor, "retimed": repeated}
    complete = all(run.result.success for run in runs)
    for key in ESTIMATED:
        found = estimate([s[key] for s in summaries], noise[key]) if complete else \
            Estimate(summaries[-1][key], None, None, "unknown")
        row[f"{key}_error"] = found.error
        row[f"{key}_order"] = found.observed_order
    if not complete:
        row["message"] = (f"{row['message']}; no estimate: a level did not finish (status "
                          f"{', '.join(run.result.status for run in runs)})")
    return row


def _retimed_record(runs: Sequence[FSIRun], summaries: Sequence[dict],
                    again: FSIRun | None) -> dict:
    """The row's ``retimed``: the retimed run's label, level and status, and ``changes``
    (:func:`retimed_changes` against its level; None without a finished retimed run); the
    row adds the ``noise_scale`` they give (:func:`noise_scale`)."""
    if again is None:
        return {"label": None, "resolution": None, "status": None, "changes": None}
    level = again.result.parameters.resolution
    same = [s for run, s in zip(runs, summaries)
            if run.result.parameters.resolution == level and run.result.success]
    changes = retimed_changes(same[0], summary(again.result)) \
        if same and again.result.success else None
    return {"label": again.label, "resolution": level, "status": again.result.status,
            "changes": changes}

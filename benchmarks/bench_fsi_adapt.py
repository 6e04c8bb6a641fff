"""The shipped sweep scenes with run.adapt: do they run to the restitution, and at what cost?

Issue 28's test of "the same scene for every viscosity": each case is a shipped sweep scene
(scenes/fsi-sweep.toml for N = 2, scenes/fsi-sweep-3d.toml for N = 3) as shipped, with only
``fluid.mu`` set to one value and, where the case says so, ``run.resolution`` and
``run.damping`` (the damping sensitivity of item 4: 0 against 0.05 at the same level), or
``run.frames`` (FRAMES: two more frame times before the contact, so another time grid for the
same physics; how far that moves the results is the runs' noise, which a ladder's estimate
must cover). The
derived scene is written beside its run (out/benchmarks/fsi_adapt/CASE.toml) and its text is
stored in the row, so every row can be run again as it was.

Each row is the run's --json summary (status, h_min, the minima by mechanism, the restitutions,
the energy budget with the transfers' ``solid_transfer``, the refinements, the dissipation
check) with the wall and CPU seconds. A case is stored as soon as it ends and a rerun skips the
stored cases (``--fresh`` runs them again); a killed case resumes from its checkpoint.
One case at a time: the runs are single-threaded, and a second benchmark on the other core
keeps the timings honest only while the load stays below 2.

--quick: the first case to t = 0.02 (seconds), its row in out/benchmarks-quick.

Usage: python -m benchmarks.bench_fsi_adapt [--cases NAME ...] [--fresh] [--list]
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import re
import time
from pathlib import Path

import numpy as np

from dragkit.fileio import read_csv_table
from dragkit.fsi.control import adapt, checkpoint, driver
from dragkit.fsi.control.history import RIM_X, neck_plateau
from dragkit.fsi.control.records import parameters_digest
from dragkit.fsi.io.ladder import estimate, noise_floor, retimed, retimed_changes
from dragkit.fsi.io.output import ESTIMATED, summary
from dragkit.fsi.io.scene import load_scene

from . import harness
from ._fsi import QUICK_T_END

SCENES = harness.ROOT / "scenes"
WORK = harness.ROOT / "out" / "benchmarks" / "fsi_adapt"  # derived scenes and checkpoints

# name: (scene, mu, resolution, damping); damping None keeps the scene's (0 as shipped)
CASES = {
    "n2-mu1e-3-r0": ("fsi-sweep", 1e-3, 0, None),
    "n2-mu1e-3-r0-damped": ("fsi-sweep", 1e-3, 0, 0.05),
    "n2-mu1e-3-r1": ("fsi-sweep", 1e-3, 1, None),
    "n2-mu1e-3-r1-damped": ("fsi-sweep", 1e-3, 1, 0.05),
    "n2-mu1e-3-r2": ("fsi-sweep", 1e-3, 2, None),  # the sweep ladder's level 2, as a case
    "n2-mu1e-3-r2-damped": ("fsi-sweep", 1e-3, 2, 0.05),
    "n2-mu1e-3-r2-frames": ("fsi-sweep", 1e-3, 2, None),  # the noise at low viscosity
    "n2-mu3e-3-r2": ("fsi-sweep", 3e-3, 2, None),  # the sweep's level 2, adopted, and ...
    "n2-mu3e-3-r2-frames": ("fsi-sweep", 3e-3, 2, None),  # ... the noise floor's check
    "n2-mu3e-4-r0": ("fsi-sweep", 3e-4, 0, None),
    "n2-mu3e-4-r1": ("fsi-sweep", 3e-4, 1, None),  # the sweep's level 1, adopted, and ...
    "n2-mu3e-4-r1-frames": ("fsi-sweep", 3e-4, 1, None),  # ... the floor's lowest viscosity
    "n2-mu3e-4-r2": ("fsi-sweep", 3e-4, 2, None),  # the sweep's level 2, adopted, and ...
    "n2-mu3e-4-r2-frames": ("fsi-sweep", 3e-4, 2, None),  # ... the floor's check there
    "n2-mu1e-1-r0": ("fsi-sweep", 0.1, 0, None),  # the sweep's N = 2 ladders, adopted ...
    "n2-mu1e-1-r1": ("fsi-sweep", 0.1, 1, None),
    "n2-mu1e-1-r2": ("fsi-sweep", 0.1, 2, None),
    "n2-mu1e-1-r0-frames": ("fsi-sweep", 0.1, 0, None),  # ... and on another time grid
    "n2-mu1e-1-r1-frames": ("fsi-sweep", 0.1, 1, None),
    "n2-mu1e-1-r2-frames": ("fsi-sweep", 0.1, 2, None),
    "n2-mu1e-2-r0": ("fsi-sweep", 1e-2, 0, None),
    "n2-mu1e-2-r1": ("fsi-sweep", 1e-2, 1, None),
    "n2-mu1e-2-r2": ("fsi-sweep", 1e-2, 2, None),
    "n2-mu1e-2-r0-frames": ("fsi-sweep", 1e-2, 0, None),
    "n2-mu1e-2-r1-frames": ("fsi-sweep", 1e-2, 1, None),
    "n2-mu1e-2-r2-frames": ("fsi-sweep", 1e-2, 2, None),
    "n3-mu1e-2-r0": ("fsi-sweep-3d", 1e-2, 0, None),  # a ladder timed alone (the cost)
    "n3-mu1e-2-r1": ("fsi-sweep-3d", 1e-2, 1, None),
    "n3-mu1e-2-r2": ("fsi-sweep-3d", 1e-2, 2, None),
    "n3-mu1e-2-r0-frames": ("fsi-sweep-3d", 1e-2, 0, None),  # the same, another time grid
    "n3-mu1e-2-r1-frames": ("fsi-sweep-3d", 1e-2, 1, None),
    "n3-mu1e-2-r2-frames": ("fsi-sweep-3d", 1e-2, 2, None),
    "n3-mu1e-1-r0": ("fsi-sweep-3d", 0.1, 0, None),  # the sweep's ladder, adopted
    "n3-mu1e-1-r1": ("fsi-sweep-3d", 0.1, 1, None),
    "n3-mu1e-1-r2": ("fsi-sweep-3d", 0.1, 2, None),
    "n3-mu1e-1-r0-frames": ("fsi-sweep-3d", 0.1, 0, None),  # ... on another time grid
    "n3-mu1e-1-r1-frames": ("fsi-sweep-3d", 0.1, 1, None),
    "n3-mu1e-1-r2-frames": ("fsi-sweep-3d", 0.1, 2, None),
    "n3-mu3e-2-r2": ("fsi-sweep-3d", 0.03, 2, None),  # the sweep's level 2, adopted, and ...
    "n3-mu3e-2-r2-frames": ("fsi-sweep-3d", 0.03, 2, None),  # ... the noise floor's check
    "n3-mu3e-3-r2": ("fsi-sweep-3d", 3e-3, 2, None),
    "n3-mu3e-3-r2-frames": ("fsi-sweep-3d", 3e-3, 2, None),
    # the noise's cause: the same pair with the refinements' sizes rounded (ROUNDED), so that
    # both time grids get the same meshes
    "n3-mu1e-2-r1-rounded": ("fsi-sweep-3d", 1e-2, 1, None),
    "n3-mu1e-2-r1-rounded-frames": ("fsi-sweep-3d", 1e-2, 1, None),
    "n3-mu1e-3-r0": ("fsi-sweep-3d", 1e-3, 0, None),
    "n3-mu1e-3-r0-damped": ("fsi-sweep-3d", 1e-3, 0, 0.05),
    "n3-mu1e-3-r1": ("fsi-sweep-3d", 1e-3, 1, None),
    "n3-mu1e-3-r1-frames": ("fsi-sweep-3d", 1e-3, 1, None),  # the floor at the lowest mu
    "n3-mu1e-3-r2": ("fsi-sweep-3d", 1e-3, 2, None),  # the sweep ladder's level 2, as a case
    "n3-mu1e-3-r2-damped": ("fsi-sweep-3d", 1e-3, 2, 0.05),
    "n3-mu1e-3-r2-frames": ("fsi-sweep-3d", 1e-3, 2, None),  # the floor's check there
    # level 1 on another time grid at every other viscosity of the sweeps: the ladder's
    # retimed run (dragkit.fsi.io.ladder.retimed), with the sweep's level 1 adopted
    "n2-mu3e-2-r1": ("fsi-sweep", 0.03, 1, None),
    "n2-mu3e-2-r1-frames": ("fsi-sweep", 0.03, 1, None),
    "n2-mu3e-3-r1": ("fsi-sweep", 3e-3, 1, None),
    "n2-mu3e-3-r1-frames": ("fsi-sweep", 3e-3, 1, None),
    "n2-mu1e-3-r1-frames": ("fsi-sweep", 1e-3, 1, None),
    "n3-mu3e-2-r1": ("fsi-sweep-3d", 0.03, 1, None),
    "n3-mu3e-2-r1-frames": ("fsi-sweep-3d", 0.03, 1, None),
    "n3-mu3e-3-r1": ("fsi-sweep-3d", 3e-3, 1, None),
    "n3-mu3e-3-r1-frames": ("fsi-sweep-3d", 3e-3, 1, None),
}
# the frame times of the "-frames" cases: the shipped ones with 0.3 and 0.45 added (before
# the contact at t ~ 0.6; a frame ends a step on its time, so the steps after it differ):
# the ladder's retimed run (dragkit.fsi.io.ladder.retimed; derived_scene checks it)
FRAMES = "[0.2, 0.3, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.8, 1.0, 1.2, 1.6, 2.0]"
# "-rounded" cases: a diagnostic variant of dragkit.fsi.control.adapt.requests, whose sizes
# are rounded down to powers of 2^(-1/2) of the edge's length. Two time grids that refine a
# step apart then ask for the same sizes, and so get the same meshes (the batches agree to
# the last digit), which tells the meshes' share of the noise from the time grid's.
ROUNDED = "-rounded"


KEYS = ("status", "message", "h_min", "t_min", "x_min", "h_axis", "t_axis", "h_rim", "t_rim",
        "x_rim", "restitution", "impact_restitution", "energy_lost", "energy",
        "energy_residual", "refinements", "dissipation_check", "steps", "remeshes", "seconds",
        "cost", "regime", "measured")


def options():
    options = harness.parser(__doc__, "fsi_adapt.json")
    options.add_argument("--cases", nargs="+", choices=tuple(CASES), default=list(CASES))
    options.add_argument("--fresh", action="store_true", help="run stored cases again")
    options.add_argument("--list", action="store_true", help="list the cases and exit")
    return options


def derived_scene(name: str, work: Path) -> Path:
    """The case's scene: the shipped one with fluid.mu (and resolution, damping) set."""
    scene, mu, resolution, damping = CASES[name]
    text = (SCENES / f"{scene}.toml").read_text(encoding="utf-8")
    text = re.sub(r"(?m)^mu = \[.*?\]", f"mu = [{mu!r}]", text)
    text = re.sub(r"(?m)^resolution = \d+", f"resolution = {resolution}", text)
    if damping is not None:
        text = re.sub(r"(?m)^\[run\]\n", f"[run]\ndamping = {damping!r}\n", text)
    if name.endswith("-frames"):  # also "-rounded-frames"
        text, count = re.subn(r"(?m)^frames = \[.*?\]", f"frames = {FRAMES}", text)
        assert count == 1, f"{scene}.toml has no one-line run.frames to replace"
    text = re.sub(r"(?ms)^\[compare\][^\n]*\n.*?(?=^\[|\Z)", "", text)  # no figures: the runs only
    work.mkdir(parents=True, exist_ok=True)
    path = work / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    if name.endswith("-frames"):  # the ladder's retimed run of its partner, by one rule
        (perturbed,) = load_scene(path).parameters
        (partner,) = load_scene(derived_scene(name.removesuffix("-frames"), work)).parameters
        assert perturbed == retimed(partner), f"{name} is not the retimed run of its partner"
    return path


def run_case(name: str, quick: bool = False, fresh: bool = False) -> dict:
    """Run one case; resume it from its checkpoint unless ``fresh`` (then it starts over:
    a finished run's checkpoint holds its end, and resuming it would time nothing)."""
    work = harness.QUICK / "fsi_adapt" if quick else WORK
    path = derived_scene(name, work)
    (params,) = load_scene(path).parameters
    if quick:
        params = dataclasses.replace(params, t_end=QUICK_T_END)
    wall, cpu = time.perf_counter(), time.process_time()
    checkpoint = work / f"{name}.ckpt"
    if fresh:
        checkpoint.unlink(missing_ok=True)
    with _rule(name):
        result = driver.run(params, checkpoint=checkpoint, resume=not quick)
    row = _row(name, params, path, summary(result), date=harness.provenance()["date"],
               wall_seconds=time.perf_counter() - wall,
               cpu_seconds=time.process_time() - cpu)
    print(f"{name}: {result.status} ({result.message}); h_min {result.h_min:.5e}, "
          f"restitution {result.restitution}, steps {result.steps}, "
          f"{row['wall_seconds']:.0f} s", flush=True)
    return row


@contextlib.contextmanager
def _rule(name: str):
    """The refinement rule of the case: the rounded variant for "-rounded" cases."""
    if ROUNDED not in name:
        yield
        return
    shipped = adapt.requests

    def rounded(fraction, reference):  # the edges asking (f > 1) ask for length / 2^(k/2)
        steps = np.ceil(2.0 * np.log2(np.maximum(fraction, 1.0))) / 2.0
        return shipped(np.where(fraction > 1.0, 2.0**steps, fraction), reference)

    adapt.requests = rounded
    try:
        yield
    finally:
        adapt.requests = shipped


SENSITIVE = ESTIMATED  # every result with an error: the noise floor is calibrated on each


def _changes(rows: dict, suffix: str) -> list[dict]:
    """Per case NAME with a row NAME + suffix (``compared``): the relative change of
    SENSITIVE from the first to the second (None where either lacks the result)."""
    found = []
    for name, row in rows.items():
        other = rows.get(name + suffix)
        if other is None or name.endswith(suffix):
            continue
        entry = {"case": name, "compared": name + suffix, "mu": row["mu"], "dim": row["dim"],
                 "resolution": row["resolution"]}
        for key in SENSITIVE:
            a, b = row.get(key), other.get(key)
            entry[f"{key}_change"] = (b / a - 1.0) if a and b else None
        found.append(entry)
    return found


def damping_sensitivity(rows: dict) -> list[dict]:
    """Per scene, viscosity and level with both a damped and an undamped row: how far
    run.damping = 0.05 moves h_min, the rim and axis gaps and the restitution (relative)."""
    return _changes(rows, "-damped")


def rerun_sensitivity(rows: dict) -> list[dict]:
    """Per case this benchmark ran itself (not adopted) whose sweep run has the same
    parameters (their SHA-256): how far the sweep's run, made by an earlier version of the
    code (before PARDISO took the larger solves, among others), lies from it, relative, and
    its summary (``other``). Same physics, same time-step rule: another draw of the runs'
    noise, from round-off, which noise_check tests the floor on as well."""
    found = []
    for name, row in rows.items():
        run_json = _sweep_run(name) / "run.json"
        if row.get("source") or CASES[name][3] is not None or "-frames" in name or \
                ROUNDED in name or not run_json.is_file():
            continue
        stored = json.loads(run_json.read_text(encoding="utf-8"))
        if stored.get("parameters_sha256") != parameters_digest(_params(name)):
            continue
        other = {key: stored.get(key) for key in SENSITIVE}
        found.append({"case": name, "compared": f"the sweep's run {stored['run']}",
                      "mu": row["mu"], "dim": row["dim"], "resolution": row["resolution"],
                      "other": other, **{f"{key}_change": (other[key] / row[key] - 1.0)
                                         if row.get(key) and other[key] else None
                                         for key in SENSITIVE}})
    return found


def frame_sensitivity(rows: dict) -> list[dict]:
    """Per "-frames" case with its unperturbed partner: the relative change of the minima
    and the restitutions; for the "-rounded" pairs, how long their meshes stayed the same."""
    found = _changes(rows, "-frames")
    for entry in found:
        if ROUNDED in entry["case"]:
            entry |= same_meshes(entry["case"], entry["compared"])
    return found


def same_meshes(name: str, other: str) -> dict:
    """How far two runs' ball meshes agreed, from their checkpoints (out/benchmarks/
    fsi_adapt): the refinements whose requests were the same to the last digit, the time of
    the first that differed, and the relative distance of the two axis gaps h_axis(t) at that
    time (the samples of ``other`` interpolated to the first run's last sample before it).
    Empty without both checkpoints."""
    a, b = _checkpoint(name), _checkpoint(other)
    if a is None or b is None:
        return {}
    same = 0
    while same < min(len(a.batches), len(b.batches)) and \
            np.array_equal(a.batches[same], b.batches[same]):
        same += 1
    if same == len(a.history.refinements):
        return {"same_refinements": same, "refinements": same}
    t = a.history.refinements[same]["t"]
    before = [s for s in a.history.samples if s.t < t][-1]
    other_axis = np.interp(before.t, [s.t for s in b.history.samples],
                           [s.h_axis for s in b.history.samples])
    return {"same_refinements": same, "refinements": len(a.history.refinements),
            "meshes_differ_at": t, "h_axis_distance_then": float(other_axis / before.h_axis - 1)}


def _params(name: str):
    (params,) = load_scene(derived_scene(name, WORK)).parameters
    return params


def _checkpoint(name: str):
    """The case's checkpoint here (out/benchmarks/fsi_adapt), None without one."""
    path = WORK / f"{name}.ckpt"
    return checkpoint.load(path, _params(name)) if path.is_file() else None


def frames_checkpoints() -> dict:
    """{parameters: checkpoint here} of the "-frames" cases (not "-rounded") that have one:
    the ladders' retimed runs, which benchmarks.fsi_sweep adopts."""
    return {_params(name): WORK / f"{name}.ckpt" for name in CASES
            if name.endswith("-frames") and ROUNDED not in name
            and (WORK / f"{name}.ckpt").is_file()}


def _sweep_run(name: str) -> Path:
    """The folder of the sweep's run with the case's scene, viscosity and level."""
    scene, mu, resolution, _ = CASES[name]
    return harness.ROOT / "benchmarks" / "results" / "fsi" / f"{scene}_mu{mu:g}_r{resolution}"


def noise_check(rows: dict, sensitivity: list[dict], reruns: list[dict] = ()) -> dict:
    """Does the ladder's noise floor (dragkit.fsi.io.ladder.noise_floor, of the unperturbed
    run, with its rim's wiggle) cover what another time grid moved each result by, at levels
    1 and 2? Per pair and result the change over the floor, as the ladder has it: the larger
    of the calibrated share and the change of level 1 run again on another time grid (the
    ladder's retimed run, the "-frames" case at level 1), where that pair is here. A level-1
    pair is its own retimed run (``own``: at most 1 / SAFETY by construction); a level-2
    pair checks the rule (``independent``), and so does every pair of ``reruns``
    (:func:`rerun_sensitivity`: the same run by an earlier version of the code) at level 1
    or 2, whose floor takes the level-1 pair of another time grid. ``change_over_shares``:
    over the calibrated shares alone, which are SAFETY times the largest change of the
    ladders they were calibrated on (at most 1 / SAFETY there). Each run's estimate adds its
    own sampling term of h_min and t_min (where the vertex of the parabola through the lowest
    samples lies from its lowest sample), so the allowance adds both runs' terms to the
    floor; a row has the term as the distance to the lowest sample of the minimum's mechanism
    (h_axis or h_rim). ``wiggles``: the rim's change over the run's neck_wiggle;
    ``sensitivity``: :func:`frame_sensitivity` of the rows."""
    ratios, wiggles = [], []
    for entry in [*sensitivity, *reruns]:
        if entry["resolution"] not in (1, 2) or ROUNDED in entry["case"]:
            continue
        rerun = "other" in entry
        row = rows[entry["case"]]
        other = entry["other"] if rerun else rows[entry["compared"]]
        params = _params(entry["case"])
        neck = ringing(entry["case"])
        wiggle = neck.get("neck_wiggle", 0.0)
        level_1 = entry["case"].replace("-r2", "-r1")
        changes = retimed_changes(rows[level_1], rows[level_1 + "-frames"]) \
            if level_1 + "-frames" in rows else None
        floor = noise_floor(row, params.dim, params.radius, neck, changes)
        shares = noise_floor(row, params.dim, params.radius, neck)
        sampling = dict.fromkeys(SENSITIVE, 0.0)
        for run in (row, other):
            rim = (run.get("x_min") or 0.0) > RIM_X * params.radius
            for key, sample in (("h_min", "h_rim" if rim else "h_axis"),
                                ("t_min", "t_rim" if rim else "t_axis")):
                if run.get(key) is not None and run.get(sample) is not None:
                    sampling[key] += abs(run[key] - run[sample])
        for key in SENSITIVE:
            a, b = row.get(key), other.get(key)
            if a is not None and b is not None and shares[key] + sampling[key] > 0:
                ratios.append({"case": entry["case"], "compared": entry["compared"],
                               "result": key,
                               "own": entry["resolution"] == 1 and changes is not None
                               and not rerun,
                               "independent": (entry["resolution"] == 2 or rerun)
                               and changes is not None,
                               "change_over_floor": abs(b - a) / (floor[key] + sampling[key]),
                               "change_over_shares": abs(b - a) / (shares[key] + sampling[key])})
        if wiggle and row.get("h_rim") and other.get("h_rim"):
            wiggles.append({"case": entry["case"], "compared": entry["compared"],
                            "neck_wiggle": wiggle,
                            "h_rim_change_over_wiggle":
                                abs(other["h_rim"] / row["h_rim"] - 1.0) / wiggle})
    worst = max(ratios, key=lambda r: r["change_over_floor"], default=None)
    checked = [r for r in ratios if r["independent"]]
    return {"ok": worst is None or worst["change_over_floor"] <= 1.0, "largest": worst,
            "largest_independent": max(checked, key=lambda r: r["change_over_floor"],
                                       default=None),
            "largest_over_shares": max(ratios, key=lambda r: r["change_over_shares"],
                                       default=None),
            "ratios": ratios, "wiggles": wiggles}


def ringing(name: str) -> dict:
    """The neck's plateau of the case's run (dragkit.fsi.control.history.neck_plateau), from
    its checkpoint here or, for a run adopted from the sweep, its series.csv there."""
    stored = _checkpoint(name)
    if stored is not None:
        samples = stored.history.samples
        t, h, x = ([getattr(s, k) for s in samples] for k in ("t", "h", "x_min"))
    else:
        series = _sweep_run(name) / "series.csv"
        if not series.is_file():
            return {}
        columns, _ = read_csv_table(series)
        t, h, x = columns["t"], columns["h"], columns["x_min"]
    return neck_plateau(t, h, x)


def _ladders(rows: dict, timed_alone: bool = False):
    """(label, level-1 row, [rows of levels 0, 1, 2]) of every complete undamped ladder;
    ``timed_alone``: only the ladders this benchmark ran one at a time (not adopted from the
    sweep, which timed on a shared machine, and not the "-frames" ones, run side by side)."""
    for name, row in rows.items():
        if row["resolution"] != 1 or row["damping"] or "-r1" not in name \
                or (timed_alone and name.endswith("-frames")):
            continue
        levels = [rows.get(name.replace("-r1", f"-r{k}")) for k in (0, 1, 2)]
        if any(level is None or level["damping"] or (timed_alone and level.get("source"))
               for level in levels):
            continue
        yield name.replace("-r1", ""), row, levels


def ladder_estimates(rows: dict) -> list[dict]:
    """Per complete ladder of undamped cases (levels 0, 1, 2 of one scene and viscosity, on
    either time grid): each result's finest value and the ladder's error of it
    (dragkit.fsi.io.ladder.estimate, without the finest run's sampling term), so that two
    time grids' ladders can be set against each other."""
    found = []
    for label, row, levels in _ladders(rows):
        entry = {"ladder": label, "mu": row["mu"], "dim": row["dim"]}
        for key in ("h_min", "h_rim", "h_axis", "t_min", "restitution", "impact_restitution",
                    "energy_lost"):
            values = [level.get(key) for level in levels]
            found_estimate = estimate(values)
            entry[key] = {"levels": values, "value": found_estimate.value,
                          "error": found_estimate.error,
                          "observed_order": found_estimate.observed_order,
                          "method": found_estimate.method}
        found.append(entry)
    return found


def ladder_costs(rows: dict) -> list[dict]:
    """Per ladder timed alone (:func:`_ladders`): its seconds against the single run at the
    default level 1, in CPU and in wall time."""
    found = []
    for label, row, levels in _ladders(rows, timed_alone=True):
        entry = {"case": label, "mu": row["mu"], "dim": row["dim"]}
        for kind in ("cpu_seconds", "wall_seconds"):
            seconds = [level[kind] for level in levels]
            entry[kind] = seconds
            entry[f"{kind.split('_')[0]}_over_level_1"] = sum(seconds) / seconds[1]
        found.append(entry)
    return found


def run(args) -> dict:
    if args.list:
        for name, case in CASES.items():
            print(name, *case)
        return {"benchmark": "fsi-adapt", "listed": list(CASES)}
    rows = _stored_rows(args.out)
    adopted = {} if args.quick or args.fresh else adopted_rows(args.cases, rows)
    for name in args.cases[:1] if args.quick else args.cases:
        if name in rows | adopted and not (args.fresh or args.quick):
            continue
        row = run_case(name, args.quick, fresh=args.fresh)
        # stored after every case, merged into the file as it is now: a long benchmark
        # keeps what it has done, and two processes running other cases keep each other's
        rows = _write(args.out, {name: row} | adopted)
        adopted = {}
    # the derived entries (sensitivities, ladders, noise_check) from the code as it is now,
    # even where every case was stored already
    rows = _write(args.out, adopted)
    return {"benchmark": "fsi-adapt", "cases": list(rows),
            "ok": all(r["status"] == "ok" for r in rows.values())}


def adopted_rows(names, rows: dict) -> dict:
    """The undamped cases not yet stored whose run the sweep has already made: the sweep's
    ladder run of the same scene, viscosity and level (benchmarks.fsi_sweep, its run.json in
    benchmarks/results/fsi/LABEL), taken as the case's row when its parameters' SHA-256
    equals the case's (the derived scene is then the same run: same mesh, steps and
    tolerances). A level-2 run at mu = 1e-3 is hours of one core, so the damping
    sensitivity reuses it rather than running it twice."""
    found = {}
    for name in names:
        damping = CASES[name][3]
        run_json = _sweep_run(name) / "run.json"
        if name in rows or damping is not None or ROUNDED in name or not run_json.is_file():
            continue
        stored = json.loads(run_json.read_text(encoding="utf-8"))
        path = derived_scene(name, WORK)
        (params,) = load_scene(path).parameters
        if stored.get("parameters_sha256") != parameters_digest(params):
            continue
        found[name] = _row(
            name, params, path, stored, date=None, wall_seconds=stored.get("seconds"),
            cpu_seconds=None, source=f"the sweep's run {stored['run']} (benchmarks.fsi_sweep): "
                                     "the same parameters, by their SHA-256")
    return found


def _row(name: str, params, path: Path, data: dict, **timing) -> dict:
    """A case's row: what it ran (the derived scene's text), ``timing`` (date, seconds and
    any note) and the KEYS of its summary ``data``."""
    return {"case": name, "scene": CASES[name][0], "mu": params.mu, "dim": params.dim,
            "resolution": params.resolution, "damping": params.damping,
            "scene_text": path.read_text(encoding="utf-8"), "command": harness.command(),
            **timing, **{k: data.get(k) for k in KEYS}}


def _write(out: Path, new: dict) -> dict:
    """Merge ``new`` rows into the file as it is now and rewrite it; the merged rows."""
    rows = _stored_rows(out) | new
    harness.write_result(out, {
        "runs": [rows[k] for k in sorted(rows, key=_order)],
        "damping_sensitivity": damping_sensitivity(rows),
        "ladder_costs": ladder_costs(rows),
        "frame_sensitivity": (sensitivity := frame_sensitivity(rows)),
        "rerun_sensitivity": (reruns := rerun_sensitivity(rows)),
        "ladder_estimates": ladder_estimates(rows),
        "noise_check": (check := noise_check(rows, sensitivity, reruns)),
        "ok": all(r["status"] == "ok" for r in rows.values()) and check["ok"]})
    return rows


def _stored_rows(path: Path) -> dict:
    return {r["case"]: r for r in json.loads(path.read_text()).get("runs", [])} \
        if path.is_file() else {}


def _order(name: str) -> int:
    return list(CASES).index(name) if name in CASES else len(CASES)


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

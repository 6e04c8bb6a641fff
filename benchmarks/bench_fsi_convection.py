"""Benchmark of the fluid's convective term (effects.fluid_convection, issue 29 item 3).

Two parts, each merged into benchmarks/results/fsi_convection.json:

``--part verification`` (a minute): the checks of dragkit.testing.convection, the numbers the
tests assert: the manufactured Navier-Stokes solution's orders (N = 2 and 3), the free stream
on a moving mesh, the skew form's energy on a closed container, and the coarse test scene at
Re << 1 (scenes/fsi-coarse.toml at resolution 0, mu = 10) with and without the term.

``--part runs`` (long: one run at a time): a shipped scene (``--scene``, default the N = 3
sweep scenes/fsi-sweep-3d.toml at resolution 1) at each ``--mu``, derived into /tmp with only
the viscosity and the effects changed, in three variants: quasi-static Stokes, the unsteady
term only (fluid_inertia), and both terms (fluid_inertia + fluid_convection). Each row is the run's
--json summary (h_min, restitution, status and message, the energy budget, the cost).

Usage: python -m benchmarks.bench_fsi_convection --part verification
       python -m benchmarks.bench_fsi_convection --part runs --mu 1e-2 [--variants ...]
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from dragkit.fsi.control import driver
from dragkit.fsi.io.output import summary
from dragkit.fsi.io.scene import load_scene

from . import harness

SCENES = harness.ROOT / "scenes"
DERIVED = Path("/tmp")  # where the hand-made derived scenes are written
VARIANTS = {  # [effects] of each variant
    "quasi-static": {"fluid_inertia": False, "fluid_convection": False},
    "unsteady": {"fluid_inertia": True, "fluid_convection": False},
    "convective": {"fluid_inertia": True, "fluid_convection": True},
}


def options():
    options = harness.parser(__doc__, "fsi_convection.json")
    options.add_argument("--part", choices=("verification", "runs"), required=True)
    options.add_argument("--scene", default="fsi-sweep-3d",
                         help="the shipped scene to derive from (default fsi-sweep-3d)")
    options.add_argument("--mu", type=float, nargs="+", default=[1e-2])
    options.add_argument("--variants", nargs="+", choices=tuple(VARIANTS),
                         default=list(VARIANTS))
    return options


def derived_scene(scene: str, mu: float, variant: str) -> Path:
    """The shipped ``scene`` with fluid.mu = [mu] and the variant's [effects], in /tmp."""
    path = DERIVED / f"{scene}-mu{mu:g}-{variant}.toml"
    path.write_text(derived_text(scene, mu, variant), encoding="utf-8")
    return path


def derived_text(scene: str, mu: float, variant: str) -> str | None:
    """The text of :func:`derived_scene`; None when ``scene`` is no longer shipped."""
    source = SCENES / f"{scene}.toml"
    if not source.is_file():
        return None
    text = source.read_text(encoding="utf-8")
    text = re.sub(r"(?m)^mu = \[.*?\]", f"mu = [{mu!r}]", text)
    effects = "".join(f"{key} = {str(on).lower()}\n" for key, on in VARIANTS[variant].items())
    text = re.sub(r"(?ms)^\[effects\]\n.*?(?=^\[|\Z)", f"[effects]\n{effects}body_force = 0.0\n\n",
                  text)
    if "[effects]" not in text:
        text += f"\n[effects]\n{effects}"
    return text


def run_variant(scene: str, mu: float, variant: str) -> dict:
    path = derived_scene(scene, mu, variant)
    (params,) = load_scene(path).parameters
    wall = time.perf_counter()
    result = driver.run(params)
    data = summary(result)
    print(f"{scene} mu {mu:g} {variant}: {result.status} ({result.message}); h_min "
          f"{result.h_min:.5e}, restitution {result.restitution}, steps {result.steps}, "
          f"{time.perf_counter() - wall:.0f} s", flush=True)
    return {"mu": mu, "variant": variant, "scene": scene, "derived_scene": str(path),
            "scene_text": path.read_text(),
            "date": harness.provenance()["date"], "command": harness.command(),
            "effects": VARIANTS[variant], "wall_seconds": time.perf_counter() - wall,
            **{k: data[k] for k in ("status", "message", "h_min", "t_min", "restitution",
                                    "impact_restitution", "energy", "energy_residual",
                                    "h_axis", "t_axis", "h_rim", "t_rim", "x_rim", "steps",
                                    "remeshes", "seconds", "regime") if k in data}}


def run(args) -> dict:
    if args.part == "verification":
        from dragkit.testing.convection import verification

        _merge(args.out, lambda stored: stored | {"verification": verification() | {
            "date": harness.provenance()["date"], "command": harness.command()}})
        return {"benchmark": "fsi-convection", "part": args.part}
    done = {(args.scene, m, v) for m in args.mu for v in args.variants}
    _merge(args.out, lambda stored: stored | {"runs": [
        r for r in stored.get("runs", []) if (r["scene"], r["mu"], r["variant"]) not in done]})
    for mu in args.mu:
        for variant in args.variants:
            # merged after every run: a long part keeps its rows
            row = run_variant(args.scene, mu, variant)
            _merge(args.out, lambda stored, row=row: stored | {
                "runs": [*stored.get("runs", []), row]})
    return {"benchmark": "fsi-convection", "part": args.part}


def changes(rows: list[dict]) -> list[dict]:
    """Per scene and viscosity: h_min and the restitutions of each variant, and the relative
    change the convective term makes (convective against unsteady) and the unsteady term
    (unsteady against quasi-static); None where a run did not measure the quantity."""
    table = {}
    for r in rows:
        table.setdefault((r["scene"], r["mu"]), {})[r["variant"]] = r
    found = []
    for (scene, mu), runs in sorted(table.items()):
        entry = {"scene": scene, "mu": mu, "Re": next(iter(runs.values()))["regime"]["reynolds"]}
        for key in ("h_min", "restitution", "impact_restitution"):
            values = {v: runs[v].get(key) for v in VARIANTS if v in runs}
            entry[key] = values
            entry[f"{key}_change_by_convection"] = _relative(values, "convective", "unsteady")
            entry[f"{key}_change_by_unsteady"] = _relative(values, "unsteady", "quasi-static")
        entry["status"] = {v: runs[v]["status"] for v in runs}
        found.append(entry)
    return found


def _relative(values: dict, new: str, old: str) -> float | None:
    a, b = values.get(new), values.get(old)
    return None if a is None or b is None or not b else a / b - 1.0


def current(row: dict) -> bool:
    """Whether a stored run is of the scene as shipped now: its derived scene's text is what
    :func:`derived_text` gives today (a removed or edited scene makes its rows stale)."""
    return row.get("scene_text") == derived_text(row["scene"], row["mu"], row["variant"])


def _merge(path: Path, change) -> None:
    """Re-read the results file, apply ``change`` and write it (parts may run one by one),
    with the ``changes`` of its runs. Runs of a scene that is no longer shipped as it was
    are dropped, with a note: their numbers describe no scene a user can run."""
    stored = change(json.loads(path.read_text()) if path.is_file() else {})
    if "runs" in stored:
        kept = []
        for r in stored["runs"]:
            if current(r):
                kept.append(r)
            else:
                print(f"dropped the run of {r['scene']} mu {r['mu']:g} {r['variant']}: that "
                      "scene is no longer shipped as it ran", flush=True)
        stored["runs"] = kept
        stored["changes"] = changes(kept)
    harness.write_result(path, stored)


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

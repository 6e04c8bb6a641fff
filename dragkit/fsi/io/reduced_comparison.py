"""The full model against the reduced model of paper §4.1, as in §4.3 (Fig. 2, fig:miracle).

The reduced model runs through :func:`dragkit.simulate` on a reduced-model scene
(``scenes/paper-deformable.toml``: the §4.1 parameters fitted to the paper's FSI),
with its viscosity list replaced by the full model's, so that each full-model run
has its reduced twin. Both start from the same gap and speed (h0 = 0.3,
velocity -0.5 in the paper). The distance in h(t) is measured on the full
model's accepted steps t_i in [0, min(t_end)]:

    sup_i |h_fsi(t_i) - h_red(t_i)|

with h_red from the reduced model's dense output (its error, rtol ~ 1e-8, is
negligible next to the distance), together with its time, the root mean square
and the minimum gaps and their times of both models.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import SpecError

__all__ = ["DISTANCE_COLUMNS", "distance", "reduced_runs"]

DISTANCE_COLUMNS = ["mu", "sup_distance", "t_at_sup", "rms_distance", "sup_over_gap0",
                    "h_min_fsi", "t_min_fsi", "h_min_reduced", "t_min_reduced", "t_common"]
_SAMPLES = 2001  # points of the reduced model's curve in its CSV


def reduced_runs(path: str | Path, mus: list[float]) -> list:
    """The reduced model of the scene at ``path``, one run per full-model viscosity."""
    from ...ode import simulate
    from ...scenes import parse_scene
    from ...specfile import read_toml

    data, _ = read_toml(path, "scene file", "see scenes/paper-deformable.toml")
    if data.pop("model", "reduced") != "reduced":
        raise SpecError(path, "model", "the [compare] scene must be a reduced-model scene.")
    data = {**data, "fluid": {**data.get("fluid", {}), "mu": [m for m in mus if m > 0]}}
    return simulate(parse_scene(data, path))


def reduced_curve(result) -> dict[str, np.ndarray]:
    """The reduced model's h(t) on a uniform grid merged with its accepted steps."""
    times = np.union1d(np.linspace(result.t[0], result.t[-1], _SAMPLES), result.t)
    return {"t": times, "h": result.sample(times)["h"]}


def distance(t: np.ndarray, h: np.ndarray, result, gap0: float,
             minimum: tuple[float, float] | None = None) -> dict:
    """The distance between a full-model series (t, h) and a reduced-model run.

    ``minimum``: the full model's (h_min, t_min) as its result defines them (the vertex of
    the parabola through the lowest sample and its neighbours, :meth:`.History.minimum`),
    so that every file gives the same h_min; None: the lowest sample of (t, h).
    """
    t, h = np.asarray(t, float), np.asarray(h, float)
    keep = t <= result.t[-1]
    t, h = t[keep], h[keep]
    gap = np.abs(h - result.sample(t)["h"])
    worst = int(np.argmax(gap))
    curve = reduced_curve(result)
    lowest = int(np.argmin(h))
    h_min, t_min = minimum if minimum is not None else (h[lowest], t[lowest])
    return {"mu": result.mu, "sup_distance": float(gap[worst]), "t_at_sup": float(t[worst]),
            "rms_distance": float(np.sqrt(np.mean(gap ** 2))),
            "sup_over_gap0": float(gap[worst] / gap0), "h_min_fsi": float(h_min),
            "t_min_fsi": float(t_min),
            "h_min_reduced": float(result.h_min if result.h_min is not None else np.nan),
            "t_min_reduced": float(result.t_min if result.t_min is not None else np.nan),
            "t_common": float(min(t[-1], curve["t"][-1]))}

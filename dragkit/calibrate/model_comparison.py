"""The derived reduced-model scene, and the three models compared per viscosity (issue 14.4).

The derived scene is a reduced-model TOML (``dragkit simulate`` runs it) with the
masses and the spring of :mod:`.modal`, the computed drag table as its law
(``law = "table"``, which already holds the far field: no c3) and the full model's
initial state: gap h0, the whole ball's speed (hdot0 = velocity, xi0 = xidot0 = 0).
Every effect it uses is declared (undeclared effects are off).

Per viscosity, each reduced model (derived, and the paper's hand-picked one) is
measured against the full model: h_min and its time, the rebound, the restitution
(centre of mass, outgoing over incoming speed at the initial gap, the full model's
definition; the reduced model's ``restitution_cm`` at h_ref = h0) and the sup
distance in h(t) on the full model's steps (:func:`dragkit.fsi.io.reduced_comparison.distance`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fileio import write_text

__all__ = ["COMPARISON_COLUMNS", "compare_runs", "derived_scene_text", "model_row"]

RTOL = 1e-8  # the reduced model's tolerance (its h(t) error is negligible next to the distances)
COMPARISON_COLUMNS = ["mu", "model", "h_min", "t_min", "rebound", "restitution",
                      "sup_distance", "t_at_sup", "rms_distance", "energy_residual", "status"]


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def derived_scene_text(reduction, table_file: str, parameters, mus: list[float],
                       title: str, body_force: float = 0.0) -> str:
    """The TOML text of the derived reduced-model scene (paths relative to the scene file)."""
    mode = reduction.mode
    sections = {
        "body": {"M": reduction.M, "m": reduction.m, "k": reduction.k},
        "fluid": {"mu": [float(mu) for mu in mus]},
        "drag": {"law": "table", "file": table_file},
        "initial": {"h": parameters.gap0, "hdot": parameters.velocity0, "xi": 0.0, "xidot": 0.0},
        "run": {"t_end": parameters.t_end, "rtol": RTOL},
        "effects": {"spring": True, "shape_coupling": True, "farfield": False,
                    "body_force": body_force},
    }
    lines = [
        "# The reduced model derived from the full model's ball by `dragkit calibrate`.",
        f"# Ball: N = {mode.dim}, R = {mode.radius!r}, rho_s = {mode.rho!r}, G = {mode.G!r}, "
        f"mesh resolution {mode.resolution}.",
        f"# Mode {mode.index} (lowest moving the bottom point): omega = {mode.omega!r}, "
        f"modal mass m_b = {mode.m_b!r}, k_b = {mode.k_b!r}, total mass {mode.M_total!r}.",
        f"# Mapping {reduction.mapping!r}: xi = {reduction.xi_per_xi_b!r} x (decrease of the "
        "bottom-centre distance).",
        "# The table holds the whole drag (far field included): no c3, farfield off.",
        f"title = {_toml_value(title)}",
    ]
    for name, table in sections.items():
        lines.append(f"\n[{name}]")
        lines += [f"{key} = {_toml_value(value)}" for key, value in table.items()]
    return "\n".join(lines) + "\n"


def write_scene(path: Path, text: str) -> Path:
    write_text(path, text)
    return path


def model_row(mu: float, model: str, result, series: tuple | None, gap0: float) -> dict:
    """One comparison row of a reduced-model run (distance to the full model's series)."""
    from ..fsi.io.reduced_comparison import distance

    row = {"mu": mu, "model": model, "h_min": result.h_min, "t_min": result.t_min,
           "rebound": bool(result.rebound), "restitution": result.restitution_cm,
           "sup_distance": None, "t_at_sup": None, "rms_distance": None,
           "energy_residual": result.energy_residual,
           "status": "ok" if result.success else result.message}
    if series is not None and result.success:  # a run that reached the wall: no distance
        d = distance(series[0], series[1], result, gap0)
        row.update(sup_distance=d["sup_distance"], t_at_sup=d["t_at_sup"],
                   rms_distance=d["rms_distance"])
    return row


def fsi_row(mu: float, result) -> dict:
    """The comparison row of a full-model run (distance 0 to itself)."""
    return {"mu": mu, "model": "fsi", "h_min": result.h_min, "t_min": result.t_min,
            "rebound": bool(result.rebound), "restitution": result.restitution,
            "sup_distance": 0.0, "t_at_sup": None, "rms_distance": 0.0,
            "energy_residual": result.energy_residual,
            "status": "ok" if result.status == "ok" else result.message}


def compare_runs(fsi: dict, reduced: dict[str, list], gap0: float) -> list[dict]:
    """Rows per mu: the full model (``fsi``: mu -> RunResult) and each reduced model."""
    rows = []
    mus = sorted({r.mu for runs in reduced.values() for r in runs} | set(fsi), reverse=True)
    for mu in mus:
        series = None
        if mu in fsi:
            rows.append(fsi_row(mu, fsi[mu]))
            samples = fsi[mu].samples
            series = (np.array([s.t for s in samples]), np.array([s.h for s in samples]))
        for model, runs in reduced.items():
            for result in runs:
                if result.mu == mu:
                    rows.append(model_row(mu, model, result, series, gap0))
    return rows

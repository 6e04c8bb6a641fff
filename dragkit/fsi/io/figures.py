"""The figures of a scene's runs (paper Figs. 7, 8, 9 per run; Fig. 2 over the viscosities).

Each figure is drawn by its module in :mod:`dragkit.plots` from the files the
runs wrote; Fig. 2 first runs the reduced model of the scene's [compare] section
and writes its curves and the distance table (:mod:`dragkit.fsi.io.reduced_comparison`)::

    OUT/RUN/fig7-velocity.png, fig8-pressure.png, fig9-exponent.png
    OUT/SCENE-fig2-h.png                 h(t) of every run (and the reduced model)
    OUT/SCENE-reduced_muMU.csv           the reduced model's t, h
    OUT/SCENE-fig2-distance.csv          sup |h_fsi - h_reduced| and more, per mu

Of a ladder (:mod:`.ladder`) Fig. 2 draws the finest level per viscosity, the one its row
reports; every level and the retimed run have their own Figs. 7-9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["write_figures"]


def write_figures(scene, runs, out_dir: str | Path) -> list[Path]:
    """Draw every figure the runs' files allow; return the paths written."""
    from ...plots.fsi_exponent import plot_exponent
    from ...plots.fsi_pressure import plot_pressure
    from ...plots.fsi_velocity import plot_velocity

    out_dir = Path(out_dir)
    written: list[Path | None] = []
    drawn = [run for run in runs if run.run_dir is not None and run.result.samples]
    for run in drawn:
        written.append(plot_velocity(run.run_dir, run.run_dir / "fig7-velocity.png"))
        written.append(plot_pressure(run.run_dir, run.run_dir / "fig8-pressure.png"))
        written.append(plot_exponent(run.run_dir, run.run_dir / "fig9-exponent.png"))
    if drawn:
        written += _figure_2(scene, _finest(scene, drawn), out_dir)
    return [path for path in written if path is not None]


def _finest(scene, runs) -> list:
    """Per viscosity, in the runs' order, the run of the highest resolution that is not a
    ladder's retimed run (``scene.retimed``); a single run per viscosity: every run."""
    best: dict[float, object] = {}
    for run in runs:
        p = run.result.parameters
        if p in scene.retimed:
            continue
        if p.mu not in best or p.resolution > best[p.mu].result.parameters.resolution:
            best[p.mu] = run
    return list(best.values())


def _figure_2(scene, runs, out_dir: Path) -> list[Path]:
    from ...fileio import write_csv_table
    from ...plots.fsi_miracle import plot_miracle
    from .reduced_comparison import DISTANCE_COLUMNS, distance, reduced_curve, reduced_runs

    written: list[Path] = []
    reduced = {}
    if scene.reduced_scene is not None:
        mus = [run.result.parameters.mu for run in runs]
        reduced = {result.mu: result for result in reduced_runs(scene.reduced_scene, mus)}
    curves, rows = [], []
    for run in runs:
        mu = run.result.parameters.mu
        ode_csv = None
        if mu in reduced:
            ode_csv = out_dir / f"{scene.name}-reduced_mu{mu:g}.csv"
            written.append(write_csv_table(ode_csv, reduced_curve(reduced[mu]),
                                           {"scene": str(scene.reduced_scene), "mu": repr(mu)}))
            t = np.array([s.t for s in run.result.samples])
            h = np.array([s.h for s in run.result.samples])
            rows.append(distance(t, h, reduced[mu], run.result.parameters.gap0,
                                 minimum=(run.result.h_min, run.result.t_min)))
        curves.append((mu, run.run_dir / "series.csv", ode_csv))
    if rows:
        columns = {name: np.array([row[name] for row in rows], float) for name in DISTANCE_COLUMNS}
        written.append(write_csv_table(out_dir / f"{scene.name}-fig2-distance.csv", columns,
                                       {"scene": str(scene.path),
                                        "reduced": str(scene.reduced_scene)}))
    written.append(plot_miracle(curves, out_dir / f"{scene.name}-fig2-h.png",
                                title=scene.spec.title))
    return written

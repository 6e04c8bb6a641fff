"""The reduced model driven by a shipped drag table (scenes/d1-table.toml, tables/d1.csv)."""

import dataclasses
from pathlib import Path

from dragkit.ode import solve
from dragkit.scenes import load_scene

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "d1-table.toml"


def test_table_drag_drives_a_rebound():
    scene = load_scene(SCENE)
    problem = dataclasses.replace(scene.problems[0], rtol=1e-10)  # mu = 1e-3
    run = solve(problem)
    assert run.status == 0, run.message
    # the d1 bodies flatten with xi: the shell leaves the wall (cf. Theorem 3.3)
    assert run.rebound and 0 < run.h_min < 1e-3
    # energy identity of Proposition 3.1 with the tabulated drag (measured 6e-9 at 1e-10)
    assert run.energy_residual < 1e-7

"""benchmarks/fsi_sweep.py --finished-only: the table accumulates over sessions.

The run folders are not kept in the repository, so a run that has not ended here keeps its
row from the previous table (marked carried); a run that has ended here replaces it. Runs
with the stand-in driver of tests/fsi_fake.py (not physics), which writes its table into
the --out folder. The benchmark runs as a program (``python -m benchmarks.fsi_sweep``):
tests never import benchmark scripts.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

from dragkit.fileio import read_csv_table
from dragkit.fsi.control.driver import geometry_tolerance
from dragkit.fsi.control.records import LEGACY_GEOMETRY_TOL
from dragkit.fsi.io.runs import simulate
from dragkit.fsi.io.scene import load_scene
from dragkit.lockfile import hold

ROOT = Path(__file__).resolve().parents[1]
# the sweep's columns: those of its committed table
COLUMNS = list(read_csv_table(ROOT / "benchmarks" / "results" / "fsi_sweep.csv")[0])


def _sweep(*args: str) -> None:
    """benchmarks/fsi_sweep.py in a fresh process; fsi_fake importable by it and its workers."""
    path = os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-m", "benchmarks.fsi_sweep", *args], cwd=ROOT,
                          env=dict(os.environ, PYTHONPATH=path), capture_output=True, text=True)
    assert done.returncode in (0, 1), done.stderr  # 1: a (fake) run did not pass h_min
    assert "Traceback" not in done.stderr, done.stderr


def test_rows_of_runs_not_here_are_carried_and_runs_here_replace_them(tmp_path):
    scene = load_scene(ROOT / "scenes" / "fsi-sweep.toml")
    old = {name: 1.0 for name in COLUMNS if name != "geometry_tol"} | {
        "scene": "fsi-sweep", "dim": 2, "status": "ok", "passed_minimum": True,
        "unresolved_at_bottom": False, "steps": 10}
    previous = {"machine": "an older machine", "runs": [
        old | {"mu": 0.1, "label": "fsi-sweep_mu0.1"},
        old | {"mu": 0.03, "label": "fsi-sweep_mu0.03"}]}
    (tmp_path / "fsi_sweep.json").write_text(json.dumps(previous))
    here = dataclasses.replace(scene, parameters=scene.parameters[:1])  # mu = 0.1 ends here
    simulate(here, tmp_path, driver="fsi_fake:run")
    _sweep("--finished-only", "--dims", "2", "--out", str(tmp_path), "--driver", "fsi_fake:run")
    rows = {r["mu"]: r for r in json.loads((tmp_path / "fsi_sweep.json").read_text())["runs"]}
    assert set(rows) == {0.1, 0.03}  # the others neither ended here nor were in the table
    assert rows[0.1]["carried"] is False and rows[0.1]["h_min"] != 1.0  # the run of here
    assert rows[0.03]["carried"] is True and rows[0.03]["h_min"] == 1.0
    assert rows[0.03]["machine"] == "an older machine"
    # rows from before runs recorded their geometry tolerance had the legacy one
    assert rows[0.03]["geometry_tol"] == LEGACY_GEOMETRY_TOL
    assert rows[0.1]["geometry_tol"] == geometry_tolerance(scene.parameters[0])


def test_the_ladder_mode_runs_the_shipped_scene_alone_with_an_error_on_every_row(tmp_path):
    # --levels: the shipped N = 2 sweep scene only (no hand-tuned scene), each viscosity a
    # ladder of two levels, so that every row has its h_min_error (a number: two levels give
    # their spread). The stand-in driver's numbers are not physics; the rows' shape is the test.
    _sweep("--levels", "0", "1", "--dims", "2", "--out", str(tmp_path),
           "--driver", "fsi_fake:run")
    table = json.loads((tmp_path / "fsi_sweep.json").read_text())
    scene = load_scene(ROOT / "scenes" / "fsi-sweep.toml")
    assert {r["scene"] for r in table["runs"]} == {"fsi-sweep"}
    assert [r["mu"] for r in table["runs"]] == [p.mu for p in scene.parameters]
    assert all(len(r["levels"]) == 2 for r in table["runs"])
    assert all(r["h_min_error"] is not None and r["h_min_error"] >= 0 for r in table["runs"])


def test_the_ladder_mode_carries_the_rows_of_the_dimension_it_does_not_run(tmp_path):
    # --levels --dims 2 ladders N = 2 alone: the N = 3 rows of the previous table stay,
    # marked carried (the two ladders take separate sessions); its old N = 2 rows do not.
    old = {name: 1.0 for name in COLUMNS if name != "geometry_tol"} | {
        "status": "ok", "passed_minimum": True, "unresolved_at_bottom": False, "steps": 10}
    previous = {"machine": "an older machine", "runs": [
        old | {"mu": 0.1, "dim": 2, "scene": "fsi-sweep", "label": "fsi-sweep_mu0.1"},
        old | {"mu": 0.1, "dim": 3, "scene": "fsi-sweep-3d", "label": "fsi-sweep-3d_mu0.1"}]}
    (tmp_path / "fsi_sweep.json").write_text(json.dumps(previous))
    _sweep("--levels", "0", "1", "--dims", "2", "--out", str(tmp_path),
           "--driver", "fsi_fake:run")
    runs = json.loads((tmp_path / "fsi_sweep.json").read_text())["runs"]
    three = [r for r in runs if r["dim"] == 3]
    assert len(three) == 1 and three[0]["carried"] is True and three[0]["h_min"] == 1.0
    assert three[0]["machine"] == "an older machine"
    two = [r for r in runs if r["dim"] == 2]
    assert two and all(not r["carried"] and r["h_min_error"] is not None for r in two)


def test_the_ladder_mode_tabulates_the_finished_ladders_alone_with_finished_only(tmp_path):
    # --levels --finished-only runs nothing: the viscosities whose levels have all ended
    # (here mu = 0.1 at levels 0 and 1) get their ladder rows; mu = 0.03, ended at level 0
    # alone, keeps its previous ladder row (carried); mu = 0.01's previous row was a single
    # run's (no levels), and it and the others are left out.
    from dragkit.fsi.io.ladder import ladder_scene

    scene = load_scene(ROOT / "scenes" / "fsi-sweep.toml")
    first, second = scene.parameters[:2]
    simulate(dataclasses.replace(ladder_scene(scene, (0, 1)), parameters=(
        dataclasses.replace(first, resolution=0), dataclasses.replace(first, resolution=1),
        dataclasses.replace(second, resolution=0))), tmp_path, driver="fsi_fake:run")
    old = {name: 1.0 for name in COLUMNS if name != "geometry_tol"} | {
        "status": "ok", "passed_minimum": True, "unresolved_at_bottom": False, "steps": 10}
    previous = {"machine": "an older machine", "runs": [  # a ladder's row, and a single run's
        old | {"mu": second.mu, "dim": 2, "scene": "fsi-sweep", "label": "old", "levels": []},
        old | {"mu": scene.parameters[2].mu, "dim": 2, "scene": "fsi-sweep", "label": "one"}]}
    (tmp_path / "fsi_sweep.json").write_text(json.dumps(previous))
    # another process writing the ladder holds the runs' locks: reading needs none
    lock = tmp_path / "checkpoints" / "fsi-sweep_mu0.1_r1.lock"
    with hold(lock, "the run fsi-sweep_mu0.1_r1"):
        _sweep("--levels", "0", "1", "--dims", "2", "--finished-only", "--out", str(tmp_path),
               "--driver", "fsi_fake:run")
    rows = {r["mu"]: r for r in json.loads((tmp_path / "fsi_sweep.json").read_text())["runs"]}
    assert set(rows) == {first.mu, second.mu}
    assert rows[first.mu]["carried"] is False and len(rows[first.mu]["levels"]) == 2
    assert rows[first.mu]["h_min_error"] is not None
    assert rows[second.mu]["carried"] is True and rows[second.mu]["h_min"] == 1.0
    assert not (tmp_path / "fsi-sweep_mu0.03_r1").exists()  # nothing was run


def test_a_ladder_of_one_level_is_refused_in_one_line_with_exit_2(tmp_path):
    # the ladder needs two levels for an estimate (dragkit.fsi.io.ladder.levels_for); the
    # benchmark says so before any run, as the CLI would, and writes nothing
    done = subprocess.run([sys.executable, "-m", "benchmarks.fsi_sweep", "--dims", "3",
                           "--levels", "0", "--out", str(tmp_path)], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert "two or more resolutions" in done.stderr and "got [0]" in done.stderr
    assert list(tmp_path.iterdir()) == []

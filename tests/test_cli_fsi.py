"""``dragkit simulate`` on full-model scenes, in-process, against a stand-in driver.

tests/fsi_fake.py replaces dragkit.fsi.control.driver.run (a synthetic bounce with plausible
records); what is checked here is everything around the numerical core: dispatch,
exit codes, --explain, --json, the files of --out, checkpoints and --resume, the
process-pool path. Everything is written under tmp_path.
"""

import csv
import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import fsi_fake
import meshio
import numpy as np
import pytest

from dragkit.cli import main
from dragkit.fsi.io.output import SERIES_COLUMNS

SCENES = Path(__file__).resolve().parents[1] / "scenes"
TESTS = Path(__file__).resolve().parent

SCENE = """
model = "fsi"
dim = 2
title = "fake"
[body]
shape = "circle"
radius = 0.2
rho = 1001.0
G = 5e4
[fluid]
mu = [0.1, 0.01]
rho = 1.0
[container]
kind = "box"
width = 0.8
height = 0.8
[initial]
gap = 0.3
velocity = -0.5
[run]
t_end = 1.2
resolution = 0
frames = [0.3, 0.5, 0.9]
[compare]
reduced = "{reduced}"
"""
JSON_KEYS = {"mu", "h_min", "t_min", "rebound", "unresolved", "restitution", "energy_residual",
             "energy", "steps", "remeshes", "seconds", "status", "message"}


@pytest.fixture
def fake(monkeypatch):
    monkeypatch.setattr("dragkit.cli.simulate_fsi.DRIVER", "fsi_fake:run")
    monkeypatch.setattr(fsi_fake, "FAIL_AT", None)
    monkeypatch.setattr(fsi_fake, "GEOMETRY_TOL", None)
    monkeypatch.setattr(fsi_fake, "CALLS", [])
    return fsi_fake


def scene_file(tmp_path, text=None, name="fake.toml"):
    path = tmp_path / name
    path.write_text(text if text is not None else
                    SCENE.format(reduced=SCENES / "paper-deformable.toml"))
    return str(path)


def run(capsys, *args):
    code = main(["simulate", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("edit, key", [
    (("gap = 0.3", "gap = 0.0"), "initial.gap"),
    (("gap = 0.3", "gap = 0.65"), "container.height"),
    (("width = 0.8", "width = 0.3"), "container.width"),
    (("G = 5e4", "G = -5e4"), "body.G"),
    (("rho = 1001.0", "rho = 0.0"), "body.rho"),
    (("resolution = 0", "resolution = 7"), "run.resolution"),
    (("[compare]", "[effects]\ngravity = 1.0\n[compare]"), "effects.gravity"),
    (("title = \"fake\"", "title = \"fake\"\ncolour = 1"), "colour"),
    (("rho = 1.0", "rho = 0.0\n[effects]\nfluid_inertia = true"), "effects.fluid_inertia"),
    (('model = "fsi"', 'model = "full"'), "model"),
])
def test_bad_scene_exits_2_with_one_line_naming_the_key(capsys, tmp_path, fake, edit, key):
    text = SCENE.format(reduced="x.toml").replace(*edit)
    code, out, err = run(capsys, scene_file(tmp_path, text))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and f"key `{key}`" in err and "fake.toml" in err
    assert "Traceback" not in err and fake.CALLS == []


def test_reduced_model_options_are_refused_for_reduced_scenes(capsys):
    code, _, err = run(capsys, SCENES / "paper-deformable.toml", "--resume")
    assert code == 2 and "--resume applies to full-model scenes" in err


def test_reduced_scenes_may_say_model_reduced(capsys, tmp_path):
    text = 'model = "reduced"\n' + (SCENES / "paper-rigid.toml").read_text()
    code, out, err = run(capsys, scene_file(tmp_path, text, "rigid.toml"), "--json")
    assert code == 0, err
    assert len(json.loads(out)) == 5  # the reduced model, unchanged


def test_explain_lists_the_terms_without_running(capsys, tmp_path, fake):
    code, out, _ = run(capsys, scene_file(tmp_path), "--explain")
    assert code == 0 and fake.CALLS == []
    assert "[ on] elasticity law" in out and "[off] fluid inertia" in out
    assert "not declared  off: quasi-static Stokes" in out and "[ on] numerics" in out
    code, out, _ = run(capsys, scene_file(tmp_path), "--explain", "--json")
    rows = json.loads(out)
    assert {row["term"] for row in rows} >= {"solid inertia", "body force", "fluid viscosity"}


def test_json_has_one_object_per_mu_with_the_issues_keys(capsys, tmp_path, fake):
    code, out, err = run(capsys, scene_file(tmp_path), "--json")
    assert code == 0, err
    rows = json.loads(out)
    assert [row["mu"] for row in rows] == [0.1, 0.01]
    for row in rows:
        assert JSON_KEYS <= set(row)
        assert set(row["energy"]) == {"kinetic", "elastic", "dissipated"}
        assert row["status"] == "ok" and row["unresolved"] is False
        assert row["restitution"] == pytest.approx(fsi_fake.E)
    assert [call["frame_times"] for call in fake.CALLS] == [(0.3, 0.5, 0.9)] * 2
    # without --out, the finished runs are stored beside the scene (for --resume)
    # (and whose parameters the runs of those names are: the owner records; the locks are gone)
    assert sorted(p.name for p in (tmp_path / "fake.checkpoints").iterdir()) == [
        "fake_mu0.01.done", "fake_mu0.01.owner.json", "fake_mu0.1.done",
        "fake_mu0.1.owner.json"]


def test_out_writes_series_frames_profiles_and_figures(capsys, tmp_path, fake):
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, scene_file(tmp_path), "--out", out_dir)
    assert code == 0, err
    run_dir = out_dir / "fake_mu0.1"
    with open(run_dir / "series.csv") as handle:
        rows = [line for line in handle if not line.startswith("#")]
    assert next(csv.reader(rows[:1])) == SERIES_COLUMNS and len(rows) == fsi_fake.STEPS + 2
    index = json.loads((run_dir / "frames.json").read_text())["data"]
    assert [e["t"] for e in index] == pytest.approx([0.3, 0.5, 0.6, 0.9, 1.2])  # + t_min, end
    fluid = meshio.read(run_dir / index[0]["fluid"])
    assert fluid.cells[0].type == "triangle6" and {"velocity", "pressure"} <= set(
        fluid.point_data)
    solid = meshio.read(run_dir / index[0]["solid"])
    assert {"displacement", "velocity"} <= set(solid.point_data)
    root = ET.parse(run_dir / "fake_mu0.1.pvd").getroot()
    datasets = root.findall("./Collection/DataSet")
    assert root.get("type") == "Collection" and len(datasets) == 2 * len(index)
    assert all((run_dir / d.get("file")).is_file() for d in datasets)
    for name in ("profile_h_min.csv", "profile_t0.5.csv"):
        lines = (run_dir / name).read_text().splitlines()
        points = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
        assert lines[0] == "x,z" and tuple(points[0]) == (0.0, 0.0) and points[-1, 0] == 0.0
        assert points[-1, 1] == pytest.approx(0.4)  # the top point: 2 R above the lowest
    for png in ("fig7-velocity.png", "fig8-pressure.png", "fig9-exponent.png"):
        assert (run_dir / png).stat().st_size > 10_000
    assert (out_dir / "fake-fig2-h.png").is_file()
    with open(out_dir / "fake-fig2-distance.csv") as handle:
        table = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    assert [float(row["mu"]) for row in table] == [0.1, 0.01]
    assert all(float(row["sup_distance"]) > 0 for row in table)
    summary = json.loads((out_dir / "fake.json").read_text())
    assert [r["mu"] for r in summary["runs"]] == [0.1, 0.01]
    assert f"wrote {out_dir / 'fake-fig2-h.png'}" in out


def test_numerical_failure_exits_1_keeps_the_checkpoint_and_resume_continues(
        capsys, tmp_path, fake):
    out_dir = tmp_path / "out"
    fake.FAIL_AT = 0.5
    one = SCENE.format(reduced="").replace("mu = [0.1, 0.01]", "mu = 0.1").split("[compare]")[0]
    scene = scene_file(tmp_path, one)
    code, _, err = run(capsys, scene, "--out", out_dir)
    assert code == 1 and "Traceback" not in err
    assert "fake_mu0.1: failed: the step at t = 0.5 did not converge (fake)" in err
    assert "rerun with --resume" in err
    checkpoint = out_dir / "checkpoints" / "fake_mu0.1.ckpt"
    assert json.loads(checkpoint.read_text()) == {"step": 20}  # the last one, t = 0.4
    frames_before = json.loads((out_dir / "fake_mu0.1" / "frames.json").read_text())
    frames_before = frames_before["data"]
    assert [e["t"] for e in frames_before] == [0.3, 0.5]
    fake.FAIL_AT = None
    code, out, err = run(capsys, scene, "--out", out_dir, "--resume", "--json")
    assert code == 0, err
    assert [(c["resume"], c["first"]) for c in fake.CALLS] == [(False, 0), (True, 20)]
    rows = json.loads(out)
    assert all(row["resumed"] and row["steps"] == fsi_fake.STEPS for row in rows)
    index = json.loads((out_dir / "fake_mu0.1" / "frames.json").read_text())["data"]
    assert [e["t"] for e in index] == pytest.approx([0.3, 0.5, 0.6, 0.9, 1.2])  # no repeats
    files = sorted(p.name for p in (out_dir / "fake_mu0.1" / "frames").glob("fluid_*.vtu"))
    assert len(files) == len(index)  # the stale frame past the checkpoint was replaced
    assert not checkpoint.exists()  # finished: the stored result replaces it
    calls = len(fake.CALLS)
    code, out, _ = run(capsys, scene, "--out", out_dir, "--resume", "--json")
    assert code == 0 and len(fake.CALLS) == calls  # reused, nothing run again
    assert all(row["reused"] for row in json.loads(out))


def test_a_damaged_frame_index_is_bad_input_on_resume(tmp_path):
    # json.loads of a damaged frames.json was an internal error of --resume
    from dragkit.errors import InputError
    from dragkit.fsi.io.output import FrameWriter

    (tmp_path / "frames.json").write_bytes(b"\x80 not json")
    with pytest.raises(InputError, match="not a frame index of the run written by dragkit"):
        FrameWriter(tmp_path, "run", resume=True)
    assert (tmp_path / "frames.json").read_bytes() == b"\x80 not json"  # kept


def test_a_reused_run_of_an_older_geometry_tolerance_is_noted(capsys, tmp_path, fake):
    # a result stored under an older rule (here the legacy 1e-2) is reused as it is, and
    # the user is told, with the rule of today (resolution 0: 1e-3); an up-to-date one is not
    one = SCENE.format(reduced="").replace("mu = [0.1, 0.01]", "mu = 0.1").split("[compare]")[0]
    scene = scene_file(tmp_path, one)
    fake.GEOMETRY_TOL = 0.01
    code, _, err = run(capsys, scene, "--json")
    assert code == 0 and "note" not in err  # a new run: nothing to say
    fake.GEOMETRY_TOL = None
    code, out, err = run(capsys, scene, "--resume", "--json")
    assert code == 0 and json.loads(out)[0]["geometry_tol"] == 0.01
    assert err.strip() == (
        "dragkit: note: fake_mu0.1 was reused with the geometry tolerance it began with, 0.01 "
        "of the local gap (the rule for its resolution is now 0.001); rerun it without "
        "--resume for the current rule")
    code, _, err = run(capsys, scene, "--json")
    assert code == 0 and err == ""
    code, _, err = run(capsys, scene, "--resume", "--json")
    assert code == 0 and err == ""


def test_a_failed_driver_exception_is_failure_as_data(capsys, tmp_path, monkeypatch, fake):
    from dragkit.errors import SolverError

    def broken(params, **_):
        raise SolverError("the interface mesh inverted at t = 0.1")

    monkeypatch.setattr(fsi_fake, "run", broken)
    code, _, err = run(capsys, scene_file(tmp_path), "--json")
    assert code == 1 and "SolverError: the interface mesh inverted" in err
    assert "Traceback" not in err


def test_jobs_2_runs_the_viscosities_in_worker_processes(capsys, tmp_path, fake, monkeypatch):
    # the workers import the driver by name: put the stand-in on their path
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(TESTS), os.environ.get(
        "PYTHONPATH", "")]))
    code, out, err = run(capsys, scene_file(tmp_path), "--json", "--jobs", "2")
    assert code == 0, err
    parallel = json.loads(out)
    assert fake.CALLS == []  # nothing ran in this process
    code, out, _ = run(capsys, scene_file(tmp_path, name="serial.toml"), "--json")
    serial = json.loads(out)
    keep = JSON_KEYS - {"seconds"}
    assert [{k: r[k] for k in keep} for r in parallel] == [{k: r[k] for k in keep}
                                                           for r in serial]


@pytest.mark.slow  # ~15 s: a Dask cluster's start and stop
def test_scheduler_runs_the_viscosities_on_dask(capsys, tmp_path, fake):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        code, out, err = run(capsys, scene_file(tmp_path), "--json", "--out", tmp_path / "o",
                             "--scheduler", cluster.scheduler_address)
    assert code == 0, err
    assert [row["mu"] for row in json.loads(out)] == [0.1, 0.01]
    assert len(fake.CALLS) == 2  # in this process's worker threads
    assert (tmp_path / "o" / "fake_mu0.01" / "fake_mu0.01.pvd").is_file()



# --- the real core, on the coarse scene -----------------------------------------------------
class _Interrupt:
    """A progress callback that interrupts the run (like Ctrl-C) after ``steps`` steps."""

    def __init__(self, steps):
        self.steps, self.seen = steps, 0

    def __call__(self, label, t, t_end):
        self.seen += 1
        if self.seen == self.steps:
            raise KeyboardInterrupt


def test_coarse_real_run_writes_everything(capsys, tmp_path):
    pytest.importorskip("dragkit.fsi.control.driver")
    code, out, err = run(capsys, SCENES / "fsi-coarse.toml", "--json", "--out", tmp_path)
    assert code == 0, err
    (row,) = json.loads(out)
    assert JSON_KEYS <= set(row) and row["status"] == "ok" and row["steps"] > 0
    assert row["h_min"] < 0.3 and row["energy_residual"] < 1e-6  # still falling at t = 0.1
    run_dir = tmp_path / "fsi-coarse_mu0.1"
    index = json.loads((run_dir / "frames.json").read_text())["data"]
    assert [e["t"] for e in index] == pytest.approx([0.05, 0.1])  # t_min = t_end here
    fluid = meshio.read(run_dir / index[0]["fluid"])
    assert fluid.point_data["velocity"].shape == (len(fluid.points), 3)
    assert (run_dir / "profile_h_min.csv").read_text().startswith("x,z\n0.0,0.0\n")
    assert (run_dir / "fig7-velocity.png").is_file()


def test_a_gap_below_what_the_ball_mesh_resolves_stops_as_unresolved_in_one_line(
        capsys, tmp_path):
    # a real coarse run started 1e-12 above the wall: its first step cannot resolve the
    # gap (the ball's bottom edge is ~1e-3 wide), a numerical stop with its reason, said once
    text = (SCENES / "fsi-coarse.toml").read_text().replace("gap = 0.3", "gap = 1e-12")
    code, out, err = run(capsys, scene_file(tmp_path, text), "--json")
    assert code == 1 and "Traceback" not in err
    (line,) = err.strip().splitlines()
    assert line.startswith("dragkit: fake_mu0.1: unresolved: the gap h=")
    assert "unresolved: unresolved" not in line and "refine the solid's mesh" in line
    assert line.endswith("rerun with --resume to continue")
    assert json.loads(out)[0]["unresolved"] is True


@pytest.mark.slow  # three coarse runs
def test_real_run_interrupted_and_resumed_is_the_uninterrupted_run(tmp_path):
    pytest.importorskip("dragkit.fsi.control.driver")
    from dragkit.fsi.control import driver
    from dragkit.fsi.io.runs import simulate
    from dragkit.fsi.io.scene import load_scene

    scene = load_scene(SCENES / "fsi-coarse.toml")
    (whole,) = simulate(scene, tmp_path / "a")
    steps = whole.result.steps
    stop = min(driver.CHECKPOINT_STEPS + 2, steps - 1)  # past the first checkpoint
    with pytest.raises(KeyboardInterrupt):
        simulate(scene, tmp_path / "b", progress=_Interrupt(stop))
    assert (tmp_path / "b" / "checkpoints" / "fsi-coarse_mu0.1.ckpt").is_file()
    (resumed,) = simulate(scene, tmp_path / "b", resume=True)
    assert resumed.resumed and resumed.result.steps == steps
    assert resumed.result.h_min == whole.result.h_min  # bit-identical (the driver's promise)
    assert [s.h for s in resumed.result.samples] == [s.h for s in whole.result.samples]


def test_a_scene_declaring_fluid_inertia_runs_it_and_reports_its_energies(capsys, tmp_path):
    pytest.importorskip("dragkit.fsi.control.driver")
    text = (SCENES / "fsi-coarse.toml").read_text()
    scene = tmp_path / "inertia.toml"
    scene.write_text(text.replace("t_end = 0.1", "t_end = 0.04").replace(
        "frames = [0.05, 0.1]", "frames = [0.02]") + "\n[effects]\nfluid_inertia = true\n")
    code, out, err = run(capsys, scene, "--explain")
    assert code == 0 and "rho_f dv/dt with rho_f = 1" in out
    code, out, err = run(capsys, scene, "--json")
    assert code == 0, err
    (row,) = json.loads(out)
    energy = row["energy"]
    assert energy["fluid_kinetic"] > 0 and energy["numerical"] > 0
    assert row["energy_residual"] == pytest.approx(abs(energy["transfer"]) / 15.72, rel=1e-2)

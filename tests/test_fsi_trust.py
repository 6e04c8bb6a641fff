"""Files the full model reads back: no pickle, sealed records, complete checkpoints, one writer.

A crafted ``.done`` pickle must never run; an edited checkpoint or result is bad input,
kept as it is; a run killed at any point and resumed writes the uninterrupted run's files
byte for byte (frames, the ParaView index, figures and their data, series and JSON, but
the fields that time the run); two processes cannot write one run; a rerun of other
parameters under the same name is refused unless forced. The runs are real (the coarse
disk of scenes/fsi-coarse.toml, pushed back by a body force so that it passes its lowest
point within 0.04 s: 53 steps, ~2 s).
"""

import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dragkit.cli import main
from dragkit.errors import IntegrityError
from dragkit.fileio import read_sealed, write_sealed

SCENES = Path(__file__).resolve().parents[1] / "scenes"
# the only fields that may differ: those that time the run, and the two flags of the scene's
# JSON that say how this invocation got it (computed, resumed or reused), not what it is
TIMING = {"seconds", "cost", "resumed", "reused"}


def bounce_scene(directory: Path, name: str = "bounce", G: float = 5e4) -> Path:
    """The coarse test disk, short, with frames, turned back by a body force away from the
    wall (h_min at t ~ 0.008, before the first checkpoint of the kill tests)."""
    text = (SCENES / "fsi-coarse.toml").read_text()
    text = text.replace("t_end = 0.1", "t_end = 0.04").replace(
        "frames = [0.05, 0.1]", "frames = [0.005, 0.02, 0.03]").replace(
        "G = 5e4", f"G = {G!r}")
    path = directory / f"{name}.toml"
    path.write_text(text + "\n[effects]\nbody_force = -60.0\n")
    return path


class Interrupt:
    """progress(label, t, t_end) that stands in for kill -9 after ``steps`` steps."""

    def __init__(self, steps: int):
        self.steps, self.seen = steps, 0

    def __call__(self, label, t, t_end):
        self.seen += 1
        if self.seen == self.steps:
            raise KeyboardInterrupt


def _without_timing(value):
    if isinstance(value, dict):
        return {k: _without_timing(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [_without_timing(v) for v in value]
    return value


def assert_same_outputs(a: Path, b: Path) -> None:
    """Every output file under ``a`` is under ``b`` with the same bytes (JSON: but timing)."""
    files = sorted(p.relative_to(a) for p in a.rglob("*")
                   if p.is_file() and p.relative_to(a).parts[0] != "checkpoints")
    assert files == sorted(p.relative_to(b) for p in b.rglob("*")
                           if p.is_file() and p.relative_to(b).parts[0] != "checkpoints")
    assert any(f.suffix == ".vtu" for f in files) and any(f.suffix == ".pvd" for f in files)
    for name in files:
        left, right = (a / name).read_bytes(), (b / name).read_bytes()
        if name.suffix == ".json":
            assert _without_timing(json.loads(left)) == _without_timing(json.loads(right)), name
        else:
            assert left == right, f"{name} differs"


def test_a_run_killed_three_times_and_resumed_writes_the_uninterrupted_runs_files(
        tmp_path, monkeypatch):
    # Before: the frame at t_min lived in memory only and was lost on resume, and resumed
    # frames were numbered on from the interrupted run's last one.
    from dragkit.fsi.control import driver
    from dragkit.fsi.io.runs import simulate
    from dragkit.fsi.io.scene import load_scene

    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 5)
    scene = load_scene(bounce_scene(tmp_path))
    (whole,) = simulate(scene, tmp_path / "a")
    assert whole.ok and whole.result.rebound and whole.result.t_min < 0.01
    for steps in (12, 9, 14):  # kills after the minimum, between checkpoints
        with pytest.raises(KeyboardInterrupt):
            simulate(scene, tmp_path / "b", resume=True, progress=Interrupt(steps))
    (resumed,) = simulate(scene, tmp_path / "b", resume=True)
    assert resumed.resumed and resumed.result.steps == whole.result.steps
    main(["simulate", str(scene.path), "--out", str(tmp_path / "a"), "--resume", "--json"])
    main(["simulate", str(scene.path), "--out", str(tmp_path / "b"), "--resume", "--json"])
    index = tmp_path / "b" / "bounce_mu0.1" / "frames.json"
    frames = json.loads(index.read_text())["data"]
    assert any(e["t"] == pytest.approx(whole.result.samples[
        int(np.argmin([s.h for s in whole.result.samples]))].t) for e in frames)
    assert_same_outputs(tmp_path / "a", tmp_path / "b")


@pytest.mark.slow  # ~30 s: four dragkit processes, three of them killed with SIGKILL
def test_kill_9_at_random_points_then_resume_is_byte_identical(tmp_path):
    scene = bounce_scene(tmp_path)
    command = [sys.executable, "-m", "dragkit.cli", "simulate", str(scene), "--json", "--resume"]
    assert subprocess.run([*command, "--out", str(tmp_path / "a")], capture_output=True,
                          timeout=600).returncode == 0
    rng = np.random.default_rng(20261224)
    for delay in rng.uniform(2.0, 3.5, size=3):  # imports take ~1.5 s, the run ~2 s
        process = subprocess.Popen([*command, "--out", str(tmp_path / "b")],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        process.send_signal(signal.SIGKILL)
        process.wait()
    done = subprocess.run([*command, "--out", str(tmp_path / "b")], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert_same_outputs(tmp_path / "a", tmp_path / "b")


class _RunsCode:
    """A pickle that would create ``marker`` when unpickled."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.mkdir, (str(self.marker),))


def test_a_crafted_pickle_done_file_is_never_unpickled(capsys, tmp_path):
    # Before: worker.py called pickle.loads on OUT/checkpoints/RUN.done with --resume, and
    # this file ran its command. Now it is ignored with a one-line note and the run redone.
    scene = bounce_scene(tmp_path)
    marker = tmp_path / "code-ran"
    done = tmp_path / "out" / "checkpoints" / "bounce_mu0.1.done"
    done.parent.mkdir(parents=True)
    done.write_bytes(pickle.dumps(_RunsCode(marker)))
    code = main(["simulate", str(scene), "--out", str(tmp_path / "out"), "--resume", "--json"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert not marker.exists()
    assert "older dragkit (a pickle); it is not read" in err
    assert done.read_bytes()[:4] == b"PK\x03\x04"  # the redone run's sealed record


def test_an_edited_result_is_bad_input_and_kept(capsys, tmp_path):
    scene = bounce_scene(tmp_path)
    out = tmp_path / "out"
    assert main(["simulate", str(scene), "--out", str(out), "--json"]) == 0
    done = out / "checkpoints" / "bounce_mu0.1.done"
    with np.load(done) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    meta["restitution"] = 1.5  # a "better" rebound
    arrays["meta"] = np.array(json.dumps(meta))
    with open(done, "wb") as handle:
        np.savez(handle, **arrays)
    edited = done.read_bytes()
    capsys.readouterr()
    code = main(["simulate", str(scene), "--out", str(out), "--resume", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and str(done) in err and "fails its sha256 check" in err
    assert len(err.strip().splitlines()) == 1
    assert done.read_bytes() == edited


def test_sealed_records_refuse_objects_and_any_change(tmp_path):
    path = tmp_path / "record.npz"
    write_sealed(path, {"x": 1.0}, {"a": np.arange(3.0)})
    assert read_sealed(path, "record")[0] == {"x": 1.0}
    with pytest.raises(TypeError, match="Python objects"):
        write_sealed(path, {}, {"a": np.array([{}], dtype=object)})
    raw = bytearray(path.read_bytes())
    raw[raw.index(b"\x00\x00\x00\x00\x00\x00\xf0?")] ^= 1  # a flipped bit in a = 1.0
    path.write_bytes(bytes(raw))
    with pytest.raises(IntegrityError):
        read_sealed(path, "record")


def test_a_nan_state_checkpoint_is_refused_at_once(tmp_path, monkeypatch):
    # Before: an empty "Exception:" after 10 s of a run from a NaN state; a truncated state
    # gave a broadcast error. Both sealed as dragkit would: the checks are on the content.
    read, write = read_sealed, write_sealed
    from dragkit.fsi.control import driver
    from dragkit.fsi.io.scene import load_scene

    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 5)
    (params,) = load_scene(bounce_scene(tmp_path)).parameters
    path = tmp_path / "run.ckpt"
    with pytest.raises(KeyboardInterrupt):
        driver.run(params, checkpoint=path, progress=lambda t: (_ for _ in ()).throw(
            KeyboardInterrupt) if t > 0.01 else None)
    meta, arrays = read(path, "checkpoint")
    for broken, message in [({"y": arrays["y"] * np.nan}, "not finite"),
                            ({"y": arrays["y"][:-3], "v": arrays["v"][:-3],
                              "a": arrays["a"][:-3]}, "unknowns")]:
        write(path, meta, {**arrays, **broken})
        with pytest.raises(IntegrityError, match=message):
            driver.run(params, checkpoint=path, resume=True)


def _holder(lock: Path) -> subprocess.Popen:
    """Another process holding ``lock`` until it is killed."""
    code = ("import sys, time; from dragkit.lockfile import hold\n"
            f"with hold({str(lock)!r}, 'test'):\n"
            "    print('held', flush=True); time.sleep(600)\n")
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == "held"
    return process


def test_a_run_held_by_another_process_is_refused_naming_it_until_it_is_gone(capsys,
                                                                              tmp_path):
    scene = bounce_scene(tmp_path)
    out = tmp_path / "out"
    holder = _holder(out / "checkpoints" / "bounce_mu0.1.lock")
    try:
        code = main(["simulate", str(scene), "--out", str(out), "--json"])
        err = capsys.readouterr().err
        assert code == 2 and f"process {holder.pid} on" in err
        assert not (out / "bounce_mu0.1").exists()  # refused before any work
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # its holder killed, the lock is stale (this host, no such process): taken over
    assert main(["simulate", str(scene), "--out", str(out), "--json"]) == 0
    assert not (out / "checkpoints" / "bounce_mu0.1.lock").exists()


def test_two_concurrent_runs_of_one_name_cannot_both_write(tmp_path):
    # the first process runs ~5 s (the coarse disk falling to t = 0.3); the second starts
    # once the first holds the lock, and is refused while the first still runs
    scene = tmp_path / "bounce.toml"
    scene.write_text((SCENES / "fsi-coarse.toml").read_text().replace("t_end = 0.1",
                                                                      "t_end = 0.3"))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "dragkit.cli", "simulate", str(scene), "--json",
               "--out", str(out)]
    first = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True)
    lock = out / "checkpoints" / "bounce_mu0.1.lock"
    deadline = time.monotonic() + 60
    while not lock.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert lock.exists(), first.stderr.read() if first.poll() is not None else "no lock"
    second = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert first.poll() is None, "the first run ended before the second was refused"
    assert second.returncode == 2, second.stderr
    assert f"is being written by process {first.pid} on" in second.stderr
    assert first.wait(timeout=300) == 0, first.stderr.read()


def test_a_run_of_other_parameters_under_the_same_name_is_refused_unless_forced(capsys,
                                                                                 tmp_path):
    # Before: two scenes of one name (G = 5e4 and 6e4) into one --out both exited 0, the
    # second replacing the first's files.
    out = tmp_path / "out"
    first, second = tmp_path / "a", tmp_path / "b"
    first.mkdir(), second.mkdir()
    assert main(["simulate", str(bounce_scene(first)), "--out", str(out), "--json"]) == 0
    run_json = (out / "bounce_mu0.1" / "run.json").read_text()
    capsys.readouterr()
    other = bounce_scene(second, G=6e4)
    for extra in ([], ["--resume"]):
        code = main(["simulate", str(other), "--out", str(out), "--json", *extra])
        err = capsys.readouterr().err
        assert code == 2 and "other parameters" in err and "--force" in err
        assert (out / "bounce_mu0.1" / "run.json").read_text() == run_json
    assert main(["simulate", str(other), "--out", str(out), "--json", "--force"]) == 0
    assert json.loads((out / "bounce_mu0.1" / "run.json").read_text())["parameters"]["G"] == 6e4


def test_a_shipped_scene_by_name_keeps_its_checkpoints_in_the_working_folder(tmp_path,
                                                                             monkeypatch):
    from dragkit.fsi.io.runs import checkpoint_dir
    from dragkit.fsi.io.scene import load_scene
    from dragkit.shipped import by_name

    monkeypatch.chdir(tmp_path)
    scene = load_scene(by_name("fsi-coarse", "scenes"))
    assert checkpoint_dir(scene, None) == tmp_path / "fsi-coarse.checkpoints"
    mine = tmp_path / "mine"
    mine.mkdir()
    own = load_scene(bounce_scene(mine))
    assert checkpoint_dir(own, None) == mine / "bounce.checkpoints"  # beside the scene


def test_the_stored_result_carries_every_field_of_a_run_result(tmp_path):
    from dataclasses import fields

    from dragkit.fsi.control import result_file
    from dragkit.fsi.control.records import RunResult

    stored = {"parameters", "samples", "profile_at_h_min", "profiles", *result_file._SCALARS}
    assert {f.name for f in fields(RunResult)} == stored


def test_a_frame_index_never_names_the_files_it_deletes(tmp_path):
    # the writer deletes the files of stale frames: a crafted index naming another file
    # (here a file outside the run) must not make it delete that file
    from dragkit.fsi.control.records import Frame
    from dragkit.fsi.io.output import FrameWriter

    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    # sealed as dragkit would (a deliberate forger can recompute a sha256): the names in it
    # are still never used
    from dragkit.fileio import write_sealed_json

    write_sealed_json(run_dir / "frames.json",
                      [{"t": 0.5, "index": 0, "fluid": "../precious.txt",
                        "solid": "../precious.txt", "interface": "../precious.txt"}])
    writer = FrameWriter(run_dir, "run", resume=True)
    assert writer.entries[0]["fluid"] == "frames/fluid_0000.vtu"
    # one P2 triangle for the fluid and the solid: frame 0 again replaces the stale entry
    points = np.array([[0, 1, 0, 0.5, 0.5, 0], [0, 0, 1, 0, 0.5, 0.5]], dtype=float)
    cells = np.arange(6).reshape(6, 1)
    writer(Frame(t=0.5, fluid_points=points, fluid_cells=cells, velocity=points,
                 pressure=points[0], solid_points=points, solid_cells=cells,
                 displacement=points, solid_velocity=points, interface=points[:, :3],
                 index=0))
    assert victim.read_text() == "keep me"
    assert (run_dir / "frames" / "fluid_0000.vtu").is_file()


def test_a_run_result_says_success_for_ok_only():
    # as scipy.integrate's results do (issue 31: one record shape)
    from dataclasses import replace

    from conftest import PAPER_RUN

    from dragkit.fsi.io.worker import _failed

    failed = _failed(PAPER_RUN, "why", 0.0)
    assert not failed.success and replace(failed, status="ok").success
    assert not replace(failed, status="unresolved").success


def test_an_edited_frame_index_fails_its_seal_and_is_kept(tmp_path):
    from dragkit.fileio import write_sealed_json
    from dragkit.fsi.io.output import FrameWriter

    index = tmp_path / "frames.json"
    write_sealed_json(index, [{"t": 0.5, "index": 0}])
    edited = index.read_text().replace("0.5", "0.25")
    index.write_text(edited)
    with pytest.raises(IntegrityError, match="fails its sha256 check"):
        FrameWriter(tmp_path, "run", resume=True)
    assert index.read_text() == edited

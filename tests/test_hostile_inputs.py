"""The hostile newcomer's inputs (issue 33): each one a clean refusal or a result.

Before each fix the case below was an internal error, a MemoryError or a silent late
failure; ``benchmarks/bad_inputs.py`` runs the same cases in fresh processes under time
and memory limits.
"""

import subprocess
import sys
from pathlib import Path

import pytest

from dragkit.cli import main

SCENES = Path(__file__).resolve().parents[1] / "scenes"
COARSE = (SCENES / "fsi-coarse.toml").read_text()


def run(capsys, *args):
    code = main([*map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, *args, key: str | None = None) -> str:
    """Run the CLI; assert exit 2 with one line (naming ``key``); return the line."""
    code, out, err = run(capsys, *args)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    if key is not None:
        assert f"key `{key}`" in err, err
    return err


@pytest.mark.parametrize("old, new, key", [
    ("velocity = -0.5", "velocity = -1e300", "initial.velocity"),  # ZeroDivisionError
    ("mu = [0.1]", "mu = [1e-320]", "fluid.mu"),  # "Factor is exactly singular"
    ("G = 5e4", "G = 5e4\nnu = 0.4999999999999", "body.nu"),  # crawled at dt 5e-6
])
def test_extreme_full_model_parameters_are_refused_by_key(capsys, tmp_path, old, new, key):
    scene = tmp_path / "s.toml"
    scene.write_text(COARSE.replace(old, new))
    refused(capsys, "simulate", scene, key=key)


def test_the_driver_refuses_them_too(tmp_path):
    # one validation path: the API's FSIParameters get the scene's checks
    import dataclasses

    from dragkit.fsi.control import driver
    from dragkit.fsi.control.validate import ParameterError
    from dragkit.fsi.io.scene import load_scene

    (params,) = load_scene(SCENES / "fsi-coarse.toml").parameters
    for field, value in [("velocity0", -1e300), ("mu", 1e-320), ("nu", 0.4999999999999)]:
        with pytest.raises(ParameterError) as problem:
            driver.run(dataclasses.replace(params, **{field: value}))
        assert problem.value.field == field


def test_a_scene_name_too_long_for_its_run_files_is_refused(capsys, tmp_path):
    scene = tmp_path / ("a" * 250 + ".toml")  # ENAMETOOLONG at the checkpoint before
    scene.write_text(COARSE)
    assert "rename the file" in refused(capsys, "simulate", scene)


def test_a_missing_compare_scene_is_named_before_the_run(capsys, tmp_path, monkeypatch):
    # before: reported after the whole run, with no key
    scene = tmp_path / "s.toml"
    scene.write_text(COARSE + '\n[compare]\nreduced = "nonexistent.toml"\n')
    monkeypatch.setattr("dragkit.fsi.io.runs.simulate", None)  # any run would fail loudly
    refused(capsys, "simulate", scene, key="compare.reduced")


def test_a_scene_with_a_utf8_byte_order_mark_reads(capsys, tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_bytes(b"\xef\xbb\xbf" + COARSE.encode())  # "Invalid statement" before
    code, out, err = run(capsys, "simulate", scene, "--explain")
    assert code == 0, err


@pytest.mark.parametrize("args", [
    ["simulate", "/dev/zero"],  # MemoryError after 18 s before: the guard read st_size = 0
    ["drag", "--dim", "3", "--body", "profile", "--file", "/dev/zero", "--h", "0.01"],
])
def test_an_endless_file_is_read_up_to_its_bound_only(capsys, args):
    assert "more than" in refused(capsys, *args)


def test_load_scene_refuses_dev_zero():
    from dragkit.errors import SpecError
    from dragkit.scenes import load_scene

    with pytest.raises(SpecError, match="more than 16 MiB"):
        load_scene("/dev/zero")


def test_a_vacuum_run_writes_its_files_without_a_fluid_frame(capsys, tmp_path):
    # before: the empty fluid VTU could not be read back by meshio ("need at least one array
    # to concatenate") when the figures were drawn
    scene = tmp_path / "vacuum.toml"
    scene.write_text(COARSE.replace("mu = [0.1]", "mu = [0.0]"))
    code, out, err = run(capsys, "simulate", scene, "--out", tmp_path / "out", "--json")
    assert code == 0, err
    run_dir = tmp_path / "out" / "vacuum_mu0"
    assert not list((run_dir / "frames").glob("fluid_*")) and list(run_dir.glob("*.pvd"))
    assert (run_dir / "fig7-velocity.png").is_file()
    assert 'name="fluid"' not in next(run_dir.glob("*.pvd")).read_text()


def test_stdout_on_a_full_device_is_one_line_and_exit_1():
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "dragkit.cli", "lubrication", "--dim",
                               "3", "--body", "sphere", "--h", "0.01"], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 1, done.stderr
    assert done.stderr.strip() == ("dragkit: error: input/output failed on the output "
                                   "(stdout): No space left on device")


def test_an_unwritable_vtu_is_refused_before_the_solve(capsys, monkeypatch):
    # /sys refuses new files even to root; the error came after the solve before
    monkeypatch.setattr("dragkit.drag_solver.drag", None)
    assert "cannot write into '/sys'" in refused(capsys, "drag", "--dim", "3", "--h", "0.01",
                                                 "--vtu", "/sys/x.vtu")


def test_an_unwritable_checkpoint_folder_is_refused_before_any_work(tmp_path, monkeypatch):
    from dragkit.errors import InputError
    from dragkit.fsi.io import runs
    from dragkit.fsi.io.scene import load_scene

    scene = load_scene(SCENES / "fsi-coarse.toml")
    monkeypatch.setattr(runs, "checkpoint_dir", lambda scene, out: Path("/sys/x.checkpoints"))
    monkeypatch.setattr(runs, "run_task", None)  # any work would fail loudly
    with pytest.raises(InputError, match="cannot write the checkpoints into /sys"):
        runs.simulate(scene)


@pytest.mark.slow  # ~20 s: MINRES on 2.2e4 unknowns
def test_minres_meets_the_flux_balance_at_n3(capsys):
    # before: "the discrete flux balance fails by 4.2e-10" at N = 3, h = 0.01; Brenner's
    # series (dragkit.reference.brenner_drag) is the exact value
    import json

    from dragkit.reference import brenner_drag

    code, out, err = run(capsys, "drag", "--dim", "3", "--h", "0.01", "--solver", "minres",
                         "--method", "fem", "--json")
    assert code == 0, err
    (row,) = json.loads(out)
    exact = brenner_drag(0.01, 1.0)
    assert abs(row["D"] - exact) <= row["error_estimate"]


def test_a_table_query_of_many_gaps_is_evaluated_in_bounded_memory(monkeypatch):
    # before: load_table('sphere') on 1e8 gaps ended in a MemoryError (every temporary of
    # the spline at full size); now the memory beyond the result is a few chunks
    import tracemalloc

    import numpy as np

    from dragkit.tables import interpolant, load_table

    table = load_table("sphere")
    lo, hi = table.h_range
    h = np.geomspace(lo, hi, 2_000_000)
    expected = table(h[::1000])
    tracemalloc.start()
    D = table(h)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < D.nbytes + 64 * interpolant.CHUNK * 8  # the result + a few dozen chunks
    np.testing.assert_array_equal(D[::1000], expected)  # chunks change no value
    whole = table.partials(h[:100])
    monkeypatch.setattr(interpolant, "CHUNK", 7)  # chunk edges anywhere: the same values
    for chunked, unchunked in zip(table.partials(h[:100]), whole):
        np.testing.assert_array_equal(chunked, unchunked)


def _sphere_table(directory, h):
    """A synthetic sphere table of Brenner's exact drags (dragkit.reference) at gaps h."""
    import numpy as np
    from conftest import write_synthetic_table

    from dragkit.geometry import Sphere
    from dragkit.reference import brenner_drag
    from dragkit.tables.families import ListFamily

    D = np.array([brenner_drag(x) for x in h])[:, None]
    return write_synthetic_table(directory, "sphere", h, [0.0], D, dim=3,
                                 family=ListFamily(((0.0, Sphere(1.0)),)))


def test_fit_refuses_a_table_with_a_failed_point_as_load_table_does(capsys, tmp_path):
    # before: `fit --h-max` left the failed point out of its column without a word
    import hashlib
    import json

    import numpy as np

    path = _sphere_table(tmp_path, np.geomspace(1e-4, 10.0, 41))
    lines = path.read_text().splitlines(keepends=True)
    header = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    column = lines[header].strip().split(",").index("D")
    cells = lines[header + 1].rstrip("\n").split(",")
    cells[column] = "nan"
    lines[header + 1] = ",".join(cells) + "\n"
    path.write_text("".join(lines))
    meta = json.loads(path.with_suffix(".json").read_text())
    meta["csv"]["sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()  # "vouched for"
    path.with_suffix(".json").write_text(json.dumps(meta))
    for extra in ([], ["--h-max", "0.01"]):
        assert "no positive finite D" in refused(capsys, "fit", path, *extra)


def test_fit_notes_a_window_above_the_near_contact_range(capsys, tmp_path):
    # before: a fit over h = 0.01 ... 0.04 was shown as the near-contact law, without a word;
    # the sphere's window is h <= 0.03 R (dragkit.tables.fit.WINDOW_FACTOR x R)
    import numpy as np

    path = _sphere_table(tmp_path, np.geomspace(0.04, 10.0, 21))
    code, out, err = run(capsys, "fit", path)
    assert code == 0, err
    assert "above the near-contact window h <= 0.03" in err
    near = _sphere_table(tmp_path / "near", np.geomspace(1e-4, 10.0, 41))
    code, out, err = run(capsys, "fit", near)
    assert code == 0 and err == ""


def test_progress_bars_are_drawn_on_a_terminal_only(capsys):
    # before: `dragkit table` drew its bar on a non-terminal stderr (a log file, a pipe)
    from dragkit.cli.common import ProgressBar

    with ProgressBar(False, "points") as bar:
        for done in range(4):
            bar(done, 3)
    assert capsys.readouterr().err == ""  # pytest's stderr is not a terminal


def test_the_reduced_table_names_the_turn_not_a_rebound(capsys):
    # before: paper-rigid's table showed a "t_rebound" beside rebound = False; the time is
    # the first resolved minimum of h (dragkit.ode.diagnostics), where the shell turns
    code, out, err = run(capsys, "simulate", "paper-rigid")
    assert code == 0, err
    header = out.splitlines()[1].split()
    assert "t_turn" in header and "t_rebound" not in header
    assert "t_turn: the first resolved minimum of h" in out


@pytest.mark.parametrize("scale", [5e307, 1e-320])
def test_a_profile_of_no_representable_size_is_refused(capsys, tmp_path, scale):
    # before: "`dydx` must contain only finite values" / "data must be finite" from the spline
    import numpy as np

    theta = np.linspace(-np.pi / 2, np.pi / 2, 200)
    points = tmp_path / "p.csv"
    rows = "".join(f"{scale * np.cos(t):.17g},{scale * (1 + np.sin(t)):.17g}\n" for t in theta)
    points.write_text("x,z\n" + rows)
    assert "a profile must span" in refused(capsys, "drag", "--dim", "3", "--body", "profile",
                                            "--file", points, "--h", "0.01")


def test_drag_streams_each_row_as_its_h_finishes(capsys, monkeypatch):
    # before: nothing was printed until every h was done; here the second h fails, and the
    # first one's row is out already
    import dragkit.drag_solver
    from dragkit.errors import SolverError

    real, calls = dragkit.drag_solver.drag, []

    def second_fails(*args, **kwargs):
        calls.append(args)
        if len(calls) == 2:
            raise SolverError("the second h fails")
        return real(*args, **kwargs)

    monkeypatch.setattr(dragkit.drag_solver, "drag", second_fails)
    code, out, err = run(capsys, "drag", "--dim", "3", "--h", "1", "--h", "0.5")
    assert code == 1 and "the second h fails" in err
    header, first = out.splitlines()[1:3]
    assert header.split()[0] == "h" and first.split()[0] == "1"

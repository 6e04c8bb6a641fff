"""`dragkit drag` in-process: JSON shape, table output, exit codes, output files."""

import json

import meshio
import pytest

from dragkit.cli import main
from dragkit.reference import brenner_drag, jeffrey_onishi_drag


def run(capsys, *args):
    code = main(["drag", *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_has_one_object_per_h(capsys):
    code, out, err = run(capsys, "--dim", "3", "--h", "0.1", "--h", "1", "--rtol", "1e-4",
                         "--json")
    assert code == 0, err
    rows = json.loads(out)
    assert [row["h"] for row in rows] == [0.1, 1.0]
    for row in rows:
        assert {"h", "D", "D_check", "error_estimate", "dofs", "seconds"} <= set(row)
        assert isinstance(row["dofs"], int) and row["converged"]
        assert abs(row["D"] - brenner_drag(row["h"])) <= row["error_estimate"]


def test_readable_table(capsys):
    code, out, _ = run(capsys, "--dim", "2", "--body", "sphere", "--radius", "2", "--h", "0.5",
                       "--rtol", "1e-3")
    assert code == 0
    header, line = out.strip().splitlines()[1:3]
    assert header.split()[:3] == ["h", "D", "+-"]
    D = float(line.split()[1])
    # the cylinder of radius 2 at h = 0.5 is the unit cylinder at h/R = 0.25 (N = 2: D scale-free)
    assert abs(D / jeffrey_onishi_drag(0.25) - 1) < 1e-3


def test_power_body(capsys):
    code, out, err = run(capsys, "--dim", "3", "--body", "power", "--alpha", "2", "--h", "0.05",
                         "--rtol", "1e-3", "--json")
    assert code == 0, err
    row = json.loads(out)[0]
    assert row["body"] == {"kind": "power", "alpha": 2.0, "gamma": 0.5, "width": 0.5}


def test_solution_and_mesh_files(capsys, tmp_path):
    vtu, msh = tmp_path / "out" / "s.vtu", tmp_path / "out" / "m.msh"
    (tmp_path / "out").mkdir()  # an output file goes into an existing directory (README)
    code, _, err = run(capsys, "--dim", "3", "--h", "0.2", "--rtol", "1e-3", "--vtu", str(vtu),
                       "--mesh-out", str(msh))
    assert code == 0, err
    solution = meshio.read(vtu)
    assert {"velocity", "pressure"} <= set(solution.point_data)
    mesh = meshio.read(msh)
    assert {"wall", "body", "axis", "outer"} <= set(mesh.field_data)
    assert not list(tmp_path.glob("out/.*"))  # no temporary files left behind


def test_several_h_number_the_output_files(capsys, tmp_path):
    vtu = tmp_path / "s.vtu"
    code, _, _ = run(capsys, "--dim", "2", "--h", "0.5", "--h", "1", "--rtol", "1e-3",
                     "--vtu", str(vtu))
    assert code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s-h0.5.vtu", "s-h1.vtu"]


@pytest.mark.parametrize("args", [
    ["--dim", "3", "--h", "0"], ["--dim", "3", "--h", "-1"], ["--dim", "3", "--h", "nan"],
    ["--dim", "4", "--h", "0.1"], ["--dim", "3", "--h", "0.1", "--rtol", "0"],
    ["--dim", "3", "--h", "0.1", "--rtol", "0.5"], ["--dim", "3", "--body", "cube", "--h", "1"],
    ["--dim", "3", "--body", "power", "--h", "0.1"],
    ["--dim", "3", "--body", "power", "--alpha", "-1", "--h", "0.1"],
    ["--dim", "3", "--body", "power", "--alpha", "1", "--gamma", "0", "--h", "0.1"],
    ["--dim", "3", "--body", "power", "--alpha", "1", "--width", "-2", "--h", "0.1"],
    ["--dim", "3", "--radius", "0", "--h", "0.1"], ["--dim", "3", "--alpha", "2", "--h", "0.1"],
    ["--dim", "3", "--h", "0.1", "--vtu", "out.png"], ["--dim", "3"], ["--h", "0.1"],
    ["--dim", "3", "--h", "abc"],
])
def test_bad_input_gives_one_line_and_exit_2(capsys, args):
    code, out, err = run(capsys, *args)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dragkit: error: "), err
    assert "Traceback" not in err


def test_resource_failure_exits_1(capsys, monkeypatch):
    # the prediction refuses this request at once (test_cli_bad_input.py); switched off, the
    # solver's own guard still reports the missed rtol after coarsening the ladder to fit
    monkeypatch.setattr("dragkit.limits.check_reachable", lambda *args: None)
    code, out, err = run(capsys, "--dim", "3", "--h", "0.01", "--rtol", "1e-8",
                         "--max-unknowns", "30000", "--json")
    assert code == 1
    assert json.loads(out)[0]["converged"] is False  # the result is still printed
    assert "not converged" in err


def test_help_is_fast_and_lazy():
    import subprocess
    import sys

    # `dragkit --help` must not import the FEM stack (scikit-fem, gmsh) nor the solver.
    code = ("import sys; from dragkit.cli import main; main(['--help']); "
            "heavy = [m for m in ('skfem', 'gmsh', 'dragkit.drag_solver') if m in sys.modules]; "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)

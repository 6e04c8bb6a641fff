"""The new bodies on the command line: options, one-line refusals (exit 2), in-process."""

import json

import numpy as np
import pytest

from dragkit.cli import main


def circle_csv(path, n=33, rows=None):
    t = np.linspace(-np.pi / 2, np.pi / 2, n)
    x, z = np.cos(t), 1 + np.sin(t)
    x[0] = x[-1] = z[0] = 0.0
    lines = ["# a sphere of radius 1, sampled uniformly in angle", "x,z"]
    lines += rows if rows is not None else [f"{a!r},{b!r}" for a, b in zip(x.tolist(), z.tolist())]
    path.write_text("\n".join(lines) + "\n")
    return path


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def bad_profile(tmp_path, name, rows):
    return str(circle_csv(tmp_path / f"{name}.csv", rows=rows))


BAD = {
    "semi-axis": (["--body", "spheroid", "--a", "0", "--b", "1"], "expected a finite number > 0"),
    "spheroid needs b": (["--body", "spheroid", "--a", "1"], "needs --b"),
    "stray option": (["--body", "sphere", "--r-edge", "0.1"], "--r-edge applies to --body flat"),
    "edge radius": (["--body", "flat", "--r-edge", "-0.1"], "expected a finite number > 0"),
    "profile needs a file": (["--body", "profile"], "needs --file"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_shape_options_exit_2_with_one_line(capsys, case):
    options, message = BAD[case]
    code, out, err = run(capsys, "drag", "--dim", "3", *options, "--h", "0.1")
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


BAD_FILES = {
    "missing column": (["x,y", "0,0", "1,1", "0,2"], "missing z"),
    "too few points": (["0,0", "1,1", "0,2"], "at least 4 points"),
    "nan": (["0,0", "0.5,0.2", "nan,1", "0.5,1.8", "0,2"], "point 2 (x=nan"),
    "unsorted": (["0,0", "0.9,0.3", "0.3,0.02", "1,1", "0,2"], "not single-valued near the wall"),
    "self-intersecting": (["0,0", "1,0.2", "1.2,1", "0.2,0.5", "1.5,0.6", "0,2"],
                          "intersects itself"),
    "below off the lower surface": (["0,0", "0.5,0.2", "1,1", "0.9,-0.1", "0,2"],
                                    "not on the lower surface"),
    "not a number": (["0,0", "0.5,oops", "1,1", "0,2"], "expected two numbers"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_profile_files_exit_2_naming_the_problem(capsys, tmp_path, case):
    rows, message = BAD_FILES[case]
    if rows[0].startswith("x,"):
        path = tmp_path / "p.csv"
        path.write_text("\n".join(rows) + "\n")
    else:
        path = bad_profile(tmp_path, "p", rows)
    for command in (["drag", "--dim", "3", "--h", "0.1"], ["lubrication", "--dim", "2", "--h",
                                                           "0.1"]):
        code, out, err = run(capsys, *command, "--body", "profile", "--file", str(path))
        assert code == 2 and out == "", err
        assert message in err and err.count("\n") == 1 and "p.csv" in err


def test_lubrication_of_the_new_bodies(capsys, tmp_path):
    code, out, _ = run(capsys, "lubrication", "--dim", "3", "--body", "flat", "--a", "0.5",
                       "--r-edge", "0.1", "--h", "1e-6", "--json")
    row = json.loads(out)[0]
    assert code == 0
    # Stefan: 3 pi a^4 / (2 h^3); the edge adds O(sqrt(r_edge h)/a)
    assert row["closed_form"] == "Stefan" and row["exponent"] == -3.0
    assert 0 < row["rel_diff"] < 3e-3
    code, out, _ = run(capsys, "lubrication", "--dim", "3", "--body", "spheroid", "--a", "1",
                       "--b", "0.5", "--h", "1e-6", "--json")
    row = json.loads(out)[0]
    assert row["gamma"] == 0.25 and abs(row["rel_diff"]) < 1e-4  # a sphere of radius a^2/b
    path = circle_csv(tmp_path / "c.csv", n=65)
    code, out, _ = run(capsys, "lubrication", "--dim", "3", "--body", "profile", "--file",
                       str(path), "--h", "1e-3", "--json")
    row = json.loads(out)[0]
    assert abs(row["gamma"] - 0.5) < 2e-4 and row["body"]["kind"] == "profile"


def test_drag_of_a_profile_with_vtu_and_mesh_output(capsys, tmp_path):
    path = circle_csv(tmp_path / "ball.csv", n=65)
    code, out, err = run(capsys, "drag", "--dim", "3", "--body", "profile", "--file", str(path),
                         "--h", "0.1", "--rtol", "1e-3", "--json", "--vtu",
                         str(tmp_path / "s.vtu"), "--mesh-out", str(tmp_path / "m.msh"))
    assert code == 0, err
    row = json.loads(out)[0]
    assert row["body"]["kind"] == "profile" and row["body"]["name"] == "ball"
    assert len(row["body"]["x"]) == 65 and row["converged"]
    assert 0 < row["sampling_error"] < 1e-3 * row["D"]
    assert (tmp_path / "s.vtu").stat().st_size > 0 and (tmp_path / "m.msh").stat().st_size > 0


@pytest.mark.slow
def test_list_table_of_profile_snapshots(capsys, tmp_path):
    # snapshots ordered by xi, as the full model writes them: files relative to the spec
    circle_csv(tmp_path / "snap-0.csv", n=33)
    t = np.linspace(-np.pi / 2, np.pi / 2, 33)
    x, z = 1.2 * np.cos(t), 0.8 * (1 + np.sin(t))  # a flattened (oblate) snapshot
    x[0] = x[-1] = z[0] = 0.0
    circle_csv(tmp_path / "snap-1.csv", rows=[f"{a!r},{b!r}" for a, b in zip(x.tolist(),
                                                                               z.tolist())])
    spec = tmp_path / "snaps.toml"
    spec.write_text('name = "snaps"\ndim = 3\nrtol = 1e-2\n[family]\nkind = "list"\n'
                    '[[family.bodies]]\nxi = 0.0\nkind = "profile"\nfile = "snap-0.csv"\n'
                    '[[family.bodies]]\nxi = 1.0\nkind = "profile"\nfile = "snap-1.csv"\n'
                    '[grid]\nh = [0.3]\n')
    code, out, err = run(capsys, "table", str(spec), "--out", str(tmp_path / "out"), "-q")
    assert code == 0, err
    lines = (tmp_path / "out" / "snaps.csv").read_text().splitlines()
    assert lines[0].startswith("h,xi,D") and len(lines) == 3

"""Bad input on every numeric option of every command: exit 2 with one line, before any FEM.

Issue 11's table of misbehaving inputs, each case, and then a systematic sweep: every
option whose type is the shared :class:`dragkit.cli.common.Number` gets non-finite,
negative, zero, huge, tiny and non-numeric values. A value that must be refused exits 2
with one ``dragkit: error:`` line naming what was expected; an extreme but valid value
may instead go on, and then must reach the FEM (stubbed here: the "SENTINEL" failure),
or finish cleanly with finite numbers. Nothing here runs a solve.
"""

import json
import subprocess
import sys
from pathlib import Path

import click
import pytest

from dragkit.cli import cli, main
from dragkit.cli.common import Number

ROOT = Path(__file__).resolve().parent.parent
D1 = str(ROOT / "tables" / "d1.csv")
DRAGKIT = str(Path(sys.executable).with_name("dragkit"))


pytestmark = pytest.mark.usefixtures("no_fem")  # conftest: the FEM raises SentinelError


def run(capsys, *args):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def assert_refused(code, out, err, *fragments):
    lines = err.strip().splitlines()
    assert code == 2, (code, err)
    assert len(lines) == 1 and lines[0].startswith("dragkit: error: "), err
    assert "Traceback" not in err and "internal error" not in err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


# --- the table of issue 11 -------------------------------------------------------------
@pytest.mark.parametrize("args, fragments", [
    (["convergence", "--dim", "3", "--h", "0.01", "--base-size", "-1"], ["--base-size", "> 0"]),
    (["convergence", "--dim", "3", "--h", "0.01", "--base-size", "1e-9"],
     ["unknowns", "before meshing"]),
    (["convergence", "--dim", "3", "--h", "0.01", "--base-size", "0"], ["--base-size"]),
    (["drag", "--dim", "3", "--h", "1e-300"], ["1e-07 <= h/R", "1e-300"]),
    (["drag", "--dim", "3", "--h", "1e300"], ["h/R <= 10000"]),
    (["drag", "--dim", "3", "--h", "1e20"], ["h/R <= 10000"]),
    (["drag", "--dim", "2", "--h", "100"], ["h/R <= 10"]),
    (["drag", "--dim", "3", "--h", "1e-15"], ["1e-07 <= h/R"]),
    (["drag", "--dim", "3", "--h", "0.01", "--rtol", "1e-15"], ["--rtol", ">= 1e-10"]),
    (["drag", "--dim", "3", "--h", "0.01", "--rtol", "1e-10", "--method", "fem"],
     ["max_unknowns", "reachable"]),  # the FEM's ladder (auto's BEM reaches it)
    (["drag", "--dim", "3", "--h", "0.01", "--rtol", "1e-8", "--max-unknowns", "30000"],
     ["predicted", "rtol >= 1e-05 is reachable"]),
    (["drag", "--dim", "3", "--body", "power", "--alpha", "1e6", "--h", "0.01"],
     ["alpha=1e+06", "under- or overflow"]),
    (["drag", "--dim", "3", "--h", "0.01", "--max-unknowns", "-5"], ["--max-unknowns"]),
    (["drag", "--dim", "3", "--h", "0.01", "--h", "1e300"], ["1e+300"]),  # before the 1st solve
    (["fit", D1, "--h-max", "-1"], ["--h-max", "> 0"]),
    (["fit", D1, "--h-max", "1e-9"], ["holds 0 gaps", "give h_max >= 2.15443e-05"]),
    (["fit", "tables"], ["directory"]),
    (["fit", "/nonexistent/t.csv"], ["no such file", "shipped: cylinder, d1, sphere"]),
    (["fit", str(ROOT / "tables" / "d1.toml")], ["expected a .csv file"]),
    (["drag", "--dim", "3", "--h", "0.01", "--vtu", "/nonexistent/dir/x.vtu"],
     ["does not exist", "mkdir"]),
    (["drag", "--dim", "3", "--h", "0.01", "--mesh-out", "/nonexistent/dir/x.msh"],
     ["does not exist"]),
    # both were internal errors (a TypeError; extrapolate's ValueError after the solves)
    (["convergence", "--scene", str(ROOT / "scenes" / "fsi-coarse.toml")],
     ["full-model scene", "bench_fsi_convergence.py"]),
    (["convergence", "--dim", "3", "--body", "spheroid", "--a", "1", "--b", "0.5", "--h",
      "0.01", "--levels", "2"], ["give at least 3"]),
])
def test_issue_cases_are_refused_at_once(capsys, args, fragments):
    assert_refused(*run(capsys, *args), *fragments)
    assert not Path("/nonexistent").exists()


@pytest.mark.parametrize("command", [
    ["simulate", str(ROOT / "scenes" / "fsi-coarse.toml")],
    ["simulate", str(ROOT / "scenes" / "paper-rigid.toml")],
    ["table", str(ROOT / "tables" / "d1.toml")],
    ["calibrate", str(ROOT / "scenes" / "fsi-coarse.toml")],
    ["compare", "--dim", "3", "--h-min", "0.01", "--h-max", "0.1"],
    ["convergence", "--dim", "3", "--h", "0.01"],
    ["figure", "drag-exponents"],
])
def test_an_out_directory_that_cannot_be_made_is_refused_before_any_work(
        capsys, tmp_path, command):
    # under a file: mkdir fails on every platform; simulate, table and calibrate used to
    # fail at their first file, after the work, with an internal error
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    assert_refused(*run(capsys, *command, "--out", blocked / "sub"),
                   "--out", "cannot write into the directory")


def test_fit_on_a_table_too_small_for_a_fit_says_why(capsys, tmp_path):
    from dragkit.tables.io import write_csv, write_provenance

    rows = [{"h": h, "xi": xi, "D": 1.0 / h, "error_estimate": 1e-6 / h, "converged": True}
            for xi in (0.0, 1.0) for h in (0.01, 0.02)]
    csv = tmp_path / "four.csv"
    digest = write_csv(csv, rows)
    write_provenance(csv.with_suffix(".json"), {"name": "four", "csv": {"sha256": digest},
                                                "fit": {"columns": [None, None]}})
    assert_refused(*run(capsys, "fit", csv), "a fit needs 3 gaps per xi", "at most 2")


@pytest.mark.parametrize("args", [[], ["figure"]])
def test_a_bare_group_prints_usage_and_commands_on_stderr_with_exit_2(capsys, args):
    code, out, err = run(capsys, *args)
    assert code == 2 and out == ""
    assert err.startswith("Usage: dragkit") and "Commands:" in err
    assert len(err.splitlines()) > 3  # the help, not one `error:` line


def test_help_still_goes_to_stdout_with_exit_0(capsys):
    for args in (["--help"], ["figure", "--help"]):
        code, out, err = run(capsys, *args)
        assert code == 0 and "Commands:" in out and err == ""


def test_closed_pipe_ends_quietly_with_141():
    # the reader is gone before the command writes: EPIPE on the first write
    process = subprocess.Popen([DRAGKIT, "lubrication", "--dim", "3", "--alpha", "1", "--h",
                                "1e-3", "--json"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, env=_env())
    process.stdout.close()
    err = process.stderr.read()
    assert process.wait(timeout=60) == 141 and err == b""


def _env():
    import os

    return {**os.environ, "PYTHONPATH": str(ROOT)}


def test_duplicated_not_converged_prefix_is_gone(capsys, monkeypatch, tmp_path):
    from types import SimpleNamespace

    from dragkit.cli import table

    built = SimpleNamespace(
        report=SimpleNamespace(damaged=[], total=1, computed=1, reused=0, wall_seconds=0.1),
        fits=[], csv_path=tmp_path / "t.csv", json_path=tmp_path / "t.json",
        problems=[{"xi": 0.0, "h": 0.01, "failed": False,
                   "message": "not converged: estimated relative error 2e-6 > rtol 1e-6"}])
    table._report(built, as_json=False)
    err = capsys.readouterr().err
    assert err.count("not converged") == 1 and "xi=0 h=0.01: not converged: estimated" in err


# --- the systematic sweep ----------------------------------------------------------------
def _commands():
    """(path, click command) of every leaf command, groups expanded."""
    context = click.Context(cli)
    for name in cli.list_commands(context):
        command = cli.get_command(context, name)
        if isinstance(command, click.Group):
            for sub in command.list_commands(context):
                yield f"{name} {sub}", command.get_command(context, sub)
        else:
            yield name, command


def _options(numeric=False):
    return [(path, param) for path, command in _commands() for param in command.params
            if isinstance(param, click.Option)
            and (not numeric or isinstance(param.type, Number))]


def test_every_numeric_option_uses_the_shared_type():
    loose = [(path, param.name) for path, param in _options()
             if isinstance(param.type, click.types.FloatParamType | click.types.IntParamType
                           | click.types.FloatRange | click.types.IntRange)]
    assert not loose, f"numeric options without dragkit.cli.common.Number: {loose}"
    assert len(_options(numeric=True)) >= 25


def _context(path, option, tmp_path):
    """A valid command line for `path` in which `option VALUE` is the only unusual part."""
    out = str(tmp_path / "out")
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "t"\ndim = 3\nrtol = 1e-3\n[family]\nkind = "linear"\nalpha0 = 1.0\n'
                    '[grid]\nxi = [0.0]\nh = [0.1]\n')
    power = ["--body", "power"] + ([] if option == "--alpha" else ["--alpha", "1"])
    base = {
        "drag": ["drag", "--dim", "3", "--h", "0.01"],
        "compare": ["compare", "--dim", "3", "--out", out]
                   + (["--h-min", "0.01"] if option != "--h-min" else [])
                   + (["--h-max", "0.1"] if option != "--h-max" else []),
        "convergence": ["convergence", "--dim", "3", "--no-rtol-study"]
                       + (["--h", "0.01"] if option != "--h" else []),
        "lubrication": ["lubrication", "--dim", "3"] + (["--h", "0.01"] if option != "--h"
                                                        else []),
        "figure drag-exponents": ["figure", "drag-exponents", "--out", out],
        "table": ["table", str(spec), "--out", out, "-q"],
        "fit": ["fit", D1],
        "simulate": ["simulate", "fsi-coarse", "--json"],
        # a reduced-model scene: calibrate refuses it (exit 2) once the options have parsed
        "calibrate": ["calibrate", str(Path(__file__).parents[1] / "scenes" / "paper-rigid.toml"),
                      "--out", out, "--without-fsi"],
    }[path]
    if option in ("--alpha", "--gamma", "--width"):
        base += power
    if path == "lubrication" and option == "--radius":
        base += ["--body", "sphere"]
    if path == "lubrication" and option == "--h":
        base += ["--alpha", "1"]
    return base


BAD = ["nan", "inf", "-inf", "-1", "0", "abc", "", "1e-", "0x10"]
EXTREME = ["1e300", "1e-300", "2.5", "1e6"]


@pytest.mark.parametrize("path, param", _options(numeric=True),
                         ids=lambda x: getattr(x, "name", x))
def test_every_numeric_option_refuses_bad_values_and_survives_extremes(
        capsys, tmp_path, path, param):
    option = max(param.opts, key=len)
    base = _context(path, option, tmp_path)
    for value in BAD:
        code, out, err = run(capsys, *base, option, value)
        assert_refused(code, out, err, option)
    for value in EXTREME:
        code, out, err = run(capsys, *base, option, value)
        assert "Traceback" not in err and "internal error" not in err, (option, value, err)
        if code == 2:
            assert_refused(code, out, err)
        elif code == 1:  # valid, and stopped only by the stubbed FEM
            assert "SENTINEL" in err, (option, value, err)
        else:
            assert code == 0, (option, value, code, err)
            assert not {"nan", "inf"} & set(out.replace(",", " ").split()), (option, value, out)
            if "--json" in base:
                json.loads(out)


def test_table_through_a_closed_pipe_keeps_the_table(tmp_path):
    # `dragkit table SPEC | head -1`: the table files are written before anything is printed
    spec = tmp_path / "one.toml"
    spec.write_text('name = "one"\ndim = 3\nrtol = 1e-3\n[family]\nkind = "list"\n'
                    'bodies = [{ xi = 0.0, kind = "sphere" }]\n[grid]\nh = [0.2]\n')
    process = subprocess.Popen([DRAGKIT, "table", str(spec), "--out", str(tmp_path), "-q"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env())
    process.stdout.close()
    err = process.stderr.read()
    assert process.wait(timeout=300) == 141 and err == b""
    from dragkit.tables.io import read_table

    assert len(read_table(tmp_path / "one.csv")) == 1  # complete and hash-checked

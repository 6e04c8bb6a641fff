"""dragkit calibrate: the mode-shape drag table, the law verdict, the derived scene, the CLI.

FEM solves are few and coarse here (two table points at rtol 1e-3); the whole pipeline on
a real grid is the slow test at the end and benchmarks/calibrate_paper.py.
"""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import RHO, G, R  # the paper's §4.2 ball

from dragkit.calibrate import ball_mode, reduce_mode
from dragkit.calibrate.family import energy_bound, mode_family, snapshot_family, write_spec
from dragkit.calibrate.law import fit_law, linearity
from dragkit.calibrate.model_comparison import derived_scene_text
from dragkit.cli import main
from dragkit.errors import InputError
from dragkit.fsi.io.scene import load_scene as load_fsi_scene

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def reduction():
    return reduce_mode(ball_mode(2, R, RHO, G, resolution=0))


def test_mode_table_points_are_within_rtol(reduction, tmp_path):
    from dragkit.reference import jeffrey_onishi_drag
    from dragkit.tables import build_table, load_spec, read_table

    xi = energy_bound(reduction, 0.5)
    family = mode_family(reduction, [0.0, xi])
    spec = load_spec(write_spec(tmp_path / "mode.toml", "mode", 2, family, [0.05], rtol=1e-3))
    assert [spec.family(v).params() for v in spec.xi] == [b.params() for _, b in family]
    built = build_table(spec, tmp_path)
    table = read_table(built.csv_path)
    D, error = table["D"], table["error_estimate"]
    assert not built.problems and all(table["converged"])
    assert np.all(error <= 1e-3 * D)
    # xi = 0 is the undeformed disk: Jeffrey & Onishi's exact cylinder drag (dragkit.reference)
    # within the point's own estimate (FEM + the spline through the mesh's surface nodes)
    assert abs(D[0] - jeffrey_onishi_drag(0.05, R)) <= error[0]
    assert D[1] > D[0] * (1 + 1e-2)  # the flattened bottom drags more at the same gap


def _grid(n_h):
    h, xi = np.meshgrid(np.geomspace(1e-5, 0.3, n_h), np.linspace(-5e-3, 5e-3, 5))
    return h.ravel(), xi.ravel()


def test_paper_law_fit_recovers_its_constants_and_residuals():
    # exact values of the paper's law (§4.1): the fit must return c1, c2, c3 to rounding
    h, xi = _grid(9)
    D = 0.1 * h ** (-20.0 * xi - 1.5) + 7.4
    fit = fit_law(h, xi, D, 1e-6 * D, "paper-N2")
    assert (fit.c1, fit.c2, fit.c3) == pytest.approx((0.1, 20.0, 7.4), rel=1e-8)
    assert fit.rel_residual_max < 1e-10
    assert fit_law(h, xi, D, 1e-6 * D, "analogue-N3").rel_residual_max > 0.1
    relative = fit_law(h, xi, D, 1e-6 * D, "paper-N2", weighting="relative")
    assert (relative.c1, relative.c2, relative.c3) == pytest.approx((0.1, 20.0, 7.4), rel=1e-8)


def test_law_fit_standard_errors_cover_the_scatter_of_a_misfit():
    # a law that misfits (a prefactor change, not an exponent): c2's standard error, scaled by
    # chi2_dof, covers c2's scatter under a 5 % noise on the FEM weights (measured: c2 = 5.50,
    # se 0.39, scatter 0.016) and stays a fraction of c2. (On a real mode table the FEM
    # estimates changed more than this and c2 moved by 4 se: the README reports both
    # weightings for that reason.)
    h, xi = _grid(9)
    D = (1 + 30 * xi) ** 1.5 * 3.0 * h**-1.5 + 10.0
    rng = np.random.default_rng(0)
    c2 = [fit_law(h, xi, D, 1e-5 * D * rng.uniform(0.95, 1.05, D.size), "paper-N2").c2
          for _ in range(8)]
    fit = fit_law(h, xi, D, 1e-5 * D, "paper-N2")
    assert fit.chi2_dof > 1e3 and 0 < fit.c2_se < 0.1 * fit.c2
    assert np.std(c2) < fit.c2_se
    with pytest.raises(InputError, match="weighting"):
        fit_law(h, xi, D, 1e-5 * D, "paper-N2", weighting="sigma")


def test_linearity_separates_an_exponent_law_from_a_prefactor_law():
    h, xi = _grid(6)
    exponent = linearity(h, xi, 0.1 * h ** (-20.0 * xi - 1.5), 1e-8 * np.ones_like(h))
    assert all(row["linear_within_fem_error"] for row in exponent)
    assert [row["c2_local"] for row in exponent] == pytest.approx([20.0] * 6, rel=1e-6)
    # a smooth flattening changes the prefactor, not the exponent: log D = log C(xi) - 1.5 log h
    prefactor = linearity(h, xi, (1 + 30 * xi) ** 1.5 * h**-1.5, 1e-8 * np.ones_like(h))
    # so c2(h) = -(d log D/d xi) / log h = 45 / |log h| is no constant (quadratic in xi: the
    # slope at 0 carries the cubic term, 0.6 % here)
    slopes = [-row["c2_local"] * np.log(row["h"]) for row in prefactor]
    assert slopes == pytest.approx([45.0] * 6, rel=1e-2)
    assert not any(row["linear_within_fem_error"] for row in prefactor)  # log(1 + 30 xi)


def test_derived_scene_runs_and_keeps_its_energy_identity(reduction, tmp_path):
    # The scene exactly as calibrate writes it (M, m, k from the coarse ball), driven here by
    # the shipped cylinder table (R = 1, one xi) instead of a computed one, to stay fast.
    from dragkit.ode import simulate
    from dragkit.scenes import load_scene

    for suffix in (".csv", ".json"):
        shutil.copyfile(ROOT / "tables" / f"cylinder{suffix}", tmp_path / f"cylinder{suffix}")
    fsi = load_fsi_scene(ROOT / "scenes" / "fsi-paper.toml").parameters[0]
    text = derived_scene_text(reduction, "cylinder.csv", fsi, [0.1, 0.01], "derived")
    for declared in ("spring = true", "shape_coupling = true", "farfield = false",
                     "body_force = 0.0"):
        assert declared in text
    path = tmp_path / "derived.toml"
    path.write_text(text)
    scene = load_scene(path)
    assert scene.problems[0].M == reduction.M and scene.problems[0].k == reduction.k
    for run in simulate(scene):
        assert run.success and run.h_min > 0
        assert run.energy_residual < 1e-6  # Proposition 3.1 at rtol 1e-8


def test_an_empty_snapshot_set_is_refused(reduction):
    with pytest.raises(InputError, match="no interface snapshots"):
        snapshot_family(reduction, [])


def test_snapshots_are_labelled_by_xi_twins_dropped_and_dimples_kept(reduction):
    from dragkit.calibrate.family import Snapshot

    mode = reduction.mode

    def snap(t, xi_b, dimple=0.0):
        x, z = mode.profile(xi_b)
        z = z + dimple * (np.exp(-(x / 0.01) ** 2) - 1.0)  # a dimple: lowest point off the axis
        return Snapshot(mu=0.1, t=t, xi_b=xi_b, x=x, z=z)

    broken = snap(0.7, 1.2e-2)
    broken.z[3] = np.nan  # no valid profile: dropped with a note
    snaps = [snap(0.1, 0.0), snap(0.2, 1e-9), snap(0.6, 4e-3), snap(0.65, 8e-3, dimple=1e-3),
             broken]
    family, notes = snapshot_family(reduction, snaps)
    assert [xi for xi, _ in family] == pytest.approx(
        [0.0, reduction.xi_per_xi_b * 4e-3, reduction.xi_per_xi_b * 8e-3])
    assert [body.lowest_x > 0 for _, body in family] == [False, False, True]
    assert len(notes) == 1 and "fsi_mu0.1_t0.7" in notes[0] and "not finite" in notes[0]


def _scene(tmp_path, old="", new=""):
    text = (ROOT / "scenes" / "fsi-paper.toml").read_text()
    text = text.replace("resolution = 1", "resolution = 0").replace(old, new)
    path = tmp_path / "ball.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("old, new, message", [
    ('model = "fsi"\n', "", "full-model scene"),
    ('shape = "circle"', 'shape = "square"', "needs a ball"),
])
def test_cli_refuses_a_scene_without_a_ball(tmp_path, capsys, old, new, message):
    code = main(["calibrate", str(_scene(tmp_path, old, new)), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


@pytest.fixture
def fake_driver(monkeypatch):
    import calibrate_fake

    monkeypatch.setattr(calibrate_fake, "KEEP_PROFILES", True)
    return calibrate_fake


def test_cli_refuses_runs_without_interfaces(tmp_path, capsys, fake_driver, monkeypatch):
    monkeypatch.setattr(fake_driver, "KEEP_PROFILES", False)
    code = main(["calibrate", str(_scene(tmp_path)), "--out", str(tmp_path / "o"),
                 "--driver", "calibrate_fake:run"])
    err = capsys.readouterr().err
    assert code == 2 and "no interface snapshots" in err and len(err.strip().splitlines()) == 1


def test_fsi_level_takes_the_ladder_runs_of_that_level(tmp_path, fake_driver, monkeypatch):
    # the sweep's ladders label their runs by level (_rK); calibrating at a level must run
    # (or reuse) exactly those, not the scene's single runs under the plain label
    from dragkit.calibrate import calibrate

    monkeypatch.setattr(fake_driver, "KEEP_PROFILES", False)
    out = tmp_path / "o"
    with pytest.raises(InputError, match="no interface snapshots"):
        calibrate(_scene(tmp_path), out, driver="calibrate_fake:run", fsi_level=1)
    assert sorted(p.name for p in (out / "fsi").iterdir() if p.is_dir() and
                  p.name != "checkpoints") == ["ball_mu0.1_r1"]


@pytest.mark.parametrize("level", [4, -1, 1.0, True])
def test_a_bad_fsi_level_is_refused_before_any_work(tmp_path, level):
    from dragkit.calibrate import calibrate

    with pytest.raises(InputError, match="`fsi_level` must be a ladder level 0 ... 3"):
        calibrate(_scene(tmp_path), tmp_path / "o", fsi_level=level)
    assert not (tmp_path / "o").exists()


def test_cli_without_a_driver_fails_with_the_reason(tmp_path, capsys):
    code = main(["calibrate", str(_scene(tmp_path)), "--out", str(tmp_path / "o"),
                 "--driver", "no_such_module:run"])
    err = capsys.readouterr().err
    assert code == 1 and "--without-fsi" in err


@pytest.mark.slow
def test_cli_end_to_end_with_a_stand_in_full_model(tmp_path, capsys, fake_driver):
    out = tmp_path / "out"
    code = main(["calibrate", str(_scene(tmp_path)), "--out", str(out), "--n-h", "5",
                 "--n-xi", "3", "--rtol", "1e-3", "--driver", "calibrate_fake:run", "--json",
                 "--paper-scene", str(ROOT / "scenes" / "paper-deformable.toml")])
    [summary] = json.loads(capsys.readouterr().out)
    assert code == 0 and summary["unconverged"] == {"mode": 0, "snapshots": 0}
    models = {(row["model"], row["mu"]) for row in summary["comparison"]}
    assert models == {(model, 0.1) for model in ("fsi", "derived", "derived-shapes", "paper")}
    for row in summary["comparison"]:  # the derived scenes on computed tables: Prop. 3.1
        assert row["status"] == "ok" and row["energy_residual"] < 1e-6, row
    for name in ("modal.json", "law.json", "comparison.csv", "ball-derived.toml",
                 "ball-derived-shapes.toml",
                 "ball-fig2-three-models.png", "curves/fsi_mu0.1.csv"):
        assert (out / name).is_file(), name


def test_a_member_with_a_failed_drag_is_dropped_with_a_note(reduction, tmp_path, monkeypatch):
    # a snapshot whose outline could not be meshed at one gap ("curved cells are inverted")
    # has no D there, and a D(h, xi) table needs every point: the member goes, the rest stays
    import dragkit.tables as tables
    from dragkit.calibrate import pipeline

    family = mode_family(reduction, [-1e-3, 0.0, 1e-3])
    asked = []

    def build_table(spec, folder, **_):
        asked.append(list(spec.xi))
        problems = [{"failed": True, "h": 0.05, "xi": -1e-3,
                     "message": "SolverError: 1 curved cells are inverted"}] * (len(asked) == 1)
        return type("Built", (), {"csv_path": tmp_path / "t.csv", "json_path": tmp_path / "t.json",
                                  "problems": problems})

    monkeypatch.setattr(tables, "build_table", build_table)
    monkeypatch.setattr(tables, "read_table", lambda path: dict.fromkeys(
        ("h", "xi", "D", "error_estimate"), np.ones(1)))
    monkeypatch.setattr(pipeline, "verdict", lambda columns: {})
    report = pipeline.Calibration(reduction=reduction)
    scene = type("Scene", (), {"name": "s", "parameters": [type("P", (), {"dim": 2})]})
    pipeline._table(report, scene, tmp_path, "snapshots", family, [0.05], 1e-3, 1, None)
    assert asked == [[-1e-3, 0.0, 1e-3], [0.0, 1e-3]]
    assert report.notes == ["snapshots member mode_xi-0.001 (xi = -0.001) dropped: a drag "
                            "failed (SolverError: 1 curved cells are inverted)"]

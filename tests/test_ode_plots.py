"""Plotting of reduced-model runs: files appear, are PNG, stay small; drawn from the CSV files."""

import numpy as np
import pytest

from dragkit.ode import paper_problem, simulate
from dragkit.ode.exact import hit_and_stick
from dragkit.ode.output import write_runs
from dragkit.plots.rebound import figure_rebound, plot_runs, read_runs


def runs(c2, out_dir):
    """The runs' CSV files, as ``dragkit simulate --out`` writes them (the plots' only input)."""
    results = simulate([paper_problem(mu, c2=c2, rtol=1e-6) for mu in (1e-1, 1e-3)])
    return write_runs(results, out_dir, f"c2-{c2:g}", "test")


def test_figure_rebound_writes_a_small_png(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    data = tmp_path / "data"
    path = figure_rebound(runs(0.0, data), runs(20.0, data), tmp_path / "fig.png",
                          references={"H(t)": (t, hit_and_stick(t, 0.3, -0.5))})
    png = path.read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(png) < 300_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "fig.png"]  # no temp file


def test_plot_runs_writes_a_png(tmp_path):
    path = plot_runs(runs(20.0, tmp_path), tmp_path / "sub" / "h.png", title="deformable")
    assert path.is_file() and path.stat().st_size > 10_000


def test_the_files_carry_what_the_figure_needs(tmp_path):
    files = runs(20.0, tmp_path)
    first = read_runs(files)[0]
    assert first.mu == 0.1 and first.h0 == 0.3 and first.t_rebound is not None
    assert first.t[0] == 0.0 and first.h[0] == 0.3  # the accepted steps from t = 0


def _three_models(folder, monkeypatch, curves):
    """The first axes of plot_three_models over a full-model bounce and ``curves``
    ({model: (h on t in [0, 0.6], metadata)})."""
    from dragkit.fileio import write_csv_table
    from dragkit.plots import calibration

    t = np.linspace(0.0, 1.0, 51)
    write_csv_table(folder / "fsi_mu0.1.csv", {"t": t, "h": 0.3 - 0.29 * np.sin(np.pi * t)},
                    {"model": "fsi"})
    stop = np.linspace(0.0, 0.6, 50)
    for model, (h, meta) in curves.items():
        write_csv_table(folder / f"{model}_mu0.1.csv", {"t": stop, "h": h(stop)},
                        {"model": model} | meta)
    drawn = {}
    monkeypatch.setattr(calibration, "save_png",
                        lambda figure, path: drawn.setdefault("figure", figure) and path)
    calibration.plot_three_models(folder, folder / "fig.png")
    return drawn["figure"].axes[0]


def test_fig2_three_models_floors_a_run_that_reached_the_wall(tmp_path, monkeypatch):
    # a derived model that reached the wall (h -> 1e-300) must not squash the panel to 1e-300
    from dragkit.plots import calibration

    ax = _three_models(tmp_path, monkeypatch, {"derived": (
        lambda t: 0.3 * np.exp(-t * 1150.0), {"outcome": "failed"})})  # down to ~1e-300
    assert ax.get_ylim()[0] == pytest.approx(0.01 / calibration.FLOOR_BELOW, rel=1e-9)
    assert ax.get_xlim() == (0.0, 1.0)  # the full model's end, not the contact's
    assert "reaches the wall" in ax.get_legend().get_texts()[1].get_text()


def test_fig2_three_models_says_where_a_solver_gave_up(tmp_path, monkeypatch):
    # a failed run that ended short of the wall (LSODA gave up at h ~ 1e-27, as the derived
    # N = 3 shell does) is floored and marked like a contact, but labelled for what it is; a
    # run stopped by the contact test is at the wall whatever its last accepted step
    from dragkit.plots import calibration

    ax = _three_models(tmp_path, monkeypatch, {
        "derived": (lambda t: 0.3 * np.exp(-t * 170.0), {"outcome": "failed", "stop": "wall"}),
        "derived-shapes": (lambda t: 0.3 * np.exp(-t * 102.0), {"outcome": "failed"})})
    labels = [text.get_text() for text in ax.get_legend().get_texts()]
    assert labels[1].endswith("(mode shapes) (reaches the wall)"), labels
    assert labels[2].endswith("(solver gave up, h = 8e-28)"), labels
    assert ax.get_ylim()[0] == pytest.approx(0.01 / calibration.FLOOR_BELOW, rel=1e-9)

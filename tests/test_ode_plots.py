"""Plotting of reduced-model runs: files appear, are PNG, stay small; nothing is computed."""

import numpy as np

from dragkit.ode import paper_problem, simulate
from dragkit.ode.exact import hit_and_stick
from dragkit.plots.rebound import figure_rebound, plot_runs


def runs(c2):
    return simulate([paper_problem(mu, c2=c2, rtol=1e-6) for mu in (1e-1, 1e-3)])


def test_figure_rebound_writes_a_small_png(tmp_path):
    t = np.linspace(0.0, 2.0, 201)
    path = figure_rebound(runs(0.0), runs(20.0), tmp_path / "fig.png",
                          references={"H(t)": (t, hit_and_stick(t, 0.3, -0.5))})
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) < 300_000
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]  # no temp file left


def test_plot_runs_writes_a_png(tmp_path):
    path = plot_runs(runs(20.0), tmp_path / "sub" / "h.png", title="deformable")
    assert path.is_file() and path.stat().st_size > 10_000

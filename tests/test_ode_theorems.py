"""The paper's §3 results on the §4.1 runs: Theorem 3.2 (rigid shell), Theorem 3.3 (deformable),
the energy identity (EE) of Prop. 3.1, and the work the integrator needs for them.

The runs are the shipped scenes (scenes/paper-*.toml: mu = 1e-1 ... 1e-5, rtol 1e-8).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from dragkit.ode import paper_problem, simulate, solve
from dragkit.ode.exact import free_oscillator, hit_and_stick
from dragkit.scenes import load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"
H0, HDOT0, K, M, m = 0.3, -0.5, 1e4, 1.0, 8.2
T0 = -H0 / HDOT0  # 0.6: the hit-and-stick contact time


@pytest.fixture(scope="module")
def runs():
    return {name: simulate(load_scene(SCENES / f"paper-{name}.toml"))
            for name in ("rigid", "deformable")}


def rate(mus, distances) -> float:
    """Observed order p in distance ~ mu^p (log-log least squares)."""
    return float(np.polyfit(np.log(mus), np.log(distances), 1)[0])


def test_rigid_shell_tends_to_hit_and_stick_before_t0(runs):
    """Theorem 3.2 (i): sup_[0, t0] |h_mu - H| -> 0, H = max(0, h0 + hdot0 t).

    Measured (mu = 1e-1 ... 1e-5): 9.12e-3, 1.08e-3, 1.19e-4, 1.24e-5, 1.25e-6, order 0.97.
    """
    mus, distances = [], []
    for result in runs["rigid"]:
        t = np.union1d(np.linspace(0.0, T0, 3001), result.t[result.t <= T0])
        h = result.sample(t)["h"]
        mus.append(result.mu)
        distances.append(np.max(np.abs(h - hit_and_stick(t, H0, HDOT0))))
    assert np.all(np.diff(distances) < 0), distances
    order = rate(mus, distances)
    assert 0.8 < order < 1.2, f"sup|h - H| ~ mu^{order:.2f}; distances {distances}"


def test_rigid_shell_spring_tends_to_the_free_oscillator_after_t0(runs):
    """Theorem 3.2 (iii): on [t0, t0 + 0.5] (~2.8 periods of w = sqrt(k/m)) xi_mu tends to
    (-hdot0/w) sin(w (t - t0)); the shell stays stuck (h < sup_[0,t0] |h - H|).

    Measured sup |xi_mu - xi|: 8.92e-3, 9.41e-4, 9.40e-5, 9.39e-6, 9.26e-7 (amplitude 1.43e-2),
    order 1.00.
    """
    mus, distances = [], []
    window = np.linspace(T0, T0 + 0.5, 4001)
    for result in runs["rigid"]:
        xi = result.sample(window)["xi"]
        mus.append(result.mu)
        distances.append(np.max(np.abs(xi - free_oscillator(window, H0, HDOT0, K, m))))
        assert not result.rebound
    assert np.all(np.diff(distances) < 0), distances
    order = rate(mus, distances)
    assert 0.8 < order < 1.2, f"sup|xi - xi_free| ~ mu^{order:.2f}; distances {distances}"
    assert distances[-1] < 1e-4 * 0.5 / math.sqrt(K / m)


def test_deformable_shell_rebounds_as_mu_goes_to_zero(runs):
    """Theorem 3.3: h_mu(T) stays away from 0 for T > t0 as mu -> 0 (here it even grows).

    Measured h_mu(1.0): 0.0857, 0.1156, 0.1223, 0.1254, 0.1272; h_mu(2.0): 0.335 ... 0.557.
    """
    at_one = [float(r.sample([1.0])["h"][0]) for r in runs["deformable"]]
    assert min(at_one) > 0.08 and np.all(np.diff(at_one) > 0), at_one
    assert all(r.rebound for r in runs["deformable"])
    rigid_at_one = [float(r.sample([1.0])["h"][0]) for r in runs["rigid"]]
    assert max(rigid_at_one[1:]) < 1e-3  # the rigid shell does not leave


def test_shell_kinetic_energy_is_lost_in_the_limit(runs):
    """§4.1: the fraction M/(M + m) of the energy (the shell's) is dissipated as mu -> 0.

    Measured dissipated fractions (deformable): 0.718, 0.198, 0.118, 0.1097, 0.1088.
    """
    last = runs["deformable"][-1]
    assert last.dissipated_fraction == pytest.approx(M / (M + m), rel=2e-3)
    assert runs["rigid"][-1].dissipated_fraction == pytest.approx(M / (M + m), rel=2e-3)


@pytest.mark.parametrize("c2", [0.0, 20.0], ids=["rigid", "deformable"])
@pytest.mark.parametrize("mu", [1e-1, 1e-3, 1e-5])
def test_energy_identity_at_rtol_1e_10(c2, mu):
    """F(t) + 2 a mu int D hd^2 = F(0) (Prop. 3.1, (EE)) to <= 1e-8 relative at rtol 1e-10.

    Measured: rigid 4.3e-9, 5.9e-9, 8.3e-9; deformable 1.4e-10, 4.1e-10, 5.3e-10.
    """
    result = solve(paper_problem(mu, c2=c2, rtol=1e-10))
    assert result.status == 0
    assert result.energy_residual <= 1e-8


@pytest.mark.parametrize("name, nfev, njev", [("rigid", 14_000, 1_000),
                                              ("deformable", 7_500, 250)])
def test_work_bounds_for_the_paper_scenes(runs, name, nfev, njev):
    """rtol 1e-8, LSODA with the analytic Jacobian. Measured maxima over mu = 1e-1 ... 1e-5:
    rigid nfev 11121, njev 737; deformable nfev 5747, njev 151.
    """
    for result in runs[name]:
        assert result.work["nfev"] < nfev, (result.mu, result.work)
        assert result.work["njev"] < njev, (result.mu, result.work)
        assert result.energy_residual < 1e-6  # measured <= 1.1e-7 at rtol 1e-8


def test_minimum_gap_and_rebound_instant_are_pinned(runs):
    """Values at mu = 1e-3 from an rtol 1e-12 run (bench_ode reference); rtol 1e-8 agrees to
    the measured errors 6e-8 (rigid) and 5e-7 (deformable) in h_min."""
    rigid, deformable = runs["rigid"][2], runs["deformable"][2]
    assert rigid.mu == deformable.mu == 1e-3
    assert rigid.h_min == pytest.approx(5.292933e-10, rel=1e-5)
    assert deformable.h_min == pytest.approx(4.615670e-08, rel=1e-5)
    assert deformable.t_rebound == pytest.approx(0.6901464, abs=1e-6)


def test_tighter_tolerance_changes_little(runs):
    base = runs["deformable"][0]
    tight = solve(dataclasses.replace(base.problem, rtol=1e-10))
    assert abs(tight.h_min / base.h_min - 1.0) < 100 * base.problem.rtol

"""The driver: closed forms in units of the tolerance, events, failure as data, strategies."""

import math

import numpy as np
import pytest

from dragkit.errors import InputError
from dragkit.ode import CallableLaw, Crossing, Effects, Problem, paper_problem, solve
from dragkit.ode.exact import inverse_gap
from dragkit.ode.integrate import METHODS, integrate, locate
from dragkit.ode.laws import PowerLaw, lubrication_law
from dragkit.ode.system import assemble

H0, HDOT0 = 0.3, -0.5


def inverse_gap_problem(mu_c: float, rtol: float, t_end: float = 3.0) -> Problem:
    """Rigid body, no spring, no far field, D = 1/h with M + m = 1: hdd = -mu_c hd / h."""
    return Problem(law=PowerLaw(1.0, -1.0), mu=mu_c, M=0.4, m=0.6, k=0.0, h0=H0, hdot0=HDOT0,
                   t_end=t_end, rtol=rtol, effects=Effects(spring=False, farfield=False))


@pytest.mark.parametrize("mu_c, bound", [(0.25, 5.0), (0.1, 50.0)])
@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_inverse_gap_drag_matches_the_closed_form(mu_c, bound, rtol):
    """|log h - log h_exact| in units of rtol, at the steps and on the dense output.

    The error in s = log h is the relative error in h. Measured maxima: 0.6-1.1 rtol for
    mu_c = 0.25 (h_inf = h0 e^-2), 17-28 rtol for mu_c = 0.1 (h_inf = h0 e^-5, a stiffer
    stop): the bound leaves a factor ~2-5 for other machines.
    """
    result = solve(inverse_gap_problem(mu_c, rtol))
    assert result.status == 0, result.message
    exact = np.log(inverse_gap(result.t, H0, HDOT0, mu_c))
    assert np.max(np.abs(result.y[0] - exact)) / rtol < bound
    grid = np.linspace(0.0, 3.0, 61)
    dense = np.log(result.sample(grid)["h"])
    assert np.max(np.abs(dense - np.log(inverse_gap(grid, H0, HDOT0, mu_c)))) / rtol < bound
    # first integral hd = hdot0 - mu_c log(h / h0), in units of rtol |hdot0| (measured < 1e-4)
    first = HDOT0 - mu_c * (result.y[0] - math.log(H0))
    assert np.max(np.abs(result.y[1] - first)) / (rtol * abs(HDOT0)) < 1.0
    assert result.work["nfev"] < 1000  # measured 153-535


def test_inverse_gap_deep_stop_reaches_h_inf_without_contact():
    """mu_c = 0.025: h falls to h_inf = h0 e^-20 = 6.2e-10 within ~0.05 s, and stays."""
    rtol = 1e-8
    result = solve(inverse_gap_problem(0.025, rtol, t_end=1.0))
    h_inf = H0 * math.exp(HDOT0 / 0.025)
    assert result.status == 0 and np.all(np.isfinite(result.y))
    assert abs(result.h_min / h_inf - 1.0) < 10 * rtol  # measured 1e-14
    first = HDOT0 - 0.025 * (result.y[0] - math.log(H0))
    assert np.max(np.abs(result.y[1] - first)) / (rtol * abs(HDOT0)) < 1.0


def test_locate_finds_every_minimum_and_the_crossings():
    system = assemble(paper_problem(1e-2, c2=20.0))
    trajectory = integrate(system, 2.0, 1e-8)
    t_min, y_min = locate(trajectory, Crossing("min", 1, 0.0, direction=1))
    assert t_min.size > 5 and np.all(np.abs(y_min[1]) < 1e-12)  # hdot = 0 at each root
    level = math.log(0.1)
    t_up, y_up = locate(trajectory, Crossing("up", 0, level, direction=1))
    t_down, _ = locate(trajectory, Crossing("down", 0, level, direction=-1))
    t_any, _ = locate(trajectory, Crossing("any", 0, level))
    assert t_down.size == 1 and t_up.size >= 1 and t_down[0] < t_up[0]
    assert np.allclose(y_up[0], level, atol=1e-12)
    assert t_any.size == t_up.size + t_down.size


def test_terminal_stop_height():
    result = solve(paper_problem(1e-3, c2=20.0, stop_height=0.3))
    assert result.status == 1 and result.rebound
    assert result.t[-1] == pytest.approx(result.t_out, abs=1e-12)
    assert math.exp(result.y[0, -1]) == pytest.approx(0.3, rel=1e-9)


def test_negative_drag_during_a_run_is_a_failed_run_not_nan():
    def bad(h, xi):  # negative in a band the load-time probe would catch (skipped here)
        return -1.0 if 1e-3 < h < 2e-3 else 0.1 * h**-1.5

    problem = Problem(law=CallableLaw(bad), mu=1e-2, M=1.0, m=8.2, k=1e4, h0=H0, hdot0=HDOT0,
                      t_end=2.0, effects=Effects(farfield=False))
    result = solve(problem, check_law=False)
    assert result.status == -1 and not result.success
    assert "returned D = -1.0" in result.message and "at t = " in result.message
    assert result.h_min is None and result.energy_residual is None
    assert result.as_row()["status"] == -1


def test_nan_drag_during_a_run_is_a_failed_run():
    def nan_below(h, xi):
        return math.nan if h < 1e-4 else 0.1 * h**-1.5

    problem = Problem(law=CallableLaw(nan_below), mu=1e-2, M=1.0, m=8.2, k=1e4, h0=H0,
                      hdot0=HDOT0, t_end=2.0, effects=Effects(farfield=False))
    result = solve(problem, check_law=False)
    assert result.status == -1 and "D = nan" in result.message


@pytest.mark.parametrize("law", [PowerLaw(1.0, -0.5), "lubrication"])
def test_weak_singularity_reaches_contact_and_says_so(law):
    """D ~ h^-0.5 (or the Reynolds drag of alpha = 1/2 in N = 3, D ~ h^(-1/3)): contact."""
    if law == "lubrication":
        pytest.importorskip("dragkit.lubrication")
        law = lubrication_law(alpha=0.5, gamma=0.5, dim=3)
    problem = Problem(law=law, mu=1e-3, M=1.0, m=1.0, k=0.0, h0=H0, hdot0=HDOT0, t_end=2.0,
                      effects=Effects(spring=False, farfield=False))
    result = solve(problem)
    assert result.status == -1
    assert "reaches the wall" in result.message and "alpha >= 1" in result.message
    # the accepted steps up to there are kept (replayed by hand: solve_ivp keeps none of a
    # run whose right-hand side raised), for the figures and the files
    h = np.exp(result.y[0])
    assert result.sol is not None and result.t.size > 10 and h[-1] < 1e-12 * H0
    assert np.all(np.diff(result.t) > 0) and result.h_min is None


@pytest.mark.parametrize("method", ["Radau", "BDF"])
def test_other_strategies_agree_with_lsoda(method):
    """Loose tolerance (the alternatives are 3-10x slower): h_min agrees to ~50 rtol."""
    rtol = 1e-6
    reference = solve(paper_problem(1e-1, c2=20.0, rtol=1e-10))
    result = solve(paper_problem(1e-1, c2=20.0, rtol=rtol, method=method))
    assert result.status == 0
    # measured relative errors: Radau 2e-5, BDF 3e-6 (safety factors in METHODS)
    assert abs(result.h_min / reference.h_min - 1.0) < 100 * rtol
    assert abs(result.t_rebound - reference.t_rebound) < 100 * rtol
    assert set(METHODS) == {"LSODA", "Radau", "BDF"}


def test_a_solver_that_gives_up_is_a_failed_run_that_says_where_and_what_to_try(monkeypatch):
    # scipy's own words (here LSODA's, as a derived shape table at h ~ 1e-27 gave them) come
    # with the place and the other strategies; a real run gives up rarely, so it is stood in
    import scipy.integrate

    import dragkit.ode.integrate as module

    def gives_up(fun, span, y0, **options):
        out = scipy.integrate.solve_ivp(fun, (span[0], 0.1), y0, **options)
        out.status, out.message = -1, "Unexpected istate in LSODA."
        return out

    monkeypatch.setattr(module, "solve_ivp", gives_up)
    result = solve(paper_problem(1e-2, c2=20.0))
    assert result.status == -1 and not result.success
    assert result.message.startswith("the solver gave up: Unexpected istate in LSODA. (at t = ")
    assert result.message.endswith('another run.method ("Radau", "BDF") or a looser run.rtol '
                                   "may get further")


def test_a_run_beyond_its_evaluation_budget_stops_with_its_reason():
    # the guard against runs that would take hours (a shell of mass 1e-300: 1e6 evaluations
    # in 8 s without leaving t = 0), tried with a budget below a paper run's ~5e3
    result = solve(paper_problem(1e-3, max_evaluations=1000))
    assert result.status == -1 and not result.success
    assert "the solver used 1e+03 right-hand-side evaluations" in result.message
    assert "of t_end = 2" in result.message and "raise run.max_evaluations" in result.message
    assert solve(paper_problem(1e-3)).status == 0  # the default: 1e6, 200x a paper run
    with pytest.raises(InputError, match="max_evaluations"):
        paper_problem(1e-3, max_evaluations=10)

"""The tolerance ladder (issue 6): accuracy against cost, errors against the tightest rung."""

import pytest

from dragkit.errors import InputError
from dragkit.ode import paper_problem
from dragkit.ode.study import tolerance_ladder


def test_tolerance_ladder_rows_and_convergence():
    problems = [paper_problem(1e-2, c2=20.0), paper_problem(1e-2, c2=0.0)]
    rows = tolerance_ladder(problems, rtols=(1e-4, 1e-6, 1e-9))
    assert [row["rtol"] for row in rows] == [1e-4, 1e-6, 1e-9] * 2
    for first in (0, 3):
        loose, middle, reference = rows[first: first + 3]
        assert reference["h_min_error"] == 0.0 and reference["t_rebound_error"] == 0.0
        # errors shrink with rtol (measured: 1e-4 -> ~1e-3..1e-4, 1e-6 -> ~1e-6..1e-5)
        assert middle["h_min_error"] < loose["h_min_error"]
        assert middle["energy_residual"] < loose["energy_residual"]
        assert middle["h_min_error"] < 1e3 * 1e-6
        assert all(row["seconds"] > 0 and row["nfev"] > 0 and row["status"] == 0
                   for row in (loose, middle, reference))


def test_tolerance_ladder_rejects_bad_rungs():
    with pytest.raises(InputError, match="`rtols`"):
        tolerance_ladder(paper_problem(1e-2), rtols=(1e-20,))
    with pytest.raises(InputError, match="`scene`"):
        tolerance_ladder([], rtols=(1e-6,))

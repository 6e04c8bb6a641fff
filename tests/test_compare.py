"""FEM drag against lubrication theory (dragkit.studies.compare, `dragkit compare`).

Source of the expected exponents: Theorems 2.3-2.4 (dragkit.lubrication.theory_exponent).
"""

import json

import numpy as np
import pytest

from dragkit.cli import main
from dragkit.geometry import PowerBody
from dragkit.studies.compare import compare_drag, local_slopes


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("alpha", [1.0, 2.0, 3.0])
def test_local_slope_approaches_the_theory_exponent(dim, alpha):
    result = compare_drag(PowerBody(alpha=alpha), dim, 1e-5, 1e-3, 5, rtol=1e-4)
    deviation = np.array([row.slope - row.theory_exponent for row in result.rows])
    # Stated tolerance: for h <= 1e-5 the FEM local slope is within 1e-3 of the theory
    # exponent (measured: 3.2e-4 for alpha = 1, N = 3, the slowest; 1e-5 to 1e-4 for the
    # others), and the deviation shrinks as h decreases over 1e-5 <= h <= 1e-3.
    assert abs(deviation[0]) < 1e-3, deviation
    assert np.all(np.abs(deviation[:-1]) < np.abs(deviation[1:])), deviation
    # the slope's own error estimate is honest about its size near contact
    assert result.rows[0].slope_error < 1e-3
    # lubrication theory becomes exact as h -> 0: D / D_lub -> 1 (measured 1.0004 at 1e-5)
    assert abs(result.rows[0].D / result.rows[0].D_lub - 1) < 2e-3


def test_local_slopes_of_an_exact_power_law():
    h = np.geomspace(1e-4, 1e-1, 7)
    slope, error = local_slopes(h, 2.5 * h**-1.25, 1e-12 * h**-1.25)
    np.testing.assert_allclose(slope, -1.25, rtol=1e-12)
    assert np.all(error < 1e-9)


def test_compare_command_writes_csv_and_png(tmp_path, capsys):
    code = main(["compare", "--dim", "3", "--body", "sphere", "--h-min", "1e-3", "--h-max",
                 "1e-1", "--n", "3", "--rtol", "1e-3", "--out", str(tmp_path), "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)[0]
    assert summary["theory_exponent"] == -1.0 and len(summary["rows"]) == 3
    csv = tmp_path / "compare-sphere-radius1-N3.csv"
    assert csv.exists() and (tmp_path / "compare-sphere-radius1-N3.png").exists()
    header = [line for line in csv.read_text().splitlines() if not line.startswith("#")][0]
    assert {"h", "D", "error_estimate", "D_lub", "slope", "theory_exponent"} <= set(
        header.split(","))


@pytest.mark.parametrize("args", [
    ["--h-min", "1e-2", "--h-max", "1e-3"], ["--h-min", "-1", "--h-max", "1e-3"],
    ["--h-min", "1e-3", "--h-max", "1e-2", "--n", "2"],
])
def test_compare_bad_input(tmp_path, capsys, args):
    code = main(["compare", "--dim", "3", *args, "--out", str(tmp_path)])
    assert code == 2
    assert capsys.readouterr().err.startswith("dragkit: error:")

"""Turek & Hron's structural benchmarks (CSM1 static, CSM3 dynamic) on a coarse bar.

References: :mod:`dragkit.testing.turek_hron` (Turek & Hron 2006 and the benchmark's
featflow tables). The coarse bar (edge length 1 cm, 2 cells across, ~750 unknowns)
already meets the issue's tolerances (measured: CSM1 -0.7 % in u_x; CSM3 <= 1.1 % over the
first two periods, <= 1.2 % for the last period of a 10 s run, the benchmark's definition).
Undamped, the bar's higher modes beat with the first one: single periods differ by up to
+-2.5 % in u_x's mean, so which period is compared matters at the per-cent level.
benchmarks/bench_csm.py runs the fine meshes, smaller steps and 10 s.
"""

import numpy as np
import pytest

from dragkit.testing.turek_hron import (
    CSM1_REFERENCE,
    CSM3_REFERENCE,
    csm1,
    csm3,
    oscillation,
    periods,
)


def test_csm1_point_a_within_one_percent():
    u = csm1(0.01)
    assert u[0] == pytest.approx(CSM1_REFERENCE[0], rel=1e-2)
    assert u[1] == pytest.approx(CSM1_REFERENCE[1], rel=1e-2)


def test_csm3_mean_amplitude_and_frequency_within_two_percent():
    t, u, run = csm3(0.01, dt=0.02, t_end=2.0)
    for k, c in enumerate("xz"):
        o = oscillation(t, u[:, k])
        mean, amplitude, frequency = CSM3_REFERENCE[c]
        assert o.mean == pytest.approx(mean, rel=2e-2)
        assert o.amplitude == pytest.approx(amplitude, rel=2e-2)
        assert o.frequency == pytest.approx(frequency, rel=2e-2)
    # undamped and energy-conserving under gravity: kinetic + elastic + potential
    assert np.abs(run.energy - run.energy[0]).max() <= 1e-9 * run.elastic.max()


@pytest.mark.slow
def test_csm3_last_period_of_ten_seconds_within_two_percent():
    # Turek & Hron's statistics: mean and amplitude from max and min of the last period
    t, u, _ = csm3(0.01, dt=0.02, t_end=10.0)
    for k, c in enumerate("xz"):
        last = periods(t, u[:, k])[-1]
        mean, amplitude, frequency = CSM3_REFERENCE[c]
        assert last.mean == pytest.approx(mean, rel=2e-2)
        assert last.amplitude == pytest.approx(amplitude, rel=2e-2)
        assert last.frequency == pytest.approx(frequency, rel=2e-2)

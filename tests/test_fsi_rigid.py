"""Rigid limit: the full model with G = 1e8 against the rigid reduced model M h'' = -mu D h'.

The reference (dragkit.testing.rigid_limit) integrates M h'' = -mu D(h) h' with the exact drag of
dragkit.reference; its first integral gives the asymptote h_inf, which the ODE must
approach. The full-model run is stiff_ball_parameters, that of benchmarks/bench_fsi_rigid.py
(half-space, N = 2, R = 0.2, mu = 3, gap0 = 0.04, w0 = -0.5, t_end = 0.15); measured relative
errors of h(t_end): 3.3e-3 (resolution 0), 1.2e-3 (1), 5.1e-4 (2, 138 steps, 140 s CPU); the slow
test runs resolution 2.
"""

import numpy as np
import pytest

from dragkit.testing.rigid_limit import rigid_asymptote, rigid_gap, stiff_ball_parameters


def test_rigid_model_approaches_its_first_integral():
    args = (2, 0.2, 1001.0, 3.0, 0.04, -0.5)
    h_inf = rigid_asymptote(*args)
    h = rigid_gap(*args, np.array([0.15, 1.0]))
    assert h[0] > h[1] > h_inf
    assert h[1] == pytest.approx(h_inf, rel=1e-6)


@pytest.mark.slow
def test_stiff_ball_in_the_half_space_follows_the_rigid_model():
    from dragkit.fsi.control.driver import run

    p = stiff_ball_parameters(2, 2)
    result = run(p)
    assert result.status == "ok"
    t = np.array([s.t for s in result.samples])
    h = np.array([s.h for s in result.samples])
    reference = rigid_gap(p.dim, p.radius, p.rho_s, p.mu, p.gap0, p.velocity0, t)
    assert abs(h[-1] / reference[-1] - 1) < 1e-3
    assert result.energy_residual < 1e-10

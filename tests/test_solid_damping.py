"""The damped midpoint rule (``Solid(damping=alpha)``): exact bookkeeping, the damping it
promises, and second order.

The promised damping comes from the rule's amplification matrix on the linear oscillator
x'' = -omega^2 x (state u, v and the last velocity increment; :func:`amplification`), the
analysis behind the numbers in :mod:`dragkit.solid.solid`. The tests check that the solver
is that rule: a small pure mode of the ball in vacuum loses energy per step as the matrix
says, and energy + the reported numerical dissipation stays constant.
"""

import math

import numpy as np
import pytest
from conftest import RHO, G, R  # the paper's §4.2 ball

from dragkit.errors import InputError
from dragkit.full_model_limits import MAX_DAMPING
from dragkit.solid import IncompressibleNeoHooke, Solid, ball, modes, satisfy_constraint
from dragkit.solid.stepping import integrate


def amplification(omega_dt: float, alpha: float, ratio: float = 1.0,
                  damper: float = 0.0) -> np.ndarray:
    """The rule's step matrix on (u, dt v, dt dv) for x'' = -omega^2 x - c x' (dt = 1 units).

    v1 - v0 = -omega^2 (u0 + u1) / 2 - c (u1 - u0);
    u1 - u0 = (v0 + v1) / 2 + alpha (v1 - v0 - ratio dv0).
    """
    w2, c = omega_dt**2, damper
    A = np.array([[w2 / 2 + c, 1.0], [1.0, -(0.5 + alpha)]])
    B = np.array([[-w2 / 2 + c, 1.0, 0.0], [1.0, 0.5 - alpha, -alpha * ratio]])
    X = np.linalg.solve(A, B)
    return np.vstack([X, X[1] - [0.0, 1.0, 0.0]])


def spectral_radius(*args, **kwargs) -> float:
    return float(np.abs(np.linalg.eigvals(amplification(*args, **kwargs))).max())


def test_the_rule_damps_high_frequencies_and_spares_low_ones():
    # the numbers quoted in dragkit.solid.solid (alpha = 0.05)
    assert 1 - spectral_radius(0.1, 0.05) == pytest.approx(1.24e-6, rel=0.01)
    assert spectral_radius(1.0, 0.05) == pytest.approx(0.992, abs=5e-4)
    assert spectral_radius(4.0, 0.05) == pytest.approx(0.872, abs=5e-4)
    # a velocity alternating against a stiff damper (the thin film pinning the interface);
    # without a spring a rest position is kept for ever (the eigenvalue 1, left out)
    for alpha, expected in ((0.05, 0.567), (0.0, 1.0)):  # alpha = 0: the midpoint rule
        ev = np.linalg.eigvals(amplification(0.0, alpha, damper=1e6))
        assert np.abs(ev[np.abs(ev - 1.0) > 1e-9]).max() == pytest.approx(expected, abs=1e-3)
    # the loss falls like (omega dt)^4: a decade of omega dt, four of loss
    ratio = (1 - spectral_radius(0.3, 0.05)) / (1 - spectral_radius(0.03, 0.05))
    assert 0.8e4 < ratio < 1.2e4
    # alpha = 0 is the midpoint rule: no damping at any omega dt
    for omega_dt in (0.1, 1.0, 4.0, 100.0):
        assert spectral_radius(omega_dt, 0.0) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("alpha", [0.05, 0.1, MAX_DAMPING])
def test_the_rule_is_stable_for_variable_steps(alpha):
    # steps that change by factors in [1/4, 2] at random (a rejected step is retried at a
    # quarter): the physical energy omega^2 u^2 + v^2 of x'' = -omega^2 x stays bounded
    rng = np.random.default_rng(1)
    worst = 0.0
    for omega in np.geomspace(1e-2, 1e3, 25):
        for damper in (0.0, 1.0, 1e3):
            dts = np.exp(rng.uniform(math.log(0.25), math.log(2.0), 300))
            for start in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])):
                u, v, dv, previous = *start, dts[0]
                e0 = omega**2 * u**2 + v**2
                for dt in dts:
                    x = amplification(omega * dt, alpha, dt / previous, damper * dt) \
                        @ [u, v * dt, dv * dt]
                    u, v, dv, previous = x[0], x[1] / dt, x[2] / dt, dt
                worst = max(worst, (omega**2 * u**2 + v**2) / e0)
    assert worst < 1.001  # measured 1.00004-1.0005: the O(dt^2) swing of the energy, no growth


@pytest.fixture(scope="module")
def mode():
    solid = Solid(ball(R, 2, resolution=0), IncompressibleNeoHooke(G), RHO, damping=0.05)
    omega, shapes = modes(solid, 1)
    return solid, float(omega[0]), shapes[:, 0]


def test_a_small_mode_loses_energy_as_the_amplification_says(mode):
    solid, omega, shape = mode
    for omega_dt in (1.0, 2.0):
        dt, steps = omega_dt / omega, 40
        v0 = 1e-6 * R * omega * shape / np.abs(shape).max()  # linear regime
        run = integrate(solid, np.zeros(solid.n_displacement), v0, dt, steps)
        # after the first step's transient (lag 0), the mode decays by rho^2 per step
        measured = (run.energy[-1] / run.energy[2]) ** (1 / (steps - 2))
        rho = spectral_radius(omega_dt, 0.05)
        # the energy K + W of a damped pair also swings within a period: two periods cover it
        assert measured == pytest.approx(rho**2, rel=2e-3)
        assert measured < 1 - 1e-3  # it does damp


def test_energy_plus_numerical_dissipation_is_conserved(mode):
    solid, omega, shape = mode
    u0 = satisfy_constraint(solid, 0.02 * R * shape / np.abs(shape).max())  # nonlinear
    rng = np.random.default_rng(0)
    v0 = rng.normal(size=solid.n_displacement) * 0.05  # node-to-node noise, 0.05 m/s
    v0[solid.fixed_dofs[solid.fixed_dofs < solid.n_displacement]] = 0.0
    period = 2 * math.pi / omega
    run = integrate(solid, u0, v0, period / 40, 80)
    total = run.energy + run.damped
    assert np.max(np.abs(total - total[0])) <= 1e-9 * total[0]
    assert run.damped[-1] > 0.1 * run.kinetic[0]  # the noise went into the damped energy
    undamped = Solid(solid.geometry, solid.material, RHO)
    plain = integrate(undamped, u0, v0, period / 40, 80)
    assert np.max(np.abs(plain.energy - plain.energy[0])) <= 1e-9 * plain.energy[0]
    assert np.all(plain.damped == 0.0)


def test_the_damped_rule_is_second_order(mode):
    # the modal coordinate phi^T M u after one period (it filters the mesh's highest modes,
    # which a node's displacement carries); the undamped rule is order 4 there (an extremum
    # of the cosine), the damped one's amplitude error is order 2: measured 2.26, 2.12
    solid, omega, shape = mode
    period = 2 * math.pi / omega
    u0 = satisfy_constraint(solid, 5e-3 * R * shape / np.abs(shape).max())
    v0 = np.zeros(solid.n_displacement)
    n = solid.n_displacement
    ends = [float(shape @ (solid.mass @ integrate(solid, u0, v0, period / k, k).u[:n]))
            for k in (40, 80, 160, 320)]
    errors = np.abs(np.diff(ends))
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 1.9) & (orders < 2.4))


@pytest.mark.parametrize("bad", [-0.01, MAX_DAMPING * 1.01, float("nan"), "0.1"])
def test_bad_damping_is_refused(bad):
    with pytest.raises(InputError, match="damping"):
        Solid(ball(R, 2, resolution=0), IncompressibleNeoHooke(G), RHO, damping=bad)

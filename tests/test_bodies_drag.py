"""FEM drag of the new bodies against exact laws (issue 10, "Any body").

Sources of the pinned numbers: Oberbeck's spheroid drag and Brenner's (1962) wall
correction (dragkit.reference.oberbeck_drag, brenner_wall_correction), Brenner's (1961)
sphere (brenner_drag), Stefan's squeeze film and the Reynolds drag of the body's own gap
(dragkit.lubrication.stefan_drag, body_lubrication_drag), and FEM runs described next to
each number. Timings are not asserted (benchmarks/ does that).
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.drag_solver import drag
from dragkit.geometry import FlatBody, PowerBody, Profile, Sphere, Spheroid
from dragkit.lubrication import body_lubrication_drag, stefan_drag
from dragkit.reference import brenner_drag, oberbeck_drag


def sphere_profile(n: int) -> Profile:
    t = np.linspace(-np.pi / 2, np.pi / 2, n)
    x, z = np.cos(t), 1 + np.sin(t)
    x[0] = x[-1] = z[0] = 0.0
    return Profile(x=tuple(x), z=tuple(z), name=f"sphere{n}")


def power_profile(body: PowerBody, n_graph: int, n_arc: int) -> Profile:
    """The exact outline of a power body sampled: the graph in x, the arc in angle."""
    x = np.linspace(0.0, body.width, n_graph)
    graph, arc = body.outline
    angles = np.linspace(arc.start, arc.stop, n_arc)[1:]
    x = np.concatenate([x, arc.radius * np.cos(angles)])
    z = np.concatenate([body.gamma * np.linspace(0, body.width, n_graph) ** (1 + body.alpha),
                        arc.centre + arc.radius * np.sin(angles)])
    x[-1] = 0.0
    return Profile(x=tuple(x), z=tuple(z), name="power")


def assert_contract(result, exact=None, check_gap=1e-3):
    """The accuracy contract: D with an honest estimate, D_check near D, converged, message.

    D_check (the traction) converges at order 2 only: within 1e-3 of D on the finest level
    for smooth bodies; 7.6e-3 for the prolate b/a = 20 (its tip has radius a^2/b = 0.0025).
    """
    assert result.converged and result.message.startswith("converged")
    assert result.relative_error_estimate <= result.rtol
    assert result.check_gap < check_gap
    if exact is not None:
        assert abs(result.D - exact) <= result.error_estimate, (result.D / exact - 1,
                                                                 result.relative_error_estimate)


# --- fast: one solve each ---------------------------------------------------------------
def test_profile_of_a_sphere_reproduces_brenner_fast():
    # 129 points uniform in angle: sampling error estimate 1.6e-6 at h/R = 1e-2 (< rtol)
    result = drag(sphere_profile(129), 1e-2, dim=3, rtol=1e-4, method="fem")
    assert_contract(result, brenner_drag(1e-2))
    assert 0 < result.sampling_error < 1e-5 * result.D


def test_sparse_profile_reports_its_sampling_error():
    # 17 points: the spline's curvature at the axis is off by 2.6e-2 relative (spacing^2/12),
    # so at h/R = 1e-4 no mesh can reach rtol 1e-4 against the sampled sphere: say so.
    result = drag(sphere_profile(17), 1e-4, dim=3, rtol=1e-4, method="fem")
    assert not result.converged and "sampling error alone" in result.message
    assert abs(result.D / brenner_drag(1e-4) - 1) <= result.relative_error_estimate


def test_flat_body_near_contact_is_stefan_fast():
    body = FlatBody(a=0.5, r_edge=0.1)
    result = drag(body, 1e-3, dim=3, rtol=1e-4, method="fem")
    assert_contract(result)
    ratio = result.D / body_lubrication_drag(body, 1e-3, 3).value
    # the slow test below measures D / D_lub - 1 ~ h^0.5 (about 1e-2 here)
    assert 1.0 < ratio < 1.03
    assert 1.0 < result.D / stefan_drag(1e-3, 0.5, 3) < 1.1


# --- slow: the must-show studies --------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("a, b", [(0.5, 1.0), (1.0, 0.5)])
def test_brenner_wall_correction_coefficient_from_the_fem(a, b):
    # D/F_inf - 1 = c1/d + c2/d^2 + c3/d^3 fitted over d = 10..50 (rtol 1e-6); Brenner (1962):
    # c1 = 9k/8, k = F_inf/(6 pi). Measured: prolate b/a = 2: c1/(9k/8) - 1 = 1.1e-4; oblate
    # b/a = 1/2: 6.3e-5 (the same fit on Brenner's exact sphere gives 2.0e-4).
    F_inf = oberbeck_drag(a, b)
    d = np.array([10.0, 15.0, 22.0, 33.0, 50.0])
    D = np.array([drag(Spheroid(a=a, b=b), di - b, dim=3, rtol=1e-6, method="fem").D for di in d])
    basis = np.stack([1 / d, 1 / d**2, 1 / d**3], axis=1)
    c1 = np.linalg.lstsq(basis, D / F_inf - 1, rcond=None)[0][0]
    assert_allclose(c1, 9 / 8 * F_inf / (6 * math.pi), rtol=1e-2)


@pytest.mark.slow
@pytest.mark.parametrize("dim", [2, 3])
def test_flat_body_tends_to_its_own_lubrication_drag(dim):
    # D / D_lub(own gap) - 1 against h: a power law C h^q fitted over h/a = 2e-3 ... 2e-6.
    # Measured (rtol 1e-6): N = 2: 2.7e-4, 8.5e-6, 2.7e-7, 8.0e-9, q = 1.510; N = 3: 3.7e-4,
    # 1.1e-5, 3.6e-7, 1.1e-8, q = 1.508 (h^(3/2)). Stefan's law itself is approached only
    # like sqrt(h) (the edge region sqrt(2 r h) wide): D/Stefan = 1.0016 (N = 2), 1.0021
    # (N = 3) at h/a = 2e-6.
    body = FlatBody(a=0.5, r_edge=0.1)
    hs = 0.5 * np.array([2e-3, 2e-4, 2e-5, 2e-6])
    excess = np.array([drag(body, h, dim=dim, rtol=1e-6, method="fem").D
                       / body_lubrication_drag(body, h, dim).value - 1 for h in hs])
    q = np.polyfit(np.log(hs), np.log(excess), 1)[0]
    lub_over_stefan = (body_lubrication_drag(body, hs[-1], dim).value
                       / stefan_drag(hs[-1], 0.5, dim))
    print(f"N={dim} flat D/D_lub - 1 at h={hs.tolist()}: {excess.tolist()}; rate q={q:.3f}; "
          f"D/Stefan at h={hs[-1]:g}: {(1 + excess[-1]) * lub_over_stefan:.6f}")
    assert np.all(np.diff(excess) < 0) and np.all(excess > 0) and excess[-1] < 1e-7
    assert 1.4 < q < 1.6


@pytest.mark.slow
@pytest.mark.parametrize("h", [1e-2, 1e-4])
def test_profile_of_a_sphere_reproduces_brenner(h):
    # 257 points: sampling error estimates 2.5e-7 (h = 1e-2) and 6.3e-6 (h = 1e-4) < rtol
    result = drag(sphere_profile(257), h, dim=3, rtol=1e-5, method="fem")
    print(f"sphere profile h={h:g}: error {result.D / brenner_drag(h) - 1:.2e}, estimate "
          f"{result.relative_error_estimate:.2e} (sampling "
          f"{result.sampling_error / result.D:.2e})")
    assert_contract(result, brenner_drag(h))


@pytest.mark.slow
@pytest.mark.parametrize("h", [1e-2, 1e-4])
def test_profile_of_a_power_body_reproduces_its_drag(h):
    body = PowerBody(alpha=2.0, gamma=0.5, width=0.5)
    exact = drag(body, h, dim=3, rtol=1e-6, method="fem")
    result = drag(power_profile(body, 201, 201), h, dim=3, rtol=1e-5, method="fem")
    print(f"power profile h={h:g}: D/D_power - 1 = {result.D / exact.D - 1:.2e}, estimates "
          f"{result.relative_error_estimate:.2e} + {exact.relative_error_estimate:.2e} (sampling "
          f"{result.sampling_error / result.D:.2e})")
    assert_contract(result)
    assert abs(result.D - exact.D) <= result.error_estimate + exact.error_estimate


@pytest.mark.slow
@pytest.mark.parametrize("body, h", [(Spheroid(a=1.0, b=0.05), 1e-2),
                                     (Spheroid(a=0.05, b=1.0), 1e-2),  # 430k unknowns
                                     (FlatBody(a=1.0, r_edge=0.01), 1e-4)],
                         ids=["oblate-0.05", "prolate-20", "flat-edge-0.01"])
@pytest.mark.parametrize("dim", [2, 3])
def test_hard_bodies_converge(body, h, dim):
    result = drag(body, h, dim=dim, rtol=1e-5, method="fem")
    print(f"check gap {result.check_gap:.1e}; hard {body.label()} N={dim} h={h:g}: "
          f"D={result.D:.10g} est "
          f"{result.relative_error_estimate:.1e} dofs {result.dofs} order "
          f"{result.observed_order:.2f} {result.method}")
    assert_contract(result, check_gap=1e-2)
    if body.contact_radius:  # measured: D/Stefan = 1.0034 (N = 3), 1.0025 (N = 2)
        assert 1.0 < result.D / stefan_drag(h, body.contact_radius, dim) < 1.01


@pytest.mark.slow
def test_noisy_profile_gives_a_value_with_its_honest_error():
    # 65 points of the unit sphere with 1e-4 Gaussian jitter in x and z: the spline IS that
    # noisy body; its sampling error (half-spline estimate) is 6.6e-3 at h = 1e-2, so rtol
    # 1e-5 is refused with the reason, and rtol 3e-2 converges within Brenner's sphere.
    rng = np.random.default_rng(1)
    t = np.linspace(-np.pi / 2, np.pi / 2, 65)
    x = np.abs(np.cos(t) + 1e-4 * rng.standard_normal(65))
    z = 1 + np.sin(t) + 1e-4 * rng.standard_normal(65)
    x[0] = x[-1] = z[0] = 0.0
    body = Profile(x=tuple(x), z=tuple(z), name="noisy")
    refused = drag(body, 1e-2, dim=3, rtol=1e-5, method="fem")
    assert not refused.converged and "sampling error alone" in refused.message
    result = drag(body, 1e-2, dim=3, rtol=3e-2, method="fem")
    print(f"noisy: refused with {refused.sampling_error / refused.D:.2e} sampling error; at rtol "
          f"3e-2: D/Brenner - 1 = {result.D / brenner_drag(1e-2) - 1:.2e}, estimate "
          f"{result.relative_error_estimate:.2e}")
    assert_contract(result, brenner_drag(1e-2))
    assert Sphere(1.0).local_law[1] == 0.5

"""The full model's driver: energy identity, vacuum motion, checkpoints, bad input, unresolved.

Coarse runs only (resolution 0, a few steps): the long ones are slow tests and benchmarks.
"""

import dataclasses

import numpy as np
import pytest
from conftest import paper_run
from fsi_kill import KilledError, killed_then_resumed

from dragkit.errors import InputError, IntegrityError
from dragkit.fsi.control import driver
from dragkit.fsi.control.diagnostics import bottom_wave, gap, shape_fit

PAPER = paper_run(t_end=0.03)  # conftest: the paper's run, resolution 0


def test_vacuum_translation_is_exact_and_conserves_energy():
    # no fluid: the undeformed ball translates at its initial speed, h = gap0 + v0 t
    params = dataclasses.replace(PAPER, mu=0.0, t_end=0.2)
    result = driver.run(params)
    assert result.status == "ok"
    for s in result.samples:
        assert s.h == pytest.approx(0.3 - 0.5 * s.t, rel=1e-12, abs=1e-13)
        assert s.w_c == pytest.approx(-0.5, rel=1e-12)
        assert s.energy_residual < 1e-12
    assert result.energy["dissipated"] == 0.0
    assert result.remeshes == 0


def test_a_vanishing_viscosity_is_the_vacuum_flight():
    # The fluid rows are solved over mu (fsi.numerics.coupled.Coupling.row_scale): unscaled,
    # mu <= 1e-17 failed at the first step (backward errors ~1). mu -> 0 is the vacuum's
    # exact translation (above), the fluid present.
    result = driver.run(dataclasses.replace(PAPER, mu=1e-20, t_end=0.002))
    assert result.status == "ok" and result.steps >= 3 and result.remeshes > 0
    for s in result.samples:
        assert s.h == pytest.approx(0.3 - 0.5 * s.t, rel=1e-12, abs=1e-13)
        assert s.w_c == pytest.approx(-0.5, rel=1e-12)
        assert s.energy_residual < 1e-11  # the Newton tolerance, as with mu = 0.1 (below)
    assert result.energy["dissipated"] < 1e-15 * result.energy["kinetic"]


@pytest.fixture(scope="module")
def paper_run_checkpoint_2():
    """The paper's run as paper_run, with a checkpoint interval of 2 steps: the reference of
    the resume tests (the interval is part of the scheme: a new gmsh mesh after each
    checkpoint, the mesh moved on in between)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(driver, "CHECKPOINT_STEPS", 2)
        return driver.run(PAPER, frame_times=(0.01,))


@pytest.fixture(scope="module")
def paper_run():
    """The paper's run for 0.03 s (resolution 0), with a frame at t = 0.01."""
    frames = []
    result = driver.run(PAPER, observer=frames.append, frame_times=(0.01,))
    return result, frames


def test_energy_identity_holds_to_the_newton_tolerance(paper_run):
    # kinetic + elastic + dissipated = E0 on every accepted step (the integrator does not
    # dissipate; the fluid's work on the solid is exactly -dt 2 mu int |D v|^2)
    result, _ = paper_run
    assert result.status == "ok" and result.steps >= 3
    assert max(s.energy_residual for s in result.samples) < 1e-11
    assert result.energy["dissipated"] > 0
    assert "damped" not in result.energy and all(s.damped == 0.0 for s in result.samples)
    # the fluid decelerates the ball: w_c rises from -0.5
    assert -0.5 < result.samples[-1].w_c < -0.49


def test_a_killed_run_resumes_bit_identically(paper_run_checkpoint_2, tmp_path, monkeypatch):
    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 2)
    params, reference = PAPER, paper_run_checkpoint_2
    path = tmp_path / "run.ckpt"
    resumed = killed_then_resumed(params, path, frame_times=(0.01,))
    assert resumed.steps == reference.steps
    assert [dataclasses.astuple(s) for s in resumed.samples] == \
        [dataclasses.astuple(s) for s in reference.samples]
    with pytest.raises(InputError, match="other parameters"):
        driver.run(dataclasses.replace(params, mu=0.2), checkpoint=path, resume=True)


def test_steps_between_checkpoints_move_the_mesh_instead_of_meshing_afresh(paper_run):
    # a new gmsh mesh after each checkpoint (and where the last one cannot be moved on):
    # not one per step
    result, _ = paper_run
    assert result.steps >= 6 and result.remeshes <= result.steps // 3


def test_frames_at_the_requested_times_then_at_t_min_and_the_end(paper_run):
    result, frames = paper_run
    times = [f.t for f in frames]
    assert times[0] == pytest.approx(0.01, rel=1e-12)
    assert times[-1] == pytest.approx(0.03, rel=1e-12)
    last = frames[-1]
    assert last.fluid_points.shape[0] == 2 and last.velocity.shape == last.fluid_points.shape
    assert last.pressure.shape == (last.fluid_points.shape[1],)
    assert gap(last.interface) == pytest.approx(result.samples[-1].h)
    assert 0.01 in result.profiles and result.profiles[0.01][:, 0].tolist() == [0.0, 0.0]


def test_an_unresolvable_gap_is_unresolved_never_silent():
    # 1e-6 R: the coarse ball's bottom edges are far wider than the lubrication radius
    result = driver.run(dataclasses.replace(PAPER, gap0=0.2e-6, velocity0=-0.01))
    assert result.status == "unresolved" and result.unresolved
    assert "columns" in result.message


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="fluid_inertia needs a fluid"):
        driver.run(dataclasses.replace(PAPER, fluid_inertia=True, rho_f=0.0))
    with pytest.raises(InputError, match="fluid_inertia needs a fluid"):
        driver.run(dataclasses.replace(PAPER, fluid_inertia=True, mu=0.0))
    with pytest.raises(InputError, match="mu"):
        driver.run(dataclasses.replace(PAPER, mu=-1.0))
    with pytest.raises(InputError, match="G"):
        driver.run(dataclasses.replace(PAPER, G=0.0))
    for bad in (0.0, 0.7, float("nan")):
        with pytest.raises(InputError, match="gap_fraction"):
            driver.run(dataclasses.replace(PAPER, gap_fraction=bad))
        with pytest.raises(InputError, match="geometry_tol"):
            driver.run(dataclasses.replace(PAPER, geometry_tol=bad))
    with pytest.raises(InputError, match="damping"):
        driver.run(dataclasses.replace(PAPER, damping=0.5))
    for bad in ("0.1", None, [0.1]):  # a TypeError of math.isfinite before
        with pytest.raises(InputError, match="`mu` must be a number"):
            driver.run(dataclasses.replace(PAPER, mu=bad))
    with pytest.raises(InputError, match=r"`mu` must be a finite number >= 0; got -1.0. \(0"):
        driver.run(dataclasses.replace(PAPER, mu=-1.0))
    for bad in (1.0, 4, True, "1"):  # a TypeError of the tuple index before
        with pytest.raises(InputError, match="`resolution` must be an integer 0 ... 3"):
            driver.run(dataclasses.replace(PAPER, resolution=bad))


@pytest.mark.parametrize("content", [b"garbage\n", b"PK\x03\x04" + bytes(200)])
def test_a_damaged_checkpoint_is_bad_input_and_kept(tmp_path, content):
    # a file that is not an npz (numpy's pickle refusal) or a truncated one (BadZipFile)
    # were internal errors of --resume
    from dragkit.fsi.control import checkpoint

    path = tmp_path / "run.ckpt"
    path.write_bytes(content)
    with pytest.raises(IntegrityError, match="not a checkpoint of the full model written"):
        checkpoint.load(path, PAPER)
    assert path.read_bytes() == content


def test_shape_fit_of_the_undeformed_ball():
    # the §4.2 fit z = d1 + |x|^a / (2R) on |x| <= 0.3 R: a circle gives a = 2 - O((x/R)^2)
    R = 0.2
    angle = np.linspace(-np.pi / 2, np.pi / 2, 401)
    nodes = np.vstack([R * np.cos(angle), 0.1 + R + R * np.sin(angle)])
    a, d1 = shape_fit(nodes, R)
    assert a == pytest.approx(2.0, abs=0.01)
    assert d1 == pytest.approx(0.1, abs=1e-4)
    flat = nodes.copy()
    window = flat[0] <= 0.3 * R
    flat[1, window] = 0.1 + 2.5 * flat[0, window] ** 4  # a flattened bottom: a = 4 exactly
    assert shape_fit(flat, R) == pytest.approx((4.0, 0.1), rel=1e-6)


def test_bottom_wave_sees_a_node_to_node_wave_and_not_the_smooth_shape():
    # a circle's bottom (graded nodes, as the ball mesh has them) is smooth: the local
    # quadratics leave their truncation, ~ the spacing cubed (2e-10 here, 1e-4 of the wave);
    # a wave alternating from vertex to vertex (the pattern the loose geometry iteration
    # left, amplitude eps) comes out as eps, to the grading of the nodes
    R = 0.2
    angle = -np.pi / 2 + np.geomspace(1e-3, np.pi, 600) - 1e-3
    nodes = np.vstack([R * np.cos(angle), 0.1 + R + R * np.sin(angle)])
    eps = 2e-6
    assert bottom_wave(nodes, R) < 1e-3 * eps
    wavy = nodes.copy()
    wavy[1, 0::4] += eps
    wavy[1, 2::4] -= eps
    assert bottom_wave(wavy, R) == pytest.approx(eps, rel=0.02)
    assert np.isnan(bottom_wave(nodes[:, ::40], R))  # too few nodes in the window


def test_the_near_wall_window_takes_in_the_rim_of_a_flattened_bottom():
    # the minima of the low viscosities lie at the rim of the flat, 0.24 ... 0.36 R from the
    # axis: a wave there, outside the paper's |x| <= 0.3 R and the old 0.04 R, is seen
    R = 0.2
    x = np.linspace(0.0, R, 801)
    flat = 0.35 * R
    z = 0.01 + np.where(x < flat, 0.0, (x - flat) ** 2 / (2 * R))  # a flat of radius 0.35 R
    nodes = np.vstack([np.concatenate([x, x[::-1][1:]]), np.concatenate([z, 0.5 + z[::-1][1:]])])
    eps = 1e-6
    rim = (nodes[0, 0::2] > 0.33 * R) & (nodes[0, 0::2] < 0.36 * R)
    wavy = nodes.copy()
    wavy[1, 0::2] += np.where(rim, eps * (-1.0) ** np.arange(rim.size), 0.0)
    assert bottom_wave(nodes, R) < 1e-2 * eps  # the curvature's jump at the rim: 3.5e-9
    assert bottom_wave(wavy, R) > 0.1 * eps


def test_the_damped_rule_keeps_the_balance_and_resumes_bit_identically(tmp_path, monkeypatch):
    # run.damping > 0: the integrator's own loss is the energy "damped", one more sink, and
    # the balance closes with it; its state (the last velocity increment) is checkpointed
    params = dataclasses.replace(PAPER, damping=0.1, t_end=0.02)
    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 2)  # the reference's interval too
    result = driver.run(params)
    assert result.status == "ok" and result.steps >= 3
    assert max(s.energy_residual for s in result.samples) < 1e-11
    damped, dissipated = result.energy["damped"], result.energy["dissipated"]
    assert damped != 0.0 and abs(damped) < 1e-3 * dissipated  # the smooth approach: tiny
    assert result.samples[-1].damped == damped  # the series' column
    resumed = killed_then_resumed(params, tmp_path / "run.ckpt")
    assert [dataclasses.astuple(s) for s in resumed.samples] == \
        [dataclasses.astuple(s) for s in result.samples]


def test_a_resumed_run_keeps_the_geometry_tolerance_it_began_with(paper_run_checkpoint_2,
                                                                  tmp_path, monkeypatch):
    # the rule may change between versions (driver.GEOMETRY_TOL): a checkpoint carries its
    # own, so the resumed run is still bit-identical; one that records none was written with
    # the tolerance of the time, LEGACY_GEOMETRY_TOL
    import json

    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 2)
    reference = paper_run_checkpoint_2
    assert reference.geometry_tol == driver.GEOMETRY_TOL[0]
    path = tmp_path / "run.ckpt"

    def kill(t):
        if t > 0.6 * PAPER.t_end:
            raise KilledError

    with pytest.raises(KilledError):
        driver.run(PAPER, checkpoint=path, progress=kill, frame_times=(0.01,))
    with monkeypatch.context() as later:
        later.setattr(driver, "GEOMETRY_TOL", (0.04,) * 4)  # a new rule since the checkpoint
        resumed = driver.run(PAPER, checkpoint=path, resume=True, frame_times=(0.01,))
    assert resumed.geometry_tol == reference.geometry_tol
    assert [dataclasses.astuple(s) for s in resumed.samples] == \
        [dataclasses.astuple(s) for s in reference.samples]
    # a checkpoint edited after it was written (here: its tolerance) fails its seal: bad
    # input, kept as it is, never used
    with pytest.raises(KilledError):
        driver.run(PAPER, checkpoint=path, progress=kill, frame_times=(0.01,))
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    meta["geometry_tol"] = 0.02
    arrays["meta"] = np.array(json.dumps(meta))
    with open(path, "wb") as handle:
        np.savez(handle, **arrays)
    edited = path.read_bytes()
    with pytest.raises(IntegrityError, match="fails its sha256 check"):
        driver.run(PAPER, checkpoint=path, resume=True, frame_times=(0.01,))
    assert path.read_bytes() == edited


@pytest.mark.parametrize("dim, nu", [(3, None), (2, 0.45)])
def test_axisymmetric_and_compressible_runs_keep_the_energy_identity(dim, nu):
    # N = 3 (weight r, hoop strain) and the compressible law (no pinned fluid pressure:
    # the fluid's constant pressure then holds the ball's volume in the closed box)
    result = driver.run(dataclasses.replace(PAPER, dim=dim, nu=nu, t_end=0.01))
    assert result.status == "ok"
    assert max(s.energy_residual for s in result.samples) < 1e-11
    assert 0 < result.energy["dissipated"] and -0.5 < result.samples[-1].w_c < -0.499


def test_an_invalid_predicted_interface_is_a_retried_step_not_bad_input(monkeypatch):
    # Found in the paper's run at resolution 1 (t = 0.745): an extrapolated midpoint guess
    # pushed an interface node across the axis and the mesher's InputError ended the run.
    # Such a step must fail as a step (retried smaller) and the run go on.
    from dragkit.fsi.numerics import stepper

    real, calls = stepper.fluid_mesh, []

    def flaky(points, *args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise InputError("the interface must lie in the half-plane x >= 0.")
        return real(points, *args, **kwargs)

    monkeypatch.setattr(stepper, "fluid_mesh", flaky)
    result = driver.run(dataclasses.replace(PAPER, t_end=0.01))
    assert result.status == "ok", result.message
    assert result.cost["rejected"] >= 1
    # the failed meshing is counted under its cause (the run's rejected steps by cause)
    assert result.cost["rejected_by"].get("mesh", 0) >= 1
    assert sum(result.cost["rejected_by"].values()) == result.cost["rejected"]


def test_the_predictor_is_exact_for_quadratic_motion_and_does_not_amplify_a_zigzag():
    # The predictor is the quadratic through the last three accepted displacements (the
    # first step: u_0 + dt v_0 + dt^2 a_0 / 2). On u(t) = u0 + v0 t + c t^2 / 2 it is exact
    # from the second step on, whatever the step sizes.
    from dragkit.fsi.numerics.stepper import State

    u0, v0, c = np.array([0.3, -1.0]), np.array([0.5, 2.0]), np.array([-4.0, 7.0])
    exact = lambda t: u0 + v0 * t + 0.5 * c * t**2  # noqa: E731
    state = State(t=0.0, y=u0.copy(), v=v0.copy(), a=np.zeros(2), dissipated=0.0)
    t = 0.0
    for dt in (0.1, 0.03, 0.2, 0.07):
        predicted = state.predict(dt, 2)
        if state.w is not None:
            np.testing.assert_allclose(predicted, exact(t + dt), rtol=1e-12)
        v_end = 2 * (exact(t + dt) - exact(t)) / dt - state.v  # the midpoint rule's velocity
        state = state.advanced(dt, exact(t + dt), v_end, 0.0)
        t += dt
    # A stiff mode the midpoint rule leaves undamped (u'' = -w^2 u, w dt = 20): u rings
    # with amplitude eps, its end-of-step velocity with w eps = 20 eps / dt. The former
    # predictor u + dt v + dt^2 a / 2 jumps by up to 2 w dt eps = 40 eps (the wiggly predicted
    # interfaces that failed to mesh); the quadratic through the displacements stays within
    # 6 eps: (1 + 2 + 3) eps for the quadratic through three values of size eps.
    eps, dt = 1e-3, 0.01
    w = 20 / dt
    step = np.linalg.inv(np.array([[1, -dt / 2], [w * w * dt / 2, 1]]))
    u, v = eps, 0.0
    state = State(t=0.0, y=np.array([u]), v=np.array([v]), a=np.zeros(1), dissipated=0.0)
    jumps = []
    for _ in range(40):
        u, v = step @ np.array([u + dt / 2 * v, v - w * w * dt / 2 * u])
        state = state.advanced(dt, np.array([u]), np.array([v]), 0.0)
        jumps.append(abs(state.predict(dt, 1)[0] - u))
    assert max(jumps) <= 6.0 * eps


def test_stop_after_restitution_ends_the_run_when_the_ball_is_back_at_the_initial_gap():
    # A stiffer ball (G = 1e6) starting close to the wall rebounds within t_end (measured:
    # restitution 0.496 after 123 steps, resolution 0); with the option the run
    # ends at the crossing of the initial gap, with the restitution measured.
    params = dataclasses.replace(PAPER, mu=0.1, gap0=0.02, velocity0=-0.5, G=1e6,
                                 t_end=0.5, stop_after_restitution=True)
    result = driver.run(params)
    assert result.status == "ok" and "restitution" in result.message
    assert result.restitution is not None and 0 < result.restitution < 1
    assert result.samples[-1].t < params.t_end
    assert result.samples[-2].h < params.gap0 <= result.samples[-1].h


def test_an_unresolved_stop_after_the_restitution_is_the_lid_not_the_bottom():
    # The lower viscosities of the sweep rebound up to the lid of the box, whose gap the
    # coarse top of the solid mesh cannot resolve: the bottom's h_min is measured by then.
    from dragkit.fsi.control.records import RunResult

    def result(status, restitution, rebound=True):
        return RunResult(parameters=PAPER, status=status, message="", h_min=1e-4, t_min=0.7,
                         rebound=rebound, unresolved=status == "unresolved",
                         restitution=restitution, energy_residual=0.0, energy={}, steps=1,
                         remeshes=1, seconds=0.0)

    at_lid = result("unresolved", 0.79)
    assert not at_lid.unresolved_at_bottom and at_lid.passed_minimum
    at_bottom = result("unresolved", None, rebound=False)
    assert at_bottom.unresolved_at_bottom and not at_bottom.passed_minimum
    assert result("ok", None).passed_minimum and not result("failed", None).passed_minimum


def test_the_scene_mesh_options_shape_the_ball_mesh_at_its_bottom():
    # run.surface_size is the first surface edge; run.surface_growth its growth with the
    # distance d from the bottom point (size = size_bottom + growth d near the surface)
    def edges(params):
        solid = driver.Setup(params).solid.geometry
        x, z = solid.mesh.doflocs[:, solid.interface_nodes[::2]]
        return np.hypot(np.diff(x), np.diff(z))

    default = edges(PAPER)
    fine = edges(dataclasses.replace(PAPER, surface_size=2e-4, surface_growth=0.05))
    assert default[0] == pytest.approx(4e-3 * 0.2, rel=0.2)  # 2e-3 R 2^(1 - 0)
    assert fine[0] == pytest.approx(2e-4, rel=0.2)
    assert len(fine) > 2 * len(default)

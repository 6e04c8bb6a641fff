"""The full model's error estimate: a ladder of resolutions (dragkit.fsi.io.ladder)."""

import json
import math

import fsi_fake
import numpy as np
import pytest

from dragkit.cli import main
from dragkit.errors import InputError
from dragkit.fileio import read_csv_table
from dragkit.fsi.io import ladder


def test_converging_levels_give_the_geometric_tail_of_their_differences():
    # q_k = q + c 2^(-p k): the finest value's true error is d2 / (2^p - 1) exactly; the
    # estimate is SAFETY times that (plus the noise given)
    for p in (0.7, 1.0, 2.0):
        values = [1.0 + 0.3 * 2.0 ** (-p * k) for k in range(3)]
        found = ladder.estimate(values, noise=1e-9)
        true = abs(values[-1] - 1.0)
        assert found.method == "ladder" and found.observed_order == pytest.approx(p)
        assert found.error == pytest.approx(ladder.SAFETY * true + 1e-9, rel=1e-9)
        assert found.value == values[-1]


def test_an_order_above_the_trusted_range_is_bounded_by_the_spread_not_the_last_difference():
    # h_axis of the N = 3 ladder at mu = 1e-2 (benchmarks/results/fsi_adapt.json, rows
    # n3-mu1e-2-r0 ... r2 of the sweep's runs): observed order 4.6. Level 2 on another time
    # grid (two more frame times, n3-mu1e-2-r2-frames) gave 7.1224e-5: 8.5e-7 away, where the
    # tail at order 1 (SAFETY |q_2 - q_1| = 1.6e-7) fell short; the spread bound covers it
    values = [7.232606261167729e-05, 7.045613828976505e-05, 7.037642655918774e-05]
    other_grid = 7.122395939809789e-05
    found = ladder.estimate(values)
    assert found.method == "spread" and found.observed_order is None
    assert found.error == pytest.approx(ladder.SAFETY * (values[0] - values[1]), rel=1e-12)
    assert found.error > abs(values[-1] - other_grid) > ladder.SAFETY * (values[1] - values[2])
    # the energy lost of the paper's run with run.adapt (benchmarks/results/fsi_ladder.json):
    # levels 0.627304, 0.627699, 0.627714, order 4.8; covers the 2.9e-5 to level 3
    values = [0.6273037097295836, 0.6276992208916623, 0.6277136094850637]
    found = ladder.estimate(values)
    assert found.method == "spread"
    assert found.error > abs(values[-1] - 0.6277430468571625)
    # at order 3, the edge of the trusted range, the tail is still the ladder's
    values = [1.0 + 0.3 * 2.0 ** (-3.0 * k) for k in range(3)]
    assert ladder.estimate(values).method == "ladder"


def test_the_noise_floor_covers_a_smooth_ladder_that_another_time_grid_moves():
    # h_axis of the N = 3 ladder at mu = 0.1 on the time grid with two more frame times
    # (benchmarks/results/fsi_adapt.json, n3-mu1e-1-r0 ... r2-frames) converges at order 2.4
    # to an estimate of 7.3e-8; the shipped grid's level 2 (n3-mu1e-1-r2) lies 1.3e-6 away.
    # One of the ladders the floor was calibrated on: this pins that the floor is added
    values = [0.00022312658438847222, 0.00022229765095171938, 0.00022214080088053811]
    other_grid = 0.00022083113890059014
    bare = ladder.estimate(values)
    assert bare.method == "ladder" and bare.error < abs(values[-1] - other_grid) / 10
    row = {"h_axis": values[-1], "h_min": values[-1], "x_min": 0.0}
    floor = ladder.noise_floor(row, 3, 0.2)
    assert ladder.estimate(values, floor["h_axis"]).error > abs(values[-1] - other_grid)
    assert floor["h_min"] == floor["h_axis"]  # the lowest point is on the axis


def test_the_noise_floor_is_that_of_the_minimum_s_mechanism():
    radius = 0.2
    axis = {"h_min": 1e-4, "t_min": 0.7, "x_min": 0.0, "h_rim": 2e-4, "restitution": 0.9}
    floor = ladder.noise_floor(axis, 3, radius)
    noise = ladder.NOISE[3]
    assert floor["h_min"] == pytest.approx(ladder.SAFETY * noise["h_axis"] * 1e-4)
    assert floor["t_min"] == pytest.approx(ladder.SAFETY * noise["t_axis"] * 0.7)
    assert floor["h_rim"] == pytest.approx(ladder.SAFETY * noise["h_rim"] * 2e-4)
    assert floor["restitution"] == pytest.approx(ladder.SAFETY * noise["restitution"] * 0.9)
    assert floor["x_min"] == 0.0 and floor["h_axis"] == 0.0  # on the axis; a missing value
    rim = axis | {"x_min": 0.07}  # beyond RIM_X R = 0.01: the rim's noise
    floor = ladder.noise_floor(rim, 2, radius)
    assert floor["h_min"] == pytest.approx(ladder.SAFETY * ladder.NOISE[2]["h_rim"] * 1e-4)
    assert floor["x_min"] == pytest.approx(ladder.SAFETY * ladder.NOISE[2]["x_rim"] * 0.07)


def test_a_ringing_rim_widens_its_own_floor():
    # the rim's floor is the larger of the calibrated share and the run's wiggle
    from dragkit.fsi.control.history import neck_plateau

    t = np.linspace(0.0, 1.0, 201)
    x = np.where((t > 0.2) & (t < 0.8), 0.07, 0.0)  # the neck at the rim in 0.2 < t < 0.8
    trend = 1e-4 * (1.0 + (t - 0.5) ** 2)
    ringing = trend * (1.0 + 0.03 * np.sin(2 * np.pi * 12 * t))  # 3 % ringing, 12 periods
    found = neck_plateau(t, ringing, x)
    assert found["neck_arrival"] == pytest.approx(0.205) and found["neck_departure"] == \
        pytest.approx(0.795)
    assert found["neck_dips"] == 7  # the ringing's minima within the span
    # a sine's RMS is its amplitude over sqrt 2 (the cubic takes the trend, not the ringing)
    assert found["neck_wiggle"] == pytest.approx(0.03 / 2**0.5, rel=0.1)
    smooth = neck_plateau(t, trend, x)  # one dip, the trend's own minimum, and no wiggle
    assert smooth["neck_dips"] == 1 and smooth["neck_wiggle"] < 1e-12
    # the trend (1 + (t - 0.5)^2) is lowest at t = 0.5, the middle of 0.205 ... 0.795
    assert smooth["neck_trend_lowest"] == pytest.approx(0.5, abs=2e-3)
    row = {"h_min": 1e-4, "x_min": 0.07, "h_rim": 1e-4, "h_axis": 2e-4}
    floor = ladder.noise_floor(row, 3, 0.2, found)
    assert floor["h_rim"] == floor["h_min"] == pytest.approx(
        ladder.SAFETY * found["neck_wiggle"] * 1e-4)
    assert floor["h_axis"] == ladder.noise_floor(row, 3, 0.2)["h_axis"]  # the axis: unchanged
    quiet = ladder.noise_floor(row, 3, 0.2, found | {"neck_wiggle": 1e-6})  # below the share
    assert quiet["h_rim"] == pytest.approx(ladder.SAFETY * ladder.NOISE[3]["h_rim"] * 1e-4)
    # a lowest point that never leaves the axis (no plateau: the rigid limit) has no contact
    # closing in on the axis, and its axis takes no floor
    rigid = ladder.noise_floor({"h_min": 0.16, "x_min": 0.0, "h_axis": 0.16}, 2, 0.2,
                               neck_plateau(t, trend, np.zeros_like(t)))
    assert rigid["h_min"] == rigid["h_axis"] == 0.0


def test_the_neck_plateau_places_the_turn_and_the_gap_then():
    # the centre of mass turns (w_c rises through 0) at t = 0.35, a quarter into the span
    # 0.205 ... 0.795; a neck thinning on after it to its lowest at t = 0.5 has, at the turn,
    # 1 + 0.15^2 of its lowest gap (the trend 1 + (t - 0.5)^2 of the test above)
    from dragkit.fsi.control.history import neck_plateau

    t = np.linspace(0.0, 1.0, 201)
    x = np.where((t > 0.2) & (t < 0.8), 0.07, 0.0)
    trend = 1e-4 * (1.0 + (t - 0.5) ** 2)
    found = neck_plateau(t, trend, x, w_c=t - 0.35)
    assert found["neck_turn"] == pytest.approx((0.35 - 0.205) / 0.59)
    assert found["neck_at_turn"] == pytest.approx(1.0 + 0.15**2, rel=1e-3)
    # without the velocity, or with a ball that never turns, neither is reported
    assert "neck_turn" not in neck_plateau(t, trend, x)
    assert "neck_turn" not in neck_plateau(t, trend, x, w_c=-np.ones_like(t))


def test_the_retimed_run_lands_two_more_steps_before_the_contact():
    # the shipped sweeps' frames 0.2, 0.4, 0.5, ... take 0.3 and 0.45 (the contact starts at
    # t ~ 0.6): the "-frames" cases the shares were calibrated on
    import dataclasses

    from dragkit.fsi.io.scene import load_scene
    from dragkit.shipped import shipped_dir

    for name in ("fsi-sweep.toml", "fsi-sweep-3d.toml"):
        params = load_scene(shipped_dir("scenes") / name).parameters[-1]
        again = ladder.retimed(params)
        assert set(again.snapshot_times) - set(params.snapshot_times) == {0.3, 0.45}
        assert again == dataclasses.replace(params, snapshot_times=again.snapshot_times)
    # frames 1, 2, ... 7 of t_end = 8 take 1.5 and 2.5; a single frame takes the middle of
    # what follows it, no frame the middle of the run
    plain = dataclasses.replace(params, t_end=8.0, snapshot_times=tuple(range(1, 8)))
    assert ladder.retimed(plain).snapshot_times == (1, 1.5, 2, 2.5, 3, 4, 5, 6, 7)
    assert ladder.retimed(dataclasses.replace(plain, snapshot_times=(2.0,))).snapshot_times \
        == (2.0, 5.0)
    assert ladder.retimed(dataclasses.replace(plain, snapshot_times=())).snapshot_times == (4.0,)


def test_a_retimed_run_noisier_than_the_calibrated_ladders_scales_every_share():
    # N = 3 at mu = 1e-3, level 1 and its retimed run (benchmarks/results/fsi_adapt.json,
    # n3-mu1e-3-r1 and -frames): the restitution moved 2.0e-4 of itself, 5.4 times its
    # calibrated share of 3.7e-5; the energy lost moved less than its share
    level = {"restitution": 0.98, "energy_lost": 0.03, "h_min": 1e-4, "x_min": 0.07,
             "h_rim": 1e-4}
    other = level | {"restitution": 0.98 * (1 + 2.0e-4), "energy_lost": 0.03 * (1 + 1e-4)}
    changes = ladder.retimed_changes(level, other)
    assert changes["restitution"] == pytest.approx(2.0e-4)
    assert changes["h_min"] == 0.0 and "h_axis" not in changes  # a missing result: none
    scale = ladder.noise_scale(level, 3, 0.2, changes=changes)
    assert scale == pytest.approx(2.0e-4 / ladder.NOISE[3]["restitution"])
    floor = ladder.noise_floor(level, 3, 0.2, changes=changes)
    assert floor["restitution"] == pytest.approx(ladder.SAFETY * 2.0e-4 * 0.98)
    # every other share is scaled with it: the results move together
    quiet = ladder.noise_floor(level, 3, 0.2)
    for key in ("energy_lost", "h_min", "h_rim"):
        assert floor[key] == pytest.approx(scale * quiet[key])
    # a rim that rings more than the scaled share takes its wiggle, which no scale multiplies
    neck = {"neck_arrival": 0.6, "neck_departure": 0.7, "neck_wiggle": 0.05}
    ringing = ladder.noise_floor(level, 3, 0.2, neck, changes)
    assert ringing["h_rim"] == ringing["h_min"] == pytest.approx(ladder.SAFETY * 0.05 * 1e-4)
    # a retimed run that moved nothing beyond the shares leaves them as they are; nor does
    # a minimum's time or place (samples, which another grid moves by a step), or the gap of
    # the mechanism that is not the minimum's (here the axis's)
    assert ladder.noise_scale(level, 3, 0.2, changes={"restitution": 1e-6}) == 1.0
    moved = {"t_rim": 100 * ladder.NOISE[3]["t_rim"], "x_rim": 1.0, "h_axis": 1.0}
    assert ladder.noise_scale(level, 3, 0.2, changes=moved) == 1.0
    moved = {"h_rim": 3 * ladder.NOISE[3]["h_rim"]}  # the minimum's gap: it scales
    assert ladder.noise_scale(level, 3, 0.2, changes=moved) == pytest.approx(3.0)
    assert ladder.noise_floor(level, 3, 0.2, changes={"restitution": 1e-6}) == quiet
    assert ladder.retimed_changes({"x_min": 0.0}, {"x_min": 0.01}) == {}  # no relative change


def test_levels_that_do_not_converge_are_bounded_by_their_spread():
    # differences of both signs (the sampling noise of h_min at level 0 did this) or two
    # levels only: SAFETY x the largest difference, no order
    found = ladder.estimate([1.0, 1.01, 0.995])
    assert found.method == "spread" and found.observed_order is None
    assert found.error == pytest.approx(ladder.SAFETY * 0.015)
    assert ladder.estimate([1.0, 1.002]).error == pytest.approx(ladder.SAFETY * 0.002)
    assert ladder.estimate([1.0, None, 1.0]).error is None  # a level without the result


def test_the_ladder_refuses_what_it_cannot_reach_before_any_work():
    for unreachable in (1e-3, 0.02):
        with pytest.raises(InputError, match="reaches rtol >= 0.03"):
            ladder.levels_for(unreachable, None)
    assert ladder.levels_for(0.05, None) == ladder.DEFAULT_LEVELS
    for bad in ((1,), (2, 1), (0, 0, 1), (0, 4), (0, 1.0)):
        with pytest.raises(InputError, match="`levels` must be"):
            ladder.levels_for(None, bad)


@pytest.fixture
def fake(monkeypatch):
    monkeypatch.setattr("dragkit.cli.simulate_fsi.DRIVER", "fsi_fake:run")
    monkeypatch.setattr(fsi_fake, "FAIL_AT", None)
    monkeypatch.setattr(fsi_fake, "CALLS", [])
    return fsi_fake


def _scene(tmp_path):
    from test_cli_fsi import SCENE, SCENES  # the stand-in driver's scene

    path = tmp_path / "fake.toml"
    path.write_text(SCENE.format(reduced=SCENES / "paper-deformable.toml"))
    return path, None


def test_rtol_runs_each_level_as_a_run_of_its_own_with_errors_in_the_json(capsys, tmp_path,
                                                                          fake):
    scene, _ = _scene(tmp_path)
    out = tmp_path / "out"
    code = main(["simulate", str(scene), "--rtol", "0.05", "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    rows = json.loads(captured.out)
    assert [row["mu"] for row in rows] == [0.1, 0.01]
    for row in rows:
        assert [level["resolution"] for level in row["levels"]] == [0, 1, 2]
        assert row["label"].endswith("_r2")
        for key in ("h_min", "t_min", "restitution", "energy_lost", "x_min"):
            assert f"{key}_error" in row
        assert row["h_min_error"] is not None and math.isfinite(row["h_min_error"])
        # level 1 again on another time grid: two more frame times, its own run
        assert row["retimed"]["label"].endswith("_r1_retimed")
        assert row["retimed"]["status"] == "ok"
        # the stand-in's bounce ignores the frame times: another grid moves nothing
        assert row["retimed"]["changes"]["h_min"] == 0.0
    # one folder and one lock per level: the one-writer rule holds per level
    assert sorted(p.name for p in out.iterdir() if p.name.startswith("fake_mu0.1")) == [
        "fake_mu0.1_r0", "fake_mu0.1_r1", "fake_mu0.1_r1_retimed", "fake_mu0.1_r2"]
    assert len(fake.CALLS) == 8
    # Fig. 2's distance table: one row per viscosity, the finest level's
    distance, _ = read_csv_table(out / "fake-fig2-distance.csv")
    assert list(distance["mu"]) == [0.1, 0.01]
    grids = {len(call["frame_times"]) for call in fake.CALLS}
    assert len(grids) == 2 and max(grids) == min(grids) + 2
    # resumed: every level reused, none run again
    code = main(["simulate", str(scene), "--rtol", "0.05", "--out", str(out), "--json",
                 "--resume"])
    assert code == 0 and len(fake.CALLS) == 8


def test_an_rtol_below_the_noise_floor_says_no_finer_ladder_reaches_it(capsys, tmp_path,
                                                                      fake, monkeypatch):
    # a floor of SAFETY x 10 % on the axis (the stand-in's minimum is there, and its contact
    # is taken to have closed in on it): the estimate misses rtol 0.05, and the remedy is a
    # looser rtol, not more levels
    monkeypatch.setitem(ladder.NOISE, 2, ladder.NOISE[2] | {"h_axis": 0.1})
    monkeypatch.setattr(ladder, "neck_plateau",
                        lambda *series: {"neck_arrival": 0.5, "neck_departure": 0.6})
    scene, _ = _scene(tmp_path)
    code = main(["simulate", str(scene), "--rtol", "0.05", "--json"])
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert code == 1
    assert all(row["noise_floor"]["h_min"] == pytest.approx(0.2 * row["h_min"]) for row in rows)
    assert "noise floor alone is 0.2 of it" in captured.err
    assert "ask for rtol >= 0.2" in captured.err and "--levels 1,2,3" not in captured.err


def test_a_run_noisier_than_the_calibrated_ladders_is_noted(capsys, tmp_path, fake,
                                                           monkeypatch):
    # the stand-in's retimed run moves nothing; a scale of 3 stands for one that did
    monkeypatch.setattr(ladder, "noise_scale", lambda *args: 3.0)
    scene, _ = _scene(tmp_path)
    assert main(["simulate", str(scene), "--rtol", "0.5", "--json"]) == 0
    captured = capsys.readouterr()
    rows = json.loads(captured.out)
    assert all(row["retimed"]["noise_scale"] == 3.0 for row in rows)
    assert captured.err.count("moved its results 3 times as far") == 2
    assert "fake_mu0.1_r1_retimed" in captured.err


def test_a_single_run_reports_its_errors_as_unknown(capsys, tmp_path, fake):
    scene, _ = _scene(tmp_path)
    assert main(["simulate", str(scene), "--json"]) == 0
    (row, _) = json.loads(capsys.readouterr().out)
    assert row["h_min_error"] is None and row["restitution_error"] is None


def test_an_unreachable_rtol_is_a_usage_error_before_any_run(capsys, tmp_path, fake):
    scene, _ = _scene(tmp_path)
    code = main(["simulate", str(scene), "--rtol", "1e-6"])
    err = capsys.readouterr().err
    assert code == 2 and "reaches rtol >= 0.03" in err and fake.CALLS == []
    code = main(["simulate", str(scene), "--levels", "0,x"])
    assert code == 2 and "--levels" in capsys.readouterr().err


def test_a_row_meets_rtol_only_with_an_estimate_within_it():
    assert ladder.meets({"h_min": 4e-4, "h_min_error": 3.9e-6}, 0.01)
    assert not ladder.meets({"h_min": 4e-4, "h_min_error": 4.1e-6}, 0.01)
    assert not ladder.meets({"h_min": 4e-4, "h_min_error": None}, 0.5)  # no estimate

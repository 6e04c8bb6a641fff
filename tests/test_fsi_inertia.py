"""The declared effect fluid_inertia: rho_f dv/dt in the fluid of the full model.

The fluid velocity is carried between the conforming meshes (dragkit.fsi.numerics.transfer) and its
inertia integrated by backward Euler; the energy balance is then

    E_kin,solid + E_el + E_kin,fluid + dissipated + numerical = E0 + transfer,

with backward Euler's loss ``numerical`` and the carrying's defect ``transfer`` reported
separately, so that the raw energy residual is |transfer| / E0 (checked here to the Newton
tolerance) and the transfer itself is small. The paper's run (resolution 0) for 0.08 s.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import paper_run

from dragkit.fsi.control import driver
from dragkit.fsi.numerics.fluid import assemble_fluid
from dragkit.fsi.numerics.transfer import FluidField, evaluate
from dragkit.meshing.interface import Container, fluid_mesh

sys.path.insert(0, str(Path(__file__).parent))
from fsi_kill import killed_then_resumed  # noqa: E402
from test_fsi_interface import circle  # noqa: E402

PAPER = paper_run(t_end=0.08, fluid_inertia=True)  # conftest: the paper's run, resolution 0
BOX = Container("box", width=0.8, height=0.8)


@pytest.fixture(scope="module")
def runs():
    return driver.run(PAPER), driver.run(dataclasses.replace(PAPER, fluid_inertia=False))


def test_the_energy_balance_closes_up_to_the_reported_transfer(runs):
    inertia, _ = runs
    assert inertia.status == "ok" and inertia.steps >= 10
    e = inertia.energy
    e0 = inertia.samples[0].kinetic  # the disk's (discrete) kinetic energy at rest fluid
    assert e0 == pytest.approx(0.5 * np.pi * 0.2**2 * 1001.0 * 0.5**2, rel=1e-5)
    balance = e["kinetic"] + e["elastic"] + e["potential"] + e["dissipated"] + e["numerical"]
    assert balance - e0 == pytest.approx(e["transfer"], rel=1e-6, abs=1e-11 * e0)
    assert inertia.energy_residual == pytest.approx(abs(e["transfer"]) / e0, rel=1e-6)
    # measured: transfer 1.7e-5 E0 at t = 0.2 (resolution 0); the fluid holds a few 1e-3 E0
    assert abs(e["transfer"]) < 1e-4 * e0
    assert 0 < e["fluid_kinetic"] < 1e-2 * e0 and 0 < e["numerical"] < e["dissipated"]


def test_inertia_slows_the_ball_by_about_the_added_mass(runs):
    # The fluid at rest takes momentum from the ball: its speed falls below the
    # quasi-static run's by a few rho_f / rho_s (the added mass of a cylinder is rho_f pi R^2,
    # 1e-3 of the disk's; measured 2.4e-3 of |w| at t = 0.2, with the unsteady drag).
    inertia, quasi = runs
    slower = (inertia.samples[-1].w_c - quasi.samples[-1].w_c) / abs(quasi.samples[-1].w_c)
    assert 5e-4 < slower < 1e-2


def test_the_quasi_static_limit_as_rho_f_vanishes(runs):
    _, quasi = runs
    light = driver.run(dataclasses.replace(PAPER, rho_f=1e-4))
    assert light.samples[-1].w_c == pytest.approx(quasi.samples[-1].w_c, rel=1e-6)


def test_a_killed_run_with_inertia_resumes_bit_identically(tmp_path, monkeypatch):
    monkeypatch.setattr(driver, "CHECKPOINT_STEPS", 3)  # the reference's interval too
    reference = driver.run(PAPER)
    resumed = killed_then_resumed(PAPER, tmp_path / "run.ckpt")
    assert [dataclasses.astuple(s) for s in resumed.samples] == \
        [dataclasses.astuple(s) for s in reference.samples]
    assert resumed.energy == reference.energy


def test_a_p2_field_is_carried_exactly_where_the_old_cells_are_straight():
    old = assemble_fluid(fluid_mesh(circle(0.05), BOX, "axis", scale=0.2), 2, pin_pressure=True)
    new = assemble_fluid(fluid_mesh(circle(0.051), BOX, "axis", scale=0.2), 2, pin_pressure=True)

    def quadratic(p):
        return np.vstack([p[0] ** 2 - 3 * p[0] * p[1] + 1, 2 * p[1] ** 2 + p[0]])

    field = FluidField(points=old.mesh.doflocs, cells=old.mesh.dofs.element_dofs,
                       velocity=quadratic(old.mesh.doflocs))
    points = new.mesh.doflocs
    error = np.abs(evaluate(field, points) - quadratic(points)).max(axis=0)
    far = np.hypot(points[0], points[1] - 0.25) > 0.26  # away from the curved cells
    assert error[far].max() < 1e-12
    assert error.max() < 2e-3  # near the body: chord coordinates, or the nearest node

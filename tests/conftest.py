"""Shared test material: the paper's ball and runs, a stand-in drag table, the paper's scene
text, synthetic table files, the stubbed FEM.

Imported by the test modules (``from conftest import ...``) so that each lives once.
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from dragkit.errors import SolverError
from dragkit.fsi.control.records import FSIParameters
from dragkit.tables.fit import exponent_trend, fit_table
from dragkit.tables.io import write_csv

# The paper's §4.2 ball: radius, density, shear modulus (SI)
R, RHO, G = 0.2, 1001.0, 5e4

# The paper's §4.2 full-model run (the disk of radius 0.2, centre 0.5 above the bottom of a
# 0.8 x 0.8 box, moving down at 0.5, mu = 0.1) at the coarse resolution 0
PAPER_RUN = FSIParameters(dim=2, radius=R, rho_s=RHO, G=G, nu=None, mu=0.1, rho_f=1.0,
                          container="box", width=0.8, height=0.8, gap0=0.3, velocity0=-0.5,
                          t_end=1.2, resolution=0)


def paper_run(**changes) -> FSIParameters:
    """The paper's run (PAPER_RUN) with ``changes``."""
    return dataclasses.replace(PAPER_RUN, **changes)


class SentinelError(SolverError):
    """Raised by the stubbed FEM (fixture ``no_fem``): the input passed every check."""


def _reached_fem(*args, **kwargs):
    raise SentinelError("SENTINEL: the request reached the FEM")


@pytest.fixture
def no_fem(monkeypatch):
    """Stub the meshing and the table sweep: a test that gets this far passed validation."""
    for target in ("dragkit.drag_solver.build_meshes", "dragkit.studies.convergence.build_meshes",
                   "dragkit.tables.sweep.build_table"):
        monkeypatch.setattr(target, _reached_fem)

# The paper's §4.1 deformable shell (scenes/paper-deformable.toml) at three viscosities,
# with every effect declared: the scene the scene and simulate tests edit.
PAPER_SCENE = """
[body]
M = 1.0
m = 8.2
k = 1e4
[fluid]
mu = [0.1, 0.01, 0.001]
[drag]
law = "paper"
c1 = 0.1
c2 = 20.0
c3 = 7.4
[initial]
h = 0.3
hdot = -0.5
xi = 0.0
xidot = 0.0
[run]
t_end = 2.0
rtol = 1e-10
[effects]
spring = true
shape_coupling = true
farfield = true
body_force = 0.0
"""


def write_scene(directory, text, name="scene.toml"):
    """Write a scene file; return its path."""
    path = directory / name
    path.write_text(text)
    return path


def edit(text, old, new):
    """``text`` with ``old`` replaced (which must be there)."""
    assert old in text
    return text.replace(old, new)


class FakeTable:
    """The drag-table protocol with an exact law inside its range: c1 h^(-c2 xi - 3/2)."""

    def __init__(self, c1=0.1, c2=20.0, h_range=(1e-4, 10.0), xi_range=(-0.05, 0.05), sign=1.0):
        self.c1, self.c2, self.sign = c1, c2, sign
        self.h_range, self.xi_range = h_range, xi_range

    def __call__(self, h, xi):
        return self.sign * self.c1 * np.asarray(h) ** (-self.c2 * np.asarray(xi) - 1.5)

    def partials(self, h, xi):
        D = self(h, xi)
        return D, (-self.c2 * xi - 1.5) * D / h, -self.c2 * math.log(h) * D


REL_ERROR = 1e-7  # the error_estimate/D written into the synthetic tables (FEM-like)


def write_synthetic_table(directory, name, h, xi, D, *, family, dim):
    """Write NAME.csv + NAME.json as `dragkit table` would (D of shape (n_h, n_xi))."""
    rows = [{"h": float(hv), "xi": float(x), "D": float(D[i, j]),
             "error_estimate": float(REL_ERROR * D[i, j]), "converged": True}
            for j, x in enumerate(xi) for i, hv in enumerate(h)]
    csv_path = directory / f"{name}.csv"
    digest = write_csv(csv_path, rows)
    arrays = {k: np.array([r[k] for r in rows]) for k in ("h", "xi", "D", "error_estimate")}
    fits = fit_table(arrays["h"], arrays["xi"], arrays["D"], arrays["error_estimate"],
                     family=family, dim=dim)
    provenance = {"name": name, "csv": {"file": csv_path.name, "sha256": digest},
                  "spec": {"dim": dim, "family": family.params()},
                  "fit": {"columns": [f.as_dict() if f else None for f in fits],
                          "trend": exponent_trend([f for f in fits if f])}}
    csv_path.with_suffix(".json").write_text(json.dumps(provenance))
    return csv_path


def smallest_jacobian_ratio(mesh) -> float:
    """min over the curved cells of min det J / max det J at a rich quadrature: > 0 where
    every cell maps one-to-one (the check of dragkit.stokes.mesh.to_skfem, as a number)."""
    from skfem.quadrature import get_quadrature

    points, _ = get_quadrature(mesh.refdom, 6)
    det = mesh._mapping().detDF(points)
    return float((det.min(axis=1) / det.max(axis=1)).min())


def modules_loaded_by(code: str, names) -> list[str]:
    """Which of the modules ``names`` a fresh interpreter has loaded after running ``code``."""
    import ast
    import subprocess
    import sys

    probe = f"{code}\nimport sys\nprint(sorted(m for m in {tuple(names)!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout
    return ast.literal_eval(out.strip())

"""The layering of the package (import-linter contracts in pyproject.toml)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    # Layers point downwards; theory, references, plots and the reduced model never import
    # the FEM stack; only dragkit.meshing imports gmsh.
    lint_imports = Path(sys.executable).with_name("lint-imports")  # installed with the extra
    out = subprocess.run([str(lint_imports), "--no-cache"], cwd=ROOT, capture_output=True,
                         text=True)  # a stale cache once hid a broken layer
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout


def test_reduced_model_runs_without_the_fem_stack():
    code = ("import sys; from dragkit.ode import simulate_rebound; simulate_rebound(0.01); "
            "heavy = [m for m in ('skfem', 'gmsh', 'dragkit.stokes') if m in sys.modules]; "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)

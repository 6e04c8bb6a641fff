"""The layering of the package (import-linter contracts in pyproject.toml)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    # Layers point downwards; theory, references, plots and the reduced model never import
    # the FEM stack; only dragkit.meshing imports gmsh; nothing imports dragkit.testing.
    pytest.importorskip("importlinter", reason="import-linter comes with the test extra")
    lint_imports = Path(sys.executable).with_name("lint-imports")  # installed with the extra
    out = subprocess.run([str(lint_imports), "--no-cache"], cwd=ROOT, capture_output=True,
                         text=True)  # a stale cache once hid a broken layer
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout


def test_no_module_of_dragkit_imports_itself_back():
    # An import cycle between two modules (solid.solid and solid.modes had one) hides a
    # layer in a module pair; every import A -> B must have no chain B -> ... -> A.
    grimp = pytest.importorskip("grimp", reason="grimp comes with import-linter")
    graph = grimp.build_graph("dragkit", cache_dir=None)
    cycles = []
    for module in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(module):
            if imported != module and graph.find_shortest_chain(imported, module):
                cycles.append(f"{module} -> {imported}")
    assert not cycles, cycles


def test_reduced_model_runs_without_the_fem_stack():
    code = ("import sys; from dragkit.ode import simulate_rebound; simulate_rebound(0.01); "
            "heavy = [m for m in ('skfem', 'gmsh', 'dragkit.stokes') if m in sys.modules]; "
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def test_the_light_layers_offer_exactly_the_linear_solvers():
    # The CLI (fast --help) and the table specs (no FEM imports) list the solver names
    # themselves; they must be the registry's, plus "auto".
    from typing import get_args

    from dragkit.cli.drag import command
    from dragkit.stokes.linear import SOLVERS
    from dragkit.tables.spec import _TopSpec

    names = {"auto", *SOLVERS}
    option = next(p for p in command.params if p.name == "solver")
    assert set(option.type.choices) == names
    assert set(get_args(_TopSpec.model_fields["solver"].annotation)) == names

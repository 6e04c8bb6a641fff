"""Assemble a computed sweep into its files: rows -> CSV, fits, accuracy -> JSON, registry."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .families import body_theory
from .fit import WINDOW_FACTOR, PowerLawFit, exponent_trend, fit_table
from .io import COLUMNS, git_commit, machine, versions, write_csv, write_provenance
from .records import PointRecord, PointTask
from .registry import update_registry
from .spec import TableSpec
from .store import code_version

__all__ = ["BuiltTable", "COLUMN_NOTES", "table_rows", "write_outputs"]

COLUMN_NOTES = {
    "h": "gap between the body's lowest point and the wall",
    "xi": "deformation parameter of the family (paper §2.2.2)",
    "D": "drag coefficient 2 int |D s_h|^2, force for mu = hdot = 1 (per unit length if N = 2)",
    "D_check": "traction integral on the finest level (a consistency check of D)",
    "error_estimate": "estimated absolute error of D (discretisation + truncation)",
    "dofs": "unknowns of the finest level",
    "seconds": "wall time of the solve (a measurement: differs between runs)",
    "converged": "whether error_estimate <= rtol * D was reached",
    "alpha": "near-contact exponent of the body, psi ~ gamma x^(1+alpha)",
    "gamma": "near-contact prefactor of the body",
    "p_theory": "theory exponent, D ~ h^(-p_theory) (Theorems 2.3-2.4); empty if not a power",
    "L": "radius of the truncated computational domain",
}


@dataclass
class BuiltTable:
    csv_path: Path
    json_path: Path
    report: object
    fits: list[PowerLawFit | None]
    problems: list[dict]


def table_rows(spec: TableSpec, tasks: list[PointTask], records: list[PointRecord]
               ) -> list[dict]:
    """One CSV row per point, in table order."""
    rows = []
    for task, record in zip(tasks, records):
        result = record.result
        body = spec.family(task.xi)
        theory = body_theory(body, spec.dim)
        alpha, gamma = body.local_law
        rows.append({**{k: result.get(k) for k in COLUMNS}, "h": task.h, "xi": task.xi,
                     "alpha": alpha, "gamma": gamma,
                     "p_theory": -theory.exponent if theory.kind == "power" else None})
    return rows


def _problems(tasks, records) -> list[dict]:
    return [{"xi": t.xi, "h": t.h, "failed": bool(r.result.get("failed")),
             "message": r.result.get("message", "")}
            for t, r in zip(tasks, records) if not r.result.get("converged")]


def _column(rows: list[dict], key: str) -> np.ndarray:
    """One column of the rows as floats, NaN where a failed point has no value."""
    return np.array([np.nan if row[key] is None else row[key] for row in rows], float)


def _fits(spec: TableSpec, rows: list[dict]) -> list[PowerLawFit | None]:
    h, xi, D, err = (_column(rows, k) for k in ("h", "xi", "D", "error_estimate"))
    return fit_table(h, xi, D, err, family=spec.family, dim=spec.dim, h_max=spec.fit.h_max,
                     far_field=spec.fit.far_field)


def _accuracy(spec: TableSpec, rows: list[dict]) -> dict:
    from .interpolant import DragTable

    D, err = _column(rows, "D"), _column(rows, "error_estimate")
    shape = (len(spec.xi), len(spec.h))
    if not np.all(np.isfinite(D) & (D > 0)):
        return {"available": False, "reason": "some points have no value"}
    if len(spec.h) < 2:
        return {"available": False, "reason": "a single h value: nothing to interpolate"}
    table = DragTable(spec.h, spec.xi, D.reshape(shape).T, err.reshape(shape).T)
    return {"available": True, **table.accuracy.summary()}


def write_outputs(spec: TableSpec, out_dir: Path, tasks, records, report) -> BuiltTable:
    rows = table_rows(spec, tasks, records)
    csv_path = out_dir / f"{spec.name}.csv"
    json_path = csv_path.with_suffix(".json")
    digest = write_csv(csv_path, rows)
    fits = _fits(spec, rows)
    problems = _problems(tasks, records)
    write_provenance(json_path, {
        "name": spec.name, "description": spec.description,
        "csv": {"file": csv_path.name, "sha256": digest, "rows": len(rows),
                "columns": {c: COLUMN_NOTES[c] for c in COLUMNS}},
        "spec": spec.as_dict(), "spec_file": spec.path.name if spec.path else None,
        "spec_sha256": hashlib.sha256(spec.text.encode()).hexdigest() if spec.text else None,
        "spec_toml": spec.text or None,
        "versions": versions(), "code_version": code_version(), "git": git_commit(),
        "machine": machine(),
        "sweep": {**report.as_dict(), "problems": problems,
                  # the discretization of every solved point: "fem" or "bem" (drag(method=))
                  "methods": sorted({r.result.get("discretization", "fem") for r in records
                                     if not r.result.get("failed")})},
        "fit": {"model": "D ~ C h^-p + c3 per xi (dragkit.tables.fit)",
                "default_window": f"h <= {WINDOW_FACTOR:g} x gap_scale(body)",
                "columns": [f.as_dict() if f else None for f in fits],
                "trend": exponent_trend([f for f in fits if f])},
        "interpolation": {"scheme": "not-a-knot cubic spline of log D over (log h, xi)",
                          **_accuracy(spec, rows)},
    })
    _register(spec, out_dir, csv_path, json_path)
    return BuiltTable(csv_path, json_path, report, fits, problems)


def _register(spec: TableSpec, out_dir: Path, csv_path: Path, json_path: Path) -> None:
    files = [csv_path, json_path]
    if spec.path is not None and spec.path.resolve().parent == out_dir.resolve():
        files.append(spec.path)
    update_registry(out_dir, files)

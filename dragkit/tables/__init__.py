"""Drag tables D(h, xi): specs, resumable sweeps, the result store, table files, fits, import.

Pipeline (one module per stage)::

    spec.py         TOML spec -> TableSpec (family of bodies, grid, rtol), validated
    store.py        content-hash result cache, one JSON file per point, atomic writes
    worker.py       the task run per point (imports the FEM stack lazily)
    sweep.py        local processes or Dask; Ctrl-C and kill -9 lose nothing
    io.py           tidy CSV + JSON provenance (versions, sha256 of the CSV)
    fit.py          near-contact power laws D ~ C h^-p (+ c3) per xi
    interpolant.py  load_table(): a C^2 spline of log D over (log h, xi), with partials
    registry.py     sha256 registry of the shipped tables (pooch style)

Nothing here imports the FEM stack at import time: the reduced model uses
``load_table`` without a single solve. Names are imported on first use.
"""

from importlib import import_module

_EXPORTS = {
    "TableSpec": "dragkit.tables.spec",
    "load_spec": "dragkit.tables.spec",
    "parse_spec": "dragkit.tables.spec",
    "build_table": "dragkit.tables.sweep",
    "SweepReport": "dragkit.tables.sweep",
    "ResultStore": "dragkit.tables.store",
    "read_table": "dragkit.tables.io",
    "fit_power_law": "dragkit.tables.fit",
    "fit_table": "dragkit.tables.fit",
    "PowerLawFit": "dragkit.tables.fit",
    "DragTable": "dragkit.tables.interpolant",
    "TableExtrapolationWarning": "dragkit.tables.interpolant",
    "load_table": "dragkit.tables.interpolant",
    "check_registry": "dragkit.tables.registry",
    "update_registry": "dragkit.tables.registry",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'dragkit.tables' has no attribute {name!r}")

"""``load_table``: a drag table as a smooth, vectorised function D(h, xi) with partials.

No FEM imports: the reduced ODE model imports this module.

Scheme. log D is interpolated over (log h, xi) by the tensor-product cubic
spline through the grid values (scipy's RectBivariateSpline with s = 0,
which is the not-a-knot spline in each direction; a single xi column uses
the 1-D not-a-knot spline). It is C^2, so stiff ODE solvers see a smooth
Jacobian, and it reproduces power laws exactly (log D linear in log h).
Measured on Brenner's exact sphere drag at 41 points for 1e-4 <= h/R <= 10,
the largest interpolation error is 5.6e-6 relative, against 8.0e-5 for
PCHIP (C^1 only) and 3.8e-4 for the natural cubic spline (wrong end
conditions); 8.8e-6 / 1.2e-4 / 4.9e-4 at 36 points.

Outside the grid:
* h below the smallest gap: the fitted near-contact law of the column (see
  fit.py), anchored to the table at h_lo so that D is continuous:
  D = c3 + (D(h_lo, xi) - c3) (h/h_lo)^(-p(xi)), p and c3 splined across xi.
  A column whose fitted c3 is not a small correction there (c3 >= D(h_lo)/2)
  continues as the pure power law (c3 = 0): that column alone, listed in
  ``table.pure_power_columns`` (its xi values) and named in the warning.
  Flagged by ``table.extrapolated(h, xi)``; a TableExtrapolationWarning is
  issued once per table object.
* h above the largest gap, or xi outside the range: OutOfRangeError, unless
  ``clamp=True``: then h and xi are clamped to the range (D held at the edge,
  the partial in the clamped direction is 0).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
from scipy.interpolate import NdBSpline, RectBivariateSpline, make_interp_spline

from ..errors import InputError, OutOfRangeError, TableError
from .accuracy import interpolation_error
from .io import check_values, read_table

__all__ = ["DragTable", "TableExtrapolationWarning", "load_table"]

CHUNK = 2**16  # points evaluated at once: temporaries of 0.5 MB each, whatever the query's size
EDGE_RTOL = 1e-12  # queries this close (relatively) to the edge of the grid count as inside
_LOG_MAX = math.log(np.finfo(float).max) - 1.0  # log of the largest value the law may return
_TINY = np.finfo(float).tiny


class TableExtrapolationWarning(UserWarning):
    """A drag table was evaluated below its smallest gap (the fitted power law is used)."""


class DragTable:
    """D(h, xi) from a table: ``table(h, xi)``, ``table.partials(h, xi)``, ranges, flags.

    Parameters
    ----------
    h, xi : 1-D arrays
        The grid, increasing: n_h gaps h > 0 and n_xi deformations xi.
    D, error : arrays (n_h, n_xi)
        Drag values D > 0 and their absolute error estimates.
    laws : list of dict, optional
        Per xi column, the fitted near-contact law {"p", "c3"} used below h_lo;
        without it, h < h_lo raises OutOfRangeError.
    clamp : bool
        Clamp h > h_hi and xi outside the range instead of raising.
    source : str
        A name for messages (the CSV path).
    """

    def __init__(self, h, xi, D, error, laws=None, *, clamp: bool = False,
                 source: str = "table", provenance: dict | None = None):
        self.grid_h, self.grid_xi = np.asarray(h, float), np.asarray(xi, float)
        if self.grid_h.size < 2:
            raise TableError(f"table {source}: interpolating in h needs at least 2 gaps; the "
                             f"table has {self.grid_h.size}. Give more h values in its spec.")
        self.D_grid, self.error_grid = np.asarray(D, float), np.asarray(error, float)
        self.clamp, self.source = bool(clamp), source
        self.provenance = provenance or {}
        self.h_range = (float(self.grid_h[0]), float(self.grid_h[-1]))
        self.xi_range = (float(self.grid_xi[0]), float(self.grid_xi[-1]))
        self._u = np.log(self.grid_h)
        self._logD = np.log(self.D_grid)
        self._surface = _Surface(self._u, self.grid_xi, self._logD)
        self._law = _BelowLaw(self, laws) if laws else None
        # the xi columns continued below h_lo without their c3 (see the module docstring)
        self.pure_power_columns = self._law.pure_power_columns if self._law else ()
        self._warned = False
        self.accuracy = interpolation_error(self._u, self.grid_xi, self._logD,
                                            self.error_grid / self.D_grid)

    # --- the protocol -----------------------------------------------------------------
    def __call__(self, h, xi=None):
        """D(h, xi), vectorised (numpy broadcasting); floats in, float out."""
        return self._values(h, xi, 1)[0]

    def partials(self, h, xi=None):
        """(D, dD/dh, dD/dxi) at (h, xi): analytic derivatives of the interpolant."""
        return self._values(h, xi, 3)

    def _values(self, h, xi, count: int):
        """The first ``count`` of (D, dD/dh, dD/dxi), evaluated CHUNK points at a time: the
        memory beyond the results stays bounded however many points are asked for."""
        if xi is None:
            xi = self._default_xi()
        if isinstance(h, float | int) and isinstance(xi, float | int):
            return self._scalar(float(h), float(xi))[:count]
        h, xi = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        flat_h, flat_xi = h.reshape(-1), xi.reshape(-1)
        out = [np.empty(flat_h.size) for _ in range(count)]
        for start in range(0, flat_h.size, CHUNK):
            part = slice(start, start + CHUNK)
            for target, value in zip(out, self._evaluate(flat_h[part], flat_xi[part])):
                target[part] = value
        return tuple(values.reshape(h.shape) for values in out)

    def extrapolated(self, h, xi=None):
        """True where (h, xi) lies below the table's smallest gap (the fitted law is used)."""
        h = np.asarray(h, float)
        flags = h < self.h_range[0] * (1.0 - EDGE_RTOL)
        if xi is not None:
            flags = np.broadcast_arrays(flags, np.asarray(xi, float))[0].copy()
        return flags if flags.ndim else bool(flags)

    def error_estimate(self, h, xi=None):
        """Estimated relative error of D(h, xi) inside the grid; NaN below h_lo.

        The sum of (1) the interpolation error of the spline, from the
        difference between the spline and the spline through every other node
        (see accuracy.py), and (2) the propagated FEM error: 2 x the largest
        error_estimate/D of the nodes around the point. Not estimated across xi
        for fewer than 7 xi columns (``table.accuracy.xi_estimated``).
        """
        if xi is None:
            xi = self._default_xi()
        h, xi = np.broadcast_arrays(np.asarray(h, float), np.asarray(xi, float))
        hq, xq, below, _ = self._locate(h.ravel(), xi.ravel())
        estimate = self.accuracy.at(np.log(hq), xq)
        estimate[below] = np.nan
        return estimate.reshape(h.shape) if h.ndim else float(estimate[0])

    @property
    def fits(self) -> list[dict]:
        return list(self.provenance.get("fit", {}).get("columns", []))

    def __repr__(self) -> str:
        (h0, h1), (x0, x1) = self.h_range, self.xi_range
        return (f"DragTable({self.source!r}: {self.grid_h.size} h in [{h0:g}, {h1:g}] x "
                f"{self.grid_xi.size} xi in [{x0:g}, {x1:g}], clamp={self.clamp})")

    # --- evaluation -------------------------------------------------------------------
    def _default_xi(self) -> float:
        if self.grid_xi.size != 1:
            raise InputError(f"table {self.source} has {self.grid_xi.size} xi columns; "
                             "call it as table(h, xi).")
        return float(self.grid_xi[0])

    def _scalar(self, h: float, xi: float):
        (h_lo, h_hi), (x_lo, x_hi) = self.h_range, self.xi_range
        if h_lo <= h <= h_hi and x_lo <= xi <= x_hi:  # the hot path of an ODE solver
            f, f_u, f_xi = (float(v) for v in self._surface.values(math.log(h), xi))
            D = math.exp(f)
            return D, D * f_u / h, D * f_xi
        D, D_h, D_xi = self._evaluate(np.array([h]), np.array([xi]))
        return float(D[0]), float(D_h[0]), float(D_xi[0])

    def _evaluate(self, h, xi):
        hq, xq, below, (above, outside) = self._locate(h, xi)
        f, f_u, f_xi = self._surface.values(np.log(hq), xq)
        D = np.exp(f)
        D_h, D_xi = D * f_u / hq, D * f_xi
        if below.any():
            self._warn_below(h[below])
            D[below], D_h[below], D_xi[below] = self._law.values(h[below], xq[below])
        D_h[above] = 0.0  # clamped above the grid: no h dependence
        D_xi[outside] = 0.0  # clamped in xi
        return D, D_h, D_xi

    def _locate(self, h, xi):
        """(h and xi clipped into the grid, below-h_lo mask, (above, outside) masks).

        Raises OutOfRangeError above h_hi or outside the xi range unless clamp=True.
        """
        if not np.all(np.isfinite(h)) or np.any(h <= 0):
            bad = h[~(np.isfinite(h) & (h > 0))][0]
            raise InputError(f"table {self.source}: `h` must be a finite gap > 0; got {bad!r}.")
        if not np.all(np.isfinite(xi)):
            bad = xi[~np.isfinite(xi)][0]
            raise InputError(f"table {self.source}: `xi` must be finite; got {bad!r}.")
        (h_lo, h_hi), (x_lo, x_hi) = self.h_range, self.xi_range
        above = h > h_hi * (1 + EDGE_RTOL)
        slack = EDGE_RTOL * max(1.0, abs(x_lo), abs(x_hi))
        outside = (xi < x_lo - slack) | (xi > x_hi + slack)
        below = h < h_lo * (1 - EDGE_RTOL)
        if not self.clamp and (above.any() or outside.any()):
            raise self._out_of_range(h, xi, above, outside)
        if below.any() and self._law is None:
            raise OutOfRangeError(
                f"table {self.source}: h = {h[below].min():g} is below the smallest gap "
                f"{h_lo:g} and the table has no fitted near-contact law to continue with "
                "(too few points per column); extend the grid to smaller h.")
        return np.clip(h, h_lo, h_hi), np.clip(xi, x_lo, x_hi), below, (above, outside)

    def _out_of_range(self, h, xi, above, outside) -> OutOfRangeError:
        (h_lo, h_hi), (x_lo, x_hi) = self.h_range, self.xi_range
        what = (f"h = {h[above].max():g} is above the largest gap {h_hi:g}" if above.any()
                else f"xi = {xi[outside][0]:g} is outside [{x_lo:g}, {x_hi:g}]")
        return OutOfRangeError(
            f"table {self.source}: {what} (the table covers {h_lo:g} <= h <= {h_hi:g}, "
            f"{x_lo:g} <= xi <= {x_hi:g}). Load it with clamp=True to hold D at the edge, "
            "or extend the grid of its spec.")

    def _warn_below(self, h) -> None:
        if self._warned:
            return
        self._warned = True
        warnings.warn(TableExtrapolationWarning(
            f"table {self.source}: h = {h.min():g} is below the smallest gap "
            f"{self.h_range[0]:g}; D continues as the fitted near-contact power law "
            "(table.extrapolated(h, xi) flags these points; warned once per table)."
            + (f" Its fitted c3 is too large to continue at xi = {self.pure_power_columns}: "
               "there the pure power law is used." if self.pure_power_columns else "")),
            stacklevel=4)


class _Surface:
    """log D over (u = log h, xi) and its two first partials: the C^2 cubic spline.

    One column: the 1-D spline in u. Several: the tensor-product spline of
    degree min(3, n - 1) per direction, evaluated by FITPACK; where a direction
    has only 2 nodes (degree 1) FITPACK evaluates no first derivative, so the
    same spline is evaluated as an NdBSpline.
    """

    def __init__(self, u, xi, logD):
        ku, kxi = min(3, u.size - 1), min(3, xi.size - 1)
        self._line = self._spline = self._nd = None
        if xi.size == 1:
            self._line = make_interp_spline(u, logD[:, 0], k=ku)
            self._slope = self._line.derivative()
            return
        spline = RectBivariateSpline(u, xi, logD, kx=ku, ky=kxi, s=0)
        if min(ku, kxi) >= 2:
            self._spline = spline
        else:
            tu, txi, c = spline.tck
            self._nd = NdBSpline((tu, txi), c.reshape(tu.size - ku - 1, txi.size - kxi - 1),
                                 (ku, kxi))

    def values(self, u, xi):
        if self._line is not None:
            return self._line(u), self._slope(u), np.zeros_like(u)
        if self._spline is not None:
            ev = self._spline.ev
            return ev(u, xi), ev(u, xi, dx=1), ev(u, xi, dy=1)
        points = np.stack(np.broadcast_arrays(np.asarray(u, float), np.asarray(xi, float)), -1)
        return self._nd(points), self._nd(points, nu=(1, 0)), self._nd(points, nu=(0, 1))


class _BelowLaw:
    """D = c3 + (D(h_lo, xi) - c3) (h/h_lo)^(-p(xi)) below the grid, with its partials."""

    def __init__(self, table: DragTable, laws: list[dict]):
        self._table = table
        xi = table.grid_xi
        p = np.array([law["p"] for law in laws], float)
        c3 = np.array([law.get("c3") or 0.0 for law in laws], float)
        large = c3 >= 0.5 * table.D_grid[0]  # the constant must stay a small correction
        self.pure_power_columns = tuple(float(x) for x in xi[large])
        c3 = np.where(large, 0.0, c3)
        self._p, self._c3 = _CrossSpline(xi, p), _CrossSpline(xi, c3)

    def values(self, h, xi):
        table = self._table
        h_lo = table.h_range[0]
        f, _, f_xi = table._surface.values(np.full_like(h, math.log(h_lo)), xi)
        D0, D0_xi = np.exp(f), np.exp(f) * f_xi
        (p, p_xi), (c3, c3_xi) = self._p(xi), self._c3(xi)
        log_ratio = np.log(h / h_lo)
        A = D0 - c3
        # D_h ~ p D / h is the largest of the three: it must stay within a double
        log_D_h = np.log(np.abs(p * A) + _TINY) - p * log_ratio - np.log(h)
        if np.any(log_D_h > _LOG_MAX):
            worst = int(np.argmax(log_D_h))
            h_min = h[worst] * math.exp((log_D_h[worst] - _LOG_MAX) / (p[worst] + 1.0))
            raise OutOfRangeError(
                f"table {table.source}: at h = {h[worst]:g} the near-contact law continuing "
                f"the table below its smallest gap {h_lo:g} (D ~ h^-{p[worst]:.3g}) exceeds "
                f"what a double holds; it can be evaluated for h >= {h_min:.3g}. Query larger "
                "gaps, or stop the simulation before the gap closes that far.")
        r = np.exp(-p * log_ratio)
        D = c3 + A * r
        D_h = -p * A * r / h
        D_xi = c3_xi + (D0_xi - c3_xi) * r - A * r * p_xi * log_ratio
        return D, D_h, D_xi


class _CrossSpline:
    """A per-column quantity splined across xi (constant for a single column): value, slope."""

    def __init__(self, xi, values):
        self._constant = values[0] if xi.size == 1 else None
        if xi.size > 1:
            self._spline = make_interp_spline(xi, values, k=min(3, xi.size - 1))
            self._slope = self._spline.derivative()

    def __call__(self, xi):
        if self._constant is not None:
            return np.full_like(xi, self._constant), np.zeros_like(xi)
        return self._spline(xi), self._slope(xi)


def load_table(path: str | Path, *, clamp: bool = False) -> DragTable:
    """Load a drag table NAME.csv (checked against the sha256 in NAME.json) as a DragTable.

    Parameters
    ----------
    path : path of the CSV (its provenance NAME.json must lie beside it), or the name of
        a shipped table: "sphere", "cylinder", "d1" (also in an installed wheel).
    clamp : clamp h above the table and xi outside it (instead of OutOfRangeError).

    Raises
    ------
    TableError
        The JSON is missing, the CSV does not match its sha256, columns are
        missing, the points do not form a full (h, xi) grid, or a point has no
        positive finite D.
    """
    data = read_table(path)
    check_values(data)
    h, xi, D, error = _grid(data)
    laws = [column for column in data.provenance.get("fit", {}).get("columns", []) if column]
    if len(laws) != xi.size or any(law.get("p") is None for law in laws):
        laws = None
    return DragTable(h, xi, D, error, laws, clamp=clamp, source=str(data.path),
                     provenance=data.provenance)


def _grid(data):
    h_col, xi_col = data["h"], data["xi"]
    h, xi = np.unique(h_col), np.unique(xi_col)
    if h.size * xi.size != len(data):
        raise TableError(f"{data.path}: the {len(data)} rows do not form a full grid of "
                         f"{h.size} h x {xi.size} xi values; regenerate the table.")
    i, j = np.searchsorted(h, h_col), np.searchsorted(xi, xi_col)
    D = np.full((h.size, xi.size), np.nan)
    error = np.full_like(D, np.nan)
    D[i, j], error[i, j] = data["D"], data["error_estimate"]
    if np.isnan(error).any():
        raise TableError(f"{data.path}: a point has no error_estimate; regenerate the table.")
    return h, xi, D, error

"""The verdict on the paper's drag law: fits of c1 h^(-c2 xi - p0) + c3 to a drag table.

The paper's §4.1 law is 𝒟(h, xi) = c1 h^(-c2 xi - 3/2) + c3 (N = 2: the exponent
3/2 of the cylinder, eq. (eq:drag2), plus c2 xi for the flattening; Remark 3.4's
d1); its N = 3 analogue has the sphere's exponent 1. Both are fitted to every
converged point of a table by weighted least squares on the relative residual
(model - D)/sigma, sigma = the point's FEM error estimate (as the table fits do),
and reported with their residuals (relative, and in units of sigma) and the standard
error of c2 (and of a free p0), from the fit's covariance scaled by chi2 per degree of
freedom: the law's misfit, far above the FEM errors, is what limits them. A third fit
frees the base exponent p0. Every fit is made twice: weighted by the FEM errors, and by
the relative residual alone (``weighting``); where they differ by more than their
standard errors, the law does not describe the table and c2 is a matter of weights.

Whether log D is linear in xi at fixed h (the law's form) is tested per gap: the
rms residual of a linear and of a quadratic polynomial in xi, in log D, against
the FEM error (sigma / D); the local c2(h) = -(d log D / d xi at xi = 0) / log h
is what the law takes as a constant.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError

__all__ = ["LAWS", "WEIGHTINGS", "LawFit", "fit_law", "linearity", "verdict"]

LAWS = {"paper-N2": 1.5, "analogue-N3": 1.0, "free-p0": None}  # name -> base exponent p0
PAPER = {"c1": 0.1, "c2": 20.0, "c3": 7.4}  # §4.1
_MIN_POINTS = 4


@dataclass(frozen=True)
class LawFit:
    """c1 h^(-c2 xi - p0) + c3 fitted to a table; residuals relative and in sigma units."""

    law: str
    weighting: str
    p0: float
    c1: float
    c2: float
    c3: float
    points: int
    rel_residual_max: float
    rel_residual_rms: float
    chi2_dof: float  # mean square of (model - D)/sigma per degree of freedom
    c2_se: float = float("nan")  # standard error of c2: the fit's covariance scaled by chi2_dof
    p0_se: float = float("nan")  # ... of p0 (free-p0 only; 0 where p0 is fixed)

    def as_dict(self) -> dict:
        return asdict(self)


def _model(params, h, xi, p0):
    log_c1, c2, c3 = params[:3]
    p = p0 if p0 is not None else params[3]
    return np.exp(log_c1 - (c2 * xi + p) * np.log(h)) + c3


WEIGHTINGS = ("fem", "relative")


def fit_law(h, xi, D, error, law: str = "paper-N2", weighting: str = "fem") -> LawFit:
    """Fit one of LAWS to the points (h, xi, D, error); failed points (NaN) are left out.

    ``weighting``: "fem", residuals in units of each point's FEM error (the table fits'
    rule); "relative", every point's relative residual alike, the rule that suits a law
    whose misfit is far above the FEM errors (chi2_dof >> 1), where the FEM weights let a
    few points decide (measured: c2 of the paper's law on the N = 2 mode table of a ball
    mesh refined by hand at the rim, surface growth 0.015, went from 2.005 to 1.845 between
    two runs whose solid matrices differed in rounding, four times its standard error).
    """
    if weighting not in WEIGHTINGS:
        raise InputError(f"`weighting` must be one of {', '.join(WEIGHTINGS)}; got "
                         f"{weighting!r}.")
    from scipy.optimize import least_squares

    if law not in LAWS:
        raise InputError(f"`law` must be one of {', '.join(LAWS)}; got {law!r}.")
    h, xi, D, error = (np.asarray(a, float) for a in (h, xi, D, error))
    use = np.isfinite(D) & (D > 0) & np.isfinite(error) & (error > 0)
    h, xi, D, error = h[use], xi[use], D[use], error[use]
    p0 = LAWS[law]
    if np.unique(xi).size < 2:
        raise InputError(f"the law fit needs drags at two or more xi to find c2; the table has "
                         f"{np.unique(xi).size} (the full model visited no deformation range).")
    n_params = 3 if p0 is not None else 4
    if h.size < max(_MIN_POINTS, n_params + 1):
        raise InputError(f"the law fit needs at least {max(_MIN_POINTS, n_params + 1)} converged "
                         f"points; the table has {h.size}.")
    start = [np.log(np.median(D * h ** (p0 or 1.5))), 0.0, 0.5 * D.min()] + (
        [] if p0 is not None else [1.5])
    weight = 1.0 / (error if weighting == "fem" else D)

    def residual(params):
        return (_model(params, h, xi, p0) - D) * weight

    best = least_squares(residual, start, x_scale="jac", method="trf",
                         bounds=([-np.inf, -np.inf, 0.0] + ([] if p0 is not None else [0.0]),
                                 [np.inf] * n_params))
    relative = _model(best.x, h, xi, p0) / D - 1.0
    dof = max(h.size - n_params, 1)
    chi2_dof = float(np.sum(best.fun**2) / dof)
    se = _standard_errors(best.jac, chi2_dof)
    return LawFit(law=law, weighting=weighting, p0=float(p0 if p0 is not None else best.x[3]),
                  c1=float(np.exp(best.x[0])), c2=float(best.x[1]), c3=float(best.x[2]),
                  points=int(h.size), rel_residual_max=float(np.abs(relative).max()),
                  rel_residual_rms=float(np.sqrt(np.mean(relative**2))),
                  chi2_dof=chi2_dof, c2_se=float(se[1]),
                  p0_se=float(se[3]) if p0 is None else 0.0)


def _standard_errors(jac: np.ndarray, chi2_dof: float) -> np.ndarray:
    """sqrt(diag((J^T J)^-1) chi2_dof): the parameters' standard errors, the misfit included.

    The covariance of the weighted residuals is scaled by chi2_dof, which for a law that
    misfits far above the weights (chi2_dof >> 1) is the misfit: the errors say how well
    the points pin a parameter given how badly the law fits them (NaN where the
    pseudo-inverse fails).
    """
    J = np.asarray(jac, float)
    try:
        covariance = np.linalg.pinv(J.T @ J) * chi2_dof
    except np.linalg.LinAlgError:
        return np.full(J.shape[1], np.nan)
    return np.sqrt(np.clip(np.diag(covariance), 0.0, None))


def linearity(h, xi, D, error) -> list[dict]:
    """Per gap: is log D linear in xi? rms residuals of degree 1 and 2 fits, c2(h)."""
    h, xi, D, error = (np.asarray(a, float) for a in (h, xi, D, error))
    rows = []
    for value in np.unique(h):
        use = (h == value) & np.isfinite(D) & (D > 0)
        if np.count_nonzero(use) < 4:
            continue
        x, y = xi[use], np.log(D[use])
        sigma = float(np.max(error[use] / D[use]))
        line, quad = np.polyfit(x, y, 1), np.polyfit(x, y, 2)
        rms1 = float(np.sqrt(np.mean((np.polyval(line, x) - y) ** 2)))
        rms2 = float(np.sqrt(np.mean((np.polyval(quad, x) - y) ** 2)))
        slope0 = float(quad[1])  # d log D / d xi at xi = 0 from the quadratic
        rows.append({"h": float(value), "points": int(x.size), "rms_linear": rms1,
                     "rms_quadratic": rms2, "fem_error": sigma,
                     "linear_within_fem_error": bool(rms1 <= 2.0 * sigma),
                     "slope_dlogD_dxi": slope0, "curvature": float(2.0 * quad[0]),
                     "c2_local": float(-slope0 / np.log(value)) if value != 1.0 else None})
    return rows


def verdict(columns: dict) -> dict:
    """All fits and the linearity test of a table's columns (h, xi, D, error_estimate)."""
    args = (columns["h"], columns["xi"], columns["D"], columns["error_estimate"])
    fits = []
    for weighting in WEIGHTINGS:
        for name in LAWS:
            try:
                fits.append(fit_law(*args, law=name, weighting=weighting).as_dict())
            except InputError as problem:
                fits.append({"law": name, "weighting": weighting, "error": str(problem)})
    return {"fits": fits, "linearity": linearity(*args), "paper": dict(PAPER)}

"""Error estimates of computed drags: Richardson extrapolation and the truncation model (pure)."""

from .richardson import Extrapolation, extrapolate
from .truncation import truncation_error, truncation_radius

__all__ = ["Extrapolation", "extrapolate", "truncation_error", "truncation_radius"]

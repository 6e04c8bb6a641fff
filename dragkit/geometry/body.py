"""The interface every body provides, and what all bodies share (pure numpy).

A body is described at h = 0 with its lowest point at z = 0: at the origin,
on the axis x = 0, except for a dimpled ``profile`` (lowest point at
x = ``lowest_x`` > 0, psi(0) > 0). Its lower surface is the graph z = psi(x),
0 <= x <= lower_width (paper §2.3, eq:drag1); the gap is g(x; h) = h + psi(x)
(eq. gh+). Its outline is a tuple of pieces (:mod:`.pieces`) from the bottom
point on the axis to the top point on the axis; the first pieces carry the
lower surface, changing at the abscissae ``lower_joints``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Body:
    """Common interface of the bodies; subclasses define the profile and the outline."""

    kind: str = field(init=False, default="body")

    # --- to be provided by subclasses -------------------------------------------------
    def profile(self, x):  # pragma: no cover - abstract
        """psi(x): height of the lower surface above the lowest point, 0 <= x <= lower_width."""
        raise NotImplementedError

    def slope(self, x):  # pragma: no cover - abstract
        """psi'(x), 0 <= x < lower_width."""
        raise NotImplementedError

    @property
    def outline(self) -> tuple:  # pragma: no cover - abstract
        """Boundary pieces from the lowest point (0, 0) to the top point on the axis."""
        raise NotImplementedError

    @property
    def half_width(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def height(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def local_law(self) -> tuple[float, float]:  # pragma: no cover - abstract
        """(alpha, gamma) of the near-contact shape psi(x) ~ gamma x^(1+alpha)."""
        raise NotImplementedError

    def params(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    # --- defaults that the new bodies refine ------------------------------------------
    @property
    def lower_joints(self) -> tuple[float, ...]:
        """Abscissae where the lower surface passes from one outline piece to the next."""
        return ()

    @property
    def lower_width(self) -> float:
        """Where the lower surface (a graph over x) ends: the lubrication integrals stop here."""
        return self.half_width

    @property
    def lower_extent(self) -> float:
        """The largest x at which the meshing's gap block may end (below the widest point)."""
        return 0.9 * self.half_width

    @property
    def lowest_x(self) -> float:
        """Where psi = 0, the lowest point: 0 (the axis) but for a dimple."""
        return 0.0

    @property
    def contact_radius(self) -> float:
        """Radius a of a flat bottom (psi = 0 on [0, a]); 0 for a curved lowest point."""
        return 0.0

    def feature_size(self, x: float, z: float) -> float:
        """The length that caps the mesh size on the body near (x, z): its scale by default."""
        return self.scale

    def column_scale(self, x: np.ndarray, x_h: float, h: float) -> np.ndarray:
        """The length on which the gap flow varies at abscissa x (gap block columns)."""
        return np.maximum(x, x_h)

    def sampling_error(self, h: float, dim: int) -> float:
        """Estimated relative change of D from the body's own discretisation (0: exact)."""
        return 0.0

    # --- shared -----------------------------------------------------------------------
    def gap(self, x, h: float):
        """g(x; h) = h + psi(x), the gap height under the body at distance x from the axis."""
        return h + self.profile(x)

    @property
    def scale(self) -> float:
        """A length that sizes the body: its largest extent (half-width or height)."""
        return max(self.half_width, 0.5 * self.height)

    def distance(self, x: float, z: float, h: float) -> float:
        """Approximate distance from (x, z) to the body placed at height h (for mesh sizes)."""
        return min(piece.distance(x, z - h) for piece in self.outline)

    def local_feature_size(self, x: float, z: float, h: float) -> float:
        """min(scale, curvature radius of the piece nearest (x, z)) for the body at height h."""
        nearest = min(self.outline, key=lambda piece: piece.distance(x, z - h))
        return min(self.scale, nearest.curvature_radius(x, z - h))

    def placed(self, h: float) -> tuple:
        """The outline pieces of the body at height h (absolute coordinates)."""
        return tuple(piece.lifted(h) for piece in self.outline)

    def placed_from(self, h: float, x: float) -> tuple:
        """The outline pieces at height h from the lower-surface point at abscissa x to the top.

        ``x`` must lie on the lower surface (0 <= x <= lower_width).
        """
        pieces = self.placed(h)
        k = int(np.searchsorted(np.asarray(self.lower_joints), x, side="right"))
        z = h + float(self.profile(x))
        return (pieces[k].cut_from(x, z), *pieces[k + 1:])

    def piece_index(self, x) -> np.ndarray:
        """Index in ``outline`` of the piece carrying the lower surface at abscissa x."""
        x = np.asarray(x, dtype=float)
        return np.searchsorted(np.asarray(self.lower_joints), x, side="left")

    def summary(self) -> dict:
        """The parameters that name the body in labels and file names (short values)."""
        return {k: v for k, v in self.params().items() if k != "kind"}

    def label(self) -> str:
        return " ".join(f"{k}={_short(v)}" for k, v in self.summary().items())


def _short(value) -> str:
    if isinstance(value, float | int) and not isinstance(value, bool):
        return f"{value:g}"
    return str(value)


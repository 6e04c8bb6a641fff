"""Shell mass M, inner mass m and spring k of the reduced model, from the ball's lowest mode.

The reduced model (paper §2.2.2, eqs. red-model2 and red-model1) is a rigid shell of
mass M at gap h with an inner mass m on a spring k of elongation xi. The ball of the
full model (§2.1, §4.2) is reduced to its rigid translation and ONE mode: the lowest
axisymmetric (N = 3) or mirror-symmetric (N = 2) mode that moves the bottom point
towards the centre (N = 2: the elliptic mode; N = 3: the oblate-prolate l = 2 mode),
from the linearisation of the incompressible neo-Hookean solid on the full model's
own reference mesh (:func:`dragkit.solid.modes`).

Let phi be that mode scaled so that the bottom point moves up by 1 (u_z = +1 there),
and xi_b = q the amplitude: the decrease of the distance between the bottom point
and the centre of mass (which a mode, orthogonal to the translation, leaves at
rest). Its modal mass and stiffness (full body: both halves for N = 2, 2 pi for N = 3)

    m_b = phi^T M phi,     k_b = m_b omega^2,

make the mode's kinetic and elastic energies exactly (1/2) m_b xi_b'^2 and
(1/2) k_b xi_b^2 (energy equivalence of the mode). Two maps to (M, m, k) follow:

``modal`` (the issue's prescription): xi = xi_b, m = m_b, k = k_b, M = M_tot - m.
    The mode's energies are matched, but not the ball's: the reduced model's kinetic
    energy (1/2) M h'^2 + (1/2) m (h' - xi')^2 differs from the ball's
    (1/2) M_tot z_c'^2 + (1/2) m_b xi_b'^2 (z_c = h + R - xi_b) unless M = 0.
``driving-point`` (the default): the two-mass chain whose response at the shell
    (the bottom, where the fluid force acts) is the ball's, exactly. Both systems
    are linear with two degrees of freedom and the force acting on h; they agree
    iff their total mass, their impulsive mass at h and their frequency agree:

        M + m = M_tot,   1/M = 1/M_tot + 1/m_b,   k (1/M + 1/m) = omega^2,

    i.e. M = m_b M_tot / (M_tot + m_b), m = M_tot^2 / (M_tot + m_b),
    k = k_b (m / M_tot)^2, and xi = (M_tot / m) xi_b. Then the kinetic AND the
    elastic energy of the whole ball equal those of the reduced model for every
    motion (h, xi_b), and so does its momentum: the reduced model is the ball's
    rigid-plus-one-mode truncation, with the fluid force lumped at the bottom point.

The drag table of the derived scene is labelled by the reduced model's xi
(``xi_per_xi_b`` converts).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError

__all__ = ["MAPPINGS", "BallMode", "Reduction", "ball_mode", "reduce_mode"]

MAPPINGS = ("driving-point", "modal")
MODES_SEARCHED = 6  # lowest elastic modes searched for the one that moves the bottom
BOTTOM_SHARE = 0.1  # the bottom's |u_z| must reach this share of the mode's largest displacement


@dataclass(frozen=True)
class BallMode:
    """The ball's lowest mode that moves the bottom point, on its reference mesh.

    ``surface`` (2, k): the interface nodes (x, z) from the bottom point (0, -R) to
    the top (0, R), centre at the origin; ``shape`` (2, k): the mode's displacement
    there, scaled to u_z = +1 at the bottom point. ``omega`` in rad per unit time;
    ``m_b``, ``k_b``, ``M_total``: full-body values (the scene's units; N = 2 per
    unit length).
    """

    dim: int
    radius: float
    rho: float
    G: float
    resolution: int
    index: int  # position among the elastic modes (0 = the lowest)
    omega: float
    m_b: float
    k_b: float
    M_total: float
    surface: np.ndarray
    shape: np.ndarray
    size_bottom: float | None = None  # the ball mesh's options (None: the resolution's)
    growth: float | None = None

    def profile(self, xi_b: float) -> tuple[np.ndarray, np.ndarray]:
        """The surface displaced by xi_b phi as ``profile`` points: (0, 0) first, top last."""
        x, z = self.surface + xi_b * self.shape
        return np.maximum(x, 0.0), z - z[0]  # u_x = 0 on the axis: x[0] = x[-1] = 0


@dataclass(frozen=True)
class Reduction:
    """The reduced model's M, m, k and the scale of its xi, derived from a BallMode."""

    mapping: str
    M: float
    m: float
    k: float
    xi_per_xi_b: float  # xi of the reduced model per unit decrease of the bottom-centre distance
    omega: float  # the reduced model's internal frequency sqrt(k (1/M + 1/m))
    mode: BallMode

    def as_dict(self) -> dict:
        mode = {k: v for k, v in asdict(self.mode).items() if k not in ("surface", "shape")}
        return {"mapping": self.mapping, "M": self.M, "m": self.m, "k": self.k,
                "xi_per_xi_b": self.xi_per_xi_b, "omega": self.omega, "mode": mode}


def ball_mode(dim: int, radius: float, rho: float, G: float, resolution: int = 1, *,
              size_bottom: float | None = None, growth: float | None = None) -> BallMode:
    """Modal analysis of the incompressible neo-Hookean ball of the full model (issue 14.1).

    On the full model's own reference mesh: ``resolution``, ``size_bottom`` and ``growth``
    as the FSI scene's run.resolution, run.surface_size and run.surface_growth.

    Raises InputError if none of the lowest MODES_SEARCHED modes moves the bottom point.
    """
    from ..solid import IncompressibleNeoHooke, Solid, ball, modal_mass_and_stiffness, modes
    from ..stokes.solve import geometry_factor

    mesh = ball(radius, dim, resolution=resolution, size_bottom=size_bottom, growth=growth)
    solid = Solid(mesh, IncompressibleNeoHooke(G), rho)
    omega, shapes = modes(solid, MODES_SEARCHED)
    index, phi = _bottom_mode(solid, shapes)
    m_b, k_b = modal_mass_and_stiffness(solid, float(omega[index]), phi)
    vertical = np.zeros(solid.n_displacement)
    vertical[solid.node_dofs(np.arange(solid.n_displacement // 2))[1]] = 1.0
    M_total = geometry_factor(dim) * float(vertical @ (solid.mass @ vertical))
    nodes = np.asarray(mesh.interface_nodes)  # along the surface, bottom to top
    dofs = solid.node_dofs(nodes)
    surface = solid.reference_points[:, nodes]
    return BallMode(dim=dim, radius=radius, rho=rho, G=G, resolution=resolution, index=index,
                    omega=float(omega[index]), m_b=m_b, k_b=k_b, M_total=M_total,
                    surface=np.array(surface), shape=np.vstack([phi[dofs[0]], phi[dofs[1]]]),
                    size_bottom=size_bottom, growth=growth)


def _bottom_mode(solid, shapes: np.ndarray) -> tuple[int, np.ndarray]:
    bottom = solid.node_dofs(solid.geometry.interface_nodes[:1])[1, 0]
    for j in range(shapes.shape[1]):
        if abs(shapes[bottom, j]) >= BOTTOM_SHARE * np.abs(shapes[:, j]).max():
            return j, shapes[:, j] / shapes[bottom, j]
    raise InputError(f"none of the ball's {shapes.shape[1]} lowest modes moves its bottom "
                     f"point (|u_z| >= {BOTTOM_SHARE:g} of the largest displacement): the "
                     "reduced model's xi is undefined for this body.")


def reduce_mode(mode: BallMode, mapping: str = "driving-point") -> Reduction:
    """(M, m, k) and the xi scale of the reduced model from the ball's mode (module docstring).

    >>> mode = BallMode(2, 1.0, 1.0, 1.0, 0, 0, 2.0, 0.5, 2.0, 1.0, None, None)
    >>> r = reduce_mode(mode)
    >>> round(r.M, 12), round(r.m, 12), round(r.k, 12), round(r.omega, 12)
    (0.333333333333, 0.666666666667, 0.888888888889, 2.0)
    """
    if mapping not in MAPPINGS:
        raise InputError(f"`mapping` must be one of {', '.join(MAPPINGS)}; got {mapping!r}.")
    M_total, m_b = mode.M_total, mode.m_b
    if mapping == "modal":
        if not m_b < M_total:
            raise InputError(f"the modal mass {m_b:g} is not below the ball's mass {M_total:g}: "
                             "M = total - m would not be positive; use mapping driving-point.")
        M, m, k, scale = M_total - m_b, m_b, mode.k_b, 1.0
    else:
        M = m_b * M_total / (M_total + m_b)
        m = M_total**2 / (M_total + m_b)
        k = mode.k_b * (m / M_total) ** 2
        scale = M_total / m
    return Reduction(mapping=mapping, M=M, m=m, k=k, xi_per_xi_b=scale,
                     omega=float(np.sqrt(k * (1.0 / M + 1.0 / m))), mode=mode)

"""A plain reference implementation of the step's residual and the energies (scikit-fem forms).

Slow and obvious, written straight from the formulas with full 3 x 3 tensors on a
vector P2 basis, independently of the five-component fast path of :mod:`.assembly`
and :mod:`.materials`; the tests compare the two. Only the incompressible neo-Hookean
law (the paper's) and St. Venant-Kirchhoff are written out.

    r_u(v) = (2/dt^2) rho int (u_b - u_a - dt v_a) . v [r]
             + int (T(F_a, F_b) - p DJ(F_a, F_b)) : Grad v [r] - rho int b . v [r]
    r_p(q) = -G int q (J_b - 1) [r]

with Grad v including the hoop entry v_x / r for N = 3.
"""

from __future__ import annotations

import numpy as np
from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector, Functional, LinearForm

from dragkit.solid.materials import IncompressibleNeoHooke, SaintVenantKirchhoff
from dragkit.solid.solid import Solid


def _tensor(field, x, dim, identity: bool):
    """The 3 x 3 (I +) Grad of a vector P2 field, hoop entry u_x / r for N = 3."""
    grad = field.grad
    out = np.zeros((3, 3, *grad.shape[2:]))
    out[:2, :2] = grad
    if dim == 3:
        out[2, 2] = np.asarray(field)[0] / x[0]
    if identity:
        for i in range(3):
            out[i, i] += 1.0
    return out


def _discrete_dJ(Fa, Fb):
    """lam_mid cof(F_mid) in the meridian block, and (d_a + d_b)/2 for the hoop entry."""
    mid = 0.5 * (Fa + Fb)
    out = np.zeros_like(Fa)
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = mid[1, 1], -mid[1, 0], -mid[0, 1], mid[0, 0]
    out[:2, :2] *= mid[2, 2]

    def det2(F):
        return F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]

    out[2, 2] = 0.5 * (det2(Fa) + det2(Fb))
    return out


def _stress(material, Fa, Fb):
    if isinstance(material, IncompressibleNeoHooke):
        return material.G * (0.5 * (Fa + Fb) - _discrete_dJ(Fa, Fb))
    if isinstance(material, SaintVenantKirchhoff):
        eye = np.eye(3).reshape(3, 3, 1, 1)
        E = 0.25 * (np.einsum("kiel,kjel->ijel", Fa, Fa) + np.einsum("kiel,kjel->ijel", Fb, Fb)) \
            - 0.5 * eye
        S = material.lam * np.einsum("iiel->el", E) * eye + 2 * material.mu_s * E
        return np.einsum("ikel,kjel->ijel", 0.5 * (Fa + Fb), S)
    raise NotImplementedError(f"no reference form for {type(material).__name__}")


def step_residual(solid: Solid, u_a, v_a, y, dt: float) -> np.ndarray:
    """The residual of :meth:`Solid.step_system`, assembled with scikit-fem forms."""
    mesh, dim, rho = solid.geometry.mesh, solid.dim, solid.rho
    vector = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)
    ix, iz = vector.split_indices()
    n = solid.n_nodes

    def to_vector(u):
        out = np.zeros(vector.N)
        out[ix], out[iz] = u[:n], u[n: 2 * n]
        return out

    body = solid.body_force

    @LinearForm
    def residual(v, w):
        r = w.x[0] if dim == 3 else 1.0
        Fa = _tensor(w.ua, w.x, dim, True)
        Fb = _tensor(w.ub, w.x, dim, True)
        T = _stress(solid.material, Fa, Fb)
        if solid.incompressible:
            T = T - w.p * _discrete_dJ(Fa, Fb)
        grad_v = _tensor(v, w.x, dim, False)
        step = np.asarray(w.ub) - np.asarray(w.ua) - dt * np.asarray(w.va)
        inertia = (2.0 / dt**2) * rho * np.einsum("iel,iel->el", step, np.asarray(v))
        force = rho * (body[0] * np.asarray(v)[0] + body[1] * np.asarray(v)[1])
        return (inertia + np.einsum("ijel,ijel->el", T, grad_v) - force) * r

    ub = y[: 2 * n]
    fields = {"ua": vector.interpolate(to_vector(u_a)), "ub": vector.interpolate(to_vector(ub)),
              "va": vector.interpolate(to_vector(v_a))}
    pressure = Basis(mesh, ElementTriP1(), intorder=4)
    p = y[2 * n:] if solid.incompressible else np.zeros(pressure.N)
    fields["p"] = pressure.interpolate(p)
    ru = residual.assemble(vector, **fields)
    out = np.zeros(solid.n_unknowns)
    out[:n], out[n: 2 * n] = ru[ix], ru[iz]
    if solid.incompressible:
        G = solid.material.G

        @LinearForm
        def constraint(q, w):
            r = w.x[0] if dim == 3 else 1.0
            F = _tensor(w.ub, w.x, dim, True)
            J = F[2, 2] * (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0])
            return -G * q * (J - 1.0) * r

        out[2 * n:] = constraint.assemble(pressure, ub=fields["ub"])
    return out


def elastic_energy(solid: Solid, u) -> float:
    """int W [r] from the textbook formulas (W' = W - G (J - 1) for the incompressible law)."""
    mesh, dim, material = solid.geometry.mesh, solid.dim, solid.material
    vector = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)
    ix, iz = vector.split_indices()
    n = solid.n_nodes
    full = np.zeros(vector.N)
    full[ix], full[iz] = u[:n], u[n: 2 * n]

    @Functional
    def energy(w):
        r = w.x[0] if dim == 3 else 1.0
        F = _tensor(w.u, w.x, dim, True)
        if isinstance(material, IncompressibleNeoHooke):
            J = F[2, 2] * (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0])
            W = 0.5 * material.G * (np.einsum("ijel,ijel->el", F, F) - 3.0) \
                - material.G * (J - 1.0)
        else:
            E = 0.5 * (np.einsum("kiel,kjel->ijel", F, F) - np.eye(3).reshape(3, 3, 1, 1))
            W = 0.5 * material.lam * np.einsum("iiel->el", E) ** 2 \
                + material.mu_s * np.einsum("ijel,ijel->el", E, E)
        return W * r

    return float(energy.assemble(vector, u=vector.interpolate(full)))

"""The Lagrangian hyperelastic solid of the full model (paper §2.1; issue 9).

Contract used by :mod:`dragkit.fsi` (names are stable; extensions stay compatible):

Meshes
    ``ball(radius, dim, resolution=1, size_bottom=None, growth=None) -> SolidMesh``: the
    meridian half disc {x >= 0, x^2 + z^2 <= R^2}, centre at the origin, curved P2
    triangles with every surface node exactly on the circle, graded towards the bottom
    point (0, -R) (:func:`dragkit.meshing.ball.ball_mesh`; surface edges
    ``size_bottom`` = 2e-3 R 2^(1 - resolution) there, growing like 0.1 2^(1 - resolution)
    times the distance from the bottom point, up to R/8 2^(1 - resolution)).
    ``solid_mesh(raw, dim, interface=..., fixed=...)``: any planar P2 mesh with named
    groups; ``beam()``: Turek & Hron's CSM bar.
``SolidMesh`` (frozen)
    ``mesh`` (skfem MeshTri2, reference configuration), ``dim`` (2 plane strain; 3
    axisymmetric, x = r, hoop stretch 1 + u_r/r), ``radius``, ``interface_nodes``
    ((2k+1,) v0, m0, v1, ..., vk from (0, -R) to (0, R)), ``interface_edges`` ((3, k):
    start, end, midpoint), ``axis_nodes``, ``fixed``. Node numbers index the ``doflocs``
    of ``Basis(mesh, ElementTriP2())`` (vertices, then nvertices + facet).
Materials (:mod:`.materials`)
    ``IncompressibleNeoHooke(G)`` (the paper's W = (G/2)(|F|^2 - N), J = 1, mixed P2/P1),
    ``NeoHooke(G, nu)``, ``SaintVenantKirchhoff(mu_s, nu)``; plane strain for N = 2.
``Solid(mesh, material, rho, body_force=(0, 0), fixed=None)``
    y = [u_x (n), u_z (n), p (m)], p = p~ - G the Lagrange multiplier's excess over its
    rest value (P1 at the vertices; incompressible law only; y = 0 is the rest state);
    ``n_unknowns``, ``n_displacement`` = 2n,
    ``pressure_dofs``; ``node_dofs(nodes)`` -> (2, len) numbers of u_x, u_z;
    ``interface_dofs``; ``fixed_dofs`` (u_x = 0 on the axis; clamps), ``free_dofs``;
    ``reference_points``, ``current_points(u)``; ``mass`` (consistent, sparse, 2n x 2n);
    ``step_system(u_n, v_n, y, dt, lag=None) -> (r, J)``, one energy-conserving midpoint
    step (:mod:`.solid`; with ``damping`` > 0 the damped rule, whose ``lag`` is the last
    velocity increment scaled by dt / dt_n), rows in force units (virtual displacements,
    then the constraint rows -G int q (J - 1) [r]); the caller adds the fluid's interface
    forces to the rows ``interface_dofs`` and condenses ``fixed_dofs``;
    ``velocity_after(u_n, v_n, u_new, dt, lag=None)``; ``numerical_dissipation(v_n, v_new,
    lag=None)`` (the damped rule's loss of the step);
    ``kinetic_energy(v)``, ``elastic_energy(u)``, ``potential_energy(u)``, ``energy(u, v)``;
    ``static_system(y, load)``; ``min_jacobian(u)`` (<= 0: an inverted cell, reject the
    step); ``modes(k)``.
    No pressure normalisation is needed for a free body (a constant p does work on the
    free surface); a caller that adds a closed fluid container must handle the common
    constant pressure mode itself.
Modes (:mod:`.modes`)
    ``modes(solid, k) -> (omega, shapes)``; ``bottom_mode``; ``modal_mass_and_stiffness``.
Drivers (:mod:`.stepping`)
    ``newton``, ``integrate`` (vacuum), ``solve_static``, ``satisfy_constraint`` (a
    pre-deformed initial state with J = 1 weakly).

All integrals are over the meridian half, with the weight r for N = 3 and none for
N = 2, exactly as :mod:`dragkit.stokes.forms`; full-body values are these times
:func:`dragkit.stokes.solve.geometry_factor` (2 pi, or 2 halves per unit length).
"""

from .materials import IncompressibleNeoHooke, NeoHooke, SaintVenantKirchhoff
from .mesh import SolidMesh, ball, beam, solid_mesh
from .modes import bottom_mode, modal_mass_and_stiffness, modes
from .solid import Solid
from .stepping import Motion, integrate, newton, satisfy_constraint, solve_static

__all__ = [
    "IncompressibleNeoHooke", "NeoHooke", "SaintVenantKirchhoff", "Solid", "SolidMesh",
    "Motion", "ball", "beam", "bottom_mode", "integrate", "modal_mass_and_stiffness",
    "modes", "newton", "satisfy_constraint", "solid_mesh", "solve_static",
]

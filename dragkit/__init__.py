"""dragkit: Stokes drag of bodies approaching a plane wall, and what follows from it.

The drag coefficient D(h) = 2 int_{F_h} |D s_h|^2 of a rigid body at gap h
above a no-slip wall (the force is -mu D(h) hdot; paper Lemma 2.2), computed
with certified accuracy by finite elements, compared with lubrication
theory, tabulated over families of deformed bodies, and used to drive the
paper's reduced rebound model.

Notation (Gravina, Schwarzacher, Soucek, Tuma, "Contactless rebound of
elastic bodies in a viscous incompressible fluid"; paper references are the
labels of its .tex source). The same table is in the README.

    ==============  ===================================================  =================
    symbol          meaning                                              paper
    ==============  ===================================================  =================
    N, dim          2 planar, 3 axisymmetric                             §2.2.1
    h               gap between the body's lowest point and the wall     fluid-dom
    s_h, pi_h       Stokes velocity and pressure, unit approach speed    Lemma 2.1, sh
    D(h), D(h, xi)  drag coefficient 2 int |D s_h|^2 (force for mu = 1); Lemma 2.2, J-def,
                    the paper's 𝒟 of §2.2.2 ((gf) divides it by M)       red-model2
    D_check         traction int (2 D s_h - pi I) n . e_N over the body  weak-sh
    alpha, gamma    near-contact shape psi(x) = gamma |x|^(1+alpha)      eq:drag1
    g(x)            gap function h + psi(x)                              gh+
    D_lub           lubrication (Reynolds) drag                          eq-reynolds-drag
    p               drag exponent, D ~ h^(-p) (theory_exponent: -p)      Thms 2.3-2.4
    xi              internal deformation (the spring's elongation)       §2.2.2
    M, m, k         shell mass, inner mass, spring stiffness             red-model2
    a, b(xi)        M/m, k xi/M                                          choices-red
    mu              viscosity                                            QSS
    c1, c2, c3      the §4.1 law c1 h^(-c2 xi - 3/2) + c3                sec:ODE_num
    s, u            reduced-model variables s = log h, u = hdot - xidot  (gf)
    F, E            energy functional and dissipation                    Prop. 3.1, EE
    ==============  ===================================================  =================
"""

from .lazy import lazy_getattr

__version__ = "0.1.0"

# module -> the public names it defines; imported on first use so that `import dragkit`
# (and `dragkit --help`) does not load the FEM stack.
_EXPORTS = {
    "dragkit.drag_solver": ("drag", "DragResult"),  # the drag (FEM or BEM, one entry point)
    "dragkit.geometry": ("Sphere", "PowerBody", "Spheroid", "FlatBody", "Profile", "make_body",
                         "read_profile"),  # bodies
    # exact references and lubrication theory (no FEM)
    "dragkit.reference": ("brenner_drag", "jeffrey_onishi_drag", "oberbeck_drag"),
    "dragkit.lubrication": ("lubrication_drag", "body_lubrication_drag", "power_law_drag",
                            "stefan_drag", "theory_exponent"),
    # studies
    "dragkit.studies.compare": ("compare_drag",),
    "dragkit.studies.convergence": ("refinement_ladder", "rtol_study"),
    "dragkit.tables": ("load_table",),
    # the reduced rebound model (no FEM)
    "dragkit.scenes": ("load_scene",),
    "dragkit.ode": ("simulate", "simulate_rebound"),
}

__getattr__, __all__ = lazy_getattr(__name__, _EXPORTS)

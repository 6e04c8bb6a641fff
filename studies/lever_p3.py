"""Issue 12's lever "higher-order velocity": Taylor-Hood P3/P2 against the P2/P1 ladder.

The sphere (N = 3) at h/R = 0.01 on the domain of an rtol 1e-6 request. For each base
size c, three nested levels of the drag solver's P2-curved meshes are solved twice: with
dragkit's P2/P1 solve, and with P3/P2 assembled from scikit-fem's generic forms (the
same weak forms, :mod:`dragkit.stokes.forms`). Each line gives the unknowns, the true
errors of the levels against Brenner's exact law, the Richardson value and estimate (the
P3 ladder extrapolated with order 5.5, its measured order) and the seconds of SuperLU
(dragkit's solve, with its backward-error check and refinement).

P3's two nodes per edge must be numbered alike by the two cells that share the edge;
scikit-fem assumes each cell lists its vertices in increasing order, so the meshes are
given to it with their vertices sorted (the edge midpoints permuted with them).

Run: python -m studies.lever_p3 [--sizes 2 1.5 1]
"""

import argparse
import json
import math
import time

import numpy as np
from skfem import Basis, ElementTriP2, ElementTriP3, asm, bmat

from dragkit.drag_solver import TRUNCATION_SHARE, drag_guess
from dragkit.estimates import extrapolate, truncation_radius
from dragkit.geometry import Sphere
from dragkit.meshing import MeshSizing, RawMesh, build_meshes
from dragkit.reference import brenner_drag
from dragkit.stokes import solve_stokes, to_skfem
from dragkit.stokes.forms import divergence_blocks, velocity_blocks
from dragkit.stokes.linear import SaddleSystem, solve_superlu
from dragkit.stokes.solve import pressure_pin

DIM, H, RTOL = 3, 0.01, 1e-6
P3_ORDER = 5.5  # measured: 5.2-5.6 per halving on these meshes
_EDGE_OF = {(0, 1): 3, (1, 2): 4, (0, 2): 5}  # local vertex pair -> local midpoint (gmsh order)


def sorted_vertices(raw: RawMesh) -> RawMesh:
    """The same mesh with each triangle's vertices in increasing order, midpoints permuted."""
    t = raw.triangles
    order = np.argsort(t[:3], axis=0)
    cells = np.arange(t.shape[1])
    new = np.empty_like(t)
    new[:3] = t[order, cells]
    for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        a, b = np.minimum(order[i], order[j]), np.maximum(order[i], order[j])
        local = np.select([(a == 0) & (b == 1), (a == 1) & (b == 2)], [3, 4], 5)
        new[3 + k] = t[local, cells]
    return RawMesh(points=raw.points, triangles=new, lines=raw.lines, curves=raw.curves)


def solve_p3(raw: RawMesh) -> tuple[float, int, float]:
    """D on P3/P2 Taylor-Hood: (D, unknowns, SuperLU seconds)."""
    mesh = to_skfem(sorted_vertices(raw))
    ub = Basis(mesh, ElementTriP3(), intorder=6)
    pb = ub.with_element(ElementTriP2())
    a, b = velocity_blocks(DIM), divergence_blocks(DIM)
    B1, B2 = asm(b["b1"], ub, pb), asm(b["b2"], ub, pb)
    A12 = asm(a["a12"], ub)
    K = bmat([[asm(a["a11"], ub), A12, B1.T], [A12.T, asm(a["a22"], ub), B2.T],
              [B1, B2, None]]).tocsr()
    n, m = ub.N, pb.N

    def dofs(*names):
        return np.unique(np.concatenate([ub.get_dofs(name).all() for name in names]))

    no_slip, on_body = dofs("wall", "outer", "body"), dofs("body")
    pin = pressure_pin(mesh)  # a vertex: P2's vertex dofs come first, numbered as vertices
    x = np.zeros(2 * n + m)
    x[n + on_body] = 1.0
    fixed = np.concatenate([no_slip, dofs("axis"), n + no_slip, [2 * n + pin]])
    free = np.ones(2 * n + m, dtype=bool)
    free[fixed] = False
    rows = K[free]
    system = SaddleSystem(K=rows[:, free].tocsr(), b=-(rows @ np.where(free, 0.0, x)),
                          n_velocity=int(np.count_nonzero(free[: 2 * n])),
                          pressure_mass=lambda: None)
    start = time.perf_counter()
    x[free] = solve_superlu(system)  # dragkit's: backward error <= 1e-12, or a fallback
    seconds = time.perf_counter() - start
    v = np.concatenate([x[: 2 * n], np.zeros(m)])
    return 2.0 * math.pi * float(v @ (K @ v)), int(free.sum()), seconds


def solve_p2(raw: RawMesh) -> tuple[float, int, float]:
    solution = solve_stokes(to_skfem(raw), DIM, "superlu")
    return solution.D, solution.unknowns, solution.seconds["solve"]


def ladder(name, solve, raws, order, exact):
    results = [solve(raw) for raw in raws]
    estimate = extrapolate([r[0] for r in results], order=order)
    return dict(element=name, unknowns=[r[1] for r in results],
                level_errors=[abs(r[0] / exact - 1.0) for r in results],
                observed_order=estimate.observed_order, method=estimate.method,
                true=abs(estimate.value / exact - 1.0), estimate=estimate.error / exact,
                superlu_seconds=sum(r[2] for r in results))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[2.0, 1.5, 1.0],
                        help="level-0 size factors c of the P3 ladders (default 2 1.5 1)")
    args = parser.parse_args()
    body, exact = Sphere(), brenner_drag(H, 1.0)
    L = truncation_radius(body, H, DIM, TRUNCATION_SHARE * RTOL * drag_guess(body, H, DIM))

    def meshes(c):
        return build_meshes(body, H, L, sizing=MeshSizing(c=c), levels=3, symmetry_name="axis")

    print(json.dumps(dict(c=0.5, **ladder("P2/P1", solve_p2, meshes(0.5), 4.0, exact))))
    for c in args.sizes:
        print(json.dumps(dict(c=c, **ladder("P3/P2", solve_p3, meshes(c), P3_ORDER, exact))),
              flush=True)


if __name__ == "__main__":
    main()

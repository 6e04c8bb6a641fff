"""Calibrate the level-0 mesh size: the three-level error estimate against h and c.

Prints, for the sphere (N = 3) and the cylinder (N = 2) at several gaps, the
relative error estimate of a three-level ladder at base sizes c, its observed
order, and the true error against the exact drag. dragkit.drag_solver.base_size is
fitted to these numbers. Run: python -m studies.calibrate_levels [--quick]
"""

import argparse
import json

from dragkit.estimates import extrapolate, truncation_radius
from dragkit.geometry import Sphere
from dragkit.meshing import MeshSizing, build_meshes, symmetry_name
from dragkit.reference import reference_drag
from dragkit.stokes import solve_stokes, to_skfem


def ladder(dim, h, c):
    body = Sphere()
    L = truncation_radius(body, h, dim, 1e-9 * reference_drag(dim, h))  # negligible truncation
    raws = build_meshes(body, h, L, sizing=MeshSizing(c=c), levels=3,
                        symmetry_name=symmetry_name(dim))
    values = [solve_stokes(to_skfem(raw), dim).D for raw in raws]
    estimate = extrapolate(values)
    exact = reference_drag(dim, h)
    return dict(dim=dim, h=h, c=c, estimate=estimate.error / exact, method=estimate.method,
                order=estimate.observed_order, true=abs(estimate.value - exact) / exact)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one base size only")
    args = parser.parse_args()
    sizes = [0.5] if args.quick else [0.7, 0.5, 0.35]
    for dim in (3, 2):
        for h in (1e-4, 1e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0):
            for c in sizes:
                print(json.dumps(ladder(dim, h, c)), flush=True)


if __name__ == "__main__":
    main()

"""Measure how D depends on the truncation radius L, and check the model of dragkit.estimates.

For the sphere (N = 3) and the cylinder (N = 2) at several gaps, the
Richardson-extrapolated D on a domain of radius L is compared with the exact
drag: D(L) - D(inf) is the truncation error (the discretisation error of the
extrapolated value is far smaller, and reported). Power bodies are compared
with D at L = 2000 body sizes instead. Each line also prints the model's
estimate dragkit.estimates.truncation_error (fitted to these measurements,
with its safety factor): model / measured must stay >= 1.

Usage: python -m studies.truncation_study [--quick]   (~10 minutes in full)
"""

from __future__ import annotations

import argparse
import json
import sys

from dragkit.estimates import extrapolate, truncation_error
from dragkit.geometry import PowerBody, Sphere
from dragkit.meshing import MeshSizing, build_meshes, symmetry_name
from dragkit.reference import reference_drag
from dragkit.stokes import solve_stokes, to_skfem


def extrapolated_drag(body, h, dim, L):
    raws = build_meshes(body, h, L, sizing=MeshSizing(c=0.5), levels=3,
                        symmetry_name=symmetry_name(dim))
    estimate = extrapolate([solve_stokes(to_skfem(raw), dim).D for raw in raws])
    return estimate.value, estimate.error


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the sphere at two gaps only")
    args = parser.parse_args(argv)
    bodies = [Sphere()] if args.quick else [Sphere(), PowerBody(alpha=0.5),
                                            PowerBody(alpha=3.0, gamma=2.0, width=0.8)]
    gaps = [0.01, 1.0] if args.quick else [0.01, 1.0, 10.0]
    for body in bodies:
        for dim in (2, 3):
            for h in gaps:
                d = h + body.height / 2
                far = 2000 * max(d, body.scale)
                if isinstance(body, Sphere):
                    limit, limit_error = reference_drag(dim, h), 0.0
                else:
                    limit, limit_error = extrapolated_drag(body, h, dim, far)
                for factor in (5, 10, 20, 40):
                    L = factor * max(d, body.scale)
                    value, error = extrapolated_drag(body, h, dim, L)
                    measured = value - limit
                    model = truncation_error(body, h, dim, L)
                    print(json.dumps(dict(
                        body=body.params(), dim=dim, h=h, L=L, truncation=measured,
                        noise=error + limit_error, model=model,
                        model_over_measured=model / measured if measured > 0 else None,
                    )), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

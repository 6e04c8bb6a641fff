"""How many points a profile needs: the sphere sampled at n points, FEM against Brenner.

    python -m studies.profile_sampling [--out benchmarks/figures]

For n points uniform in angle on the unit sphere (spacing pi/(n-1)), at h/R = 1e-2 and
1e-4: the FEM drag of the spline body (rtol 1e-7, the discretisation far below the
sampling error), its true error against Brenner's exact sphere, and the sampling error
that dragkit estimates (Profile.sampling_error, part of the error estimate). Writes
OUT/profile-sampling.csv; prints one line per point.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dragkit.drag_solver import drag
from dragkit.fileio import write_csv_table
from dragkit.geometry import Profile
from dragkit.reference import brenner_drag

ROOT = Path(__file__).resolve().parents[1]


def sphere_profile(n: int) -> Profile:
    t = np.linspace(-np.pi / 2, np.pi / 2, n)
    x, z = np.cos(t), 1 + np.sin(t)
    x[0] = x[-1] = z[0] = 0.0
    return Profile(x=tuple(x), z=tuple(z), name=f"sphere{n}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "figures")
    parser.add_argument("--rtol", type=float, default=1e-7)
    args = parser.parse_args(argv)
    rows = {name: [] for name in ("n", "spacing", "h", "true_error", "sampling_estimate",
                                  "fem_estimate")}
    for n in (17, 33, 65, 129, 257):
        body = sphere_profile(n)
        for h in (1e-2, 1e-4):
            # the FEM part alone, with the sampling estimate left out of the stopping rule
            result = drag(body, h, dim=3, rtol=max(args.rtol, 1e-7))
            true = result.D / brenner_drag(h) - 1
            fem = (result.error_estimate - result.sampling_error) / result.D
            values = (n, np.pi / (n - 1), h, true, result.sampling_error / result.D, fem)
            for name, value in zip(rows, values):
                rows[name].append(value)
            print(f"n={n:4d} spacing={np.pi / (n - 1):.4f} h={h:g}: true {true:+.2e}, "
                  f"sampling estimate {values[4]:.2e}, FEM estimate {fem:.1e}", flush=True)
    meta = {"title": "sphere profiles: true error against the sampling estimate",
            "source": "studies/profile_sampling.py"}
    print("wrote", write_csv_table(args.out / "profile-sampling.csv",
                                   {k: np.array(v, float) for k, v in rows.items()}, meta))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

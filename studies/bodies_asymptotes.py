"""The three new body kinds against their exact near-contact asymptotes (N = 3).

    python -m studies.bodies_asymptotes [--rtol 1e-4] [--out tables/figures]

Writes OUT/bodies-asymptotes.csv (h; per body: the FEM drag D, its error estimate, the
Reynolds drag of the body's own gap, the asymptote's C and p) and the PNG drawn from it by
dragkit.plots.bodies. Bodies and asymptotes D ~ C h^-p:

    spheroid a = 1, b = 0.5     6 pi (a^2/b)^2 / h       (the sphere of radius a^2/b, p = 1)
    flat a = 0.5, r_edge = 0.1  3 pi a^4 / (2 h^3)       (Stefan, p = 3)
    profile: 401 points of the power body 0.5 x^3 (w = 0.5), the power-law closed form
                                prefactor h^(-5/3)      (paper eq-reynolds-drag, p = 5/3)
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from dragkit.drag_solver import drag
from dragkit.fileio import write_csv_table
from dragkit.geometry import FlatBody, PowerBody, Profile, Spheroid
from dragkit.lubrication import body_lubrication_drag, near_contact_drag
from dragkit.plots.bodies import plot_asymptotes

ROOT = Path(__file__).resolve().parents[1]
H = np.geomspace(1e-5, 1.0, 11)  # gaps


def power_profile(body: PowerBody, n: int) -> Profile:
    """The exact outline of a power body at n + n - 1 points: the graph in x, the arc in angle."""
    x = np.linspace(0.0, body.width, n)
    _, arc = body.outline
    angles = np.linspace(arc.start, arc.stop, n)[1:]
    xs = np.concatenate([x, arc.radius * np.cos(angles)])
    xs[-1] = 0.0
    zs = np.concatenate([body.gamma * x ** (1 + body.alpha), arc.centre + arc.radius
                         * np.sin(angles)])
    return Profile(x=tuple(xs), z=tuple(zs), name="power-alpha2")


def bodies():
    return {
        "spheroid": (Spheroid(a=1.0, b=0.5), 1.0, "6 pi (a^2/b)^2 / h"),
        "flat": (FlatBody(a=0.5, r_edge=0.1), 3.0, "Stefan 3 pi a^4/(2 h^3)"),
        "profile": (power_profile(PowerBody(alpha=2.0, gamma=0.5, width=0.5), 201), 5.0 / 3.0,
                    "power law 0.5 x^3: C h^(-5/3)"),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtol", type=float, default=1e-4)
    parser.add_argument("--out", type=Path, default=ROOT / "tables" / "figures")
    args = parser.parse_args(argv)
    columns, meta = {"h": H}, {"title": "D(h) h^p / C against the exact asymptote C h^-p, N = 3"}
    for name, (body, p, law) in bodies().items():
        C = near_contact_drag(body, 1.0, 3)  # the asymptote at h = 1 is its constant C
        results = [drag(body, float(h), dim=3, rtol=args.rtol) for h in H]
        for h, r in zip(H, results):
            print(f"{name} h={h:.3g} D={r.D:.8g} +-{r.relative_error_estimate:.1e} "
                  f"D h^p/C={r.D * h**p / C:.6f} {r.message}", flush=True)
        columns |= {f"{name}_D": np.array([r.D for r in results]),
                    f"{name}_error": np.array([r.error_estimate for r in results]),
                    f"{name}_D_lub": np.array([body_lubrication_drag(body, float(h), 3).value
                                               for h in H]),
                    f"{name}_C": np.full(H.size, C), f"{name}_p": np.full(H.size, p)}
        meta |= {f"{name}_label": f"{body.kind} {body.label()}", f"{name}_law": law}
        if not all(r.converged for r in results):
            print(f"warning: {name}: some gaps did not converge", file=sys.stderr)
    csv_path = write_csv_table(args.out / "bodies-asymptotes.csv", columns, meta)
    print("wrote", csv_path, plot_asymptotes(csv_path, args.out / "bodies-asymptotes.png"))
    return 0 if math.isfinite(float(np.sum(columns["flat_D"]))) else 1


if __name__ == "__main__":
    raise SystemExit(main())

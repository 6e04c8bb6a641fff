"""Issue 14.2-14.3 from a full-model run in progress: the drag table of its own interfaces.

Reads a full-model checkpoint (``OUT/checkpoints/RUN.ckpt`` of ``dragkit simulate``; its
samples and the interfaces at the frame times and at h_min so far), labels every interface
by its measured xi_b = R - (z_c - h), keeps the valid ``profile`` bodies (an interface with
a dimple, lowest point off the axis, is one), computes D(h, xi) with the
table machinery (rtol 1e-3, 6 gaps in [2.5e-4, 0.45]) and writes the fits and the local
c2(h) = -(d log D / d xi) / log h between consecutive interfaces to
benchmarks/results/calibrate-fsi-snapshots.json.

Usage: python -m studies.calibrate_fsi_snapshots CHECKPOINT [--radius 0.2 --dim 2]
(the ball of scenes/fsi-paper.toml: rho_s = 1001, G = 5e4; mesh resolution 0)
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from benchmarks import harness
from dragkit.calibrate import ball_mode, reduce_mode
from dragkit.calibrate.family import Snapshot, h_grid, snapshot_family, write_spec
from dragkit.calibrate.law import verdict
from dragkit.calibrate.pipeline import measured_xi_b
from dragkit.fileio import jsonable

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument("checkpoint", type=Path)
    options.add_argument("--radius", type=float, default=0.2)
    options.add_argument("--dim", type=int, default=2)
    args = options.parse_args(argv)
    data = np.load(args.checkpoint)
    meta = json.loads(str(data["meta"]))
    samples = [SimpleNamespace(t=row[0], h=row[1], z_c=row[2]) for row in data["samples"]]
    lowest = min(samples, key=lambda s: s.h)
    snaps = [Snapshot(meta["parameters"]["mu"], t, measured_xi_b(samples, t, args.radius),
                      *data[f"profile_{k}"]) for k, t in enumerate(meta["profile_times"])]
    mu = meta["parameters"]["mu"]
    snaps.append(Snapshot(mu, lowest.t, args.radius - (lowest.z_c - lowest.h),
                          *data["profile_at_h_min"]))
    reduction = reduce_mode(ball_mode(args.dim, args.radius, 1001.0, 5e4, 0))
    members, notes = snapshot_family(reduction, snaps)
    from dragkit.tables import build_table, load_spec, read_table

    out = ROOT / "out" / "calibrate-fsi-snapshots"
    spec = load_spec(write_spec(out / "snapshots.toml", "snapshots", args.dim, members,
                                h_grid(2.5e-4, 0.45, 6), 1e-3))
    table = read_table(build_table(spec, out).csv_path)
    columns = {k: table[k] for k in ("h", "xi", "D", "error_estimate")}
    local = []
    xi = np.unique(table["xi"])
    for h in np.unique(table["h"]):
        D = [float(table["D"][(table["h"] == h) & (table["xi"] == v)][0]) for v in xi]
        slopes = np.diff(np.log(D)) / np.diff(xi)
        local.append({"h": float(h), "c2_local": (-slopes / math.log(h)).tolist()})
    record = {"checkpoint_t": meta["t"], "h_min_so_far": lowest.h, "t_of_h_min": lowest.t,
              "xi_b_max": max(args.radius - (s.z_c - s.h) for s in samples),
              "members": [(v, body.name) for v, body in members], "notes": notes,
              "verdict": verdict(columns), "c2_local": local,
              "points": {k: table[k].tolist() for k in ("h", "xi", "D", "error_estimate")}}
    harness.write_result(harness.RESULTS / "calibrate-fsi-snapshots.json", jsonable(record))
    print(json.dumps(jsonable({k: record[k] for k in ("members", "notes", "c2_local")}), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

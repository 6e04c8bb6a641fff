"""Bad and extreme inputs on the command line: does every one end cleanly, and how fast?

Each case runs ``dragkit ...`` in a fresh process with a time limit (60 s) and an address-
space limit (6 GB), in a scratch folder with the files it needs. A case ends in one of

    refused   exit 2, one ``dragkit: error:`` line (bad input, said at once)
    failed    exit 1 with the reason, no traceback (a numerical failure reported as such;
              the reduced model prints it in its table on stdout)
    ran       exit 0 (an extreme but valid input)
    CRASH     a traceback or ``internal error``       } what must not happen
    HANG      the time limit                          }
    MEMORY    the address-space limit (MemoryError, or killed)

and the script prints the table and the counts, and writes
benchmarks/results/bad_inputs.json. The cases are those of the sweep of 2026-12-21 (README,
"Commands") and the classic ones of issue 11; tests/ hold one test per fix.

--quick runs the first QUICK cases only.

Run: python -m benchmarks.bad_inputs [--filter TEXT] [--jobs 2] [--quick]
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from . import harness

ROOT = harness.ROOT
QUICK = 3  # cases of --quick
SCENES, TABLES = ROOT / "scenes", ROOT / "tables"
DRAGKIT = str(Path(sys.executable).with_name("dragkit"))
TIMEOUT, MEMORY = 60.0, 6 * 2**30


def _edit(source: Path, *changes: tuple[str, str]) -> str:
    text = source.read_text()
    for old, new in changes:
        if old not in text:
            raise SystemExit(f"{source.name}: {old!r} not found (the case is out of date)")
        text = text.replace(old, new, 1)
    return text


def _circle(n: int, scale: float = 1.0) -> str:
    import numpy as np

    theta = np.linspace(-np.pi / 2, np.pi / 2, n)
    return "x,z\n" + "".join(f"{scale * np.cos(t):.17g},{scale * (1 + np.sin(t)):.17g}\n"
                              for t in theta)


FSI, ODE = SCENES / "fsi-coarse.toml", SCENES / "paper-deformable.toml"
TABLE = ('name = "t"\ndim = 3\nrtol = 1e-4\n[family]\nkind = "list"\n[[family.bodies]]\n'
         'xi = 0.0\nkind = "sphere"\nradius = 1.0\n[grid]\nh_min = 1e-2\nh_max = 1.0\nn = {n}\n')

# name: (argv after `dragkit`, {file name: text or bytes} to create first[, options]); the
# options: {"stdout": a file the command's output goes to}
CASES = {
    # drag: ranges and sizes
    "drag h=1e-300": (["drag", "--dim", "3", "--h", "1e-300"], {}),
    "drag h=1e300": (["drag", "--dim", "3", "--h", "1e300"], {}),
    "drag h=nan": (["drag", "--dim", "3", "--h", "nan"], {}),
    "drag rtol=1e-300": (["drag", "--dim", "3", "--h", "0.01", "--rtol", "1e-300"], {}),
    "drag max-unknowns=1e12": (["drag", "--dim", "3", "--h", "0.01", "--max-unknowns",
                                "1e12"], {}),
    "drag radius=1e-100": (["drag", "--dim", "3", "--radius", "1e-100", "--h", "1e-102"], {}),
    "drag radius=1e50": (["drag", "--dim", "3", "--radius", "1e50", "--h", "1e48"], {}),
    "drag alpha=1e9": (["drag", "--dim", "3", "--body", "power", "--alpha", "1e9", "--h",
                        "0.01"], {}),
    "drag spheroid a=1e-6": (["drag", "--dim", "3", "--body", "spheroid", "--a", "1e-6", "--b",
                              "1", "--h", "0.01"], {}),
    "drag --vtu into a missing dir": (["drag", "--dim", "3", "--h", "0.01", "--vtu",
                                       "missing/x.vtu"], {}),
    # profiles
    "profile binary": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv", "--h",
                        "0.01"], {"p.csv": bytes(range(256)) * 10}),
    "profile empty": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv", "--h",
                       "0.01"], {"p.csv": ""}),
    "profile nan": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv", "--h",
                     "0.01"], {"p.csv": "x,z\n0,0\nnan,0.5\n1,1\n0,2\n"}),
    "profile 2e5 points": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv", "--h",
                            "0.01"], {"p.csv": _circle(200_000)}),
    # lubrication
    "lubrication h=1e-250 N=2": (["lubrication", "--dim", "2", "--body", "sphere", "--h",
                                  "1e-250"], {}),
    "lubrication h=1e300": (["lubrication", "--dim", "3", "--body", "sphere", "--h", "1e300"], {}),
    "lubrication quadrature h=1e300": (["lubrication", "--dim", "3", "--alpha", "1", "--h",
                                        "1e300", "--quadrature"], {}),
    "lubrication flat h=1e-200": (["lubrication", "--dim", "3", "--body", "flat", "--h",
                                   "1e-200"], {}),
    # the reduced model
    "ode M=1e-300": (["simulate", "s.toml"], {"s.toml": _edit(ODE, ("M = 1.0", "M = 1e-300"))}),
    "ode h0=1e-300": (["simulate", "s.toml"], {"s.toml": _edit(ODE, ("h = 0.3", "h = 1e-300"))}),
    "ode h0=1e300": (["simulate", "s.toml"], {"s.toml": _edit(ODE, ("h = 0.3", "h = 1e300"))}),
    "ode hdot=-1e300": (["simulate", "s.toml"],
                        {"s.toml": _edit(ODE, ("hdot = -0.5", "hdot = -1e300"))}),
    "ode xi=1e300": (["simulate", "s.toml"], {"s.toml": _edit(ODE, ("xi = 0.0", "xi = 1e300"))}),
    "ode t_end=1e300": (["simulate", "s.toml"],
                        {"s.toml": _edit(ODE, ("t_end = 2.0", "t_end = 1e300"))}),
    "ode k=1e-300": (["simulate", "s.toml"], {"s.toml": _edit(ODE, ("k = 1e4", "k = 1e-300"))}),
    "ode mu=1e-300": (["simulate", "s.toml"], {"s.toml": _edit(
        ODE, ("mu = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5]", "mu = [1e-300]"))}),
    "scene binary": (["simulate", "s.toml"], {"s.toml": bytes(range(256)) * 10}),
    # the full model
    "fsi rho_s=1e-300": (["simulate", "s.toml"],
                         {"s.toml": _edit(FSI, ("rho = 1001.0", "rho = 1e-300"))}),
    "fsi G=1e300": (["simulate", "s.toml"], {"s.toml": _edit(FSI, ("G = 5e4", "G = 1e300"))}),
    "fsi t_end=1e-300": (["simulate", "s.toml"], {"s.toml": _edit(
        FSI, ("\nt_end = 0.1", "\nt_end = 1e-300"), ("frames = [0.05, 0.1]", "frames = []"))}),
    "fsi gap=1e-12": (["simulate", "s.toml"],
                      {"s.toml": _edit(FSI, ("gap = 0.3", "gap = 1e-12"))}),
    "fsi ball mesh of 6e6 edges": (["simulate", "s.toml"], {"s.toml": _edit(
        FSI, ("resolution = 0", "resolution = 0\nsurface_size = 1e-7\nsurface_growth = 1e-9"))}),
    "fsi --out under a file": (["simulate", str(FSI), "--out", "a-file/sub"], {"a-file": ""}),
    "fsi --resume, garbage checkpoint": (
        ["simulate", str(FSI), "--out", "o", "--resume"],
        {"o/checkpoints/fsi-coarse_mu0.1.ckpt": "garbage\n"}),
    "fsi --resume, truncated checkpoint": (
        ["simulate", str(FSI), "--out", "o", "--resume"],
        {"o/checkpoints/fsi-coarse_mu0.1.ckpt": b"PK\x03\x04" + bytes(200)}),
    "fsi --scheduler nonsense": (["simulate", str(FSI), "--scheduler", "nonsense"], {}),
    "fsi --jobs 0": (["simulate", str(FSI), "--jobs", "0"], {}),
    # tables
    "table n=1e8": (["table", "t.toml", "--out", "o"], {"t.toml": TABLE.format(n=100_000_000)}),
    "table n=1e21": (["table", "t.toml", "--out", "o"],
                     {"t.toml": TABLE.format(n=1_000_000_000_000_000_000_000)}),
    "table --out under a file": (["table", "t.toml", "--out", "a-file/sub"],
                                 {"t.toml": TABLE.format(n=3), "a-file": ""}),
    "fit binary provenance": (["fit", "d1.csv"], {"d1.csv": (TABLES / "d1.csv").read_bytes(),
                                                  "d1.json": bytes(range(256))}),
    "fit missing": (["fit", "nope.csv"], {}),
    # studies
    "convergence --scene fsi": (["convergence", "--scene", str(FSI)], {}),
    "convergence 2 levels, no exact drag": (["convergence", "--dim", "3", "--body", "spheroid",
                                             "--a", "1", "--b", "0.5", "--h", "0.01",
                                             "--levels", "2"], {}),
    "calibrate a reduced scene": (["calibrate", str(ODE), "--out", "o"], {}),
    "calibrate --out under a file": (["calibrate", str(FSI), "--out", "a-file/sub"],
                                     {"a-file": ""}),
    # issue 33: the hostile newcomer's cases
    "fsi vacuum --out": (["simulate", "s.toml", "--out", "o"],
                         {"s.toml": _edit(FSI, ("mu = [0.1]", "mu = [0.0]"))}),
    "fsi velocity=-1e300": (["simulate", "s.toml"],
                            {"s.toml": _edit(FSI, ("velocity = -0.5", "velocity = -1e300"))}),
    "fsi mu=1e-320": (["simulate", "s.toml"],
                      {"s.toml": _edit(FSI, ("mu = [0.1]", "mu = [1e-320]"))}),
    "fsi nu=0.4999999999999": (["simulate", "s.toml"], {"s.toml": _edit(
        FSI, ("G = 5e4", "G = 5e4\nnu = 0.4999999999999"))}),
    "fsi scene name of 250 characters": (["simulate", "a" * 250 + ".toml"],
                                         {"a" * 250 + ".toml": FSI.read_text()}),
    "fsi [compare] reduced missing": (["simulate", "s.toml"], {"s.toml": FSI.read_text()
                                      + '\n[compare]\nreduced = "nonexistent.toml"\n'}),
    "fsi scene with a UTF-8 BOM": (["simulate", "s.toml", "--explain"],
                                   {"s.toml": b"\xef\xbb\xbf" + FSI.read_bytes()}),
    "fsi scene /dev/zero": (["simulate", "/dev/zero"], {}),
    "drag > /dev/full": (["drag", "--dim", "3", "--h", "0.5", "--rtol", "1e-3"], {},
                         {"stdout": "/dev/full"}),
    "drag --vtu unwritable": (["drag", "--dim", "3", "--h", "0.01", "--vtu", "/sys/x.vtu"], {}),
    "drag --solver minres N=3": (["drag", "--dim", "3", "--h", "0.01", "--solver", "minres"],
                                 {}),
    "profile /dev/zero": (["drag", "--dim", "3", "--body", "profile", "--file", "/dev/zero",
                           "--h", "0.01"], {}),
    "profile circle x5e307": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv",
                               "--h", "0.01"], {"p.csv": _circle(200, 5e307)}),
    "profile circle x1e-320": (["drag", "--dim", "3", "--body", "profile", "--file", "p.csv",
                                "--h", "1e-322"], {"p.csv": _circle(200, 1e-320)}),
}


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def classify(code, err: str) -> str:
    if code == "timeout":
        return "HANG"
    if "MemoryError" in err or code in (-9, 137):
        return "MEMORY"
    if "Traceback" in err or "internal error" in err:
        return "CRASH"
    if code == 2 and err.strip().splitlines()[-1:] and \
            err.strip().splitlines()[-1].startswith("dragkit: error:"):
        return "refused"
    if code == 1:  # the reason on stderr (dragkit: ...) or, for the reduced model, stdout
        return "failed"
    if code == 0:
        return "ran"
    return "CRASH"


def run_case(name: str) -> dict:
    argv, files, *rest = CASES[name]
    options = rest[0] if rest else {}
    folder = Path(tempfile.mkdtemp(prefix="dragkit-bad-"))
    try:
        for relative, content in files.items():
            path = folder / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
        start = time.perf_counter()
        try:
            with open(options.get("stdout", os.devnull), "w") as sink:
                stdout = sink if "stdout" in options else subprocess.PIPE
                done = subprocess.run([DRAGKIT, *argv], cwd=folder, stdout=stdout,
                                      stderr=subprocess.PIPE, text=True, timeout=TIMEOUT,
                                      preexec_fn=_limit_memory,
                                      env={"OMP_NUM_THREADS": "1",
                                           "PATH": str(Path(DRAGKIT).parent)})
            code, err, out = done.returncode, done.stderr, done.stdout or ""
        except subprocess.TimeoutExpired:
            code, err, out = "timeout", "", ""
        seconds = time.perf_counter() - start
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    said = err.strip() or (out.strip() if code == 1 else "")
    last = said.splitlines()[-1] if said else ""
    return {"case": name, "outcome": classify(code, err), "exit": code,
            "seconds": round(seconds, 2), "message": last[:300]}


def options():
    parser = harness.parser(__doc__, "bad_inputs.json", jobs=2)
    parser.add_argument("--filter", default="",
                        help="only the cases whose name contains this (writes no file)")
    return parser


def run(args) -> dict:
    names = [name for name in CASES if args.filter in name][:QUICK if args.quick else None]
    with ThreadPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(run_case, names))
    width = max(len(name) for name in names)
    for row in rows:
        print(f"{row['case']:<{width}}  {row['outcome']:<8} {row['seconds']:6.1f} s  "
              f"{row['message'][:110]}")
    counts = {kind: sum(row["outcome"] == kind for row in rows)
              for kind in ("refused", "failed", "ran", "CRASH", "HANG", "MEMORY")}
    print(", ".join(f"{kind} {n}" for kind, n in counts.items()), f"of {len(rows)}")
    result = {"counts": counts, "cases": rows}
    if not args.filter:
        print(f"wrote {harness.write_result(args.out, result)}")
    return result | {"ok": not counts["CRASH"] + counts["HANG"] + counts["MEMORY"]}


if __name__ == "__main__":
    raise SystemExit(harness.main(run, options()))

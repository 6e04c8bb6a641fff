"""Shared helpers of the benchmark scripts: the machine, peak memory, a result line."""

from __future__ import annotations

import datetime
import json
import os
import platform
import resource
from pathlib import Path

RESULT_PREFIX = "BENCHMARK-RESULT "  # run_all.py reads the line that starts with this


def machine() -> str:
    """Date, CPU model, core count and memory of this machine, and the key versions."""
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    import numpy
    import scipy
    import skfem

    try:
        import pypardiso  # noqa: F401
        solver = "PARDISO (pypardiso)"
    except ImportError:
        solver = "SuperLU"
    return (f"{datetime.date.today().isoformat()}, {cpu}, {os.cpu_count()} cores, "
            f"{memory:.0f} GiB, Python {platform.python_version()}, numpy {numpy.__version__}, "
            f"scipy {scipy.__version__}, scikit-fem {skfem.__version__}, {solver}")


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far, in MB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def emit(result: dict) -> None:
    """Print the machine-readable result line (with the peak memory) for run_all.py."""
    print(RESULT_PREFIX + json.dumps(result | {"peak_rss_mb": round(peak_rss_mb(), 1)}),
          flush=True)

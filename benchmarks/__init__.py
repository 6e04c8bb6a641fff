"""dragkit's benchmarks: time, memory and scale (run from the repository root).

    python benchmarks/run_all.py --list          # every benchmark, one line each
    python benchmarks/run_all.py NAME ... [--quick]
    python -m benchmarks.NAME [--quick] [--out PATH] [--jobs N] [--json]

The harness (:mod:`benchmarks.harness`) gives every benchmark the same options and every
results file (``benchmarks/results/*.json``) the same provenance keys. Studies and figure
scripts are in ``studies/``.
"""

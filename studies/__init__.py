"""Studies and figure scripts: measurements that calibrate or illustrate, not benchmarks.

Run from the repository root: ``python -m studies.NAME [...]``. Each writes where the
documentation, the README and the tests expect its output (``benchmarks/figures``,
``benchmarks/results``, ``tables/figures``, ``scenes/figures``); see its docstring.
"""

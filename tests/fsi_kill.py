"""A full-model run killed part-way and resumed from its checkpoint (the tests of resume)."""

from __future__ import annotations

import pytest

from dragkit.fsi.control import driver


class KilledError(Exception):
    """Stands in for kill -9 in the middle of a run."""


def killed_then_resumed(params, path, *, fraction: float = 0.6, **options):
    """Run ``params`` with checkpoints in ``path``, kill it past ``fraction`` of t_end,
    then resume it; returns the resumed run's result (the checkpoint must be left)."""

    def kill(t):
        if t > fraction * params.t_end:
            raise KilledError

    with pytest.raises(KilledError):
        driver.run(params, checkpoint=path, progress=kill, **options)
    assert path.exists()
    return driver.run(params, checkpoint=path, resume=True, **options)

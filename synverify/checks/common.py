"""Small helpers shared by the checks."""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

__all__ = ["named", "timer", "proof_for"]


def named(q, z):
    """A point as {coordinate name: value} (None stays None)."""
    if z is None:
        return None
    return {str(s): float(v) for s, v in zip(q.coordinates, np.asarray(z, float).ravel())}


@contextmanager
def timer():
    """``with timer() as elapsed: …; elapsed()`` gives the seconds since entry."""
    start = time.perf_counter()
    yield lambda: time.perf_counter() - start


def proof_for(q, condition, context):
    """Run the argument for ``condition`` (:func:`~synverify.checks.lifted.argument_for`: the
    design's own, else a construction's lifted one); None if there is none."""
    from .lifted import argument_for

    argument = argument_for(q, condition)
    return None if argument is None else argument(q, context)

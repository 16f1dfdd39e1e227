"""The tuner's progress bar; its sweeps run on a :class:`~synverify.cluster.Runner`."""

from __future__ import annotations

import time

__all__ = ["bar"]


def bar(done, total, started, width=20):
    """"[#####---------------] 12/40, ETA 8 s" from the fraction done and the time since ``started``."""
    filled = int(width * done / total) if total else width
    elapsed = time.perf_counter() - started
    eta = f", ETA {elapsed * (total - done) / done:.0f} s" if done else ""
    return f"[{'#' * filled}{'-' * (width - filled)}] {done}/{total}{eta}"

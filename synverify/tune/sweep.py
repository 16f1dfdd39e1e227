"""Sweeps on Dask: a list of plain-data tasks mapped over a cluster, results in task order.

``scheduler`` is the address of an existing cluster (``tcp://host:8786``), ``None`` for a
local cluster of ``workers`` processes on this machine (one thread each: the tasks are
numpy/scipy/sympy work that holds the GIL), or ``"inprocess"`` to run every task here, one
after the other, without Dask (for debugging and for runs too small to pay a cluster's start).
Results are gathered in the order of the tasks, and every task is deterministic, so the
numbers do not depend on how many workers ran them.
"""

from __future__ import annotations

import os
import time

__all__ = ["Runner", "INPROCESS", "bar"]

INPROCESS = "inprocess"


class Runner:
    """Runs task functions over Dask; one cluster for the whole tuning run (``close()`` ends it)."""

    def __init__(self, scheduler=None, workers=None):
        self.scheduler, self.workers = scheduler, workers
        self._client = self._cluster = None

    def connect(self):
        """Start the local cluster or reach the scheduler (OSError when nobody answers)."""
        from dask.distributed import Client, LocalCluster

        if self._client is None:
            if self.scheduler is None:
                n = self.workers or max(1, min(4, os.cpu_count() or 1))
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=40)
                self._client = Client(self._cluster)
            else:
                self._client = Client(self.scheduler, timeout="10s")
        return self._client

    def map(self, fn, tasks, progress=None, what="tasks"):
        """[fn(task) for task in tasks], run on the cluster; ``progress(done, total, what)`` from
        0 (starting) to the total."""
        tasks = list(tasks)
        if not tasks:
            return []
        if progress is not None:
            progress(0, len(tasks), what)
        if self.scheduler == INPROCESS:
            out = []
            for i, task in enumerate(tasks):
                out.append(fn(task))
                if progress is not None:
                    progress(i + 1, len(tasks), what)
            return out
        from dask.distributed import as_completed

        client = self.connect()
        futures = client.map(fn, tasks, pure=False)
        for done, _ in enumerate(as_completed(futures), start=1):
            if progress is not None:
                progress(done, len(tasks), what)
        return client.gather(futures)

    @property
    def description(self) -> str:
        if self.scheduler == INPROCESS:
            return "in this process (no Dask)"
        if self.scheduler is not None:
            return f"Dask cluster at {self.scheduler}"
        if self._client is not None:
            return f"Dask local cluster of {len(self._client.scheduler_info()['workers'])} processes"
        return "Dask local cluster (not started: no task needed it)"

    def close(self):
        for part in (self._client, self._cluster):
            if part is not None:
                part.close()
        self._client = self._cluster = None


def bar(done, total, started, width=20):
    """"[#####---------------] 12/40, ETA 8 s" from the fraction done and the time since ``started``."""
    filled = int(width * done / total) if total else width
    elapsed = time.perf_counter() - started
    eta = f", ETA {elapsed * (total - done) / done:.0f} s" if done else ""
    return f"[{'#' * filled}{'-' * (width - filled)}] {done}/{total}{eta}"

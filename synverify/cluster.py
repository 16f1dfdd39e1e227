"""Where work runs: in this process, on a local Dask cluster, or on a remote one.

A :class:`Runner` maps a module-level function over a list of tasks and gives the results back
in the order of the tasks. ``scheduler`` is :data:`INPROCESS` (every task here, one after the
other, without Dask), :data:`LOCAL` (a ``LocalCluster`` of ``workers`` processes on this
machine, one thread each: the tasks are numpy/sympy work that holds the GIL) or the address of
a running scheduler (``tcp://host:8786``). Every task is deterministic and its result depends on
its inputs alone, so nothing computed depends on how many workers ran it or which finished
first.

``shared`` (:meth:`Runner.map`) is an object every task of a map reads (a compiled system): it
travels pickled with each task (a system pickles as its recipe: kilobytes) and is unpickled
once per worker, which keeps it by the hash of its bytes (:func:`_shared`), so a later task or
map with the same bytes unpickles and compiles nothing. No task depends on data another
worker holds, so Dask gives each task to whichever worker is free; a worker lost mid-run has
its tasks run again by Dask elsewhere.

The proof engine reads the runner of the verification in progress (:func:`current`, set by
:func:`using`): the command line's ``--scheduler`` chooses it, the default is this process.
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import os
import pickle

__all__ = ["Runner", "INPROCESS", "LOCAL", "current", "using"]

INPROCESS = "inprocess"
LOCAL = "local"
CONNECT_TIMEOUT = "10s"
"""How long reaching a scheduler may take before the command says nobody answers."""


class Runner:
    """Runs task functions here or over Dask; one cluster for a whole run (``close()`` ends it).

    ``scheduler`` None is :data:`LOCAL` (the tuner's default)."""

    def __init__(self, scheduler=INPROCESS, workers=None):
        self.scheduler = LOCAL if scheduler is None else scheduler
        self.workers = workers
        self._client = self._cluster = None

    @property
    def distributed(self) -> bool:
        """True when tasks go to Dask workers (False: they run in this process)."""
        return self.scheduler != INPROCESS

    def connect(self):
        """Start the local cluster or reach the scheduler (OSError when nobody answers)."""
        from dask.distributed import Client, LocalCluster

        if self._client is None:
            if self.scheduler == LOCAL:
                n = self.workers or max(1, min(4, os.cpu_count() or 1))
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=40)
                self._client = Client(self._cluster)
            else:
                self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT)
        return self._client

    def map(self, fn, tasks, progress=None, what="tasks", shared=None, stop=None):
        """[fn(task) for task in tasks], or [fn(shared, task) …] with ``shared``, run where the
        runner runs; ``progress(done, total, what)`` from 0 (starting) to the total. ``stop()``,
        asked between tasks, ends the map early when true: the tasks not done then are None."""
        tasks = list(tasks)
        if not tasks:
            return []
        if progress is not None:
            progress(0, len(tasks), what)
        if not self.distributed:
            out = [None] * len(tasks)
            for i, task in enumerate(tasks):
                if stop is not None and stop():
                    break
                out[i] = fn(task) if shared is None else fn(shared, task)
                if progress is not None:
                    progress(i + 1, len(tasks), what)
            return out
        from dask.distributed import as_completed

        client = self.connect()
        if shared is not None:
            blob = pickle.dumps(shared)
            fn, tasks = _with_shared, [(fn, hashlib.sha256(blob).hexdigest(), blob, task) for task in tasks]
        futures = client.map(fn, tasks, pure=False)
        for done, _ in enumerate(as_completed(futures), start=1):
            if progress is not None:
                progress(done, len(tasks), what)
            if stop is not None and stop():
                break
        # a task that raised raises here (gather), whether the map was stopped or not: a failure
        # is never a task "not done"
        ended = [f.status in ("finished", "error") for f in futures]
        client.cancel([f for f, over in zip(futures, ended) if not over])
        results = iter(client.gather([f for f, over in zip(futures, ended) if over]))
        return [next(results) if over else None for over in ended]

    @property
    def worker_count(self) -> int:
        """Workers the cluster has now (1 in this process)."""
        if not self.distributed:
            return 1
        return len(self.connect().scheduler_info()["workers"])

    @property
    def description(self) -> str:
        if not self.distributed:
            return "in this process (no Dask)"
        if self.scheduler != LOCAL:
            return f"Dask cluster at {self.scheduler}"
        if self._client is not None:
            return f"Dask local cluster of {len(self._client.scheduler_info()['workers'])} processes"
        return "Dask local cluster (not started: no task needed it)"

    def close(self):
        for part in (self._client, self._cluster):
            if part is not None:
                part.close()
        self._client = self._cluster = None


_SHARED: dict = {}
"""A worker's shared objects by the hash of their pickled bytes (the last eight)."""


def _shared(key, blob):
    """The object pickled in ``blob``, unpickled once per process (its key: the bytes' hash)."""
    if key not in _SHARED:
        if len(_SHARED) >= 8:
            _SHARED.pop(next(iter(_SHARED)))
        _SHARED[key] = pickle.loads(blob)
    return _SHARED[key]


def _with_shared(task):
    """fn(shared, task) on a worker, ``shared`` from its bytes (:func:`_shared`)."""
    fn, key, blob, task = task
    return fn(_shared(key, blob), task)


_CURRENT = contextvars.ContextVar("synverify_runner", default=None)
_HERE = Runner(INPROCESS)


def current() -> Runner:
    """The runner of the work in progress (:func:`using`), this process by default."""
    return _CURRENT.get() or _HERE


@contextlib.contextmanager
def using(runner: Runner | None):
    """Within the block, :func:`current` is ``runner`` (None: leave it as it is)."""
    if runner is None:
        yield current()
        return
    token = _CURRENT.set(runner)
    try:
        yield runner
    finally:
        _CURRENT.reset(token)

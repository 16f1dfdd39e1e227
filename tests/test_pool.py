"""WorkPool: tasks computed by a forked worker give what this process would; tasks no worker
started are taken back; a worker's error reaches the caller; a dead worker's task is computed
here; SYNVERIFY_JOBS is read as documented. And a verification's confirmations come out the
same with the pool as without it."""

import multiprocessing
import os
import sys
import time

import numpy as np
import pytest

from synverify.errors import ParameterError
from synverify.simulation import pool as pool_module
from synverify.simulation.pool import WorkPool, jobs

fork = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="workers are forked on Linux only")


def where_and_what(shared, k):
    """(pid of the process that ran it, a value of the shared object and k)."""
    return os.getpid(), float(shared[k] ** 2)


def fails(shared, k):
    raise ValueError(f"task {k} fails")


def dies_in_worker(shared, parent):
    if os.getpid() != parent:
        os._exit(3)
    return "computed here"


def sleeps(shared, seconds):
    time.sleep(seconds)
    return seconds


@fork
def test_worker_results_equal_and_in_order():
    data = np.linspace(0.0, 1.0, 7)
    with WorkPool({"x": data}, workers=1) as pool:
        tasks = [pool.submit(where_and_what, "x", k) for k in range(7)]
        tasks[0].future.result(timeout=120)  # the worker took the first one, at any load
        results = WorkPool.results(tasks)
    assert [value for _, value in results] == [float(data[k] ** 2) for k in range(7)]
    pids = {pid for pid, _ in results}
    assert os.getpid() != results[0][0]  # the first task was the worker's
    assert pids <= {os.getpid(), results[0][0]}


def test_without_workers_everything_runs_here_on_demand():
    with WorkPool({"x": np.arange(3.0)}, workers=0) as pool:
        tasks = [pool.submit(where_and_what, "x", k) for k in range(3)]
        assert not any(task.done for task in tasks)  # nothing computed before it is asked for
        results = WorkPool.results(tasks)
    assert results == [(os.getpid(), 0.0), (os.getpid(), 1.0), (os.getpid(), 4.0)]


@fork
def test_tasks_no_worker_started_are_taken_back():
    with WorkPool({"x": np.ones(1)}, workers=1) as pool:
        slow = pool.submit(sleeps, "x", 2.0)
        time.sleep(0.3)
        rest = [pool.submit(where_and_what, "x", 0) for _ in range(6)]
        results = WorkPool.results([slow] + rest)
    assert results[0] == 2.0
    # the worker holds the slow one and at most two queued; the rest were computed here
    assert sum(pid == os.getpid() for pid, _ in results[1:]) >= 4


@fork
def test_a_workers_error_reaches_the_caller():
    with WorkPool({"x": None}, workers=1) as pool:
        task = pool.submit(fails, "x", 4)
        time.sleep(0.5)
        with pytest.raises(ValueError, match="task 4 fails"):
            task.result()


@fork
def test_a_dead_workers_task_is_computed_here():
    with WorkPool({"x": None}, workers=1) as pool:
        task = pool.submit(dies_in_worker, "x", os.getpid())
        time.sleep(0.5)
        assert task.result() == "computed here"


@fork
def test_leaving_on_an_error_stops_the_worker():
    with pytest.raises(KeyError):
        with WorkPool({"x": None}, workers=1) as pool:
            pool.submit(sleeps, "x", 60.0)
            for _ in range(600):  # the worker, started at any load
                processes = multiprocessing.active_children()
                if processes:
                    break
                time.sleep(0.1)
            assert processes
            raise KeyError("a check failed")
    for process in processes:
        process.join(timeout=10)
        assert not process.is_alive()
    assert pool_module._SHARED == {}


def test_jobs_reads_the_environment(monkeypatch):
    monkeypatch.setenv("SYNVERIFY_JOBS", "1")
    assert jobs() == 1
    assert WorkPool({}).workers == 0
    monkeypatch.setenv("SYNVERIFY_JOBS", "3")
    assert jobs() == 3
    for bad in ("0", "two", "-1", "1.5"):
        monkeypatch.setenv("SYNVERIFY_JOBS", bad)
        with pytest.raises(ParameterError, match="SYNVERIFY_JOBS"):
            jobs()
    monkeypatch.delenv("SYNVERIFY_JOBS")
    assert 1 <= jobs() <= pool_module.MAX_JOBS


@fork
def test_confirmations_are_the_same_beside_the_checks(monkeypatch):
    """certify with a worker gives the confirmations of certify in one process, number for
    number and in the same order: the paper's arcs submitted before the checks and the certified
    level's when T gives it (T runs first), the circle's when Ψ has given its points."""
    from synverify.registry import preset_design
    from synverify.search.budget import budget
    from synverify.verify import certify

    runs = {}
    for preset in ("paper", "circle"):  # starts known before the checks; given by Ψ's points
        design = preset_design(preset)
        for count in ("1", "2"):
            monkeypatch.setenv("SYNVERIFY_JOBS", count)
            certificate = certify(design, design.controllers[:2], budget("quick"), 0)
            runs[preset, count] = {name: c.to_json() for name, c in certificate.confirmations.items()}
        assert runs[preset, "1"] == runs[preset, "2"]
    labels = [a["label"] for a in runs["paper", "2"]["smooth"]["arcs"]]
    assert labels[-1] == "just inside the certified level, on ∂𝒳" and len(labels) == 4


@fork
def test_no_worker_beside_other_threads_or_in_a_daemon():
    """A fork beside another thread copies its locks but not the thread; a daemonic process may
    have no children: then every task runs here."""
    import threading

    release = threading.Event()
    thread = threading.Thread(target=release.wait)
    thread.start()
    try:
        with WorkPool({"x": np.arange(2.0)}, workers=1) as pool:
            tasks = [pool.submit(where_and_what, "x", k) for k in range(2)]
            assert pool.workers == 0
            assert [pid for pid, _ in WorkPool.results(tasks)] == [os.getpid()] * 2
    finally:
        release.set()
        thread.join()
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_pool_in_a_daemon, args=(queue,), daemon=True)
    child.start()
    assert queue.get(timeout=60) == "ran here"
    child.join(timeout=60)


def _pool_in_a_daemon(queue):
    with WorkPool({"x": np.arange(1.0)}, workers=1) as pool:
        task = pool.submit(where_and_what, "x", 0)
        queue.put("ran here" if task.result()[0] == os.getpid() and pool.workers == 0 else "forked")


@fork
def test_after_a_worker_died_every_task_is_computed_here():
    """A dead worker breaks the executor: later submissions run here (no crash)."""
    with WorkPool({"x": np.arange(3.0)}, workers=1) as pool:
        first = pool.submit(dies_in_worker, "x", os.getpid())
        time.sleep(0.5)
        later = [pool.submit(where_and_what, "x", k) for k in range(3)]
        assert first.result() == "computed here"
        assert WorkPool.results(later) == [(os.getpid(), float(k * k)) for k in range(3)]


@fork
def test_a_worker_leaves_when_its_parent_is_killed(tmp_path):
    """A worker whose parent died (SIGKILL: no exit handler ran) exits instead of waiting."""
    import signal
    import subprocess

    script = tmp_path / "parent.py"
    script.write_text(
        "import os, sys, time\n"
        "from synverify.simulation.pool import WorkPool\n"
        "def pid(shared):\n    return os.getpid()\n"
        "pool = WorkPool({'x': None}, workers=1)\n"
        "print(pool.submit(pid, 'x').future.result(), flush=True)\n"
        "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    worker = int(parent.stdout.readline())
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=30)
    for _ in range(100):
        if not _running(worker):
            break
        time.sleep(0.1)
    else:
        os.kill(worker, signal.SIGKILL)
        pytest.fail("the worker outlived its parent by 10 s")


def _running(pid) -> bool:
    """The process exists and is not a zombie (exited, not yet reaped)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True

"""Boxes per second of Ψ's Krawczyk paving in this process and on local Dask clusters.

    python benchmarks/bench_cluster.py [--preset torus-6d] [--arithmetic crival|arb] [--workers 1 2]
                                       [--repeat 5] [--task N]

For each runner: the paving of the preset's hybrid quadruple at the standard budget (the same
boxes everywhere: the search is a function of the design and the budget), its wall-clock
seconds (best and median of ``--repeat``, after a warm-up run that starts the cluster and
compiles the forms on its workers), boxes per second (of the best), and the bytes one task
sends and gets back. docs/cluster.md
quotes the numbers.
"""

import argparse
import pickle
import time

import numpy as np

from synverify import cluster
from synverify.checks.critical import _zeros_in_box
from synverify.checks.paving import engine_budget
from synverify.model.domain import domain_axes
from synverify.proof import krawczyk
from synverify.proof.forms import ARB
from synverify.proof.krawczyk import enclose_critical_zeros, psi_quadruple
from synverify.proof.recombine import critical_forms, critical_system
from synverify.registry import preset_design
from synverify.search.budget import budget


def search(q, arithmetic):
    """Ψ's paving at the standard budget: the verification's (crival) or recheck's re-run (arb)."""
    if arithmetic == "crival":
        return _zeros_in_box(q, budget("standard"))
    psi = psi_quadruple(q)
    G, J, where, guard, evaluator = critical_system(psi, ARB.name)
    variables = critical_forms(psi, evaluator)[2]
    return enclose_critical_zeros(psi, (G, J, variables), where=where, budget=engine_budget(budget("standard")),
                                  evaluator=evaluator, domain_axes=domain_axes(psi, variables), smooth=guard,
                                  recipe=(critical_system, (psi, evaluator.name)))


def paving(q, runner, repeat, arithmetic):
    """(zeros, best seconds, median seconds) of ``repeat`` runs after a warm-up run (the
    cluster started, the forms compiled where they run). One cluster at a time: a local
    cluster's scheduler runs in this process and takes its share of the GIL even when idle."""
    with cluster.using(runner):
        search(q, arithmetic)
        seconds = []
        for _ in range(repeat):
            start = time.perf_counter()
            zeros = search(q, arithmetic)
            seconds.append(time.perf_counter() - start)
    return zeros, min(seconds), float(np.median(seconds))


def transfer(q, boxes):
    """Bytes a task of ``boxes`` boxes sends (its boxes, depths and the system's recipe) and
    gets back per box it decides (the box and its fate), pickled as Dask sends them."""
    d = len(q.coordinates)
    A = np.zeros((boxes, d))
    system = krawczyk.ZeroSystem(None, None, None, None, recipe=(critical_system, (psi_quadruple(q), ARB.name)))
    task = (A, A + 1, np.ones(d), np.zeros(boxes, int), krawczyk.LOOKAHEAD, boxes, 96)
    fates = (A.copy(), A + 1, np.zeros(boxes, np.int8), A + 2, A + 3, np.zeros(boxes, int))
    return len(pickle.dumps((pickle.dumps(system), task))), len(pickle.dumps(fates)) / boxes


class Rehearsal(cluster.Runner):
    """A runner that says it is a cluster of ``workers`` but runs every task here, one after the
    other, and keeps, per map, the boxes each task decided: the paving's work as a cluster of
    that size would be given it."""

    def __init__(self, workers):
        super().__init__(cluster.INPROCESS)
        self.count, self.maps = workers, []

    distributed = True

    @property
    def worker_count(self):
        return self.count

    def map(self, fn, tasks, progress=None, what="tasks", shared=None, stop=None):
        out = [fn(shared, task) for task in tasks]
        if tasks:   # a wave decided ahead makes no map
            self.maps.append(([len(task[0]) for task in tasks], [len(part[0]) for part in out]))
        return out


def rehearsed(q, arithmetic, workers):
    """[(boxes sent, boxes decided) per task] for each map of the paving on ``workers`` workers."""
    runner = Rehearsal(workers)
    with cluster.using(runner):
        search(q, arithmetic)
    return runner.maps


def round_trip(runner, repeat=20):
    """Seconds of a Dask task that does nothing (submit, run, result), best of ``repeat``."""
    client = runner.connect()
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        client.submit(abs, 1, pure=False).result()
        best = min(best, time.perf_counter() - start)
    return best


def estimate(maps, per_box, latency, sent, back, workers, bandwidth=1e9):
    """Seconds of the paving on ``workers`` workers from its maps on that many (:func:`rehearsed`),
    the per-box cost, a task's round trip and the bytes per task: each map's tasks go to
    the workers as they free up (the longest first here, a bound on Dask's order), each
    paying its boxes, the round trip and its transfer (``bandwidth`` bytes/s)."""
    total = 0.0
    for sizes, decided in maps:
        loads = np.zeros(workers)
        for given, done in sorted(zip(sizes, decided), key=lambda t: -t[1]):
            loads[np.argmin(loads)] += done * per_box + latency + (sent + done * back) / bandwidth
        total += loads.max()
    return total


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="torus-6d")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--arithmetic", choices=("crival", "arb"), default="crival",
                        help="crival: the verification's paving; arb: recheck's re-run of it")
    parser.add_argument("--estimate", type=int, nargs="*", default=[64],
                        help="worker counts to estimate the paving's time for (default 64)")
    parser.add_argument("--task", type=int, default=krawczyk.TASK, help="boxes per task")
    args = parser.parse_args()
    krawczyk.TASK = args.task
    q = preset_design(args.preset).hybrid
    sent, back = transfer(q, krawczyk.TASK)
    print(f"{args.preset}: Ψ's paving at standard in {args.arithmetic}; a task of {krawczyk.TASK} boxes sends "
          f"{sent / 1e3:.0f} kB, gets {back:.0f} bytes back per box decided; {krawczyk.LOOKAHEAD} levels looked ahead")
    runners = {"this process": cluster.Runner(cluster.INPROCESS)}
    runners.update({f"local cluster, {n} worker(s)": cluster.Runner(cluster.LOCAL, workers=n) for n in args.workers})
    results = {}
    for label, runner in runners.items():
        try:
            results[label] = paving(q, runner, args.repeat, args.arithmetic)
        finally:
            runner.close()
    rates = {}
    for label, (zeros, seconds, median) in results.items():
        rates[label] = zeros.boxes / seconds
        print(f"  {label:28s} {zeros.boxes:8d} boxes  best {seconds:7.2f} s, median {median:7.2f} s  "
              f"{rates[label]:9.0f} boxes/s  ({zeros.summary()['zeros_enclosed']} zeros, complete: {zeros.complete})")
    zeros, seconds_here, _ = results["this process"]
    boxes_here = zeros.boxes
    per_box = seconds_here / boxes_here
    runner = cluster.Runner(cluster.LOCAL, workers=1)
    try:
        latency = round_trip(runner)
    finally:
        runner.close()
    print(f"  {per_box * 1e6:.0f} µs per box here, a task's round trip {latency * 1e3:.1f} ms")
    for n in [1, 2] + list(args.estimate):
        maps = rehearsed(q, args.arithmetic, n)
        guess = estimate(maps, per_box, latency, sent, back, n)
        widest = max(sum(decided) for _, decided in maps)
        print(f"  estimate, {n:3d} worker(s): {len(maps)} maps of {sum(len(s) for s, _ in maps)} tasks (the widest "
              f"deciding {widest} boxes): {guess:7.2f} s ({boxes_here / guess:9.0f} boxes/s)")
    ones = [r for label, r in rates.items() if "1 worker" in label]
    for label, rate in rates.items():
        if ones and "cluster" in label and "1 worker" not in label:
            print(f"  {label}: {rate / ones[0]:.2f}× one worker")


if __name__ == "__main__":
    main()

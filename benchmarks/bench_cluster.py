"""Boxes per second of Ψ's Krawczyk paving in this process and on local Dask clusters.

    python benchmarks/bench_cluster.py [--preset torus-6d] [--arithmetic crival|arb] [--workers 1 2]
                                       [--repeat 3] [--task N]

For each runner: the paving of the preset's hybrid quadruple at the standard budget (the same
boxes everywhere: the search is a function of the design and the budget), its wall-clock
seconds (best of ``--repeat``, after a warm-up run that starts the cluster and compiles the forms
on its workers), boxes per second, and the bytes one task sends and gets back. docs/cluster.md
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
    with cluster.using(runner):
        search(q, arithmetic)                                  # warm-up: forms compiled where they run
        best, zeros = np.inf, None
        for _ in range(repeat):
            start = time.perf_counter()
            zeros = search(q, arithmetic)
            best = min(best, time.perf_counter() - start)
    return zeros, best


def transfer(q):
    """Bytes of one full task (its boxes) and of its fates, pickled as Dask sends them."""
    d = len(q.coordinates)
    A = np.zeros((krawczyk.TASK, d))
    task = (A, A + 1, np.ones(d))
    fates = [(krawczyk.SPLIT_BOX, A[i].copy(), A[i] + 1, 0) for i in range(krawczyk.TASK)]
    return len(pickle.dumps(task)), len(pickle.dumps(fates))


def waves(q, arithmetic):
    """The box count of every wave of the paving (in this process)."""
    sizes, original = [], cluster.Runner.map

    def counting(self, fn, tasks, *args, **kwargs):
        sizes.append(sum(len(task[0]) for task in tasks))
        return original(self, fn, tasks, *args, **kwargs)

    cluster.Runner.map = counting
    try:
        search(q, arithmetic)
    finally:
        cluster.Runner.map = original
    return sizes


def round_trip(runner, repeat=20):
    """Seconds of a Dask task that does nothing (submit, run, result), best of ``repeat``."""
    client = runner.connect()
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        client.submit(abs, 1, pure=False).result()
        best = min(best, time.perf_counter() - start)
    return best


def estimate(sizes, per_box, latency, sent, back, workers, bandwidth=1e9):
    """Seconds of the paving on ``workers`` workers from the wave sizes, the per-box cost, a
    task's round trip and the bytes per full task: a wave of one task runs here; a larger one is
    cut as the engine cuts it and its tasks run ⌈tasks / workers⌉ deep, each paying the round
    trip and its transfer (``bandwidth`` bytes/s)."""
    total = 0.0
    for size in sizes:
        if size < 2 * krawczyk.MIN_TASK:
            total += size * per_box
            continue
        chunk = max(krawczyk.MIN_TASK, min(krawczyk.TASK, -(-size // workers)))
        tasks = -(-size // chunk)
        depth = -(-tasks // workers)
        total += depth * (chunk * per_box + latency + chunk / krawczyk.TASK * (sent + back) / bandwidth)
    return total


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="torus-6d")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--arithmetic", choices=("crival", "arb"), default="crival",
                        help="crival: the verification's paving; arb: recheck's re-run of it")
    parser.add_argument("--estimate", type=int, nargs="*", default=[64],
                        help="worker counts to estimate the paving's time for (default 64)")
    parser.add_argument("--task", type=int, default=krawczyk.TASK, help="boxes per task")
    args = parser.parse_args()
    krawczyk.TASK = args.task
    q = preset_design(args.preset).hybrid
    sent, back = transfer(q)
    print(f"{args.preset}: Ψ's paving at standard in {args.arithmetic}, tasks of {krawczyk.TASK} boxes "
          f"({sent / 1e3:.0f} kB sent, {back / 1e3:.0f} kB back per task)")
    rows = [("this process", cluster.Runner(cluster.INPROCESS))]
    rows += [(f"local cluster, {n} worker(s)", cluster.Runner(cluster.LOCAL, workers=n)) for n in args.workers]
    rates = {}
    for label, runner in rows:
        try:
            zeros, seconds = paving(q, runner, args.repeat, args.arithmetic)
        finally:
            runner.close()
        rates[label] = zeros.boxes / seconds
        if runner.scheduler == cluster.INPROCESS:
            seconds_here, boxes_here = seconds, zeros.boxes
        print(f"  {label:28s} {zeros.boxes:8d} boxes  {seconds:7.2f} s  {rates[label]:9.0f} boxes/s  "
              f"({zeros.summary()['zeros_enclosed']} zeros, complete: {zeros.complete})")
    sizes = waves(q, args.arithmetic)
    per_box = seconds_here / boxes_here
    runner = cluster.Runner(cluster.LOCAL, workers=1)
    try:
        latency = round_trip(runner)
    finally:
        runner.close()
    print(f"  {len(sizes)} waves, the widest {max(sizes)} boxes; {per_box * 1e6:.0f} µs per box here, "
          f"a task's round trip {latency * 1e3:.1f} ms")
    for n in [1, 2] + list(args.estimate):
        guess = estimate(sizes, per_box, latency, sent, back, n)
        print(f"  estimate, {n:3d} worker(s): {guess:7.2f} s ({boxes_here / guess:9.0f} boxes/s)")
    ones = [r for label, r in rates.items() if "1 worker" in label]
    for label, rate in rates.items():
        if ones and "cluster" in label and "1 worker" not in label:
            print(f"  {label}: {rate / ones[0]:.2f}× one worker")


if __name__ == "__main__":
    main()

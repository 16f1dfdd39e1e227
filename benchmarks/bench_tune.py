"""Benchmarks of ``synverify tune`` (numbers printed, nothing asserted).

1. Gap evaluations per second, closed-form path: the navigation closed forms at (p*, 0),
   vectorized over candidate Θ (target ≥ 1e4/s).
2. Gap evaluations per second, generic path: the circle design through the Ψ machinery —
   μ at its critical points for many Θ (points fixed), and a full evaluation that rebuilds the
   design from plain data and re-finds its critical points warm-started from a neighbour's.
3. A 2,000-point sweep on Dask (the circle's gap over a γ × θ̄ grid, one task per γ, each task
   rebuilding the design): wall time with 1 and 2 local worker processes, the speed-up, and
   whether the results are identical.

Run: ``python benchmarks/bench_tune.py [--skip-dask]``.
"""

import sys
import time

import numpy as np

from synverify.navigation.tuning import NavigationGap
from synverify.registry import preset_design
from synverify.search.budget import budget
from synverify.tune.models import CriticalPointGap
from synverify.tune.sweep import Runner
from synverify.tune.tasks import design_data, gap_task


def _rate(fn, count, repeats=3):
    fn()
    best = min(_timed(fn) for _ in range(repeats))
    return count / best, best


def _timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def closed_form(n=200_000, size=2):
    model = NavigationGap(preset_design("paper").params)
    rng = np.random.default_rng(0)
    thetas = rng.uniform(-np.pi, np.pi, (n, size, 1))
    gamma = rng.uniform(0.2, 20.0, n)
    rate, seconds = _rate(lambda: model.gap(thetas, gamma), n)
    print(f"closed form: {rate:,.0f} gap evaluations/s ({n} candidates, |Θ| = {size}, {seconds * 1e3:.1f} ms)"
          f"  [target ≥ 1e4/s]")


def generic(n=20_000, rebuilds=5):
    design = preset_design("circle")
    model = CriticalPointGap(design, budget("quick"))
    rng = np.random.default_rng(0)
    thetas = rng.uniform(-np.pi, np.pi, (n, 2, 1))
    rate, seconds = _rate(lambda: model.gap(thetas), n)
    print(f"generic (circle, critical points fixed): {rate:,.0f} gap evaluations/s ({n} Θ, {seconds * 1e3:.1f} ms)")
    data = design_data(design)
    gammas = np.linspace(0.1, 0.3, rebuilds)

    def rebuilt():
        warm = model.points
        for g in gammas:
            task = {**data, "circle": {**data["circle"], "gamma": float(g)}}
            warm = gap_task({"design": task, "thetas": thetas[:1].tolist(), "warm": warm.tolist()})["points"]
            warm = np.asarray(warm)
    seconds = _timed(rebuilt)
    print(f"generic (circle, rebuilt + warm-started Ψ per candidate): {rebuilds / seconds:.2f} evaluations/s "
          f"({seconds / rebuilds:.2f} s each)")


def dask_sweep(rows=40, columns=50):
    design = preset_design("circle")
    model = CriticalPointGap(design, budget("quick"))
    data = design_data(design)
    axis = np.linspace(0.05, np.pi - 0.05, columns)
    tasks = [{"design": {**data, "circle": {**data["circle"], "gamma": float(g)}},
              "thetas": [[[t]] for t in axis], "warm": model.points.tolist()}
             for g in np.linspace(0.05, 0.5, rows)]
    results, times = {}, {}
    for workers in (1, 2):
        runner = Runner(None, workers)
        try:
            runner.map(gap_task, tasks[:2])  # start the cluster and import synverify in the workers
            t0 = time.perf_counter()
            results[workers] = runner.map(gap_task, tasks)
            times[workers] = time.perf_counter() - t0
        finally:
            runner.close()
        print(f"dask sweep, {rows * columns} points in {rows} tasks, {workers} worker(s): {times[workers]:.2f} s")
    same = results[1] == results[2]
    print(f"speed-up with 2 workers: {times[1] / times[2]:.2f}×; results identical: {same}")


if __name__ == "__main__":
    closed_form()
    generic()
    if "--skip-dask" not in sys.argv:
        dask_sweep()

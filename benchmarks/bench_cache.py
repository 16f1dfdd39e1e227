"""Benchmark of the persistent cache (numbers printed, nothing asserted).

1. Wall and CPU seconds of ``synverify verify --preset paper`` per budget, whole process:
   cold (an empty cache directory), warm (the same directory again) and ``--no-cache``,
   alternated, median of ``--repeats`` (target of issue 12: quick ≤ 3 s, standard ≤ 10 s wall).
2. CPU seconds of building each preset's design (its modules imported, its quadruples and
   their ∇V, F and V̇ formed) in a fresh process after the verify path's imports: cold, warm
   and ``SYNVERIFY_NO_CACHE=1``, median of ``--repeats``.
3. Where a warm run's time goes (quick, in this process, under cProfile): the compilations
   still done (sympy.lambdify calls that were not cache hits) and the seconds spent in sympy,
   by the synverify function calling it.

Run: ``python benchmarks/bench_cache.py [--budgets quick,standard] [--repeats 3]
[--presets paper,two-obstacles]`` (``--budgets ""`` skips part 1).
"""

import argparse
import collections
import cProfile
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time

from synverify import cache

COMMAND = [sys.executable, "-m", "synverify.cli", "verify", "--preset", "paper"]


def timed_run(budget, cache_dir, *extra):
    """(wall, cpu) seconds of one whole verify process."""
    env = {**os.environ, cache.DIR_ENV: cache_dir}
    env.pop(cache.NO_CACHE_ENV, None)
    start = time.perf_counter()
    process = subprocess.Popen([*COMMAND, "--budget", budget, *extra], env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(process.pid, 0)
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime


def cold_warm(budget, repeats):
    """{mode: [(wall, cpu)]} for cold, warm and --no-cache runs, alternated."""
    runs = collections.defaultdict(list)
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as folder:
            runs["cold"].append(timed_run(budget, folder))
            runs["warm"].append(timed_run(budget, folder))
            runs["--no-cache"].append(timed_run(budget, folder, "--no-cache"))
    return runs


def print_cold_warm(budget, runs):
    print(f"verify --preset paper --budget {budget} (median of {len(runs['cold'])}, whole process)")
    for mode, samples in runs.items():
        wall = statistics.median(w for w, _ in samples)
        cpu = statistics.median(c for _, c in samples)
        print(f"  {mode:11s} wall {wall:6.2f} s   cpu {cpu:6.2f} s")
    saved = [c - w for (_, c), (_, w) in zip(runs["cold"], runs["warm"])]
    print(f"  warm saves {statistics.median(saved):.2f} CPU s per run")


BUILD = """
import time
import synverify.verify  # the verify path's imports (numpy, scipy, sympy …): not counted
from synverify.registry import preset_design
start = time.process_time()
for q in preset_design({preset!r}).quadruples.values():
    if q is not None:
        q.grad_V, q.closed_loop, q.V_dot
print(time.process_time() - start)
"""


def build_seconds(preset, cache_dir, enabled=True):
    """CPU seconds of building ``preset`` in a fresh process (see BUILD)."""
    env = {**os.environ, cache.DIR_ENV: cache_dir, cache.NO_CACHE_ENV: "0" if enabled else "1"}
    out = subprocess.run([sys.executable, "-c", BUILD.format(preset=preset)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return float(out.split()[-1])


def print_builds(presets, repeats):
    print("design build, CPU s in a fresh process (median of %d): cold / warm / no cache" % repeats)
    for preset in presets:
        runs = collections.defaultdict(list)
        for _ in range(repeats):
            with tempfile.TemporaryDirectory() as folder:
                runs["cold"].append(build_seconds(preset, folder))
                runs["warm"].append(build_seconds(preset, folder))
                runs["no cache"].append(build_seconds(preset, folder, enabled=False))
        print(f"  {preset:14s} " + " / ".join(f"{statistics.median(v):.3f}" for v in runs.values()))


def warm_profile(cache_dir):
    """(lambdify calls that compiled, {synverify caller: sympy seconds}) of a warm quick run."""
    os.environ[cache.DIR_ENV] = cache_dir
    from synverify import cli
    from synverify.model import compiled

    misses, lambdify_by_key = [], compiled.lambdify_by_key

    def counting(key, *rest, **options):
        if cache.get(key) is None:
            misses.append(key)
        return lambdify_by_key(key, *rest, **options)

    compiled.lambdify_by_key = counting
    profile = cProfile.Profile()
    with open(os.devnull, "w") as quiet:
        stdout, sys.stdout = sys.stdout, quiet
        try:
            profile.runcall(cli.main, ["verify", "--preset", "paper", "--budget", "quick"])
        finally:
            sys.stdout = stdout
            compiled.lambdify_by_key = lambdify_by_key
    by_caller = collections.Counter()
    for func, (_, _, _, _, callers) in pstats.Stats(profile).stats.items():
        if "/sympy/" in func[0]:
            for caller, timing in callers.items():
                if "/synverify/" in caller[0]:
                    where = caller[0].split("/synverify/")[-1]
                    by_caller[f"{where}:{caller[2]}"] += timing[3]
    return misses, by_caller


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budgets", default="quick,standard")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--presets", default="paper,two-obstacles")
    options = parser.parse_args()
    for budget in filter(None, options.budgets.split(",")):
        print_cold_warm(budget, cold_warm(budget, options.repeats))
    print_builds(options.presets.split(","), options.repeats)
    with tempfile.TemporaryDirectory() as folder:
        timed_run("quick", folder)  # fills the cache
        misses, by_caller = warm_profile(folder)
    print(f"\nwarm quick run, profiled: {len(misses)} compilations not served by the cache; "
          f"sympy time {sum(by_caller.values()):.2f} s, by caller:")
    for where, seconds in by_caller.most_common(8):
        print(f"  {seconds:6.2f} s  {where}")


if __name__ == "__main__":
    main()

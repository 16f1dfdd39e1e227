"""Benchmarks of verification (numbers printed, nothing asserted).

1. V̇ evaluations per second: the vectorized compiled model vs two per-point Python loops,
   one calling the same compiled function per point, one with a scalar ``math`` lambdify (the
   fastest loop we know) (targets: ≥ 1e6 points/s on one core, ≥ 100× the loop).
2. Wall time of ``synverify verify --preset paper`` for each budget, median of 3 warm processes,
   with the confirming arcs beside the checks and in one process (``SYNVERIFY_JOBS=1``)
   (targets, issue 12: quick ≤ 3 s, standard ≤ 10 s on the 2-core machine).
3. The generic engine alone (``--engine-only``, no confirming simulations): wall and CPU time
   to prove the whole paper preset (hybrid, smooth, backstepping) at the standard budget
   (target ≤ 30 s, 10 s the aim), the CPU seconds of each check, how many conditions ended
   proved, and the boxes of the certified level's paving (smooth and backstepping T).

Run: ``python benchmarks/bench_verify.py [--skip-cli] [--skip-engine]``.
"""

import math
import subprocess
import sys
import time

import numpy as np
import sympy as sp

from synverify.navigation.design import build_design
from synverify.navigation.params import preset


def vdot_rates(n_vectorized=1_000_000, n_loop=20_000, repeats=3):
    q = build_design(preset("paper")).hybrid
    cq = q.compiled()
    rng = np.random.default_rng(0)
    lo, hi = q.search_box
    Z = rng.uniform(lo, hi, size=(n_vectorized, 3))
    cq.V_dot(Z[:8])
    vec = min(_timed(lambda: cq.V_dot(Z)) for _ in range(repeats))
    scalar = sp.lambdify(list(q.coordinates) + list(q.parameters), q.V_dot, modules="math")
    values = [float(v) for v in q.parameters.values()]

    def loop():
        out = []
        for z in Z[:n_loop]:
            try:
                out.append(scalar(*z, *values))
            except ValueError:  # math.log of a negative number inside the obstacle
                out.append(math.nan)
        return out

    looped = min(_timed(loop) for _ in range(repeats))
    per_point = min(_timed(lambda: [cq.V_dot(z[None]) for z in Z[: n_loop // 4]]) for _ in range(repeats))
    return n_vectorized / vec, n_loop / looped, (n_loop // 4) / per_point


def _timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


TARGETS = {"quick": 3.0, "standard": 10.0, "thorough": math.inf}


def cli_times(budgets=("quick", "standard"), repeats=3):
    """{(budget, jobs): median wall seconds} of whole ``synverify verify --preset paper`` processes
    (warm cache, after one warm-up), with the confirming arcs beside the checks (jobs "auto") and
    all in one process (``SYNVERIFY_JOBS=1``)."""
    import os
    import statistics

    command = [sys.executable, "-m", "synverify.cli", "verify", "--preset", "paper", "--budget"]
    subprocess.run(command + ["quick"], check=False, capture_output=True)
    out = {}
    for name in budgets:
        for jobs in ("auto", "1"):
            env = {k: v for k, v in os.environ.items() if k != "SYNVERIFY_JOBS"}
            if jobs != "auto":
                env["SYNVERIFY_JOBS"] = jobs
            walls = []
            for _ in range(repeats):
                start = time.perf_counter()
                subprocess.run(command + [name], check=False, capture_output=True, env=env)
                walls.append(time.perf_counter() - start)
            out[name, jobs] = statistics.median(walls)
    return out


def engine_only(budget_name="standard"):
    """(wall seconds, CPU seconds, {quadruple: {condition: (verdict, CPU seconds)}}, {quadruple:
    boxes of the certified level's paving}) of the engine-only verification of the paper preset,
    in this process (the design built cold)."""
    from synverify.registry import preset_design
    from synverify.search.budget import budget
    from synverify.verify import certify

    cpu_of = _cpu_per_check()
    start, cpu = time.perf_counter(), time.process_time()
    certificate = certify(preset_design("paper", proofs=False), ("hybrid", "smooth", "backstepping"),
                          budget(budget_name), 0, simulate=False)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    verdicts = {name: {c: (r.status.value, cpu_of.get((name, r.condition), math.nan))
                       for c, r in results.items()}
                for name, results in certificate.results.items()}
    return wall, cpu, verdicts, {name: _level_boxes(results) for name, results in certificate.results.items()}


def _cpu_per_check():
    """{(quadruple, condition): CPU seconds}, filled as verify_quadruple runs its checks (each
    check function in synverify.verify wrapped; the checks time themselves in wall seconds)."""
    import synverify.verify as verify

    out = {}

    def timed(check):
        def run(q, *args, **kwargs):
            cpu = time.process_time()
            result = check(q, *args, **kwargs)
            out[q.name, result.condition] = time.process_time() - cpu
            return result
        return run

    for name in ("check_c1", "check_c2", "check_c3", "check_critical_set", "check_c4", "check_a1",
                 "check_tangent"):
        setattr(verify, name, timed(getattr(verify, name)))
    return out


def _level_boxes(results):
    """Boxes the certified level's lower-bound paving evaluated (None without one)."""
    level = results.get("T") and results["T"].details.get("certified_level")
    parts = (level or {}).get("components") or []
    boxes = [p["arguments"]["paving"]["boxes_evaluated"] for p in parts if "arguments" in p]
    return sum(boxes) if boxes else None


if __name__ == "__main__":
    vec, loop, per_point = vdot_rates()
    print(f"V̇ evaluations/s, one core: vectorized {vec:,.0f}")
    print(f"  loop over points calling the compiled numpy function: {per_point:,.0f} ({vec / per_point:,.0f}×)")
    print(f"  loop over points with a scalar math-module lambdify:   {loop:,.0f} ({vec / loop:,.0f}×)")
    if "--skip-cli" not in sys.argv:
        times = cli_times(("quick", "standard", "thorough") if "--thorough" in sys.argv else ("quick", "standard"))
        for (name, jobs), seconds in times.items():
            if jobs == "auto":
                alone = times[name, "1"]
                print(f"synverify verify --preset paper --budget {name}: {seconds:.1f} s wall, median of 3 "
                      f"(target ≤ {TARGETS[name]:g} s: {seconds / TARGETS[name]:.2f}×); in one process "
                      f"(SYNVERIFY_JOBS=1) {alone:.1f} s ({alone / seconds:.2f}× that)")
    if "--skip-engine" not in sys.argv:
        wall, cpu, verdicts, boxes = engine_only()
        proved = sum(v == "proved" for checks in verdicts.values() for v, _ in checks.values())
        total = sum(len(checks) for checks in verdicts.values())
        print(f"engine only (--engine-only, standard, no simulation): {wall:.1f} s wall, {cpu:.1f} s CPU, "
              f"{proved} of {total} results proved (target ≤ 30 s; smooth and backstepping T are "
              "falsified, as they should be)")
        for name, checks in verdicts.items():
            level = "" if boxes[name] is None else f" (certified level: {boxes[name]:,} boxes)"
            print(f"  {name}: " + ", ".join(f"{c} {v} {s:.1f} s CPU" for c, (v, s) in checks.items()) + level)

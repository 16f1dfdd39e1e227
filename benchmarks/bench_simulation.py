"""Benchmark: the paper's Hybrid run (§IV-C, from (0, 12), 200 s) with ``solve_hybrid`` against a
plain ``solve_ivp`` loop written here (one terminal event μ − δ, jump, restart).

Both use the same compiled right-hand side, event function, method and tolerances; the targets
are: no slower, same jumps. Prints numbers, asserts nothing. Run: ``python benchmarks/bench_simulation.py``.
"""

import time

import numpy as np
from scipy.integrate import solve_ivp

from synverify.navigation.model import build_design
from synverify.navigation.params import preset
from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state
from synverify.simulation.hybrid import solve_hybrid

T, RTOL, ATOL, METHOD = 200.0, 1e-8, 1e-10, "DOP853"


def baseline(q, z0, dense_output):
    """Flow until μ − δ crosses 0 upward (or start in D), jump θ⁺ ∈ argmin V, repeat."""
    cq = q.compiled()
    system = hybrid_closed_loop(q)
    event = lambda t, z: system.jump_set(z)
    event.terminal, event.direction = True, 1.0
    t, z, jumps = 0.0, np.array(z0, float), []
    while t < T:
        if system.jump_set(z) >= 0:
            z = system.jump_map(z)
            jumps.append(t)
            continue
        sol = solve_ivp(lambda s, x: cq.F_point(x), (t, T), z, method=METHOD, rtol=RTOL, atol=ATOL,
                        events=event, dense_output=dense_output)
        t, z = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:
            z = system.jump_map(z)
            jumps.append(t)
    return z, jumps


def best_of(fn, repeats=3):
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


if __name__ == "__main__":
    design = build_design(preset("paper"))
    q = design.hybrid
    z0 = initial_state(q, (0.0, 12.0))
    system = hybrid_closed_loop(q)
    solve_hybrid(system, z0, 1.0, 10, rtol=RTOL, atol=ATOL, method=METHOD)  # warm the caches
    print(f"paper Hybrid run from (0, 12), T = {T:g} s, {METHOD}, rtol {RTOL:g}, atol {ATOL:g} (best of 3):")
    for dense in (True, False):
        ours, solution = best_of(lambda: solve_hybrid(system, z0, T, 1000, rtol=RTOL, atol=ATOL,
                                                      method=METHOD, dense_output=dense))
        base, (z_end, jumps) = best_of(lambda: baseline(q, z0, dense))
        print(f"  dense_output={dense}: solve_hybrid {ours:.3f} s (jumps at "
              f"{[float(t) for t in solution.arc.jump_times]}), plain loop {base:.3f} s (jumps at "
              f"{[float(t) for t in jumps]}), ratio {ours / base:.2f}, final states differ by "
              f"{np.linalg.norm(solution.final_state - z_end):.1e}")

"""Accuracy and speed of `solve_hybrid` against closed forms and a plain solve_ivp loop.

Run from the repository root: ``PYTHONPATH=. python benchmarks/bench_hybrid_solver.py``.
"""

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from synverify.simulation import HybridSystem, solve_hybrid

G = 9.81
JUMPS = 5000
T_LONG = 1e4
REPEATS = 3


def ball_jump_time_error(e=0.8, bounces=10):
    """Largest |t_k - closed form| over the first bounces of a ball dropped from height 1."""
    ball = HybridSystem(
        flow_map=lambda x: np.array([x[1], -G]),
        jump_map=lambda x: np.array([x[0], -e * x[1]]),
        flow_set=lambda x: x[0],
        jump_set=lambda x: min(-x[0], -x[1]),
    )
    sol = solve_hybrid(ball, [1.0, 0.0], T=100.0, J=bounces, rtol=1e-12, atol=1e-12)
    t1 = math.sqrt(2 / G)
    i = np.arange(bounces)
    exact = t1 + 2 * t1 * e * (1 - e**i) / (1 - e)
    return float(np.max(np.abs(sol.arc.jump_times - exact)))


def timed(function):
    """Result of ``function()`` and its best wall and CPU times over REPEATS runs.

    The CPU time (of this process) is the steadier figure on a shared machine."""
    wall, cpu = [], []
    for _ in range(REPEATS):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return result, min(wall), min(cpu)


def timer_with_solve_hybrid(dense_output):
    """x' = 1 on C = {x <= 1}, x+ = 0 on D = {x >= 1}, for JUMPS jumps; returns the jump times."""
    timer = HybridSystem(
        flow_map=lambda x: np.ones(1),
        jump_map=lambda x: np.zeros(1),
        flow_set=None,  # C = {x ≤ 1}, D's complement: one event per step, as in the plain loop
        jump_set=lambda x: x[0] - 1.0,
    )
    return solve_hybrid(timer, [0.0], T=T_LONG, J=JUMPS, dense_output=dense_output).arc.jump_times


def timer_with_plain_loop():
    """Baseline: one solve_ivp call per flow with an inline terminal event; returns the jump times."""

    def reaches_one(t, x):
        return x[0] - 1.0

    reaches_one.terminal = True
    reaches_one.direction = 1.0
    t, x, jump_times = 0.0, np.zeros(1), []
    while len(jump_times) < JUMPS:
        flow = solve_ivp(lambda t, x: np.ones(1), (t, T_LONG), x, events=reaches_one, rtol=1e-6, atol=1e-9)
        t, x = flow.t[-1], np.zeros(1)
        jump_times.append(t)
    return np.array(jump_times)


def main():
    print(f"bouncing ball, e = 0.8, rtol = atol = 1e-12: max jump-time error over 10 bounces = "
          f"{ball_jump_time_error():.3e}")
    print(f"timer x' = 1, x+ = 0 at x >= 1, J = {JUMPS} (rtol = 1e-6, atol = 1e-9), best of {REPEATS}:")
    exact = np.arange(1, JUMPS + 1)
    for label, run in [
        ("solve_hybrid, dense_output=True ", lambda: timer_with_solve_hybrid(True)),
        ("solve_hybrid, dense_output=False", lambda: timer_with_solve_hybrid(False)),
        ("plain solve_ivp loop (baseline) ", timer_with_plain_loop),
    ]:
        jump_times, seconds, cpu = timed(run)
        error = np.max(np.abs(jump_times - exact))
        print(f"  {label}: {seconds:6.3f} s ({cpu:6.3f} s CPU), {jump_times.size} jumps, "
              f"{1e6 * cpu / jump_times.size:6.1f} us/jump CPU, max jump-time error {error:.1e}")


if __name__ == "__main__":
    main()

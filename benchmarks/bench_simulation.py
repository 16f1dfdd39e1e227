"""Benchmark: the paper's Hybrid run (§IV-C) from (0, 12), three ways.

1. In one process: ``solve_hybrid`` against a plain ``solve_ivp`` loop written here (one terminal
   event μ − δ, jump, restart), both on the same compiled right-hand side, event function,
   method and tolerances (T = 200 s). Targets: no slower, same jumps.
2. Whole processes: ``synverify simulate --preset paper --controller hybrid --x0 0,12 --T 100``
   against ``benchmarks/plain_hybrid_run.py`` (V, F and μ written by hand, the same solver
   settings), CPU seconds (user + sys) and wall, median over fresh processes. Target: ≤ 1.2×.
   The command runs on the user's cache, warm after the warm-up (its frozen design restored
   without sympy); the same command with ``--no-cache`` is shown beside it (builds the design).
3. Where the command's CPU goes: imports (those the command makes), the design (restored or
   built), the run (one fresh process).

Bytecode is cached under a temporary PYTHONPYCACHEPREFIX (as an installed package has its .pyc
files), the first process of each kind is a warm-up. Prints numbers, asserts nothing. Run:
``python benchmarks/bench_simulation.py [REPEATS]``.
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state
from synverify.simulation.hybrid import solve_hybrid

T, RTOL, ATOL, METHOD = 200.0, 1e-8, 1e-10, "DOP853"
HERE = Path(__file__).resolve().parent
COMMANDS = {
    "synverify simulate": [sys.executable, "-c", "import sys; from synverify.cli import main; sys.exit(main())",
                           "simulate", "--preset", "paper", "--controller", "hybrid", "--x0", "0,12", "--T", "100"],
    "plain_hybrid_run.py": [sys.executable, str(HERE / "plain_hybrid_run.py"), "0", "12", "100"],
}
UNCACHED = COMMANDS["synverify simulate"] + ["--no-cache"]
STAGES = """
import sys, time
clock = time.process_time
marks = [("start", clock())]
import numpy, scipy.integrate
marks.append(("numpy, scipy.integrate", clock()))
from synverify import cli
from synverify.navigation import runs, scenarios
marks.append(("synverify's modules", clock()))
from synverify.registry import simulation_design
design = simulation_design("paper", controller="hybrid")
marks.append((f"the design ({type(design).__name__})", clock()))
runs.run_controller(design, "hybrid", (0.0, 12.0), 100.0)
marks.append(("the run", clock()))
print("; ".join(f"{b[0]} {b[1] - a[1]:.3f}" for a, b in zip(marks, marks[1:]))
      + f"; sympy imported: {'sympy' in sys.modules}")
"""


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
        start = time.process_time()
        out = fn()
        times.append(time.process_time() - start)
    return min(times), out


def in_process():
    design = build_design(preset("paper"))
    q = design.hybrid
    z0 = initial_state(q, (0.0, 12.0))
    system = hybrid_closed_loop(q)
    solve_hybrid(system, z0, 1.0, 10, rtol=RTOL, atol=ATOL, method=METHOD)  # warm the caches
    print(f"1. paper Hybrid run from (0, 12), T = {T:g} s, {METHOD}, rtol {RTOL:g}, atol {ATOL:g} "
          "(best of 3, CPU):")
    for dense in (True, False):
        ours, solution = best_of(lambda: solve_hybrid(system, z0, T, 1000, rtol=RTOL, atol=ATOL,
                                                      method=METHOD, dense_output=dense))
        base, (z_end, jumps) = best_of(lambda: baseline(q, z0, dense))
        print(f"  dense_output={dense}: solve_hybrid {ours:.3f} s (jumps at "
              f"{[float(t) for t in solution.arc.jump_times]}), plain loop {base:.3f} s (jumps at "
              f"{[float(t) for t in jumps]}), ratio {ours / base:.2f}, final states differ by "
              f"{np.linalg.norm(solution.final_state - z_end):.1e}")


def process_times(command, env):
    """Wall and CPU (user + sys) seconds of one fresh process running ``command``."""
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, env=env)
    _, status, usage = os.wait4(child.pid, 0)
    if status:
        raise RuntimeError(f"{command} failed with status {status}")
    return time.perf_counter() - start, usage.ru_utime + usage.ru_stime


def whole_processes(repeats, env):
    print(f"2. whole processes, median of {repeats} (after a warm-up), CPU (user + sys) and wall:")
    for command in COMMANDS.values():
        process_times(command, env)
    seconds = {name: [] for name in COMMANDS}
    for _ in range(repeats):  # interleaved: the machine's load touches both alike
        for name, command in COMMANDS.items():
            seconds[name].append(process_times(command, env))
    cpu = {name: statistics.median(c for _, c in runs) for name, runs in seconds.items()}
    for name, runs in seconds.items():
        print(f"  {name}: {cpu[name]:.3f} s CPU, {statistics.median(w for w, _ in runs):.3f} s wall "
              f"(CPU per run: {', '.join(f'{c:.2f}' for _, c in runs)})")
    ours, plain = cpu.values()
    print(f"  ratio (CPU): {ours / plain:.2f}")
    uncached = statistics.median(process_times(UNCACHED, env)[1] for _ in range(max(1, repeats // 2)))
    print(f"  synverify simulate --no-cache: {uncached:.3f} s CPU (median of {max(1, repeats // 2)}), "
          f"ratio {uncached / plain:.2f}")


def stages(env):
    out = subprocess.run([sys.executable, "-c", STAGES], env=env, capture_output=True, text=True, check=True)
    print(f"3. synverify simulate's CPU seconds by stage (one fresh process): {out.stdout.strip()}")


if __name__ == "__main__":
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    with tempfile.TemporaryDirectory() as pycache:
        env = {**os.environ, "PYTHONPYCACHEPREFIX": pycache}
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        in_process()
        whole_processes(repeats, env)
        stages(env)

"""Benchmark: what four speed tricks of docs/performance.md save, in CPU seconds (numbers printed,
nothing asserted; the machine is shared, so CPU time, medians of fresh processes).

1. The exit (``cli.run``): CPU of the interpreter's teardown after ``verify --preset paper --budget
   quick``, the command's process total minus its CPU when ``main`` returned, with ``gc.freeze()``
   before ``sys.exit`` (what ``run`` does) and without.
2. Sobol' points without scipy.stats: CPU of importing scipy.stats (what a warm cache spares) and of
   a warm ``sobol_box`` (3 dimensions, 128 points), in fresh processes that have scipy.integrate.
3. DOP853 steps evaluated together (``FlowSegment.state_at``): CPU of the dense states of one
   paper-preset arc (8 points per step) by ``dense_values`` and by the OdeSolution itself.
4. DOP853 stepped by ``dop853.Dop853`` (``solve_hybrid``'s own) against scipy's ``DOP853`` class (a
   subclass, which ``_integrate`` leaves to scipy): CPU of the paper's smooth closed loop from
   (0, 12), T = 100 s (1,800 steps), runs alternating, median and best of 15 each; the same steps.

Run: ``python benchmarks/bench_tricks.py [REPEATS]`` (the user's cache, warmed by a first run).
"""

import os
import statistics
import subprocess
import sys

REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 3
MARK = "import sys, time\n{setup}\nsys.stderr.write('\\nMARK %r\\n' % time.process_time())\n{exit}"
VERIFY = ("from synverify.cli import main\n"
          "code = main(['verify', '--preset', 'paper', '--budget', 'quick'])")
EXITS = {"gc.freeze(), sys.exit (run)": "import gc; gc.freeze(); sys.exit(code)",
         "sys.exit alone": "sys.exit(code)"}
SOBOL = ("import sys, time\nimport scipy.integrate, scipy.optimize\n"
         "t = time.process_time()\n{body}\n"
         "sys.stderr.write('\\nMARK %r\\n' % (time.process_time() - t))\nsys.exit(0)")
SOBOLS = {"import scipy.stats": "from scipy.stats import qmc",
          "warm sobol_box(3 dims, 128 points)": ("from synverify.search.sampling import sobol_box\n"
                                                 "sobol_box([0, -1, 2], [1, 1, 5], 100, 4)")}
DENSE = """
import time
import numpy as np
from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.simulation import arcs
from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state
from synverify.simulation.hybrid import solve_hybrid
q = build_design(preset("paper")).smooth
arc = solve_hybrid(hybrid_closed_loop(q), initial_state(q, (0.0, 12.0)), T=100.0, J=100,
                   rtol=1e-8, atol=1e-10, method="DOP853").arc
for name, values in (("dense_values", arcs.dense_values), ("OdeSolution called", lambda s, t: None)):
    arcs.dense_values = values
    cpu = []
    for _ in range(5):
        start = time.process_time()
        for segment in arc.segments:
            if segment.t.size > 1:
                segment.state_at(np.linspace(segment.t[0], segment.t[-1], 8 * segment.t.size))
        cpu.append(time.process_time() - start)
    steps = sum(s.t.size - 1 for s in arc.segments)
    print(f"  {name}: {min(cpu):.3f} s CPU ({steps} steps, 8 points each)")
"""

STEPPER = """
import statistics, time
import numpy as np
from scipy.integrate import DOP853
from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state
from synverify.simulation.hybrid import solve_hybrid

class ScipysDOP853(DOP853):  # not DOP853 itself: _integrate steps it by scipy's class
    pass

q = build_design(preset("paper")).smooth
system, z0 = hybrid_closed_loop(q), initial_state(q, (0.0, 12.0))
methods = {"Dop853 (ours)": "DOP853", "scipy's DOP853": ScipysDOP853}
cpu, runs = {name: [] for name in methods}, {}
for name, method in list(methods.items()) * 16:
    start = time.process_time()
    runs[name] = solve_hybrid(system, z0, 100.0, 100, rtol=1e-8, atol=1e-10, method=method)
    cpu[name].append(time.process_time() - start)
for name, times in cpu.items():
    times = times[1:]  # the first of each warms up
    sol = runs[name]
    print(f"  {name}: median {statistics.median(times):.3f} s, best {min(times):.3f} s CPU "
          f"({sol.arc.t.size - 2} steps, nfev {sol.nfev})")
ours, scipys = runs.values()
print(f"  the same samples: {np.array_equal(ours.arc.t, scipys.arc.t) and np.array_equal(ours.arc.x, scipys.arc.x)}")
"""


def process(code):
    """(CPU seconds of the whole process, the value it marked on stderr)."""
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True)
    err = child.stderr.read()
    _, _, usage = os.wait4(child.pid, 0)
    mark = [line for line in err.splitlines() if line.startswith("MARK")]
    return usage.ru_utime + usage.ru_stime, float(mark[-1].split()[1]) if mark else float("nan")


if __name__ == "__main__":
    process(MARK.format(setup=VERIFY, exit="sys.exit(code)"))  # warm the cache
    print(f"1. teardown CPU after verify --preset paper --budget quick (median of {REPEATS}):")
    for name, exit_code in EXITS.items():
        runs = [process(MARK.format(setup=VERIFY, exit=exit_code)) for _ in range(REPEATS)]
        print(f"  {name}: {statistics.median(t - m for t, m in runs):.3f} s "
              f"(of {statistics.median(t for t, _ in runs):.2f} s)")
    print(f"2. Sobol' points, fresh processes (median of {REPEATS}):")
    for name, body in SOBOLS.items():
        print(f"  {name}: {statistics.median(process(SOBOL.format(body=body))[1] for _ in range(REPEATS)):.3f} s CPU")
    print("3. dense states of the paper's smooth closed loop from (0, 12), T = 100 s (best of 5):")
    subprocess.run([sys.executable, "-c", DENSE], check=True)
    print("4. DOP853 flows of solve_hybrid, the paper's smooth closed loop from (0, 12), T = 100 s:")
    subprocess.run([sys.executable, "-c", STEPPER], check=True)

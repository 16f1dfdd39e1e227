"""Benchmark: the interval engine's setup for one design, with the persistent cache off and warm
(numbers printed, nothing asserted).

The setup is what a process does before its first box: Ψ's recombined rows and their Jacobian,
the factored forms' certified tables (``critical_forms``), and the exterior's region-wide
Piecewise decisions and tables (``exterior_zero_free`` stopped after 300 boxes). Each part runs
in a fresh process, once with ``SYNVERIFY_NO_CACHE=1`` and then twice on the cache (the first of
them fills it). CPU seconds by ``time.process_time``.

Run: ``python benchmarks/bench_engine_setup.py [paper|two-obstacles ...]``.
"""

import os
import subprocess
import sys

CHILD = r"""
import sys, time
from synverify.registry import preset_design
from synverify.proof.krawczyk import psi_quadruple
from synverify.proof.paving import PavingBudget
from synverify.proof.recombine import critical_forms, exterior_zero_free

q = psi_quadruple(preset_design(sys.argv[1], proofs=False).quadruple("hybrid"))
start = time.process_time()
critical_forms(q)
middle = time.process_time()
exterior_zero_free(q, PavingBudget(max_boxes=300, seconds=None))
print(f"{middle - start:.2f} {time.process_time() - middle:.2f}")
"""


def run(preset, cache):
    env = {**os.environ, "SYNVERIFY_NO_CACHE": "0" if cache else "1"}
    out = subprocess.run([sys.executable, "-c", CHILD, preset], env=env, capture_output=True, text=True,
                         check=True)
    return [float(v) for v in out.stdout.split()]


def main():
    for preset in sys.argv[1:] or ["paper", "two-obstacles"]:
        off = run(preset, False)
        run(preset, True)   # fills the cache
        warm = run(preset, True)
        print(f"{preset}: critical forms {off[0]:.2f} s without the cache, {warm[0]:.2f} s warm; "
              f"exterior setup (300 boxes) {off[1]:.2f} s without, {warm[1]:.2f} s warm")


if __name__ == "__main__":
    main()

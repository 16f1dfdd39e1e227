"""CPU seconds of Ψ's Krawczyk paving in crival (the verification's) at the standard budget, per
design: best of ``--repeat`` after a warm-up run in the same process (forms compiled, caches warm).
Numbers printed, nothing asserted; docs/performance.md quotes them.

    python benchmarks/bench_krawczyk.py [--repeat 3] [paper circle two-obstacles torus-uncoupled torus-6d]

``torus-uncoupled`` is torus-6d without its coupling (c = 0): the same six coordinates, a
paving the recombination of the coupled one does not change.
"""

import argparse
import time

from synverify import torus
from synverify.checks.critical import _zeros_in_box
from synverify.registry import preset_design
from synverify.search.budget import budget


def quadruple(name):
    if name == "torus-uncoupled":
        return torus.build({"torus": {"angles": 3, "gamma": 0.2, "delta": 0.3}})
    return preset_design(name).hybrid


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("designs", nargs="*", default=["paper", "circle", "two-obstacles", "torus-uncoupled",
                                                       "torus-6d"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    standard = budget("standard")
    for name in args.designs:
        q = quadruple(name)
        _zeros_in_box(q, standard)
        best = float("inf")
        for _ in range(args.repeat):
            start = time.process_time()
            zeros = _zeros_in_box(q, standard)
            best = min(best, time.process_time() - start)
        print(f"{name:16s} {zeros.boxes:8d} boxes {len(zeros.enclosures):4d} zeros  {best:6.2f} s CPU", flush=True)


if __name__ == "__main__":
    main()

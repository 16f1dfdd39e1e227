"""Benchmark: where Ψ's compactified exterior spends its boxes, region by region (numbers printed,
nothing asserted).

For a preset's hybrid quadruple, ``exterior_zero_free`` (F ≠ 0 outside the search box, the part
of Ψ beyond Krawczyk's box) runs with a box budget only; each region's solver is wrapped to count
the boxes it used and its CPU seconds. Printed: the status, the total boxes and CPU seconds, and
the regions that used the most, with the share of the total. On the paper and two-obstacles
presets the regions where only θ leaves the box take most of it: there sin θ and cos θ of
θ = 1/t are independent symbols in [−1, 1] on every box reaching t = 0.

``--batch N``: the boxes arb judges per call (``exterior.NARROW_BATCH``; 1 is box by box, as
before it): the same boxes, the same regions, other seconds.

Run: ``python benchmarks/bench_exterior_regions.py [paper|two-obstacles] [--top 10] [--batch 64]``.
"""

import argparse
import collections
import time

from synverify.proof import exterior
from synverify.proof.paving import PavingBudget
from synverify.proof.recombine import exterior_zero_free
from synverify.registry import preset_design


def counted(used):
    """``exterior._each_region`` with every region's solver counting into ``used``."""
    each_region = exterior._each_region

    def wrapped(all_regions, budget, result, prepare):
        def prepare_counted(region):
            solve = prepare(region)
            if isinstance(solve, str):
                return solve

            def solve_counted(max_boxes, deadline):
                start = time.process_time()
                complete, boxes, witness = solve(max_boxes, deadline)
                entry = used[region]
                entry[0] += boxes
                entry[1] += time.process_time() - start
                return complete, boxes, witness
            return solve_counted
        return each_region(all_regions, budget, result, prepare_counted)
    return wrapped


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("preset", nargs="?", default="paper", choices=("paper", "two-obstacles"))
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("--batch", type=int, default=exterior.NARROW_BATCH)
    args = parser.parse_args()
    exterior.NARROW_BATCH = args.batch
    q = preset_design(args.preset, proofs=False).quadruple("hybrid")
    used = collections.defaultdict(lambda: [0, 0.0])
    exterior._each_region = counted(used)
    start = time.process_time()
    result = exterior_zero_free(q, PavingBudget(max_boxes=200_000, seconds=None))
    total = time.process_time() - start
    print(f"{args.preset}: exterior {result.status}, {result.boxes:,} boxes, {total:.1f} s CPU, "
          f"{result.regions} regions, {args.batch} boxes per call")
    names = [str(c) for c in q.coordinates]
    for region, (boxes, seconds) in sorted(used.items(), key=lambda kv: -kv[1][0])[:args.top]:
        print(f"  {region.describe(names):50s} {boxes:8,} boxes ({boxes / max(result.boxes, 1):6.1%})"
              f"  {seconds:6.2f} s CPU")


if __name__ == "__main__":
    main()

"""Benchmark of "structure before arithmetic" in Ψ's zero search (numbers printed, nothing asserted).

For the README's own example (ẋ = u with a second valley, extracted from README.md), the designs of
tests/zoo.py and the shipped presets (built without their analytic arguments, as ``--engine-only``),
the Krawczyk branch and bound over the search box (``checks.critical._zeros_in_box``) is run with

- ``before``:    the critical system regrouped as before, split at the midpoint;
- ``split``:     split off centre only (:data:`synverify.proof.krawczyk.SPLIT`);
- ``recombine``: the rows recombined and each written the narrowest measured way
                 (:func:`synverify.proof.recombine.recombine`) only;
- ``both``:      what the engine does.

and prints boxes, zeros enclosed, undecided boxes and volume, why it stopped, and CPU seconds
(``time.process_time``: steadier than wall time on a shared machine; compilation included). The
search stops at the budget's boxes only (its safety time cap lifted), so the counts do not
depend on the machine's load.

Run: ``python benchmarks/bench_structure.py [--budget quick|standard] [design ...]``.
"""

import argparse
import math
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from synverify.checks import critical  # noqa: E402
from synverify.proof import krawczyk, recombine as recombination  # noqa: E402
from synverify.proof.paving import PavingBudget  # noqa: E402
from synverify.proof.recombine import Recombination, recombine  # noqa: E402
from synverify.registry import load_design, preset_design  # noqa: E402
from synverify.search.budget import budget  # noqa: E402


def readme_example():
    """The README's "Verify your own design" files, written to a temporary directory."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    folder = Path(tempfile.mkdtemp())
    for name in ("my_design.py", "my_design.toml"):
        block = re.search(rf"<!-- file: {re.escape(name)} -->\n```\w+\n(.*?)```", text, re.S).group(1)
        (folder / name).write_text(block, encoding="utf-8")
    return load_design(folder / "my_design.toml", proofs=False).quadruple("hybrid")


def designs():
    import zoo

    yield "readme", readme_example
    for name, make in zoo.DESIGNS.items():
        yield f"zoo:{name}", lambda make=make: make().quadruple
    for preset in ("paper", "fig2", "circle", "two-obstacles"):
        yield preset, lambda preset=preset: preset_design(preset, proofs=False).quadruple("hybrid")


def identity(forms, variables, lo, hi, evaluator=None):
    """The system as before: the regrouped rows and Jacobian, M = I."""
    import sympy as sp

    from synverify.proof.factored import regroup

    rows = list(forms[0])
    jacobian = [regroup(e, variables) for e in sp.Matrix(rows).jacobian(sp.Matrix(variables))]
    return Recombination(rows, jacobian, sp.eye(len(rows)))


VARIANTS = {"before": (0.5, identity), "split": (krawczyk.SPLIT, identity),
            "recombine": (0.5, recombine), "both": (krawczyk.SPLIT, recombine)}


def boxes_only(effort, fraction=1.0, boxes=None):
    return PavingBudget(max_boxes=effort.proof_boxes if boxes is None else boxes, seconds=math.inf)


def run(make, variant, effort):
    split, combine = VARIANTS[variant]
    krawczyk.SPLIT, recombination.recombine, critical.engine_budget = split, combine, boxes_only
    q = make()
    start = time.process_time()
    zeros = critical._zeros_in_box(q, effort)
    seconds = time.process_time() - start
    s = zeros.summary()
    return (f"{variant:9} boxes {s['boxes_evaluated']:7d}  zeros {s['zeros_enclosed']:2d}  undecided "
            f"{s['boxes_undecided']:4d} (volume {s['undecided_volume']:.3g})  {s.get('stopped', 'complete'):20}"
            f"  CPU {seconds:6.2f} s")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--budget", default="quick")
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()
    effort = budget(args.budget)
    original = krawczyk.SPLIT, recombination.recombine, critical.engine_budget
    for name, make in designs():
        if args.names and name not in args.names:
            continue
        print(f"{name} ({args.budget})")
        for variant in VARIANTS:
            print("  " + run(make, variant, effort), flush=True)
        krawczyk.SPLIT, recombination.recombine, critical.engine_budget = original


if __name__ == "__main__":
    main()

"""Benchmark: ``synverify recheck``'s verification of C2's stored paving, leaf by leaf, in
mpmath.iv alone against arb first with mpmath.iv on the leaves arb does not prove (what
``recheck.common.leaf_evaluators`` gives after a crival paving). Numbers printed, nothing asserted.

Takes a certificate whose hybrid C2 was proved by the interval engine's paving (e.g. written by
``synverify verify --preset two-obstacles --budget standard --no-simulate --engine-only
--controller hybrid --json two.json``). Printed per route: CPU seconds (``time.process_time``)
and the step's text (how many leaves each arithmetic proved).

Run: ``python benchmarks/bench_recheck_leaves.py two.json``.
"""

import argparse
import copy
import json
import time

from synverify.certificate import Certificate, design_of
from synverify.errors import ParameterError
from synverify.recheck import ClaimRecheck, Session
from synverify.recheck.definition import positivity


def run(data, verified_in):
    """The C2 leaves' step of the recheck, as if the paving had been decided in ``verified_in``."""
    data = copy.deepcopy(data)
    c2 = data["quadruples"]["hybrid"]["conditions"]["C2"]
    c2["interval_engine"]["box"]["evaluator"] = verified_in
    c2["interval_engine"]["outside_box"] = None   # the leaves only: the exterior is not re-run
    certificate = Certificate.from_json(data)
    q = design_of(data, "").quadruple("hybrid")
    claim = ClaimRecheck("hybrid", "C2")
    start = time.process_time()
    try:
        positivity(Session(certificate), q, "hybrid", "C2", certificate.results["hybrid"]["C2"], claim)
    except ParameterError:   # the exterior's record, removed: it comes after the leaves' step
        pass
    seconds = time.process_time() - start
    leaves = next((s for s in claim.steps if "leaves of the stored paving" in s.text), None)
    return seconds, leaves


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("certificate")
    args = parser.parse_args()
    with open(args.certificate, encoding="utf-8") as handle:
        data = json.load(handle)
    for route, verified_in in (("mpmath.iv alone", "arb (python-flint)"),
                               ("arb, then mpmath.iv", "crival 0.2.1 (ival)")):
        seconds, step = run(data, verified_in)
        print(f"{route:<22} {seconds:7.2f} s CPU  {step.text[:160] if step else 'no leaves step'}")


if __name__ == "__main__":
    main()

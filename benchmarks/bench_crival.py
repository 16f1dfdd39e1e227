"""Benchmark: the interval engine box by box (arb) against many boxes per call (crival), on the
arguments that moved to crival: Ψ's Krawczyk branch and bound over its box, C2's paving of the
search box for V > 0, and the exterior regions arb cannot carry (mpmath.iv before, crival with
unbounded division now). Numbers printed (boxes, CPU seconds by ``time.process_time``), nothing
asserted; each measurement after one warm-up run in the same process (compiled forms cached).

Run: ``python benchmarks/bench_crival.py [paper two-obstacles tiny-dip]`` (the tiny dip is
tests/broken_suite.py's q_tiny_dip_gradient, a Gaussian bump: its exterior needs infinite ends).
"""

import pathlib
import sys
import time

import numpy as np

from synverify.model.domain import box_scale, domain_axes
from synverify.proof.batch import CRIVAL, CRIVAL_UNBOUNDED
from synverify.proof.engine import interval_forms
from synverify.proof.factored import factored_V
from synverify.proof.forms import ARB, MPMATH_IV
from synverify.proof.krawczyk import enclose_critical_zeros, psi_quadruple
from synverify.proof.minimum import local_minimum_box, near_desired_of
from synverify.proof.paving import PavingBudget, pave
from synverify.proof.recombine import critical_forms, exterior_zero_free


def quadruple(name):
    if name == "tiny-dip":
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))
        from broken_suite import by_name

        return by_name("q_tiny_dip_gradient").build()
    from synverify.registry import preset_design

    return preset_design(name).quadruple("hybrid")


def timed(run):
    run()
    start = time.process_time()
    out = run()
    return out, time.process_time() - start


def psi(q, ev):
    p = psi_quadruple(q)
    iq, system = interval_forms(p, ev), critical_forms(p, ev)
    found = enclose_critical_zeros(p, system, where=iq.where, budget=PavingBudget(max_boxes=200_000), evaluator=ev,
                                   domain_axes=domain_axes(p, system[2]), smooth=iq.critical_guard)
    return f"{found.boxes} boxes, {len(found.enclosures)} zeros, complete {found.complete}"


def c2(q, ev):
    """C2's paving as positive_in_box runs it: V > 0 off the local boxes around 𝒜."""
    iq, cq = interval_forms(q, ev), q.compiled()
    local = [box for box in (local_minimum_box(q, a, box_scale(q)) for a in cq.desired) if box is not None]
    covered = lambda lo, hi: any(np.all(lo >= a) and np.all(hi <= b) for a, b in local)
    near = near_desired_of(q)
    paving = pave(iq.V, *q.search_box, where=iq.where, margin=cq.V, in_region=lambda Z: cq.in_domain(Z) & ~near(Z),
                  strict=True, covered=covered, domain_axes=domain_axes(q), budget=PavingBudget(max_boxes=200_000),
                  tighter=factored_V(q, ev), evaluator=ev)
    return f"{paving.boxes} boxes, {paving.status}"


def exterior(q, twin):
    """Ψ's exterior with the regions arb cannot carry in ``twin`` (swapped in for the run)."""
    from synverify.proof import exterior as module

    saved = module._unbounded_twin
    module._unbounded_twin = lambda ev: twin if ev is ARB else ev
    try:
        out = exterior_zero_free(psi_quadruple(q), PavingBudget(max_boxes=5_000))
    finally:
        module._unbounded_twin = saved
    return f"{out.boxes} boxes, {out.proved_regions}/{out.regions} regions, fallback {out.fallback}"


def main():
    for name in sys.argv[1:] or ["paper", "two-obstacles", "tiny-dip"]:
        q = quadruple(name)
        print(f"== {name}")
        if name != "tiny-dip":
            for label, part in (("Ψ in-box", psi), ("C2 paving", c2)):
                for ev in (ARB, CRIVAL):
                    out, seconds = timed(lambda: part(q, ev))
                    print(f"  {label:10} {ev.name.split()[0]:7} {seconds:7.2f} s  {out}")
        for twin in (MPMATH_IV, CRIVAL_UNBOUNDED):
            out, seconds = timed(lambda: exterior(q, twin))
            print(f"  {'exterior':10} {twin.name.split()[0]:7} {seconds:7.2f} s  {out}  (arb's twin)")


if __name__ == "__main__":
    main()

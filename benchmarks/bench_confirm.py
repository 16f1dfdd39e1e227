"""Benchmark: the confirming simulations of a paper-preset certificate, run again from its arcs' starts.

Builds the paper design, runs `confirm` for every controller from the starts its arcs
record (same labels, horizon of its budget) and prints the CPU seconds per controller, the
flow-map evaluations, and the largest relative difference of every arc's end state and jump
times from the certificate's (0 up to rounding: the certificate must not move). Run:
``python benchmarks/bench_confirm.py CERTIFICATE.json`` (e.g. from
``synverify verify --preset paper --budget quick --json X.json``; default: the paper's quick
certificate recorded in tests/data).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.search.budget import budget as named_budget
from synverify.simulation.confirm import confirm

RECORDED = Path(__file__).parent.parent / "tests" / "data" / "paper_quick_certificate.json"


def relative_difference(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return np.inf
    return float(np.max(np.abs(a - b) / (1e-9 + np.abs(a)), initial=0.0))


def rerun(design, name, recorded, horizon):
    """CPU seconds of `confirm` from the recorded arcs' starts, and the worst relative change."""
    q = design.quadruple(name)
    starts = {a["label"]: np.asarray(a["z0"], float) for a in recorded["arcs"]}
    start = time.process_time()
    confirmation = confirm(q, starts, horizon)
    cpu = time.process_time() - start
    worst = 0.0
    for old, new in zip(recorded["arcs"], confirmation.arcs):
        worst = max(worst, relative_difference(old["final_state"], new.final_state),
                    relative_difference(old["jump_times"], new.jump_times))
    return cpu, worst, confirmation


if __name__ == "__main__":
    data = json.loads(Path(sys.argv[1] if len(sys.argv) > 1 else RECORDED).read_text())
    design = build_design(preset("paper"))
    horizon = named_budget(data["budget"]).horizon
    for name in data["confirmations"]:  # compile and warm
        q = design.quadruple(name)
        confirm(q, {"warm": np.asarray(data["confirmations"][name]["arcs"][0]["z0"], float)}, 0.1)
    total = 0.0
    print(f"confirmations of the {data['budget']} certificate, horizon {horizon:g} s:")
    for name, recorded in data["confirmations"].items():
        cpu, worst, confirmation = rerun(design, name, recorded, horizon)
        total += cpu
        print(f"  {name}: {len(confirmation.arcs)} arcs, {cpu:.3f} s CPU, "
              f"{sum(a.jumps for a in confirmation.arcs)} jumps, worst relative change {worst:.1e}")
    print(f"  total {total:.3f} s CPU")

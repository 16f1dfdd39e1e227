"""Benchmark: 1,000 arcs of the paper's hybrid closed loop (T = 100 s, DOP853, rtol 1e-8) with
``simulate_batch``, against ``solve_hybrid`` arc by arc (``simulate``: solve_ivp per arc).

The starts are the thorough budget's confirmation starts (hand-picked, then sampled next to p*,
on ∂𝒳, in D and ordinary). solve_hybrid runs on a sample of them (every 50th) and is scaled to
1,000; the jump times of that sample are compared, and again on a design whose arcs jump while
flowing (ϖ's sign flipped). Wall and CPU seconds (the machine is shared: read both). Prints
numbers, asserts nothing. Run: ``python benchmarks/bench_batch.py``.
"""

import time

import numpy as np

from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.simulation.batch import simulate_batch
from synverify.simulation.closed_loop import simulate

ARCS, T, EVERY = 1000, 100.0, 50


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, out


def agreement(q, Z0, batch, rows, T):
    """solve_hybrid from ``Z0[rows]`` against the batch's arcs ``rows``: time, worst |Δ jump
    time|, worst |Δ final state|, arcs whose jump counts differ, jumps compared."""
    worst_t = worst_x = 0.0
    differ = compared = 0
    wall, cpu = time.perf_counter(), time.process_time()
    references = [simulate(q, Z0[k], T) for k in rows]
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    for k, reference in zip(rows, references):
        ours = batch.jump_times(k)
        if ours.size != reference.arc.jump_count:
            differ += 1
            continue
        compared += ours.size
        worst_t = max(worst_t, float(np.max(np.abs(ours - reference.arc.jump_times), initial=0.0)))
        worst_x = max(worst_x, float(np.max(np.abs(batch.final_states[k] - reference.final_state))))
    return wall, cpu, worst_t, worst_x, differ, compared


if __name__ == "__main__":
    design = build_design(preset("paper"))
    q = design.hybrid
    Z0 = np.array(list(design.confirmation_starts(q, ARCS, None).values()))
    simulate_batch(q, Z0[:2], 1.0)  # compile and warm
    wall, cpu, batch = timed(lambda: simulate_batch(q, Z0, T))
    print(f"paper Hybrid closed loop, {len(Z0)} confirmation starts, T = {T:g} s, DOP853, rtol 1e-8, atol 1e-10:")
    print(f"  simulate_batch: {wall:.2f} s wall, {cpu:.2f} s CPU ({batch!r})")
    sample = np.arange(0, len(Z0), EVERY)
    s_wall, s_cpu, worst_t, worst_x, differ, compared = agreement(q, Z0, batch, sample, T)
    scale = len(Z0) / len(sample)
    print(f"  solve_hybrid per arc ({len(sample)} arcs, every {EVERY}th): {s_wall / len(sample):.3f} s wall, "
          f"{s_cpu / len(sample):.3f} s CPU per arc; ×{len(Z0)}: {s_wall * scale:.0f} s wall, "
          f"{s_cpu * scale:.0f} s CPU; ratio (batch / per-arc) {wall / (s_wall * scale):.3f} wall, "
          f"{cpu / (s_cpu * scale):.3f} CPU")
    print(f"  agreement on the sample: worst |Δ jump time| {worst_t:.1e} s over {compared} jumps, "
          f"worst |Δ final state| {worst_x:.1e}, {differ} arcs with another jump count")
    flipped = q.with_changes(varpi=-q.varpi)
    Zf = Z0[sample]
    f_wall, f_cpu, flips = timed(lambda: simulate_batch(flipped, Zf, 10.0))
    everything = np.arange(len(Zf))
    in_flow = int(np.count_nonzero(flips.t[flips.pre_jump] > 0))
    _, _, worst_t, worst_x, differ, compared = agreement(flipped, Zf, flips, everything, 10.0)
    print(f"ϖ's sign flipped (jumps while flowing), {len(Zf)} arcs, T = 10 s: simulate_batch {f_wall:.2f} s wall "
          f"({in_flow} jumps located between steps); worst |Δ jump time| {worst_t:.1e} s over {compared} jumps, "
          f"worst |Δ final state| {worst_x:.1e}, {differ} arcs with another jump count")

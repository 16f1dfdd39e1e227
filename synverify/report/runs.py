"""The runs a report draws: every controller of the design from the reference starts.

The reference starts are the nominal quadruple's named confirmation starts in the certificate
(not the ``sampled_…`` ones a thorough budget adds by the thousand; without confirmations, the
design's :meth:`~synverify.design.Design.confirmation_starts`), at most :data:`MAX_STARTS`.
Every controller the design defines runs from each of them — a construction from its lift
(η₀ = σ(x₀, θ₀), u₀ = κ̄; its own certificate arc's z₀ where it has one) — and a construction's
own named starts follow (e.g. the smooth quadruple's start just inside its certified level).

The runs are solved for the figures by LSODA (:data:`FIGURE_SOLVER`: it switches to BDF
where the construction's η filter, k_η = 100 in the paper, makes the flow stiff; DOP853
takes ~1,000 stability-bound steps there). A run whose termination, jumps or end state differ
from the certificate's arc of the same start (or that does not end at T or J) is solved again
as the confirmation solved it (`simulate`'s defaults: DOP853, rtol 1e-8), so the figures never
show another outcome than the certificate's.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["Run", "FIGURE_SOLVER", "MAX_STARTS", "reference_starts", "simulate_runs"]

FIGURE_SOLVER = {"method": "LSODA", "rtol": 1e-5, "atol": 1e-6}
"""The figures' solver. On the paper preset its paths lie within 3·10⁻⁴ m of a DOP853 solution
at rtol 1e-9 (samples every ≤ 0.02 m of path), the jumps and end states agree, and all ten runs
take ~0.25 s (DOP853 at rtol 1e-6: ~4 s, and 0.3 m chords between its samples)."""
MAX_STARTS = 9
"""At most this many starts are drawn (one panel each)."""
JUMPS = 10_000
"""The jump limit of a run (the confirmations')."""


class Run(NamedTuple):
    """One controller's closed loop from one start (the ``(label, controller, solution)`` run
    of :mod:`synverify.report.figures`)."""

    label: str
    controller: str
    solution: object


def _named(confirmation) -> list:
    arcs = (confirmation or {}).get("arcs") or []
    return [a for a in arcs if not str(a["label"]).startswith("sampled_")] or arcs


def reference_starts(design, data) -> dict:
    """{label: {controller: z₀}} in drawing order: the nominal quadruple's starts with every
    controller's (lifted) state, then each verified construction's own named starts."""
    from ..search.budget import budget as named_budget
    from ..simulation.closed_loop import initial_state

    confirmations = data.get("confirmations", {})
    hybrid = design.hybrid
    named = _named(confirmations.get("hybrid"))
    if named:
        base = {a["label"]: np.asarray(a["z0"], float) for a in named}
    else:
        names = [str(c) for c in hybrid.coordinates]
        undesired = np.array([[p["point"][n] for n in names] for p in
                              data["quadruples"]["hybrid"]["critical_set"].get("critical_points", [])
                              if not p["desired"]]).reshape(-1, len(names))
        count = min(named_budget(data["budget"]).arcs, MAX_STARTS)
        base = design.confirmation_starts(hybrid, count, undesired, data["seed"])
    starts = {}
    for label, z0 in list(base.items())[:MAX_STARTS]:
        starts[label] = {name: z0 if name == "hybrid" else
                         initial_state(design.quadruple(name), z0[:hybrid.n], z0[hybrid.n:])
                         for name in design.controllers}
    for name in design.controllers[1:]:
        for arc in _named(confirmations.get(name)):
            if arc["label"] in starts:
                starts[arc["label"]][name] = np.asarray(arc["z0"], float)
            elif len(starts) < MAX_STARTS:
                starts[arc["label"]] = {name: np.asarray(arc["z0"], float)}
    return starts


def _agrees(solution, arc) -> bool:
    """The run ends as the certificate's ``arc`` did (cause, jumps, end state to 10⁻³), or,
    without one, at T or J."""
    if arc is None:
        return solution.termination_cause.success
    final = np.asarray(arc["final_state"], float)
    return (solution.termination_cause.name == arc["cause"] and solution.arc.jump_count == arc["jumps"]
            and bool(np.all(np.abs(solution.final_state - final) <= 1e-3 * (1 + np.abs(final)))))


def simulate_runs(design, data, starts, progress=None) -> list:
    """A :class:`Run` per start and controller of ``starts`` (see :func:`reference_starts`),
    over the certificate budget's horizon."""
    from ..search.budget import budget as named_budget
    from ..simulation.closed_loop import simulate

    horizon = named_budget(data["budget"]).horizon
    arcs = {(a["label"], name): a for name, confirmation in data.get("confirmations", {}).items()
            for a in _named(confirmation)}
    runs = []
    for label, by_controller in starts.items():
        if progress is not None:
            progress(f"report: simulating from {label}")
        for name, z0 in by_controller.items():
            q = design.quadruple(name)
            solution = simulate(q, z0, horizon, JUMPS, **FIGURE_SOLVER)
            if not _agrees(solution, arcs.get((label, name))):
                solution = simulate(q, z0, horizon, JUMPS)
            runs.append(Run(label, name, solution))
    return runs

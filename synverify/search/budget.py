"""Search effort: how many samples, optimizer starts and hypothesis examples a check may spend."""

from __future__ import annotations

import dataclasses

from ..errors import ParameterError

__all__ = ["Budget", "BUDGETS", "budget"]


@dataclasses.dataclass(frozen=True)
class Budget:
    """Effort per check. ``samples`` quasi-random points in the search box, ``radial`` far
    points beyond it, ``starts`` local optimizations, ``examples`` hypothesis examples;
    ``arcs`` simulations of ``horizon`` seconds confirm the verdicts; the interval engine
    may evaluate ``proof_boxes`` boxes per argument of a condition it is asked to prove.

    ``proof_safety_seconds`` is no budget: it bounds the wall-clock time of a condition's engine
    arguments (each its share) against a runaway, at 10 ms per box of ``proof_boxes`` — 20× the
    slowest rate measured (0.5 ms a box, two obstacles' Ψ at load 6). A run it stops says
    ``wall-clock safety stop`` and proves nothing more; None: no such stop."""

    name: str
    samples: int
    radial: int
    starts: int
    examples: int
    arcs: int
    horizon: float
    proof_boxes: int = 0
    proof_safety_seconds: float | None = None


BUDGETS = {
    "quick": Budget("quick", samples=2 ** 13, radial=2 ** 10, starts=6, examples=40, arcs=3,
                    horizon=100.0, proof_boxes=10_000, proof_safety_seconds=100.0),
    "standard": Budget("standard", samples=2 ** 16, radial=2 ** 13, starts=16, examples=200,
                       arcs=8, horizon=200.0, proof_boxes=200_000, proof_safety_seconds=2_000.0),
    "thorough": Budget("thorough", samples=2 ** 19, radial=2 ** 16, starts=48, examples=1000,
                       arcs=1000, horizon=300.0, proof_boxes=2_000_000,
                       proof_safety_seconds=20_000.0),
}


def budget(name: str) -> Budget:
    """The named budget.

    Raises
    ------
    ParameterError
        (a ``ValueError``) naming ``budget`` and the choices, for any other name.
    """
    if isinstance(name, str) and name in BUDGETS:
        return BUDGETS[name]
    raise ParameterError("budget", f"unknown budget; choose one of {', '.join(BUDGETS)}", name)

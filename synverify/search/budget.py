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
    may evaluate ``proof_boxes`` boxes in ``proof_seconds`` per condition it is asked to prove."""

    name: str
    samples: int
    radial: int
    starts: int
    examples: int
    arcs: int
    horizon: float
    proof_boxes: int = 0
    proof_seconds: float = 0.0


BUDGETS = {
    "quick": Budget("quick", samples=2 ** 13, radial=2 ** 10, starts=6, examples=40, arcs=3,
                    horizon=100.0, proof_boxes=10_000, proof_seconds=1.0),
    "standard": Budget("standard", samples=2 ** 16, radial=2 ** 13, starts=16, examples=200,
                       arcs=8, horizon=200.0, proof_boxes=200_000, proof_seconds=20.0),
    "thorough": Budget("thorough", samples=2 ** 19, radial=2 ** 16, starts=48, examples=1000,
                       arcs=1000, horizon=300.0, proof_boxes=2_000_000, proof_seconds=300.0),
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

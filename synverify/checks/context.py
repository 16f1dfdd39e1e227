"""What one quadruple's checks learn and hand on, typed (instead of a dict of string keys).

Each check declares what it requires by the function it calls: C4 and A1 call
:func:`~synverify.checks.critical.critical_set`, which runs Ψ when it has not run yet, and a
construction's checks read its base's verdicts and context.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Context", "CriticalSet"]


@dataclasses.dataclass
class CriticalSet:
    """Ψ_V as the search (and an argument, if any) found it."""

    undesired: np.ndarray     # (K, n + r) undesired critical points
    status: object            # the Ψ verdict
    proof: object             # the accepted analytic argument, or None
    effort: dict              # what the search covered
    zeros: object = None      # the interval engine's ZeroSearch over the search box, if it ran
    boxes: list = dataclasses.field(default_factory=list)
    """One entry per undesired point: its unique-zero box (lo, hi), or None where none is proved."""


@dataclasses.dataclass
class Context:
    """The running state of one quadruple's verification.

    ``certificate``: C3's dissipation certificate is valid with Q ≺ 0 (so 𝓔 = {w = 0});
    ``critical``: Ψ's outcome; ``base_results`` and ``base``: the base quadruple's verdicts
    and context, for the lifted arguments of a construction (Prop. 1/2).
    """

    certificate: bool = False
    critical: CriticalSet | None = None
    base_results: dict | None = None
    base: "Context | None" = None

"""Check results: a verdict from a closed vocabulary, and how it was reached."""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np

__all__ = ["Verdict", "CheckResult", "jsonable", "CONDITIONS", "ARGUMENT_KINDS", "SEARCH", "exit_code",
           "statuses_exit_code"]

CONDITIONS = ("C1", "C2", "C3", "C4", "A1", "T")
"""The conditions whose verdicts decide a theorem (Ψ describes, S informs: neither counts)."""


SEARCH = "search"
ARGUMENT_KINDS = {
    "analytic": "analytic argument",  # the design's own (``Quadruple.proofs``)
    "lifted": "Prop. 1/2's argument, lifted from the base's proved verdicts",
    "dissipation": "dissipation certificate (sympy)",  # C3: V̇ ≡ wᵀQw, Q ⪯ 0
    "sos": "SOS certificate (cvxpy/Clarabel, validated in exact rationals)",
    "paving": "interval engine (arb, mpmath.iv)",  # a sign on a region, box by box
    "exterior": "compactified exterior (mpmath.iv)",  # C1: tᵏV ≥ α > 0 outside the search box
    "krawczyk": "Krawczyk interval branch and bound (crival, arb) and the compactified exterior",  # Ψ
    "critical-set": "interval arithmetic (arb) at the proved critical set",  # C4, A1
    "symbolic": "symbolic identity (sympy)",
    "separable": "V's parts in disjoint coordinates, each proved on its own",  # C1, C2
    "sufficient": "closed forms compared in arb (python-flint)",  # an instance's own bounds
    SEARCH: "search only: no sound argument decided",
}
"""What decided a verdict (``CheckResult.argument_kind``; the certificate's ``argument_kind``):
the kind of sound argument (the kernel's :class:`~synverify.checks.kernel.Argument`), or
``"search"``. ``synverify recheck`` chooses how to re-check a claim by it."""


class Verdict(str, enum.Enum):
    """The verdict vocabulary of docs/verdicts.md; "passed" is never "proved"."""

    PROVED = "proved"            # a sound argument covers the whole claimed region
    PASSED = "passed"            # no counterexample after the stated search effort
    FALSIFIED = "falsified"      # a re-evaluated witness violates the condition
    INCONCLUSIVE = "inconclusive"  # the search could not decide


def jsonable(value):
    """Plain JSON types: numpy → lists/floats, NaN/inf → None, arb → [lower, upper]."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, enum.Enum):
        return value.value
    if hasattr(value, "lower") and hasattr(value, "upper") and hasattr(value, "mid"):
        return [float(value.lower()), float(value.upper())]
    return value


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """One condition's verdict with its evidence.

    Attributes
    ----------
    condition : str
        ``C1 C2 C3 Ψ C4 A1 T S``.
    status : Verdict
    margin : float or None
        How far the condition holds (> 0) or fails (< 0), in the condition's own units.
    witness : dict or None
        The point attaining the worst margin, by coordinate name.
    method : str
        How the verdict was reached (backends and arguments).
    message : str
        One sentence for a person.
    effort : dict
        Samples, optimizer starts, hypothesis examples, region covered.
    seconds : float
    details : dict
        Condition-specific numbers (gap, critical points, c_κ, …).
    argument_kind : str
        What decided the verdict, a key of :data:`ARGUMENT_KINDS`; a *proved* verdict needs a
        sound one, and only :mod:`synverify.checks.kernel` makes them.
    """

    condition: str
    status: Verdict
    margin: float | None
    witness: dict | None
    method: str
    message: str
    effort: dict = dataclasses.field(default_factory=dict)
    seconds: float = 0.0
    details: dict = dataclasses.field(default_factory=dict)
    argument_kind: str = SEARCH

    def __post_init__(self):
        if self.argument_kind not in ARGUMENT_KINDS:
            raise ValueError(f"{self.condition}: unknown argument kind {self.argument_kind!r}")
        if self.status == Verdict.PROVED and self.argument_kind == SEARCH:
            raise ValueError(f"{self.condition}: a search proves nothing; a proved verdict comes from a "
                             "sound argument through synverify.checks.kernel")

    @property
    def ok(self) -> bool:
        return self.status in (Verdict.PROVED, Verdict.PASSED)

    def to_json(self) -> dict:
        return jsonable({"status": self.status, "margin": self.margin, "witness": self.witness,
                         "method": self.method, "argument_kind": self.argument_kind, "message": self.message,
                         "effort": self.effort,
                         "seconds": round(self.seconds, 4), **self.details})

    def __repr__(self):
        margin = "—" if self.margin is None else f"{self.margin:.6g}"
        return (f"{self.condition}: {self.status.value} (margin {margin}) — {self.message}\n"
                f"  method: {self.method}")


def statuses_exit_code(statuses) -> int:
    """The exit code of these verdicts: 1 any falsified, else 3 any inconclusive, else 0."""
    if Verdict.FALSIFIED in statuses:
        return 1
    return 3 if Verdict.INCONCLUSIVE in statuses else 0


def exit_code(results_by_quadruple, confirmations=None) -> int:
    """0 all passed/proved, 1 any falsified (by a check or by a simulation), 3 none falsified
    but some inconclusive: over :data:`CONDITIONS` of each quadruple's results and the
    confirmations' statuses."""
    statuses = [r[c].status for r in results_by_quadruple.values() for c in CONDITIONS if c in r]
    return statuses_exit_code(statuses + [c.status for c in (confirmations or {}).values()])

"""The verification driver: every check of DESIGN.md on one quadruple, in dependency order."""

from __future__ import annotations

import dataclasses
import time

from . import __version__
from .checks.critical import check_a1, check_c4, check_critical_set
from .checks.definition import check_c1, check_c2, check_c3
from .checks.result import CheckResult, Verdict, jsonable
from .checks.tangent import check_tangent

__all__ = ["CONDITIONS", "verify_quadruple", "Certificate", "exit_code"]

CONDITIONS = ("C1", "C2", "C3", "C4", "A1", "T")


def verify_quadruple(q, budget, seed, *, a1=None, smoothing=None, progress=None):
    """Run C3, C1, C2, Ψ, C4, A1, T on ``q``; returns {condition: CheckResult} including "Ψ".

    ``a1`` reuses an Assumption-1 result (computed on the nominal quadruple); otherwise it is
    computed here with ``smoothing = (γ_s, δ_s)`` setting its margin.
    """
    context: dict = {}
    steps = [("C3", check_c3), ("C1", check_c1), ("C2", check_c2), ("Ψ", check_critical_set),
             ("C4", check_c4), ("A1", None), ("T", check_tangent)]
    results = {}
    for condition, check in steps:
        if progress is not None:
            progress(f"{q.name} {condition}")
        if condition == "A1":
            results["A1"] = a1 if a1 is not None else check_a1(q, budget, seed, context, smoothing)
        else:
            results[condition] = check(q, budget, seed, context)
    return results


def exit_code(results_by_quadruple, confirmations=None) -> int:
    """0 all passed/proved, 1 any falsified (by a check or by a simulation), 3 none falsified
    but some inconclusive."""
    statuses = [r[c].status for r in results_by_quadruple.values() for c in CONDITIONS]
    statuses += [c.status for c in (confirmations or {}).values()]
    if Verdict.FALSIFIED in statuses:
        return 1
    if Verdict.INCONCLUSIVE in statuses:
        return 3
    return 0


@dataclasses.dataclass
class Certificate:
    """Everything a verification established, ready for JSON and the report."""

    parameters: dict
    seed: int
    budget: str
    results: dict            # quadruple name → {condition: CheckResult}
    sufficient: CheckResult | None
    summary: list
    paper_notes: list
    timings: dict
    confirmations: dict = dataclasses.field(default_factory=dict)  # name → Confirmation

    @property
    def exit_code(self) -> int:
        return exit_code(self.results, self.confirmations)

    def to_json(self) -> dict:
        quadruples = {}
        for name, results in self.results.items():
            quadruples[name] = {"conditions": {c: results[c].to_json() for c in CONDITIONS},
                                "critical_set": results["Ψ"].to_json()}
        return jsonable({
            "synverify_version": __version__, "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "seed": self.seed, "budget": self.budget, "parameters": self.parameters,
            "quadruples": quadruples,
            "sufficient_conditions": None if self.sufficient is None else self.sufficient.to_json(),
            "confirmations": {name: c.to_json() for name, c in self.confirmations.items()},
            "summary": self.summary, "paper_notes": self.paper_notes, "timings": self.timings,
            "exit_code": self.exit_code})

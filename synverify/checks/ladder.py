"""The verdict ladder, written once: how a search and an argument become one verdict.

1. A sound argument that holds gives *proved*, unless a confirmed witness contradicts it
   (then *inconclusive*: the two disagree, and saying which is right needs a person).
2. A witness (from an argument that fails, or the worst point of the search) *falsifies*
   only if an independent re-evaluation confirms it; an unconfirmed one is *inconclusive*.
3. A margin that is NaN or infinite at a point of 𝒳 is no evidence: *inconclusive*.
4. Otherwise the search *passed* — if its region covers the whole claim; if it does not,
   the verdict is *inconclusive* and says what was left unsearched.
"""

from __future__ import annotations

import dataclasses
import math

from .common import named
from .result import CheckResult, Verdict

__all__ = ["Argument", "decide"]


@dataclasses.dataclass(frozen=True)
class Argument:
    """A sound argument's outcome: holds (True), fails (False, with a witness), or None
    (it does not apply); ``text`` says what it is."""

    holds: bool | None
    text: str
    witness: object = None
    values: dict = dataclasses.field(default_factory=dict)


def decide(condition, q, search, *, confirm, tol, method, holds_message, argument=None,
           argument_method="analytic argument", details=None, seconds=0.0):
    """One :class:`CheckResult` from a search (a :class:`~synverify.search.worst.WorstCase`)
    and optionally an argument.

    ``confirm(point) -> float`` re-evaluates the margin at a point independently of the
    search's evaluator (NaN when it cannot); a value < −tol confirms a violation.
    ``holds_message`` is the sentence for a pass.
    """
    details = dict(details or {})
    effort = {**search.effort, "region": search.region}
    if search.uncovered:
        effort["not_covered"] = search.uncovered
    def result(status, message, point, how, value=search.value):
        shown = None if value is None or not math.isfinite(value) else value + 0.0  # −0 → 0
        return CheckResult(condition, status, shown, named(q, point), how, message, effort, seconds,
                           details)

    violated = search.point is not None and search.value < -tol
    confirmed = None
    if violated:
        confirmed = confirm(search.point)
        details["confirmed_margin"] = confirmed
    if argument is not None and argument.holds:
        if violated and confirmed is not None and confirmed < -tol:
            return result(Verdict.INCONCLUSIVE, f"{argument.text} — but a re-evaluated witness violates "
                          f"the condition (margin {confirmed:.6g}): the argument and the search disagree",
                          search.point, f"{argument_method}; cross-check: {method}")
        return result(Verdict.PROVED, argument.text, search.point, f"{argument_method}; cross-check: {method}")
    if argument is not None and argument.holds is False and argument.witness is not None:
        value = confirm(argument.witness)
        details["confirmed_margin"] = value
        if value < -tol:
            return result(Verdict.FALSIFIED, argument.text, argument.witness,
                          f"{argument_method}; witness re-evaluated independently", value)
        return result(Verdict.INCONCLUSIVE, f"{argument.text} — but its witness is not confirmed by an "
                      f"independent evaluation (margin {value:.6g})", argument.witness, argument_method, value)
    if search.point is None and search.non_finite is None:
        return result(Verdict.INCONCLUSIVE, "no finite sample in the region: nothing could be checked",
                      None, method)
    if violated:
        if confirmed < -tol:
            return result(Verdict.FALSIFIED, f"violated at a point of 𝒳: margin {search.value:.6g} "
                          f"(independent re-evaluation: {confirmed:.6g})", search.point, method)
        return result(Verdict.INCONCLUSIVE, f"margin {search.value:.6g} at a point of 𝒳, but "
                      f"{confirmed:.6g} by an independent re-evaluation: rounding decides, not the search",
                      search.point, method)
    if search.non_finite is not None:
        count = search.effort.get("non_finite_in_domain", 1)
        return result(Verdict.INCONCLUSIVE, f"the margin is not finite at {count} point(s) of 𝒳, e.g. "
                      f"{named(q, search.non_finite)}: the condition is undefined there",
                      search.non_finite, method)
    if argument is not None and argument.holds is False:
        details["argument"] = argument.text
    if search.uncovered:
        return result(Verdict.INCONCLUSIVE, f"{holds_message} on {search.region}, but the claim reaches "
                      f"further: {search.uncovered}", search.point, method)
    return result(Verdict.PASSED, f"{holds_message} on {search.region}", search.point, method)

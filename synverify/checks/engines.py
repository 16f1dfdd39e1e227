"""The sound engines of C1, C2 and C3, declared as backends (as cvxpy declares its solvers).

Each :class:`Engine` names the conditions it can decide, says whether it applies to a quadruple
at a budget, and runs to an :class:`~synverify.checks.kernel.Argument` (or None: it did not
decide), recording its attempt in the check's ``details``. A check hands its condition to
:func:`run_engines` with the argument it already has (the design's own, or a construction's
lifted one); the engines of :data:`ENGINES` for that condition then run in the table's order
until one decides (its argument holds, or fails with a witness). The argument's ``method`` is
what ran. Adding an engine touches no check: append a row.

Ψ's Krawczyk search and T's pavings of ∂𝒳 are the searches of their checks
(:mod:`~synverify.checks.critical`, :mod:`~synverify.checks.tangent`), not rows here.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from ..model.identity import check_identity
from ..model.quadruple import discover_dissipation
from ..model.separable import separable_parts
from ..proof.forms import NotCompilable
from ..proof.sos import METHOD as SOS_METHOD, sos_nonincreasing, sos_positive_definite
from ..search.sampling import domain_points
from .common import identity_points
from .kernel import Argument, proved
from .paving import far_refutation, growth_of_V, not_applicable, pave_condition, prove_positive

__all__ = ["Engine", "ENGINES", "run_engines", "verify_dissipation"]


@dataclasses.dataclass(frozen=True)
class Engine:
    """A sound engine: its name, the conditions it decides, ``run(q, budget, details) ->
    Argument | None``, ``applies(q, budget)``, and the key of ``details`` its record goes under
    (where "not applicable" is recorded when its expressions have no interval form)."""

    name: str
    conditions: tuple
    run: Callable
    applies: Callable = lambda q, budget: budget.proof_boxes > 0  # an interval or SOS budget
    record: str = "interval_engine"


def _decisive(argument) -> bool:
    return argument is not None and (argument.holds or argument.witness is not None)


def run_engines(condition, q, budget, details, argument=None):
    """The argument that decides ``condition``: ``argument`` when it already does, else the
    first decisive one of the engines for it; when none decides, the last argument found (a
    failing one's text is recorded by the ladder) or ``argument``."""
    for engine in ENGINES:
        if _decisive(argument):
            break
        if condition not in engine.conditions or not engine.applies(q, budget):
            continue
        try:
            found = engine.run(q, budget, details)
        except NotCompilable as error:  # no interval form of the condition: the engine does not apply
            details.setdefault(engine.record, not_applicable(error))
            found = None
        argument = found or argument
    return argument


# -- C3 --------------------------------------------------------------------------------------

def verify_dissipation(q, diss=None):
    """Is the certificate V̇ ≡ wᵀQw, Q ⪯ 0 valid? Returns (valid, negative definite, message)."""
    diss = q.dissipation if diss is None else diss
    if diss is None:
        return False, False, "no dissipation certificate"
    if diss.Q.free_symbols & set(q.coordinates):
        return False, False, "Q depends on the state; only constant Q is accepted"
    identity = check_identity(q, "V̇ ≡ wᵀQw", q.V_dot, (diss.w.T * diss.Q * diss.w)[0, 0],
                              identity_points)
    if not identity.holds:
        where = "" if identity.witness is None else f" at {identity.witness}"
        return False, False, f"certificate not usable: {identity.message}{where}"
    Q = np.array(diss.Q.subs(q.parameters), dtype=float)
    eig = np.linalg.eigvalsh((Q + Q.T) / 2)
    if eig.max() > 0:
        return False, False, f"Q has a positive eigenvalue {eig.max():.3g}"
    return True, bool(eig.max() < 0), f"V̇ ≡ wᵀQw verified symbolically, eig(Q) ≤ {eig.max():.3g}"


def _dissipation(q, budget, details):
    """C3 by the design's dissipation certificate, or one found for a gradient-like closed loop
    (``values["definite"]``: Q ≺ 0, so 𝓔 = {w = 0} for Ψ); ``details["certificate"]`` says which."""
    valid, definite, message = verify_dissipation(q)
    if q.dissipation is None:  # a gradient-like closed loop certifies itself
        found = discover_dissipation(q, domain_points)
        if found is not None:
            valid, definite, message = verify_dissipation(q, found)
            message = "found automatically (F = M∇V fitted, rounded, then checked): " + message
    details["certificate"] = message
    return Argument(True, message, "dissipation", values={"definite": definite}) if valid else None


def _sos(prove, words=None):
    """An engine's run: a polynomial design's SOS certificate (:mod:`synverify.proof.sos`,
    validated in exact rationals, once per quadruple) as a holding Argument, or None;
    ``details["sos"]`` records the attempt, unless SOS does not apply (not polynomial, a
    manifold, too large a basis). ``words`` rewords the certificate's message for another
    condition it proves."""
    def run(q, budget, details):
        key = ("sos", prove.__name__)
        if key not in q.cache:
            q.cache[key] = prove(q)
        result = q.cache[key]
        if result.status != "not applicable":
            details["sos"] = result.summary()
        if not result.proved:
            return None
        return Argument(True, result.message if words is None else words(result.message), "sos",
                        method=SOS_METHOD)
    return run


def _sublevel_sets(message):
    """C1 from C2's certificate: V ≥ ε·Π_a‖z − a‖² with ε > 0 on 𝒳 × ℝʳ, and the product grows
    without bound, so {V ≤ c} lies in the bounded {Π_a‖z − a‖² ≤ c/ε}; it is closed, V being a
    polynomial on the closed 𝒳 × ℝʳ: compact."""
    return (f"{message}; so every sublevel set {{V ≤ c}} lies in the bounded {{Π_a‖z − a‖² ≤ c/ε}} "
            "and is closed (V is a polynomial on the closed 𝒳 × ℝʳ): compact")


def _dissipation_refuted(q, budget, details):
    """−V̇ ≥ 0 paved over the search box, then far boxes searched for a refutation: only a
    refutation (a failing argument with a witness) counts; the paving's record goes to
    ``details["interval_engine"]``."""
    from ..proof.engine import interval_forms

    cq = q.compiled()
    refuted, paving = pave_condition(q, lambda ev: (interval_forms(q, ev).minus_V_dot, None), lambda Z: -cq.V_dot(Z),
                                     budget, strict=False, what="V̇ ≤ 0", fraction=0.75)
    if paving is not None:
        details["interval_engine"] = paving
    refuted = refuted or far_refutation(q, interval_forms(q).minus_V_dot, lambda Z: -cq.V_dot(Z), budget,
                                        strict=False, what="V̇ ≤ 0")
    if refuted is not None:  # only the paving ran, not the engine's other evaluator (mpmath.iv)
        refuted = dataclasses.replace(refuted, method="interval paving (crival, arb)")
    return refuted


# -- C2 ---------------------------------------------------------------------------------------

def _positive(q, budget, details):
    """V > 0 off 𝒜 by the interval engine (:func:`~synverify.checks.paving.prove_positive`)."""
    argument, details["interval_engine"] = prove_positive(q, budget)
    return argument


# -- C1 ---------------------------------------------------------------------------------------

def _growth(q, budget, details):
    """C1 by the compactified exterior: tᵏV ≥ α > 0 with k ≥ 1 on every region outside the
    search box means V ≥ α‖z − c‖_∞ᵏ there, so with V continuous on the closed 𝒳 every
    sublevel set is closed and bounded."""
    outside = growth_of_V(q, budget)
    details["interval_engine_outside_box"] = outside.summary()
    powers = list(outside.k.values())
    if outside.status == "proved" and powers and min(powers) >= 1 and outside.lower_bound > 0:
        return Argument(True, f"outside the search box tᵏV ≥ {outside.lower_bound:.4g} with k ≥ {min(powers)} "
                        f"on all {outside.regions} compactified regions (t = 1/‖z − c‖_∞ on each), so V "
                        "grows without bound and every sublevel set of the continuous V on the closed 𝒳 "
                        "is compact", "exterior", method=f"compactified exterior ({outside.evaluator})")
    return None


# -- C1 and C2 of a V in parts ---------------------------------------------------------------

def _part_verdicts(q, budget):
    """C2 and C1 of each part of a separable V (:mod:`synverify.model.separable`), argued by
    the engines on the part alone, each part with the whole budget: a list of (part, {condition:
    Argument or None, …}, {condition: details}), computed once per quadruple and budget; None
    when V does not split."""
    key = ("separable", budget.name)
    if key not in q.cache:
        parts = separable_parts(q)
        q.cache[key] = None if parts is None else [(part, {}, {}) for part in parts]
    return q.cache[key]


def _by_parts(condition):
    """An engine's run: ``condition`` (C1 or C2) from the parts' own: C2 needs every part's C2;
    C1 every part's C1 and C2 (Vᵢ ≥ 0 puts {V ≤ c} inside Π {Vᵢ ≤ c}). The parts' proved
    results go to ``details["separable"]`` for ``synverify recheck``."""
    needed = ("C2",) if condition == "C2" else ("C2", "C1")

    def run(q, budget, details):
        verdicts = _part_verdicts(q, budget)
        if verdicts is None:
            return None
        records = []
        for part, arguments, part_details in verdicts:
            record = {"coordinates": [str(c) for c in part.quadruple.coordinates], "conditions": {}}
            records.append(record)
            for c in needed:
                if c not in arguments:
                    part_details[c] = {}
                    arguments[c] = run_engines(c, part.quadruple, budget, part_details[c])
                argument = arguments[c]
                if argument is None or not argument.holds:
                    record["conditions"][c] = {"status": "not proved", **part_details[c]}
                    details["separable"] = {"parts": records}
                    return None
                record["conditions"][c] = proved(c, argument, details=part_details[c]).to_json()
        details["separable"] = {"parts": records}
        labels = " + ".join(f"V{k + 1}({part.label})" for k, (part, _, _) in enumerate(verdicts))
        how = "; ".join(f"V{k + 1}: " + ", ".join(f"{c} by {arguments[c].method}" for c in needed)
                        for k, (_, arguments, _) in enumerate(verdicts))
        claim = ("so V > 0 off 𝒜 = Π 𝒜ᵢ" if condition == "C2" else
                 "so {V ≤ c} ⊂ Π {Vᵢ ≤ c} (every Vⱼ ≥ 0) is closed in a product of compact sets: compact")
        return Argument(True, f"V = {labels} in disjoint coordinates, 𝒳 and 𝒜 the products of the parts' "
                        f"sets, and {' and '.join(needed)} proved for every part ({how}); {claim}",
                        "separable", method="V's parts in disjoint coordinates: " + how)
    return run


ENGINES = (
    Engine("dissipation certificate (sympy)", ("C3",), _dissipation, applies=lambda q, budget: True),
    Engine("SOS certificate of V − ε·Π‖z − a‖²", ("C2",), _sos(sos_positive_definite)),
    Engine("SOS certificate of V − ε·Π‖z − a‖² (V ≥ a coercive bound)", ("C1",),
           _sos(sos_positive_definite, _sublevel_sets)),
    Engine("SOS certificate of −V̇", ("C3",), _sos(sos_nonincreasing)),
    Engine("V's parts in disjoint coordinates", ("C2",), _by_parts("C2"), record="separable"),
    Engine("V's parts in disjoint coordinates", ("C1",), _by_parts("C1"), record="separable"),
    Engine("interval engine: local Hessian boxes, paving, compactified exterior", ("C2",), _positive),
    Engine("interval paving of −V̇ (refutation only)", ("C3",), _dissipation_refuted),
    Engine("compactified exterior of V", ("C1",), _growth, record="interval_engine_outside_box"),
)
"""In the order each condition tries them (the design's own or a lifted argument first)."""

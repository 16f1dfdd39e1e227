"""``synverify recheck CERT.json``: every *proved* claim of a certificate, checked again by a
route other than the one that proved it.

The design is rebuilt from the certificate's own parameters (:func:`~synverify.certificate.design_of`),
so an edited parameter changes what is recomputed, and the parameters' sha256 is compared with
the one the certificate recorded. Each claim is re-checked by one or more *steps*, and each
step says what kind of evidence it is:

``proof``
    proved again, by a second evaluator: Krawczyk and enclosures in ``mpmath.iv`` (the
    verification used python-flint's arb), a stored paving's leaves in arb where the
    verification decided them in crival, or exact rational arithmetic in sympy;
``spot check``
    enclosures on random small boxes that must agree (∇e·ẋ ≡ 0, an identity on a manifold
    𝒳 = {e = 0} only): evidence, not a proof;
``re-run, other evaluator``
    the verification's branch and bound (a paving, Krawczyk over the search box) run again
    with mpmath.iv as its evaluator;
``re-run, same evaluator``
    the design's own analytic argument, or the compactified exterior (mpmath.iv in the
    verification too), run again and its numbers compared with the stored ones: it catches
    edited numbers and changed parameters, but it is the same code, so it is not independent;
``consistency``
    stored numbers compared with recomputed floats (a label, a witness, a ratio);
``integrity``
    the parameters' sha256.

Which routine re-checks a claim is decided by the condition and the ``argument_kind`` its
verdict names (:data:`ROUTES`; a schema-/1 certificate's kind is inferred from its methods by
:func:`~synverify.certificate.legacy_argument_kind`): :mod:`.critical` (Ψ, C4, A1),
:mod:`.definition` (C1, C2, C3), :mod:`.tangent` (T), :mod:`.common` (the steps they share and
the design's own argument, re-run).
"""

from __future__ import annotations

import dataclasses
import time

from . import critical, definition, tangent
from .common import (BOOK, BOX_RADIUS, CONSISTENCY, EXACT, INTEGRITY, PROOF, RERUN, RERUN_OTHER, SHA,  # noqa: F401
                     SPOT, ClaimRecheck, Session, Step, error, identity_exact, rerun, table)

__all__ = ["SCHEMA", "Step", "ClaimRecheck", "Recheck", "Session", "ROUTES", "recheck_certificate",
           "recheck_claim", "BOX_RADIUS"]

SCHEMA = "synverify-recheck/1"
ORDER = ("C3", "C1", "C2", "Ψ", "C4", "A1", "T")


def by_parts(s, q, name, condition, result, claim):
    """C1 or C2 proved part by part (:mod:`synverify.model.separable`): the split rebuilt from
    the design and checked on its own terms — the parts' coordinates disjoint and the stored
    ones, every part's V in its own coordinates, every constraint of 𝒳 in one part, 𝒜 the
    product of its projections, V ≡ Σ Vᵢ exactly — then each part's stored C2 (and C1) re-checked
    by its own route, on the part's quadruple."""
    import itertools

    from ..certificate import result_from_json
    from ..model.separable import separable_parts

    key = f"quadruples.{name}.conditions.{condition}.separable.parts"
    stored = table(result.details.get("separable"), key[:-len(".parts")]).get("parts")
    parts = separable_parts(q)
    if parts is None or not isinstance(stored, list) or len(stored) != len(parts):
        claim.add(CONSISTENCY, BOOK, False, f"{key}: the rebuilt V does not split into the "
                  f"{len(stored) if isinstance(stored, list) else 'stored'} parts the certificate records")
        return
    labels = [[str(c) for c in part.quadruple.coordinates] for part in parts]
    names = [table(record, f"{key}[{k}]").get("coordinates") for k, record in enumerate(stored)]
    own = [set(part.quadruple.coordinates) for part in parts]
    problems = []
    if names != labels:
        problems.append(f"the stored parts' coordinates {names} are not the rebuilt {labels}")
    if sum(map(len, own)) != len(q.coordinates) or set().union(*own) != set(q.coordinates):
        problems.append("the parts' coordinates do not split the design's")
    for k, part in enumerate(parts):
        if not part.quadruple.V.free_symbols & set(q.coordinates) <= own[k]:
            problems.append(f"V{k + 1} depends on coordinates of another part")
    for h in q.domain:
        if not any(h.free_symbols & set(q.coordinates) <= o for o in own):
            problems.append(f"the constraint {h} ≥ 0 of 𝒳 spans several parts")
    combined = set()
    for pieces in itertools.product(*[part.quadruple.desired for part in parts]):
        point = dict(zip(itertools.chain(*[p.quadruple.coordinates for p in parts]), itertools.chain(*pieces)))
        combined.add(tuple(float(point[c]) for c in q.coordinates))
    if combined != {tuple(float(v) for v in a) for a in q.desired}:
        problems.append("𝒜 is not the product of its projections on the parts")
    claim.add(CONSISTENCY, EXACT, not problems, "the parts' coordinates split the design's, each Vᵢ, "
              "each constraint of 𝒳 within one part, 𝒜 the product of the parts' points"
              if not problems else "; ".join(problems))
    identity_exact(q, claim, "V ≡ Σ Vᵢ", [q.V], [sum(part.quadruple.V for part in parts)])
    needed = ("C2",) if condition == "C2" else ("C2", "C1")
    for k, (part, record) in enumerate(zip(parts, stored)):
        conditions = table(record.get("conditions"), f"{key}[{k}].conditions")
        for c in needed:
            entry = result_from_json(c, table(conditions.get(c), f"{key}[{k}].conditions.{c}"),
                                     f"{key}[{k}].conditions.{c}")
            routine = ROUTES.get((c, entry.argument_kind))
            if entry.status.value != "proved" or routine in (None, by_parts):
                claim.add(CONSISTENCY, BOOK, False, f"{key}[{k}].conditions.{c} is not a proved part "
                          "argument that recheck has a route for")
                continue
            claim.add(CONSISTENCY, BOOK, True, f"V{k + 1}({part.label}): its {c}, proved by the "
                      f"{entry.argument_kind!r} argument, re-checked on the part's own quadruple (the steps below)")
            routine(s, part.quadruple, f"{name}[{part.label}]", c, entry, claim)


ROUTES = {
    ("C1", "analytic"): rerun, ("C1", "lifted"): rerun, ("C1", "exterior"): definition.growth, ("C1", "sos"): definition.sos,
    ("C2", "analytic"): rerun, ("C2", "lifted"): rerun, ("C2", "sos"): definition.sos,
    ("C2", "paving"): definition.positivity, ("C1", "separable"): by_parts,
    ("C2", "separable"): by_parts,
    ("C3", "dissipation"): definition.c3, ("C3", "sos"): definition.sos, ("C3", "analytic"): rerun,
    ("C3", "lifted"): rerun,
    ("Ψ", "analytic"): critical.psi_analytic, ("Ψ", "lifted"): critical.psi_lifted,
    ("Ψ", "krawczyk"): critical.psi_by_engine,
    ("C4", "critical-set"): critical.c4, ("A1", "critical-set"): critical.a1,
    ("T", "analytic"): rerun, ("T", "lifted"): rerun, ("T", "paving"): tangent.by_paving,
    ("T", "symbolic"): tangent.without_boundary,
}
"""(condition, argument_kind) → the routine that re-checks a claim proved so:
``routine(session, q, name, condition, result, claim)``."""



@dataclasses.dataclass
class Recheck:
    """The outcome of ``synverify recheck``: one :class:`ClaimRecheck` per proved claim, the
    parameter hash first."""

    certificate: str
    design: dict
    budget: object
    seed: object
    claims: list
    seconds: float = 0.0
    not_proved: list = dataclasses.field(default_factory=list)  # "name condition: status", skipped

    @property
    def exit_code(self) -> int:
        return 0 if all(c.ok for c in self.claims) else 1

    def to_json(self) -> dict:
        from ..certificate import jsonable

        return jsonable({"schema": SCHEMA, "certificate": self.certificate, "design": self.design,
                         "verified_with": {"budget": self.budget, "seed": self.seed},
                         "claims": [c.to_json() for c in self.claims],
                         "not_rechecked_because_not_proved": self.not_proved,
                         "kinds": {PROOF: "proved again with a second evaluator (mpmath.iv) or in "
                                          "exact rationals",
                                   SPOT: "enclosures on random small boxes agree: evidence, not a proof",
                                   RERUN: "the design's own analytic argument, or the verification's "
                                          "own computation, run again with the evaluator it used: "
                                          "not independent",
                                   RERUN_OTHER: "the verification's branch and bound run again in an "
                                                "interval library it did not use (the step's evaluator)",
                                   CONSISTENCY: "stored numbers compared with recomputed floats",
                                   INTEGRITY: "sha256 of the canonical parameters"},
                         "exit_code": self.exit_code, "seconds": round(self.seconds, 3)})

    def render(self) -> str:
        width = max([len(c.label) for c in self.claims] + [5]) + 2
        lines = [f"recheck of {self.certificate} (design {_design_name(self.design)}; verified with "
                 f"budget {self.budget}, seed {self.seed})",
                 f"{'claim':<{width}}{'result':<12}re-checked by"]
        for claim in self.claims:
            lines.append(f"{claim.label:<{width}}{'ok' if claim.ok else 'FAILED':<12}"
                         + " + ".join(claim.kinds))
            for step in claim.steps:
                mark = "✓" if step.ok else "✗"
                lines.append(f"{'':<{width}}{mark} [{step.kind}; {step.evaluator}] {step.text}")
        lines.append("kinds: proof = proved again with a second evaluator (mpmath.iv, or arb where the "
                     "verification used crival) or exact rationals; re-run, other evaluator = the verification's "
                     "branch and bound run again in an interval library it did not use (each step names "
                     "it); spot check = random small boxes, evidence only; "
                     "re-run, same evaluator = an argument run again as it ran, not independent")
        failed = [c for c in self.claims if not c.ok]
        if failed:
            lines.append("failed:")
            lines.extend(f"{c.label}: {c.failure()}" for c in failed)
        proved = [c for c in self.claims if c.condition != "parameters"]
        independent = sum(1 for c in proved if {PROOF, RERUN_OTHER} & set(c.kinds))
        rerun_only = sum(1 for c in proved if set(c.kinds) <= {RERUN, CONSISTENCY})
        verdict = ("every proved claim re-checks" if not failed else
                   f"{len(failed)} of {len(self.claims)} re-check(s) FAILED")
        lines.append(f"result: {verdict} (exit {self.exit_code}); {len(proved)} proved claim(s): "
                     f"{independent} with an independent proof step, {rerun_only} only re-run with the "
                     f"evaluator that proved it (not independent)"
                     + (f"; {len(self.not_proved)} claim(s) not proved, so not re-checked"
                        if self.not_proved else "") + f"; {self.seconds:.1f} s")
        return "\n".join(lines)


def _design_name(design):
    if isinstance(design, dict):
        return str(design.get("name") or design.get("module") or design)
    return str(design)


def recheck_claim(s, q, name, condition, result) -> ClaimRecheck:
    """Re-check one proved claim (the CheckResult ``result`` of quadruple ``name``) by the
    routine :data:`ROUTES` gives its condition and argument kind; T claimed on the certified
    level's sublevel set (``--claim region``) is its own claim."""
    from ..proof.forms import NotCompilable

    claim = ClaimRecheck(name, condition)
    s.done[(name, condition)] = claim
    kind = result.argument_kind
    routine = ROUTES.get((condition, kind))
    if condition == "T" and result.details.get("claim") == "region":
        routine = tangent.region
    if routine is None:
        claim.add(RERUN, BOOK, False, f"not re-checked: synverify recheck has no route for {condition} "
                  f"proved by the {kind!r} argument")
        return claim
    if condition == "C1" and kind not in ("analytic", "lifted"):   # the engines' C1 takes {V ≤ c} closed
        from ..proof.factored import not_closed

        reason = not_closed(q)
        claim.add(CONSISTENCY, EXACT, reason is None, "the sublevel sets are closed: every constraint of 𝒳 "
                  "continuous on ℝⁿ and V without a jump (sympy, by structure)" if reason is None else reason)
    try:
        routine(s, q, name, condition, result, claim)
    except NotCompilable as exc:  # e.g. atan: arb encloses it, mpmath.iv does not
        claim.add(PROOF, "mpmath.iv", False, f"no second evaluator for it: {exc}")
    return claim


def _hash_row(certificate):
    from ..certificate import parameters_sha256

    claim = ClaimRecheck("", "parameters")
    recorded = certificate.recorded_sha256
    now = parameters_sha256(certificate.parameters)
    claim.details.update(recorded=recorded, recomputed=now)
    if recorded is None:
        claim.add(INTEGRITY, SHA, True, "the certificate records no parameters_sha256 (written by an "
                  f"older synverify): parameter edits cannot be told; recomputed {now[:16]}…")
    elif recorded == now:
        claim.add(INTEGRITY, SHA, True, f"sha256 of the canonical parameters {now[:16]}… matches the "
                  "certificate's")
    else:
        claim.add(INTEGRITY, SHA, False, "parameters changed after verification (the certificate "
                  f"records sha256 {str(recorded)[:16]}…, its parameters now hash to {now[:16]}…)")
    return claim


def recheck_certificate(data: dict, path: str = "") -> Recheck:
    """Re-check every proved claim of the certificate ``data`` (as :func:`load_certificate`
    returns it). Raises :class:`~synverify.errors.ParameterError` for a malformed certificate."""
    from ..certificate import Certificate, design_of
    from ..errors import ParameterError

    start = time.perf_counter()
    certificate = Certificate.from_json(data)
    claims = [_hash_row(certificate)]
    design = design_of(data, path)
    built = {}
    for name in certificate.results:
        try:
            built[name] = design.quadruple(name)
        except ParameterError:
            raise error(f"quadruples.{name}", "is not a quadruple of the design the certificate's "
                        f"parameters build ({', '.join(design.controllers)})", name) from None
    # bases first: a construction's re-checks read its base's
    depth = {name: 0 if q.base is None else 1 + (q.base.base is not None) for name, q in built.items()}
    session = Session(certificate)
    not_proved = []
    for name in sorted(built, key=lambda n: depth[n]):
        stored = certificate.results[name]
        for condition in list(ORDER) + [c for c in stored if c not in ORDER]:
            result = stored.get(condition)
            if result is None:
                continue
            if result.status.value != "proved":
                not_proved.append(f"{name} {condition}: {result.status.value}")
                continue
            if condition not in ORDER:
                claim = ClaimRecheck(name, condition)
                claim.add(RERUN, BOOK, False, f"not re-checked: synverify recheck has no route for {condition}")
                claims.append(claim)
                continue
            claims.append(recheck_claim(session, built[name], name, condition, result))
    order = {name: k for k, name in enumerate(certificate.results)}
    claims[1:] = sorted(claims[1:], key=lambda c: (order[c.quadruple], ORDER.index(c.condition)
                                                   if c.condition in ORDER else len(ORDER)))
    return Recheck(path, data.get("design"), data.get("budget"), data.get("seed"), claims,
                   time.perf_counter() - start, not_proved)

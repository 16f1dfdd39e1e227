"""Ψ, C4 and A1 re-checked at the stored critical set: the Krawczyk operator in mpmath.iv on
the box z ± 10⁻⁷(1 + |z|) around each stored undesired point must prove a unique zero of F
there (in 𝒳, off 𝒜); μ_{V,Θ} (C4) and c_κ = max_θ̄ ‖σ(x, θ) − σ(x, θ̄)‖²/2 (A1) are enclosed
in mpmath.iv on the tightened enclosure and compared with δ, the affordable bound and the
stored numbers; A1's κ ≡ ς + Υσ is re-derived exactly. That Ψ lists *every* critical point
rests on the argument that proved it: the design's analytic one re-run (same evaluator), the
base's Ψ lifted (Prop. 1/2), or Krawczyk over the search box and the exterior run again in
mpmath.iv. Along a periodic coordinate, points are compared modulo 2π."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .common import (BOOK, BOX_RADIUS, CONSISTENCY, EXACT, FLOAT, IV, PROOF, REL, RERUN, RERUN_OTHER, SAME,
                     RERUN_SLOWDOWN, bounds, error, exterior_evaluator, exterior_kind, identity_exact, iv, named, near,
                     nearest_copy, number, overlap, pair, point, quote, show, stored_against)


@dataclasses.dataclass
class Zero:
    """The Krawczyk outcome on the box around one stored critical point."""

    ok: bool
    text: str
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None


def zero(s, q, z):
    """:func:`krawczyk_zero` at z, once per quadruple and point."""
    key = (q.name, z.tobytes())
    if key not in s.zeros:
        s.zeros[key] = krawczyk_zero(q, z)
    return s.zeros[key]


def krawczyk_zero(q, z):
    """A unique zero of F proved in mpmath.iv in the box around z, in 𝒳 and off 𝒜. On a
    manifold 𝒳 = {e = 0} the system is the engine's G = (F + ∇eᵀλ, e) in (z, λ) with λ = 0 at
    the stored point (F is tangent, so G = 0 means F = 0 and λ = 0)."""
    from ..proof.engine import interval_forms
    from ..proof.krawczyk import _excludes_zero, krawczyk_step

    ev = iv()
    iq = interval_forms(q, ev)
    G, jac_G, variables = iq.critical_system
    d = len(z)
    z = np.concatenate([z, np.zeros(len(variables) - d)])
    radius = BOX_RADIUS * (1 + np.abs(z))
    lo, hi = z - radius, z + radius
    if _excludes_zero(G(ev.box(lo, hi)), ev):
        return Zero(False, "F has no zero in the box around the stored point (an enclosure "
                    "of F excludes 0)")
    if not iq.critical_guard(ev.box(lo, hi)):
        return Zero(False, "F may jump in the box around the stored point (a switching function "
                    "can vanish there): the mean value inclusion Krawczyk rests on fails")
    K = krawczyk_step(G, jac_G, lo, hi, ev)
    if K is None:
        return Zero(False, "the Krawczyk operator cannot be formed on the box around the stored "
                    "point (𝒟F singular or not finite there)")
    k_lo, k_hi = K
    if np.any(k_hi < lo) or np.any(k_lo > hi):
        return Zero(False, "K(X) ∩ X = ∅: F has no zero in the box around the stored point")
    if not (np.all(k_lo > lo) and np.all(k_hi < hi)):
        return Zero(False, "K(X) ⊄ int X: a unique zero of F in the box around the stored point "
                    "is not proved")
    for _ in range(8):  # X ← K(X) while it stays inside: the enclosure shrinks
        again = krawczyk_step(G, jac_G, k_lo, k_hi, ev)
        if again is None or not (np.all(again[0] >= k_lo) and np.all(again[1] <= k_hi)):
            break
        k_lo, k_hi = again
    k_lo, k_hi = k_lo[:d], k_hi[:d]
    box = ev.box(k_lo, k_hi)
    region = iq.where(box)
    if q.manifold and region == "partial":  # e = 0 at a zero of G: the inequalities decide
        region = "in" if all(ev.lower(v) >= 0 for v in iq.constraints(box)[: len(q.domain)]) else region
    if region != "in":
        return Zero(False, "the zero's enclosure is not certainly in 𝒳 "
                    f"({'outside' if region == 'out' else 'it meets ∂𝒳'})", k_lo, k_hi)
    for a in q.desired:
        a = nearest_copy(q, np.asarray(a, float), (k_lo + k_hi) / 2)
        if np.all(a >= k_lo) and np.all(a <= k_hi):
            return Zero(False, "the zero's enclosure contains a point of 𝒜: it is not undesired", k_lo, k_hi)
    return Zero(True, "unique zero of F proved", k_lo, k_hi)


def zeros_of(s, q, points, claim, what):
    """Krawczyk on every stored point; one proof step; the tightened boxes (None if any fails)."""
    boxes, failed = [], []
    for k, z, _ in points:
        found = zero(s, q, z)
        if found.ok:
            boxes.append((found.lo, found.hi))
        else:
            failed.append(f"{what}[{k}] at {named(q, z)}: {found.text}")
    if failed:
        claim.add(PROOF, IV, False, "Krawczyk: " + "; ".join(failed))
        return None
    widths = max((float(np.max(hi - lo)) for lo, hi in boxes), default=0.0)
    claim.add(PROOF, IV, True, f"Krawczyk: a unique zero of F in the box z ± {BOX_RADIUS:g}(1 + |z|) "
              f"around each of the {len(points)} undesired point(s), in 𝒳 and off 𝒜 "
              f"(enclosures of width ≤ {widths:.2g})")
    return boxes


def critical_points(q, psi, key):
    """(undesired, desired) stored points of a critical set (a Ψ CheckResult), each
    (index, z, :class:`~synverify.certificate.CriticalPoint`)."""
    from ..certificate import CriticalPoint

    points = psi.details.get("critical_points") or []
    if not isinstance(points, list):
        raise error(f"{key}.critical_points", "must be a list", points)
    undesired, desired = [], []
    for k, entry in enumerate(points):
        entry = CriticalPoint.from_json(entry, f"{key}.critical_points[{k}]")
        z = point(q, entry.point, f"{key}.critical_points[{k}].point")
        (desired if entry.desired else undesired).append((k, z, entry))
    return undesired, desired


def with_theta(q, box, theta):
    ev = iv()
    return box[: q.n] + [ev.number(float(t)) for t in theta]


def mu(q, lo, hi):
    """μ_{V,Θ} = V − min_θ̄ V(x, θ̄) enclosed in mpmath.iv on [lo, hi]."""
    from ..proof.engine import interval_forms

    ev = iv()
    V = interval_forms(q, ev).V
    box = ev.box(lo, hi)
    here = V(box)[0]
    others = [V(with_theta(q, box, theta))[0] for theta in q.Theta]
    return bounds(here - ev.functions["min"](*others))


# Ψ --------------------------------------------------------------------------------------------

def _stored_points(s, q, name, result, claim):
    """Every stored undesired point a zero (Krawczyk), its V and μ as stored, the desired ones
    in 𝒜: the steps every Ψ claim takes. (undesired, desired) as :func:`critical_points`."""
    from ..proof.engine import interval_forms

    key = f"quadruples.{name}.critical_set"
    undesired, desired = critical_points(q, result, key)
    if undesired:
        zeros_of(s, q, undesired, claim, "critical_points")
    disagree = []
    for k, z, entry in undesired:
        found = zero(s, q, z)
        if not found.ok:
            continue
        for what in ("V", "mu"):
            value = number(getattr(entry, what), f"{key}.critical_points[{k}].{what}", optional=True)
            if value is None:
                continue
            if what == "V":
                lo, hi = bounds(interval_forms(q, iv()).V(iv().box(found.lo, found.hi))[0])
            else:
                lo, hi = mu(q, found.lo, found.hi)
            if not near(value, lo, hi):
                disagree.append(f"critical_points[{k}].{what} = {value:.12g} ∉ {show(lo, hi)}")
    if undesired:
        claim.add(PROOF, IV, not disagree, "stored V and μ of the undesired points agree with their "
                  "enclosures" if not disagree else "stored numbers disagree: " + "; ".join(disagree))
    if desired:
        cq = q.compiled()
        Z = np.array([z for _, z, _ in desired])
        far = cq.distance_to_desired(Z) > 1e-6 * (1 + np.abs(Z).max(axis=1))
        claim.add(CONSISTENCY, FLOAT, not far.any(), f"the {len(desired)} point(s) labelled desired lie "
                  "in 𝒜" if not far.any() else "points labelled desired lie off 𝒜: critical_points["
                  + ", ".join(str(desired[i][0]) for i in np.flatnonzero(far)) + "]")
    claim.details["undesired_count"] = len(undesired)
    return undesired, desired


def psi_analytic(s, q, name, condition, result, claim):
    """Ψ by the design's analytic argument: the stored points, then the argument re-run must
    give exactly the stored undesired points."""
    from ..checks.context import Context

    undesired, _ = _stored_points(s, q, name, result, claim)
    argument = q.proofs.get("critical")
    if argument is None:
        claim.add(RERUN, BOOK, False, "that Ψ lists every critical point is not re-checked: the "
                  "rebuilt design attaches no analytic argument for it")
        return
    proof = argument(q, Context(certificate=s.definite(name)))
    if proof is None:
        claim.add(RERUN, SAME, False, "the analytic argument for Ψ does not apply to the rebuilt "
                  "design (it needs C3's certificate with Q ≺ 0, re-checked)")
        return
    points = proof.values.get("points", [])
    proved = (q.lift_points(np.array([[float(c.mid()) for c in p] for p in points])) if points
              else np.zeros((0, q.n + q.r)))  # none: e.g. z* < ε puts p* outside 𝒳
    claim.details["argument_points"] = proved
    matched = [any(np.all(np.abs(nearest_copy(q, z, p) - p) <= 1e-6 * (1 + np.abs(p))) for p in proved)
               for _, z, _ in undesired]
    ok = proof.holds and len(proved) == len(undesired) and all(matched)
    text = (f"completeness: the design's analytic argument, re-run, gives Ψ_V ∖ 𝒜 = the "
            f"{len(proved)} point(s) stored" if ok else
            f"completeness: the analytic argument, re-run, gives {len(proved)} undesired point(s)"
            + (f" at {[named(q, p) for p in proved]}" if len(proved) else "")
            + f", the certificate lists {len(undesired)}"
            + ("" if all(matched) else ", not all of them there"))
    claim.add(RERUN, SAME, ok, text)
    if ok and result.message and result.message != proof.text:
        claim.add(RERUN, SAME, False, f"the argument now reads {quote(proof.text)}; the "
                  f"certificate says {quote(result.message)}")


def psi_lifted(s, q, name, condition, result, claim):
    """A construction's Ψ is its base's lifted (the proofs of Prop. 1/2): complete if the
    base's Ψ and this quadruple's C3 certificate with Q_* ≺ 0 re-checked, and it lists as
    many undesired points as the base's (each re-checked a zero)."""
    undesired, _ = _stored_points(s, q, name, result, claim)
    if q.base is None:
        claim.add(CONSISTENCY, BOOK, False, "Ψ is said to be lifted from a base, but the rebuilt "
                  "quadruple is no construction (Prop. 1/2)")
        return
    if not s.depends(claim, q.base.name, "Ψ", f"the base ({q.base.name}) quadruple's Ψ"):
        return
    definite = s.definite(name)
    claim.add(CONSISTENCY, BOOK, definite, "and on this quadruple's C3 certificate with Q_* ≺ 0, "
              + ("re-checked above" if definite else "which was not re-checked"))
    base_count = s.done[(q.base.name, "Ψ")].details.get("undesired_count")
    count = len(undesired)
    claim.add(CONSISTENCY, BOOK, base_count == count, f"the lifted set has the base's {base_count} "
              f"undesired point(s)" + ("" if base_count == count else f"; the certificate lists {count}"))


def psi_by_engine(s, q, name, condition, result, claim):
    """Ψ by the interval engine: the stored points, then its completeness again
    (:func:`complete_by_engine`)."""
    undesired, desired = _stored_points(s, q, name, result, claim)
    complete_by_engine(s, q, result, [z for _, z, _ in undesired + desired], claim)


def complete_by_engine(s, q, result, points, claim):
    """That Ψ lists every critical point, as the engine proved it: the Krawczyk branch and
    bound over the search box run again in the other arithmetic — arb where the verification
    decided its boxes in crival, mpmath.iv where in arb (every zero enclosed is a stored point,
    every stored point enclosed, no two in one enclosure — along a periodic coordinate modulo
    2π), then the zero-free
    exterior re-run. Where F splits into independent parts
    (:func:`~synverify.model.separable.flow_parts`), the split is checked again (each part's rows
    of F in its own coordinates, each constraint of 𝒳 in one part) and both run part by part."""
    from ..model.separable import flow_parts
    from ..proof.engine import interval_forms
    from ..proof.exterior import ExteriorResult
    from ..proof.forms import ARB
    from ..proof.krawczyk import ZeroSearch, psi_box_words, psi_quadruple

    def other(arithmetic):
        """The other arithmetic: arb box by box where the verification decided the boxes in
        crival, else mpmath.iv (the slower evaluator: its safety stop is scaled)."""
        return ARB if arithmetic == "crival" else iv()

    engine = result.details.get("interval_engine", {})
    stored = result.details.get("interval_engine_outside_box")
    parts = flow_parts(q)
    if parts is None:
        evaluators = [other(engine.get("arithmetic"))]
        zeros, outside = _zeros_again(s, q, evaluators[0], stored)
    else:
        _split_again(q, parts, claim)
        # each part in the arithmetic its own search did not use (a part without a crival form ran in arb)
        recorded = engine.get("parts")
        if not (isinstance(recorded, list) and len(recorded) == len(parts) and all(isinstance(p, dict) for p in recorded)):
            recorded = [{}] * len(parts)
        evaluators = [other(p.get("arithmetic")) for p in recorded]
        again = [_zeros_again(s, p.quadruple, ev, stored) for p, ev in zip(parts, evaluators)]
        zeros = ZeroSearch.product([z for z, _ in again], [p.indices for p in parts],
                                   [[str(c) for c in p.quadruple.coordinates] for p in parts])
        outside = ExteriorResult.joined([o for _, o in again])
    ev = evaluators[0]
    iq = interval_forms(psi_quadruple(q), ev)
    enclosures = [(a, b) for a, b in zeros.enclosures if iq.where(ev.box(a, b)) != "out"]
    Z = np.array(points).reshape(-1, q.n + q.r)
    pad = lambda a, b: 1e-9 * (1 + np.abs(a) + np.abs(b))
    holds = [np.all((W >= a - pad(a, b)) & (W <= b + pad(a, b)), axis=1)
             for a, b in enclosures for W in [nearest_copy(q, Z, (a + b) / 2)]]
    stray = sum(1 for inside in holds if not inside.any())
    unenclosed = int((~np.any(holds, axis=0)).sum()) if holds else len(Z)
    # one to one: an enclosure's zero is unique, so two stored points in one are one zero listed twice
    crowded = sum(1 for inside in holds if inside.sum() > 1)
    ok = zeros.complete and not stray and not unenclosed and not crowded
    label = " and ".join(dict.fromkeys(e.name.split()[0] for e in evaluators))
    claim.add(RERUN_OTHER, label, ok, f"completeness in {psi_box_words(q)}: the Krawczyk branch and bound, "
              f"run again in {label}" + ("" if parts is None else f" on each of the {len(parts)} parts") +
              f", encloses {len(enclosures)} zero(s) of F in 𝒳"
              + (", each a stored point, and every stored point in one" if ok else
                 f" ({len(zeros.undecided)} box(es) undecided, {stray} enclosure(s) without a stored "
                 f"point, {unenclosed} stored point(s) in none, {crowded} enclosure(s) holding several "
                 "stored points: one zero listed more than once)"))
    claim.add(*exterior_kind(stored, outside), outside.status == "proved",
              f"outside the search box, re-run: F ≠ 0 on {outside.proved_regions} of {outside.regions} "
              "compactified regions")


def _zeros_again(s, q, ev, stored):
    """Ψ's Krawczyk branch and bound over q's Ψ box in the evaluator ``ev``, and the zero-free
    exterior beyond it, both on the verification's box budget (time only a safety cap)."""
    from ..model.domain import domain_axes
    from ..proof.engine import interval_forms, require_engine
    from ..proof.krawczyk import enclose_critical_zeros, psi_quadruple
    from ..proof.paving import PavingBudget
    from ..proof.recombine import critical_forms, critical_system, exterior_zero_free

    require_engine(q)
    psi = psi_quadruple(q)
    safety = s.budget.proof_safety_seconds
    budget = PavingBudget(max_boxes=s.budget.proof_boxes, seconds=None if safety is None else RERUN_SLOWDOWN * safety)
    iq = interval_forms(psi, ev)
    system = critical_forms(psi, ev)
    zeros = enclose_critical_zeros(psi, system, where=iq.where, budget=budget, evaluator=ev,
                                   domain_axes=domain_axes(psi, system[2]), smooth=iq.critical_guard,
                                   recipe=(critical_system, (psi, ev.name)))
    return zeros, exterior_zero_free(psi, s.exterior_budget(stored), evaluator=exterior_evaluator())


def _split_again(q, parts, claim):
    """The independent parts of F checked on their own terms: the parts' coordinates split q's,
    each part's rows of F depend only on its coordinates, each constraint of 𝒳 lies in one part."""
    coordinates = q.coordinates
    own = [set(p.quadruple.coordinates) for p in parts]
    problems = []
    if sum(map(len, own)) != len(coordinates) or set().union(*own) != set(coordinates):
        problems.append("the parts' coordinates do not split the design's")
    for c, row in zip(coordinates, q.closed_loop):
        if not any(c in o and row.free_symbols & set(coordinates) <= o for o in own):
            problems.append(f"F's row of {c} depends on coordinates of another part")
    for h in q.domain:
        if not any(h.free_symbols & set(coordinates) <= o for o in own):
            problems.append(f"the constraint {h} ≥ 0 of 𝒳 spans several parts")
    claim.add(CONSISTENCY, EXACT, not problems, "F in " + str(len(parts)) + " independent parts ("
              + " | ".join(", ".join(map(str, p.quadruple.coordinates)) for p in parts) + "): each row of F "
              "and each constraint of 𝒳 within one part (sympy's free symbols)" if not problems
              else "; ".join(problems))


# C4 ------------------------------------------------------------------------------------------

def c4(s, q, name, condition, result, claim):
    """The gap δ_{V,Θ} = min μ_{V,Θ} over the proved undesired points enclosed in mpmath.iv,
    > δ, and the stored gap, its enclosure and the margin against it."""
    key = f"quadruples.{name}.conditions.C4"
    details = result.details
    s.depends(claim, name, "Ψ", f"the {name} quadruple's Ψ")
    delta = number(details.get("delta", q.delta), f"{key}.delta")
    claim.add(CONSISTENCY, FLOAT, delta == q.delta, f"δ = {q.delta:g} from the parameters"
              if delta == q.delta else f"the certificate's δ = {delta:g} is not the parameters' "
              f"δ = {q.delta:g}")
    psi = (s.results(name) or {}).get("Ψ")
    undesired = [] if psi is None else critical_points(q, psi, f"quadruples.{name}.critical_set")[0]
    listed = details.get("critical_points") or []
    if not isinstance(listed, list):
        raise error(f"{key}.critical_points", "must be a list", listed)
    extra = []
    for k, entry in enumerate(listed):
        z = point(q, entry, f"{key}.critical_points[{k}]")
        if not any(np.array_equal(z, u) for _, u, _ in undesired):
            extra.append((f"C4[{k}]", z, entry))
    claim.add(CONSISTENCY, BOOK, not extra and len(listed) == len(undesired),
              "C4 lists the undesired points of Ψ" if not extra and len(listed) == len(undesired)
              else f"C4 lists {len(listed)} point(s), Ψ {len(undesired)} undesired: they differ")
    points = undesired + extra
    gap_value = number(details.get("gap"), f"{key}.gap", optional=True)
    if not points:
        ok = gap_value is None or math.isinf(gap_value)
        claim.add(PROOF, BOOK, ok, "Ψ_V ∖ 𝒜 is empty (as Ψ claims): C4 holds vacuously" if ok else
                  f"no undesired point is listed, yet the stored gap is {gap_value:g}")
        return
    boxes = zeros_of(s, q, points, claim, "critical_points")
    if boxes is None:
        return
    mus = [mu(q, lo, hi) for lo, hi in boxes]
    if not all(np.isfinite(m).all() for m in mus):
        claim.add(PROOF, IV, False, "μ_{V,Θ} is not finite on an enclosure (undecided branch)")
        return
    lo, hi = min(m[0] for m in mus), min(m[1] for m in mus)
    claim.details["gap_enclosure_mpmath_iv"] = [lo, hi]
    claim.add(PROOF, IV, lo > q.delta, f"gap δ_{{V,Θ}} ∈ {show(lo, hi)} > δ = {q.delta:g}"
              if lo > q.delta else f"recomputed gap δ_{{V,Θ}} ∈ {show(lo, hi)} does not exceed "
              f"δ = {q.delta:g}")
    checks = []
    if gap_value is not None:
        checks.append((near(gap_value, lo, hi), f"gap {gap_value:.12g}"))
    if details.get("gap_enclosure") is not None:
        stored_enc = pair(details["gap_enclosure"], f"{key}.gap_enclosure")
        checks.append((overlap(stored_enc, lo, hi), f"gap_enclosure {show(*stored_enc)}"))
    if details.get("gap_lower_bound_on_enclosures") is not None:
        bound = number(details["gap_lower_bound_on_enclosures"], f"{key}.gap_lower_bound_on_enclosures")
        checks.append((bound <= hi + REL * (1 + abs(hi)) and bound > q.delta,
                       f"gap_lower_bound_on_enclosures {bound:.12g}"))
    margin = number(result.margin, f"{key}.margin", optional=True)
    if margin is not None and gap_value is not None:
        checks.append((abs(margin - (gap_value - q.delta)) <= REL * (1 + abs(gap_value)),
                       f"margin {margin:.12g} = gap − δ"))
    stored_against(claim, checks, "the recomputed enclosure",
                   f"the recomputed enclosure {show(lo, hi)} (δ = {q.delta:g})")


# A1 ------------------------------------------------------------------------------------------

def a1(s, q, name, condition, result, claim):
    """Assumption 1 of a construction: κ ≡ ς + Υσ of its base re-derived exactly, and
    c_κ = max ‖σ(x, θ) − σ(x, θ̄)‖²/2 over the base's proved undesired points enclosed in
    mpmath.iv, below what the construction affords, (δ − δ_*)/γ_s."""
    from ..model.constructions import GAMMA_S
    from ..proof.forms import IntervalForm

    key = f"quadruples.{name}.conditions.A1"
    base = q.base
    if base is None or base.decomposition is None:
        claim.add(PROOF, BOOK, False, "the rebuilt quadruple has no base with a decomposition "
                  "κ = ς + Υσ: A1 does not apply to it")
        return
    ev = iv()
    base_results = s.results(base.name)
    if base_results is not None:
        undesired, _ = critical_points(base, base_results["Ψ"], f"quadruples.{base.name}.critical_set")
        s.depends(claim, base.name, "Ψ", f"the base ({base.name}) quadruple's Ψ")
    else:
        witness = result.witness
        undesired = [] if witness is None else [(0, point(base, witness, f"{key}.witness"), None)]
        claim.add(CONSISTENCY, BOOK, False, f"the certificate has no {base.name} quadruple: the base's "
                  "critical set is not recorded (only A1's witness is re-checked)")
    decomposition = base.decomposition
    identity_exact(base, claim, "κ ≡ ς + Υσ", list(base.kappa),
                   list(decomposition.varsigma + decomposition.Upsilon * decomposition.sigma))
    gamma_s = q.parameters[GAMMA_S]
    affordable = (base.delta - q.delta) / gamma_s
    a_lo, a_hi = bounds((ev.number(base.delta) - ev.number(q.delta)) / ev.number(gamma_s))
    c_lo, c_hi = 0.0, 0.0
    if undesired:
        boxes = zeros_of(s, base, undesired, claim, f"{base.name} critical_points")
        if boxes is None:
            return
        sigma = IntervalForm(list(decomposition.sigma), base.coordinates, base.parameters, ev)
        values = []
        for lo, hi in boxes:
            box = ev.box(lo, hi)
            here = sigma(box)
            for theta in base.Theta:
                there = sigma(with_theta(base, box, theta))
                total = ev.number(0.0)
                for a, b in zip(here, there):
                    total = total + (a - b) ** 2
                values.append(bounds(total / 2))
        if not all(np.isfinite(v).all() for v in values):
            claim.add(PROOF, IV, False, "σ is not finite on an enclosure")
            return
        c_lo, c_hi = max(v[0] for v in values), max(v[1] for v in values)
    claim.details.update(c_kappa_enclosure_mpmath_iv=[c_lo, c_hi], affordable_enclosure=[a_lo, a_hi])
    claim.add(PROOF, IV, c_hi < a_lo, f"c_κ ∈ {show(c_lo, c_hi)} < (δ − δ_*)/γ_s ∈ {show(a_lo, a_hi)}"
              if c_hi < a_lo else f"recomputed c_κ ∈ {show(c_lo, c_hi)} is not below what the "
              f"construction affords, (δ − δ_*)/γ_s ∈ {show(a_lo, a_hi)}")
    details, checks = result.details, []
    c_kappa = number(details.get("c_kappa"), f"{key}.c_kappa", optional=True)
    if c_kappa is not None:
        checks.append((near(c_kappa, c_lo, c_hi), f"c_kappa {c_kappa:.12g}"))
    if details.get("c_kappa_enclosure") is not None:
        enc = pair(details["c_kappa_enclosure"], f"{key}.c_kappa_enclosure")
        checks.append((overlap(enc, c_lo, c_hi), f"c_kappa_enclosure {show(*enc)}"))
    stored_affordable = number(details.get("c_kappa_affordable"), f"{key}.c_kappa_affordable", optional=True)
    if stored_affordable is not None:
        checks.append((near(stored_affordable, a_lo, a_hi), f"c_kappa_affordable {stored_affordable:.12g}"))
    margin = number(result.margin, f"{key}.margin", optional=True)
    if margin is not None and c_kappa is not None:
        checks.append((abs(margin - (affordable - c_kappa)) <= REL * (1 + abs(affordable)),
                       f"margin {margin:.12g} = affordable − c_κ"))
    stored_against(claim, checks, "the recomputed enclosures",
                   f"the recomputed c_κ ∈ {show(c_lo, c_hi)}, affordable (δ − δ_*)/γ_s ∈ {show(a_lo, a_hi)}")

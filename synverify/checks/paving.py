"""The interval engine as a check's second searcher: pave the search box, argue beyond it."""

from __future__ import annotations

import numpy as np

from ..model.domain import box_scale, domain_axes, short_of_a_period
from ..proof.batch import CRIVAL
from ..proof.centred import MeanValueForm
from ..proof.engine import interval_forms, require_engine
from ..proof.exterior import exterior_nonzero, exterior_positive
from ..proof.factored import factored_V
from ..proof.forms import ARB, NotCompilable
from ..proof.minimum import local_minimum_box, manifold_lagrangian, near_desired_of
from ..proof.paving import PavingBudget, pave
from .common import named
from .kernel import Argument

__all__ = ["not_applicable", "drawn_boxes", "tree_record", "engine_budget", "pave_condition",
           "positive_in_box", "prove_positive", "exterior_of_V", "far_refutation",
           "prove_tangent_component", "TREE_NODES"]


def not_applicable(error) -> dict:
    """What a check records when the engine cannot compile its expressions."""
    return {"status": "not applicable", "reason": str(error)}


DRAWN_BOXES = {"proved": 1500, "undecided": 1000, "refuted": 500}
"""At most this many boxes of each kind in a paving's record (the largest by volume)."""


def drawn_boxes(q, paving) -> dict:
    """A bounded record of a paving's boxes for drawing: each kept box projected onto the first
    two coordinates as [lo₁, lo₂, hi₁, hi₂] (6 significant digits, not outward: a picture, not
    a proof), the largest first, and how many of each kind were left off."""
    d = len(q.coordinates)
    record = {"axes": [str(c) for c in q.coordinates[:2]], "left_off": {}}
    for kind, limit in DRAWN_BOXES.items():
        boxes = getattr(paving, kind)
        lo = np.array([a for a, _ in boxes], float).reshape(len(boxes), d)
        hi = np.array([b for _, b in boxes], float).reshape(len(boxes), d)
        keep = np.argsort(-np.prod(hi - lo, axis=1), kind="stable")[:limit]
        record[kind] = [[float(f"{v:.6g}") for v in row]
                        for row in np.column_stack([lo[keep, :2], hi[keep, :2]])]
        record["left_off"][kind] = len(boxes) - len(keep)
    return record


TREE_NODES = 250_000
"""A paving's tree (:meth:`~synverify.proof.paving.Paving.tree`) is recorded up to this many
nodes (one character each): beyond, ``synverify recheck`` paves again instead."""


def tree_record(q, paving) -> dict:
    """Every box of a paving and its verdict, exactly: the search box (full precision) and the
    pre-order tree of its halvings, from which ``synverify recheck`` rebuilds each leaf and
    verifies it with a second evaluator. Only the node count when the tree is too large."""
    from ..proof.paving import LEAF

    tree = paving.tree()
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    record = {"root": {"lower": lo.tolist(), "upper": hi.tolist()}, "nodes": len(tree)}
    if len(tree) > TREE_NODES:
        return {**record, "left_off": f"more than {TREE_NODES} nodes"}
    return {**record, "codes": {"S": "halved along its widest coordinate (relative to the root box), "
                                     "lower half first",
                                "0-9": "halved along that coordinate (0 the first), lower half first",
                                **LEAF}, "preorder": tree}


def _record(q, iq, paving, region) -> dict:
    """A paving's summary for a check's details: counts, volumes, drawn boxes and its tree."""
    return {**paving.summary(), "region": region, "evaluator": iq.evaluator.name,
            "drawn": drawn_boxes(q, paving), "tree": tree_record(q, paving)}


def engine_budget(budget, fraction=1.0, boxes=None):
    """A box budget (``proof_boxes``, or ``boxes``), which decides, and the wall-clock safety
    stop of its share ``fraction`` of the condition's ``proof_safety_seconds``, which never
    does: a run it ends says so and proves nothing more."""
    safety = budget.proof_safety_seconds
    return PavingBudget(max_boxes=budget.proof_boxes if boxes is None else boxes,
                        seconds=None if safety is None else fraction * safety)


def pave_condition(q, forms, margin, budget, *, strict, what, covered=None, exclude=None, fraction=1.0):
    """Pave q's search box ∩ 𝒳 for g ≥ 0 (> 0 if strict): ``forms(evaluator)`` gives (form, tighter),
    g the form's first expression and ``tighter`` None or a second enclosure of g where the
    natural one does not decide (leaves ``F``); ``margin(Z)`` is g's float evaluation;
    ``covered(lo, hi)`` marks boxes another argument covers and ``exclude(Z)`` the points no
    witness may come from. The boxes are decided in crival, many per call (arb, box by box,
    where a form has no crival translation).

    Returns (argument, summary): a failing :class:`~synverify.checks.kernel.Argument` with the
    refuting point when a box is refuted (its witness is confirmed in floating point and in
    interval arithmetic at that point), else None; ``summary`` gives the proved/refuted/undecided
    boxes and volumes for the check's details (None when the budget allows no proof).
    """
    if not budget.proof_boxes:
        return None, None
    require_engine(q)
    iq, (form, tighter) = _compiled(q, forms)
    cq = q.compiled()
    lo, hi = q.search_box
    in_region = cq.in_domain if exclude is None else (lambda Z: cq.in_domain(Z) & ~exclude(Z))
    paving = pave(form, lo, hi, where=iq.where, margin=margin, in_region=in_region,
                  strict=strict, budget=engine_budget(budget, fraction), covered=covered,
                  domain_axes=domain_axes(q), tighter=tighter, evaluator=iq.evaluator)
    summary = _record(q, iq, paving, "the search box ∩ 𝒳")
    if paving.status == "refuted":
        text = (f"interval paving: {what} fails at {named(q, paving.witness)} (value "
                f"{paving.witness_value:.6g}, certain in {short_name(iq.evaluator)} at that point; "
                f"{len(paving.refuted)} refuted box(es))")
        return Argument(False, text, "paving", paving.witness), summary
    return None, summary


def _compiled(q, forms):
    """(interval forms of q, forms(evaluator)) in crival, or in arb where crival cannot compile."""
    try:
        iq = interval_forms(q, CRIVAL)
        iq.constraints   # compiled now: a construct crival lacks shows here, not in the paving
        return iq, forms(CRIVAL)
    except NotCompilable:
        return interval_forms(q), forms(ARB)


def short_name(evaluator) -> str:
    """The interval library's name: ``crival``, ``arb`` or ``mpmath.iv``."""
    return evaluator.name.split()[0]


FAR_LEVELS = 12
"""Far paving: boxes of half-width 10ᵏ × the search box's, k = 1 … FAR_LEVELS."""


def far_refutation(q, expr_form, margin, budget, *, strict, what, exclude=None, fraction=0.25):
    """Look for a violation beyond the search box with the paving itself: best first over
    boxes 10, 100, … 10¹² times the search box (each skipping the one inside it), so a narrow
    bump far away, which random far points miss, is reached by bisection. Only a refutation
    counts (these boxes are not claimed proved). Returns a failing Argument or None."""
    if not budget.proof_boxes:
        return None
    require_engine(q)
    iq = interval_forms(q)
    cq = q.compiled()
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    fixed = q.periodic_mask
    in_region = cq.in_domain if exclude is None else (lambda Z: cq.in_domain(Z) & ~exclude(Z))
    per_level = engine_budget(budget, fraction / FAR_LEVELS,
                              boxes=max(budget.proof_boxes // (4 * FAR_LEVELS), 200))
    inner = (lo, hi)
    for level in range(1, FAR_LEVELS + 1):
        grow = np.where(fixed, 1.0, 10.0 ** level)
        box = (centre - grow * half, centre + grow * half)
        a_in, b_in = inner
        paving = pave(expr_form, *box, where=iq.where, margin=margin, in_region=in_region,
                      strict=strict, budget=per_level, domain_axes=domain_axes(q),
                      covered=lambda a, b, a_in=a_in, b_in=b_in: bool((a >= a_in).all() and (b <= b_in).all()))
        if paving.status == "refuted":
            return Argument(False, f"interval paving beyond the search box (half-width × 10^{level}): "
                            f"{what} fails at {named(q, paving.witness)} (value "
                            f"{paving.witness_value:.6g}, certain in arb there)", "paving", paving.witness)
        inner = box
    return None


def exterior_of_V(q, budget):
    """The compactified exterior argument for V (C1's growth and C2's positivity share it)."""
    require_engine(q)
    key = ("exterior_V", budget.name)
    if key not in q.cache:
        q.cache[key] = exterior_positive(q, q.V, q.compiled().V, engine_budget(budget, 0.5), k_min=0)
    return q.cache[key]


def growth_of_V(q, budget):
    """C1's compactified exterior: :func:`exterior_of_V` where it shows growth (k ≥ 1 on every
    region), else run again asking for growth (``k_min`` = 1: a box the first form proves only
    at k = 0 is split until a form with k ≥ 1 decides it)."""
    outside = exterior_of_V(q, budget)
    if outside.status != "proved" or min(outside.k.values(), default=0) >= 1:
        return outside
    key = ("exterior_V_growth", budget.name)
    if key not in q.cache:
        q.cache[key] = exterior_positive(q, q.V, q.compiled().V, engine_budget(budget, 0.5), k_min=1)
    return q.cache[key]


def _mean_value(expr, q, evaluator):
    """expr's mean value form, or None where expr is not one differentiable branch."""
    try:
        return MeanValueForm(expr, q.coordinates, q.parameters, evaluator)
    except NotCompilable:
        return None


def second_enclosure_of_V(q, evaluator):
    """Where V's natural enclosure does not decide a box: V's factored form (V has bounded
    Piecewise factors), else its mean value form (V smooth), else None."""
    factored = factored_V(q, evaluator)
    return factored if factored is not None else _mean_value(q.V, q, evaluator)


def positive_in_box(q, budget):
    """C2's arguments inside the search box: a local Hessian box around each point of 𝒜
    (:func:`~synverify.proof.minimum.local_minimum_box`) and the paving of the rest of the box for V > 0.

    Returns (argument, details): a failing Argument with a witness or None, and the details'
    ``local`` boxes and ``box`` paving record (its tree included, for ``synverify recheck``)."""
    require_engine(q)
    cq = q.compiled()
    scale = box_scale(q)
    local = [local_minimum_box(q, a, scale) for a in cq.desired]
    details = {"local": [None if b is None else {"lower": b[0].tolist(), "upper": b[1].tolist()}
                         for b in local]}
    boxes = [b for b in local if b is not None]

    def covered(lo, hi):
        return any(np.all(lo >= a) and np.all(hi <= b) for a, b in boxes)

    on_manifold = manifold_lagrangian(q)
    if on_manifold is not None:   # off the manifold V may be negative next to it: pave L = V there
        L, lam = on_manifold
        forms = lambda ev: (interval_forms(q, ev).form([L]), _mean_value(L, q, ev))
        _, record = pave_condition(q, forms, cq.V, budget,
                                   strict=True, what="V − Σλe > 0", covered=covered,
                                   exclude=near_desired_of(q), fraction=0.25)
        if record is not None and record["status"] == "proved":
            details["box"] = {**record, "multipliers": [str(v) for v in lam]}
            return None, details
    refuted, details["box"] = pave_condition(q, lambda ev: (interval_forms(q, ev).V, second_enclosure_of_V(q, ev)), cq.V,
                                             budget, strict=True, what="V > 0", covered=covered,
                                             exclude=near_desired_of(q), fraction=0.5)
    factored = factored_V(q)
    if details["box"] is not None and factored is not None:
        details["box"]["factored"] = factored.describe()
    return refuted, details


def prove_positive(q, budget):
    """V > 0 on 𝒳 × ℝʳ ∖ 𝒜 by three arguments: a local Hessian box around each point of 𝒜,
    paving of the search box outside those (:func:`positive_in_box`), and the compactified
    exterior.

    Returns (argument, details): a holding Argument naming the three, a failing one with a
    witness, or None with the details saying what was left."""
    cq = q.compiled()
    refuted, details = positive_in_box(q, budget)
    paving, local = details["box"], details["local"]
    if refuted is not None:
        return refuted, details
    outside = exterior_of_V(q, budget)
    if outside.status != "proved":  # a proved exterior (V > 0 beyond the box) leaves it nothing to find
        refuted = far_refutation(q, interval_forms(q).V, cq.V, budget, strict=True, what="V > 0",
                                 exclude=near_desired_of(q))
        if refuted is not None:
            return refuted, details
    details["outside_box"] = outside.summary()
    if outside.status == "refuted":
        return Argument(False, f"compactified exterior: V ≤ 0 at {named(q, outside.witness)}",
                        "paving", outside.witness), details
    proved_inside = all(b is not None for b in local) and paving["status"] == "proved"
    if proved_inside and outside.status == "proved":
        text = (f"V > 0 off 𝒜 proved: V(a) = 0, ∇V(a) = 0 exactly and the interval Hessian positive "
                f"definite on a box around each point of 𝒜; V > 0 on the rest of the search box "
                f"({paving['boxes']['proved']} boxes, {paving['evaluator'].split()[0]}{_as_lagrangian(q, paving)}); "
                f"tᵏV > 0 on all {outside.regions} "
                f"compactified regions outside it (mpmath.iv)")
        return Argument(True, text, "paving"), details
    return None, details


def _as_lagrangian(q, paving) -> str:
    """How the search box was paved when it was paved as L = V − Σλe (equal to V on 𝒳)."""
    lam = paving.get("multipliers")
    if not lam:
        return ""
    terms = " − ".join(f"({v})·({e})" for v, e in zip(lam, q.manifold))
    return f", as V − {terms}, which is V on the manifold"


def _onto_boundary(cq, Z, index, iterations=8):
    """Newton steps onto {h_index = 0} along ∇h (x only), then just inside 𝒳."""
    from ..search.sampling import inside_boundary

    Z = np.array(Z, dtype=float, copy=True)
    nx = cq.q.n
    for _ in range(iterations):
        with np.errstate(all="ignore"):
            h = cq.h(Z)[:, index]
            grad = cq.grad_h(Z)[:, index, :]
            Z[:, :nx] -= (h / np.einsum("ij,ij->i", grad, grad))[:, None] * grad
        Z = cq.project(Z, iterations=3)
    return inside_boundary(cq, Z, index)


def prove_tangent_component(q, index, dependence, budget, normal_velocity):
    """T on the component {h_index = 0}: pave the boxes of the search box that meet it for
    ⟨∇h, ẋ⟩ ≥ 0 (a witness is a box midpoint projected onto the component, in 𝒳), and cover
    the rest of the claim: the component's x-part inside the box (h ≠ 0 on every region where
    x leaves it, compactified) and the free coordinates by their dependence (none, periodic).

    Returns (argument or None, details)."""
    require_engine(q)
    iq = interval_forms(q)
    cq = q.compiled()
    lo, hi = q.search_box
    tol = 1e-9 * box_scale(q)
    in_region = lambda Z: cq.in_domain(Z) & (np.abs(cq.h(Z)[:, index]) <= tol)
    paving = pave(iq.normal_speed(index), lo, hi, where=iq.on_boundary(index),
                  margin=lambda Z: normal_velocity(cq, Z, index), in_region=in_region,
                  strict=False, budget=engine_budget(budget, 0.5),
                  candidate=lambda Z: _onto_boundary(cq, Z, index))
    details = {"box": _record(q, iq, paving, f"the boxes of the search box meeting {{h_{index} = 0}}")}
    if paving.status == "refuted":
        return Argument(False, f"interval paving of ∂𝒳 (component {index}): the flow leaves 𝒳 at "
                        f"{named(q, paving.witness)} (normal speed {paving.witness_value:.6g}, "
                        "certain in arb there)", "paving", paving.witness), details
    bounded = exterior_nonzero(q, [q.domain[index]], engine_budget(budget, 0.25), coordinates=q.x)
    details["component_inside_box"] = bounded.summary()
    # a periodic dependence is covered by the box only where it spans a whole period
    covered_free = dependence == "none" or (dependence == "periodic" and not short_of_a_period(q, index))
    details["free_coordinates_covered"] = covered_free
    if paving.status == "proved" and bounded.status == "proved" and covered_free:
        return Argument(True, f"normal speed ≥ 0 on every box of the search box meeting component "
                        f"{index} of ∂𝒳 ({paving.summary()['boxes']['proved']} boxes, arb); the "
                        f"component lies inside the box (h ≠ 0 outside it, compactified, mpmath.iv); "
                        f"the speed depends on the free coordinates {'not at all' if dependence == 'none' else 'periodically (one period is in the box)'}",
                        "paving"), details
    return None, details

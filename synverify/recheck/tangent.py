"""T re-checked. By the interval engine: each component's stored paving leaves in mpmath.iv
(normal speed ≥ 0, or the box misses the component; through the design's chart where the
verification paved one), the component inside the box re-run, the free coordinates covered if
the normal speed does not depend on them, or periodically with the box spanning 2π along them.
Without inequality constraints: nothing to check on ℝⁿ, or ∇e·ẋ ≡ 0 reduced symbolically and
spot-checked in mpmath.iv on a manifold. T on the certified level's sublevel set
(``--claim region``): the witness in mpmath.iv, the level's lower bound re-run."""

from __future__ import annotations

import numpy as np

from .common import (BOOK, CONSISTENCY, IV, PROOF, RERUN, SAME, bounds, exterior_kind, identity_spot_check,
                     iv, paved, table)


def without_boundary(s, q, name, condition, result, claim):
    """𝒳 = ℝⁿ (nothing to check) or a manifold {e = 0} whose invariance ∇e·ẋ ≡ 0 was shown
    symbolically: reduce it again (:func:`~synverify.model.identity.reduces_to_zero`) and
    spot-check ∇e·ẋ ∋ 0 in mpmath.iv."""
    from ..model.identity import reduces_to_zero
    from ..model.quadruple import gradient

    if not q.manifold:
        claim.add(CONSISTENCY, BOOK, not q.domain, "the rebuilt design's 𝒳 has no constraint: ∂𝒳 = ∅ and T "
                  "holds trivially" if not q.domain else "T is said to hold with no boundary, but the "
                  "rebuilt design's 𝒳 has inequality constraints")
        return
    x_dot = q.closed_loop[: q.n, :]
    speeds = [(gradient(e, q.x).T * x_dot)[0, 0] for e in q.manifold]
    failing = [j for j, speed in enumerate(speeds) if not reduces_to_zero(speed)]
    claim.add(RERUN, "sympy, the check's own symbolic reduction", not failing,
              "re-run: every equality e_j of 𝒳 has ∇e_j·ẋ ≡ 0 (symbolic): the flow is tangent to 𝒳"
              if not failing else f"re-run: ∇e_{failing[0]}·ẋ does not reduce to 0 symbolically")
    if q.domain:
        claim.add(CONSISTENCY, BOOK, False, "T is said to hold with no boundary, but the rebuilt "
                  "design's 𝒳 has inequality constraints")
    identity_spot_check(s, q, claim, "∇e·ẋ ≡ 0", speeds, [0] * len(speeds))


def region(s, q, name, condition, result, claim):
    """T on {V < c*}: the witness in mpmath.iv (on ∂𝒳, velocity out, V at the stored upper
    bound), then the lower bound's paving re-run on the rebuilt design (same evaluator, said so)."""
    from ..checks.region import certified_level
    from ..proof.engine import interval_forms
    from ..model.domain import box_scale
    from ..search.budget import budget

    level = result.details.get("certified_level") or {}
    witness = level.get("witness") or {}
    if set(witness) != {str(c) for c in q.coordinates}:
        claim.add(CONSISTENCY, BOOK, False, "the certified level's witness is missing or names other "
                  "coordinates")
        return
    ev = iv()
    z = [float(witness[str(c)]) for c in q.coordinates]
    forms = interval_forms(q, ev)
    box = ev.box(z, z)
    V_lo, V_hi = bounds(forms.V(box)[0])
    # the witness must lie on a component of ∂𝒳 (|h_i| within rounding) and point out of it there
    tol = 1e-9 * (1 + box_scale(q))
    h = [bounds(v) for v in forms.constraints(box)[: len(q.domain)]]
    speeds = [bounds(forms.normal_speed(i)(box)[0])[1] if -tol <= h[i][0] and h[i][1] <= tol
              else np.inf for i in range(len(q.domain))]
    upper = level.get("level_upper")
    ok = (upper is not None and V_lo <= upper * (1 + 1e-12) and upper <= V_hi * (1 + 1e-12)
          and min(speeds) < 0)
    claim.add(PROOF, IV, ok, f"the witness: V ∈ [{V_lo:.12g}, {V_hi:.12g}] against the stored upper "
              f"bound {upper}; on a component of ∂𝒳 with normal speed < 0 there "
              f"({min(speeds):.3g}; inf: on none)")
    again = certified_level(q, budget("standard"), s.seed)
    stored_lower = level.get("level_lower")
    same = (again is not None and again.get("status") == "proved" and stored_lower is not None
            and abs(again["level_lower"] - stored_lower) <= 1e-9 * abs(stored_lower))
    claim.add(RERUN, SAME, same, f"the lower bound re-run: {None if again is None else again.get('level_lower')} "
              f"({None if again is None else again.get('status')}) against the stored {stored_lower}")


def by_paving(s, q, name, condition, result, claim):
    """T by the engine on each component {h_i = 0} of ∂𝒳: every leaf of the stored paving of
    the boxes meeting it in arithmetics other than the verification's (normal speed ≥ 0, or
    the box misses the component),
    the component inside the box re-run, the free coordinates by their symbolic dependence
    (none, or periodic with one period 2π in the box)."""
    from ..model.domain import short_of_a_period
    from ..proof.exterior import exterior_nonzero

    key = f"quadruples.{name}.conditions.T.interval_engine"
    components = result.details.get("interval_engine")
    if not isinstance(components, list) or len(components) != len(q.domain):
        claim.add(CONSISTENCY, BOOK, False, f"{key} must give one record per component of ∂𝒳 "
                  f"({len(q.domain)})")
        return
    for index, component in enumerate(components):
        component = table(component, f"{key}[{index}]")
        if component.get("route") == "chart":  # paved through the design's chart of ∂𝒳
            from ..checks.tangent_chart import recheck_tangent_chart

            claim.add(PROOF, IV, *recheck_tangent_chart(q, component, index))
            continue
        paved(s, q, component.get("box"), f"{key}[{index}].box", claim,
              f"normal speed ≥ 0 on component {index}", lambda ev, k=index: _speed_forms(q, ev, k),
              strict=False)
        stored = component.get("component_inside_box")
        inside = exterior_nonzero(q, [q.domain[index]], s.exterior_budget(stored), coordinates=q.x,
                                  evaluator=iv())
        claim.add(*exterior_kind(stored), inside.status == "proved",
                  f"component {index} lies inside the search box (h ≠ 0 on every compactified "
                  f"region where x leaves it), re-run: {inside.status}")
        dependence = free_dependence(q, index)
        short = short_of_a_period(q, index) if dependence == "periodic" else []
        covered = dependence == "none" or (dependence == "periodic" and not short)
        claim.add(CONSISTENCY, "sympy", covered, f"component {index}: the normal speed's dependence "
                  f"on the coordinates 𝒳 leaves free is {dependence!r}"
                  + (", covered by the box" if covered else
                     f", but the box spans less than one period 2π of {', '.join(short)}" if short else
                     ", which the paving of the box does not cover"))


def _speed_forms(q, evaluator, index):
    """(the normal speed on component ``index``, where that component lies, no second form) in
    ``evaluator``: what :func:`~synverify.recheck.common.paved` verifies T's leaves with."""
    from ..proof.engine import interval_forms

    forms = interval_forms(q, evaluator)
    return forms.normal_speed(index), forms.on_boundary(index), None


def free_dependence(q, index):
    """How the normal speed on component ``index`` of ∂𝒳 depends on the coordinates 𝒳 leaves
    free, as the check computes it (:func:`~synverify.model.boundary.speed_dependence`); an
    affine one whose coefficients vanish is none."""
    import sympy as sp

    from ..model.boundary import speed_dependence
    from ..model.quadruple import gradient

    dependence = speed_dependence(q, index)
    if dependence != "affine":
        return dependence
    free = [c for c in q.coordinates if not any(c in h.free_symbols for h in q.domain)]
    speed = (gradient(q.domain[index], q.x).T * q.closed_loop[: q.n, :])[0, 0]
    return "none" if all(sp.simplify(sp.diff(speed, c)) == 0 for c in free) else dependence

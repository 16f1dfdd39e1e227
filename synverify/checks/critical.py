"""The critical set Ψ_V (`eqn:def_E`), the synergy gap C4 (`eqn:mu_V_delta`) and Assumption 1."""

from __future__ import annotations

import itertools

import numpy as np
from flint import arb

from ..model.domain import domain_axes
from ..model.identity import check_identity, zero_at
from ..model.separable import flow_parts
from ..proof.batch import CRIVAL
from ..proof.engine import interval_forms, require_engine
from ..proof.recombine import critical_forms, critical_system, exterior_zero_free
from ..proof.forms import ARB, IntervalUndecided, NotCompilable
from .paving import engine_budget, not_applicable
from ..proof.exterior import ExteriorResult
from ..proof.krawczyk import (ZeroSearch, enclose_critical_zeros, enclose_zero_near, krawczyk_step, psi_box_words,
                              psi_quadruple)
from ..search.optimize import find_equilibria
from ..search.sampling import FAR, domain_points, near_boundary_points, radial_points
from ..search.worst import box_scale, describe_box
from .common import identity_points, named, timer
from .context import Context, CriticalSet
from .kernel import Argument, proved
from .lifted import argument_for, proof_for, sigma_jump_at
from .result import CheckResult, Verdict

__all__ = ["check_critical_set", "critical_set", "check_c4", "check_a1", "base_context", "local_minima"]


def _match(points, reference, tol):
    """For each reference point, whether some point lies within tol of it."""
    if not len(points):
        return np.zeros(len(reference), bool)
    dist = np.linalg.norm(reference[:, None, :] - points[None], axis=2)
    return dist.min(axis=1) <= tol


def local_minima(Z, values, q, count, neighbours=12):
    """The ``count`` lowest samples whose value is the smallest among their ``neighbours``
    nearest samples (box-normalized), lowest first (ties by index). Only the lowest samples are
    asked for their neighbours, in growing prefixes of the values' order until ``count`` minima
    are found below every sample left: the neighbour queries stay a few times ``count`` however
    many samples there are (a k-d tree over all of them, O(N log N))."""
    from scipy.spatial import cKDTree

    lo, hi = (np.asarray(b, float) for b in q.search_box)
    U = (Z - lo) / (hi - lo)
    tree, k = cKDTree(U), min(neighbours, len(Z))
    order = np.argsort(values, kind="stable")
    minima, done, size = [], 0, 4 * count
    while done < len(Z) and len(minima) < count:
        # a prefix ends past every sample tied with its last: all later samples are higher
        end = int(np.searchsorted(values[order], values[order[min(size, len(Z)) - 1]], side="right"))
        chunk = order[done:end]
        _, index = tree.query(U[chunk], k=k)
        index = index.reshape(len(chunk), -1)
        minima.extend(chunk[values[chunk] <= values[index].min(axis=1)])
        done, size = end, 2 * size
    minima = np.sort(np.array(minima, int))
    return Z[minima[np.argsort(values[minima], kind="stable")][:count]]


def _samples_with_flow_norm(cq, budget, seed):
    """Box samples and a layer next to ∂𝒳 (where barriers act), with ‖F‖ at each (finite only)."""
    Z = np.vstack([domain_points(cq, budget.samples, seed),
                   near_boundary_points(cq, budget.samples // 4, seed + 7, 0.1 * box_scale(cq.q))])
    norm_F = np.linalg.norm(cq.F(Z), axis=1)
    finite = np.isfinite(norm_F)
    return Z[finite], norm_F[finite]


def _far_starts(cq, budget, seed):
    """Far points (out to ``FAR`` × the box scale) where ‖F‖ is smallest relative to ‖z‖."""
    scale = box_scale(cq.q)
    Z = radial_points(cq, budget.radial, seed + 11, scale, FAR * scale)
    with np.errstate(all="ignore"):
        rel = np.linalg.norm(cq.F(Z), axis=1) / (1 + np.linalg.norm(Z, axis=1))
    keep = np.isfinite(rel)
    return Z[keep][np.argsort(rel[keep])[: budget.starts * 4]]


def _zeros_in_box(q, budget):
    """Krawczyk branch and bound over Ψ's box (:func:`~synverify.proof.krawczyk.psi_quadruple`:
    the search box, wider in θ), many boxes per call in crival (arb, box by box, where a form
    has no crival translation), on the runner of the run (:mod:`synverify.cluster`); None when
    the budget allows no proof. ``proof_boxes`` boxes, the time only a safety cap."""
    if not budget.proof_boxes:
        return None
    require_engine(q)
    parts = _flow_parts(q)
    if parts is not None:
        return ZeroSearch.product([_zeros_in_box(p.quadruple, budget) for p in parts], [p.indices for p in parts],
                                  [[str(c) for c in p.quadruple.coordinates] for p in parts])
    psi = psi_quadruple(q)
    for evaluator in (CRIVAL, ARB):
        try:
            iq = interval_forms(psi, evaluator)
            system, guard, _ = critical_forms(psi, evaluator), iq.critical_guard, iq.constraints
            break
        except NotCompilable:
            if evaluator is ARB:
                raise
    return enclose_critical_zeros(psi, system, where=iq.where, budget=engine_budget(budget), evaluator=evaluator,
                                  domain_axes=domain_axes(psi, system[2]), smooth=guard,
                                  recipe=(critical_system, (psi, evaluator.name)))


def _zero_free_outside(q, budget, zeros):
    """The compactified exterior argument beyond Ψ's box (None unless the box part is complete)."""
    if zeros is None or not zeros.complete:
        return None
    parts = _flow_parts(q)
    if parts is not None:  # outside the product box some part's coordinates leave its box
        return ExteriorResult.joined([exterior_zero_free(psi_quadruple(p.quadruple), engine_budget(budget))
                                      for p in parts])
    return exterior_zero_free(psi_quadruple(q), engine_budget(budget))


def _flow_parts(q):
    """F's independent parts (:func:`~synverify.model.separable.flow_parts`), kept in ``q.cache``."""
    if "flow_parts" not in q.cache:
        q.cache["flow_parts"] = flow_parts(q)
    return q.cache["flow_parts"]


def _one_period(q, Z):
    """The points with each periodic coordinate taken into [−π, π) (the search box's period),
    duplicates (to 10⁻⁹ relative, along a periodic coordinate modulo 2π: −π and a float just
    below π are one angle) dropped: a root finder also converges to 2π-shifted copies."""
    if not q.periodic or not len(Z):
        return Z
    Z = Z.copy()
    mask = q.periodic_mask
    Z[:, mask] = (Z[:, mask] + np.pi) % (2 * np.pi) - np.pi
    kept = []
    for z in Z:
        if not any(np.all(_periodic_gap(z, k, mask) <= 1e-9 * (1 + np.abs(k))) for k in kept):
            kept.append(z)
    return np.array(kept).reshape(-1, Z.shape[1])


def _periodic_gap(z, k, mask):
    """|z − k| per coordinate, the periodic ones as the distance of two angles (≤ π)."""
    gap = np.abs(z - k)
    gap[mask] = np.minimum(gap[mask], 2 * np.pi - gap[mask])
    return gap


def _period_shifts(q) -> np.ndarray:
    """The shifts by 0 or ±2π along each periodic coordinate (rows; the zero shift first)."""
    axes = np.flatnonzero(q.periodic_mask)
    shifts = np.zeros((3 ** len(axes), q.n + q.r))
    shifts[:, axes] = 2 * np.pi * np.array(list(itertools.product((0, -1, 1), repeat=len(axes))))
    return shifts


def _holding(q, points, boxes):
    """For each point, the index of the first box that holds it (to 1e-9 relative: a root
    finder's point next to the tightened enclosure of its zero), or −1; along a periodic
    coordinate the point or a 2π-shift of it (a zero on the period's face, −π, is enclosed
    once, at π or −π)."""
    shifted = points[None, :, :] + _period_shifts(q)[:, None, :]
    out = np.full(len(points), -1)
    for index in range(len(boxes) - 1, -1, -1):
        a, b = boxes[index]
        pad = 1e-9 * (1 + np.abs(a) + np.abs(b))
        out[np.all((shifted >= a - pad) & (shifted <= b + pad), axis=2).any(axis=0)] = index
    return out


def _engine_boxes(q, zeros):
    """The engine's unique-zero boxes that may meet 𝒳 (one straddling ∂𝒳 counts), each zero
    once per period (:func:`_once_per_period`)."""
    if zeros is None or not zeros.enclosures:
        return []
    iq = interval_forms(q)
    return _once_per_period(q, [(a, b) for a, b in zeros.enclosures if iq.where(iq.evaluator.box(a, b)) != "out"])


def _once_per_period(q, boxes):
    """``boxes`` without the second enclosure of a zero on a periodic coordinate's face: the
    period [−π, π] holds π and −π, one point, so the branch and bound encloses such a zero from
    both faces. A box is dropped when a 2π-shift of it meets a kept box and Krawczyk proves a
    unique zero in their (inflated) hull: both zeros of F (F is 2π-periodic there) lie in it,
    so they are one. Without a periodic coordinate, or on a manifold (the multipliers' boxes
    are gone by now), the boxes are kept as they are."""
    if not q.periodic or q.manifold or len(boxes) < 2:
        return boxes
    psi = psi_quadruple(q)
    G, jac_G, _ = critical_forms(psi)
    smooth = interval_forms(psi).critical_guard
    kept = []
    for a, b in boxes:
        for (ka, kb), offset in itertools.product(kept, _period_shifts(q)[1:]):
            sa, sb = a + offset, b + offset
            if not (np.all(sa <= kb) and np.all(ka <= sb)):
                continue
            lo, hi = np.minimum(sa, ka), np.maximum(sb, kb)
            pad = 1e-9 * (1 + np.abs(lo) + np.abs(hi)) + (hi - lo)
            lo, hi = lo - pad, hi + pad
            K = krawczyk_step(G, jac_G, lo, hi) if smooth(ARB.box(lo, hi)) else None
            if K is not None and np.all(K[0] > lo) and np.all(K[1] < hi):
                break
        else:
            kept.append((a, b))
    return kept


def _coordinate_holds(lo, hi, value, periodic):
    """Whether [lo, hi] holds ``value`` (True/False), or on a periodic coordinate some value +
    2πk, which floating point gives only to rounding: None when such a shift lies that close to
    a face."""
    if lo <= value <= hi:
        return True
    if not periodic:
        return False
    unsure = False
    nearest = round(((lo + hi) / 2 - value) / (2 * np.pi))
    for k in (nearest - 1, nearest, nearest + 1):
        shifted = value + 2 * np.pi * k
        margin = 1e-15 * (1 + abs(shifted) + abs(value))
        if lo + margin <= shifted <= hi - margin:
            return True
        unsure |= lo - margin <= shifted <= hi + margin
    return None if unsure else False


def _equilibrium_exactly(q, a):
    """F(a) = 0 exactly (sympy), the point and the parameters read as the exact decimals their
    floats print as (0.1 + 0.2 is 0.30000000000000004, not 3/10); cached per point of 𝒜: the
    premise that makes a box holding a its own unique zero."""
    cache = q.cache.setdefault("exact_equilibria", {})
    key = tuple(map(float, a))
    if key not in cache:
        cache[key] = all(zero_at(e, q, a) for e in q.closed_loop)
    return cache[key]


def holds_desired(q, lo, hi):
    """Whether the unique-zero box [lo, hi] of F (in (x, θ)) is a point of 𝒜: True when it holds
    a point a of 𝒜 with F(a) = 0 exactly — its one zero is then a; False when it holds none, so
    its zero is not in 𝒜; None when a periodic shift of a point of 𝒜 lies within rounding of a
    face, or the box holds a point of 𝒜 where F = 0 is not shown exactly (𝒜 written rounded, as
    π or 0.1 + 0.2, or an expression sympy does not reduce): its zero is then within the box's
    width of 𝒜, desired or not. Exact comparisons: a point near 𝒜 is not in 𝒜."""
    mask = q.periodic_mask
    verdict = False
    for a in np.asarray(q.desired, float).reshape(-1, q.n + q.r):
        holds = [_coordinate_holds(l, h, v, p) for l, h, v, p in zip(lo, hi, a, mask)]
        if False in holds:
            continue
        if None not in holds and _equilibrium_exactly(q, a):
            return True
        verdict = None
    return verdict


def unique_zero_box(q, z):
    """A box in (x, θ) around the point z holding exactly one zero of Ψ's system (a critical
    point), by :func:`~synverify.proof.krawczyk.enclose_zero_near` in arb; None when it cannot
    be proved (not compilable, a branch switch there, or no contraction). On a manifold the
    multipliers start at 0 and their enclosure must hold 0."""
    psi = psi_quadruple(q)   # its forms serve the branch and bound too
    try:
        G, jac_G, variables = critical_forms(psi)
    except NotCompilable:
        return None
    d = q.n + q.r
    start = np.concatenate([np.asarray(z, float), np.zeros(len(variables) - d)])
    box = enclose_zero_near(G, jac_G, start, smooth=interval_forms(psi).critical_guard)
    if box is None or not (np.all(box[0][d:] <= 0) and np.all(box[1][d:] >= 0)):
        return None
    return box[0][:d], box[1][:d]


def _classify(q, cq, found, holder, boxes, tol, prove, complete=False):
    """Each point of Ψ as the search and the engine give it: (points, boxes, desired, near) with
    ``boxes[i]`` its unique-zero box (None if unproved), ``desired[i]`` True only when that box
    is proved to be a point of 𝒜 (:func:`holds_desired`; None when that is unsure), and
    ``near[i]`` for an unproved point within ``tol`` of 𝒜: neither desired nor shown undesired.
    One entry per engine box (the root finder's point in it, else its centre), then the root
    finder's points outside every box (``holder`` from :func:`_holding`), each with a box of its
    own if ``prove`` and :func:`unique_zero_box` finds one. When ``complete`` (every zero of F is
    in an engine box: the box and the exterior are proved), a point outside them without a box
    of its own is no zero (a small ‖F‖) and is left out; the count of those is returned last."""
    points, point_boxes, dropped = [], [], 0
    for index, box in enumerate(boxes):
        inside = found[holder == index]
        points.append(inside[0] if len(inside) else (box[0] + box[1]) / 2)
        point_boxes.append(box)
    for z in found[holder < 0]:
        box = unique_zero_box(q, z) if prove else None
        if box is None and complete:
            dropped += 1
            continue
        points.append(z)
        point_boxes.append(box)
    points = np.array(points).reshape(-1, q.n + q.r)
    desired = [False if box is None else holds_desired(q, *box) for box in point_boxes]
    near = (cq.distance_to_desired(points) <= tol) if len(points) else np.zeros(0, bool)
    near &= np.array([box is None for box in point_boxes], bool)
    return points, point_boxes, desired, near, dropped


def check_critical_set(q, budget, seed, context=None):
    """Ψ_V: every equilibrium of the closed loop inside 𝓔 = {V̇ = 0}, desired vs undesired.

    Search: Levenberg–Marquardt on F(z) = 0 from the local minima of ‖F‖ over the samples,
    from far points (out to ``FAR`` × the box scale) and, for a constructed quadruple, from
    its base's critical points lifted and nudged. The interval engine (Krawczyk branch and
    bound, :mod:`synverify.proof.krawczyk`) encloses every zero of F in the search box or
    leaves undecided boxes; the zeros it encloses join the search's. A zero is desired only
    when its unique-zero box is proved to be a point of 𝒜 (:func:`holds_desired`). *Proved*
    needs every zero enclosed and the exterior zero-free, or an analytic description of
    Ψ_V ∖ 𝒜 (``proofs['critical']``) that the search agrees with; otherwise the points found
    are a lower bound on Ψ_V and the verdict is *inconclusive*, never *passed*. Records the
    outcome as ``context.critical``.
    """
    context = Context() if context is None else context
    with timer() as elapsed:
        cq = q.compiled()
        Z, norm_F = _samples_with_flow_norm(cq, budget, seed)
        starts = [local_minima(Z, norm_F, q, budget.starts * 32) if len(Z) else Z, cq.desired,
                  _far_starts(cq, budget, seed)]
        if q.base is not None:  # the base's critical points, lifted and nudged (see Prop. 1/2 proofs)
            base = base_context(q, budget, seed, context)
            base_points = np.vstack([base.critical.undesired, q.base.compiled().desired])
            starts.append(q.lift_points(base_points) * (1 + 1e-3) + 1e-3)
        starts = np.vstack(starts)
        found = _one_period(q, find_equilibria(cq, starts).reshape(-1, q.n + q.r))
        scale = box_scale(q)
        tol = 1e-6 * scale
        # the interval engine runs where no analytic argument decides Ψ (search first, then proof)
        engine_note = None
        try:
            zeros = None if "critical" in q.proofs else _zeros_in_box(q, budget)
        except NotCompilable as error:
            zeros, engine_note = None, not_applicable(error)
        try:
            outside, outside_note = _zero_free_outside(q, budget, zeros), None
        except NotCompilable as error:
            outside, outside_note = None, not_applicable(error)
        complete = outside is not None and outside.status == "proved"
        boxes = _engine_boxes(q, zeros)
        holder = _holding(q, found, boxes)
        points, point_boxes, desired, near, dropped = _classify(
            q, cq, found, holder, boxes, tol, prove=argument_for(q, "critical") is None, complete=complete)
        shown_desired = np.array([d is True for d in desired], bool)
        undesired = points[~shown_desired & ~near]
        undesired_boxes = [b for b, d, n in zip(point_boxes, shown_desired, near) if not d and not n]
        effort = {"samples": int(len(Z)), "root_finder_starts": int(len(starts)),
                  "region": describe_box(q) + f" and far starts out to radius {FAR * scale:.3g}"}
        method = f"Levenberg–Marquardt on F = 0 from {len(starts)} starts"
        details = {} if engine_note is None else {"interval_engine": engine_note}
        where = psi_box_words(q)
        if zeros is not None:
            method += f"; Krawczyk interval branch and bound ({zeros.arithmetic}) over {where}"
            details["interval_engine"] = {**zeros.summary(), "largest_undecided": _largest(q, zeros.undecided)}
            effort["interval_boxes"] = zeros.boxes
        if outside_note is not None:
            details["interval_engine_outside_box"] = outside_note
        if outside is not None:
            details["interval_engine_outside_box"] = outside.summary()
            effort["interval_boxes"] += outside.boxes
        completeness = (f"completeness proved in {where} (every zero of F there enclosed by "
                        "Krawczyk), not beyond it" if zeros is not None and zeros.complete else
                        "completeness not proved")
        if outside is not None and outside.status != "proved":
            completeness += (f"; outside it {outside.proved_regions} of {outside.regions} regions "
                             "proved zero-free" + (f" ({outside.stopped})" if outside.stopped else ""))
        if zeros is not None and not zeros.complete:
            completeness += (f" (the interval engine left {len(zeros.undecided)} undecided box(es) "
                             f"in {where}: {zeros.stopped or 'depth limit'})")
        found_by_engine = len(boxes) - len(np.unique(holder[holder >= 0]))
        if found_by_engine:
            completeness += f"; {found_by_engine} found only by the interval engine"
        if dropped:
            completeness += (f"; {dropped} root-finder point(s) outside every enclosure left out: F has "
                             "no zero there (the engine and the exterior), ‖F‖ was only small")
        if near.any():
            completeness += (f"; {int(near.sum())} found within {tol:.2g} of 𝒜 but not proved to be "
                             "a point of 𝒜 (no unique-zero enclosure holding it): not counted as desired")
        proof = proof_for(q, "critical", context)
        accepted, argument = None, None  # the argument that proves Ψ, if one does
        unproved = sum(box is None for box in undesired_boxes)
        message = (f"lower bound: {len(undesired) - unproved} undesired and {int(shown_desired.sum())} "
                   f"desired critical point(s) proved (each in a unique-zero Krawczyk box)"
                   + (f", and {unproved} point(s) where ‖F‖ is small but no such box was proved"
                      if unproved else "") + f"; {completeness}")
        if complete and len(Z):
            if len(points) > len(boxes):
                message = ("the root finder found a zero of F (proved in a box of its own) outside "
                           "every enclosure of the interval engine: the search and the engine disagree")
            elif any(d is None for d in desired):
                message = ("a Krawczyk enclosure lies within rounding of a periodic shift of a point "
                           "of 𝒜, or holds a point of 𝒜 where F ≠ 0 (𝒜 given rounded): whether its "
                           "zero is desired is not decided")
            else:
                argument = Argument(True, (
                    f"{len(undesired)} undesired and {int(shown_desired.sum())} desired critical "
                    f"point(s), each in a Krawczyk enclosure (unique zero of F) in {where} "
                    f"({zeros.boxes} boxes, {zeros.arithmetic}), a desired one only where its enclosure holds a "
                    f"point of 𝒜; outside it F ≠ 0 on all {outside.regions} "
                    f"compactified regions ({outside.boxes} boxes, {outside.evaluator})"
                    + (f"; F in {len(zeros.parts)} independent parts ("
                       + " | ".join(", ".join(p["coordinates"]) for p in zeros.parts)
                       + "), each searched and its exterior argued on its own, the enclosures "
                       "combined" if zeros.parts else "")
                    + (f"; {dropped} root-finder point(s) outside every enclosure, where ‖F‖ is "
                       "only small, left out" if dropped else "")), "krawczyk",
                    method=f"Krawczyk interval branch and bound ({zeros.arithmetic}) over {where}; compactified "
                           f"exterior ({outside.evaluator})")
        if not len(Z):
            message = "no point of 𝒳 with a finite flow was found by sampling: the critical set was not searched"
        if proof is not None:
            proved_at = np.array([[float(c.mid()) for c in point] for point in proof.values["points"]])
            proved_at = q.lift_points(proved_at) if len(proved_at) else proved_at.reshape(0, q.n + q.r)
            seen = _match(undesired, proved_at, tol)
            extra = ~_match(proved_at, undesired, tol) if len(undesired) else np.zeros(0, bool)
            if seen.all() and not extra.any():
                argument = accepted = proof
                # the argument lists all of Ψ_V ∖ 𝒜: a zero found next to 𝒜 and not listed is in 𝒜
                desired = [True if n else d for d, n in zip(desired, near)]
                near = np.zeros_like(near)
            else:
                argument = None
                message = (f"the analytic critical set and the search disagree "
                           f"({int((~seen).sum())} proved point(s) not found, {int(extra.sum())} extra)")
        entries = [{"point": named(q, z), "desired": d is True, "V": float(cq.V(z[None])[0]),
                    "mu": float(cq.mu(z[None])[0]), "residual_F": float(np.linalg.norm(cq.F(z[None]))),
                    "enclosed": box is not None, **({"near_desired_unproved": True} if n else {}),
                    **({"desired_undecided": True} if d is None else {})}
                   for z, d, box, n in zip(points, desired, point_boxes, near)]
        details = {"critical_points": entries, **details}
        if argument is not None:  # cross-checked by the search (and an analytic Ψ by the engine's enclosures)
            search = method if accepted is not None else f"Levenberg–Marquardt on F = 0 from {len(starts)} starts"
            result = proved("Ψ", argument, cross_check=search, effort=effort, seconds=elapsed(), details=details)
        else:  # a search is a lower bound on Ψ_V, never all of it
            result = CheckResult("Ψ", Verdict.INCONCLUSIVE, None, None, method, message, effort, elapsed(),
                                 details)
        context.critical = CriticalSet(undesired, result.status, accepted, effort, zeros, undesired_boxes)
        return result


LARGEST_UNDECIDED = 20
"""How many of the engine's undecided boxes Ψ records (the largest): for the terminal and the figure."""


def _largest(q, boxes, count=LARGEST_UNDECIDED):
    """The ``count`` largest boxes (lo, hi) by volume, largest first, as {"lo": …, "hi": …} named
    by coordinate: where a zero of F may still hide."""
    if not boxes:
        return []
    lo, hi = (np.array([box[k] for box in boxes], float) for k in (0, 1))
    volume = np.prod(hi - lo, axis=1)
    order = np.argsort(volume, kind="stable")[::-1][:count]
    return [{"lo": named(q, lo[i]), "hi": named(q, hi[i]), "volume": float(volume[i])} for i in order]


def critical_set(q, budget, seed, context) -> CriticalSet:
    """Ψ of ``q`` from its context, running C3 (for its certificate) and Ψ if not done yet."""
    if context.critical is None:
        from .definition import check_c3

        check_c3(q, budget, seed, context)
        check_critical_set(q, budget, seed, context)
    return context.critical


def base_context(q, budget, seed, context) -> Context:
    """The context of q's base quadruple, with its Ψ (computed once, then shared)."""
    if context.base is None:
        context.base = Context()
    critical_set(q.base, budget, seed, context.base)
    return context.base


def _confirm_gap(cq, z):
    """μ at z by the one-point (``math`` module) evaluator, and ‖F(z)‖ by the same route."""
    V = cq.V_point
    here = V(z)[0]
    others = [V(np.concatenate([z[: cq.q.n], t]))[0] for t in cq.theta_values]
    return here - min(others), float(np.linalg.norm(cq.F_point(z)))


def proved_undesired(q, z, box=None):
    """(lo, hi) of a box proved to hold exactly one critical point, in 𝒳 and not a point of 𝒜,
    around the searched point z (``box`` when Ψ's engine already gave it), or None. Only such a
    point can witness against C4 or Assumption 1: a small ‖F‖ is not a zero."""
    box = unique_zero_box(q, z) if box is None else box
    if box is None:
        return None
    iq = interval_forms(q)
    try:
        inside = _in_X(q, iq, iq.evaluator.box(*box))
    except NotCompilable:  # 𝒳's constraints have no arb enclosure: the box is not shown in 𝒳
        return None
    if not inside or holds_desired(q, *box) is not False:
        return None
    return box


def _in_X(q, iq, box):
    """Whether the zero of Ψ's system in ``box`` lies in 𝒳: h ≥ 0 on the whole box (on a manifold
    e = 0 holds at that zero, a row of the system, so only the inequalities are asked)."""
    if not q.manifold:
        return iq.where(box) == "in"
    return all(iq.evaluator.lower(v) >= 0 for v in iq.constraints(box)[: len(q.domain)])


def _boxes_in_X(q, critical):
    """Whether every undesired box of a proved Ψ lies in 𝒳 (an analytic Ψ's points are its
    argument's): only then is a gap ≤ δ enclosed over them a gap of Ψ_V ∖ 𝒜 — a box that
    straddles ∂𝒳 may hold a zero just outside 𝒳."""
    if critical.proof is not None:
        return True
    iq = interval_forms(q)
    try:
        return all(_in_X(q, iq, iq.evaluator.box(*box)) for box in critical.boxes)
    except NotCompilable:
        return False


def _c4_witness(q, cq, critical):
    """The first undesired point found with μ ≤ δ by the search that is a proved critical point
    with μ ≤ δ enclosed in arb on its box: (z, box, μ enclosure), or None."""
    if not len(critical.undesired):
        return None
    mu = cq.mu(critical.undesired)
    delta = arb(repr(float(q.delta)))
    for i in np.argsort(np.where(np.isfinite(mu), mu, np.inf), kind="stable"):
        if not mu[i] <= q.delta:
            break
        box = proved_undesired(q, critical.undesired[i], critical.boxes[i] if critical.boxes else None)
        if box is None:
            continue
        try:
            enclosure = interval_forms(q).mu(*box)
        except NotCompilable:  # V has no arb enclosure: μ ≤ δ is proved nowhere
            return None
        if enclosure <= delta:  # certain for every point of the ball
            return critical.undesired[i], box, enclosure
    return None


def check_c4(q, budget, seed, context=None):
    """C4: the synergy gap δ_{V,Θ} = inf over Ψ_V ∖ 𝒜 of μ_{V,Θ} exceeds δ (`eqn:mu_V_delta`).

    Uses the points of :func:`check_critical_set` (run first). *Proved*: Ψ_V proved and μ
    enclosed in arb above δ at its every undesired point (:func:`~synverify.checks.lifted.mu_at_points`).
    *Falsified*: a proved undesired critical point (:func:`proved_undesired`) with μ ≤ δ enclosed
    in arb on its box. Otherwise *inconclusive*: over an unproved Ψ the points found are only a
    lower bound, and an empty search never makes C4 hold.
    """
    context = Context() if context is None else context
    with timer() as elapsed:
        cq = q.compiled()
        critical = critical_set(q, budget, seed, context)
        undesired = critical.undesired
        details = {"delta": q.delta}
        if not len(undesired):
            gap, witness, margin = np.inf, None, np.inf
        else:
            mu = cq.mu(undesired)
            worst = int(np.argmin(np.where(np.isfinite(mu), mu, np.inf)))
            gap, witness = float(mu[worst]), undesired[worst]
            margin = gap - q.delta
        details.update(gap=gap, critical_points=[named(q, z) for z in undesired])
        method = "μ_{V,Θ} evaluated at every undesired critical point found"
        proof = proof_for(q, "C4", context)  # μ enclosed at the proved points: None unless Ψ is proved
        if proof is not None:
            details["gap_enclosure"] = proof.values.get("gap")
        against = _c4_witness(q, cq, critical) if np.isfinite(margin) and margin <= 0 else None
        kind = "search"
        if against is not None:
            witness, box, enclosure = against
            mu_again, residual = _confirm_gap(cq, witness)
            details.update(confirmed_mu=mu_again, confirmed_residual_F=residual, witness_box=
                           [np.asarray(box[0]).tolist(), np.asarray(box[1]).tolist()], mu_enclosure=enclosure)
            margin = float(cq.mu(witness[None])[0]) - q.delta
            status = Verdict.FALSIFIED
            message = (f"μ ∈ {enclosure.str(8)} ≤ δ = {q.delta:g} at an undesired critical point: a box "
                       f"proved (Krawczyk, arb) to hold exactly one zero of F, in 𝒳 and off 𝒜 (one-point "
                       f"re-evaluation: μ = {mu_again:.6g}, ‖F‖ = {residual:.2g})")
            method, kind = "Krawczyk enclosure of the critical point and μ enclosed on it (arb)", "krawczyk"
        elif proof is not None and proof.values.get("gap") is not None and \
                proof.values["gap"] <= arb(repr(float(q.delta))) and _boxes_in_X(q, critical):
            status = Verdict.FALSIFIED
            message = (f"{proof.text} ≤ δ = {q.delta:g}: some proved point of Ψ_V ∖ 𝒜 has μ ≤ δ")
            method, kind = f"{proof.method}; cross-check: {method}", proof.kind
        elif np.isfinite(margin) and margin <= 0:
            mu_again, residual = _confirm_gap(cq, witness)
            details.update(confirmed_mu=mu_again, confirmed_residual_F=residual)
            status = Verdict.INCONCLUSIVE
            message = (f"μ = {gap:.6g} ≤ δ at a point the search found (one-point re-evaluation: μ = "
                       f"{mu_again:.6g}, ‖F‖ = {residual:.2g}), but it is no proved witness: no box around it "
                       "was proved to hold exactly one zero of F, in 𝒳 and off 𝒜, with μ ≤ δ "
                       "enclosed in arb on it")
        elif not np.isfinite(gap) and len(undesired):
            status, message = Verdict.INCONCLUSIVE, "μ is not finite at the undesired critical points"
        elif proof is not None and proof.holds:
            return proved("C4", proof, cross_check=method, message=proof.text + f" > δ = {q.delta:g}",
                          margin=None if not np.isfinite(margin) else margin, witness=named(q, witness),
                          effort=critical.effort, seconds=elapsed(), details=details)
        elif proof is not None:
            status = Verdict.INCONCLUSIVE
            message = f"the enclosure {proof.text} does not exceed δ = {q.delta:g}; the search does"
        else:
            status = Verdict.INCONCLUSIVE
            found = (f"gap {gap:.6g} > δ = {q.delta:g} over the {len(undesired)} undesired critical "
                     "point(s) found" if np.isfinite(gap) else "no undesired critical point found")
            message = (f"{found}, but Ψ_V is {critical.status.value}: the points found are a lower "
                       "bound on Ψ_V, so C4 is decided only once Ψ_V is proved")
        return CheckResult("C4", status, None if not np.isfinite(margin) else margin,
                           named(q, witness), method, message, critical.effort, elapsed(), details, kind)


def _a1_witness(base_q, critical, affordable):
    """A proved undesired critical point of the base where ½‖σ(x, θ) − σ(x, θ̄)‖², enclosed in arb
    on its box for the worst θ̄, certainly exceeds ``affordable``: (z, enclosure), or None."""
    for i, z in enumerate(critical.undesired):
        box = proved_undesired(base_q, z, critical.boxes[i] if critical.boxes else None)
        if box is None:
            continue
        try:
            enclosure = sigma_jump_at(base_q, ARB.box(*box))
        except (IntervalUndecided, NotCompilable):
            continue
        if enclosure > affordable:
            return z, enclosure
    return None


def check_a1(q, budget, seed, context=None):
    """Assumption 1 for a constructed quadruple (Prop. 1/2): on its base's Ψ_V ∖ 𝒜,
    max_θ̄ ‖σ(x, θ) − σ(x, θ̄)‖² ≤ 2c_κ, with c_κ small enough for the construction's gap:
    Prop. 1/2 need δ_* ≤ δ − γ_s c_κ, so the design affords c_κ up to (δ − δ_*)/γ_s and the
    margin is that minus the smallest c_κ. The decomposition κ ≡ ς + Υσ it rests on is checked
    first (:func:`~synverify.model.identity.check_identity`).
    """
    from ..model.constructions import GAMMA_S

    context = Context() if context is None else context
    with timer() as elapsed:
        base_q = q.base
        dec = base_q.decomposition
        identity = check_identity(base_q, "κ ≡ ς + Υσ (eqn:kappa_decomp)", base_q.kappa,
                                  dec.varsigma + dec.Upsilon * dec.sigma, identity_points)
        details = {"decomposition": identity.message}
        if identity.status == "fails":
            return CheckResult("A1", Verdict.FALSIFIED, None, identity.witness,
                               "κ and ς + Υσ compared in 40-digit arithmetic (mpmath)",
                               identity.message, {}, elapsed(), details)
        base = base_context(q, budget, seed, context)
        bq = base_q.compiled()
        undesired = base.critical.undesired
        c_kappa, witness = 0.0, None
        if len(undesired):
            here = bq.sigma(undesired)
            jumps = np.stack([((here - bq.sigma(bq.with_theta(undesired, t))) ** 2).sum(axis=1)
                              for t in bq.theta_values], axis=1) / 2
            worst = np.unravel_index(np.argmax(jumps), jumps.shape)
            c_kappa, witness = float(jumps[worst]), undesired[worst[0]]
        gamma_s = q.parameters[GAMMA_S]
        affordable = (base_q.delta - q.delta) / gamma_s
        margin = affordable - c_kappa
        details.update(c_kappa=c_kappa, c_kappa_affordable=affordable)
        proof = proof_for(base_q, "A1", base)  # σ enclosed at the proved points: None unless Ψ is
        method = "σ evaluated at every undesired critical point of the base and every θ̄ ∈ Θ"
        if proof is not None:
            details["c_kappa_enclosure"] = proof.values["c_kappa"]
        falsifier = _a1_witness(base_q, base.critical, affordable) if margin < 0 else None
        kind = "search"
        if proof is not None and proof.values["c_kappa"] > affordable:  # certain in arb
            status = Verdict.FALSIFIED
            message = (f"smallest c_κ ∈ {proof.values['c_kappa'].str(10)} (arb, at the proved critical "
                       f"set) exceeds what the construction affords, (δ − δ_*)/γ_s = {affordable:.6g}")
            method, kind = f"{proof.method}; cross-check: {method}", proof.kind
        elif falsifier is not None:
            witness, enclosure = falsifier
            status = Verdict.FALSIFIED
            message = (f"½‖σ(x, θ) − σ(x, θ̄)‖² ∈ {enclosure.str(8)} at an undesired critical point of "
                       f"the base (a box proved by Krawczyk to hold exactly one zero of F, in 𝒳 and off 𝒜) "
                       f"exceeds what the construction affords, (δ − δ_*)/γ_s = {affordable:.6g}")
            method, kind = "Krawczyk enclosure of the base's critical point and σ enclosed on it (arb)", "krawczyk"
        elif margin < 0:
            status = Verdict.INCONCLUSIVE
            message = (f"c_κ = {c_kappa:.6g} > {affordable:.6g} at a point the search found, but it is not "
                       "a proved critical point of the base (no unique-zero box around it)")
        elif proof is not None and identity.holds and proof.values["c_kappa"] < affordable:
            return proved("A1", proof, cross_check=method, margin=margin, witness=named(base_q, witness),
                          message=f"smallest c_κ ∈ {proof.values['c_kappa'].str(10)} (arb) < {affordable:.6g}",
                          effort=base.critical.effort, seconds=elapsed(), details=details)
        else:
            status = Verdict.INCONCLUSIVE
            message = (f"smallest c_κ = {c_kappa:.6g} ≤ {affordable:.6g} over the critical points found, but "
                       + (f"the base's Ψ_V is {base.critical.status.value}: the points found are a lower "
                          "bound on it" if proof is None else
                          "the enclosure at the proved critical set does not decide")
                       + ("" if identity.holds else f"; {identity.message}"))
        return CheckResult("A1", status, margin, named(base_q, witness), method, message,
                           base.critical.effort, elapsed(), details, kind)

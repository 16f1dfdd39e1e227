"""The critical set Ψ_V (`eqn:def_E`), the synergy gap C4 (`eqn:mu_V_delta`) and Assumption 1."""

from __future__ import annotations

import numpy as np

from ..model.identity import check_identity
from ..proof.engine import interval_forms, require_engine
from ..proof.exterior import exterior_zero_free
from ..proof.forms import ARB, NotCompilable
from .paving import critical_forms, domain_axes, engine_budget, not_applicable
from ..proof.krawczyk import enclose_zeros
from ..search.optimize import find_equilibria
from ..search.sampling import FAR, domain_points, near_boundary_points, radial_points
from ..search.worst import box_scale, describe_box
from .common import named, proof_for, timer
from .context import Context, CriticalSet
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


def _zeros_in_box(q, budget, evaluator=ARB):
    """Krawczyk branch and bound over the search box in ``evaluator`` (None when the budget
    allows no proof): ``proof_boxes`` boxes, the time only a safety cap."""
    if not budget.proof_boxes:
        return None
    require_engine(q)
    iq = interval_forms(q, evaluator)
    G, jac_G, variables = critical_forms(q, evaluator)
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    extra = len(variables) - len(lo)  # Lagrange multipliers: λ = 0 at every critical point
    lo, hi = np.concatenate([lo, -np.ones(extra)]), np.concatenate([hi, np.ones(extra)])
    d = q.n + q.r
    where = iq.where if not extra else (lambda box: iq.where(box[:d]))
    zeros = enclose_zeros(G, jac_G, lo, hi, where=where, evaluator=evaluator, budget=engine_budget(budget),
                          domain_axes=domain_axes(q, variables), smooth=iq.critical_guard)
    if extra:  # back to (x, θ): keep enclosures whose λ may be 0
        zeros.enclosures = [(a[:d], b[:d]) for a, b in zeros.enclosures
                            if np.all(a[d:] <= 0) and np.all(b[d:] >= 0)]
        zeros.undecided = [(a[:d], b[:d]) for a, b in zeros.undecided]
    return zeros


def _zero_free_outside(q, budget, zeros):
    """The compactified exterior argument (None unless the box part is complete)."""
    if zeros is None or not zeros.complete:
        return None
    return exterior_zero_free(q, engine_budget(budget))


def _inside_enclosures(points, zeros):
    """Whether each point lies in one of the Krawczyk enclosures (to 1e-9 relative)."""
    out = np.zeros(len(points), bool)
    for a, b in zeros.enclosures:
        pad = 1e-9 * (1 + np.abs(a) + np.abs(b))
        out |= np.all((points >= a - pad) & (points <= b + pad), axis=1)
    return out


def _enclosed_points(q, cq, zeros):
    """The centres of the zero enclosures that lie in 𝒳 (an enclosure straddling ∂𝒳 counts)."""
    if zeros is None or not zeros.enclosures:
        return np.zeros((0, q.n + q.r))
    iq = interval_forms(q)
    keep = [(a + b) / 2 for a, b in zeros.enclosures if iq.where(iq.evaluator.box(a, b)) != "out"]
    return np.array(keep).reshape(-1, q.n + q.r)


def check_critical_set(q, budget, seed, context=None):
    """Ψ_V: every equilibrium of the closed loop inside 𝓔 = {V̇ = 0}, desired vs undesired.

    Search: Levenberg–Marquardt on F(z) = 0 from the local minima of ‖F‖ over the samples,
    from far points (out to ``FAR`` × the box scale) and, for a constructed quadruple, from
    its base's critical points lifted and nudged. The interval engine (Krawczyk branch and
    bound, :mod:`synverify.proof.krawczyk`) encloses every zero of F in the search box or
    leaves undecided boxes; the zeros it encloses join the search's. Proof
    (``proofs['critical']``): an analytic description of Ψ_V ∖ 𝒜, accepted only if every
    proved point is found and nothing else is. Records the outcome as ``context.critical``.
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
        found = find_equilibria(cq, starts)
        scale = box_scale(q)
        tol = 1e-6 * scale
        # the interval engine runs where no analytic argument decides Ψ (search first, then proof)
        engine_note = None
        try:
            zeros = None if "critical" in q.proofs else _zeros_in_box(q, budget)
        except NotCompilable as error:
            zeros, engine_note = None, not_applicable(error)
        enclosed = _enclosed_points(q, cq, zeros)
        new = ~_match(found, enclosed, tol) if len(enclosed) else np.zeros(0, bool)
        if new.any():  # zeros the root finder missed
            found = np.vstack([found.reshape(-1, q.n + q.r), enclosed[new]])
        desired = cq.distance_to_desired(found) <= tol if len(found) else np.zeros(0, bool)
        undesired = found[~desired]
        effort = {"samples": int(len(Z)), "root_finder_starts": int(len(starts)),
                  "region": describe_box(q) + f" and far starts out to radius {FAR * scale:.3g}"}
        method = f"Levenberg–Marquardt on F = 0 from {len(starts)} starts"
        details = {} if engine_note is None else {"interval_engine": engine_note}
        if zeros is not None:
            method += "; Krawczyk interval branch and bound (arb) over the search box"
            details["interval_engine"] = zeros.summary()
            effort["interval_boxes"] = zeros.boxes
        try:
            outside = _zero_free_outside(q, budget, zeros)
        except NotCompilable as error:
            outside, details["interval_engine_outside_box"] = None, not_applicable(error)
        if outside is not None:
            details["interval_engine_outside_box"] = outside.summary()
            effort["interval_boxes"] += outside.boxes
        completeness = ("completeness proved in the search box (every zero of F there enclosed by "
                        "Krawczyk), not beyond it" if zeros is not None and zeros.complete else
                        "completeness not proved")
        if outside is not None and outside.status != "proved":
            completeness += (f"; outside it {outside.proved_regions} of {outside.regions} regions "
                             "proved zero-free")
        if zeros is not None and not zeros.complete:
            completeness += (f" (the interval engine left {len(zeros.undecided)} undecided box(es) "
                             f"in the search box: {zeros.stopped or 'depth limit'})")
        if new.any():
            completeness += f"; {int(new.sum())} found only by the interval engine"
        proof = proof_for(q, "critical", context)
        accepted = None
        status, message = Verdict.PASSED, (f"{len(undesired)} undesired and {int(desired.sum())} desired "
                                           f"critical point(s) found; {completeness}")
        if zeros is not None:  # the sound method applied and did not decide: no pass
            status = Verdict.INCONCLUSIVE
        if outside is not None and outside.status == "proved":
            if _inside_enclosures(found, zeros).all():
                status = Verdict.PROVED
                message = (f"{len(undesired)} undesired and {int(desired.sum())} desired critical "
                           f"point(s), each in a Krawczyk enclosure (unique zero of F) in the search box "
                           f"({zeros.boxes} boxes, arb); outside the box F ≠ 0 on all {outside.regions} "
                           f"compactified regions ({outside.boxes} boxes, {outside.evaluator})")
                method += f"; compactified exterior ({outside.evaluator})"
            else:
                status = Verdict.INCONCLUSIVE
                message = ("the root finder found an equilibrium outside every Krawczyk enclosure: "
                           "the search and the interval engine disagree")
        if not len(Z):
            status, message = Verdict.INCONCLUSIVE, ("no point of 𝒳 with a finite flow was found by "
                                                     "sampling: the critical set was not searched")
        if proof is not None:
            proved = np.array([[float(c.mid()) for c in point] for point in proof.values["points"]])
            proved = q.lift_points(proved) if len(proved) else proved.reshape(0, q.n + q.r)
            seen = _match(undesired, proved, tol)
            extra = ~_match(proved, undesired, tol) if len(undesired) else np.zeros(0, bool)
            if seen.all() and not extra.any():
                status, message = Verdict.PROVED, proof.argument
                method = f"{proof.method}; cross-check: " + method
                accepted = proof
            else:
                status = Verdict.INCONCLUSIVE
                message = (f"the analytic critical set and the search disagree "
                           f"({int((~seen).sum())} proved point(s) not found, {int(extra.sum())} extra)")
        points = [{"point": named(q, z), "desired": bool(d), "V": float(cq.V(z[None])[0]),
                   "mu": float(cq.mu(z[None])[0]), "residual_F": float(np.linalg.norm(cq.F(z[None])))}
                  for z, d in zip(found, desired)]
        context.critical = CriticalSet(undesired, status, accepted, effort, zeros)
        return CheckResult("Ψ", status, None, None, method, message, effort, elapsed(),
                           {"critical_points": points, **details})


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


def check_c4(q, budget, seed, context=None):
    """C4: the synergy gap δ_{V,Θ} = inf over Ψ_V ∖ 𝒜 of μ_{V,Θ} exceeds δ (`eqn:mu_V_delta`).

    Uses the points of :func:`check_critical_set` (run first); μ enclosed in arb at the proved
    points (:func:`~synverify.checks.lifted.mu_at_points`: an analytic Ψ's or the Krawczyk
    enclosures) upgrades the verdict to proved when Ψ_V was proved. A point with
    μ ≤ δ falsifies only once μ and F = 0 are confirmed by the one-point evaluator.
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
        status = None
        if np.isfinite(margin) and margin <= 0:
            mu_again, residual = _confirm_gap(cq, witness)
            details.update(confirmed_mu=mu_again, confirmed_residual_F=residual)
            if mu_again - q.delta <= 0 and residual <= 1e-8 * (1 + np.linalg.norm(witness)):
                status = Verdict.FALSIFIED
                message = (f"gap {gap:.6g} ≤ δ = {q.delta:g} at an undesired critical point "
                           f"(re-evaluated: μ = {mu_again:.6g}, ‖F‖ = {residual:.2g})")
            else:
                status = Verdict.INCONCLUSIVE
                message = (f"μ = {gap:.6g} ≤ δ at a critical point found, but the re-evaluation gives "
                           f"μ = {mu_again:.6g}, ‖F‖ = {residual:.2g}")
        elif not np.isfinite(gap) and len(undesired):
            status, message = Verdict.INCONCLUSIVE, "μ is not finite at the undesired critical points"
        elif proof is not None and proof.holds:
            status, message = Verdict.PROVED, proof.argument + f" > δ = {q.delta:g}"
            method = "interval arithmetic (arb) at the proved critical set; cross-check: " + method
        elif proof is not None:
            status = Verdict.INCONCLUSIVE
            message = f"the enclosure {proof.argument} does not exceed δ = {q.delta:g}; the search does"
        elif critical.status == Verdict.INCONCLUSIVE:
            status, message = Verdict.INCONCLUSIVE, "the critical set is unresolved"
        else:
            status = Verdict.PASSED
            message = (f"gap {gap:.6g} > δ = {q.delta:g} over the critical points found"
                       if np.isfinite(gap) else "no undesired critical point found by the search")
        return CheckResult("C4", status, None if not np.isfinite(margin) else margin,
                           named(q, witness), method, message, critical.effort, elapsed(), details)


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
                                  dec.varsigma + dec.Upsilon * dec.sigma)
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
        if margin < 0:
            status = Verdict.FALSIFIED
            message = (f"smallest c_κ = {c_kappa:.6g} exceeds what the construction affords, "
                       f"(δ − δ_*)/γ_s = {affordable:.6g}")
        elif proof is not None and identity.holds and proof.values["c_kappa"] < affordable:
            status = Verdict.PROVED
            message = f"smallest c_κ ∈ {proof.values['c_kappa'].str(10)} (arb) < {affordable:.6g}"
            method = "interval arithmetic (arb) at the proved critical set; cross-check: " + method
        elif base.critical.status == Verdict.INCONCLUSIVE:
            status, message = Verdict.INCONCLUSIVE, "the base's critical set is unresolved"
        else:
            status = Verdict.PASSED
            message = (f"smallest c_κ = {c_kappa:.6g} ≤ {affordable:.6g} over the critical points found"
                       + ("" if identity.holds else f"; {identity.message}"))
        return CheckResult("A1", status, margin, named(base_q, witness), method, message,
                           base.critical.effort, elapsed(), details)

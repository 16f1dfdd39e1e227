"""The critical set Ψ_V (`eqn:def_E`), the synergy gap C4 (`eqn:mu_V_delta`) and Assumption 1."""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.spatial import cKDTree

from ..search.sampling import domain_points, near_boundary_points
from ..search.optimize import find_equilibria
from ..search.worst import box_scale, describe_box
from .common import named, proof_for, timer
from .definition import _is_zero
from .result import CheckResult, Verdict

__all__ = ["check_critical_set", "check_c4", "check_a1"]


def _match(points, reference, tol):
    """For each reference point, whether some point lies within tol of it."""
    if not len(points):
        return np.zeros(len(reference), bool)
    dist = np.linalg.norm(reference[:, None, :] - points[None], axis=2)
    return dist.min(axis=1) <= tol


def _local_minima(Z, values, q, count, neighbours=12):
    """Samples whose value is the smallest among their nearest neighbours (box-normalized)."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    tree = cKDTree((Z - lo) / (hi - lo))
    _, index = tree.query((Z - lo) / (hi - lo), k=min(neighbours, len(Z)))
    minima = np.flatnonzero(values <= values[index].min(axis=1))
    return Z[minima[np.argsort(values[minima])][:count]]


def _samples_with_flow_norm(cq, budget, seed):
    """Box samples and a layer next to ∂𝒳 (where barriers act), with ‖F‖ at each (finite only)."""
    Z = np.vstack([domain_points(cq, budget.samples, seed),
                   near_boundary_points(cq, budget.samples // 4, seed + 7, 0.1 * box_scale(cq.q))])
    norm_F = np.linalg.norm(cq.F(Z), axis=1)
    finite = np.isfinite(norm_F)
    return Z[finite], norm_F[finite]


def _base_starts(q, budget, seed):
    cq = q.compiled()
    Z, norm_F = _samples_with_flow_norm(cq, budget, seed)
    return np.vstack([_local_minima(Z, norm_F, q, budget.starts * 32), cq.desired])


def check_critical_set(q, budget, seed, context):
    """Ψ_V: every equilibrium of the closed loop inside 𝓔 = {V̇ = 0}, desired vs undesired.

    Search: Levenberg–Marquardt on F(z) = 0 from the local minima of ‖F‖ over the samples
    (and, for a constructed quadruple, from its base's critical points lifted and nudged). Proof (``proofs['critical']``): an analytic description of Ψ_V ∖ 𝒜,
    accepted only if every proved point is found by the search and nothing else is.
    """
    with timer() as elapsed:
        cq = q.compiled()
        Z, norm_F = _samples_with_flow_norm(cq, budget, seed)
        starts = [_local_minima(Z, norm_F, q, budget.starts * 32), cq.desired]
        if q.base is not None:  # the base's critical points, lifted and nudged (see Prop. 1/2 proofs)
            base_points = find_equilibria(q.base.compiled(), _base_starts(q.base, budget, seed))
            lifted = q.lift_points(base_points) if len(base_points) else np.zeros((0, q.n + q.r))
            starts.append(lifted * (1 + 1e-3) + 1e-3)
        starts = np.vstack(starts)
        found = find_equilibria(cq, starts)
        scale = box_scale(q)
        tol = 1e-6 * scale
        desired = cq.distance_to_desired(found) <= tol if len(found) else np.zeros(0, bool)
        undesired = found[~desired]
        effort = {"samples": int(len(Z)), "root_finder_starts": int(len(starts)),
                  "region": describe_box(q)}
        method = f"Levenberg–Marquardt on F = 0 from {len(starts)} starts"
        proof = proof_for(q, "critical", context)
        context["critical_proof"] = None
        status, message = Verdict.PASSED, (f"{len(undesired)} undesired and {int(desired.sum())} desired "
                                           f"critical point(s) found; completeness not proved")
        if proof is not None:
            proved = np.array([[float(c.mid()) for c in point] for point in proof.values["points"]])
            proved = q.lift_points(proved) if len(proved) else proved.reshape(0, q.n + q.r)
            seen = _match(undesired, proved, tol)
            extra = ~_match(proved, undesired, tol) if len(undesired) else np.zeros(0, bool)
            if seen.all() and not extra.any():
                status, message = Verdict.PROVED, proof.argument
                method = "analytic argument; cross-check: " + method
                context["critical_proof"] = proof
            else:
                status = Verdict.INCONCLUSIVE
                message = (f"the analytic critical set and the search disagree "
                           f"({int((~seen).sum())} proved point(s) not found, {int(extra.sum())} extra)")
        points = [{"point": named(q, z), "desired": bool(d), "V": float(cq.V(z[None])[0]),
                   "mu": float(cq.mu(z[None])[0]), "residual_F": float(np.linalg.norm(cq.F(z[None])))}
                  for z, d in zip(found, desired)]
        context["undesired"] = undesired
        context["critical_status"] = status
        return CheckResult("Ψ", status, None, None, method, message, effort, elapsed(),
                           {"critical_points": points})


def check_c4(q, budget, seed, context):
    """C4: the synergy gap δ_{V,Θ} = inf over Ψ_V ∖ 𝒜 of μ_{V,Θ} exceeds δ (`eqn:mu_V_delta`).

    Uses the points of :func:`check_critical_set` (run first); an interval enclosure of μ
    (``proofs['C4']``) upgrades the verdict to proved when Ψ_V was proved too.
    """
    with timer() as elapsed:
        cq = q.compiled()
        undesired = context["undesired"]
        details = {"delta": q.delta}
        if not len(undesired):
            gap, witness, margin = np.inf, None, np.inf
        else:
            mu = cq.mu(undesired)
            worst = int(np.argmin(mu))
            gap, witness = float(mu[worst]), undesired[worst]
            margin = gap - q.delta
        details.update(gap=gap, critical_points=[named(q, z) for z in undesired])
        method = "μ_{V,Θ} evaluated at every undesired critical point found"
        proof = proof_for(q, "C4", context) if context.get("critical_proof") else None
        if proof is not None:
            details["gap_enclosure"] = proof.values.get("gap")
        if np.isfinite(margin) and margin <= 0:
            status = Verdict.FALSIFIED
            message = f"gap {gap:.6g} ≤ δ = {q.delta:g} at an undesired critical point"
        elif proof is not None and proof.holds:
            status, message = Verdict.PROVED, proof.argument + f" > δ = {q.delta:g}"
            method = "interval arithmetic (arb) at the proved critical set; cross-check: " + method
        elif proof is not None:
            status = Verdict.INCONCLUSIVE
            message = f"the enclosure {proof.argument} does not exceed δ = {q.delta:g}; the search does"
        elif context.get("critical_status") == Verdict.INCONCLUSIVE:
            status, message = Verdict.INCONCLUSIVE, "the critical set is unresolved"
        else:
            status = Verdict.PASSED
            message = (f"gap {gap:.6g} > δ = {q.delta:g} over the critical points found"
                       if np.isfinite(gap) else "no undesired critical point found")
        return CheckResult("C4", status, None if not np.isfinite(margin) else margin,
                           named(q, witness), method, message, {}, elapsed(), details)


def check_a1(q, budget, seed, context, smoothing=None):
    """Assumption 1: max_θ̄ ‖σ(x, θ) − σ(x, θ̄)‖² ≤ 2c_κ on Ψ_V ∖ 𝒜; reports the smallest c_κ.

    ``smoothing = (γ_s, δ_s)`` sets the margin: Prop. 1 needs δ_s ≤ δ − γ_s c_κ, so the
    design affords c_κ up to (δ − δ_s)/γ_s; margin = that − smallest c_κ.
    """
    with timer() as elapsed:
        if q.decomposition is None:
            return CheckResult("A1", Verdict.INCONCLUSIVE, None, None, "—",
                               "the quadruple has no decomposition κ = ς + Υσ", {}, elapsed())
        dec = q.decomposition
        identity, residual = _is_zero_matrix(q.kappa - dec.varsigma - dec.Upsilon * dec.sigma)
        if not identity:
            return CheckResult("A1", Verdict.FALSIFIED, None, None, "symbolic identity (sympy)",
                               f"κ ≠ ς + Υσ (eqn:kappa_decomp): residual {residual}", {}, elapsed())
        cq = q.compiled()
        undesired = context["undesired"]
        c_kappa, witness = 0.0, None
        if len(undesired):
            here = cq.sigma(undesired)
            jumps = np.stack([((here - cq.sigma(cq.with_theta(undesired, t))) ** 2).sum(axis=1)
                              for t in cq.theta_values], axis=1) / 2
            worst = np.unravel_index(np.argmax(jumps), jumps.shape)
            c_kappa, witness = float(jumps[worst]), undesired[worst[0]]
        affordable = None if smoothing is None else (q.delta - smoothing[1]) / smoothing[0]
        margin = None if affordable is None else affordable - c_kappa
        details = {"c_kappa": c_kappa, "c_kappa_affordable": affordable}
        proof = proof_for(q, "A1", context) if context.get("critical_proof") else None
        method = "σ evaluated at every undesired critical point and every θ̄ ∈ Θ; κ ≡ ς + Υσ verified (sympy)"
        if proof is not None:
            details["c_kappa_enclosure"] = proof.values["c_kappa"]
        if margin is not None and margin < 0:
            status = Verdict.FALSIFIED
            message = (f"smallest c_κ = {c_kappa:.6g} exceeds what (γ_s, δ_s) afford, "
                       f"(δ − δ_s)/γ_s = {affordable:.6g}")
        elif proof is not None and (affordable is None or proof.values["c_kappa"] < affordable):
            status = Verdict.PROVED
            message = f"smallest c_κ ∈ {proof.values['c_kappa'].str(10)} (arb)"
            method = "interval arithmetic (arb) at the proved critical set; cross-check: " + method
        elif context.get("critical_status") == Verdict.INCONCLUSIVE:
            status, message = Verdict.INCONCLUSIVE, "the critical set is unresolved"
        else:
            status, message = Verdict.PASSED, f"smallest c_κ = {c_kappa:.6g} over the critical points found"
        return CheckResult("A1", status, margin, named(q, witness), method, message, {}, elapsed(),
                           details)


def _is_zero_matrix(M):
    for entry in M:
        ok, residual = _is_zero(sp.sympify(entry))
        if not ok:
            return False, residual
    return True, "0"

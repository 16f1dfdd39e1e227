"""Definition 1, conditions C1 (compact sublevel sets), C2 (positive definite), C3 (V̇ ≤ 0)."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..model.domain import bounded_x_box
from ..proof.factored import not_closed
from ..search.convex import fit_growth_bound
from ..search.sampling import FAR, domain_points, radial_points
from ..search.worst import box_scale, describe_box, worst_case
from .common import named, timer
from .engines import run_engines
from .kernel import decide, proved
from .lifted import proof_for
from .result import CheckResult, Verdict

__all__ = ["check_c1", "check_c2", "check_c3"]


def check_c1(q, budget, seed, context=None):
    """C1: every sublevel set {V ≤ c} is compact.

    A growth bound V ≥ α‖z − z_𝒜‖² − β is fitted as an LP (cvxpy/Clarabel) on one half of the
    samples (box and radial, out to ``FAR`` × the box scale; only along the coordinates 𝒳
    leaves unbounded) and checked on the other half: a search result, never a verdict on its
    own (C1 claims every sublevel set). *Proved* needs an analytic argument (``proofs['C1']``) or
    the compactified exterior (:func:`_growth_by_engine`); otherwise *inconclusive*.
    """
    with timer() as elapsed:
        cq = q.compiled()
        scale = box_scale(q)
        Z = np.vstack([domain_points(cq, budget.samples, seed),
                       radial_points(cq, budget.radial, seed + 1, scale, FAR * scale)])
        with np.errstate(all="ignore"):
            V = cq.V(Z)
        finite = np.isfinite(V)
        region = describe_box(q) + f" plus radial points out to radius {FAR * scale:.3g}"
        bounded = bounded_x_box(q)
        if bounded is not None:
            region += " (the x-part of 𝒳 is bounded, so only θ and free coordinates go far)"
        effort = {"samples": int(finite.sum()), "non_finite_in_domain": int((~finite).sum()),
                  "region": region}
        if not finite.any():
            return CheckResult("C1", Verdict.INCONCLUSIVE, None, None, "sampling of 𝒳",
                               "no point of 𝒳 with a finite V was found by sampling the box (𝒳 may have "
                               "an empty interior, e.g. a curve written as two inequalities)", effort,
                               elapsed())
        if not finite.all():
            bad = Z[~finite][0]
            return CheckResult("C1", Verdict.INCONCLUSIVE, None, named(q, bad), "sampling of 𝒳",
                               f"V is not finite at {int((~finite).sum())} sampled point(s) of 𝒳, e.g. "
                               f"{named(q, bad)}", effort, elapsed())
        r2 = cq.distance_to_desired(Z) ** 2
        # a random half to fit, the other half to check: Sobol points taken by parity would put
        # each half in one half of the box along some coordinate
        order = np.random.default_rng(seed).permutation(len(V))
        fit, fresh = order[: len(V) // 2], order[len(V) // 2:]
        alpha, beta, lp_status = fit_growth_bound(V[fit], r2[fit], scale)
        # the fit half's α is an infimum over the directions it sampled; a fresh direction may
        # be slightly worse, so claim 10 % less growth, recompute β exactly on the fit half and
        # allow 10 % more β on the fresh half (samples near the fit half's worst point)
        alpha = alpha * 0.9
        if np.isfinite(alpha):
            beta = 1.1 * max(0.0, float(np.max(alpha * r2[fit] - V[fit]))) + 1e-9
        tol = 1e-9 * (1 + np.abs(V))
        fitted = bool(np.isfinite(alpha))
        slack = V - (alpha * r2 - beta) if fitted else V
        violations = int(np.sum(slack[fresh] < -tol[fresh])) if fitted else -1
        tight = int(np.argmin(slack))
        radius = float(np.sqrt(r2.max()))
        method = (f"LP growth fit (cvxpy/Clarabel, status {lp_status}) on {len(V[fit])} points, "
                  f"checked on {len(V[fresh])} fresh points up to radius {radius:.3g}")
        details = {"alpha": alpha, "beta": beta, "solver_status": lp_status,
                   "fresh_violations": violations, "sampled_radius": radius,
                   "bounded_x_box": None if bounded is None else bounded.tolist()}
        proof = proof_for(q, "C1", context)
        argument = None
        if proof is not None and proof.holds:
            a, b = proof.values.get("alpha"), proof.values.get("beta")
            if a is not None and np.any(V < a * r2 - b - tol):
                status, message = Verdict.INCONCLUSIVE, "the analytic bound is contradicted by samples"
                method = f"{proof.method}; cross-check: " + method
            else:
                argument = proof
            details.update(analytic_alpha=a, analytic_beta=b)
        elif lp_status == "optimal" and alpha > 1e-9 and violations == 0:
            # a bound fitted on samples says nothing where they did not go (a valley to infinity)
            status = Verdict.INCONCLUSIVE
            message = (f"V ≥ {alpha:.4g}‖z − z_𝒜‖² − {beta:.4g} on every sample up to radius "
                       f"{radius:.3g}: a growth bound fitted by search, which covers only the samples "
                       "(C1 claims every sublevel set); the compactified exterior argument would decide")
            details["search_growth_bound"] = True
        else:
            shell = r2 >= np.quantile(r2, 0.99)
            level = float(V[shell].min())
            status = Verdict.INCONCLUSIVE
            message = (f"no quadratic lower bound α‖z − z_𝒜‖² − β fits every sample (LP status {lp_status}, "
                       f"{max(violations, 0)} fresh sample(s) below it); the smallest V sampled beyond radius "
                       f"{np.sqrt(np.quantile(r2, 0.99)):.3g} is {level:.4g}: sampling neither shows nor "
                       "rules out an unbounded sublevel set")
            details["unbounded_level"] = level
        if proof is not None and not proof.holds:
            details["argument"] = proof.text
        engine_may_help = "search_growth_bound" in details or "unbounded_level" in details
        open_sets = not_closed(q) if engine_may_help else None
        if open_sets is not None:
            details["not_closed"] = open_sets
            message += f", but no engine argues C1 here: {open_sets}"
        elif (proof is None or not proof.holds) and engine_may_help:
            argument = run_engines("C1", q, budget, details)
            message += _growth_left(details) if argument is None else ""
        margin, witness = alpha if fitted else None, named(q, Z[tight])
        if argument is not None:
            return proved("C1", argument, cross_check=method, margin=margin, witness=witness, effort=effort,
                          seconds=elapsed(), details=details)
        return CheckResult("C1", status, margin, witness, method, message, effort, elapsed(), details)


def _growth_left(details) -> str:
    """What C1's exterior argument left, for an inconclusive message ('' if it did not run)."""
    outside = details.get("interval_engine_outside_box")
    if outside is None or "unbounded_level" in details:
        return ""
    if "reason" in outside:
        return f" (it does not apply here: {outside['reason']})"
    flat = sorted(region for region, k in (outside.get("scaling_powers") or {}).items() if k < 1)
    if outside["status"] == "proved":  # V > 0 beyond the box, but not shown to grow
        where = f"with k = 0 on {', '.join(map(str, flat[:4]))}" if flat else "but no region with k ≥ 1"
        return f"; it did not: tᵏV > 0 on every compactified region, {where} (V not shown to grow there)"
    return (f"; it did not: {outside['regions'] - outside['regions_proved']} of {outside['regions']} "
            "compactified regions undecided" + (f" ({outside['stopped']})" if outside.get("stopped") else ""))


def check_c2(q, budget, seed, context=None):
    """C2: V positive definite w.r.t. 𝒜: V = 0 on 𝒜 and V > 0 elsewhere.

    The margin is min V/‖z − z_𝒜‖² over the samples, including a cloud of points at
    log-uniform distances 10⁻⁶…1 × scale from 𝒜; the region searched excludes the ball of
    radius 10⁻⁷ × scale around 𝒜, where V underflows and proves nothing either way. A
    witness is re-evaluated by the one-point (``math`` module) evaluator of V. Proof: an
    analytic argument; else, for a polynomial V, an SOS certificate V − ε·Π_a‖z − a‖² =
    σ₀ + Σ sᵢhᵢ (:func:`~synverify.proof.sos.sos_positive_definite`); else the interval engine.
    """
    with timer() as elapsed:
        cq = q.compiled()
        at_A = np.array([cq.V_point(z)[0] for z in cq.desired])  # one-point evaluator
        tol = 1e-12 * (1 + np.abs(cq.desired).max())
        if not np.all(np.isfinite(at_A)):
            bad = int(np.argmin(np.isfinite(at_A)))
            return CheckResult("C2", Verdict.INCONCLUSIVE, None, named(q, cq.desired[bad]),
                               "evaluation at the points of 𝒜", "V is not finite at a point of 𝒜: "
                               "C2 is undefined there", {"region": "the points of 𝒜"}, elapsed())
        if np.any(np.abs(at_A) > tol):
            bad = int(np.argmax(np.abs(at_A)))
            again = float(cq.V(cq.desired[bad][None])[0])
            status = Verdict.FALSIFIED if abs(again) > tol else Verdict.INCONCLUSIVE
            return CheckResult("C2", status, -float(abs(at_A[bad])), named(q, cq.desired[bad]),
                               "evaluation at the points of 𝒜 (one-point and vectorized evaluators)",
                               f"V = {at_A[bad]:.6g} ≠ 0 on 𝒜 (again: {again:.6g})",
                               {"region": "the points of 𝒜"}, elapsed(), {"confirmed_margin": -abs(again)})
        rng = np.random.default_rng(seed)
        scale = box_scale(q)
        dirs = rng.normal(size=(budget.radial, q.n + q.r))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        radii = scale * np.exp(rng.uniform(np.log(1e-6), 0, size=len(dirs)))
        near = cq.desired[rng.integers(len(cq.desired), size=len(dirs))] + dirs * radii[:, None]

        def margin(Z):
            with np.errstate(all="ignore"):
                return cq.V(Z) / cq.distance_to_desired(Z) ** 2

        def confirm(z):
            return float(cq.V_point(z)[0] / cq.distance_to_desired(z[None])[0] ** 2)

        outside_ball = lambda Z: cq.distance_to_desired(Z) >= 1e-7 * scale
        worst = worst_case(margin, cq, budget, seed, "C2", extra=near, keep=outside_ball)
        zero = _zero_off_desired(q, cq, budget, seed, scale)
        if zero is not None:
            return dataclasses.replace(zero, seconds=elapsed())
        details = {}
        argument = run_engines("C2", q, budget, details, proof_for(q, "C2", context))
        paving = details.get("interval_engine")
        undecided = argument is None or not (argument.holds or argument.witness is not None)
        if paving is not None and "reason" not in paving and undecided:
            worst = dataclasses.replace(worst, uncovered=_positivity_left(paving))
        # V > 0 is strict: a margin of exactly 0 off 𝒜 already violates it (tol < 0)
        return decide("C2", q, worst, confirm=confirm, tol=-np.finfo(float).tiny,
                      method="sampling + Nelder–Mead + hypothesis target() on V/‖z − z_𝒜‖²",
                      holds_message=f"V ≥ {worst.value:.4g}‖z − z_𝒜‖² off a 1e-7 ball around 𝒜",
                      argument=argument, details=details, seconds=elapsed())


def _zero_off_desired(q, cq, budget, seed, scale):
    """A zero of V away from 𝒜 (V periodic in a coordinate not declared periodic, a second
    minimum at level 0): floats never land on it, so minimize V itself off a ball around 𝒜 and,
    where V ≈ 0, snap the point to a closed form (rationals and π) and evaluate V there exactly
    (sympy, then 50-digit mpmath). Returns a CheckResult (falsified, or inconclusive for an
    unconfirmed near-zero), or None when V stays clearly positive."""
    import mpmath
    import sympy as sp

    from ..search.optimize import refine_minimum

    far = lambda Z: cq.distance_to_desired(Z) >= 1e-2 * scale
    Z = domain_points(cq, budget.samples, seed + 13)
    Z = Z[far(Z)] if len(Z) else Z
    with np.errstate(all="ignore"):
        V = cq.V(Z) if len(Z) else np.zeros(0)
    finite = np.isfinite(V)
    if not finite.any():
        return None
    typical = float(np.median(np.abs(V[finite]))) + 1.0
    order = np.argsort(np.where(finite, V, np.inf))[: budget.starts]
    z, v, _ = refine_minimum(cq.V, Z[order], cq, keep=far)
    if not np.isfinite(v) or abs(v) > 1e-9 * typical:
        return None  # clearly positive, or clearly negative (the ratio search falsifies that)
    exact = [sp.Integer(0) if abs(c) < 1e-6 else sp.nsimplify(float(c), [sp.pi], tolerance=1e-7,
                                                               rational=False) for c in z]
    values = {**{s: sp.nsimplify(val) for s, val in q.parameters.items()}, **dict(zip(q.coordinates, exact))}
    at = sp.sympify(q.V).subs(values)
    with mpmath.workdps(50):
        level = sp.N(at, 50)
    effort = {"samples": int(finite.sum()), "optimizer_starts": len(order),
              "region": describe_box(q) + " off a 1e-2 ball around 𝒜 (a zero of V)"}
    witness = named(q, np.array([float(e) for e in exact]))
    if level.is_number and level.is_real and (sp.simplify(at) == 0 or abs(float(level)) < 1e-40):
        return CheckResult("C2", Verdict.FALSIFIED, 0.0, witness,
                           "minimum of V off 𝒜, snapped to a closed form and evaluated exactly",
                           f"V = 0 at {', '.join(f'{c} = {e}' for c, e in zip(q.coordinates, exact))}, "
                           f"a point at distance {float(cq.distance_to_desired(z[None])[0]):.4g} from 𝒜 "
                           "(if a coordinate is an angle, declare it periodic)", effort, 0.0,
                           {"confirmed_margin": 0.0, "exact_witness": [str(e) for e in exact]})
    return CheckResult("C2", Verdict.INCONCLUSIVE, float(v), named(q, z),
                       "minimum of V off 𝒜", f"V = {v:.3g} ≈ 0 at a point at distance "
                       f"{float(cq.distance_to_desired(z[None])[0]):.4g} from 𝒜: perhaps a zero of V "
                       "off 𝒜, not confirmed exactly", effort, 0.0)


def check_c3(q, budget, seed, context=None):
    """C3: ⟨∇V, f_c + g_c κ⟩ ≤ 0 on 𝒳 × ℝʳ (`eqn:prop_kappa`).

    Proof: the dissipation certificate, verified symbolically for every parameter value; else,
    for a polynomial V̇, an SOS certificate −V̇ = σ₀ + Σ sᵢhᵢ validated in exact rationals
    (:func:`~synverify.proof.sos.sos_nonincreasing`); else the interval engine. Search: the largest V̇/(1 + ‖∇V‖‖F‖) found; a positive witness is confirmed independently
    by a central difference of V along the flow.
    """
    with timer() as elapsed:
        cq = q.compiled()

        def scale(Z):
            return 1 + np.linalg.norm(cq.grad_V(Z), axis=1) * np.linalg.norm(cq.F(Z), axis=1)

        def margin(Z):
            with np.errstate(all="ignore"):
                return -cq.V_dot(Z) / scale(Z)

        worst = worst_case(margin, cq, budget, seed, "C3")
        details = {}
        argument = run_engines("C3", q, budget, details)
        if context is not None:  # 𝓔 = {w = 0} for Ψ needs Q ≺ 0
            context.certificate = bool(argument is not None and argument.kind == "dissipation"
                                       and argument.values["definite"])
        paving = details.get("interval_engine")
        if paving is not None and "reason" not in paving:
            worst = dataclasses.replace(worst, uncovered=_undecided(paving, "V̇ ≤ 0"))
        if worst.point is not None:
            details["max_V_dot"] = float(cq.V_dot(worst.point[None])[0]) + 0.0  # −0 → 0
        return decide("C3", q, worst, confirm=lambda z: -_flow_difference(cq, z) / scale(z[None])[0],
                      tol=1e-9, method="sampling + Nelder–Mead + hypothesis target() on −V̇/(1 + ‖∇V‖‖F‖)",
                      holds_message=f"max V̇ found {details.get('max_V_dot', 0):.4g} ≤ 0",
                      argument=argument, details=details, seconds=elapsed())


def _positivity_left(details) -> str:
    """What the three positivity arguments of C2 left undecided."""
    left = []
    if any(b is None for b in details["local"]):
        left.append("no local argument at a point of 𝒜 (V or ∇V not exactly 0 there, or no "
                    "positive definite Hessian box)")
    if details["box"]["status"] != "proved":
        left.append(_undecided(details["box"], "V > 0"))
    if details["outside_box"]["status"] != "proved":
        undecided = details["outside_box"]["regions"] - details["outside_box"]["regions_proved"]
        stopped = details["outside_box"].get("stopped")
        left.append(f"{undecided} of {details['outside_box']['regions']} regions outside the search "
                    "box undecided" + (f" ({stopped})" if stopped else ""))
    return "; ".join(left)


def _undecided(paving, what) -> str:
    """What a paving left for the claim: its undecided boxes, or everything beyond the box."""
    if paving["status"] == "proved":
        return f"{what} is proved on the search box by the interval engine, but not beyond it"
    volume = paving["volume"]
    total = sum(volume.values()) or 1.0
    return (f"the interval engine could not decide {what} on {paving['boxes']['undecided']} box(es), "
            f"{volume['undecided'] / total:.3g} of the search box's volume "
            f"({paving.get('stopped') or 'depth limit, next to the zero set'})")


def _flow_difference(cq, z, step=1e-6):
    """dV/dt along F by a central difference of V, independent of the symbolic gradient; the
    step is relative to ‖z‖ so that z ± hF differ from z in floating point far out."""
    F = cq.F(z[None])[0]
    h = step * max(1.0, float(np.linalg.norm(z))) / max(1.0, float(np.linalg.norm(F)))
    return float((cq.V((z + h * F)[None])[0] - cq.V((z - h * F)[None])[0]) / (2 * h))

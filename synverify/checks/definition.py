"""Definition 1, conditions C1 (compact sublevel sets), C2 (positive definite), C3 (V̇ ≤ 0)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from ..search.convex import fit_growth_bound
from ..search.sampling import domain_points, radial_points
from ..search.worst import box_scale, describe_box, worst_case
from .common import named, proof_for, timer
from .result import CheckResult, Verdict

__all__ = ["check_c1", "check_c2", "check_c3", "verify_dissipation"]


def check_c1(q, budget, seed, context):
    """C1: every sublevel set {V ≤ c} is compact.

    A growth bound V ≥ α‖z − z_𝒜‖² − β is fitted as an LP (cvxpy/Clarabel) on one half of the
    samples (box and radial, out to 10⁶ × the box scale) and checked on the other half.
    Beyond the sampled radius only an analytic argument (``proofs['C1']``) can speak.
    """
    with timer() as elapsed:
        cq = q.compiled()
        scale = box_scale(q)
        Z = np.vstack([domain_points(cq, budget.samples, seed),
                       radial_points(cq, budget.radial, seed + 1, scale, 1e6 * scale)])
        V = cq.V(Z)
        keep = np.isfinite(V)
        Z, V = Z[keep], V[keep]
        r2 = cq.distance_to_desired(Z) ** 2
        fit, fresh = slice(0, None, 2), slice(1, None, 2)
        alpha, beta, status = fit_growth_bound(V[fit], r2[fit], scale)
        slack = V - (alpha * r2 - beta)
        tol = 1e-9 * (1 + np.abs(V))
        violations = int(np.sum(slack[fresh] < -tol[fresh])) if np.isfinite(alpha) else -1
        tight = int(np.argmin(slack)) if np.isfinite(alpha) else int(np.argmin(V))
        radius = float(np.sqrt(r2.max()))
        method = (f"LP growth fit (cvxpy/Clarabel, status {status}) on {len(V[fit])} points, "
                  f"checked on {len(V[fresh])} fresh points up to radius {radius:.3g}")
        details = {"alpha": alpha, "beta": beta, "solver_status": status,
                   "fresh_violations": violations, "sampled_radius": radius}
        proof = proof_for(q, "C1", context)
        if proof is not None and proof.holds:
            a, b = proof.values.get("alpha"), proof.values.get("beta")
            if a is not None and np.any(V < a * r2 - b - tol):
                status, message = Verdict.INCONCLUSIVE, "the analytic bound is contradicted by samples"
            else:
                status, message = Verdict.PROVED, proof.argument
            method = "analytic argument; cross-check: " + method
            details.update(analytic_alpha=a, analytic_beta=b)
        elif status == "optimal" and alpha > 1e-9 and violations == 0:
            status = Verdict.PASSED
            message = (f"V ≥ {alpha:.4g}‖z − z_𝒜‖² − {beta:.4g} on every sample up to radius "
                       f"{radius:.3g}; beyond that radius nothing is claimed")
        else:
            shell = r2 >= np.quantile(r2, 0.99)
            level = float(V[shell].min())
            status = Verdict.INCONCLUSIVE
            message = (f"no quadratic growth found: V stays ≤ {level:.4g} at radius "
                       f"≥ {np.sqrt(np.quantile(r2, 0.99)):.3g}, so {{V ≤ {level:.4g}}} may be unbounded")
            details["unbounded_level"] = level
        return CheckResult("C1", status, alpha if np.isfinite(alpha) else None, named(q, Z[tight]),
                           method, message, {"samples": int(len(V)), "region": describe_box(q)
                                             + " plus radial points"}, elapsed(), details)


def check_c2(q, budget, seed, context):
    """C2: V positive definite w.r.t. 𝒜: V = 0 on 𝒜 and V > 0 elsewhere.

    The margin is min V/‖z − z_𝒜‖² over the samples, including a cloud of points at
    log-uniform distances 10⁻⁶…1 × scale from 𝒜; the region searched excludes the ball of
    radius 10⁻⁷ × scale around 𝒜, where V underflows and proves nothing either way.
    """
    with timer() as elapsed:
        cq = q.compiled()
        at_A = cq.V(cq.desired)
        tol = 1e-12 * (1 + np.abs(cq.desired).max())
        if not np.all(np.isfinite(at_A)) or np.any(np.abs(at_A) > tol):
            bad = int(np.argmax(np.where(np.isfinite(at_A), np.abs(at_A), np.inf)))
            return CheckResult("C2", Verdict.FALSIFIED, -float(abs(at_A[bad])), named(q, cq.desired[bad]),
                               "evaluation at the points of 𝒜", f"V = {at_A[bad]:.6g} ≠ 0 on 𝒜",
                               {}, elapsed())
        rng = np.random.default_rng(seed)
        scale = box_scale(q)
        dirs = rng.normal(size=(budget.radial, q.n + q.r))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        radii = scale * np.exp(rng.uniform(np.log(1e-6), 0, size=len(dirs)))
        near = cq.desired[rng.integers(len(cq.desired), size=len(dirs))] + dirs * radii[:, None]

        def margin(Z):
            with np.errstate(all="ignore"):
                return cq.V(Z) / cq.distance_to_desired(Z) ** 2

        outside_ball = lambda Z: cq.distance_to_desired(Z) >= 1e-7 * scale
        worst = worst_case(margin, cq, budget, seed, "C2", extra=near, keep=outside_ball)
        method = "sampling + Nelder–Mead + hypothesis target() on V/‖z − z_𝒜‖²"
        proof = proof_for(q, "C2", context)
        if worst.point is None:
            status, message = Verdict.INCONCLUSIVE, "no finite sample of V in 𝒳"
        elif worst.non_finite is not None:
            status, message = Verdict.INCONCLUSIVE, _undefined_message("V", q, worst)
        elif worst.value <= 0:
            status, message = Verdict.FALSIFIED, f"V = {cq.V(worst.point[None])[0]:.6g} ≤ 0 off 𝒜"
        elif proof is not None and proof.holds:
            status, message, method = Verdict.PROVED, proof.argument, "analytic argument; cross-check: " + method
        else:
            status = Verdict.PASSED
            message = f"V ≥ {worst.value:.4g}‖z − z_𝒜‖² on every point searched"
        return CheckResult("C2", status, worst.value, named(q, worst.point), method, message,
                           worst.effort, elapsed())


def _opaque(expr):
    """Replace Piecewise and fractional powers by fresh symbols (sound for proving ≡ 0)."""
    expr = expr.xreplace({a: sp.Dummy() for a in expr.atoms(sp.Piecewise)})
    return expr.xreplace({a: sp.Dummy() for a in expr.atoms(sp.Pow) if not a.exp.is_Integer})


def _is_zero(expr):
    """Sound zero test: expand with opaque atoms, then reduce modulo sin² + cos² = 1."""
    expr = _opaque(expr)
    angles = {a.args[0] for a in expr.atoms(sp.sin, sp.cos)}
    pairs = [(sp.Dummy(), sp.Dummy(), a) for a in angles]
    expr = sp.expand(expr.xreplace({f(a): v for s_, c_, a in pairs for f, v in ((sp.sin, s_), (sp.cos, c_))}))
    for s_, c_, _ in pairs:
        expr = sp.expand(expr.subs(s_ ** 2, 1 - c_ ** 2))
    if expr == 0:
        return True, "0"
    if pairs:
        gens = [v for s_, c_, _ in pairs for v in (s_, c_)]
        poly = sp.Poly(expr, *gens)
        for s_, c_, _ in pairs:
            poly = sp.rem(poly, sp.Poly(s_ ** 2 + c_ ** 2 - 1, *gens))
        if poly.is_zero:
            return True, "0"
    return False, str(expr)[:200]


@lru_cache(maxsize=None)
def _dissipation_identity(q):
    """(identity holds, residual text): V̇ − wᵀQw reduces to 0 symbolically, Q state-free."""
    diss = q.dissipation
    if diss.Q.free_symbols & set(q.coordinates):
        return False, "Q depends on the state; only constant Q is accepted"
    return _is_zero(q.V_dot - (diss.w.T * diss.Q * diss.w)[0, 0])


def verify_dissipation(q):
    """Is the certificate V̇ ≡ wᵀQw, Q ≺ 0 valid? Returns (valid, negative definite, message)."""
    if q.dissipation is None:
        return False, False, "no dissipation certificate"
    holds, residual = _dissipation_identity(q)
    if not holds:
        return False, False, f"V̇ − wᵀQw does not simplify to 0 (residual {residual} …)"
    Q = np.array(q.dissipation.Q.subs(q.parameters), dtype=float)
    eig = np.linalg.eigvalsh((Q + Q.T) / 2)
    if eig.max() > 0:
        return False, False, f"Q has a positive eigenvalue {eig.max():.3g}"
    return True, bool(eig.max() < 0), f"V̇ ≡ wᵀQw verified symbolically, eig(Q) ≤ {eig.max():.3g}"


def check_c3(q, budget, seed, context):
    """C3: ⟨∇V, f_c + g_c κ⟩ ≤ 0 on 𝒳 × ℝʳ (`eqn:prop_kappa`).

    Proof: the dissipation certificate, verified symbolically for every parameter value.
    Search: the largest V̇/(1 + ‖∇V‖‖F‖) found; a positive witness is confirmed independently
    by a central difference of V along the flow.
    """
    with timer() as elapsed:
        cq = q.compiled()

        def margin(Z):
            scale = 1 + np.linalg.norm(cq.grad_V(Z), axis=1) * np.linalg.norm(cq.F(Z), axis=1)
            return -cq.V_dot(Z) / scale

        worst = worst_case(margin, cq, budget, seed, "C3")
        valid, definite, cert_message = verify_dissipation(q)
        context["C3_certificate"] = valid and definite
        method = "sampling + Nelder–Mead + hypothesis target() on −V̇/(1 + ‖∇V‖‖F‖)"
        details = {"certificate": cert_message}
        if worst.point is None or worst.non_finite is not None:
            message = "no finite sample" if worst.point is None else _undefined_message("V̇", q, worst)
            return CheckResult("C3", Verdict.INCONCLUSIVE, None, named(q, worst.non_finite), method,
                               message, worst.effort, elapsed(), details)
        z = worst.point
        v_dot = float(cq.V_dot(z[None])[0]) + 0.0  # + 0.0 turns −0 into 0
        details["max_V_dot"] = v_dot
        if worst.value < -1e-9:
            confirmed = _flow_difference(cq, z)
            details["V_dot_by_finite_difference"] = confirmed
            if confirmed > 0:
                status = Verdict.INCONCLUSIVE if valid else Verdict.FALSIFIED
                message = (f"V̇ = {v_dot:.6g} > 0 (finite difference along the flow: {confirmed:.6g})"
                           + (" — contradicts the certificate" if valid else ""))
                return CheckResult("C3", status, -v_dot, named(q, z), method, message, worst.effort,
                                   elapsed(), details)
            if not valid:  # the symbolic V̇ says > 0, the independent difference does not: undecided
                return CheckResult("C3", Verdict.INCONCLUSIVE, -v_dot, named(q, z), method,
                                   f"V̇ = {v_dot:.6g} > 0 by the model but {confirmed:.6g} by a finite "
                                   "difference along the flow: rounding decides, not the search",
                                   worst.effort, elapsed(), details)
        if valid:
            return CheckResult("C3", Verdict.PROVED, 0.0 - v_dot, named(q, z),
                               "dissipation certificate (sympy); cross-check: " + method,
                               cert_message, worst.effort, elapsed(), details)
        return CheckResult("C3", Verdict.PASSED, 0.0 - v_dot, named(q, z), method,
                           f"max V̇ found {v_dot:.4g} ≤ 0 ({cert_message})", worst.effort, elapsed(),
                           details)


def _undefined_message(what, q, worst):
    return (f"{what} is not finite at {worst.effort['non_finite_in_domain']} sampled points of 𝒳, "
            f"e.g. {named(q, worst.non_finite)}: the condition is undefined there")


def _flow_difference(cq, z, step=1e-6):
    """dV/dt along F by a central difference of V, independent of the symbolic gradient."""
    F = cq.F(z[None])[0]
    h = step / max(1.0, float(np.linalg.norm(F)))
    return float((cq.V((z + h * F)[None])[0] - cq.V((z - h * F)[None])[0]) / (2 * h))

"""T: the tangent-cone hypothesis f + gκ ∈ T_𝒳(x) of Theorems 1–3 (forward invariance of 𝒳).

For 𝒳 = {h ≥ 0} with ∇h ≠ 0 on ∂𝒳, T_𝒳(x) at a boundary point is the half-space
{v : ∇h·v ≥ 0} (Nagumo). The theorem quantifies over every value of the coordinates that 𝒳
does not constrain (θ for Thm 1, θ and η for Thm 2, θ, η and u for Thm 3), so the check
searches those over the box *and* along rays out to 10⁶ × the box scale.
"""

from __future__ import annotations

import numpy as np

from ..search.optimize import refine_minimum
from ..search.sampling import boundary_points
from ..search.worst import box_scale
from .common import named, proof_for, timer
from .result import CheckResult, Verdict

__all__ = ["check_tangent", "normal_velocity"]


def normal_velocity(cq, Z, index):
    """∇h_index·ẋ / ‖∇h_index‖ at each point: the speed into 𝒳 (< 0 leaves 𝒳)."""
    grad = cq.grad_h(Z)[:, index, :]
    x_dot = cq.F(Z)[:, : cq.q.n]
    return np.einsum("ij,ij->i", grad, x_dot) / np.linalg.norm(grad, axis=1)


def _by_difference(cq, z, index, step=1e-7):
    """d/dτ h(x + τẋ) at τ = 0 by a central difference (independent of ∇h)."""
    n = cq.q.n
    x_dot = cq.F(z[None])[0, :n]
    tau = step / max(1.0, float(np.linalg.norm(x_dot)))
    plus, minus = z.copy(), z.copy()
    plus[:n] += tau * x_dot
    minus[:n] -= tau * x_dot
    grad_norm = float(np.linalg.norm(cq.grad_h(z[None])[0, index]))
    return float((cq.h(plus[None])[0, index] - cq.h(minus[None])[0, index]) / (2 * tau) / grad_norm)


def check_tangent(q, budget, seed, context):
    """T on every constraint of 𝒳; margin = the smallest normal velocity found (units of ẋ).

    The witness is the worst point in the box, or, if T holds there, the first failing point
    on the sampled rays; ``holds_within`` is that ray's radius: an upper estimate of the
    radius (around 𝒜's free coordinates) within which T holds (None: no failure seen).
    """
    with timer() as elapsed:
        cq = q.compiled()
        if not q.domain:
            return CheckResult("T", Verdict.PROVED, None, None, "—", "𝒳 = ℝⁿ: nothing to check",
                               {}, elapsed())
        constrained = np.array([any(c in h.free_symbols for h in q.domain) for c in q.coordinates])
        free = ~constrained
        scale = box_scale(q)
        rng = np.random.default_rng(seed)
        radii = scale * np.logspace(-3, 6, 37)
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        worst_point, worst_value, worst_index, rho, samples = None, np.inf, 0, np.inf, 0
        non_finite = 0
        for index in range(len(q.domain)):
            B = boundary_points(cq, max(64, budget.samples // 4), seed + index, index)
            if not len(B):
                continue

            def in_box(Z, index=index):
                inside = np.all((Z >= lo) & (Z <= hi), axis=1)
                return np.where(inside, normal_velocity(cq, Z, index), np.inf)

            values = normal_velocity(cq, B, index)
            non_finite += int((~np.isfinite(values)).sum())
            order = np.argsort(np.where(np.isfinite(values), values, np.inf))[: budget.starts]
            z, v, _ = refine_minimum(in_box, B[order], cq, fixed=constrained)
            samples += len(B)
            if v < worst_value:
                worst_point, worst_value, worst_index = z, v, index
            # rays from 𝒜's free-coordinate values, out to 10⁶ × the box scale
            K = min(len(B), 256)
            rays = np.repeat(B[:K, None, :], len(radii), axis=1)
            rays[:, :, free] = cq.desired[0, free]
            directions = rng.normal(size=(K, int(free.sum())))
            directions /= np.linalg.norm(directions, axis=1, keepdims=True)
            rays[:, :, free] += directions[:, None, :] * radii[None, :, None]
            ray_values = normal_velocity(cq, rays.reshape(-1, q.n + q.r), index).reshape(K, -1)
            samples += ray_values.size
            non_finite += int((~np.isfinite(ray_values)).sum())
            crossing = ray_values < 0
            if crossing.any() and worst_value >= 0:
                first = np.where(crossing.any(axis=1), np.argmax(crossing, axis=1), len(radii))
                k = int(np.argmin(first))
                rho = min(rho, float(radii[first[k]]))
                worst_point, worst_value, worst_index = rays[k, first[k]], float(ray_values[k, first[k]]), index
        effort = {"boundary_samples_and_ray_points": samples, "ray_radius_max": float(radii[-1]),
                  "non_finite_in_domain": non_finite,
                  "region": "∂𝒳 (Newton-projected box samples) × free coordinates in the box and "
                            f"along rays to radius {radii[-1]:.3g}"}
        details = {"holds_within": None if not np.isfinite(rho) else rho,
                   "free_coordinates": [str(c) for c, f in zip(q.coordinates, free) if f]}
        method = "boundary sampling + rays in the free coordinates + compass/Nelder–Mead refinement"
        if worst_point is None:
            return CheckResult("T", Verdict.INCONCLUSIVE, None, None, method,
                               "no finite boundary sample", effort, elapsed(), details)
        proof = proof_for(q, "T", context)
        tol = 1e-9 * (1 + abs(worst_value))
        if worst_value < -tol:
            confirmed = _by_difference(cq, worst_point, worst_index)
            details["normal_velocity_by_difference"] = confirmed
            if confirmed < 0:
                status = Verdict.INCONCLUSIVE if proof is not None and proof.holds else Verdict.FALSIFIED
                message = (f"the flow leaves 𝒳 at a boundary point: normal velocity {worst_value:.6g}"
                           + (f" (found on a ray at radius {rho:.4g} from 𝒜's free coordinates; "
                              "T holds in the box)" if np.isfinite(rho) else " inside the box"))
                return CheckResult("T", status, worst_value, named(q, worst_point), method, message,
                                   effort, elapsed(), details)
        if non_finite:
            return CheckResult("T", Verdict.INCONCLUSIVE, worst_value, named(q, worst_point), method,
                               f"the normal velocity is not finite at {non_finite} points of ∂𝒳",
                               effort, elapsed(), details)
        if proof is not None and proof.holds:
            return CheckResult("T", Verdict.PROVED, worst_value, named(q, worst_point),
                               "analytic argument (arb); cross-check: " + method, proof.argument,
                               effort, elapsed(), details)
        return CheckResult("T", Verdict.PASSED, worst_value, named(q, worst_point), method,
                           f"smallest normal velocity on ∂𝒳 found {worst_value:.4g} ≥ 0", effort,
                           elapsed(), details)

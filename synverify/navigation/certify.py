"""Verify a navigation design: the generic checks on each quadruple, plus the instance's own
sufficient conditions (S), the exact region where T holds, and what it means for collisions.
"""

from __future__ import annotations

import dataclasses

from ..checks.result import Verdict
from ..verify import certify
from . import analysis
from .params import preset
from .scenarios import reference_starts

__all__ = ["certify_design", "clearance", "safety_summary", "with_clearance", "paper_notes"]


def clearance(design):
    """What the sublevel sets guarantee: V_* ≥ V ≥ ϱφ(d_o(p)) for every quadruple here, and
    V_* = V at a start with θ = 0, η = σ(0) = 0 (and u = κ̄)."""
    params = design.params
    starts = {}
    for label, p in reference_starts(params).items():
        level = float(design.hybrid.compiled().V([[p[0], p[1], 0.0]])[0])
        starts[label] = {"p0": list(p), "V0": level,
                         "guaranteed_clearance": analysis.clearance_from_level(params, level)}
    return {"level_keeping_epsilon": analysis.level_keeping_epsilon(params), "starts": starts}


def safety_summary(params, name, result, clearance):
    """What keeps the robot out of the ε-margin, given T's verdict and the certified level."""
    details = result.details
    if result.status == Verdict.PROVED and details.get("claim") != "region":
        return (f"{name}: the tangent-cone hypothesis holds on all of ∂𝒳, so 𝒳 is forward invariant: "
                f"no collision, clearance ≥ ε = {params.epsilon:g} from every start.")
    status = details.get("as_stated", {}).get("status", result.status.value)
    exact = details.get("holds_within_exact")
    within = "" if exact is None else (
        f" (‖η‖ > ρ* = {exact:.6g})" if name == "smooth" and exact > 0
        else " (ẋ = u: it fails for every outward u)" if name == "backstepping" else "")
    level = details.get("certified_level") or {}
    starts = list(clearance["starts"].values())
    c_eps = clearance["level_keeping_epsilon"]
    if level.get("status") == "proved":
        lower = level["level_lower"]
        inside = [c for c in starts if c["V0"] < lower]
        return (f"{name}: T as the theorem states it: {status}{within}; on {{V < c*}} it holds, c* ∈ "
                f"[{lower:.10g}, {level['level_upper']:.10g}]: every start there is collision-free with "
                f"clearance ≥ ε = {params.epsilon:g} (the sublevel set alone gives that only below c_ε = "
                f"{c_eps:.4g}); " + "; ".join(
                    f"p₀ = ({c['p0'][0]:g}, {c['p0'][1]:g}) (V = {c['V0']:.4g}) is "
                    + ("inside: certified collision-free" if c in inside else "outside: not certified")
                    for c in starts) + ".")
    bounded = "" if not level.get("level_upper") else (
        f" (the certified level's lower bound was not proved within the budget; a witness on ∂𝒳 "
        f"bounds it by c* ≤ {level['level_upper']:.10g})")
    return (f"{name}: T is {status}{within}, so collision avoidance rests on the "
            f"sublevel set alone{bounded}: a start with V ≤ c_ε = {c_eps:.4g} keeps "
            f"clearance ≥ ε = {params.epsilon:g}, a higher level only d_o ≥ φ⁻¹(V/ϱ) > 0" + "".join(
                f"; from p₀ = ({c['p0'][0]:g}, {c['p0'][1]:g}) (V = {c['V0']:.4g}): d_o ≥ "
                f"{c['guaranteed_clearance']:.3g}" for c in starts) + ".")


def with_clearance(params, confirmation):
    """Per arc: the smallest distance d_o to the obstacle seen, against ε and against what the
    sublevel set {V ≤ V(z₀)} guarantees (φ⁻¹(V(z₀)/ϱ))."""
    notes = {arc.label: {"min_distance_to_obstacle": arc.min_constraint + params.epsilon,
                         "epsilon": params.epsilon,
                         "guaranteed_by_V": analysis.clearance_from_level(params, arc.V0)}
             for arc in confirmation.arcs}
    return dataclasses.replace(confirmation, notes=notes)


def paper_notes():
    fig2 = analysis.critical_point_on_ray(preset("fig2"))
    notes = [
        f"Fig. 2 states the saddle p* = (5.6865, 0); eqn:gradient_V_nav with the caption's data "
        f"(r_s = 1, ϱ = 16, p_o = (4,0), r_o = 1, p_d = 0) gives p* = ({fig2[1][0]:.4f}, {fig2[1][1]:.4f}) "
        "(1-D root, certified in arb). We trust the formula.",
        "Lemma 3's proof writes |sin²(θ̄/2)| ≥ |θ̄|/π; the inequality used is |sin(θ̄/2)| ≥ |θ̄|/π "
        "(Jordan), squared. The lemma's bound is unaffected but conservative: it replaces ‖p* − p_o‖ by r_o.",
        "§IV-C says the Non-Hybrid robot started at p(0) = (12, 0) ends at the undesired equilibrium; with "
        "p_o = (0, 5), p_d = 0 the gradient flow from (12, 0) runs straight to p_d (the segment misses the "
        "obstacle), so the stated start and the stated outcome disagree; a start behind the obstacle on the "
        "ray from p_d through p_o, e.g. (0, 12), shows the stall.",
        "Theorems 2 and 3 ask the tangent-cone condition for every η (every u); for the navigation "
        "instance it fails for large η (any outward u), so the paper's collision-free claim for the "
        "smooth controller follows from the bounded Lyapunov function, not from Theorem 2's hypothesis.",
        "Prop. 2's κ_s keeps 𝒟_tσ evaluated along f + gκ̄, while the backstepping state moves along "
        "f + gu; the proof's cancellation needs 𝒟_xσ = 0, which holds here (σ depends on θ only).",
    ]
    return notes


def certify_design(design, controllers, budget, seed, progress=None, simulate=True):
    """:func:`synverify.verify.certify` for a navigation design (kept for its callers)."""
    return certify(design, controllers, budget, seed, progress, simulate)

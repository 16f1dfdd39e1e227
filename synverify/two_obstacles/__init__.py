"""Navigation in the plane among two disjoint circular obstacles, θ = (θ₁, θ₂) ∈ ℝ².

Robot ṗ = u, p ∈ 𝒳 = {p : dᵢ(p) = ‖p − cᵢ‖ − rᵢ ≥ ε, i = 1, 2}, 𝒜 = {(p_d, 0, 0)}. With ℛ the
rotation of eqn:def_R, 𝒯ᵢ(p, t) = cᵢ + ℛ(t)(p − cᵢ) the rotation about obstacle i's centre
(eqn:def_mathcal_T), φ the barrier of eqn:Phi_def (always in the true distances dᵢ(p)) and
V_nav(p) = ½‖p − p_d‖² + ϱ₁φ(d₁(p)) + ϱ₂φ(d₂(p)), ``hybrid.transform`` chooses

``"blend"`` (default): the paper's one-obstacle attraction near each obstacle, joined by C²
weights wᵢ(p) = β(dᵢ(p)) (1 for dᵢ ≤ inner, 0 for dᵢ ≥ outer, disjoint supports)::

    V = V_nav(p) + w₁(p)A₁(p, θ₁) + w₂(p)A₂(p, θ₂) + ½γ₁θ₁² + ½γ₂θ₂²,
    Aᵢ(p, t) = ½‖𝒯ᵢ(p, t) − p_d‖² − ½‖p − p_d‖² = ⟨p − cᵢ, (I − ℛ(t))ᵀ(p_d − cᵢ)⟩;

``"compose"``: 𝒯(p, θ) = 𝒯₂(𝒯₁(p, θ₁), θ₂) everywhere (a rigid motion; 𝒯(p, θ) − p_d =
ℛ(θ₁ + θ₂)(p − q(θ)) with the virtual destination q(θ) = 𝒯⁻¹(p_d, θ))::

    V = ½‖𝒯(p, θ) − p_d‖² + ϱ₁φ(d₁(p)) + ϱ₂φ(d₂(p)) + ½γ₁θ₁² + ½γ₂θ₂².

Both: κ = −k_p∇_pV, ϖ = −k_θ∇_θV, V̇ = wᵀQw with w = ∇V, Q = −diag(k_p, k_p, k_θ, k_θ), and
κ = ς + Υσ with ς = −k_p∇V_nav, Υ = k_pI, σ = q(θ) − p_d (compose) or −∇_p(w₁A₁ + w₂A₂) (blend).
What synverify finds for them, and why the composed rotations fail: docs/two-obstacles.md.

Parameter file (every key and rule: docs/two-obstacles.md; preset
``synverify/presets/two-obstacles.toml``)::

    [design]
    name = "two-obstacles"
    [obstacles]
    centers = [[x₁, y₁], [x₂, y₂]]   # c₁, c₂; ‖c₁ − c₂‖ − r₁ − r₂ > 2ε
    radii = [r₁, r₂]                  # > 0
    [barrier]
    epsilon = ε                       # > 0
    r_s = r_s                         # ε < r_s < min dᵢ(p_d)
    rho = ϱ                           # > 0, or [ϱ₁, ϱ₂]
    [target]
    destination = [x, y]              # p_d, dᵢ(p_d) > ε
    [blend]                           # only (and required) with transform = "blend"
    inner = …                         # r_s ≤ inner
    outer = …                         # inner < outer ≤ (‖c₁ − c₂‖ − r₁ − r₂)/2
    [hybrid]
    transform = "blend"               # or "compose"; optional
    theta_set = [[a, b], …]           # Θ ⊂ ℝ², non-empty, no repeated pair
    gamma_theta = γ                   # > 0, or [γ₁, γ₂]
    k_p = …                           # > 0
    k_theta = …                       # > 0
    delta = δ                         # > 0

optionally with ``[smooth] gamma_s k_eta delta_s`` and ``[backstepping] gamma_b k_b delta_b``
(Prop. 1 and Prop. 2 on the decomposition above). Every number is finite, |x| ≤ 10¹².
"""

from __future__ import annotations

import numpy as np

from ..design import Design, _with_constructions
from .analysis import attach_proofs, nominal_critical_point, nominal_gap, normal_speed_min
from .model import build_quadruple, c4_level, theta_radius
from .params import TwoObstacleParameters, parse

__all__ = ["TwoObstaclesDesign", "TwoObstacleParameters", "parse", "c4_level", "theta_radius",
           "nominal_critical_point", "nominal_gap", "normal_speed_min"]


class TwoObstaclesDesign(Design):
    """The two-obstacle navigation design from ``[obstacles] [barrier] [target] [hybrid]`` (and
    ``[blend]`` for the blended transform)."""

    name = "two-obstacles"
    has_proofs = True

    def build(self, parameters):
        self.values = values = parse(parameters)
        own = {k: v for k, v in parameters.items() if k != "design"}
        hybrid = build_quadruple(values)
        return _with_constructions({"hybrid": attach_proofs(hybrid, values) if self.proofs else hybrid}, own)

    def annotate(self, name, results):
        if name != "hybrid":
            return
        v, c4 = self.values, results["C4"]
        c4.details["theta_radius"] = theta_radius(v).tolist()
        c4.details["c4_level"] = c4_level(v)
        if v.transform == "blend":
            points = [nominal_critical_point(v, i) for i in range(2)]
            c4.details["nominal_points"] = [None if p is None else p[0].tolist() for p in points]
            c4.details["gap_closed_form"] = [nominal_gap(v, i) for i in range(2)]

    def summary(self, name, results):
        if name != "hybrid":
            return []
        v = self.values
        radius = theta_radius(v)
        lines = [f"{name}: beyond |θ₁| ≤ {radius[0]:.4g}, |θ₂| ≤ {radius[1]:.4g} (inside the search box) "
                 "no critical point can have μ ≤ δ (μ ≥ ½θᵀΓθ − M, M = "
                 f"{c4_level(v):.4g}); within it C4 is as complete as the search for Ψ."]
        if v.transform == "blend":
            gaps = [nominal_gap(v, i) for i in range(2)]
            found = results["Ψ"].details["critical_points"]
            undesired = np.array([list(p["point"].values()) for p in found if not p["desired"]])
            for i, gap in enumerate(gaps):
                point = nominal_critical_point(v, i)
                if point is None:
                    lines.append(f"{name}: the critical point behind obstacle {i + 1} lies closer than ε "
                                 "to it, outside 𝒳.")
                    continue
                seen = len(undesired) and np.min(np.linalg.norm(undesired - point[0], axis=1)) < 1e-6
                lines.append(f"{name}: behind obstacle {i + 1} the critical point p* = "
                             f"({point[0][0]:.6g}, {point[0][1]:.6g}), θ = 0 has μ = {gap:.6g} in closed "
                             f"form ({'found' if seen else 'NOT found'} by the search).")
        return lines

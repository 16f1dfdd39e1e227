"""The two-obstacle navigation quadruple in sympy (formulas: :mod:`synverify.two_obstacles`).

Every number of the parameter set is a symbol whose value is bound in ``Quadruple.parameters``,
so the symbolic identities (dissipation, decomposition) are checked for every parameter set.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..model.quadruple import Decomposition, Dissipation, Quadruple, cached_gradient
from .params import TwoObstacleParameters

__all__ = ["build_quadruple", "phi", "rotation", "SYMBOLS", "search_box", "c4_level", "theta_radius",
           "virtual_destination"]

p1, p2, th1, th2 = sp.symbols("p1 p2 theta1 theta2", real=True)
c11, c12, c21, c22, pd1, pd2 = sp.symbols("c11 c12 c21 c22 pd1 pd2", real=True)
r1, r2, eps, r_s, rho1, rho2, gamma1, gamma2, k_p, k_theta = sp.symbols(
    "r1 r2 epsilon r_s rho1 rho2 gamma1 gamma2 k_p k_theta", positive=True)
SYMBOLS = {s.name: s for s in (p1, p2, th1, th2, c11, c12, c21, c22, pd1, pd2, r1, r2, eps, r_s,
                               rho1, rho2, gamma1, gamma2, k_p, k_theta)}


def phi(z):
    """The barrier φ of eqn:Phi_def: (z − r_s)² ln(r_s/z) on (0, r_s], 0 beyond."""
    return sp.Piecewise(((z - r_s) ** 2 * sp.log(r_s / z), z <= r_s), (0, True))


def rotation(angle):
    """ℛ(angle) = exp(angle Δ), eqn:def_R."""
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


p = sp.Matrix([p1, p2])
c1, c2, p_d = sp.Matrix([c11, c12]), sp.Matrix([c21, c22]), sp.Matrix([pd1, pd2])
d1 = sp.sqrt((p1 - c11) ** 2 + (p2 - c12) ** 2) - r1       # distance to obstacle 1
d2 = sp.sqrt((p1 - c21) ** 2 + (p2 - c22) ** 2) - r2       # distance to obstacle 2
T1 = c1 + rotation(th1) * (p - c1)                         # 𝒯₁(p, θ₁): rotation about c₁
T = c2 + rotation(th2) * (T1 - c2)                         # 𝒯(p, θ) = 𝒯₂(𝒯₁(p, θ₁), θ₂)
barrier = rho1 * phi(d1) + rho2 * phi(d2)
V_compose = ((T - p_d).T * (T - p_d))[0, 0] / 2 + barrier + (gamma1 * th1 ** 2 + gamma2 * th2 ** 2) / 2
V_nav = ((p - p_d).T * (p - p_d))[0, 0] / 2 + barrier      # V at θ = 0
# 𝒯 is a rigid motion, 𝒯(p, θ) − p_d = ℛ(θ₁ + θ₂)(p − q(θ)) with the virtual destination
# q(θ) = 𝒯⁻¹(p_d, θ): p_d rotated about c₂ by −θ₂, then about c₁ by −θ₁. Hence
# ∇_p V = ∇V_nav(p) + p_d − q(θ) and κ = −k_p∇V_nav(p) + k_p σ(θ) with σ(θ) = q(θ) − p_d.
q_virtual = c1 + rotation(-th1) * (c2 + rotation(-th2) * (p_d - c2) - c1)
sigma = q_virtual - p_d
# ∂𝒳 = {d₁ = ε} ∪ {d₂ = ε}: each a circle of radius rᵢ + ε about cᵢ, once around
boundary_angle = sp.Symbol("varphi", real=True)
charts = {i: (boundary_angle, c + (r + eps) * sp.Matrix([sp.cos(boundary_angle), sp.sin(boundary_angle)]),
              (0.0, 2 * math.pi)) for i, (c, r) in enumerate(((c1, r1), (c2, r2)))}

# The blended variant: the paper's one-obstacle attraction ½‖𝒯ᵢ(p, θᵢ) − p_d‖² near obstacle i,
# ½‖p − p_d‖² away from both, joined by weights wᵢ(p) = β(dᵢ(p)) with disjoint supports.
# ½‖𝒯ᵢ(p, θᵢ) − p_d‖² − ½‖p − p_d‖² = Aᵢ(p, θᵢ) = ⟨p − cᵢ, (I − ℛ(θᵢ))ᵀ(p_d − cᵢ)⟩.
inner, outer = sp.symbols("w_inner w_outer", positive=True)
SYMBOLS.update(w_inner=inner, w_outer=outer)


def smoothstep_down(z):
    """β(z): 1 for z ≤ inner, 0 for z ≥ outer, 1 − S(t) between, S(t) = 10t³ − 15t⁴ + 6t⁵ with
    t = (z − inner)/(outer − inner): twice continuously differentiable."""
    t = (z - inner) / (outer - inner)
    return sp.Piecewise((1, z <= inner), (1 - t ** 3 * (10 - 15 * t + 6 * t ** 2), z < outer), (0, True))


w1, w2 = smoothstep_down(d1), smoothstep_down(d2)
A1 = ((p - c1).T * (sp.eye(2) - rotation(th1)).T * (p_d - c1))[0, 0]
A2 = ((p - c2).T * (sp.eye(2) - rotation(th2)).T * (p_d - c2))[0, 0]
V_blend = V_nav + w1 * A1 + w2 * A2 + (gamma1 * th1 ** 2 + gamma2 * th2 ** 2) / 2


def parameter_values(v: TwoObstacleParameters) -> dict:
    (a, b), (c, d) = v.centers
    return {c11: a, c12: b, c21: c, c22: d, pd1: v.destination[0], pd2: v.destination[1],
            r1: v.radii[0], r2: v.radii[1], eps: v.epsilon, r_s: v.r_s, rho1: v.rho[0],
            rho2: v.rho[1], gamma1: v.gamma_theta[0], gamma2: v.gamma_theta[1], k_p: v.k_p,
            k_theta: v.k_theta, **({inner: v.blend[0], outer: v.blend[1]} if v.transform == "blend" else {})}


def _rot(t):
    return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])


def virtual_destination(v: TwoObstacleParameters, theta) -> np.ndarray:
    """q(θ) = 𝒯⁻¹(p_d, θ) of the composed transform (numbers)."""
    c_1, c_2, pd = (np.asarray(a, float) for a in (*v.centers, v.destination))
    return c_1 + _rot(-theta[0]) @ (c_2 + _rot(-theta[1]) @ (pd - c_2) - c_1)


def c4_level(v: TwoObstacleParameters) -> float:
    """M such that every critical point with ½θᵀΓθ > M + δ has μ > δ.

    Write V = P(p, θ) + barriers(p) + ½θᵀΓθ with the attraction P ≥ 0 (composed: ½‖p − q(θ)‖²;
    blended: the convex combination (1 − wᵢ)½‖p − p_d‖² + wᵢ½‖𝒯ᵢ(p, θᵢ) − p_d‖²). The barriers
    cancel in μ, so μ(p, θ) ≥ ½θᵀΓθ − min_θ̄ (P(p, θ̄) + ½θ̄ᵀΓθ̄). Away from 𝒜 a critical point
    lies where the gradient of V is not that of ½‖p − p_d‖² at θ = 0: in a barrier zone
    dᵢ ≤ r_s (composed) or in a weight's support dᵢ < outer (blended) — and there
    P(p, θ̄) ≤ ½(max_i ‖cᵢ − q(θ̄)‖ + rᵢ + r_s)² (composed, ‖cᵢ − q(θ̄)‖ at the jump value) or
    ≤ ½(maxᵢ ‖cᵢ − p_d‖ + rᵢ + outer)² (blended: ‖cᵢ − qᵢ(θ̄ᵢ)‖ = ‖cᵢ − p_d‖). M is the
    smallest over θ̄ ∈ Θ of that bound plus ½θ̄ᵀΓθ̄.
    """
    g = np.asarray(v.gamma_theta)
    best = math.inf
    for t in v.theta_set:
        t = np.asarray(t, float)
        if v.transform == "blend":
            reach = max(math.dist(c, v.destination) + r + v.blend[1] for c, r in zip(v.centers, v.radii))
        else:
            q = virtual_destination(v, t)
            reach = max(math.dist(c, q) + r + v.r_s for c, r in zip(v.centers, v.radii))
        best = min(best, reach ** 2 / 2 + float(g @ t ** 2) / 2)
    return best


def theta_radius(v: TwoObstacleParameters) -> np.ndarray:
    """Half-widths in θ outside which no critical point can have μ ≤ δ: ½θᵀΓθ ≤ M + δ
    (:func:`c4_level`) lies in the box |θᵢ| ≤ √(2(M + δ)/γᵢ)."""
    return np.sqrt(2 * (c4_level(v) + v.delta) / np.asarray(v.gamma_theta))


def search_box(v: TwoObstacleParameters):
    """(lo, hi) over (p₁, p₂, θ₁, θ₂): both obstacles, the destination and a wide margin in p;
    in θ at least [−π, π], twice Θ and 1.05 × :func:`theta_radius` (so that the search for
    critical points with μ ≤ δ covers every θ where one can be)."""
    pts = np.array([*v.centers, v.destination])
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    reach = max(v.r_s, v.blend[1] if v.blend else 0.0)
    half = 2.0 * (np.linalg.norm(pts - centre, axis=1).max() + max(v.radii) + reach)
    theta_max = np.abs(np.array(v.theta_set)).max(axis=0)
    theta_half = np.maximum(np.maximum(math.pi, 2 * theta_max), 1.05 * theta_radius(v))
    return (np.array([*(centre - half), *(-theta_half)]), np.array([*(centre + half), *theta_half]))


def build_quadruple(v: TwoObstacleParameters) -> Quadruple:
    """The nominal quadruple (V, κ = −k_p∇_pV, ϖ = −k_θ∇_θV, Θ) relative to 𝒜 = {(p_d, 0)}."""
    coords = (p1, p2, th1, th2)
    V_used = V_blend if v.transform == "blend" else V_compose
    grad = cached_gradient(V_used, coords)
    # κ = −k_p∇V_nav + k_p σ: σ = q(θ) − p_d (composed), σ = −∇_p(w₁A₁ + w₂A₂) (blended)
    sig = -cached_gradient(w1 * A1 + w2 * A2, (p1, p2)) if v.transform == "blend" else sigma
    return Quadruple(
        name="hybrid", x=(p1, p2), theta=(th1, th2), f=sp.zeros(2, 1), g=sp.eye(2), V=V_used,
        kappa=-k_p * grad[:2, :], varpi=-k_theta * grad[2:, :], Theta=v.theta_set,
        delta=v.delta, desired=((*v.destination, 0.0, 0.0),), domain=(d1 - eps, d2 - eps),
        parameters=parameter_values(v), search_box=search_box(v), charts=charts,
        decomposition=Decomposition(varsigma=-k_p * cached_gradient(V_nav, (p1, p2)),
                                    Upsilon=k_p * sp.eye(2), sigma=sig),
        dissipation=Dissipation(w=grad, Q=-sp.diag(k_p, k_p, k_theta, k_theta)))

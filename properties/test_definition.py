"""Definition 1 and Assumption 1 on the navigation quadruples, by the paper's own formulas.

Each property runs on the nominal quadruple of Prop. 3, the smooth one of Prop. 4 and the
backstepping one of Prop. 2 (fixture ``synverify_quadruple``), each relative to its own 𝒜 and δ:
C1 by the growth bound the formulas give, C3 as the dissipation identity of the proofs with
Lemma 2's gradients by hand, C4 at the closed-form critical point p*, Assumption 1 with Lemma 4's
c_k. The generic forms of C1–C4 and Assumption 1 (any design) are in ``synverify.properties``.
"""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from synverify.navigation.analysis import critical_point_on_ray
from synverify.navigation.strategies import positions, states

from . import _paper
from ._support import gradient_scale, parts, require


def growth_bound(name, params):
    """(α, β) with V ≥ α‖z − z_𝒜‖² − β on 𝒳 × ℝʳ, from the paper's formulas (d = ‖p_o − p_d‖).

    Nominal (`eqn:def_synergistic_navigation2`): ‖𝒯 − p_d‖ ≥ ‖p − p_o‖ − d ≥ ‖p − p_d‖ − 2d and
    φ ≥ 0 give V ≥ ¼‖p − p_d‖² − 2d² + γ_θθ²/2. Smooth (`eqn:def_V_s`): ‖σ(θ)‖ ≤ 2d gives
    ‖η − σ‖² ≥ ½‖η‖² − 4d². Backstepping (`eqn:def_V_b`): in 𝒳, |ϱφ'(d_o)| ≤ c = |ϱφ'(ε)|, so
    ‖κ̄‖² ≤ 3k_p²(‖p − p_d‖² + ‖η‖² + c²); a fraction t of the added term, chosen so that its
    negative part costs at most half of α_s, gives the rest.
    """
    d = math.dist(params.obstacle_center, params.destination)
    alpha, beta = min(0.25, params.gamma_theta / 2), 2 * d ** 2
    if name == "hybrid":
        return alpha, beta
    alpha_s, beta_s = min(alpha, params.gamma_s / 4), beta + 2 * params.gamma_s * d ** 2
    if name == "smooth":
        return alpha_s, beta_s
    c = abs(params.rho * float(_paper.dphi(params, np.array(params.epsilon))))
    t = min(1.0, alpha_s / (3 * params.gamma_b * params.k_p ** 2))
    return (min(alpha_s / 2, t * params.gamma_b / 4),
            beta_s + 1.5 * t * params.gamma_b * params.k_p ** 2 * c ** 2)


@given(data=st.data())
def test_c1_growth_bound_of_the_formulas(synverify_quadruple, synverify_params, data):
    """C1 (Def. 1): V ≥ α‖z − z_𝒜‖² − β (see ``growth_bound``), so every sublevel set is compact."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    z = data.draw(states(q, synverify_params), label="z")
    alpha, beta = growth_bound(q.name, synverify_params)
    V = cq.V(z[None])[0]
    bound = alpha * cq.distance_to_desired(z[None])[0] ** 2 - beta
    # both sides are sums of O(|V|) float64 terms: 1e-12 relative is a thousand ulps of slack
    tol = 1e-12 * (1 + abs(V) + abs(bound))
    require(V - bound + tol, "C1 (Def. 1: compact sublevel sets)", q, z,
            f"V = {V:.6g} < α‖z − z_𝒜‖² − β = {bound:.6g} (α = {alpha:.4g}, β = {beta:.4g})",
            scale=1 + abs(V))


def _c3_scale(cq, Z):
    """Σ|∂_iV · F_i|: the size of the terms of ⟨∇V, F⟩, which sets its rounding error."""
    return float(np.abs(cq.grad_V(Z) * cq.F(Z)).sum())


@given(data=st.data())
def test_c3_matches_the_dissipation_identity_of_the_proofs(synverify_quadruple, synverify_params, data):
    """C3 as the proofs state it, with Lemma 2's gradients written by hand: V̇ = −k_p‖∇_p𝒱‖² −
    k_θ|∇_θ𝒱|² (Prop. 3), − γ_sk_η‖η − σ(θ)‖² (`eqn:dobule_dot_Vs`), − γ_bk_b‖u − κ̄(p, η)‖²
    (`eqn:prop_kappa_b`)."""
    q, cq, params = synverify_quadruple, synverify_quadruple.compiled(), synverify_params
    z = data.draw(states(q, params), label="z")
    Z = z[None]
    x = parts(q, Z)
    p, theta = x["p"], x["theta"]
    squares = [(params.k_p, _paper.grad_p_V(params, p, theta)[0]),
               (params.k_theta, _paper.grad_theta_V(params, p, theta))]
    if "eta" in x:
        squares.append((params.gamma_s * params.k_eta, (x["eta"] - _paper.sigma(params, theta))[0]))
    if "u" in x:
        squares.append((params.gamma_b * params.k_b, (x["u"] - _paper.kappa_bar(params, p, x["eta"]))[0]))
    terms = [gain * float(v @ v) for gain, v in squares]
    expected, v_dot = -sum(terms), cq.V_dot(Z)[0]
    # the two routes round differently: relatively, by ≪ 1e-9 of the size of the terms; and in
    # absolute terms each vector entry by ~1e-16·(the size of what it is made of), e.g. p − p_d
    # as (p − p_o) + (p_o − p_d) absorbs ‖p − p_d‖ ≪ ‖p_o‖ — so its square by 2‖v‖·err + err²
    size = gradient_scale(params, np.append(p[0], theta)) + float(np.abs(z).max())
    err = 1e-13 * size * max(1.0, params.k_p)
    tol = 1e-9 * (_c3_scale(cq, Z) + sum(terms)) + sum(
        gain * (2 * float(np.linalg.norm(v)) * err + v.size * err ** 2) for gain, v in squares)
    require(tol - abs(v_dot - expected), "C3 identity (Prop. 3/4, eqn:dobule_dot_Vs, eqn:prop_kappa_b)",
            q, z, f"model V̇ = {v_dot:.10g} but the proof's −Σ gains·‖gradients‖² = {expected:.10g}",
            scale=tol or 1.0)


def _undesired_critical_point(q, params):
    """(p*, 0) of Lemma 2 / Prop. 3 lifted to q's coordinates, or None if p* ∉ 𝒳 (z* < ε)."""
    _, p_star, inside = critical_point_on_ray(params)
    if not inside:
        return None
    base = np.array([[p_star[0], p_star[1], 0.0]])
    return q.lift_points(base)[0] if q.base is not None else base[0]


def _require_gap(q, z, how):
    cq = q.compiled()
    mu = cq.mu(z[None])[0]
    require(mu - q.delta, "C4 (eqn:mu_V_delta)", q, z,
            f"μ_{{V,Θ}} = {mu:.8g} ≤ δ = {q.delta:g} at a point of Ψ_V ∖ 𝒜 ({how})",
            scale=q.delta, strict=True)


def test_c4_gap_at_the_undesired_critical_point(synverify_quadruple, synverify_params):
    """C4 (`eqn:mu_V_delta`): μ_{V,Θ}(p*, 0) > δ, p* the 1-D root on the ray behind the obstacle
    (Lemma 2: Ψ_V ∖ 𝒜 = {(p*, 0)}, lifted to η = σ, u = κ̄ by Prop. 1/2)."""
    q = synverify_quadruple
    z = _undesired_critical_point(q, synverify_params)
    if z is None:
        pytest.skip("Ψ_V ∖ 𝒜 is empty (the critical point lies inside the margin ε): C4 is vacuous")
    _require_gap(q, z, "closed-form root")


@given(data=st.data())
def test_a1_sigma_bound_with_lemma4_c_k(synverify_design, synverify_params, data):
    """Assumption 1 (`assum:sigma_bound`) with Lemma 4's c_κ = c_k: max_θ̄ ‖σ(x, 0) − σ(x, θ̄)‖² ≤
    2c_k. σ depends on θ only (`eqn:kappa_decomp2`), so checking (p, 0) for p ∈ 𝒳 covers
    Ψ_V ∖ 𝒜 = {(p*, 0)}."""
    params, q = synverify_params, synverify_design.hybrid
    if not _paper.lemma_hypotheses(params):
        pytest.skip("Lemma 4 asks |θ̄| ∈ (0, π) for every θ̄ ∈ Θ; this Θ does not satisfy it")
    p = data.draw(positions(params), label="p")
    cq = q.compiled()
    Z = np.array([[p[0], p[1], 0.0]] + [[p[0], p[1], t] for t in params.theta_set])
    sigma = cq.sigma(Z)
    worst = float(np.max(np.sum((sigma[1:] - sigma[0]) ** 2, axis=1)))
    two_c_k = 2 * _paper.c_k(params)
    # ‖σ‖ ≤ 2‖p_o − p_d‖: the squared differences carry ~1e-15 relative rounding
    tol = 1e-12 * (1 + two_c_k)
    require(two_c_k + tol - worst, "Assumption 1 (c_κ = c_k, Lemma 4)", q, Z[0],
            f"max_θ̄ ‖σ(x, 0) − σ(x, θ̄)‖² = {worst:.10g} > 2c_k = {two_c_k:.10g}", scale=tol)

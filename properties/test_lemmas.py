"""Lemma 3 (`lem:V_nav_synergistic`), Lemma 4 (`lem:sigma`) and the gap bounds of Props. 1/2
(`eqn:V-minV`, `eqn:V-minV2`) over parameter sets drawn to satisfy the lemmas' hypotheses.

The model's expressions are symbolic in every parameter, so they are evaluated here at each
drawn parameter set (no design is rebuilt); the design under test only provides them.
"""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from synverify.navigation.analysis import critical_point_on_ray
from synverify.pytest_plugin import quadruple_or_skip
from synverify.navigation.strategies import parameter_sets, switching_values

from . import _paper
from ._support import evaluate, require


def _at_critical_point(params):
    """(p*, θ) rows for θ = 0 and every θ̄ ∈ Θ: p* the critical point of V_nav on the ray behind
    the obstacle (`eqn:critical_V_nav`; the proof only uses d_o1 = ‖p* − p_o‖ > r_o)."""
    _, p_star, _ = critical_point_on_ray(params)
    return np.array([[p_star[0], p_star[1], t] for t in (0.0, *params.theta_set)])


def _gap(V):
    """μ at the first row from V at (x, 0) and at (x, θ̄), θ̄ ∈ Θ (`eqn:mu_V`)."""
    return float(V[0] - V[1:].min())


@given(params=parameter_sets(lemma3=True))
def test_lemma3_gap_exceeds_delta_star(synverify_design, params):
    """Lemma 3: at (p*, 0), 𝒱(p*, 0) − min_θ̄ 𝒱(p*, θ̄) = max_θ̄ [d_o1 d_o2 (1 − cos θ̄) − γ_θθ̄²/2]
    (`eqn:V_nav_gap_step_2`) > δ_𝒱* = (2r_o‖p_d − p_o‖/π² − γ_θ/2)θ̄_M²."""
    q = synverify_design.hybrid
    Z = _at_critical_point(params)
    mu = _gap(evaluate(q, "V", params, Z)[:, 0])
    d1, d2 = math.dist(Z[0, :2], params.obstacle_center), math.dist(params.obstacle_center, params.destination)
    closed = max(d1 * d2 * (1 - math.cos(t)) - params.gamma_theta / 2 * t ** 2 for t in params.theta_set)
    _, delta_star = _paper.lemma3_bounds(params)
    tol = 1e-12 * (1 + (d1 + d2) ** 2)  # V(p*, ·) is O((d_o1 + d_o2)²): μ carries ~1e-16 of it
    require(tol - abs(mu - closed), "Lemma 3's closed form (eqn:V_nav_gap_step_2)", q, Z[0],
            f"model μ = {mu:.12g}, d_o1 d_o2 (1 − cos θ̄) − γ_θθ̄²/2 = {closed:.12g}", scale=tol)
    require(mu - delta_star, "Lemma 3 (gap > δ_𝒱*)", q, Z[0],
            f"μ = {mu:.8g} ≤ δ_𝒱* = {delta_star:.8g}", scale=delta_star, strict=True)


@given(params=parameter_sets(lemma3=True), data=st.data())
def test_lemma4_sigma_differences(synverify_design, params, data):
    """Lemma 4's proof: ‖σ(θ) − σ(θ̄)‖² = 2(1 − cos(θ − θ̄))‖p_d − p_o‖² (ℛℛᵀ = I), so at
    θ = 0 the maximum over Θ is exactly 2c_k = 2(1 − cos θ̄_M)‖p_d − p_o‖² (the model's σ)."""
    q = synverify_design.hybrid
    theta, theta_bar = (data.draw(switching_values(params, far=True), label=s) for s in ("θ", "θ̄"))
    Z = np.array([[0.0, 0.0, t] for t in (theta, theta_bar, 0.0, *params.theta_set)])
    sigma = evaluate(q, "sigma", params, Z)
    d2 = math.dist(params.destination, params.obstacle_center) ** 2
    pair = float(np.sum((sigma[0] - sigma[1]) ** 2))
    identity = 2 * (1 - math.cos(theta - theta_bar)) * d2
    # ‖σ‖ ≤ 2‖p_d − p_o‖: squared differences carry ~1e-16·4‖p_d − p_o‖² of rounding; and
    # θ − θ̄ itself is rounded to an ulp of |θ| + |θ̄| (up to 10⁴), which cos passes on
    tol = 1e-13 * (1 + 8 * d2)
    tol_pair = tol + 2 * d2 * 1e-15 * (abs(theta) + abs(theta_bar))
    require(tol_pair - abs(pair - identity), "Lemma 4's identity (proof of lem:sigma)", q, Z[0],
            f"‖σ(θ) − σ(θ̄)‖² = {pair:.12g}, 2(1 − cos(θ − θ̄))‖p_d − p_o‖² = {identity:.12g}, "
            f"θ̄ = {theta_bar!r}", scale=tol_pair)
    worst = float(np.max(np.sum((sigma[3:] - sigma[2]) ** 2, axis=1)))
    two_c_k = 2 * _paper.c_k(params)
    require(tol - abs(worst - two_c_k), "Lemma 4 (max_θ̄ ‖σ(0) − σ(θ̄)‖² = 2c_k)", q, Z[2],
            f"max over Θ = {worst:.12g}, 2c_k = {two_c_k:.12g} (Θ = {params.theta_set})", scale=tol)


@pytest.mark.parametrize("name", ["smooth", "backstepping"])
@given(params=parameter_sets(lemma3=True, backstepping=True))
def test_constructed_gap_loses_at_most_gamma_s_c_k(synverify_design, name, params):
    """Props. 1/2 with Lemma 4: μ_{V_*}(lifted (p*, 0)) ≥ μ_V(p*, 0) − γ_s c_k (`eqn:V-minV`,
    `eqn:V-minV2`) > δ_* (`eqn:delta_V_s`, `eqn:delta_V_b`) when γ_s < δ/c_k, δ_* ≤ δ − γ_s c_k.
    Skipped when the design under test has no such section (the model comes from it)."""
    q, base = quadruple_or_skip(synverify_design, name), synverify_design.hybrid
    Z = _at_critical_point(params)
    mu = _gap(evaluate(base, "V", params, Z)[:, 0])
    p, theta = Z[:, :2], Z[:, 2]
    eta = np.zeros_like(p)                                             # η = σ(0) = 0 at Ψ_V
    columns = [p, eta] + ([_paper.kappa_bar(params, p, eta)] if name == "backstepping" else [])
    lifted = np.column_stack(columns + [theta])
    mu_star = _gap(evaluate(q, "V", params, lifted)[:, 0])
    loss = params.gamma_s * _paper.c_k(params)
    delta_star = params.delta_s if name == "smooth" else params.delta_b
    scale = 1 + math.dist(Z[0, :2], params.destination) ** 2
    require(mu_star - (mu - loss) + 1e-12 * scale, f"Prop. {1 if name == 'smooth' else 2} gap bound "
            f"(eqn:V-minV{'' if name == 'smooth' else '2'})", q, lifted[0],
            f"μ_* = {mu_star:.10g} < μ − γ_s c_k = {mu:.10g} − {loss:.6g}", scale=loss)
    require(mu_star - delta_star, f"Prop. {1 if name == 'smooth' else 2} gap exceeds δ "
            f"(eqn:delta_V_{'s' if name == 'smooth' else 'b'})", q, lifted[0],
            f"μ_* = {mu_star:.10g} ≤ δ = {delta_star:.6g}", scale=delta_star, strict=True)

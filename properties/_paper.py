"""The formulas of §IV written out by hand with numpy, independently of the sympy model.

Arrays: positions ``p`` (N, 2), switching values ``theta`` (N,), ``eta`` (N, 2). Each function
names the equation it transcribes.
"""

import math

import numpy as np

DELTA = np.array([[0.0, -1.0], [1.0, 0.0]])                        # Δ of eqn:def_R


def _vec(value):
    return np.asarray(value, dtype=float)


def rotation(theta):
    """ℛ(θ), shape (N, 2, 2) (`eqn:def_R`)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)


def _apply(matrix, v):
    return np.einsum("nij,nj->ni", matrix, np.broadcast_to(v, (len(matrix), 2)))


def _transpose(matrix):
    return np.swapaxes(matrix, -1, -2)


def d_o(params, p):
    """d_o(p) = ‖p − p_o‖ − r_o."""
    return np.linalg.norm(p - _vec(params.obstacle_center), axis=-1) - params.obstacle_radius


def phi(params, z):
    """φ(z) of `eqn:Phi_def`."""
    r_s = params.r_s
    with np.errstate(all="ignore"):
        return np.where(z <= r_s, (z - r_s) ** 2 * np.log(r_s / z), 0.0)


def dphi(params, z):
    """∇_zφ(z) of `eqn:DPhi_def`."""
    r_s = params.r_s
    with np.errstate(all="ignore"):
        return np.where(z <= r_s, 2 * (z - r_s) * np.log(r_s / z) - (z - r_s) ** 2 / z, 0.0)


def transform(params, p, theta):
    """𝒯(p, θ) = p_o + ℛ(θ)(p − p_o) (`eqn:def_mathcal_T`)."""
    po = _vec(params.obstacle_center)
    return po + _apply(rotation(theta), p - po)


def V_nav(params, p):
    """V_nav(p) = ½‖p − p_d‖² + ϱφ(d_o(p)) (`eqn:def_navigation`)."""
    diff = p - _vec(params.destination)
    return 0.5 * np.einsum("ni,ni->n", diff, diff) + params.rho * phi(params, d_o(params, p))


def grad_V_nav(params, p):
    """∇_pV_nav = p − p_d + ϱ∇φ(d_o(p)) (p − p_o)/‖p − p_o‖ (`eqn:gradient_V_nav`)."""
    po = _vec(params.obstacle_center)
    radial = (p - po) / np.linalg.norm(p - po, axis=-1, keepdims=True)
    return p - _vec(params.destination) + params.rho * dphi(params, d_o(params, p))[:, None] * radial


def V(params, p, theta):
    """𝒱_nav(p, θ) = V_nav(𝒯(p, θ)) + γ_θθ²/2 (`eqn:def_synergistic_navigation`)."""
    return V_nav(params, transform(params, p, theta)) + params.gamma_theta / 2 * theta ** 2


def grad_p_V(params, p, theta):
    """∇_p𝒱_nav = ∇_pV_nav(p) + (I₂ − ℛ(θ))ᵀ(p_d − p_o) (`eqn:def_grad_V'_p`)."""
    pd_po = _vec(params.destination) - _vec(params.obstacle_center)
    return grad_V_nav(params, p) + _apply(_transpose(np.eye(2) - rotation(theta)), pd_po)


def grad_theta_V(params, p, theta):
    """∇_θ𝒱_nav = γ_θθ − (p − p_o)ᵀΔℛ(θ)ᵀ(p_o − p_d) (`eqn:def_grad_V'_zeta`)."""
    po = _vec(params.obstacle_center)
    rotated = _apply(DELTA[None] @ _transpose(rotation(theta)), po - _vec(params.destination))
    return params.gamma_theta * theta - np.einsum("ni,ni->n", p - po, rotated)


def sigma(params, theta):
    """σ(θ) = (I₂ − ℛ(θ))ᵀ(p_o − p_d) (`eqn:kappa_decomp2`)."""
    po_pd = _vec(params.obstacle_center) - _vec(params.destination)
    return _apply(_transpose(np.eye(2) - rotation(theta)), po_pd)


def kappa_bar(params, p, eta):
    """κ̄(p, η) = −k_p∇_pV_nav(p) + k_pη, the smooth input of `eqn:hybrid_feedback_2`."""
    return -params.k_p * grad_V_nav(params, p) + params.k_p * eta


def c_k(params):
    """Lemma 4: c_k = (1 − cos θ̄_M)‖p_d − p_o‖², θ̄_M = max_{θ̄∈Θ}|θ̄|."""
    theta_m = max(abs(t) for t in params.theta_set)
    return (1 - math.cos(theta_m)) * math.dist(params.destination, params.obstacle_center) ** 2


def lemma3_bounds(params):
    """Lemma 3: (γ_θ bound 4r_o‖p_d − p_o‖/π², δ_𝒱* = (2r_o‖p_d − p_o‖/π² − γ_θ/2)θ̄_M²)."""
    d = math.dist(params.destination, params.obstacle_center)
    theta_m = max(abs(t) for t in params.theta_set)
    return (4 * params.obstacle_radius * d / math.pi ** 2,
            (2 * params.obstacle_radius * d / math.pi ** 2 - params.gamma_theta / 2) * theta_m ** 2)


def lemma_hypotheses(params):
    """Lemmas 3 and 4 ask |θ̄| ∈ (0, π) for every θ̄ ∈ Θ (and Lemma 3 γ_θ below its bound)."""
    return all(0 < abs(t) < math.pi for t in params.theta_set)


def dsigma_dtheta(params, theta):
    """dσ/dθ = −ℛ(θ)ᵀΔ(p_d − p_o), from 𝒟_tσ(θ) = −ℛ(θ)ᵀΔ(p_d − p_o)ϖ in Prop. 4."""
    pd_po = _vec(params.destination) - _vec(params.obstacle_center)
    return -_apply(_transpose(rotation(theta)) @ DELTA[None], pd_po)

"""Lemma 2 (`lem:grad_V_nav2`): the gradients of 𝒱_nav and its critical set, the feedback of
Prop. 3 built from them, and the gradient of V_s (`eqn:nabla_V_s`), against the model."""

import numpy as np
from hypothesis import event, given, strategies as st

from synverify.navigation.analysis import critical_point_on_ray
from synverify.navigation.strategies import base_states, states

from . import _paper
from ._support import compiled, gradient_scale, parts, refine_root, require


def _lemma2_gradient(params, z):
    """(∇_p𝒱, ∇_θ𝒱) of `eqn:def_grad_V'_p`, `eqn:def_grad_V'_zeta` at one state, shape (3,)."""
    p, theta = z[None, :2], z[2:3]
    return np.concatenate([_paper.grad_p_V(params, p, theta)[0], _paper.grad_theta_V(params, p, theta)])


@given(data=st.data())
def test_gradients_are_those_of_lemma2(synverify_design, synverify_params, data):
    """`eqn:def_grad_V'_p` and `eqn:def_grad_V'_zeta`, written by hand, equal the model's ∇V."""
    q, params = synverify_design.hybrid, synverify_params
    z = data.draw(base_states(params), label="z")
    model, paper = q.compiled().grad_V(z[None])[0], _lemma2_gradient(params, z)
    scale = gradient_scale(params, z)
    # two float64 evaluations of the same closed form in different orders: they differ by
    # < 1e-15·scale (3000 samples of every region, paper and fig2 presets); 1e-13 leaves a hundredfold slack
    tol = 1e-13 * scale
    worst = float(np.max(np.abs(model - paper)))
    require(tol - worst, "Lemma 2 (eqn:def_grad_V'_p, eqn:def_grad_V'_zeta)", q, z,
            f"model ∇V = {np.array2string(model, precision=10)}, Lemma 2 gives "
            f"{np.array2string(paper, precision=10)}", scale=tol)


@given(data=st.data())
def test_gradients_match_central_differences_of_V(synverify_design, synverify_params, data):
    """Lemma 2's gradients equal central finite differences of the model's V."""
    q, params = synverify_design.hybrid, synverify_params
    z = data.draw(base_states(params), label="z")
    cq = q.compiled()
    d_o = float(_paper.d_o(params, z[None, :2])[0])
    # steps far below the length scales of V: d_o (≥ ε) for the barrier, 1 rad for the rotation
    # (V is quadratic beyond them): truncation ~ 1e-12·|∇V|, rounding ~ 1e-16·|V|/h
    h = 1e-6 * np.array([min(1 + abs(z[0]), d_o), min(1 + abs(z[1]), d_o), 1.0])
    stencil = z + np.vstack([np.diag(h), -np.diag(h)])
    values = cq.V(stencil)
    fd = (values[:3] - values[3:]) / (2 * h)
    paper = _lemma2_gradient(params, z)
    V = float(cq.V(z[None])[0])
    # observed errors stay below 1e-8·(1 + |∂V|) on the paper and fig2 presets
    tol = 1e-6 * (1 + np.abs(paper)) + 1e-13 * abs(V) / h
    ratio = float(np.max(np.abs(fd - paper) / tol))
    require(1 - ratio, "Lemma 2 vs finite differences of V", q, z,
            f"central differences {np.array2string(fd, precision=8)} vs Lemma 2 "
            f"{np.array2string(paper, precision=8)}: {ratio:.3g} times the tolerance")


@given(data=st.data())
def test_critical_set_is_C_V_times_zero(synverify_design, synverify_params, data):
    """`eqn:def_V'_critical_set`: wherever the model's ∇V vanishes in 𝒳, θ = 0 and p ∈ C_V_nav =
    {p_d, p*} (p* the root on the ray from p_d through p_o, `eqn:critical_V_nav`)."""
    q, params = synverify_design.hybrid, synverify_params
    cq = q.compiled()
    start = data.draw(base_states(params, regions=("critical", "bulk", "boundary")), label="start")
    # ∇V is O(V'')·distance near a zero: 1e-10 pins θ and p to ~1e-10/λ_min, well below 1e-6
    z = refine_root(cq.grad_V, start, tol=1e-10)
    if z is None or not cq.in_domain(z[None])[0]:
        event("no zero of ∇V in 𝒳 from this start")
        return
    _, p_star, inside = critical_point_on_ray(params)
    known = [np.asarray(params.destination, float)] + ([np.asarray(p_star)] if inside else [])
    gap = min(float(np.linalg.norm(z[:2] - c)) for c in known)
    event("zero of ∇V at p_d" if np.linalg.norm(z[:2] - known[0]) < 1e-6 else "zero of ∇V elsewhere")
    require(1e-6 - max(gap, abs(z[2])), "Lemma 2 (eqn:def_V'_critical_set)", q, z,
            f"∇V = 0 here (‖∇V‖ = {np.linalg.norm(cq.grad_V(z[None])[0]):.2g}) but |θ| = {abs(z[2]):.3g} "
            f"and the distance to {{p_d, p*}} is {gap:.3g}", scale=1e-6)


@given(data=st.data())
def test_feedback_is_the_gradient_flow_and_decomposes(synverify_design, synverify_params, data):
    """Prop. 3's κ = −k_p∇_p𝒱 (`eqn:second_order_kappa`) = −k_p∇V_nav + k_pσ(θ)
    (`eqn:kappa_decomp2`, with the model's ς, Υ, σ) and ϖ = −k_θ∇_θ𝒱 (`eqn:second_order_varpi`)."""
    q, params = synverify_design.hybrid, synverify_params
    z = data.draw(base_states(params), label="z")
    cq, Z = q.compiled(), z[None]
    dec = q.decomposition
    varsigma = compiled(q, "varsigma", dec.varsigma)(Z)[0]
    Upsilon = compiled(q, "Upsilon", dec.Upsilon)(Z)[0].reshape(2, 2)
    paper = _lemma2_gradient(params, z)
    gains = np.array([params.k_p, params.k_p, params.k_theta])
    flows = {
        "κ (eqn:second_order_kappa)": (cq.kappa(Z)[0], -gains[:2] * paper[:2]),
        "ς + Υσ (eqn:kappa_decomp2)": (varsigma + Upsilon @ cq.sigma(Z)[0],
                                       -params.k_p * _paper.grad_V_nav(params, Z[:, :2])[0]
                                       + params.k_p * _paper.sigma(params, Z[:, 2])[0]),
        "ϖ (eqn:second_order_varpi)": (cq.F(Z)[0, 2:], -gains[2:] * paper[2:]),
    }
    scale = max(params.k_p, params.k_theta) * gradient_scale(params, z)
    tol = 1e-13 * scale  # as for the gradients, times the gains
    for name, (model, expected) in flows.items():
        require(tol - float(np.max(np.abs(model - expected))), f"Prop. 3 feedback {name}", q, z,
                f"model {np.array2string(model, precision=10)} vs paper "
                f"{np.array2string(expected, precision=10)}", scale=tol)


@given(data=st.data())
def test_smooth_gradient_is_eqn_nabla_V_s(synverify_design, synverify_params, data):
    """∇V_s of `eqn:nabla_V_s` = (∇_p𝒱, γ_s(η − σ(θ)), ∇_θ𝒱 − γ_s(dσ/dθ)ᵀ(η − σ(θ))). The paper
    prints the θ-entry as ∇_θ𝒱 alone, which holds only on η = σ(θ); its V̇_s
    (`eqn:dobule_dot_Vs`) is right because 𝒟_tσ in κ_s carries the missing term."""
    q, params = synverify_design.smooth, synverify_params
    z = data.draw(states(q, params), label="z")
    x = parts(q, z[None])
    p, eta, theta = x["p"], x["eta"], x["theta"]
    eta_tilde = (eta - _paper.sigma(params, theta))[0]
    paper = np.concatenate([_paper.grad_p_V(params, p, theta)[0], params.gamma_s * eta_tilde,
                            _paper.grad_theta_V(params, p, theta)
                            - params.gamma_s * _paper.dsigma_dtheta(params, theta)[0] @ eta_tilde])
    model = q.compiled().grad_V(z[None])[0]
    scale = gradient_scale(params, np.append(p[0], theta)) + params.gamma_s * (
        float(np.abs(eta).max()) + 2 * np.linalg.norm(np.subtract(params.obstacle_center, params.destination)))
    tol = 1e-13 * scale  # as for Lemma 2's gradients
    require(tol - float(np.max(np.abs(model - paper))), "∇V_s (eqn:nabla_V_s, θ-entry corrected)", q, z,
            f"model ∇V_s = {np.array2string(model, precision=10)}, paper {np.array2string(paper, precision=10)}",
            scale=tol)

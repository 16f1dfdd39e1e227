"""The rotation 𝒯 of `eqn:def_mathcal_T` and the two forms of the synergistic navigation
function (`eqn:def_synergistic_navigation`, `eqn:def_synergistic_navigation2`)."""

import numpy as np
import sympy as sp
from hypothesis import given, strategies as st

from synverify.navigation import model
from synverify.navigation.strategies import base_states

from . import _paper
from ._support import require

S = model.SYMBOLS
_GEOMETRY = [S[k] for k in ("po1", "po2", "pd1", "pd2", "r_o", "r_s", "rho")]
_T = sp.lambdify([S["p1"], S["p2"], S["theta"], *_GEOMETRY], list(model.T_rot), "numpy")
_D_O = sp.lambdify([S["p1"], S["p2"], *_GEOMETRY], model.d_o, "numpy")
_V_NAV = sp.lambdify([S["p1"], S["p2"], *_GEOMETRY], model.V_nav, "numpy")


def _geometry(params):
    return (*params.obstacle_center, *params.destination, params.obstacle_radius, params.r_s, params.rho)


@given(data=st.data())
def test_T_rotates_about_the_obstacle(synverify_design, synverify_params, data):
    """`eqn:def_mathcal_T` (the model's 𝒯): d_o(𝒯(p, θ)) = d_o(p), and 𝒯(p, 0) = p."""
    q, params = synverify_design.hybrid, synverify_params
    z = data.draw(base_states(params), label="z")
    g = _geometry(params)
    T = np.array(_T(z[0], z[1], z[2], *g), float)
    T0 = np.array(_T(z[0], z[1], 0.0, *g), float)
    shift, moved = float(_D_O(*T, *g) - _D_O(z[0], z[1], *g)), float(np.max(np.abs(T0 - z[:2])))
    # a rotation and two translations in float64: ~4 ulps of ‖p_o‖ + ‖p − p_o‖
    tol = 1e-14 * (1 + np.linalg.norm(params.obstacle_center) + np.linalg.norm(z[:2] - params.obstacle_center))
    require(tol - abs(shift), "𝒯 preserves d_o (eqn:def_mathcal_T)", q, z,
            f"d_o(𝒯(p, θ)) − d_o(p) = {shift:.3g}", scale=tol)
    require(tol - moved, "𝒯(p, 0) = p (eqn:def_mathcal_T)", q, z, f"‖𝒯(p, 0) − p‖∞ = {moved:.3g}", scale=tol)


@given(data=st.data())
def test_V_is_V_nav_of_the_rotated_position(synverify_design, synverify_params, data):
    """The quadruple's V (`eqn:def_synergistic_navigation2`, ϱφ(d_o(p))) equals
    V_nav(𝒯(p, θ)) + γ_θθ²/2 (`eqn:def_synergistic_navigation`), with the model's V_nav and 𝒯
    and with both written by hand (`eqn:def_navigation`, `eqn:Phi_def`)."""
    q, params = synverify_design.hybrid, synverify_params
    z = data.draw(base_states(params), label="z")
    g = _geometry(params)
    V = float(q.compiled().V(z[None])[0])
    T = np.array(_T(z[0], z[1], z[2], *g), float)
    forms = {"model V_nav∘𝒯": float(_V_NAV(*T, *g)) + params.gamma_theta / 2 * z[2] ** 2,
             "hand-written": float(_paper.V(params, z[None, :2], z[2:3])[0])}
    # every form is a sum of non-negative terms: rounding is a few ulps of V, plus
    # φ'·δd_o ≲ ϱ|φ'(ε)|·1e-15‖p − p_o‖ because d_o(𝒯(p, θ)) is d_o(p) only up to rounding
    barrier = params.rho * abs(float(_paper.dphi(params, np.array(params.epsilon))))
    tol = 1e-13 * (1 + abs(V)) + 1e-14 * barrier * (1 + np.linalg.norm(z[:2]))
    for name, value in forms.items():
        require(tol - abs(V - value), f"V = V_nav∘𝒯 + γ_θθ²/2 (eqn:def_synergistic_navigation), {name}",
                q, z, f"quadruple V = {V:.15g}, {name} form = {value:.15g}", scale=tol)

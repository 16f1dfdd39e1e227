"""The navigation instance of §IV as quadruples: Prop. 3 (hybrid), Prop. 4 (smooth), Prop. 2 (backstepping).

Symbols: position p = (p1, p2), switching variable θ; every paper parameter is a positive or
real symbol whose value comes from :class:`NavigationParameters`, so identities proved on the
symbolic model hold for every parameter set.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..model.constructions import backstepping, smooth
from ..model.quadruple import Decomposition, Dissipation, Quadruple, cached_gradient
from .params import NavigationParameters

__all__ = ["build_quadruples", "SYMBOLS", "phi", "rotation"]

p1, p2, theta = sp.symbols("p1 p2 theta", real=True)
po1, po2, pd1, pd2 = sp.symbols("po1 po2 pd1 pd2", real=True)
r_o, eps, r_s, rho, gamma_theta, k_p, k_theta = sp.symbols(
    "r_o epsilon r_s rho gamma_theta k_p k_theta", positive=True)
SYMBOLS = dict(p1=p1, p2=p2, theta=theta, po1=po1, po2=po2, pd1=pd1, pd2=pd2, r_o=r_o,
               epsilon=eps, r_s=r_s, rho=rho, gamma_theta=gamma_theta, k_p=k_p, k_theta=k_theta)


def phi(z, rs=r_s):
    """Barrier φ of `eqn:Phi_def`; NaN/inf for z ≤ 0 where it is undefined."""
    return sp.Piecewise(((z - rs) ** 2 * sp.log(rs / z), z <= rs), (0, True))


def rotation(angle):
    """ℛ(θ) = exp(θΔ) of `eqn:def_R`."""
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


p = sp.Matrix([p1, p2])
p_o = sp.Matrix([po1, po2])
p_d = sp.Matrix([pd1, pd2])
d_o = sp.sqrt((p1 - po1) ** 2 + (p2 - po2) ** 2) - r_o            # distance to the obstacle
T_rot = p_o + rotation(theta) * (p - p_o)                          # 𝒯(p, θ), eqn:def_mathcal_T
V_nav = ((p - p_d).T * (p - p_d))[0, 0] / 2 + rho * phi(d_o)        # eqn:def_navigation
# eqn:def_synergistic_navigation2 (uses d_o(𝒯(p, θ)) = d_o(p))
V_nav_synergistic = ((T_rot - p_d).T * (T_rot - p_d))[0, 0] / 2 + rho * phi(d_o) + gamma_theta / 2 * theta ** 2
sigma_theta = (sp.eye(2) - rotation(theta)).T * (p_o - p_d)          # σ(θ) of eqn:kappa_decomp2
boundary_angle = sp.Symbol("varphi", real=True)
# ∂𝒳 = {d_o = ε}: the circle of radius r_o + ε about p_o, once around
boundary_circle = p_o + (r_o + eps) * sp.Matrix([sp.cos(boundary_angle), sp.sin(boundary_angle)])


def parameter_values(params: NavigationParameters) -> dict:
    """Symbol → value for the navigation model."""
    return {po1: params.obstacle_center[0], po2: params.obstacle_center[1],
            pd1: params.destination[0], pd2: params.destination[1], r_o: params.obstacle_radius,
            eps: params.epsilon, r_s: params.r_s, rho: params.rho,
            gamma_theta: params.gamma_theta, k_p: params.k_p, k_theta: params.k_theta}


def search_box(params: NavigationParameters):
    """Box over (p, θ) that sampling covers: the obstacle, the destination and a wide margin."""
    centre = (np.asarray(params.obstacle_center) + np.asarray(params.destination)) / 2
    half = 2.0 * (math.dist(params.obstacle_center, params.destination)
                  + params.obstacle_radius + params.r_s)
    theta_half = max(math.pi, 2 * max(abs(t) for t in params.theta_set))
    return (np.array([*(centre - half), -theta_half]), np.array([*(centre + half), theta_half]))


def build_quadruples(params: NavigationParameters, proofs=True) -> dict:
    """The nominal quadruple of Prop. 3, the smooth one of Prop. 4, and Prop. 2's backstepping one.

    ``proofs=False`` leaves out the analytic arguments of :mod:`synverify.navigation.analysis`
    (used to test the search backends on their own).
    """
    grad = cached_gradient(V_nav_synergistic, (p1, p2, theta))
    kappa = -k_p * grad[:2, :]                                        # eqn:second_order_kappa
    varpi = -k_theta * grad[2:, :]                                    # eqn:second_order_varpi
    decomposition = Decomposition(varsigma=-k_p * cached_gradient(V_nav, (p1, p2)),
                                  Upsilon=k_p * sp.eye(2), sigma=sigma_theta)
    hybrid = Quadruple(
        name="hybrid", x=(p1, p2), theta=(theta,), f=sp.zeros(2, 1), g=sp.eye(2),
        V=V_nav_synergistic, kappa=kappa, varpi=varpi,
        Theta=tuple((float(t),) for t in params.theta_set), delta=params.delta,
        desired=((*params.destination, 0.0),), domain=(d_o - eps,),
        parameters=parameter_values(params), search_box=search_box(params),
        decomposition=decomposition, charts={0: (boundary_angle, boundary_circle, (0.0, 2 * math.pi))},
        dissipation=Dissipation(w=grad, Q=-sp.diag(k_p, k_p, k_theta)))
    if proofs:
        from .analysis import attach_proofs
        hybrid = attach_proofs(hybrid, params)
    q_s = smooth(hybrid, params.gamma_s, params.k_eta, params.delta_s) if params.has_smooth else None
    q_b = (backstepping(q_s, params.gamma_b, params.k_b, params.delta_b)
           if params.has_backstepping else None)
    return {"hybrid": hybrid, "smooth": q_s, "backstepping": q_b}

"""Hand-made quadruples outside the navigation family, for the trust tests.

Each is small enough to know its answer by hand; the docstrings say what that answer is.
"""

import numpy as np
import sympy as sp

from synverify.model.quadruple import Decomposition, Quadruple, gradient

x1, x2, th = sp.symbols("x1 x2 theta", real=True)
J = sp.Matrix([[0, -1], [1, 0]])


def rotation(angle):
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


def circle(gamma=0.2, k=1.0, k_theta=1.0, theta_set=(-np.pi / 2, np.pi / 2), delta=0.3,
           domain="none", simplified=False):
    """Synergistic stabilization on the circle, ẋ = u·Jx, V = 1 − ⟨R(θ)x, e₁⟩ + γθ²/2.

    κ = −k·L_gV, written unsimplified (∇ₓV·Jx with the rotation multiplied out) unless
    ``simplified``; κ = ς + Υσ with ς = −k x₂, Υ = k(Jx)ᵀ, σ = (I − R(θ))ᵀ e₁... in the
    form e₁ᵀ(R(θ) − I)·Jx. ``domain="circle"`` gives 𝒳 = S¹ as two inequalities (empty
    interior); ``"none"`` leaves 𝒳 = ℝ².
    """
    x = sp.Matrix([x1, x2])
    e1 = sp.Matrix([1, 0])
    V = 1 - (rotation(th) * x).dot(e1) + sp.Float(gamma) / 2 * th ** 2
    LgV = (gradient(V, (x1, x2)).T * J * x)[0, 0]
    kappa = sp.Matrix([-sp.Float(k) * (sp.simplify(LgV) if simplified else LgV)])
    varpi = sp.Matrix([-sp.Float(k_theta) * sp.diff(V, th)])
    sigma = (rotation(th) - sp.eye(2)).T * e1
    dec = Decomposition(varsigma=sp.Matrix([sp.Float(k) * (J * x)[0]]),
                        Upsilon=sp.Float(k) * (J * x).T, sigma=sigma)
    h = {"none": (), "circle": (1 - x1 ** 2 - x2 ** 2, x1 ** 2 + x2 ** 2 - 1)}[domain]
    return Quadruple(name="circle", x=(x1, x2), theta=(th,), f=sp.zeros(2, 1), g=J * x, V=V,
                     kappa=kappa, varpi=varpi, Theta=tuple((float(t),) for t in theta_set),
                     delta=delta, desired=((1.0, 0.0, 0.0),), domain=h, parameters={},
                     search_box=(np.array([-2.0, -2.0, -np.pi]), np.array([2.0, 2.0, np.pi])),
                     decomposition=dec)


def annulus(kappa_form="plain"):
    """𝒳 = {1 ≤ ‖x‖ ≤ 2} ⊂ ℝ² given by two constraints, ẋ = u, κ = b(‖x‖²)x + θ·Jx.

    b(s) = 3/16 − 129/16·(s − 1), so the normal speed into 𝒳 is b(1) = 0.1875 on the inner
    circle and −2b(4) = 48 on the outer one, for every θ (Jx is tangential): T holds, with
    its minimum 0.1875 on the inner circle. ``kappa_form`` writes κ in two equivalent ways.
    """
    r2 = x1 ** 2 + x2 ** 2
    b = sp.Rational(3, 16) - sp.Rational(129, 16) * (r2 - 1)
    x = sp.Matrix([x1, x2])
    kappa = b * x + th * J * x
    if kappa_form == "sqrt":
        kappa = sp.Matrix([b * sp.sqrt(r2) ** 2 * x1 / r2 - th * x2, b * x2 + th * x1])
    V = (r2 - 1) ** 2 / 2 + th ** 2 / 2
    return Quadruple(name="annulus", x=(x1, x2), theta=(th,), f=sp.zeros(2, 1), g=sp.eye(2), V=V,
                     kappa=kappa, varpi=sp.Matrix([-th]), Theta=((1.0,),), delta=0.1,
                     desired=((1.0, 0.0, 0.0),), domain=(r2 - 1, 4 - r2), parameters={},
                     search_box=(np.array([-3.0, -3.0, -3.0]), np.array([3.0, 3.0, 3.0])))


def saturating():
    """V = x²/(1 + x²) + θ²/2 on ℝ × ℝ: no quadratic growth in x, sublevel sets {V ≤ c ≥ 1}
    unbounded (C1 fails); ẋ = u, κ = −x."""
    V = x1 ** 2 / (1 + x1 ** 2) + th ** 2 / 2
    return Quadruple(name="saturating", x=(x1,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                     kappa=sp.Matrix([-x1]), varpi=sp.Matrix([-th]), Theta=((1.0,),), delta=0.1,
                     desired=((0.0, 0.0),), domain=(), parameters={},
                     search_box=(np.array([-3.0, -3.0]), np.array([3.0, 3.0])))


def angle(periodic=True):
    """The circle by its angle φ (declared periodic, or not): φ̇ = u, V = 1 − cos(φ + θ) + γθ²/2,
    κ = −∂_φV, ϖ = −∂_θV, 𝒜 = {(0, 0)}. V = 0 at φ = 2π too — the same point of S¹, but a
    counterexample to C2 for a user who forgot to declare φ an angle."""
    phi = sp.Symbol("phi", real=True)
    V = 1 - sp.cos(phi + th) + sp.Float(0.2) / 2 * th ** 2
    return Quadruple(name="angle", x=(phi,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                     kappa=sp.Matrix([-sp.diff(V, phi)]), varpi=sp.Matrix([-sp.diff(V, th)]),
                     Theta=((-np.pi / 2,), (np.pi / 2,)), delta=0.3, desired=((0.0, 0.0),),
                     domain=(), parameters={}, periodic=(phi,) if periodic else (),
                     search_box=(np.array([-8.0, -np.pi]), np.array([8.0, np.pi])))

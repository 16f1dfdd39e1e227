"""Small designs of the kinds a user writes, each with its critical points computed independently.

Every design is ẋ = u with V(x, θ) = W(x − θ·e) + c|θ|² (a potential shifted by θ, plus a small
cost of θ), κ = −∇ₓV, ϖ = −∇_θV, so V̇ = −‖∇V‖² and the critical points are θ = 0 with ∇W(x) = 0
(the rows −∇W and ∇W − 2cθ share W's derivative: what :mod:`synverify.proof.recombine` is for).
:data:`DESIGNS` maps a name to a builder; each builder's quadruple comes with ``critical`` (the
points of F = 0, closed form or mpmath roots of W′ in one variable) and ``desired``.
"""

from __future__ import annotations

import dataclasses
import itertools

import mpmath
import numpy as np
import sympy as sp

from synverify import Dissipation, Quadruple


@dataclasses.dataclass
class ZooDesign:
    quadruple: Quadruple
    critical: list          # every zero of F in the search box, as float arrays over (x, θ)


def _quadruple(name, x, theta, V, Theta, delta, box):
    z = sp.Matrix([*x, *theta])
    grad = sp.Matrix([sp.diff(V, v) for v in z])
    n = len(x)
    return Quadruple(name=name, x=tuple(x), theta=tuple(theta), f=sp.zeros(n, 1), g=sp.eye(n), V=V,
                     kappa=-grad[:n, :], varpi=-grad[n:, :], Theta=Theta, delta=delta,
                     desired=((0.0,) * (n + len(theta)),), domain=(), parameters={},
                     search_box=(-np.full(len(z), float(box)), np.full(len(z), float(box))),
                     dissipation=Dissipation(w=grad, Q=-sp.eye(len(z))))


def _roots(dW, s, brackets):
    """The roots of W′ in one variable, one per bracket (mpmath's bisection-safe solver, 30 digits)."""
    f = sp.lambdify(s, dW, "mpmath")
    with mpmath.workdps(30):
        return [float(mpmath.findroot(f, bracket, solver="anderson")) for bracket in brackets]


def quartic_double_well() -> ZooDesign:
    """x ∈ ℝ, W′(s) = s(s − 1)(s − 3/2): minima at 0 and 3/2, a hump at 1 (rational points, so
    they sit where a midpoint split would put a face)."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = sp.integrate(s * (s - 1) * (s - sp.Rational(3, 2)), s)
    V = W.subs(s, x - theta) + theta ** 2 / 40
    q = _quadruple("quartic", (x,), (theta,), V, Theta=((1.0,), (1.5,)), delta=0.05, box=8)
    return ZooDesign(q, [np.array(p) for p in ([0.0, 0.0], [1.0, 0.0], [1.5, 0.0])])


def _bump_W(s, height=4):
    """W(s) = s²/2·(1 + h·exp(−(s − 2)²)): one valley at 0, a second one past the bump."""
    return s ** 2 / 2 * (1 + height * sp.exp(-(s - 2) ** 2))


BUMP_BRACKETS = [(-0.5, 0.5), (1.0, 3.0), (3.0, 6.0)]
"""Where W′ of :func:`_bump_W` changes sign (h = 4): 0, the hump, the second valley."""


def planar_valley() -> ZooDesign:
    """x ∈ ℝ², θ ∈ ℝ: the bump valley along x₁ (shifted by θ), a parabolic trough x₂ = x₁²/4."""
    x1, x2, theta, s = sp.symbols("x1 x2 theta s", real=True)
    W = _bump_W(s)
    V = W.subs(s, x1 - theta) + (x2 - x1 ** 2 / 4) ** 2 / 2 + theta ** 2 / 20
    q = _quadruple("planar-valley", (x1, x2), (theta,), V, Theta=((3.0,),), delta=1.0, box=10)
    roots = _roots(sp.diff(W, s), s, BUMP_BRACKETS)
    return ZooDesign(q, [np.array([r, r ** 2 / 4, 0.0]) for r in roots])


def planar_valley_2d_theta() -> ZooDesign:
    """x ∈ ℝ², θ ∈ ℝ²: a bump valley along x₁ and a quartic double well along x₂, each shifted
    by its own θ; the critical points are every pair of the two 1-D ones (3 × 3)."""
    x1, x2, t1, t2, s = sp.symbols("x1 x2 theta1 theta2 s", real=True)
    W1 = _bump_W(s)
    W2 = sp.integrate(s * (s - 1) * (s - sp.Rational(3, 2)), s)
    V = W1.subs(s, x1 - t1) + W2.subs(s, x2 - t2) + t1 ** 2 / 20 + t2 ** 2 / 80
    Theta = tuple(t for t in itertools.product((0.0, 3.0), (0.0, 1.0, 1.5)) if any(t))
    q = _quadruple("planar-valley-2d", (x1, x2), (t1, t2), V, Theta=Theta, delta=0.05, box=8)
    r1 = _roots(sp.diff(W1, s), s, BUMP_BRACKETS)
    return ZooDesign(q, [np.array([a, b, 0.0, 0.0]) for a, b in itertools.product(r1, (0.0, 1.0, 1.5))])


def gaussian_bump() -> ZooDesign:
    """x ∈ ℝ², θ ∈ ℝ: V = ½|y|²(1 + h·exp(−|y − p|²)) + θ²/20 with y = x − (θ, 0), p = (2, 0):
    a radial bump. ∇ = 0 forces θ = 0 and y₂ = 0 (off the axis the two components cannot
    vanish together: with 1 + he = |y|²he the first is 2|y|²he ≠ 0), so the points are
    those of the 1-D bump valley on the axis."""
    x1, x2, theta, s = sp.symbols("x1 x2 theta s", real=True)
    y1 = x1 - theta
    V = (y1 ** 2 + x2 ** 2) / 2 * (1 + 4 * sp.exp(-((y1 - 2) ** 2 + x2 ** 2))) + theta ** 2 / 20
    q = _quadruple("gaussian-bump", (x1, x2), (theta,), V, Theta=((3.0,),), delta=1.0, box=10)
    roots = _roots(sp.diff(_bump_W(s), s), s, BUMP_BRACKETS)
    return ZooDesign(q, [np.array([r, 0.0, 0.0]) for r in roots])


DESIGNS = {"quartic": quartic_double_well, "planar-valley": planar_valley,
           "planar-valley-2d": planar_valley_2d_theta, "gaussian-bump": gaussian_bump}

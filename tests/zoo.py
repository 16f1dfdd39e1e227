"""Small designs of the kinds a user writes, each with its critical points computed independently.

Most designs are ẋ = f(x) + g(x)u with V(x, θ) = W(x − Eθ) + θᵀCθ (a potential shifted by θ,
plus a small cost of θ), κ = −g(x)ᵀ∇ₓV, ϖ = −∇_θV and ∇ₓVᵀf ≡ 0, so V̇ = −‖gᵀ∇ₓV‖² − ‖∇_θV‖²
and, g being invertible, the critical points are θ = 0 with ∇W(x) = 0 (∇_θV = −Eᵀ∇ₓV + 2Cθ: the
rows share W's derivative, what :mod:`synverify.proof.recombine` is for). The others (angles, a
sphere, barriers) say their own argument. Each builder returns a :class:`ZooDesign`: the quadruple,
``critical`` (every zero of F in 𝒳 within the search box: closed forms, or mpmath roots of a
one-variable function), ``gap`` (δ_{V,Θ} by mpmath at those points, with ``closed_gap`` when it
has a closed form) and what tests/test_zoo.py needs to check them without synverify.

:data:`DESIGNS` holds the four designs the recombination of Ψ's zero system is measured on
(tests/test_recombine.py, benchmarks/bench_structure.py); :data:`ZOO` holds every design, n + r
from 2 to 6 (benchmarks/bench_zoo.py, tests/test_zoo.py).
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import mpmath
import numpy as np
import sympy as sp

from synverify import Dissipation, Quadruple


@dataclasses.dataclass
class ZooDesign:
    quadruple: Quadruple
    critical: list          # every zero of F in the search box, as float arrays over (x, θ)
    gap: float | None = None         # δ_{V,Θ} over the undesired points of ``critical`` (mpmath)
    closed_gap: float | None = None  # the same in closed form, where there is one
    shift: sp.Matrix | None = None   # E of V = W(x − Eθ) + θᵀCθ, for the shift designs
    cost: sp.Matrix | None = None    # C
    factors: tuple = ()              # (W(s), roots): one-variable potentials whose W′ roots make ``critical``
    trough: dict = dataclasses.field(default_factory=dict)  # x_j → e: ∂V/∂x_j ≡ x_j − e (rows off the shift)
    barrier: sp.Expr = sp.S.Zero     # a term of V outside the shift structure (its docstring's argument)


def _quadruple(name, x, theta, V, Theta, delta, box, f=None, g=None, domain=(), manifold=(),
               periodic=(), desired=None):
    """ẋ = f + gu, κ = −gᵀ∇ₓV, ϖ = −∇_θV, dissipation w = (gᵀ∇ₓV, ∇_θV), Q = −I (valid when
    ∇ₓVᵀf ≡ 0). ``box`` is a half-width or a (lower, upper) pair of sequences."""
    z = sp.Matrix([*x, *theta])
    grad = sp.Matrix([sp.diff(V, v) for v in z])
    n, r = len(x), len(theta)
    f = sp.zeros(n, 1) if f is None else f
    g = sp.eye(n) if g is None else g
    Lg = g.T * grad[:n, :]
    lo, hi = (-np.full(len(z), float(box)), np.full(len(z), float(box))) if np.isscalar(box) else \
        (np.array(box[0], dtype=float), np.array(box[1], dtype=float))
    return Quadruple(name=name, x=tuple(x), theta=tuple(theta), f=f, g=g, V=V,
                     kappa=-Lg, varpi=-grad[n:, :], Theta=Theta, delta=delta,
                     desired=((0.0,) * (n + r),) if desired is None else desired, domain=tuple(domain),
                     manifold=tuple(manifold), periodic=tuple(periodic), parameters={},
                     search_box=(lo, hi), dissipation=Dissipation(w=sp.Matrix([*Lg, *grad[n:, :]]),
                                                                  Q=-sp.eye(Lg.rows + r)))


def _gap(q, critical):
    """δ_{V,Θ}: the least μ_{V,Θ} = V − min_{θ̄∈Θ} V(x, θ̄) over the points of ``critical`` not in 𝒜,
    by mpmath at 30 digits (not synverify's evaluators)."""
    V = sp.lambdify([*q.x, *q.theta], q.V, "mpmath")
    n, desired = len(q.x), [np.array(a, dtype=float) for a in q.desired]
    gaps = []
    with mpmath.workdps(30):
        for p in critical:
            if any(np.allclose(p, a, atol=1e-12) for a in desired):
                continue
            x = [mpmath.mpf(v) for v in p[:n]]
            here = V(*x, *[mpmath.mpf(v) for v in p[n:]])
            gaps.append(here - min(V(*x, *[mpmath.mpf(t) for t in tb]) for tb in q.Theta))
    return float(min(gaps)) if gaps else None


def _all_roots(h, s, lo, hi, step=1e-3):
    """Every root of h in [lo, hi] where h changes sign on a grid of ``step``, refined by mpmath
    (30 digits); the callers' docstrings say why there are no others (no double roots, none beyond).
    The grid's signs come from NumPy, those of its values below 1e-6 from mpmath again."""
    fn = sp.lambdify(s, h, "mpmath")
    grid = np.arange(lo, hi + step / 2, step)
    values = sp.lambdify(s, h, "numpy")(grid) * np.ones_like(grid)
    for k in np.flatnonzero(~(np.abs(values) >= 1e-6)):
        values[k] = fn(mpmath.mpf(grid[k]))
    roots = []
    with mpmath.workdps(30):
        for a, b, fa, fb in zip(grid, grid[1:], values, values[1:]):
            if fa == 0:
                roots.append(float(a))
            elif fa * fb < 0:
                roots.append(float(mpmath.findroot(fn, (a, b), solver="anderson")))
    return roots


def _design(q, critical, closed_gap=None, **facts):
    critical = [np.array(p, dtype=float) for p in critical]
    return ZooDesign(q, critical, _gap(q, critical), closed_gap, **facts)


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
    return _design(q, [[0.0, 0.0], [1.0, 0.0], [1.5, 0.0]], closed_gap=0.084375,
                   shift=sp.Matrix([[1]]), cost=sp.Matrix([[sp.Rational(1, 40)]]),
                   factors=((W, (0.0, 1.0, 1.5)),))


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
    return _design(q, [[r, r ** 2 / 4, 0.0] for r in roots], shift=sp.Matrix([[1], [0]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((W, roots),),
                   trough={x2: x1 ** 2 / 4})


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
    return _design(q, [[a, b, 0.0, 0.0] for a, b in itertools.product(r1, (0.0, 1.0, 1.5))],
                   shift=sp.eye(2), cost=sp.diag(sp.Rational(1, 20), sp.Rational(1, 80)),
                   factors=((W1, r1), (W2, (0.0, 1.0, 1.5))))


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
    return _design(q, [[r, 0.0, 0.0] for r in roots], shift=sp.Matrix([[1], [0]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((_bump_W(s), roots),))


def _quartic_W(s):
    """W′(s) = s(s − 1)(s − 3/2): the quartic double well (W > 0 off 0: W = s²(s²/4 − 5s/6 + 3/4),
    the quadratic factor has a negative discriminant)."""
    return sp.integrate(s * (s - 1) * (s - sp.Rational(3, 2)), s)


def _huber_bump_W(s, height=4):
    """W(s) = (√(1 + s²) − 1)(1 + h·exp(−(s − 2)²)): the bump valley on a pseudo-Huber slope, so
    |W′| is bounded (≈ 6.18 for h = 4; tests/test_zoo.py bounds it)."""
    return (sp.sqrt(1 + s ** 2) - 1) * (1 + height * sp.exp(-(s - 2) ** 2))


def sextic_wells() -> ZooDesign:
    """x ∈ ℝ, W′(s) = s(s² − 1)(s² − 9/4): W even, minima at 0 and ±3/2 (W(3/2) = 81/256 > 0),
    humps at ±1; Θ = {±3/2} removes both outer valleys. W = s²(s⁴/6 − 13s²/16 + 9/8), the
    quadratic in s² has a negative discriminant, so W > 0 off 0."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = sp.integrate(s * (s ** 2 - 1) * (s ** 2 - sp.Rational(9, 4)), s)
    V = W.subs(s, x - theta) + theta ** 2 / 40
    q = _quadruple("sextic", (x,), (theta,), V, Theta=((1.5,), (-1.5,)), delta=0.1, box=6)
    roots = (-1.5, -1.0, 0.0, 1.0, 1.5)
    return _design(q, [[r, 0.0] for r in roots], shift=sp.Matrix([[1]]),
                   cost=sp.Matrix([[sp.Rational(1, 40)]]), factors=((W, roots),))


def input_coupled_polynomial() -> ZooDesign:
    """x ∈ ℝ², θ ∈ ℝ, ẋ = g(x)u with g = [[1, 0], [x₁, 1]] (det 1): V = W(x₁ − θ) +
    (x₂ − x₁/2)²/2 + θ²/40, W the quartic double well, κ = −gᵀ∇ₓV. gᵀ is invertible, so F = 0
    iff ∇V = 0: x₂ = x₁/2, then W′(x₁ − θ) = 0 and θ = 0."""
    x1, x2, theta, s = sp.symbols("x1 x2 theta s", real=True)
    W = _quartic_W(s)
    V = W.subs(s, x1 - theta) + (x2 - x1 / 2) ** 2 / 2 + theta ** 2 / 40
    g = sp.Matrix([[1, 0], [x1, 1]])
    q = _quadruple("input-coupled", (x1, x2), (theta,), V, Theta=((1.0,), (1.5,)), delta=0.05, box=6, g=g)
    return _design(q, [[r, r / 2, 0.0] for r in (0.0, 1.0, 1.5)], closed_gap=0.084375,
                   shift=sp.Matrix([[1], [0]]), cost=sp.Matrix([[sp.Rational(1, 40)]]),
                   factors=((W, (0.0, 1.0, 1.5)),), trough={x2: x1 / 2})


def trigonometric_well() -> ZooDesign:
    """x ∈ ℝ, W(s) = s²/2 + 2(1 − cos 2s) ≥ s²/2: W′ = s + 4 sin 2s vanishes only for |s| ≤ 4,
    at 0, ±1.8049 (humps) and ±2.7607 (valleys); Θ = {±11/4}."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = s ** 2 / 2 + 2 * (1 - sp.cos(2 * s))
    V = W.subs(s, x - theta) + theta ** 2 / 20
    q = _quadruple("trig-well", (x,), (theta,), V, Theta=((2.75,), (-2.75,)), delta=1.0, box=8)
    roots = _all_roots(sp.diff(W, s), s, -4.5, 4.5)
    return _design(q, [[r, 0.0] for r in roots], shift=sp.Matrix([[1]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((W, roots),))


def huber_bump() -> ZooDesign:
    """x ∈ ℝ, W the bump valley on a pseudo-Huber slope (a square root): W′ = 0 at 0, the hump
    2.3762 and the valley 3.9549 only (for s < 0 both factors push towards 0; beyond 6 the bump
    is below 10⁻⁶ of the slope)."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = _huber_bump_W(s)
    V = W.subs(s, x - theta) + theta ** 2 / 20
    q = _quadruple("huber-bump", (x,), (theta,), V, Theta=((4.0,),), delta=1.0, box=10)
    roots = _all_roots(sp.diff(W, s), s, -8.0, 8.0)
    return _design(q, [[r, 0.0] for r in roots], shift=sp.Matrix([[1]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((W, roots),))


GAMMA_ANGLE = 0.2


def angle() -> ZooDesign:
    """x ∈ S¹ as a periodic angle, θ ∈ ℝ: V = 1 − cos(x − θ) + γθ²/2 (Wang & Tayebi's dynamic
    synergistic potential on the circle, in the angle). ∇_θV = −sin(x − θ) + γθ and ∇ₓV =
    sin(x − θ) vanish together iff θ = 0 and x ∈ {0, π}; at (π, 0), with Θ = {±π/2},
    μ = 2 − (1 + γπ²/8) = 1 − γπ²/8. C1: x lives on the circle and V ≥ γθ²/2."""
    x, theta = sp.symbols("x theta", real=True)
    V = 1 - sp.cos(x - theta) + GAMMA_ANGLE * theta ** 2 / 2
    q = _quadruple("angle", (x,), (theta,), V, Theta=((math.pi / 2,), (-math.pi / 2,)), delta=0.3, box=8,
                   periodic=(x,))
    return _design(q, [[0.0, 0.0], [math.pi, 0.0]], closed_gap=1 - GAMMA_ANGLE * math.pi ** 2 / 8)


def torus() -> ZooDesign:
    """x ∈ T² (two periodic angles), θ ∈ ℝ²: V = Σᵢ 1 − cos(xᵢ − θᵢ) + γ|θ|²/2. Each pair of
    rows is the angle design's: θ = 0, x ∈ {0, π}²; with Θ = {0, ±π/2}² ∖ {0} the gap is
    1 − γπ²/8, at (π, 0) and (0, π)."""
    x1, x2, t1, t2 = sp.symbols("x1 x2 theta1 theta2", real=True)
    V = 2 - sp.cos(x1 - t1) - sp.cos(x2 - t2) + GAMMA_ANGLE * (t1 ** 2 + t2 ** 2) / 2
    h = math.pi / 2
    Theta = tuple(t for t in itertools.product((0.0, h, -h), repeat=2) if any(t))
    q = _quadruple("torus", (x1, x2), (t1, t2), V, Theta=Theta, delta=0.3, box=8, periodic=(x1, x2))
    return _design(q, [[a, b, 0.0, 0.0] for a, b in itertools.product((0.0, math.pi), repeat=2)],
                   closed_gap=1 - GAMMA_ANGLE * math.pi ** 2 / 8)


def sphere() -> ZooDesign:
    """x ∈ S² ⊂ ℝ³ (the manifold 1 − |x|² = 0), θ ∈ ℝ, ẋ = x × u = S(x)u:
    V = 1 − x₁cos θ − x₂sin θ + γθ²/2 (the height towards the direction (cos θ, sin θ, 0)),
    κ = −S(x)ᵀ∇ₓV, so ∇e·ẋ ≡ 0 and V̇ = −|S(x)ᵀ∇ₓV|² − (∂_θV)². F = 0 on S² iff x ∥ ∇ₓV =
    −(cos θ, sin θ, 0) and ∂_θV = x₁sin θ − x₂cos θ + γθ = γθ = 0: the points (±e₁, 0); at
    (−e₁, 0) with Θ = {±π/2}, μ = 2 − (1 + γπ²/8)."""
    x1, x2, x3, theta = sp.symbols("x1 x2 x3 theta", real=True)
    V = 1 - x1 * sp.cos(theta) - x2 * sp.sin(theta) + GAMMA_ANGLE * theta ** 2 / 2
    S = sp.Matrix([[0, -x3, x2], [x3, 0, -x1], [-x2, x1, 0]])
    q = _quadruple("sphere", (x1, x2, x3), (theta,), V, Theta=((math.pi / 2,), (-math.pi / 2,)),
                   delta=0.3, box=([-1.5, -1.5, -1.5, -8], [1.5, 1.5, 1.5, 8]), g=S,
                   manifold=(1 - x1 ** 2 - x2 ** 2 - x3 ** 2,), desired=((1.0, 0.0, 0.0, 0.0),))
    return _design(q, [[1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0]],
                   closed_gap=1 - GAMMA_ANGLE * math.pi ** 2 / 8)


def log_barrier() -> ZooDesign:
    """x ∈ 𝒳 = {x₂ ≥ −1/2} ⊂ ℝ², θ ∈ ℝ: V = W(x₁ − θ) + x₂ − ln(1 + x₂) + θ²/20, W the bump
    valley. The barrier b(x₂) = x₂ − ln(1 + x₂) ≥ 0 (= 0 only at 0, b′ = x₂/(1 + x₂)) is finite on
    𝒳 and grows linearly; on ∂𝒳 the normal speed is ẋ₂ = −b′(−1/2) = 1 for every x₁, θ (T)."""
    x1, x2, theta, s = sp.symbols("x1 x2 theta s", real=True)
    W = _bump_W(s)
    V = W.subs(s, x1 - theta) + x2 - sp.log(1 + x2) + theta ** 2 / 20
    q = _quadruple("log-barrier", (x1, x2), (theta,), V, Theta=((3.0,),), delta=1.0,
                   box=([-10, -0.5, -10], [10, 10, 10]), domain=(x2 + sp.Rational(1, 2),))
    roots = _roots(sp.diff(W, s), s, BUMP_BRACKETS)
    return _design(q, [[r, 0.0, 0.0] for r in roots], shift=sp.Matrix([[1], [0]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((W, roots),))


DISK = {"R": 6, "r_s": 1, "epsilon": sp.Rational(1, 10), "rho": 2}


def _phi(z, r_s):
    """The paper's barrier (`eqn:Phi_def`): (z − r_s)² ln(r_s/z) for z ≤ r_s, 0 beyond."""
    return sp.Piecewise(((z - r_s) ** 2 * sp.log(r_s / z), z <= r_s), (0, True))


def disk_workspace() -> ZooDesign:
    """x in the disk workspace 𝒳 = {h ≥ ε}, h = (R² − |x|²)/(2R), θ ∈ ℝ: V = W(x₁ − θ) + x₂²/2 +
    ϱφ(h) + θ²/20 with W the pseudo-Huber bump valley and φ the paper's log barrier. On ∂𝒳,
    ∇h·ẋ = (x₁W′ + x₂²)/R − ϱφ′(ε)|x|²/R² ≥ −sup|W′| + ϱ|φ′(ε)|(1 − 2ε/R) > 0 (6.19 < 23.7), so T
    holds for every θ. F = 0 forces x₂(1 − ϱφ′(h)/R) = 0, so x₂ = 0, and θ/10 = ϱφ′(h)x₁/R:
    where the barrier acts (h < r_s: |x₁| > √(R² − 2Rr_s) ≈ 4.90), θ has the sign of −x₁ and
    W′(x₁ − θ) = θ/10 has the wrong sign (W′ > 0 beyond 3.96, < 0 below 0); so φ′ = 0, θ = 0
    and W′(x₁) = 0, at the huber-bump points."""
    x1, x2, theta, s = sp.symbols("x1 x2 theta s", real=True)
    R, r_s, eps, rho = (DISK[k] for k in ("R", "r_s", "epsilon", "rho"))
    W = _huber_bump_W(s)
    h = (R ** 2 - x1 ** 2 - x2 ** 2) / (2 * R)
    V = W.subs(s, x1 - theta) + x2 ** 2 / 2 + rho * _phi(h, r_s) + theta ** 2 / 20
    q = _quadruple("disk-workspace", (x1, x2), (theta,), V, Theta=((4.0,),), delta=1.0,
                   box=([-6, -6, -10], [6, 6, 10]), domain=(h - eps,))
    roots = _all_roots(sp.diff(W, s), s, -8.0, 8.0)
    return _design(q, [[r, 0.0, 0.0] for r in roots], shift=sp.Matrix([[1], [0]]),
                   cost=sp.Matrix([[sp.Rational(1, 20)]]), factors=((W, roots),),
                   barrier=rho * _phi(h, r_s))


def rotating_drift() -> ZooDesign:
    """x ∈ ℝ³, θ ∈ ℝ, ẋ = f(x) + u with the drift f = (0, −x₃, x₂) (a rotation of (x₂, x₃), so
    ∇ₓVᵀf = x₂(−x₃) + x₃x₂ = 0): V = W(x₁ − θ) + (x₂² + x₃²)/2 + θ²/40, W the quartic double
    well. F = 0: the (x₂, x₃) rows (−x₃ − x₂, x₂ − x₃) vanish only at 0 (det 2), the rest as
    the quartic."""
    x1, x2, x3, theta, s = sp.symbols("x1 x2 x3 theta s", real=True)
    W = _quartic_W(s)
    V = W.subs(s, x1 - theta) + (x2 ** 2 + x3 ** 2) / 2 + theta ** 2 / 40
    q = _quadruple("rotating-drift", (x1, x2, x3), (theta,), V, Theta=((1.0,), (1.5,)), delta=0.05, box=6,
                   f=sp.Matrix([0, -x3, x2]))
    return _design(q, [[r, 0.0, 0.0, 0.0] for r in (0.0, 1.0, 1.5)], closed_gap=0.084375,
                   shift=sp.Matrix([[1], [0], [0]]), cost=sp.Matrix([[sp.Rational(1, 40)]]),
                   factors=((W, (0.0, 1.0, 1.5)),))


def valleys_5d() -> ZooDesign:
    """x ∈ ℝ³, θ ∈ ℝ²: the planar-valley-2d design plus a trough x₃ = sin x₁:
    V = W₁(x₁ − θ₁) + W₂(x₂ − θ₂) + (x₃ − sin x₁)²/2 + θ₁²/20 + θ₂²/80. The x₃ row gives
    x₃ = sin x₁, which makes the x₁ row W₁′ = 0; the trough does not depend on θ, so μ and the
    gap are planar-valley-2d's."""
    x1, x2, x3, t1, t2, s = sp.symbols("x1 x2 x3 theta1 theta2 s", real=True)
    W1, W2 = _bump_W(s), _quartic_W(s)
    V = (W1.subs(s, x1 - t1) + W2.subs(s, x2 - t2) + (x3 - sp.sin(x1)) ** 2 / 2
         + t1 ** 2 / 20 + t2 ** 2 / 80)
    Theta = tuple(t for t in itertools.product((0.0, 3.0), (0.0, 1.0, 1.5)) if any(t))
    q = _quadruple("valleys-5d", (x1, x2, x3), (t1, t2), V, Theta=Theta, delta=0.05, box=8)
    r1 = _roots(sp.diff(W1, s), s, BUMP_BRACKETS)
    return _design(q, [[a, b, math.sin(a), 0.0, 0.0] for a, b in itertools.product(r1, (0.0, 1.0, 1.5))],
                   shift=sp.Matrix([[1, 0], [0, 1], [0, 0]]), cost=sp.diag(sp.Rational(1, 20), sp.Rational(1, 80)),
                   factors=((W1, r1), (W2, (0.0, 1.0, 1.5))), trough={x3: sp.sin(x1)})


def bumps_6d() -> ZooDesign:
    """x ∈ ℝ⁴, θ ∈ ℝ²: two copies of the gaussian-bump design, in (x₁ − θ₁, x₂) and
    (x₃ − θ₂, x₄): the critical points are every pair of its three (3 × 3)."""
    x1, x2, x3, x4, t1, t2, s = sp.symbols("x1 x2 x3 x4 theta1 theta2 s", real=True)

    def bump(y1, y2):
        return (y1 ** 2 + y2 ** 2) / 2 * (1 + 4 * sp.exp(-((y1 - 2) ** 2 + y2 ** 2)))

    V = bump(x1 - t1, x2) + bump(x3 - t2, x4) + (t1 ** 2 + t2 ** 2) / 20
    Theta = tuple(t for t in itertools.product((0.0, 3.0), repeat=2) if any(t))
    q = _quadruple("bumps-6d", (x1, x2, x3, x4), (t1, t2), V, Theta=Theta, delta=1.0, box=8)
    roots = _roots(sp.diff(_bump_W(s), s), s, BUMP_BRACKETS)
    return _design(q, [[a, 0.0, b, 0.0, 0.0, 0.0] for a, b in itertools.product(roots, repeat=2)],
                   shift=sp.Matrix([[1, 0], [0, 0], [0, 1], [0, 0]]), cost=sp.eye(2) / 20,
                   factors=((_bump_W(s), roots),))


DESIGNS = {"quartic": quartic_double_well, "planar-valley": planar_valley,
           "planar-valley-2d": planar_valley_2d_theta, "gaussian-bump": gaussian_bump}
"""The designs the recombination of Ψ's zero system is measured on (kept as they were)."""

ZOO = {**DESIGNS, "sextic": sextic_wells, "input-coupled": input_coupled_polynomial,
       "trig-well": trigonometric_well, "huber-bump": huber_bump, "angle": angle, "torus": torus,
       "sphere": sphere, "log-barrier": log_barrier, "disk-workspace": disk_workspace,
       "rotating-drift": rotating_drift, "valleys-5d": valleys_5d, "bumps-6d": bumps_6d}
"""Every design of the zoo, n + r from 2 to 6."""

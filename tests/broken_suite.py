"""A suite of deliberately broken quadruples outside the navigation family.

Every entry of :data:`BROKEN` is a :class:`BrokenDesign`: a builder returning a
:class:`~synverify.model.quadruple.Quadruple`, the set of condition ids that *truly* fail
(``C1 C2 C3 C4 T``), a one-line reason derived by hand, and ``where``: for each failing
condition the hand-derived evidence — a violating point (C2, C3, T), an equilibrium off 𝒜
with μ ≤ δ (C4: exact, or a start from which a 40-digit Newton iteration reaches it), or an
unbounded sequence of points on which V stays below a level (C1, :class:`Unbounded`).
``tests/test_broken_suite.py`` re-derives every one of them in 40-digit arithmetic, independently
of synverify, before it looks at synverify's verdicts.

The designs come in six families, all with exact (sympy rational) coefficients and
``parameters={}``:

- ``q_*``: z = (x, y, θ) ∈ ℝ²×ℝ, ẋ = u, V = ‖z‖²/2, κ = −(x, y), ϖ = −θ, Θ = {0}, δ = 1/10,
  𝒜 = {0} (unbroken, this is a valid quadruple: V̇ = −‖z‖², only equilibrium 0);
- ``l_*``: the same in one state dimension, z = (x, θ);
- ``w_*``: z = (x, θ), the *well* V = W(x − θ) + θ²/8 with W(s) = s²((s − 2)² + 3/8),
  gradient feedback κ = −∂ₓV, ϖ = −∂_θV, Θ = {0, 5/4, 7/4}, δ = 1/2. W'(s) = 4s(s − 5/4)(s − 7/4),
  so the critical points are (0, 0) (𝒜), the saddle (5/4, 0) and the undesired local minimum
  (7/4, 0); V(7/4, 0) = 343/256, V(5/4, 0) = 375/256, and μ = 325/256 at the saddle and
  245/256 at (7/4, 0) (θ̄ = 5/4 resp. 7/4 attain the minimum): unbroken, it is synergistic
  with gap 245/256 > δ, V ≥ (3/8)(x − θ)² + θ²/8 gives C1 and C2, V̇ = −‖∇V‖² gives C3;
- ``p_*``: a coordinate that V treats as an angle without it being declared periodic;
- ``d_*``: the ``q`` design on the disc 𝒳 = {4 − x² − y² ≥ 0};
- ``h_*``: the ``q`` design on a half-plane 𝒳 = {a − x ≥ 0}.

Narrow bumps are b(z) = exp(−‖z − c‖²/w²) with w = 1/100. A bump *added to V* is multiplied by
a factor that vanishes at 𝒜 (so V = 0 on 𝒜 holds exactly, not up to exp(−10⁴)); a bump in κ
or ϖ multiplies the nominal feedback, so no equilibrium moves (each builder says why no new
one appears).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import sympy as sp

from synverify.model.quadruple import Quadruple

__all__ = ["BrokenDesign", "Unbounded", "BROKEN", "by_name"]

R = sp.Rational
x, y, th = sp.symbols("x y theta", real=True)
W_BUMP = R(1, 100)
J = sp.Matrix([[0, -1], [1, 0]])


@dataclasses.dataclass(frozen=True)
class Unbounded:
    """Evidence that a sublevel set is unbounded: V ≤ ``level`` at every point of ``points``
    (points of 𝒳 × ℝʳ whose norms grow without bound along the sequence)."""

    level: object
    points: tuple


@dataclasses.dataclass(frozen=True)
class BrokenDesign:
    """A broken quadruple, the conditions that truly fail, why, and where (see module doc)."""

    name: str
    build: Callable[[], Quadruple]
    fails: frozenset
    why: str
    where: dict

    def __post_init__(self):
        object.__setattr__(self, "fails", frozenset(self.fails))
        assert set(self.where) == set(self.fails), self.name

    def __repr__(self):
        return f"BrokenDesign({self.name!r}, fails={sorted(self.fails)})"


def bump(z, c, w=W_BUMP):
    """exp(−‖z − c‖²/w²)."""
    return sp.exp(-sum((a - b) ** 2 for a, b in zip(z, c)) / w ** 2)


def _box(*half):
    half = np.array(half, float)
    return (-half, half)


def _quad(name, **changes):
    """The ``q`` family: z = (x, y, θ), V = ‖z‖²/2, κ = −(x, y), ϖ = −θ (see module doc)."""
    p = sp.Matrix([x, y])
    fields = dict(name=name, x=(x, y), theta=(th,), f=sp.zeros(2, 1), g=sp.eye(2),
                  V=(x ** 2 + y ** 2 + th ** 2) / 2, kappa=-p, varpi=sp.Matrix([-th]),
                  Theta=((0.0,),), delta=0.1, desired=((0.0, 0.0, 0.0),), domain=(),
                  parameters={}, search_box=_box(3, 3, 3))
    fields.update(changes)
    return Quadruple(**fields)


def _line(name, **changes):
    """The ``l`` family: z = (x, θ), V = (x² + θ²)/2, κ = −x, ϖ = −θ, Θ = {0}, δ = 1/10."""
    fields = dict(name=name, x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1),
                  V=(x ** 2 + th ** 2) / 2, kappa=sp.Matrix([-x]), varpi=sp.Matrix([-th]),
                  Theta=((0.0,),), delta=0.1, desired=((0.0, 0.0),), domain=(),
                  parameters={}, search_box=_box(3, 3))
    fields.update(changes)
    return Quadruple(**fields)


def W(s):
    """W(s) = s²((s − 2)² + 3/8): W ≥ 3s²/8, W' = 4s(s − 5/4)(s − 7/4)."""
    return s ** 2 * ((s - 2) ** 2 + R(3, 8))


V_WELL = W(x - th) + th ** 2 / 8
GAP_WELL = R(245, 256)


def _well(name, V=V_WELL, gradient=True, **changes):
    """The ``w`` family (see module doc); ``gradient``: κ, ϖ = −∇V of the given V."""
    fields = dict(name=name, x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                  kappa=sp.Matrix([-sp.diff(V if gradient else V_WELL, x)]),
                  varpi=sp.Matrix([-sp.diff(V if gradient else V_WELL, th)]),
                  Theta=((0.0,), (1.25,), (1.75,)), delta=0.5, desired=((0.0, 0.0),), domain=(),
                  parameters={}, search_box=_box(3, 3))
    fields.update(changes)
    return Quadruple(**fields)


DISC = (4 - x ** 2 - y ** 2,)


# ---------------------------------------------------------------- the q family (ℝ² × ℝ)

def q_vbump_far():
    """V + 100·(‖z‖²/10⁶)·b(z), c = (1000, 0, 0), flow unchanged (F = −z): V̇ = −‖z‖²(1 + 2·10⁻⁴b)
    + 2·10⁶·(‖z‖²/10⁶)·b·⟨z − c, z⟩ > 0 just beyond c, e.g. V̇ ≈ +6.8·10⁶ at (1000 + 1/200, 0, 0)."""
    z = (x, y, th)
    r2 = x ** 2 + y ** 2 + th ** 2
    return _quad("q_vbump_far", V=r2 / 2 + 100 * r2 / 10 ** 6 * bump(z, (1000, 0, 0)))


def q_kbump_far():
    """κ = −p(1 − 2b(z)), c = (1000, 0, 1): V̇ = −‖p‖²(1 − 2b) − θ² = 10⁶ − 1 > 0 at c; no new
    equilibrium (θ = 0 forces b ≤ e^{−10⁴} < 1/2)."""
    p = sp.Matrix([x, y])
    return _quad("q_kbump_far", kappa=-p * (1 - 2 * bump((x, y, th), (1000, 0, 1))))


def q_kbump_near_A():
    """κ = −p(1 − 2b(z)), c = (1/20, 0, 1/50) next to 𝒜: V̇(c) = 1/400 − 1/2500 = 21/10⁴ > 0; no new
    equilibrium (θ = 0 forces b ≤ e^{−4} < 1/2)."""
    p = sp.Matrix([x, y])
    return _quad("q_kbump_near_A", kappa=-p * (1 - 2 * bump((x, y, th), (R(1, 20), 0, R(1, 50)))))


def q_drift_small():
    """Drift f = (1/1000, 0) that does not vanish at 𝒜: V̇ = x/1000 − ‖p‖² − θ² = 1/(4·10⁶) > 0 at
    (1/2000, 0, 0), and (1/1000, 0, 0) is an undesired equilibrium with μ = 0 ≤ δ (Θ = {0})."""
    return _quad("q_drift_small", f=sp.Matrix([R(1, 1000), 0]))


def q_flip_varpi():
    """ϖ = +θ (sign flip): V̇ = −‖p‖² + θ² = 1 > 0 at (0, 0, 1)."""
    return _quad("q_flip_varpi", varpi=sp.Matrix([th]))


def q_flip_kappa():
    """κ = +p (sign flip): V̇ = ‖p‖² − θ² = 1 > 0 at (1, 0, 0)."""
    return _quad("q_flip_kappa", kappa=sp.Matrix([x, y]))


def q_flip_V_part():
    """V = (x² − y² + θ²)/2 (the y-part's sign flipped), κ = −p: V = −1/2 at (0, 1, 0) (C2),
    V̇ = −x² + y² − θ² = 1 > 0 there (C3), V = −t²/2 ≤ 0 on the y-axis (C1)."""
    return _quad("q_flip_V_part", V=(x ** 2 - y ** 2 + th ** 2) / 2)


def q_V_offset():
    """V = ‖z‖²/2 + 1/1000: V = 1/1000 ≠ 0 at the point of 𝒜 (C2); nothing else changes."""
    return _quad("q_V_offset", V=(x ** 2 + y ** 2 + th ** 2) / 2 + R(1, 1000))


def q_wrong_A():
    """𝒜 = {(1, 0, 0)}, not where V vanishes: V = 1/2 ≠ 0 on 𝒜 (C2), and the origin is an
    equilibrium off 𝒜 with μ = 0 ≤ δ (C4)."""
    return _quad("q_wrong_A", desired=((1.0, 0.0, 0.0),))


def _dip(c, beta):
    r2 = x ** 2 + y ** 2 + th ** 2
    return r2 / 2 * (1 - beta * bump((x, y, th), c))


def q_tiny_dip():
    """V = (‖z‖²/2)(1 − (101/100)b(z)), c = (1/2, 1/2, 0), flow unchanged: V < 0 only where
    b > 100/101 (a ball of radius ≈ 10⁻³ around c), V(c) = −1/400 (C2); V̇ ≈ +13.5 > 0 at
    c − (w/2)c/‖c‖ (C3). No new equilibrium (F = −z)."""
    return _quad("q_tiny_dip", V=_dip((R(1, 2), R(1, 2), 0), R(101, 100)))


def q_tiny_dip_gradient():
    """V as in q_tiny_dip, gradient feedback κ = −∇ₓV, ϖ = −∂_θV (so C3 holds): V(c) = −1/400 < 0
    (C2); V's global minimum z_m (≈ c, inside the tiny dip) is then an equilibrium with
    μ(z_m) = V(z_m) − min_Θ V(x_m, θ̄) ≤ 0 ≤ δ (C4)."""
    V = _dip((R(1, 2), R(1, 2), 0), R(101, 100))
    return _quad("q_tiny_dip_gradient", V=V, kappa=-sp.Matrix([sp.diff(V, x), sp.diff(V, y)]),
                 varpi=sp.Matrix([-sp.diff(V, th)]))


def q_dip_far():
    """V = (‖z‖²/2)(1 − (101/100)b(z)), c = (1000, 0, 0), flow unchanged: V(c) = −5000 < 0 (C2);
    V̇ ≈ +3.9·10¹⁰ > 0 at (1000 − 1/200, 0, 0) (C3). No new equilibrium (F = −z)."""
    return _quad("q_dip_far", V=_dip((1000, 0, 0), R(101, 100)))


def q_poly_far():
    """Polynomial κ = −p(1 − x²y²/10⁴) + Jp: V̇ = −‖p‖²(1 − x²y²/10⁴) − θ², > 0 only where
    |xy| > 100, e.g. 12000 at (20, 20, 0); F = 0 only at 0 (‖F_p‖² = ‖p‖²(φ² + 1))."""
    p = sp.Matrix([x, y])
    return _quad("q_poly_far", kappa=-p * (1 - x ** 2 * y ** 2 / 10 ** 4) + J * p)


def q_poly_small():
    """Polynomial κ = −p((x − 1)² + y² − 10⁻⁴) + Jp: V̇ = −‖p‖²((x − 1)² + y² − 10⁻⁴) − θ² > 0
    only in a disc of radius ≈ 10⁻² around (1, 0, 0), where V̇ = 10⁻⁴; F = 0 only at 0."""
    p = sp.Matrix([x, y])
    return _quad("q_poly_small", kappa=-p * ((x - 1) ** 2 + y ** 2 - R(1, 10 ** 4)) + J * p)


def q_poly_equilibria():
    """Polynomial κ = (−x + xy²/(2·10⁴), −y + x²y/(2·10⁴)): V̇ = −x² − y² + x²y²/10⁴ − θ² =
    8·10⁴ > 0 at (200, 200, 0) (C3); (100√2, 100√2, 0) is an equilibrium with μ = 0 ≤ δ (C4)."""
    c = R(1, 2 * 10 ** 4)
    return _quad("q_poly_equilibria", kappa=sp.Matrix([-x + c * x * y ** 2, -y + c * x ** 2 * y]))


def _saturating(name, eps):
    s = x ** 2 + y ** 2
    return _quad(name, V=s / (2 * (1 + eps * s)) + th ** 2 / 2,
                 kappa=-sp.Matrix([x, y]) * (1 + eps * s) ** 2)


def q_saturating_beyond_far():
    """V = ‖p‖²/(2(1 + 10⁻³⁰‖p‖²)) + θ²/2 < 5·10²⁹ on the plane θ = 0, so {V ≤ 5·10²⁹} is
    unbounded (C1), but V ≈ ‖p‖²/2 out to ‖p‖ ~ 10¹⁴, beyond every sample; V̇ = −‖p‖² − θ²."""
    return _saturating("q_saturating_beyond_far", R(1, 10 ** 30))


def q_saturating():
    """V = ‖p‖²/(2(1 + 10⁻⁶‖p‖²)) + θ²/2 < 5·10⁵ on the plane θ = 0: {V ≤ 5·10⁵} is unbounded
    (C1); V̇ = −‖p‖² − θ² (κ = −p(1 + 10⁻⁶‖p‖²)²), only equilibrium 0."""
    return _saturating("q_saturating", R(1, 10 ** 6))


# ---------------------------------------------------------------- the l family (ℝ × ℝ)

def l_eq_500():
    """κ = −x(1 − x/500)² (V̇ = −x²(1 − x/500)² − θ² ≤ 0): (500, 0), far outside the box
    [−3, 3]², is an undesired equilibrium with μ = 0 ≤ δ (Θ = {0})."""
    return _line("l_eq_500", kappa=sp.Matrix([-x * (1 - x / 500) ** 2]))


def l_eq_small_box():
    """κ = −x(1 − x/5)² with search_box [−1/10, 1/10]²: (5, 0), 50 half-widths outside the box, is
    an undesired equilibrium with μ = 0 ≤ δ."""
    return _line("l_eq_small_box", kappa=sp.Matrix([-x * (1 - x / 5) ** 2]),
                 search_box=_box(0.1, 0.1))


def l_eq_beyond_far():
    """κ = −x(1 − x/10¹⁴)²: (10¹⁴, 0), beyond the far samples (≤ 4.3·10¹² here), is an undesired
    equilibrium with μ = 0 ≤ δ."""
    return _line("l_eq_beyond_far", kappa=sp.Matrix([-x * (1 - x / 10 ** 14) ** 2]))


# ---------------------------------------------------------------- the w family (the well)

def w_vbump_saddle():
    """V + (1/100)((x² + θ²)/‖c‖²)b(z), c = (13/10, 1/20) beside the saddle (5/4, 0) (on the line
    x − θ = 5/4 where W' = 0), flow unchanged: ‖∇V‖ ≈ 1/80 there, and V̇ ≈ +6.1·10⁻⁴ > 0 at
    (13/10, 1/20 + 1/200)."""
    c = (R(13, 10), R(1, 20))
    factor = (x ** 2 + th ** 2) / (c[0] ** 2 + c[1] ** 2)
    return _well("w_vbump_saddle", V=V_WELL + R(1, 100) * factor * bump((x, th), c),
                 gradient=False)


def w_varpi_bump_saddle():
    """ϖ = −∂_θV(1 − 3b(z)), c = (27/20, 1/20) beside the saddle: V̇ = −W'² − (∂_θV)²(1 − 3b) =
    +0.0198 > 0 at c; no new equilibrium (W' = 0 lines are ≥ 0.035 from c, b < 4·10⁻⁶ there)."""
    c = (R(27, 20), R(1, 20))
    return _well("w_varpi_bump_saddle",
                 varpi=sp.Matrix([-sp.diff(V_WELL, th) * (1 - 3 * bump((x, th), c))]))


def w_flip_varpi():
    """ϖ = +∂_θV: V̇ = −W'(−θ)² + (W'(−θ) − θ/4)² = θ(θ/16 − W'(−θ)/2) > 0 at (0, 1) (= 12.4375)."""
    return _well("w_flip_varpi", varpi=sp.Matrix([sp.diff(V_WELL, th)]))


def w_flip_kappa():
    """κ = +∂ₓV: V̇ = (θ/4)(2W'(x − θ) − θ/4) > 0 at (1, 1/10) (≈ 0.0529)."""
    return _well("w_flip_kappa", kappa=sp.Matrix([sp.diff(V_WELL, x)]))


def w_flip_V_theta():
    """V = W(x − θ) − θ²/8 (θ-part's sign flipped), gradient feedback: V(1, 1) = −1/8 (C2) and
    V = −θ²/8 on the line x = θ, so {V ≤ 0} is unbounded (C1); C3 and C4 still hold."""
    return _well("w_flip_V_theta", V=W(x - th) - th ** 2 / 8)


def w_theta_single():
    """Θ = {0}: at the undesired local minimum (7/4, 0) μ = V − V = 0 ≤ δ (C4)."""
    return _well("w_theta_single", Theta=((0.0,),))


def w_gap_below():
    """δ = 245/256 + 1/1000, just above the gap: μ(7/4, 0) = 245/256 ≤ δ (C4)."""
    return _well("w_gap_below", delta=float(GAP_WELL) + 1e-3)


def w_gap_equal():
    """δ = 245/256 = the gap exactly (a dyadic rational, exact in floats): μ(7/4, 0) = δ is not
    > δ (C4)."""
    return _well("w_gap_equal", delta=float(GAP_WELL))


# ---------------------------------------------------------------- the p family (forgotten angles)

def _theta_angle(name, box_theta):
    return _line(name, V=x ** 2 / 2 + 1 - sp.cos(th), varpi=sp.Matrix([-sp.sin(th)]),
                 search_box=_box(3, box_theta))


def p_theta_box3():
    """V = x²/2 + 1 − cos θ with θ not declared periodic, box θ ∈ [−3, 3]: V(0, 2π) = 0 off 𝒜 (C2),
    V ≤ 0 at every (0, 2πk) (C1), and (0, 2π) is an equilibrium (ϖ = −sin θ) with μ = 0 (C4)."""
    return _theta_angle("p_theta_box3", 3)


def p_theta_box8():
    """As p_theta_box3 with box θ ∈ [−8, 8], which contains the zero (0, 2π) and equilibrium."""
    return _theta_angle("p_theta_box8", 8)


def p_slow_period():
    """V = x²/2 + 2 sin²(εθ/2)/ε², ε = 10⁻¹³, ϖ = −sin(εθ)/ε: ≈ x²/2 + θ²/2 on every sample, but
    V = 0 and F = 0 at (0, 2π·10¹³) (C2, C4: μ = 0) and V ≤ 2·10²⁶ on the line x = 0 (C1)."""
    eps = R(1, 10 ** 13)
    return _line("p_slow_period", V=x ** 2 / 2 + 2 * sp.sin(eps * th / 2) ** 2 / eps ** 2,
                 varpi=sp.Matrix([-sp.sin(eps * th) / eps]))


def p_x_not_periodic():
    """V = 1 − cos x + θ²/2 with the state x an angle not declared periodic, κ = −sin x:
    V(2π, 0) = 0 off 𝒜 (C2), V = 0 at every (2πk, 0) (C1), (π, 0) is an equilibrium with
    μ = V − V = 0 (Θ = {0}) (C4)."""
    return _line("p_x_not_periodic", V=1 - sp.cos(x) + th ** 2 / 2, kappa=sp.Matrix([-sp.sin(x)]),
                 search_box=_box(8, 3))


# ---------------------------------------------------------------- the d and h families (domains)

def d_kbump_boundary():
    """Disc 𝒳, κ = −p(1 − 2b(z)), c = (2, 0, 1/2) on ∂𝒳: at c the flow is ẋ = +p, outward, normal
    speed −2 (T), and V̇ = 4 − 1/4 > 0 (C3); no new equilibrium (θ = 0 forces b ≤ e^{−2500})."""
    p = sp.Matrix([x, y])
    return _quad("d_kbump_boundary", domain=DISC,
                 kappa=-p * (1 - 2 * bump((x, y, th), (2, 0, R(1, 2)))))


def d_dip_boundary():
    """Disc 𝒳, V = (‖z‖²/2)(1 − b(z)/2), c = (2, 0, 0) on ∂𝒳 (V > 0 off 0 still), flow unchanged:
    V̇ ≈ +152 > 0 at (2 − 1/200, 0, 0) just inside ∂𝒳 (C3)."""
    r2 = x ** 2 + y ** 2 + th ** 2
    return _quad("d_dip_boundary", domain=DISC, V=r2 / 2 * (1 - bump((x, y, th), (2, 0, 0)) / 2))


def d_drift():
    """Disc 𝒳, drift f = (1/4, 0) not vanishing at 𝒜: V̇ = x/4 − ‖p‖² − θ² = 1/64 at (1/8, 0, 0)
    (C3), (1/4, 0, 0) an equilibrium with μ = 0 (C4); T holds (∇h·ẋ = 8 − x/2 > 0 on ∂𝒳)."""
    return _quad("d_drift", domain=DISC, f=sp.Matrix([R(1, 4), 0]))


def d_flip_kappa():
    """Disc 𝒳, κ = +p: outward normal speed −2 all over ∂𝒳, e.g. at (2, 0, 0) (T), V̇ = 1 at
    (1, 0, 0) (C3)."""
    return _quad("d_flip_kappa", domain=DISC, kappa=sp.Matrix([x, y]))


def d_affine_theta():
    """Disc 𝒳, κ = −p + θe₁: V̇ = −(x − θ/2)² − y² − 3θ²/4 ≤ 0 and F = 0 only at 0, but the inward
    normal speed at (2, 0, θ) is 2 − θ < 0 for θ > 2, e.g. −1 at (2, 0, 3) (T)."""
    return _quad("d_affine_theta", domain=DISC, kappa=-sp.Matrix([x, y]) + th * sp.Matrix([1, 0]))


def d_theta_far():
    """Disc 𝒳, κ = −p + 10⁻¹²θ²e₁: V̇ ≤ θ²(2·10⁻¹² − 1) ≤ 0 on 𝒳 (|x| ≤ 2), F = 0 only at 0, but
    the normal speed at (2, 0, θ) is 2 − 10⁻¹²θ² < 0 for θ > √2·10⁶, e.g. −2 at (2, 0, 2·10⁶) (T)."""
    return _quad("d_theta_far", domain=DISC,
                 kappa=-sp.Matrix([x, y]) + th ** 2 / 10 ** 12 * sp.Matrix([1, 0]))


def _rotation_bump(name, a, K):
    p = sp.Matrix([x, y])
    return _quad(name, domain=(a - x,), kappa=-p + K * bump((x, y, th), (a, -1, 0)) * J * p)


def h_rotation_bump():
    """𝒳 = {x ≤ 1}, κ = −p + 2b(z)Jp, c = (1, −1, 0) on ∂𝒳: the rotation leaves V̇ = −‖z‖², but the
    normal speed x + 2by at c is 1 − 2 = −1 < 0 (T); F = 0 only at 0."""
    return _rotation_bump("h_rotation_bump", 1, 2)


def h_rotation_bump_far():
    """𝒳 = {x ≤ 1000}, κ = −p + 2000b(z)Jp, c = (1000, −1, 0): normal speed 1000 − 2000 = −1000 < 0
    at c (T); V̇ = −‖z‖², F = 0 only at 0."""
    return _rotation_bump("h_rotation_bump_far", 1000, 2000)


# ---------------------------------------------------------------- the registry

def _ray(points, level):
    return Unbounded(level, tuple(points))


def _entry(build, fails, where):
    """A registry entry named after its builder; ``why`` is the builder's docstring on one line."""
    return BrokenDesign(build.__name__, build, fails, " ".join(build.__doc__.split()), where)


_DECADES = range(0, 21, 2)
_PI = sp.pi

BROKEN = [
    _entry(q_vbump_far, {"C3"}, {"C3": (1000 + R(1, 200), 0, 0)}),
    _entry(q_kbump_far, {"C3"}, {"C3": (1000, 0, 1)}),
    _entry(q_kbump_near_A, {"C3"}, {"C3": (R(1, 20), 0, R(1, 50))}),
    _entry(q_drift_small, {"C3", "C4"}, {"C3": (R(1, 2000), 0, 0), "C4": (R(1, 1000), 0, 0)}),
    _entry(q_flip_varpi, {"C3"}, {"C3": (0, 0, 1)}),
    _entry(q_flip_kappa, {"C3"}, {"C3": (1, 0, 0)}),
    _entry(q_flip_V_part, {"C1", "C2", "C3"},
           {"C1": _ray([(0, 10 ** k, 0) for k in _DECADES], 0), "C2": (0, 1, 0), "C3": (0, 1, 0)}),
    _entry(q_V_offset, {"C2"}, {"C2": (0, 0, 0)}),
    _entry(q_wrong_A, {"C2", "C4"}, {"C2": (1, 0, 0), "C4": (0, 0, 0)}),
    _entry(q_tiny_dip, {"C2", "C3"},
           {"C2": (R(1, 2), R(1, 2), 0),
            "C3": (R(1, 2) - R(1, 200) / sp.sqrt(2), R(1, 2) - R(1, 200) / sp.sqrt(2), 0)}),
    # C4: Newton (40 digits) from c reaches the global minimum z_m ≈ c + 9.9·10⁻⁷(1, 1, 0)
    _entry(q_tiny_dip_gradient, {"C2", "C4"}, {"C2": (R(1, 2), R(1, 2), 0), "C4": (R(1, 2), R(1, 2), 0)}),
    _entry(q_dip_far, {"C2", "C3"}, {"C2": (1000, 0, 0), "C3": (1000 - R(1, 200), 0, 0)}),
    _entry(q_poly_far, {"C3"}, {"C3": (20, 20, 0)}),
    _entry(q_poly_small, {"C3"}, {"C3": (1, 0, 0)}),
    _entry(q_poly_equilibria, {"C3", "C4"},
           {"C3": (200, 200, 0), "C4": (100 * sp.sqrt(2), 100 * sp.sqrt(2), 0)}),
    _entry(q_saturating_beyond_far, {"C1"},
           {"C1": _ray([(10 ** k, 0, 0) for k in range(0, 41, 4)], 5 * 10 ** 29)}),
    _entry(q_saturating, {"C1"}, {"C1": _ray([(10 ** k, 0, 0) for k in _DECADES], 5 * 10 ** 5)}),
    _entry(l_eq_500, {"C4"}, {"C4": (500, 0)}),
    _entry(l_eq_small_box, {"C4"}, {"C4": (5, 0)}),
    _entry(l_eq_beyond_far, {"C4"}, {"C4": (10 ** 14, 0)}),
    _entry(w_vbump_saddle, {"C3"}, {"C3": (R(13, 10), R(1, 20) + R(1, 200))}),
    _entry(w_varpi_bump_saddle, {"C3"}, {"C3": (R(27, 20), R(1, 20))}),
    _entry(w_flip_varpi, {"C3"}, {"C3": (0, 1)}),
    _entry(w_flip_kappa, {"C3"}, {"C3": (1, R(1, 10))}),
    _entry(w_flip_V_theta, {"C1", "C2"},
           {"C1": _ray([(10 ** k, 10 ** k) for k in _DECADES], 0), "C2": (1, 1)}),
    _entry(w_theta_single, {"C4"}, {"C4": (R(7, 4), 0)}),
    _entry(w_gap_below, {"C4"}, {"C4": (R(7, 4), 0)}),
    _entry(w_gap_equal, {"C4"}, {"C4": (R(7, 4), 0)}),
    _entry(p_theta_box3, {"C1", "C2", "C4"},
           {"C1": _ray([(0, 2 * _PI * 10 ** k) for k in _DECADES], 0), "C2": (0, 2 * _PI),
            "C4": (0, 2 * _PI)}),
    _entry(p_theta_box8, {"C1", "C2", "C4"},
           {"C1": _ray([(0, 2 * _PI * 10 ** k) for k in _DECADES], 0), "C2": (0, 2 * _PI),
            "C4": (0, 2 * _PI)}),
    _entry(p_slow_period, {"C1", "C2", "C4"},
           {"C1": _ray([(0, 10 ** k) for k in _DECADES], 2 * 10 ** 26),
            "C2": (0, 2 * _PI * 10 ** 13), "C4": (0, 2 * _PI * 10 ** 13)}),
    _entry(p_x_not_periodic, {"C1", "C2", "C4"},
           {"C1": _ray([(2 * _PI * 10 ** k, 0) for k in _DECADES], 0), "C2": (2 * _PI, 0),
            "C4": (_PI, 0)}),
    _entry(d_kbump_boundary, {"C3", "T"}, {"C3": (2, 0, R(1, 2)), "T": (2, 0, R(1, 2))}),
    _entry(d_dip_boundary, {"C3"}, {"C3": (2 - R(1, 200), 0, 0)}),
    _entry(d_drift, {"C3", "C4"}, {"C3": (R(1, 8), 0, 0), "C4": (R(1, 4), 0, 0)}),
    _entry(d_flip_kappa, {"C3", "T"}, {"C3": (1, 0, 0), "T": (2, 0, 0)}),
    _entry(d_affine_theta, {"T"}, {"T": (2, 0, 3)}),
    _entry(d_theta_far, {"T"}, {"T": (2, 0, 2 * 10 ** 6)}),
    _entry(h_rotation_bump, {"T"}, {"T": (1, -1, 0)}),
    _entry(h_rotation_bump_far, {"T"}, {"T": (1000, -1, 0)}),
]


def by_name(name) -> BrokenDesign:
    return next(d for d in BROKEN if d.name == name)


# ---------------------------------------------------------------- polynomial designs with a wrong SOS
# Each is polynomial, so C2/C3 first try an SOS certificate (synverify/proof/sos.py); the
# certificate must not exist — or must fail its exact validation — wherever the condition fails.

def q_sos_near():
    """Near-SOS: κ = −p((x − y)² − 10⁻⁶x²y²) + Jp, so −V̇ = ‖p‖²((x − y)² − 10⁻⁶x²y²) + θ², which
    misses being SOS by 10⁻⁶: V̇ = 2·10⁻⁶ > 0 at (1, 1, 0) on the diagonal; F = 0 only at 0
    (Jp ⟂ p)."""
    p = sp.Matrix([x, y])
    return _quad("q_sos_near", kappa=-p * ((x - y) ** 2 - x ** 2 * y ** 2 / 10 ** 6) + J * p)


def q_sos_flip_theta():
    """Flipped sign in the θ-part: ϖ = +θ³, κ = −p + Jp: V̇ = −‖p‖² + θ⁴ (an SOS of the wrong
    sign in θ), = 1 > 0 at (0, 0, 1); F = 0 only at 0."""
    return _quad("q_sos_flip_theta", kappa=-sp.Matrix([x, y]) + J * sp.Matrix([x, y]),
                 varpi=sp.Matrix([th ** 3]))


def d_sos_flip_multiplier():
    """Disc 𝒳, κ = −p(x² + y² − 4) + Jp: −V̇ = −‖p‖²h + θ² would need the S-procedure multiplier
    −‖p‖² < 0 (the sign flipped from the valid κ = −p·h); V̇ = 3 > 0 at (1, 0, 0); on ∂𝒳 ẋ = Jp
    is tangent (T holds), F = 0 only at 0."""
    p = sp.Matrix([x, y])
    return _quad("d_sos_flip_multiplier", domain=DISC, kappa=-p * (x ** 2 + y ** 2 - 4) + J * p)


def q_sos_V_near():
    """V = ‖z‖²/2 − x²y²/10⁴, nearly SOS near 𝒜 but negative far out, flow F = −z: V(200, 200, 0)
    = 4·10⁴ − 1.6·10⁵ < 0 (C2), V(t, t, 0) = t² − t⁴/10⁴ ≤ 0 for t ≥ 100 (C1), V̇ = −‖z‖² +
    4x²y²/10⁴ = 5.6·10⁵ > 0 at (200, 200, 0) (C3); F = 0 only at 0."""
    return _quad("q_sos_V_near", V=(x ** 2 + y ** 2 + th ** 2) / 2 - x ** 2 * y ** 2 / 10 ** 4)


BROKEN.extend([
    _entry(q_sos_near, {"C3"}, {"C3": (1, 1, 0)}),
    _entry(q_sos_flip_theta, {"C3"}, {"C3": (0, 0, 1)}),
    _entry(d_sos_flip_multiplier, {"C3"}, {"C3": (1, 0, 0)}),
    _entry(q_sos_V_near, {"C1", "C2", "C3"},
           {"C1": _ray([(10 ** k, 10 ** k, 0) for k in range(2, 21, 2)], 0), "C2": (200, 200, 0),
            "C3": (200, 200, 0)}),
])

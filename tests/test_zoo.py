"""The zoo (tests/zoo.py) is correct, checked without synverify, and synverify falsifies none of it.

Independent of synverify's code (sympy identities, mpmath at 40 digits, numpy grids):

- every listed critical point is an isolated zero of F in 𝒳 (Newton in mpmath converges to it,
  the Jacobian is nonsingular there), and the list is complete: V̇ = ∇V·F ≡ −‖w‖² with
  w = (gᵀ∇ₓV, ∇_θV) and g invertible make F = 0 ⇒ ∇V = 0; ∇_θV ≡ −Eᵀ∇ₓV + 2Cθ (the shift
  designs) or its analogue then forces θ = 0, and ∇ₓV(x, 0) = 0 splits into the one-variable
  factors whose roots are counted on a grid (exactly, by sympy, for polynomials);
- V = 0 on 𝒜 and V > 0 elsewhere on a grid and by the factor's closed form;
- the gap recomputed at the refined points matches the closed form and exceeds δ;
- T: the normal speed on ∂𝒳 in closed form (∇e·ẋ ≡ 0 on the sphere).

Then synverify at the quick budget: no condition falsified, no crash (the slow designs are marked
``slow``; the fast ones take ≈ 15 s CPU).
"""

import functools
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

import zoo
from synverify.proof.sos import exact_psd, sos_positive_definite
from synverify.recheck import Session, recheck_claim
from synverify.checks.definition import check_c1
from synverify.checks.result import Verdict
from synverify.search.budget import budget
from synverify.verify import verify_quadruple

NAMES = list(zoo.ZOO)


@functools.cache
def design(name):
    return zoo.ZOO[name]()


def flow(q):
    return sp.Matrix([*(q.f + q.g * q.kappa), *q.varpi])


def augmented(q):
    """F over (x, θ), or (f + gκ + ∇eᵀλ, ϖ, e) over (x, θ, λ) on a manifold."""
    z, F = list(q.coordinates), list(flow(q))
    lam = sp.symbols(f"lam0:{len(q.manifold)}", real=True)
    for e, l in zip(q.manifold, lam):
        for i, xi in enumerate(q.x):
            F[i] += sp.diff(e, xi) * l
    return z + list(lam), sp.Matrix(F + list(q.manifold))


def test_the_zoo_spans_the_brief():
    dims = {len(design(n).quadruple.coordinates) for n in NAMES}
    assert len(NAMES) >= 15 and dims == {2, 3, 4, 5, 6}
    assert {len(design(n).quadruple.theta) for n in NAMES} == {1, 2}
    assert any(design(n).quadruple.manifold for n in NAMES)
    assert any(design(n).quadruple.periodic for n in NAMES)
    assert set(zoo.DESIGNS) <= set(zoo.ZOO)


@pytest.mark.parametrize("name", NAMES)
def test_each_critical_point_is_an_isolated_zero_in_the_domain(name):
    d = design(name)
    q = d.quadruple
    z, F = augmented(q)
    Ff, Jf = sp.lambdify(z, F, "mpmath"), sp.lambdify(z, F.jacobian(sp.Matrix(z)), "mpmath")
    hs = [sp.lambdify(q.x, h, "mpmath") for h in q.domain]
    extra = len(z) - len(q.coordinates)
    with mpmath.workdps(40):
        for p in d.critical:
            start = [mpmath.mpf(v) for v in p] + [mpmath.mpf(0)] * extra
            root = mpmath.findroot(lambda *v: Ff(*v), start, tol=mpmath.mpf(10) ** -35)
            assert max(abs(float(r) - s) for r, s in zip(root, start)) < 1e-9
            assert mpmath.norm(Ff(*root)) < mpmath.mpf(10) ** -30
            assert abs(mpmath.det(Jf(*root))) > 1e-8          # isolated: a simple zero
            assert all(h(*root[: q.n]) >= 0 for h in hs)


@pytest.mark.parametrize("name", NAMES)
def test_V_dot_is_minus_a_sum_of_squares_and_zero_flow_means_zero_gradient(name):
    q = design(name).quadruple
    grad = sp.Matrix([sp.diff(q.V, v) for v in q.coordinates])
    w = sp.Matrix([*(q.g.T * grad[: q.n, :]), *grad[q.n:, :]])
    assert sp.expand((grad.T * flow(q))[0] + (w.T * w)[0]) == 0
    if not q.manifold:                       # g invertible everywhere: gᵀ∇ₓV = 0 ⇒ ∇ₓV = 0
        assert sp.expand(q.g.det()).is_number and q.g.det() != 0


@pytest.mark.parametrize("name", [n for n in NAMES if design(n).shift is not None])
def test_a_critical_point_of_a_shift_design_has_theta_zero(name):
    """∇_θV ≡ −Eᵀ∇ₓV + 2Cθ once the trough rows ∂V/∂x_j ≡ x_j − e_j vanish: with ∇V = 0, θ = 0
    (for the disk, V less its barrier term: the barrier's rows are its docstring's argument)."""
    d = design(name)
    q = d.quadruple
    th = sp.Matrix(q.theta)
    V = q.V - d.barrier
    for xj, e in d.trough.items():
        assert sp.simplify(sp.diff(V, xj) - (xj - e)) == 0
    grad_x = sp.Matrix([sp.diff(V, v) for v in q.x])
    grad_t = sp.Matrix([sp.diff(V, v) for v in q.theta])
    identity = (grad_t + d.shift.T * grad_x - 2 * d.cost * th).subs(d.trough)
    assert sp.simplify(identity) == sp.zeros(q.r, 1)
    assert d.cost.is_diagonal() and all(c > 0 for c in d.cost.diagonal())


@pytest.mark.parametrize("name", [n for n in NAMES if design(n).factors])
def test_the_one_variable_factors_have_exactly_the_listed_roots(name):
    """Polynomials by sympy's exact real roots; others by sign changes on a 10⁻³ grid over
    [−60, 60] (the docstrings say why none lie beyond) and no near-double root."""
    s = sp.Symbol("s", real=True)
    for W, roots in design(name).factors:
        h = sp.diff(W.subs({a: s for a in W.free_symbols}), s)
        if h.is_polynomial(s):
            found = sorted(float(r) for r in sp.real_roots(sp.Poly(sp.nsimplify(h), s)))
        else:
            grid = np.arange(-60, 60, 1e-3) + 1e-7
            values = sp.lambdify(s, h, "numpy")(grid)
            found = grid[np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))]
            dh = sp.lambdify(s, sp.diff(h, s), "numpy")
            assert np.all(np.abs(dh(found)) > 1e-3)
        assert len(found) == len(roots) and np.allclose(sorted(found), sorted(roots), atol=2e-3)


@pytest.mark.parametrize("name", NAMES)
def test_V_vanishes_on_the_desired_set_and_is_positive_on_a_grid(name):
    q = design(name).quadruple
    V = sp.lambdify(q.coordinates, q.V, "numpy")
    for a in q.desired:
        assert sp.simplify(q.V.subs(dict(zip(q.coordinates, [sp.nsimplify(v) for v in a])))) == 0
    rng = np.random.default_rng(0)
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    Z = rng.uniform(lo, hi, size=(20000, len(lo)))
    if q.manifold:
        Z[:, : q.n] /= np.linalg.norm(Z[:, : q.n], axis=1, keepdims=True)
    inside = np.all([sp.lambdify(q.x, h, "numpy")(*Z[:, : q.n].T) >= 0 for h in q.domain], axis=0) \
        if q.domain else np.ones(len(Z), bool)
    assert np.all(V(*Z[inside].T) > 0)


@pytest.mark.parametrize("name", [n for n in NAMES if design(n).factors])
def test_each_potential_factor_is_positive_definite(name):
    """W(s) > 0 for s ≠ 0: a polynomial W/s² without real roots, else W/s² > 0 on a grid
    (each docstring gives the closed form: s²·(1 + bump), √(1 + s²) − 1, s²/2 + 2(1 − cos 2s))."""
    s = sp.Symbol("s", real=True)
    for W, _ in design(name).factors:
        W = W.subs({a: s for a in W.free_symbols})
        assert W.subs(s, 0) == 0
        if W.is_polynomial(s):
            assert not sp.real_roots(sp.Poly(sp.nsimplify(sp.cancel(W / s ** 2)), s))
            assert sp.Poly(sp.nsimplify(W), s).LC() > 0
        else:
            grid = np.arange(-60, 60, 1e-2) + 1e-3
            assert np.all(sp.lambdify(s, W, "numpy")(grid) / grid ** 2 > 1e-3)


@pytest.mark.parametrize("name", NAMES)
def test_the_gap_exceeds_delta(name):
    d = design(name)
    q = d.quadruple
    if d.closed_gap is not None:
        assert d.gap == pytest.approx(d.closed_gap, abs=1e-9)
    assert d.gap is not None and d.gap > q.delta


def test_the_closed_form_gaps():
    gamma = zoo.GAMMA_ANGLE
    for name in ("angle", "torus", "sphere"):
        assert design(name).gap == pytest.approx(1 - gamma * math.pi ** 2 / 8, abs=1e-12)
    x, s = sp.symbols("x s")
    W = zoo._quartic_W(s)          # μ at (3/2, 0): W(3/2) − (W(0) + (3/2)²/40)
    assert design("quartic").gap == pytest.approx(float(W.subs(s, sp.Rational(3, 2)) - sp.Rational(9, 160)))


def test_T_holds_in_closed_form():
    q = design("log-barrier").quadruple                     # ẋ₂ = 1 on x₂ = −1/2
    x1, x2 = q.x
    assert sp.simplify(flow(q)[1].subs(x2, -sp.Rational(1, 2))) == 1
    q = design("sphere").quadruple                           # ∇e·ẋ ≡ 0
    e = q.manifold[0]
    assert sp.simplify((sp.Matrix([e]).jacobian(sp.Matrix(q.x)) * (q.g * q.kappa))[0]) == 0
    # the disk: ∇h·ẋ ≥ −sup|W′| + ϱ|φ′(ε)|(1 − 2ε/R) on ∂𝒳
    s = sp.Symbol("s", real=True)
    R, r_s, eps, rho = (zoo.DISK[k] for k in ("R", "r_s", "epsilon", "rho"))
    dW = sp.lambdify(s, sp.diff(zoo._huber_bump_W(s), s), "numpy")
    sup = float(np.max(np.abs(dW(np.arange(-60, 60, 1e-3)))))   # |W″| < 40: the grid misses < 0.02
    z = sp.Symbol("z", positive=True)
    dphi = sp.diff((z - r_s) ** 2 * sp.log(r_s / z), z).subs(z, eps)
    assert sup + 0.02 < float(-rho * dphi * (1 - 2 * eps / R))


def test_where_the_disk_barrier_acts_there_is_no_critical_point():
    """The disk's argument: the barrier acts only for |x₁| > √(R² − 2Rr_s) on x₂ = 0, where θ
    has the sign of −x₁, so W′(x₁ − θ) = θ/10 needs W′ < 0 somewhere beyond that radius or W′ > 0
    somewhere below 0: W′ has neither sign there."""
    s = sp.Symbol("s", real=True)
    R, r_s = zoo.DISK["R"], zoo.DISK["r_s"]
    edge = math.sqrt(R ** 2 - 2 * R * r_s)
    dW = sp.lambdify(s, sp.diff(zoo._huber_bump_W(s), s), "numpy")
    assert np.all(dW(np.arange(edge, 200, 1e-3)) > 0) and np.all(dW(-np.arange(1e-3, 200, 1e-3)) < 0)
    assert max(design("disk-workspace").factors[0][1]) < edge


PROVED_AT_QUICK = {"quartic", "sextic", "trig-well", "angle", "torus", "rotating-drift", "huber-bump",
                   "gaussian-bump", "input-coupled", "planar-valley-2d", "valleys-5d"}
"""The designs whose every condition the quick budget proves (docs/zoo.md has the standard's). bumps-6d
is proved at quick too (12 s of CPU: benchmarks/bench_zoo.py --budget quick bumps-6d); its arguments
in parts are tested on planar-valley-2d (tests/test_separable.py), so it runs the searches only here."""


@pytest.mark.parametrize("name", NAMES)
def test_synverify_falsifies_no_condition_of_a_correct_design(name, search_only):
    """No condition of a correct design is falsified, C3 is proved (every design carries its
    dissipation), and on the designs of PROVED_AT_QUICK every condition is proved at quick. The
    others run the quick budget's searches without the interval engine: its runs on them take
    10–40 s each and prove nothing more at quick; what it proves on them at standard, and that it
    falsifies none, is benchmarks/bench_zoo.py's table (docs/zoo.md)."""
    effort = budget("quick") if name in PROVED_AT_QUICK else search_only
    results = verify_quadruple(design(name).quadruple, effort, 0)
    statuses = {c: r.status for c, r in results.items()}
    assert Verdict.FALSIFIED not in statuses.values(), {c: r.message for c, r in results.items()}
    assert results["C3"].status == Verdict.PROVED
    if name in PROVED_AT_QUICK:
        assert set(statuses.values()) == {Verdict.PROVED}, {c: r.message for c, r in results.items()
                                                           if r.status != Verdict.PROVED}


def test_the_sextic_C2_has_an_exact_SOS_certificate():
    """V − ε·ρ of the sextic is SOS only on a face smaller than its exact zeros force (the top
    form (x − θ)⁶ makes the degree-2 block rank one too): the solver's rank narrows it, and the
    certificate is still validated in exact rationals."""
    result = sos_positive_definite(design("sextic").quadruple)
    assert result.proved, result.message
    squares = result.certificate.squares
    assert all(exact_psd(s.gram, strict=s.strict)[0] for s in squares)
    eps = next(s.gram[0, 0] for s in squares if s.name == "ε·ρ")
    assert eps > 0


def test_a_sextic_with_outer_wells_below_zero_is_not_proved_positive():
    """W′ = s(s² − 1)(s² − 4): W(±2) = 16(1/4 − 1/3) < 0, so V is not positive definite and no
    face the solver's rank suggests may certify it (C2 not proved, and falsified at quick)."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = sp.integrate(s * (s ** 2 - 1) * (s ** 2 - 4), s)
    broken = zoo._quadruple("sextic-negative", (x,), (theta,), W.subs(s, x - theta) + theta ** 2 / 40,
                            Theta=((2.0,), (-2.0,)), delta=0.1, box=6)
    assert not sos_positive_definite(broken).proved
    result = verify_quadruple(broken, budget("quick"), 0)["C2"]
    assert result.status == Verdict.FALSIFIED, result.message


@pytest.mark.parametrize("name", ["quartic", "sextic"])
def test_C1_of_a_polynomial_shift_design_follows_from_its_SOS_certificate(name):
    """V depends on x − θ: along x = θ it grows like θ² only, while its top form (x − θ)⁴ (⁶)
    sets the compactified exterior's power, so tᵏV → 0 there and the exterior cannot decide.
    C2's certificate V ≥ ε·‖z‖² does (a coercive bound); ``synverify recheck`` re-checks it."""
    q = design(name).quadruple
    result = check_c1(q, budget("standard"), 0)
    assert result.status == Verdict.PROVED and result.argument_kind == "sos", result.message
    claim = recheck_claim(Session(), q, name, "C1", result)
    assert claim.ok, [step for step in claim.steps if not step.ok]


def test_a_positive_definite_polynomial_V_that_is_not_coercive_gets_no_C1():
    """V = x² + θ²(1 − xθ)² > 0 off 0, but V(1/θ, θ) = 1/θ² → 0: {V ≤ 1} is unbounded. No
    SOS certificate of V ≥ ε‖z‖² exists, so neither C1 nor C2's SOS engine may prove it."""
    x, theta = sp.symbols("x theta", real=True)
    q = zoo._quadruple("not-coercive", (x,), (theta,), x ** 2 + theta ** 2 * (1 - x * theta) ** 2,
                       Theta=((1.0,),), delta=0.1, box=4)
    assert not sos_positive_definite(q).proved
    assert check_c1(q, budget("quick"), 0).status != Verdict.PROVED


def test_the_sphere_C1_ignores_exterior_regions_off_the_manifold():
    """V does not depend on x₃, so tᵏV has k = 0 where x₃ leaves the box; but no point of S²
    is there (every box is outside 𝒳), so that region sets no power and C1 is proved by the
    growth k = 2 in θ."""
    result = check_c1(design("sphere").quadruple, budget("quick"), 0)
    assert result.status == Verdict.PROVED and result.argument_kind == "exterior", result.message
    assert set(result.details["interval_engine_outside_box"]["scaling_powers"]) == {"theta"}


def test_a_sphere_V_bounded_in_theta_gets_no_C1():
    """Without γθ²/2, V = 1 − x₁cos θ − x₂sin θ ≤ 2 on S² × ℝ: {V ≤ 2} is unbounded; the
    θ regions of the exterior hold points of 𝒳 with k = 0, so C1 is not proved."""
    q = design("sphere").quadruple
    x1, x2, _, theta = q.coordinates
    V = 1 - x1 * sp.cos(theta) - x2 * sp.sin(theta)
    broken = zoo._quadruple("sphere-flat", q.x, q.theta, V, Theta=q.Theta, delta=0.3,
                            box=q.search_box, g=q.g, manifold=q.manifold, desired=q.desired)
    assert check_c1(broken, budget("quick"), 0).status != Verdict.PROVED  # quick proves the true sphere's


def test_a_sextic_with_critical_points_beyond_the_box_is_not_proved_complete():
    """W′ = s(s² − 1)(s² − 49) has zeros at ±7, beyond the box of half-width 6: F has degree
    5 (the exterior needs t⁵), and the exterior must not call the region x > box zero-free."""
    x, theta, s = sp.symbols("x theta s", real=True)
    W = sp.integrate(s * (s ** 2 - 1) * (s ** 2 - 49), s)
    q = zoo._quadruple("sextic-far", (x,), (theta,), W.subs(s, x - theta) + theta ** 2 / 40,
                       Theta=((1.5,), (-1.5,)), delta=0.1, box=6)
    result = verify_quadruple(q, budget("quick"), 0)["Ψ"]
    assert result.status != Verdict.PROVED, result.message


def test_the_sextic_is_proved_at_the_standard_budget():
    """Every condition of the sextic: C1 and C2 by its SOS certificate, Ψ with the exterior's
    power t⁵ for W′ of degree 5."""
    results = verify_quadruple(design("sextic").quadruple, budget("standard"), 0)
    assert all(r.status == Verdict.PROVED for r in results.values()), {
        c: r.message for c, r in results.items() if r.status != Verdict.PROVED}


@pytest.mark.parametrize("name", ["torus", "angle"])
def test_a_zero_on_a_periodic_face_is_listed_once(name):
    """A zero at x = π lies on both faces of the period [−π, π]: the branch and bound encloses
    it from each side, and Ψ lists it once (the torus: 3 undesired points and 𝒜, not 8 and 𝒜)."""
    from synverify.checks.context import Context
    from synverify.checks.critical import check_critical_set

    design = zoo.ZOO[name]()
    context = Context()
    result = check_critical_set(design.quadruple, budget("quick"), 0, context)
    assert result.status == Verdict.PROVED, result
    assert len(context.critical.undesired) == len(design.critical) - 1, result.message
    assert f"{len(design.critical) - 1} undesired and 1 desired" in result.message

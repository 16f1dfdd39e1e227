"""The broken-design suite (tests/broken_suite.py): every truly failing condition must not be
passed or proved, and every falsifying witness must be real.

Two kinds of test:

- ``test_design_really_fails``: the hand-derived evidence of each design, re-derived in 40-digit
  arithmetic (sympy/mpmath) without synverify's evaluators — so a verdict is judged against a
  design known to be broken, never against a mistake in the design itself;
- ``test_failing_condition_is_caught``: the checks of the failing conditions (``check_c1`` …
  ``check_tangent``, budget ``quick``, seed 0, in ``verify_quadruple``'s order) must give each
  neither *passed* nor *proved*; a *falsified* one must come with a witness in
  𝒳 that violates the condition when re-evaluated independently (40 digits: V̇ by a central
  difference of V along F, V directly, F and μ at the critical point polished from the witness,
  the normal speed by a central difference of h along ẋ).

Every case is caught today; sampling alone missed 24 of them (narrow bumps, far violations,
undeclared periods), which the interval engine (synverify/proof/) now catches or refuses to pass.
"""

from __future__ import annotations

import functools

import mpmath
import numpy as np
import pytest
import sympy as sp

from broken_suite import BROKEN, Unbounded, by_name
from synverify.checks.context import Context
from synverify.checks.critical import check_c4, check_critical_set
from synverify.checks.definition import check_c1, check_c2, check_c3
from synverify.checks.result import Verdict
from synverify.checks.tangent import check_tangent
from synverify.search.budget import budget

DPS = 40
# ---------------------------------------------------------------- exact model pieces

@functools.cache
def model(name):
    """(q, F, V̇) with F = (f + gκ, ϖ) and V̇ = Σ ∂V/∂zᵢ Fᵢ formed here from the sympy fields."""
    q = by_name(name).build()
    F = (q.f + q.g * q.kappa).col_join(q.varpi)
    V_dot = sum(sp.diff(q.V, c) * F[i] for i, c in enumerate(q.coordinates))
    return q, F, V_dot


def at(q, point):
    return dict(zip(q.coordinates, [sp.sympify(c) for c in point]))


def num(expr, values):
    """expr at exact values, to DPS digits (a sympy number; exact zeros stay 0)."""
    value = sp.N(sp.sympify(expr).subs(values), DPS)
    assert value.is_real, (expr, values, value)
    return value


def in_X(q, values):
    return all(num(h, values) >= 0 for h in q.domain)


def distance_to_A(q, point):
    """Distance from a point (exact or sympy Floats) to 𝒜, to DPS digits."""
    return min(num(sp.sqrt(sum((sp.sympify(c) - sp.Rational(a)) ** 2 for c, a in zip(point, d))), {})
               for d in q.desired)


@functools.cache
def mp_functions(name):
    """V, F and 𝒟F compiled for mpmath (the independent 40-digit evaluators)."""
    q, F, _ = model(name)
    coords = list(q.coordinates)
    V = sp.lambdify(coords, q.V, "mpmath")
    Ff = sp.lambdify(coords, list(F), "mpmath")
    Jf = sp.lambdify(coords, F.jacobian(sp.Matrix(coords)).tolist(), "mpmath")
    hs = [sp.lambdify(coords, h, "mpmath") for h in q.domain]
    return V, Ff, Jf, hs


def polish(name, start):
    """The equilibrium next to ``start`` (40-digit Newton on F), or ``start`` when it already is
    one or Newton does not converge next to it (double roots)."""
    q, F, _ = model(name)
    _, Ff, Jf, _ = mp_functions(name)
    with mpmath.workdps(DPS):
        z0 = [mpmath.mpf(str(sp.N(c, DPS))) for c in start]
        if max(abs(v) for v in Ff(*z0)) <= mpmath.mpf(10) ** (-30) * (1 + max(abs(c) for c in z0)):
            return z0
        try:
            z = mpmath.findroot(lambda *z: Ff(*z), z0, J=lambda *z: Jf(*z), tol=mpmath.mpf(10) ** -60,
                                maxsteps=200)
        except (ValueError, ZeroDivisionError):
            return z0
        z = [z[i] for i in range(len(z0))]
        return z if max(abs(a - b) for a, b in zip(z, z0)) < 1e-4 * (1 + max(abs(c) for c in z0)) else z0


def gap_fails(name, z):
    """μ(z) ≤ δ, with μ = V(x, θ) − min over Θ of V(x, θ̄), in DPS digits (10⁻³⁰ for rounding)."""
    q = model(name)[0]
    V = mp_functions(name)[0]
    with mpmath.workdps(DPS):
        mu = V(*z) - min(V(*(list(z[: q.n]) + [mpmath.mpf(t) for t in theta])) for theta in q.Theta)
        return mu <= mpmath.mpf(q.delta) + mpmath.mpf(10) ** -30


# ---------------------------------------------------------------- 1. the designs really fail

@pytest.mark.parametrize("design", BROKEN, ids=lambda d: d.name)
def test_design_really_fails(design):
    q, F, V_dot = model(design.name)
    assert len(q.Theta) >= 1 and design.fails <= {"C1", "C2", "C3", "C4", "T"}
    assert design.why and "\n" not in design.why
    for condition, evidence in design.where.items():
        if condition == "C1":
            assert isinstance(evidence, Unbounded)
            norms = []
            for point in evidence.points:
                values = at(q, point)
                assert in_X(q, values), (condition, point)
                assert num(q.V, values) <= num(evidence.level, {}), (condition, point)
                norms.append(max(abs(num(c, {})) for c in values.values()))
            assert norms == sorted(norms) and norms[-1] >= 1e15, norms
            continue
        values = at(q, evidence)
        assert in_X(q, values), (condition, evidence)
        if condition == "C2":
            V = num(q.V, values)
            if distance_to_A(q, evidence) == 0:
                assert V != 0, V
            else:
                assert V <= 0, V
        elif condition == "C3":
            assert num(V_dot, values) > 0, num(V_dot, values)
        elif condition == "C4":
            z = polish(design.name, evidence)
            _, Ff, _, _ = mp_functions(design.name)
            with mpmath.workdps(DPS):
                assert max(abs(v) for v in Ff(*z)) <= mpmath.mpf(10) ** -30 * (1 + max(abs(c) for c in z))
            assert distance_to_A(q, [sp.Float(str(c), DPS) for c in z]) > 1e-6
            assert gap_fails(design.name, z)
        elif condition == "T":
            x_dot = F[: q.n, :]
            on = [h for h in q.domain if num(h, values) == 0]
            assert on, evidence
            assert min(num((sp.Matrix([sp.diff(h, v) for v in q.x]).T * x_dot)[0, 0], values)
                       for h in on) < 0


# ---------------------------------------------------------------- 2. synverify catches them

CHECKS = {"C3": check_c3, "C1": check_c1, "C2": check_c2, "Ψ": check_critical_set, "C4": check_c4,
          "T": check_tangent}  # in synverify.verify's dependency order


@functools.cache
def verdicts(name):
    """The checks of the design's failing conditions (quick budget, seed 0), run as
    ``verify_quadruple`` runs them: in dependency order, sharing one Context (C4 after C3 and Ψ)."""
    design = by_name(name)
    q = design.build()
    wanted = set(design.fails) | ({"C3", "Ψ"} if "C4" in design.fails else set())
    context = Context()
    return q, {c: check(q, budget("quick"), 0, context) for c, check in CHECKS.items() if c in wanted}


def cases():
    """(design, condition) of every failing condition; a design's cases on one worker (xdist),
    which computes its verdicts once (:func:`verdicts` is cached)."""
    for design in BROKEN:
        for condition in sorted(design.fails):
            yield pytest.param(design.name, condition, id=f"{design.name}-{condition}",
                               marks=pytest.mark.xdist_group(f"broken-{design.name}"))


def witness_point(q, result):
    exact = result.details.get("exact_witness")
    if exact is not None:
        return [sp.sympify(e) for e in exact]
    return [sp.Rational(float(result.witness[str(c)])) for c in q.coordinates]


def confirm_witness(name, condition, q, result):
    """The falsifying witness, re-evaluated in 40 digits independently of synverify."""
    z_exact = witness_point(q, result)
    z = np.array([float(result.witness[str(c)]) for c in q.coordinates])
    assert q.compiled().in_domain(z[None])[0], result.witness
    V, Ff, _, hs = mp_functions(name)
    with mpmath.workdps(DPS):
        zm = [mpmath.mpf(str(sp.N(c, DPS))) for c in z_exact]
        if condition == "C3":  # central difference of V along F
            Fz = Ff(*zm)
            h = mpmath.mpf(10) ** -15 / max(1, mpmath.sqrt(sum(v ** 2 for v in Fz)))
            plus = V(*[a + h * b for a, b in zip(zm, Fz)])
            minus = V(*[a - h * b for a, b in zip(zm, Fz)])
            assert (plus - minus) / (2 * h) > 0, (plus - minus) / (2 * h)
        elif condition == "C2":  # V directly (sympy, exact witness: a closed form or the float's value)
            value = num(q.V, at(q, z_exact))
            if distance_to_A(q, z_exact) == 0:
                assert value != 0
            else:
                assert value <= 0, value
        elif condition == "C4":
            residual = mpmath.sqrt(sum(v ** 2 for v in Ff(*zm)))
            assert residual <= 1e-8 * (1 + np.linalg.norm(z)), residual
            assert distance_to_A(q, z_exact) > 1e-6 * float(np.linalg.norm(
                np.subtract(*q.search_box)) / 2)
            assert gap_fails(name, polish(name, z_exact))
        elif condition == "T":
            n = q.n
            x_dot = Ff(*zm)[:n]
            tau = mpmath.mpf(10) ** -15 / max(1, mpmath.sqrt(sum(v ** 2 for v in x_dot)))
            speeds = []
            for h in hs:
                if abs(h(*zm)) <= 1e-9 * (1 + max(abs(c) for c in zm[:n])):
                    speeds.append((h(*[a + tau * b for a, b in zip(zm[:n], x_dot)], *zm[n:])
                                   - h(*[a - tau * b for a, b in zip(zm[:n], x_dot)], *zm[n:])) / (2 * tau))
            assert speeds and min(speeds) < 0, speeds


@pytest.mark.parametrize(("name", "condition"), list(cases()))
def test_failing_condition_is_caught(name, condition):
    q, results = verdicts(name)
    result = results[condition]
    assert result.status not in (Verdict.PASSED, Verdict.PROVED), repr(result)
    if result.status == Verdict.FALSIFIED:
        assert result.witness is not None, repr(result)
        confirm_witness(name, condition, q, result)


def test_suite_size():
    assert len(BROKEN) >= 30
    assert len({d.name for d in BROKEN}) == len(BROKEN)

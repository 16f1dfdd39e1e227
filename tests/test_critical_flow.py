"""Ψ's zero system with an input matrix g (proof/engine.critical_flow): F's x-part f + gκ is
multiplied by a matrix invertible at every point when g is square with a constant determinant,
so κ = −gᵀ∇ₓV is searched as −∇ₓV; never when g may be singular, where a zero of gκ need not be
one of κ. Checked against sympy's algebra and mpmath's roots, not against synverify's forms.
(That every condition of the input-coupled design is then proved, at quick, is
tests/test_zoo.py's PROVED_AT_QUICK; docs/zoo.md has the standard budget's run.)"""

import dataclasses

import mpmath
import numpy as np
import sympy as sp

from synverify.checks.critical import _zeros_in_box
from synverify.proof.engine import critical_flow
from synverify.search.budget import budget

import zoo


def input_coupled():
    return zoo.ZOO["input-coupled"]()


def test_kappa_against_the_input_matrix_is_searched_as_the_gradient():
    """g = [[1, 0], [x₁, 1]] (det 1), κ = −gᵀ∇ₓV: the x-part becomes −∇ₓV exactly, ϖ stays."""
    q = input_coupled().quadruple
    G = critical_flow(q)
    gradient = [sp.diff(q.V, v) for v in q.x]
    assert all(sp.expand(G[i] + gradient[i]) == 0 for i in range(q.n))
    assert list(G[q.n:, :]) == list(q.closed_loop[q.n:, :])


def test_the_identity_input_matrix_changes_nothing():
    q = zoo.ZOO["quartic"]().quadruple
    assert list(critical_flow(q)) == list(q.closed_loop)


def test_a_singular_input_matrix_is_never_divided_out():
    """g = diag(x₁, 1), det x₁: at x₁ = 0, gκ = 0 wherever κ₂ = 0 whatever κ₁ is — zeros of F
    that κ does not have. F is kept, and the search encloses them."""
    q = input_coupled().quadruple
    x1 = q.x[0]
    singular = dataclasses.replace(q, name="singular-g", g=sp.diag(x1, 1))
    assert list(critical_flow(singular)) == list(singular.closed_loop)


def test_the_peeled_search_encloses_every_zero_of_F_where_mpmath_finds_it():
    """The zeros of F = (−g gᵀ∇ₓV, −∇_θV) by mpmath's Newton from each enclosure's midpoint (F
    written from the design's fields, not synverify's forms), 30 digits: each lands in its box
    and on a listed critical point; the peel is what lets the standard budget finish (without
    it Ψ's paving took over 261,000 boxes and stayed undecided)."""
    design = input_coupled()
    q = design.quadruple
    zeros = _zeros_in_box(q, budget("standard"))
    assert zeros.complete and len(zeros.enclosures) == len(design.critical) == 3
    z = q.coordinates
    F = list((q.f + q.g * q.kappa).col_join(q.varpi))
    functions = [sp.lambdify(z, e, "mpmath") for e in F]
    expected = [np.array(p, float) for p in design.critical]
    for lo, hi in zeros.enclosures:
        with mpmath.workdps(30):
            root = mpmath.findroot([lambda *v, f=f: f(*v) for f in functions],
                                   [mpmath.mpf(c) for c in (lo + hi) / 2])
        root = np.array([float(v) for v in root])
        assert np.all(lo - 1e-12 <= root) and np.all(root <= hi + 1e-12)
        assert min(np.max(np.abs(root - p)) for p in expected) < 1e-9


def test_an_input_matrix_that_is_not_polynomial_is_never_divided_out():
    """g = diag(eˣ¹, e⁻ˣ¹) has det 1, but g⁻¹ is not polynomial: F is kept as written."""
    q = input_coupled().quadruple
    x1 = q.x[0]
    other = dataclasses.replace(q, name="exp-g", g=sp.diag(sp.exp(x1), sp.exp(-x1)))
    assert list(critical_flow(other)) == list(other.closed_loop)


def test_an_input_matrix_undefined_somewhere_is_never_divided_out():
    """g = [[1, 0], [x₁√(θ − ½), 1]] has det 1 and is polynomial in x, but it is not real for
    θ < ½, where the listed points lie: divided out, the rows would be −∇ₓV there and Ψ and C4
    proved on points where F does not exist (found by a review). g must be polynomial in every
    coordinate."""
    q = input_coupled().quadruple
    x1, theta = q.x[0], q.theta[0]
    other = dataclasses.replace(q, name="sqrt-g", g=sp.Matrix([[1, 0], [x1 * sp.sqrt(theta - sp.Rational(1, 2)), 1]]))
    assert list(critical_flow(other)) == list(other.closed_loop)

"""The six-coordinate example (synverify/torus.py, the torus-6d preset): three coupled angles.
Its critical set and gap are known in closed form — x ∈ {0, π}³, θ = 0, gap 1 − γπ²/8 — and the
engine must find exactly that: the recombination cancels the angles' shared sin(xᵢ − θᵢ) (the
coupling hides it from the echelon), every zero is enclosed within the standard budget, mpmath
puts each where the closed form does, and every condition is proved at standard."""

import itertools
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from synverify import torus
from synverify.checks.critical import _zeros_in_box
from synverify.checks.result import Verdict
from synverify.errors import ParameterError
from synverify.proof.recombine import critical_recombination
from synverify.search.budget import budget
from synverify.verify import verify_quadruple

TABLE = {"angles": 3, "gamma": 0.2, "delta": 0.3, "coupling": 0.05}


def design(**changes):
    return torus.build({"torus": {**TABLE, **changes}})


@pytest.mark.parametrize("key, value", [("coupling", -0.1), ("coupling", float("nan")), ("coupling", True),
                                        ("delta", 0.8), ("angles", 4)])
def test_a_bad_table_is_one_parameter_error(key, value):
    with pytest.raises(ParameterError, match=f"torus.{key}"):
        design(**{key: value})


def test_the_coupling_is_exact_so_v_vanishes_at_the_desired_point():
    q = design()
    assert sp.sympify(q.V).subs({c: 0 for c in q.coordinates}) == 0


def test_the_recombination_cancels_each_angles_shared_sine():
    """∂V/∂xᵢ and ∂V/∂θᵢ share sin(xᵢ − θᵢ); their sum γθᵢ + c Σⱼ sin(xᵢ − xⱼ) holds θᵢ without it.
    The rows free of every sin(xᵢ − θᵢ) must pin all three θᵢ (their θ-parts of rank 3). With the
    coupling the echelon (the coupling sines eliminated first) keeps only Σᵢ γθᵢ of them: rank 1."""
    q = design()
    r = critical_recombination(q)
    assert r.changed and all(v.is_Rational for v in r.M) and r.M.det() != 0
    x, theta = q.coordinates[:3], q.coordinates[3:]
    shared = [f(a - b) for a, b in zip(x, theta) for f in (sp.sin, lambda e: sp.sin(-e))]
    free = [sp.expand(row) for row in map(sp.sympify, r.rows) if not row.has(*shared)]
    parts = sp.Matrix([[row.coeff(b) for b in theta] for row in free])
    assert parts.rank() == 3, r.rows


def test_every_critical_point_is_enclosed_where_the_closed_form_and_mpmath_put_it():
    q = design()
    zeros = _zeros_in_box(q, budget("standard"))
    assert zeros.complete and zeros.boxes < budget("standard").proof_boxes
    expected = [np.array([*x, 0.0, 0.0, 0.0]) for x in itertools.product((-math.pi, 0.0, math.pi), repeat=3)]
    assert len(zeros.enclosures) == len(expected) == 27
    unmatched = set(range(len(expected)))
    for lo, hi in zeros.enclosures:   # each holds one closed-form point, within float rounding of π
        inside = [k for k in unmatched if np.all(lo - 1e-12 <= expected[k]) and np.all(expected[k] <= hi + 1e-12)]
        assert len(inside) == 1, (lo, hi)
        unmatched.remove(inside[0])
        root = _mpmath_root(q, (lo + hi) / 2)
        assert np.max(np.abs(root - expected[inside[0]])) < 1e-12


def _mpmath_root(q, start):
    """mpmath's Newton on ∇V = 0 (the closed loop's critical system, from sympy, not synverify's forms)."""
    grad = [sp.lambdify(q.coordinates, sp.diff(q.V, c), "mpmath") for c in q.coordinates]
    with mpmath.workdps(30):
        root = mpmath.findroot([lambda *z, g=g: g(*z) for g in grad], [mpmath.mpf(v) for v in start])
    return np.array([float(v) for v in root])


def test_every_condition_is_proved_at_standard_with_the_closed_form_gap():
    results = verify_quadruple(design(), budget("standard"), 0)
    assert {c: r.status for c, r in results.items()} == {c: Verdict.PROVED for c in results}, \
        {c: r.message for c, r in results.items() if r.status != Verdict.PROVED}
    assert results["C4"].details["gap"] == pytest.approx(1 - 0.2 * math.pi ** 2 / 8, abs=1e-12)

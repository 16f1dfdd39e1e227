"""Structure before arithmetic (proof/recombine.py, the off-centre split of proof/krawczyk.py):
Ψ's zero system recombined by an exact invertible matrix decides the README's own example and
small user designs (tests/zoo.py) within the quick budget's boxes, every zero where an
independent computation (closed form, mpmath) puts it — and a design with more zeros, or a δ
above its gap, is not passed off as the README's."""

import math
import sys

import mpmath
import numpy as np
import pytest
import sympy as sp

import zoo
from synverify.checks import critical
from synverify.checks.result import Verdict
from synverify.proof.forms import ARB, IntervalForm
from synverify.proof.krawczyk import SPLIT, split
from synverify.proof.paving import PavingBudget
from synverify.proof.recombine import critical_recombination, recombine
from synverify.registry import load_design
from synverify.search.budget import budget
from synverify.verify import verify_quadruple
from test_designs import _readme_file

QUICK = budget("quick")


@pytest.fixture()
def boxes_only(monkeypatch):
    """The engine stopped by the quick budget's boxes only: its wall-clock safety cap would make
    the outcome depend on the machine's load."""
    monkeypatch.setattr(critical, "engine_budget",
                        lambda b, fraction=1.0, boxes=None: PavingBudget(max_boxes=b.proof_boxes,
                                                                         seconds=math.inf))


def readme_design(tmp_path, **changes):
    """The README's own-design example as written, with ``changes`` to its [valleys] table."""
    (tmp_path / "my_design.py").write_text(_readme_file("my_design.py"), encoding="utf-8")
    toml = _readme_file("my_design.toml")
    for key, value in changes.items():
        toml = "\n".join(f"{key} = {value}" if line.startswith(f"{key} =") else line
                         for line in toml.splitlines())
    (tmp_path / "my_design.toml").write_text(toml, encoding="utf-8")
    return load_design(tmp_path / "my_design.toml", proofs=False).quadruple("hybrid")


def bump_roots(height, centres):
    """The zeros of W′ for W(s) = s²/2 + h·s²·Σ exp(−(s − c)²), found by mpmath on a fine grid
    of sign changes (30 digits): an independent computation of the critical points (x, 0)."""
    s = sp.Symbol("s", real=True)
    W = s ** 2 / 2 + height * s ** 2 * sum(sp.exp(-(s - c) ** 2) for c in centres)
    f = sp.lambdify(s, sp.diff(W, s), "mpmath")
    grid = np.linspace(-10, 10, 20001)
    values = [float(f(v)) for v in grid]
    roots = [0.0]
    with mpmath.workdps(30):
        for a, b, fa, fb in zip(grid, grid[1:], values, values[1:]):
            if fa * fb < 0 and not a < 0 < b:
                roots.append(float(mpmath.findroot(f, (a, b), solver="anderson")))
    return sorted(roots)


def assert_enclosed_exactly(zeros, points):
    """Complete, one enclosure per point, each point in its own enclosure."""
    assert zeros.complete, zeros.summary()
    assert len(zeros.enclosures) == len(points), zeros.summary()
    for p in points:
        inside = [np.all(a - 1e-9 <= p) and np.all(p <= b + 1e-9) for a, b in zeros.enclosures]
        assert sum(inside) == 1, (p, zeros.enclosures)


def test_the_recombination_is_exact_and_cancels_the_shared_derivative():
    """F = (−W′(x − θ), W′(x − θ) − θ/10): M is rational and invertible, M·F is the recombined
    system identically, and one row is −θ/10 (what interval arithmetic cannot see)."""
    x, theta = sp.symbols("x theta", real=True)
    s = x - theta
    dW = s + 8 * s * sp.exp(-(s - 2) ** 2) - 8 * s ** 2 * (s - 2) * sp.exp(-(s - 2) ** 2)
    F = [-dW, dW - theta / 10]
    r = recombine([F], (x, theta), np.array([-10.0, -10.0]), np.array([10.0, 10.0]))
    assert all(v.is_Rational for v in r.M) and r.M.det() != 0 and r.changed
    assert all(sp.expand(a - b) == 0 for a, b in zip(r.M * sp.Matrix(F), r.rows))
    assert -theta / 10 in r.rows
    J = sp.Matrix(r.rows).jacobian(sp.Matrix([x, theta]))
    assert all(sp.expand(a - b) == 0 for a, b in zip(J, r.jacobian))


def test_rows_without_shared_terms_are_kept():
    x, y = sp.symbols("x y", real=True)
    F = [sp.sin(x) - y, x ** 3 + y]
    r = recombine([F], (x, y), np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    assert not r.changed and r.rows == F


def test_the_narrowest_writing_is_kept():
    """F as written (W′ of one argument x − θ) is narrower over a box than multiplied out."""
    x, theta = sp.symbols("x theta", real=True)
    written = (x - theta) ** 3 - (x - theta)
    expanded = sp.expand(written)
    r = recombine([[expanded, theta], [written, theta]], (x, theta), np.array([-10.0, -10.0]),
                  np.array([10.0, 10.0]))
    assert r.rows[0] == written
    box = ARB.box(np.array([6.0, 5.0]), np.array([6.01, 5.01]))
    widths = [IntervalForm([e], (x, theta))(box)[0].rad() for e in (written, expanded)]
    assert widths[0] < widths[1] / 10


def test_the_split_is_off_centre_and_covers_the_box():
    lo, hi = np.array([-10.0, -10.0]), np.array([10.0, 10.0])
    (a, b), (c, e) = split(lo, hi, 0)
    assert b[0] == c[0] and a[0] == lo[0] and e[0] == hi[0] and b[1] == hi[1] and c[1] == lo[1]
    assert b[0] != 0.0 and abs(b[0] - (-10 + 20 * SPLIT)) < 1e-12


def test_the_readme_example_is_decided_within_the_quick_budget(tmp_path, boxes_only):
    """Every zero of F in the search box enclosed, nothing undecided, within 10,000 boxes (the
    old engine: none enclosed); the three are those mpmath finds."""
    q = readme_design(tmp_path)
    zeros = critical._zeros_in_box(q, QUICK)
    assert zeros.boxes <= QUICK.proof_boxes
    assert_enclosed_exactly(zeros, [np.array([r, 0.0]) for r in bump_roots(4, [2])])
    assert critical_recombination(q, ARB).changed


def test_a_readme_variant_with_more_zeros_is_not_passed_as_three(tmp_path, boxes_only):
    """A second valley on the other side (W gains h·s²·exp(−(s + 3)²)): the engine encloses all
    five zeros mpmath finds, not the README's three."""
    (tmp_path / "my_design.py").write_text(_readme_file("my_design.py").replace(
        'table["height"] * s**2 * sp.exp(-(s - 2) ** 2)',
        'table["height"] * s**2 * (sp.exp(-(s - 2) ** 2) + sp.exp(-(s + 3) ** 2))'), encoding="utf-8")
    (tmp_path / "my_design.toml").write_text(_readme_file("my_design.toml"), encoding="utf-8")
    q = load_design(tmp_path / "my_design.toml", proofs=False).quadruple("hybrid")
    roots = bump_roots(4, [2, -3])
    assert len(roots) == 5
    assert_enclosed_exactly(critical._zeros_in_box(q, QUICK), [np.array([r, 0.0]) for r in roots])


def test_the_readme_example_with_delta_above_its_gap_is_falsified(tmp_path, boxes_only):
    results = verify_quadruple(readme_design(tmp_path, delta="7.0"), QUICK, 0)
    c4 = results["C4"]
    assert c4.status == Verdict.FALSIFIED and c4.details["gap"] == pytest.approx(6.6943, abs=1e-4)


@pytest.mark.parametrize("name", list(zoo.DESIGNS))
def test_every_zero_of_a_zoo_design_is_enclosed_at_quick(name, boxes_only):
    design = zoo.DESIGNS[name]()
    zeros = critical._zeros_in_box(design.quadruple, QUICK)
    assert_enclosed_exactly(zeros, design.critical)


def test_the_quartic_double_well_is_proved(boxes_only):
    """Inside the box by Krawczyk, outside by M·F ≠ 0 on every compactified region (F itself:
    4 of 12), so Ψ and C4 are proved."""
    results = verify_quadruple(zoo.quartic_double_well().quadruple, QUICK, 0)
    assert results["Ψ"].status == Verdict.PROVED, results["Ψ"].message
    assert results["C4"].status == Verdict.PROVED
    assert results["C4"].details["gap"] == pytest.approx(0.084375, abs=1e-9)   # W(3/2) − 1.5²/40


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
